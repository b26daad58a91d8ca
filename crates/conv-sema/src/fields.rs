//! Reading one block against its schema: unknown, duplicate and missing
//! fields, qualifiers, value kinds, dimensions and ranges. What comes out is a
//! table of checked values; the typed lowering (lower.rs) reads from it.

use crate::codes;
use crate::eval::{dim_words, Evaluator, Value};
use crate::merge::{MBlock, MEntry};
use crate::scenario::{Per, Val};
use crate::schema::{BlockSpec, Default, FieldSpec, FieldType, PerRule};
use crate::suggest;
use conv_syntax::ast::{Expr, ExprKind};
use conv_syntax::{Diagnostic, FileId, Span};
use conv_units::{parse_unit, sig, Dimension};
use std::collections::HashMap;

#[derive(Clone, Debug)]
pub enum FieldVal {
    Num {
        si: f64,
        span: Span,
        per: Option<Per>,
        /// Which of the field's accepted dimensions the value has.
        form: usize,
    },
    Count {
        n: u64,
        span: Span,
    },
    Text {
        text: String,
    },
    List {
        items: Vec<Val>,
        span: Span,
    },
    Loc {
        expr: Expr,
    },
}

pub struct Fields {
    pub spec: &'static BlockSpec,
    pub header: Span,
    values: HashMap<&'static str, FieldVal>,
    spans: HashMap<&'static str, Span>,
}

/// The dimension of a unit expression from the schema (always valid: the
/// schema's own test parses every one).
pub fn dim_of(unit: &str) -> Dimension {
    parse_unit(unit).map(|u| u.dim).unwrap_or(Dimension::NONE)
}

/// `si` shown in `unit` at fixed significant digits: `1485 rpm`, `120 %`.
pub fn show(si: f64, unit: &str) -> String {
    let factor = parse_unit(unit).map(|u| u.factor).unwrap_or(1.0);
    let number = sig(si / factor, 4);
    match unit {
        "1" => number,
        _ => format!("{number} {unit}"),
    }
}

impl Fields {
    pub fn span_of(&self, name: &str) -> Option<Span> {
        self.spans.get(name).copied()
    }

    /// A quantity: written, else the schema default (spanned at the header);
    /// `None` when missing (already reported) or invalid.
    pub fn num(&self, name: &str) -> Option<Val> {
        match self.values.get(name) {
            Some(FieldVal::Num { si, span, .. }) => Some(Val::new(*si, *span)),
            Some(_) => None,
            None => match self.spec.field(name).map(|f| f.default) {
                Some(Default::Value(v, _)) => Some(Val::default_at(v, self.header)),
                _ => None,
            },
        }
    }

    /// The accepted-dimension index of a written quantity (0 = first form).
    pub fn form(&self, name: &str) -> usize {
        match self.values.get(name) {
            Some(FieldVal::Num { form, .. }) => *form,
            _ => 0,
        }
    }

    pub fn per(&self, name: &str) -> Option<Per> {
        match self.values.get(name) {
            Some(FieldVal::Num { per, .. }) => *per,
            _ => None,
        }
    }

    pub fn count(&self, name: &str) -> Option<(u64, Span)> {
        match self.values.get(name) {
            Some(FieldVal::Count { n, span }) => Some((*n, *span)),
            Some(_) => None,
            None => match self.spec.field(name).map(|f| f.default) {
                Some(Default::Value(v, _)) => Some((v as u64, self.header)),
                _ => None,
            },
        }
    }

    pub fn text(&self, name: &str) -> Option<String> {
        match self.values.get(name) {
            Some(FieldVal::Text { text }) => Some(text.clone()),
            _ => None,
        }
    }

    pub fn list(&self, name: &str) -> Option<(Vec<Val>, Span)> {
        match self.values.get(name) {
            Some(FieldVal::List { items, span }) => Some((items.clone(), *span)),
            _ => None,
        }
    }

    pub fn loc(&self, name: &str) -> Option<Expr> {
        match self.values.get(name) {
            Some(FieldVal::Loc { expr }) => Some(expr.clone()),
            _ => None,
        }
    }

    pub fn has(&self, name: &str) -> bool {
        self.values.contains_key(name)
    }
}

