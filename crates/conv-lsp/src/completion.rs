//! Completion from what is valid at the cursor: block keywords, the fields
//! of the enclosing block not yet written (the schema), unit names of the
//! field's dimension, `let` names, templates after `from`, places for
//! location fields and probes, and probe, drive and take-up quantities in
//! `expect`.

use crate::context::Context;
use crate::document::Position;
use crate::hover::{default_text, type_text};
use crate::model::Model;
use crate::scan::{self, OpenBlock};
use crate::values::Values;
use conv_sema::schema::{self, BlockSpec, FieldType};
use conv_syntax::ast::{Entry, Item};
use lsp_types::{CompletionItem, CompletionItemKind, Documentation, MarkupContent, MarkupKind};

/// Unit expressions offered after a number, filtered by the field's
/// dimension; the field's own units are offered too.
const UNITS: &[&str] = &[
    "m",
    "mm",
    "cm",
    "km",
    "kg",
    "g",
    "t",
    "s",
    "ms",
    "min",
    "h",
    "N",
    "kN",
    "MN",
    "J",
    "kJ",
    "MJ",
    "W",
    "kW",
    "MW",
    "Pa",
    "kPa",
    "MPa",
    "bar",
    "Hz",
    "rad",
    "deg",
    "rev",
    "rpm",
    "rps",
    "%",
    "N*m",
    "kN*m",
    "kg*m^2",
    "t*m^2",
    "N/m",
    "kN/m",
    "MN/m",
    "N*s/m",
    "kN*s/m",
    "m/s",
    "mm/s",
    "km/h",
    "m/s^2",
    "m/s^3",
    "rad/s",
    "rad/s^2",
    "N*m*s/rad",
    "N*m/rpm",
    "kg/m",
];

fn item(
    label: &str,
    kind: CompletionItemKind,
    detail: String,
    doc: Option<String>,
) -> CompletionItem {
    CompletionItem {
        label: label.to_string(),
        kind: Some(kind),
        detail: Some(detail),
        documentation: doc.map(|value| {
            Documentation::MarkupContent(MarkupContent {
                kind: MarkupKind::Markdown,
                value,
            })
        }),
        ..CompletionItem::default()
    }
}

/// The specs of the open blocks, innermost last (`None` when a block is not
/// in the schema).
fn specs_of(open: &[OpenBlock]) -> Vec<Option<&'static BlockSpec>> {
    let mut allowed: Vec<&'static BlockSpec> = schema::TOP_LEVEL.to_vec();
    let mut out = Vec::new();
    for (i, b) in open.iter().enumerate() {
        // A template's block may be any block kind.
        if i == 0 && !allowed.iter().any(|s| s.kind == b.kind) {
            allowed = schema::all_specs();
        }
        let spec = allowed
            .iter()
            .copied()
            .filter(|s| s.kind == b.kind)
            .find(|s| s.type_name.is_none() || s.type_name == b.label.as_deref());
        out.push(spec);
        allowed = spec.map_or(Vec::new(), |s| s.children.to_vec());
    }
    out
}

