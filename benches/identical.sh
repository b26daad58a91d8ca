#!/usr/bin/env bash
# Bit-identity of two convc binaries on every shipped example (issue 13: a
# change that only makes a run cheaper must not move one digit of it).
# For each examples/**/*.conv, both binaries run `convc simulate FILE -o DIR
# --quiet`; then
#   - their exit status must be the same (0, or 1 for a run that fails a
#     verdict on purpose, as the paper example does);
#   - every trace.csv they wrote must be byte-identical;
#   - every summary.json must be identical once `wall_time_s` is removed
#     (the only field that depends on the machine);
#   - they must have written the same files (manifest.json differs with the
#     summary's hash, so only its presence is compared).
# Prints one line per example and exits 1 at the first difference.
#
# Usage: BEFORE=PATH AFTER=PATH benches/identical.sh [FILE...]
#   BEFORE  the reference binary (e.g. main's target/release/convc)
#   AFTER   the binary under test (default: $CARGO_TARGET_DIR/release/convc)
# Needs python3 (for the JSON comparison).

set -euo pipefail
cd "$(dirname "$0")/.."
BEFORE=${BEFORE:?set BEFORE to the reference convc binary}
AFTER=${AFTER:-${CARGO_TARGET_DIR:-target}/release/convc}
WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT

if [ $# -gt 0 ]; then
    FILES=("$@")
else
    mapfile -t FILES < <(find examples -name '*.conv' | sort)
fi

same_summary() {
    python3 - "$1" "$2" <<'EOF'
import json, sys
def load(path):
    with open(path) as f:
        value = json.load(f)
    # wall_time_s sits in `stats`; drop it wherever it is.
    def strip(v):
        if isinstance(v, dict):
            return {k: strip(x) for k, x in v.items() if k != "wall_time_s"}
        if isinstance(v, list):
            return [strip(x) for x in v]
        return v
    return strip(value)
sys.exit(0 if load(sys.argv[1]) == load(sys.argv[2]) else 1)
EOF
}

failed=0
for file in "${FILES[@]}"; do
    name=$(echo "$file" | tr '/' '_')
    for bin in before after; do
        exe=$BEFORE
        [ "$bin" = after ] && exe=$AFTER
        set +e
        "$exe" simulate "$file" -o "$WORK/$name-$bin" --quiet >/dev/null 2>&1
        echo $? >"$WORK/$name-$bin.status"
        set -e
    done
    status_before=$(cat "$WORK/$name-before.status")
    status_after=$(cat "$WORK/$name-after.status")
    problems=()
    [ "$status_before" = "$status_after" ] ||
        problems+=("exit status $status_before -> $status_after")
    # A file the checker refuses writes no run directory (both must refuse it).
    files_before=$(cd "$WORK/$name-before" 2>/dev/null && find . -type f | sort || true)
    files_after=$(cd "$WORK/$name-after" 2>/dev/null && find . -type f | sort || true)
    [ "$files_before" = "$files_after" ] || problems+=("different files written")
    traces=0
    summaries=0
    while IFS= read -r f; do
        [ -n "$f" ] || continue
        case "$f" in
        */trace.csv)
            traces=$((traces + 1))
            cmp -s "$WORK/$name-before/$f" "$WORK/$name-after/$f" || problems+=("$f differs")
            ;;
        */summary.json)
            summaries=$((summaries + 1))
            same_summary "$WORK/$name-before/$f" "$WORK/$name-after/$f" ||
                problems+=("$f differs beyond wall_time_s")
            ;;
        esac
    done <<<"$files_before"
    if [ ${#problems[@]} -eq 0 ]; then
        echo "identical  $file  (exit $status_after, $traces trace.csv, $summaries summary.json)"
    else
        echo "DIFFERENT  $file: ${problems[*]}"
        failed=1
    fi
done
exit $failed
