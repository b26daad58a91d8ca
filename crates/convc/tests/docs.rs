//! The reference documents cannot drift from the code: docs/language.md
//! has a row for every schema field, exactly as the schema defines it, under
//! its block's heading, and documents every unit and prefix.
//!
//! Run with `CONVC_PRINT_FIELD_TABLES=1 cargo test -p convc --test docs -- --nocapture`
//! to print the expected field tables (the text docs/language.md must hold).

use conv_sema::fields::{block_title, dim_of};
use conv_sema::schema::{self, BlockSpec, Default, FieldSpec, FieldType, Range};
use std::path::Path;

fn language_md() -> String {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/language.md");
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// How a dimension of the schema is shown: `torque or energy (N*m)`.
fn dimension_text(unit: &str) -> String {
    let dim = dim_of(unit);
    if dim.is_dimensionless() {
        return match unit {
            "1" => "plain number".to_string(),
            u => format!("plain number ({u})"),
        };
    }
    let name = conv_units::dimension_name(dim).unwrap_or("quantity");
    format!("{name} ({unit})")
}

fn type_text(ty: FieldType) -> String {
    match ty {
        FieldType::Quantity(units) => units
            .iter()
            .map(|u| dimension_text(u))
            .collect::<Vec<_>>()
            .join(" or "),
        FieldType::Count => "whole number".to_string(),
        FieldType::Text => "string".to_string(),
        FieldType::List(unit) => format!("list of {}", dimension_text(unit)),
        FieldType::Location => "belt place".to_string(),
        FieldType::DriveName => "drive name".to_string(),
        FieldType::Segments => "list of segment names".to_string(),
        FieldType::Shaft => "shaft name".to_string(),
        FieldType::Curve => "curve name".to_string(),
    }
}

fn default_text(d: Default) -> String {
    match d {
        Default::Required => "required".to_string(),
        Default::Optional => "optional".to_string(),
        Default::Value(_, shown) => format!("`{shown}`"),
    }
}

/// A bound as written in the table: `1e-12` rather than twelve zeros.
fn bound_text(x: f64) -> String {
    if x != 0.0 && x.abs() < 1e-3 {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}

/// `any`, `> 0`, `>= 0`, `(0, 1]`: the range in SI units.
fn range_text(r: Range) -> String {
    let (min, max) = (r.min.map(bound_text), r.max.map(bound_text));
    match (min, max) {
        (None, None) => "any".to_string(),
        (Some(min), None) => format!("{} {min}", if r.min_inclusive { ">=" } else { ">" }),
        (None, Some(max)) => format!("{} {max}", if r.max_inclusive { "<=" } else { "<" }),
        (Some(min), Some(max)) => format!(
            "{}{min}, {max}{}",
            if r.min_inclusive { "[" } else { "(" },
            if r.max_inclusive { "]" } else { ")" }
        ),
    }
}

/// The table row docs/language.md must hold for a field.
fn row(f: &FieldSpec) -> String {
    let mut meaning = f.doc.replace('|', "\\|");
    if let schema::PerRule::Required(per) = f.per {
        let quals: Vec<String> = per.iter().map(|p| format!("`per {p}`")).collect();
        meaning.push_str(&format!(" Needs {}.", quals.join(", ")));
    }
    if !f.needs.is_empty() {
        let needs: Vec<String> = f.needs.iter().map(|n| format!("`{n}`")).collect();
        meaning.push_str(&format!(" Only together with {}.", needs.join(", ")));
    }
    if let Some(p) = f.plausible {
        meaning.push_str(&format!(
            " Plausible (SI): {}; outside, a warning.",
            range_text(p)
        ));
    }
    format!(
        "| `{}` | {} | {} | {} | {} |",
        f.name,
        type_text(f.ty),
        default_text(f.default),
        range_text(f.range),
        meaning
    )
}

/// The heading of a block's section: `` ### `drive` `` at the top level,
/// `` ### `pulley` in `drive` `` for a child block.
fn heading(spec: &BlockSpec, parent: Option<&BlockSpec>) -> String {
    match parent {
        None => format!("### `{}`", block_title(spec)),
        Some(p) => format!("### `{}` in `{}`", block_title(spec), block_title(p)),
    }
}

/// The line under a block's heading that states its label rule and whether
/// it is required and may repeat.
fn block_facts(spec: &BlockSpec) -> String {
    let label = match spec.label {
        schema::LabelRule::None => "no label".to_string(),
        schema::LabelRule::Name => format!("a name (`{} NAME {{ ... }}`)", spec.kind),
        schema::LabelRule::Text => format!("a string (`{} \"id\" {{ ... }}`)", spec.kind),
        schema::LabelRule::Number => format!("a whole number (`{} 1 {{ ... }}`)", spec.kind),
        schema::LabelRule::Type => format!("its type (`{} {{ ... }}`)", block_title(spec)),
    };
    let mut facts = vec![format!("Label: {label}")];
    facts.push(
        if spec.required {
            "required"
        } else {
            "optional"
        }
        .to_string(),
    );
    if spec.repeated {
        facts.push("may repeat".to_string());
    }
    if spec.assertions {
        facts.push("holds comparisons, not fields".to_string());
    }
    format!("*{}.*", facts.join("; "))
}

/// Every block with its parent, in schema order.
fn blocks() -> Vec<(&'static BlockSpec, Option<&'static BlockSpec>)> {
    fn walk(
        spec: &'static BlockSpec,
        parent: Option<&'static BlockSpec>,
        out: &mut Vec<(&'static BlockSpec, Option<&'static BlockSpec>)>,
    ) {
        out.push((spec, parent));
        for child in spec.children {
            walk(child, Some(spec), out);
        }
    }
    let mut out = Vec::new();
    for spec in schema::TOP_LEVEL {
        walk(spec, None, &mut out);
    }
    out
}

/// The lines of the section under `heading`, up to the next heading.
fn section<'a>(doc: &'a str, heading: &str) -> Option<Vec<&'a str>> {
    let mut lines = doc.lines().skip_while(|l| l.trim_end() != heading);
    lines.next()?;
    Some(
        lines
            .take_while(|l| !l.starts_with("## ") && !l.starts_with("### "))
            .collect(),
    )
}