/// Checks every field of `block` against `spec` and evaluates it.
pub fn read(
    ev: &mut Evaluator<'_>,
    spec: &'static BlockSpec,
    block: &MBlock,
    path: &str,
) -> Fields {
    let mut fields = Fields {
        spec,
        header: block.header_span,
        values: HashMap::new(),
        spans: HashMap::new(),
    };
    let mut seen: HashMap<String, Span> = HashMap::new();
    for entry in &block.entries {
        let MEntry::Field(file, f) = entry else {
            continue;
        };
        let Some(fs) = spec.field(&f.name.name) else {
            let names: Vec<&str> = spec.fields.iter().map(|x| x.name).collect();
            let mut help = suggest::help_for(&f.name.name, &names, "field");
            let mut fix = suggest::closest(&f.name.name, names.iter().copied());
            if spec.children.iter().any(|c| c.kind == f.name.name) {
                help = format!(
                    "`{}` is a block here: write `{} {{ ... }}`",
                    f.name.name, f.name.name
                );
                fix = None;
            }
            let mut d = Diagnostic::error(
                codes::SCHEMA_UNKNOWN_FIELD,
                format!("unknown field `{}` in `{}`", f.name.name, block_title(spec)),
            )
            .with_primary(f.name.span, "not a field of this block")
            .with_secondary(block.header_span, format!("in this `{}` block", spec.kind))
            .with_help(help);
            if let Some(c) = fix {
                d = d.with_fix(format!("replace with `{c}`"), f.name.span, c);
            }
            ev.diagnostics.push(d);
            continue;
        };
        if let Some(first) = seen.get(&f.name.name) {
            ev.diagnostics.push(
                Diagnostic::error(
                    codes::SCHEMA_DUPLICATE_FIELD,
                    format!("field `{}` is given twice", f.name.name),
                )
                .with_primary(f.name.span, "given again here")
                .with_secondary(*first, "first given here")
                .with_help("remove one of them"),
            );
            continue;
        }
        seen.insert(f.name.name.clone(), f.name.span);
        fields.spans.insert(fs.name, f.span);
        let per = check_qualifier(ev, fs, f);
        let name = format!("{path}.{}", fs.name);
        if let Some(v) = read_value(ev, fs, *file, f, per, &name) {
            fields.values.insert(fs.name, v);
        }
    }
    // A field that means nothing without another of its block is an error
    // without it, rather than silently ignored.
    for fs in spec.fields {
        let Some(span) = fields.spans.get(fs.name).copied() else {
            continue;
        };
        for needed in fs.needs {
            if !seen.contains_key(*needed) {
                let needed_doc = spec.field(needed).map_or("", |n| n.doc);
                ev.diagnostics.push(
                    Diagnostic::error(
                        codes::SCHEMA_MISSING_FIELD,
                        format!("`{}` needs `{needed}` in the same block", fs.name),
                    )
                    .with_primary(span, format!("means nothing without `{needed}`"))
                    .with_secondary(
                        block.header_span,
                        format!("this `{}` has no `{needed}`", spec.kind),
                    )
                    .with_help(format!(
                        "add `{needed} = {}` ({needed_doc}), or remove `{}`",
                        spec.field(needed)
                            .map_or_else(|| "...".to_string(), example_value),
                        fs.name
                    )),
                );
            }
        }
    }
    for fs in spec.fields {
        if fs.default == Default::Required && !seen.contains_key(fs.name) {
            ev.diagnostics.push(
                Diagnostic::error(
                    codes::SCHEMA_MISSING_FIELD,
                    format!("`{}` needs `{}`", block_title(spec), fs.name),
                )
                .with_primary(block.header_span, format!("`{}` is missing", fs.name))
                .with_help(format!(
                    "add `{} = {}` ({})",
                    fs.name,
                    example_value(fs),
                    fs.doc
                )),
            );
        }
    }
    fields
}

pub fn block_title(spec: &BlockSpec) -> String {
    match spec.type_name {
        Some(t) => format!("{} {t}", spec.kind),
        None => spec.kind.to_string(),
    }
}

fn example_value(fs: &FieldSpec) -> String {
    match fs.ty {
        FieldType::Quantity(units) => match units[0] {
            "1" => "...".into(),
            u => format!("... {u}"),
        },
        FieldType::Count => "N".into(),
        FieldType::Text => "\"...\"".into(),
        FieldType::List(_) => "[...]".into(),
        FieldType::Location => "SEGMENT.end".into(),
        FieldType::DriveName => "DRIVE".into(),
        FieldType::Segments => "[SEGMENT, ...]".into(),
        FieldType::Shaft => "pulley".into(),
        FieldType::Curve => "sine".into(),
    }
}

