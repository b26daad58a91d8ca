#!/usr/bin/env bash
# Renders an HTML report in headless Chromium and checks it as a reader
# would see it: the page must log no console message, and every figure the
# report declares (<meta name="convc-figures">) must be in the rendered DOM
# as a <figure data-figure="ID"> holding an <svg>. Writes a screenshot.
#
# usage: .ci/browser-check.sh REPORT.html OUT.png
# Installs nothing: .ci/run installs Debian's chromium when it is missing.
set -euo pipefail

if [ "$#" -ne 2 ]; then
    echo "usage: $0 REPORT.html OUT.png" >&2
    exit 2
fi
html=$(realpath "$1")
png=$(realpath -m "$2")
browser=$(command -v chromium || command -v chromium-browser || true)
if [ -z "$browser" ]; then
    echo "browser-check: chromium is not installed" >&2
    exit 1
fi

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
# The flags that stop Chromium's background networking: this machine has no
# network, and a connection attempt would be noise in the log at best.
flags=(--headless --no-sandbox --disable-gpu --disable-quic --no-first-run
       --disable-background-networking --disable-component-update --disable-sync
       --hide-scrollbars --window-size=1400,4000)

"$browser" "${flags[@]}" --user-data-dir="$work/profile-dom" \
    --enable-logging=stderr --v=0 --dump-dom "file://$html" \
    >"$work/dom.html" 2>"$work/dom.log" || {
    echo "browser-check: chromium failed to load $html" >&2
    cat "$work/dom.log" >&2
    exit 1
}
"$browser" "${flags[@]}" --user-data-dir="$work/profile-shot" \
    --screenshot="$png" "file://$html" >"$work/shot.log" 2>&1 || {
    echo "browser-check: chromium failed to take the screenshot" >&2
    cat "$work/shot.log" >&2
    exit 1
}

status=0
# Console messages (script errors, failed resource loads) are logged as
# CONSOLE lines; a self-contained report with no script has none.
if grep -E "CONSOLE|Uncaught|Failed to load resource" "$work/dom.log" >"$work/console.log"; then
    echo "browser-check: the page logged console messages:" >&2
    cat "$work/console.log" >&2
    status=1
fi

declared=$(grep -o '<meta name="convc-figures" content="[^"]*"' "$html" | sed 's/.*content="//; s/"$//' || true)
if [ -z "$declared" ]; then
    echo "browser-check: $html declares no figures (<meta name=\"convc-figures\">)" >&2
    status=1
fi
count=0
IFS=',' read -r -a ids <<<"$declared"
for id in "${ids[@]}"; do
    if grep -q "<figure data-figure=\"$id\"><svg" "$work/dom.html"; then
        count=$((count + 1))
    else
        echo "browser-check: figure '$id' is missing from the rendered page" >&2
        status=1
    fi
done
rendered=$(grep -o '<figure data-figure="' "$work/dom.html" | wc -l)
if [ "$rendered" -ne "${#ids[@]}" ]; then
    echo "browser-check: the page has $rendered figures, the report declares ${#ids[@]}" >&2
    status=1
fi
if [ ! -s "$png" ]; then
    echo "browser-check: no screenshot written to $png" >&2
    status=1
fi
if [ "$status" -eq 0 ]; then
    echo "browser-check: ok, $count of ${#ids[@]} figures rendered, no console messages; screenshot $png"
fi
exit "$status"