#[test]
fn language_md_has_every_field_of_every_block() {
    let doc = language_md();
    let mut expected_text = String::new();
    let mut failures = Vec::new();
    for (spec, parent) in blocks() {
        let h = heading(spec, parent);
        let meta = block_facts(spec);
        expected_text.push_str(&format!("{h}\n\n{}\n\n{meta}\n\n", spec.doc));
        if !spec.fields.is_empty() {
            expected_text
                .push_str("| field | dimension (unit) | default | range (SI) | meaning |\n");
            expected_text.push_str("|---|---|---|---|---|\n");
        }
        let rows: Vec<String> = spec.fields.iter().map(row).collect();
        for r in &rows {
            expected_text.push_str(r);
            expected_text.push('\n');
        }
        expected_text.push('\n');
        let Some(lines) = section(&doc, &h) else {
            failures.push(format!("no heading `{h}`"));
            continue;
        };
        if !lines.iter().any(|l| l.trim_end() == meta) {
            failures.push(format!(
                "under `{h}`: missing or different line\n    {meta}"
            ));
        }
        for r in rows {
            if !lines.iter().any(|l| l.trim_end() == r) {
                failures.push(format!("under `{h}`: missing or different row\n    {r}"));
            }
        }
        // A row the schema no longer has is drift too.
        for l in &lines {
            if let Some(name) = l.strip_prefix("| `").and_then(|r| r.split('`').next()) {
                if spec.field(name).is_none() {
                    failures.push(format!("under `{h}`: `{name}` is not a field of the block"));
                }
            }
        }
    }
    if std::env::var_os("CONVC_PRINT_FIELD_TABLES").is_some() {
        println!("{expected_text}");
    }
    assert!(
        failures.is_empty(),
        "docs/language.md drifted from the schema:\n{}",
        failures.join("\n")
    );
}

#[test]
fn language_md_lists_every_recorded_signal_and_aggregate() {
    let doc = language_md();
    for (name, unit) in schema::PROBE_QUANTITIES
        .iter()
        .chain(schema::DRIVE_QUANTITIES)
        .chain(schema::TAKE_UP_QUANTITIES)
    {
        let r = format!("| `{name}` | {unit} |");
        assert!(
            doc.lines().any(|l| l.starts_with(&r)),
            "no row starting `{r}`"
        );
    }
    for (owner, name, unit, _) in schema::STANDARD_VALUES {
        let r = format!("| `{owner}.{name}` | {unit} |");
        assert!(
            doc.lines().any(|l| l.starts_with(&r)),
            "no row starting `{r}`"
        );
    }
    for a in schema::AGGREGATES {
        assert!(
            doc.contains(&format!("`{a}(")),
            "aggregate `{a}` is not documented"
        );
    }
}

#[test]
fn language_md_documents_every_unit_and_prefix() {
    let doc = language_md();
    // The whole `## Units` chapter, with its subsections.
    let units: String = doc
        .lines()
        .skip_while(|l| l.trim_end() != "## Units")
        .skip(1)
        .take_while(|l| !l.starts_with("## "))
        .collect::<Vec<_>>()
        .join("\n");
    assert!(!units.is_empty(), "no `## Units` chapter");
    let names = [
        "m", "g", "s", "A", "K", "mol", "cd", "N", "J", "W", "Pa", "Hz", "rad", "V", "L", "min",
        "h", "t", "deg", "rev", "rpm", "rps", "%", "bar",
    ];
    for n in names {
        assert!(
            conv_units::parse_unit(n).is_ok(),
            "`{n}` is listed here but conv-units does not know it"
        );
        assert!(
            units.contains(&format!("`{n}`")),
            "unit `{n}` is not in `## Units`"
        );
    }
    let prefixes = [
        "Q", "R", "Y", "Z", "E", "P", "T", "G", "M", "k", "h", "da", "d", "c", "m", "u", "µ", "n",
        "p", "f", "a", "z", "y", "r", "q",
    ];
    for p in prefixes {
        assert!(
            conv_units::parse_unit(&format!("{p}m")).is_ok(),
            "prefix `{p}` is listed here but conv-units does not know it"
        );
        assert!(
            units.contains(&format!("`{p}`")),
            "prefix `{p}` is not in `## Units`"
        );
    }
}