fn check_qualifier(
    ev: &mut Evaluator<'_>,
    fs: &FieldSpec,
    f: &conv_syntax::ast::Field,
) -> Option<Per> {
    match (fs.per, &f.per) {
        (PerRule::None, None) => None,
        (PerRule::None, Some(p)) => {
            ev.diagnostics.push(
                Diagnostic::error(
                    codes::SCHEMA_QUALIFIER,
                    format!("`{}` takes no `per` qualifier", fs.name),
                )
                .with_primary(p.span, "remove this")
                .with_help("only `stiffness` and `damping` of the belt say what they refer to"),
            );
            None
        }
        (PerRule::Required(allowed), None) => {
            ev.diagnostics.push(
                Diagnostic::error(codes::SCHEMA_QUALIFIER, format!("say what `{}` refers to", fs.name))
                    .with_primary(f.value.span, "per loop, per unit or per metre?")
                    .with_help(format!(
                        "write `{} = ... per loop` for the whole loop's spring rate, `per unit` for each element, or `per metre` for EA over one metre; the paper's k_b is ambiguous exactly here (allowed: {})",
                        fs.name,
                        allowed.join(", ")
                    )),
            );
            None
        }
        (PerRule::Required(allowed), Some(p)) => match p.name.as_str() {
            "loop" => Some(Per::Loop),
            "unit" => Some(Per::Unit),
            "metre" | "meter" | "m" => Some(Per::Metre),
            other => {
                ev.diagnostics.push(
                    Diagnostic::error(
                        codes::SCHEMA_QUALIFIER,
                        format!("unknown qualifier `per {other}`"),
                    )
                    .with_primary(p.span, "not a qualifier")
                    .with_help(suggest::help_for(other, allowed, "qualifier")),
                );
                None
            }
        },
    }
}

fn read_value(
    ev: &mut Evaluator<'_>,
    fs: &FieldSpec,
    file: FileId,
    f: &conv_syntax::ast::Field,
    per: Option<Per>,
    name: &str,
) -> Option<FieldVal> {
    // Places, segment and drive names are names of the scenario, not values:
    // the lowering resolves them (`Fields::loc`).
    if matches!(
        fs.ty,
        FieldType::Location
            | FieldType::Segments
            | FieldType::DriveName
            | FieldType::Shaft
            | FieldType::Curve
    ) {
        return Some(FieldVal::Loc {
            expr: f.value.clone(),
        });
    }
    let value = ev.eval_def(name, file, &f.value, f.span, f.value.span)?;
    let span = f.value.span;
    let wrong = |ev: &mut Evaluator<'_>, expected: &str, found: &Value| {
        ev.diagnostics.push(
            Diagnostic::error(
                codes::SCHEMA_WRONG_KIND,
                format!(
                    "`{}` expects {expected}, found {}",
                    fs.name,
                    found.kind_name()
                ),
            )
            .with_primary(span, format!("this is {}", found.kind_name()))
            .with_help(match fs.ty {
                FieldType::List(_) => format!("write a list: `{} = [a, b, c]`", fs.name),
                FieldType::Text => format!("write a string: `{} = \"...\"`", fs.name),
                _ => format!("`{}`: {}", fs.name, fs.doc),
            }),
        );
        None
    };
    match fs.ty {
        FieldType::Quantity(units) => {
            let Value::Num(q) = value else {
                return wrong(ev, "a number", &value);
            };
            let form = match units.iter().position(|u| accepts(dim_of(u), q.dim)) {
                Some(i) => i,
                None => {
                    report_mismatch(ev, fs.name, units, q.dim, span);
                    add_unit_fixes(ev, units, q.dim, &f.value);
                    return None;
                }
            };
            check_range(ev, fs, q.value, units[form], span);
            Some(FieldVal::Num {
                si: q.value,
                span,
                per,
                form,
            })
        }
        FieldType::Count => {
            let Value::Num(q) = value else {
                return wrong(ev, "a whole number", &value);
            };
            // Whether it is whole, first; whether it is in range is the range's business.
            if !q.dim.is_dimensionless() || q.value < 0.0 || q.value.fract() != 0.0 {
                ev.diagnostics.push(
                    Diagnostic::error(
                        codes::SCHEMA_WRONG_KIND,
                        format!("`{}` expects a whole number", fs.name),
                    )
                    .with_primary(span, "not a whole number without unit")
                    .with_help(format!("`{}`: {}", fs.name, fs.doc)),
                );
                return None;
            }
            let in_range = check_range(ev, fs, q.value, "1", span);
            if in_range && q.value > COUNT_MAX {
                ev.diagnostics.push(
                    Diagnostic::error(
                        codes::RANGE_OUT_OF_RANGE,
                        format!(
                            "`{}` must be at most {COUNT_MAX:e}, found {}",
                            fs.name,
                            sig(q.value, 4)
                        ),
                    )
                    .with_primary(span, "out of range")
                    .with_help(format!("`{}`: {}", fs.name, fs.doc)),
                );
                return None;
            }
            Some(FieldVal::Count {
                n: q.value as u64,
                span,
            })
        }
        FieldType::Text => match value {
            Value::Str(text) => Some(FieldVal::Text { text }),
            other => wrong(ev, "a string", &other),
        },
        FieldType::List(unit) => {
            let Value::List(items) = value else {
                return wrong(ev, "a list", &value);
            };
            let expected = dim_of(unit);
            let mut out = Vec::new();
            for (item, item_span) in items {
                let Value::Num(q) = item else {
                    ev.diagnostics.push(
                        Diagnostic::error(
                            codes::SCHEMA_WRONG_KIND,
                            format!("`{}` holds numbers, found {}", fs.name, item.kind_name()),
                        )
                        .with_primary(item_span, "not a number")
                        .with_help(format!("`{}`: {}", fs.name, fs.doc)),
                    );
                    return None;
                };
                if !accepts(expected, q.dim) {
                    report_mismatch(ev, fs.name, &[unit], q.dim, item_span);
                    return None;
                }
                check_range(ev, fs, q.value, unit, item_span);
                out.push(Val::new(q.value, item_span));
            }
            Some(FieldVal::List { items: out, span })
        }
        FieldType::Location
        | FieldType::Segments
        | FieldType::DriveName
        | FieldType::Shaft
        | FieldType::Curve => {
            unreachable!("handled above")
        }
    }
}