pub fn complete(cx: &Context<'_>, pos: Position) -> Vec<CompletionItem> {
    let text = cx.document.text();
    let offset = cx.document.offset(pos);
    if scan::in_comment_or_string(text, offset) {
        return Vec::new();
    }
    let tokens = scan::tokens(text);
    let open = scan::open_blocks(&tokens, offset);
    let specs = specs_of(&open);
    let line_start = text[..offset].rfind('\n').map_or(0, |i| i + 1);
    let prefix = &text[line_start..offset];
    let model = Model::parse(text);
    let words: Vec<&str> = prefix
        .split(|c: char| !(c.is_alphanumeric() || c == '_'))
        .filter(|w| !w.is_empty())
        .collect();
    let trimmed = prefix.trim_end_matches(|c: char| c.is_alphanumeric() || c == '_');

    // `... from ` -> templates of the block's kind.
    if trimmed.trim_end().ends_with(" from") || trimmed.trim_end() == "from" {
        let kind = prefix.split_whitespace().next().unwrap_or("");
        let values = Values::load(cx.uri, text, cx.buffers);
        let mut out: Vec<CompletionItem> = values
            .template_names()
            .into_iter()
            .filter(|(_, b)| b.kind.name == kind || kind == "from")
            .map(|(n, b)| {
                item(
                    n,
                    CompletionItemKind::CLASS,
                    format!(
                        "template: {} {}",
                        b.kind.name,
                        b.labels.first().map(|l| l.text()).unwrap_or_default()
                    ),
                    None,
                )
            })
            .collect();
        out.sort_by(|a, b| a.label.cmp(&b.label));
        return out;
    }

    let innermost = specs.last().copied().flatten();
    // An event's condition: the signals a condition can watch (the
    // schema's lists), without aggregates.
    if innermost.is_some_and(|s| s.kind == schema::WHEN.kind) {
        return condition_items(&model, trimmed);
    }
    if innermost.is_some_and(|s| s.assertions) {
        return expect_items(&model, trimmed);
    }

    // `probe NAME = ` at the top level: a place.
    if open.is_empty() && words.first() == Some(&"probe") && prefix.contains('=') {
        return places(&model);
    }
    if open.is_empty() && words.first() == Some(&"use") {
        return conv_sema::loader::STDLIB
            .iter()
            .map(|(m, _)| {
                item(
                    &format!("std::{m}"),
                    CompletionItemKind::MODULE,
                    "library module".into(),
                    None,
                )
            })
            .collect();
    }

    if let Some(eq) = prefix.rfind('=') {
        let field = prefix[..eq]
            .trim_end()
            .rsplit(|c: char| !(c.is_alphanumeric() || c == '_'))
            .next()
            .unwrap_or("");
        let value = &prefix[eq + 1..];
        if open.is_empty() && words.first() == Some(&"let") {
            return value_names(cx, text, None);
        }
        let fs = innermost.and_then(|s| s.field(field));
        return match fs.map(|f| f.ty) {
            Some(FieldType::Location) => places(&model),
            Some(FieldType::DriveName) => drive_names(&model),
            Some(FieldType::Segments) => segment_items(&model),
            Some(FieldType::Shaft) => shaft_items(),
            Some(FieldType::Curve) => curve_items(),
            Some(FieldType::Quantity(units)) => {
                if after_number(value) {
                    unit_items(units)
                } else {
                    value_names(cx, text, Some(units))
                }
            }
            Some(FieldType::List(unit)) => {
                if after_number(value) {
                    unit_items(&[unit])
                } else {
                    value_names(cx, text, None)
                }
            }
            _ => value_names(cx, text, None),
        };
    }

    // The start of an entry: blocks allowed here and fields not yet written.
    let mut out = Vec::new();
    let (children, fields): (Vec<&'static BlockSpec>, &[schema::FieldSpec]) =
        match (open.is_empty(), innermost) {
            (true, _) => (schema::TOP_LEVEL.to_vec(), &[]),
            (false, Some(s)) => (s.children.to_vec(), s.fields),
            (false, None) => (Vec::new(), &[]),
        };
    let written = open.last().map(|b| b.fields.clone()).unwrap_or_default();
    let mut kinds: Vec<&str> = Vec::new();
    for c in &children {
        if !kinds.contains(&c.kind) {
            kinds.push(c.kind);
            out.push(item(
                c.kind,
                CompletionItemKind::KEYWORD,
                "block".into(),
                Some(c.doc.to_string()),
            ));
        }
    }
    if open.is_empty() {
        for kw in ["use", "let", "template", "probe"] {
            out.push(item(
                kw,
                CompletionItemKind::KEYWORD,
                "declaration".into(),
                None,
            ));
        }
    }
    for f in fields
        .iter()
        .filter(|f| !written.iter().any(|w| w == f.name))
    {
        let mut it = item(
            f.name,
            CompletionItemKind::FIELD,
            format!("{}, {}", type_text(f), default_text(f)),
            Some(f.doc.to_string()),
        );
        it.insert_text = Some(format!("{} = ", f.name));
        out.push(it);
    }
    out
}

/// Whether the value typed so far ends in a number and maybe part of a
/// unit (`= 5 `, `= 5 k`, `= 2.5e3 kN*`).
fn after_number(value: &str) -> bool {
    let v = value.trim_end_matches(|c: char| c.is_alphabetic() || "%*/^_".contains(c));
    let v = v.trim_end();
    v.chars()
        .last()
        .is_some_and(|c| c.is_ascii_digit() || c == '.')
}

fn unit_items(units: &[&str]) -> Vec<CompletionItem> {
    let wanted: Vec<conv_units::Dimension> =
        units.iter().map(|u| conv_sema::fields::dim_of(u)).collect();
    let mut out: Vec<CompletionItem> = Vec::new();
    for u in units.iter().chain(UNITS) {
        let Ok(parsed) = conv_units::parse_unit(u) else {
            continue;
        };
        let fits = wanted.contains(&parsed.dim);
        if fits && !out.iter().any(|i| i.label == *u) {
            out.push(item(
                u,
                CompletionItemKind::UNIT,
                conv_units::describe(parsed.dim),
                None,
            ));
        }
    }
    out
}

/// `let` names and built-ins, those of a fitting dimension first.
fn value_names(cx: &Context<'_>, text: &str, units: Option<&[&str]>) -> Vec<CompletionItem> {
    let values = Values::load(cx.uri, text, cx.buffers);
    let wanted: Vec<conv_units::Dimension> = units
        .unwrap_or(&[])
        .iter()
        .map(|u| conv_sema::fields::dim_of(u))
        .collect();
    let mut out: Vec<CompletionItem> = values
        .names()
        .into_iter()
        .map(|n| {
            let q = match values.binding(n) {
                Some(conv_sema::eval::Binding::Let { file, expr, .. }) => {
                    values.number_in(*file, expr)
                }
                Some(conv_sema::eval::Binding::Builtin(q)) => Some(*q),
                _ => None,
            };
            let detail = q.map_or_else(
                || "constant".to_string(),
                |q| {
                    format!(
                        "{} ({})",
                        crate::values::si_text(q),
                        conv_units::describe(q.dim)
                    )
                },
            );
            let mut it = item(n, CompletionItemKind::CONSTANT, detail, None);
            let fits =
                q.is_some_and(|q| wanted.iter().any(|w| conv_sema::fields::accepts(*w, q.dim)));
            it.sort_text = Some(format!(
                "{}{n}",
                if fits || wanted.is_empty() { 0 } else { 1 }
            ));
            it
        })
        .collect();
    out.sort_by(|a, b| a.sort_text.cmp(&b.sort_text));
    out
}

/// The belt's segments by name, for a load case's `loaded = [...]`.
fn segment_items(model: &Model) -> Vec<CompletionItem> {
    segment_names(model)
        .into_iter()
        .map(|name| {
            item(
                &name,
                CompletionItemKind::VALUE,
                format!("segment `{name}`"),
                None,
            )
        })
        .collect()
}

/// The scenario's drives, by the names of their `drive` blocks (for
/// `follows`, whose value is the master drive's name).
fn drive_names(model: &Model) -> Vec<CompletionItem> {
    model
        .file
        .items
        .iter()
        .filter_map(|it| match it {
            Item::Block(b) if b.kind.name == "drive" => b.labels.first().map(|l| l.text()),
            _ => None,
        })
        .map(|name| {
            item(
                &name,
                CompletionItemKind::VALUE,
                format!("drive `{name}`"),
                None,
            )
        })
        .collect()
}

/// The start curves a `stop ramp` can follow (`CurveKind::NAMES`).
fn curve_items() -> Vec<CompletionItem> {
    conv_sema::scenario::CurveKind::NAMES
        .into_iter()
        .map(|name| {
            item(
                name,
                CompletionItemKind::VALUE,
                format!("the {name} curve"),
                None,
            )
        })
        .collect()
}

/// The shafts a brake can act on (`conv_sema::scenario::Shaft`).
fn shaft_items() -> Vec<CompletionItem> {
    conv_sema::scenario::Shaft::ALL
        .into_iter()
        .map(|shaft| {
            item(
                shaft.name(),
                CompletionItemKind::VALUE,
                format!("the drive's {} shaft", shaft.name()),
                None,
            )
        })
        .collect()
}

/// Places in the belt loop: each segment's ends and units, and pulleys.
fn places(model: &Model) -> Vec<CompletionItem> {
    let mut out = Vec::new();
    for it in &model.file.items {
        let Item::Block(b) = it else { continue };
        if b.kind.name != "belt" {
            continue;
        }
        for e in &b.entries {
            let Entry::Block(child) = e else { continue };
            let Some(name) = child.labels.first().map(|l| l.text()) else {
                continue;
            };
            match child.kind.name.as_str() {
                "segment" => {
                    for end in ["start", "end"] {
                        out.push(item(
                            &format!("{name}.{end}"),
                            CompletionItemKind::VALUE,
                            format!("the {end} of segment `{name}`"),
                            None,
                        ));
                    }
                    let units = child.entries.iter().find_map(|e| match e {
                        Entry::Field(f) if f.name.name == "units" => match &f.value.kind {
                            conv_syntax::ast::ExprKind::Number { value, .. } => {
                                Some(*value as usize)
                            }
                            _ => None,
                        },
                        _ => None,
                    });
                    for i in 1..=units.unwrap_or(1).min(100) {
                        out.push(item(
                            &format!("{name}.unit[{i}]"),
                            CompletionItemKind::VALUE,
                            format!("belt unit {i} of segment `{name}`"),
                            None,
                        ));
                    }
                }
                "pulley" => out.push(item(
                    &name,
                    CompletionItemKind::VALUE,
                    "pulley".into(),
                    None,
                )),
                _ => {}
            }
        }
    }
    out
}

/// The document's probe and drive names, the owners of signals.
fn signal_owners(model: &Model) -> (Vec<String>, Vec<String>) {
    let probes: Vec<String> = model
        .definitions()
        .into_iter()
        .filter(|d| d.kind == crate::model::NameKind::Probe)
        .map(|d| d.name)
        .collect();
    let drives: Vec<String> = model
        .file
        .items
        .iter()
        .filter_map(|i| match i {
            Item::Block(b) if b.kind.name == "drive" => b.labels.first().map(|l| l.text()),
            _ => None,
        })
        .collect();
    (probes, drives)
}

/// The name just before a trailing dot (`front.` -> `front`), if the word
/// before the cursor ends with one: a signal's owner.
fn owner_before_dot(before_word: &str) -> Option<&str> {
    let owner_end = before_word.strip_suffix('.')?;
    Some(
        owner_end
            .rsplit(|c: char| !(c.is_alphanumeric() || c == '_'))
            .next()
            .unwrap_or(""),
    )
}

/// In a `when` block: probes and drives at the start, after a dot the
/// quantities a condition can watch (`schema::CONDITION_PROBE_QUANTITIES`,
/// `CONDITION_DRIVE_QUANTITIES`) with their units.
fn condition_items(model: &Model, before_word: &str) -> Vec<CompletionItem> {
    let (probes, drives) = signal_owners(model);
    if let Some(owner) = owner_before_dot(before_word) {
        let (names, units): (&[&str], &[(&str, &str)]) = if probes.iter().any(|p| p == owner) {
            (schema::CONDITION_PROBE_QUANTITIES, schema::PROBE_QUANTITIES)
        } else if drives.iter().any(|d| d == owner) {
            (schema::CONDITION_DRIVE_QUANTITIES, schema::DRIVE_QUANTITIES)
        } else {
            (&[], &[])
        };
        return names
            .iter()
            .map(|q| {
                let unit = units.iter().find(|(n, _)| n == q).map_or("", |(_, u)| *u);
                item(q, CompletionItemKind::PROPERTY, format!("[{unit}]"), None)
            })
            .collect();
    }
    let mut out = Vec::new();
    for p in &probes {
        out.push(item(p, CompletionItemKind::VARIABLE, "probe".into(), None));
    }
    for d in &drives {
        out.push(item(d, CompletionItemKind::VARIABLE, "drive".into(), None));
    }
    out
}

/// In `expect`: aggregates and owners at the start, quantities after a dot.
fn expect_items(model: &Model, before_word: &str) -> Vec<CompletionItem> {
    let (probes, drives) = signal_owners(model);
    if let Some(owner) = owner_before_dot(before_word) {
        let table: &[(&str, &str)] = if probes.iter().any(|p| p == owner) || owner == "belt" {
            schema::PROBE_QUANTITIES
        } else if drives.iter().any(|d| d == owner) {
            schema::DRIVE_QUANTITIES
        } else if owner == "take_up" {
            schema::TAKE_UP_QUANTITIES
        } else {
            &[]
        };
        let mut out: Vec<CompletionItem> = table
            .iter()
            .map(|(q, u)| item(q, CompletionItemKind::PROPERTY, format!("[{u}]"), None))
            .collect();
        // The standard verdicts' values, compared without an aggregate.
        for (_, name, unit, doc) in schema::STANDARD_VALUES.iter().filter(|(o, ..)| *o == owner) {
            if *name == "SEGMENT" {
                for segment in segment_names(model) {
                    out.push(item(
                        &segment,
                        CompletionItemKind::PROPERTY,
                        format!("[{unit}] {doc}"),
                        None,
                    ));
                }
            } else {
                out.push(item(
                    name,
                    CompletionItemKind::PROPERTY,
                    format!("[{unit}] {doc}"),
                    None,
                ));
            }
        }
        return out;
    }
    let mut out: Vec<CompletionItem> = schema::AGGREGATES
        .iter()
        .map(|a| {
            item(
                a,
                CompletionItemKind::FUNCTION,
                "aggregate over the run".into(),
                None,
            )
        })
        .collect();
    for p in &probes {
        out.push(item(p, CompletionItemKind::VARIABLE, "probe".into(), None));
    }
    for d in &drives {
        out.push(item(d, CompletionItemKind::VARIABLE, "drive".into(), None));
    }
    out.push(item(
        "take_up",
        CompletionItemKind::VARIABLE,
        "the take-up".into(),
        None,
    ));
    for owner in schema::STANDARD_OWNERS.iter().filter(|o| **o != "take_up") {
        out.push(item(
            owner,
            CompletionItemKind::VARIABLE,
            "a standard verdict's value (no aggregate)".into(),
            None,
        ));
    }
    out
}

/// The names of the belt's segments in the document, for `sag.SEGMENT`.
fn segment_names(model: &Model) -> Vec<String> {
    let mut out = Vec::new();
    for i in &model.file.items {
        let Item::Block(b) = i else { continue };
        if b.kind.name != "belt" {
            continue;
        }
        for e in &b.entries {
            if let conv_syntax::ast::Entry::Block(s) = e {
                if s.kind.name == "segment" {
                    out.extend(s.labels.first().map(|l| l.text()));
                }
            }
        }
    }
    out
}