/// Whether a value of dimension `found` fits a field expecting `expected`.
/// Radians are dimensionless in SI, so a plain-number field (a ratio) also
/// takes a pure power of angle: `1485 rpm * 0.4 m / (3.15 m/s)` is a ratio.
/// The reverse is not true: where an angle-bearing quantity is expected
/// (rad/s), a plain 1/s (Hz) is refused, because that is the rpm-vs-Hz
/// mistake the angle dimension exists to catch.
pub fn accepts(expected: Dimension, found: Dimension) -> bool {
    if expected == found {
        return true;
    }
    expected.is_dimensionless() && found.eq_ignoring_angle(Dimension::NONE)
}

/// "expected torque [N*m], found force [N]", with the likely fix.
pub fn report_mismatch(
    ev: &mut Evaluator<'_>,
    field: &str,
    units: &[&str],
    found: Dimension,
    span: Span,
) {
    let expected: Vec<String> = units.iter().map(|u| expected_words(u)).collect();
    let expected_text = expected.join(" or ");
    let found_text = if found.is_dimensionless() {
        "a plain number".to_string()
    } else {
        dim_words(found)
    };
    let mut d = Diagnostic::error(
        codes::UNITS_MISMATCH,
        format!("`{field}` expects {expected_text}, found {found_text}"),
    )
    .with_primary(span, format!("this is {found_text}"));
    let first = dim_of(units[0]);
    let help = if found.is_dimensionless() {
        Some(format!("give the unit: e.g. `... {}`", units[0]))
    } else if let Some(h) = units
        .iter()
        .find_map(|u| conv_units::mismatch_hint(dim_of(u), found))
    {
        Some(h)
    } else {
        // Say what is missing as a unit factor, which is what the user has
        // to add or remove ("a factor of 1/s"), when that factor is simple
        // enough to be the likely slip; otherwise just name the unit.
        // Checked: the found unit comes from the user and may have huge exponents.
        let ratio = first.checked_div(found);
        let weight: i64 = ratio.map_or(i64::MAX, |ratio| {
            ratio
                .exponents()
                .iter()
                .map(|e| i64::from(e.num()).abs() * if e.den() == 1 { 1 } else { 2 })
                .sum()
        });
        let ratio = ratio.unwrap_or(Dimension::NONE);
        (weight <= 2).then(|| {
            format!(
                "the value is in {} but `{field}` needs {}: a factor of {} is missing (or extra)",
                conv_units::display_unit(found),
                units[0],
                ratio.base_symbol()
            )
        })
    };
    d = d.with_help(help.unwrap_or_else(|| format!("write the value in {}", units.join(" or "))));
    ev.diagnostics.push(d);
}

/// The machine-readable fixes of the mismatch just reported, when the value
/// is a number as written: a plain number gets the field's unit, and a
/// frequency written for an angular speed (`24.75 Hz`) becomes the same
/// number of revolutions per second, which is what such a value means.
fn add_unit_fixes(ev: &mut Evaluator<'_>, units: &[&str], found: Dimension, value: &Expr) {
    let ExprKind::Number { unit, .. } = &value.peeled().kind else {
        return;
    };
    let Some(d) = ev.diagnostics.last_mut() else {
        return;
    };
    let hz = parse_unit("Hz").map(|u| u.dim).ok();
    let angular_speed = parse_unit("rad/s").map(|u| u.dim).ok();
    match unit {
        None if found.is_dimensionless() => {
            let at = Span {
                start: value.span.end,
                ..value.span
            };
            d.fixes.push(conv_syntax::Fix {
                title: format!("add the unit `{}`", units[0]),
                span: at,
                replacement: format!(" {}", units[0]),
            });
        }
        Some(u) if Some(found) == hz && units.iter().any(|x| Some(dim_of(x)) == angular_speed) => {
            d.fixes.push(conv_syntax::Fix {
                title: "write the speed in `rev/s`".to_string(),
                span: u.span,
                replacement: "rev/s".to_string(),
            });
        }
        _ => {}
    }
}

fn expected_words(unit: &str) -> String {
    let dim = dim_of(unit);
    if dim.is_dimensionless() {
        return "a plain number".into();
    }
    let name = conv_units::dimension_name(dim).unwrap_or("a quantity");
    format!("{name} [{unit}]")
}

/// The largest whole number any count field holds, whatever its range.
const COUNT_MAX: f64 = 1e9;

/// Reports `v` outside the field's range; true when it is inside.
fn check_range(ev: &mut Evaluator<'_>, fs: &FieldSpec, v: f64, unit: &str, span: Span) -> bool {
    let r = fs.range;
    if r.contains(v) {
        check_plausible(ev, fs, v, unit, span);
        return true;
    }
    let bound = if r
        .min
        .is_some_and(|m| if r.min_inclusive { v < m } else { v <= m })
    {
        let m = r.min.unwrap_or(0.0);
        match (m == 0.0, r.min_inclusive) {
            (true, true) => "must not be negative".to_string(),
            (true, false) => "must be positive".to_string(),
            (false, true) => format!("must be at least {}", show(m, unit)),
            (false, false) => format!("must be above {}", show(m, unit)),
        }
    } else {
        let m = r.max.unwrap_or(0.0);
        if r.max_inclusive {
            format!("must be at most {}", show(m, unit))
        } else {
            format!("must be below {}", show(m, unit))
        }
    };
    ev.diagnostics.push(
        Diagnostic::error(
            codes::RANGE_OUT_OF_RANGE,
            format!("`{}` {bound}, found {}", fs.name, show(v, unit)),
        )
        .with_primary(span, "out of range")
        .with_help(format!("`{}`: {}", fs.name, fs.doc)),
    );
    false
}

/// A value inside the field's range but outside where belt conveyors have
/// it: a warning, since it is more often a unit slip (mm for m) than a
/// design, and the model would otherwise run it without a word.
fn check_plausible(ev: &mut Evaluator<'_>, fs: &FieldSpec, v: f64, unit: &str, span: Span) {
    let Some(p) = fs.plausible else {
        return;
    };
    if p.contains(v) {
        return;
    }
    let (low, high) = (
        p.min.unwrap_or(f64::NEG_INFINITY),
        p.max.unwrap_or(f64::INFINITY),
    );
    let side = if v < low { "below" } else { "above" };
    ev.diagnostics.push(
        Diagnostic::warning(
            codes::RANGE_IMPLAUSIBLE,
            format!(
                "`{}` is {}, {side} the plausible {} to {}",
                fs.name,
                show(v, unit),
                show(low, unit),
                show(high, unit)
            ),
        )
        .with_primary(
            span,
            format!("{side} {}", show(if v < low { low } else { high }, unit)),
        )
        .with_help(format!(
            "check the value and its unit (`{}`: {}); the simulator would run it as written",
            fs.name, fs.doc
        )),
    );
}
