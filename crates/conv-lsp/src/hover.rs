//! Hover: on a field name (its schema entry: type, default, range,
//! meaning), on a value (dimension, SI value, value in the field's display
//! unit), on a `let`, `probe` or template name (definition and value), on a
//! diagnostic code (its `convc explain` entry), and on a place with a
//! diagnostic (the entry of that diagnostic's code).

use crate::context::Context;
use crate::document::Position;
use crate::model::{self, contains, Model};
use crate::values::{si_text, Values};
use conv_sema::eval::Binding;
use conv_sema::schema::{self, FieldSpec, FieldType};
use conv_syntax::ast::{Entry, Expr, ExprKind, Item};
use conv_syntax::Span;

/// Hover text (Markdown) for `pos`.
pub fn hover(cx: &Context<'_>, pos: Position) -> Option<String> {
    let text = cx.document.text();
    let offset = cx.document.offset(pos);
    if let Some(code) = code_at(text, offset) {
        if let Some(entry) = conv_sema::catalog::explain(&code) {
            return Some(entry);
        }
    }
    let model = Model::parse(text);
    let found = name_hover(cx, &model, offset)
        .or_else(|| field_hover(&model, offset))
        .or_else(|| block_hover(&model, offset))
        .or_else(|| value_hover(cx, &model, offset));
    let explained = diagnostic_entries(cx, pos);
    match (found, explained) {
        (Some(f), Some(e)) => Some(format!("{f}\n\n---\n\n{e}")),
        (f, e) => f.or(e),
    }
}

/// A diagnostic code (`conv::units::mismatch`) in the text under `offset`,
/// as comments and `// expect:` lines name them.
fn code_at(text: &str, offset: usize) -> Option<String> {
    let is_code_char = |c: char| c.is_ascii_alphanumeric() || c == '_' || c == ':';
    let start = text[..offset.min(text.len())]
        .rfind(|c: char| !is_code_char(c))
        .map_or(0, |i| i + 1);
    let end = text[start..]
        .find(|c: char| !is_code_char(c))
        .map_or(text.len(), |i| start + i);
    let word = text[start..end].trim_end_matches(':');
    (word.starts_with("conv::") && offset <= end).then(|| word.to_string())
}

/// The catalogue entries of the diagnostics published at `pos`.
fn diagnostic_entries(cx: &Context<'_>, pos: Position) -> Option<String> {
    let p = lsp_types::Position {
        line: pos.line,
        character: pos.character,
    };
    let mut codes: Vec<String> = Vec::new();
    for d in cx.diagnostics {
        if d.range.start <= p && p <= d.range.end {
            if let Some(lsp_types::NumberOrString::String(code)) = &d.code {
                if !codes.contains(code) {
                    codes.push(code.clone());
                }
            }
        }
    }
    let entries: Vec<String> = codes
        .iter()
        .filter_map(|c| conv_sema::catalog::explain(c))
        .collect();
    (!entries.is_empty()).then(|| entries.join("\n\n---\n\n"))
}

fn name_hover(cx: &Context<'_>, model: &Model, offset: usize) -> Option<String> {
    let at_definition = model
        .definitions()
        .into_iter()
        .find(|d| contains(d.name_span, offset))
        .map(|d| (d.name, false));
    let at_use = || {
        model
            .uses()
            .into_iter()
            .find(|u| contains(u.span, offset))
            .map(|u| (u.name, u.from))
    };
    let (name, from) = at_definition.or_else(at_use)?;
    let values = Values::load(cx.uri, cx.document.text(), cx.buffers);
    if from {
        let (file, block) = values.template(&name)?;
        let source = values.loaded.sources.get(*file);
        let body = &source.text[block.span.start as usize..block.span.end as usize];
        return Some(format!(
            "**template** `{name}` (in {})\n\n```conv\ntemplate {name} = {body}\n```",
            source.name
        ));
    }
    if let Some(probe) = model.file.items.iter().find_map(|i| match i {
        Item::Probe(p) if p.name.name == name => Some(p),
        _ => None,
    }) {
        let target =
            &cx.document.text()[probe.target.span.start as usize..probe.target.span.end as usize];
        let quantities: Vec<String> = schema::PROBE_QUANTITIES
            .iter()
            .map(|(q, u)| format!("`{name}.{q}` [{u}]"))
            .collect();
        return Some(format!(
            "**probe** `{name}` = `{target}`\n\nRecords at this place: {}",
            quantities.join(", ")
        ));
    }
    match values.binding(&name)? {
        Binding::Let { file, expr, .. } => {
            let source = values.loaded.sources.get(*file);
            let written = &source.text[expr.span.start as usize..expr.span.end as usize];
            let value = values
                .number_in(*file, expr)
                .map(|q| format!("\n\n= {} ({})", si_text(q), conv_units::describe(q.dim)))
                .unwrap_or_default();
            let place = if *file == values.root {
                String::new()
            } else {
                format!(" (from {})", source.name)
            };
            Some(format!(
                "**let** `{name}`{place}\n\n```conv\nlet {name} = {written}\n```{value}"
            ))
        }
        Binding::Builtin(q) => Some(format!(
            "**built-in** `{name}` = {} ({})",
            si_text(*q),
            conv_units::describe(q.dim)
        )),
        Binding::Field { .. } => None,
    }
}

/// The schema entry of the field whose name is under `offset`.
/// A block's kind word (`when`, `drive`): the block's schema entry, as its
/// section in docs/language.md opens.
fn block_hover(model: &Model, offset: usize) -> Option<String> {
    let (block, spec) = model.enclosing_blocks(offset).pop()?;
    let spec = spec?;
    if !contains(block.kind.span, offset) {
        return None;
    }
    Some(format!(
        "**`{}`** (block)\n\n{}",
        conv_sema::fields::block_title(spec),
        spec.doc
    ))
}

fn field_hover(model: &Model, offset: usize) -> Option<String> {
    let (block, spec) = model.enclosing_blocks(offset).pop()?;
    let spec = spec?;
    block.entries.iter().find_map(|e| match e {
        Entry::Field(f) if contains(f.name.span, offset) => {
            let fs = spec.field(&f.name.name)?;
            Some(field_text(spec, fs))
        }
        _ => None,
    })
}

pub fn type_text(fs: &FieldSpec) -> String {
    match fs.ty {
        FieldType::Quantity(units) => format!("quantity [{}]", units.join(" or ")),
        FieldType::Count => "whole number".into(),
        FieldType::Text => "string".into(),
        FieldType::List(u) => format!("list of [{u}]"),
        FieldType::Location => "place in the belt loop".into(),
        FieldType::DriveName => "name of a drive".into(),
        FieldType::Segments => "list of segment names".into(),
        FieldType::Shaft => "shaft of the drive (motor, reducer_input, pulley)".into(),
        FieldType::Curve => format!(
            "start curve ({})",
            conv_sema::scenario::CurveKind::NAMES.join(", ")
        ),
    }
}

pub fn default_text(fs: &FieldSpec) -> String {
    match fs.default {
        schema::Default::Required => "required".to_string(),
        schema::Default::Optional => "optional".to_string(),
        schema::Default::Value(_, shown) => format!("default {shown}"),
    }
}

fn range_text(fs: &FieldSpec) -> Option<String> {
    let unit = match fs.ty {
        FieldType::Quantity(units) => units[0],
        FieldType::List(u) => u,
        FieldType::Count => "1",
        _ => return None,
    };
    let r = fs.range;
    let low = r.min.map(|m| {
        format!(
            "{} {}",
            if r.min_inclusive { ">=" } else { ">" },
            conv_sema::fields::show(m, unit)
        )
    });
    let high = r.max.map(|m| {
        format!(
            "{} {}",
            if r.max_inclusive { "<=" } else { "<" },
            conv_sema::fields::show(m, unit)
        )
    });
    let parts: Vec<String> = low.into_iter().chain(high).collect();
    (!parts.is_empty()).then(|| parts.join(" and "))
}

fn field_text(spec: &schema::BlockSpec, fs: &FieldSpec) -> String {
    let range = range_text(fs)
        .map(|r| format!(", range {r}"))
        .unwrap_or_default();
    format!(
        "**{}** `{}.{}` - {}, {}{range}\n\n{}",
        fs.name,
        conv_sema::fields::block_title(spec),
        fs.name,
        type_text(fs),
        default_text(fs),
        fs.doc
    )
}

/// The smallest expression under `offset` and the field it is the value
/// of, if any.
fn expr_at(model: &Model, offset: usize) -> Option<(&Expr, Option<&'static FieldSpec>)> {
    let mut best = None;
    for item in &model.file.items {
        match item {
            Item::Let(l) => consider(&l.value, None, offset, &mut best),
            Item::Probe(p) => consider(&p.target, None, offset, &mut best),
            Item::Block(b) => model::block_exprs(b, schema::TOP_LEVEL, &mut |e, fs| {
                consider(e, fs, offset, &mut best)
            }),
            Item::Template(t) => {
                let specs = schema::all_specs();
                model::block_exprs(&t.block, &specs, &mut |e, fs| {
                    consider(e, fs, offset, &mut best)
                })
            }
            Item::Use(_) => {}
        }
    }
    best
}

/// Keeps the smallest expression inside `root` that contains `offset`.
fn consider<'a>(
    root: &'a Expr,
    fs: Option<&'static FieldSpec>,
    offset: usize,
    best: &mut Option<(&'a Expr, Option<&'static FieldSpec>)>,
) {
    model::walk_expr(root, &mut |e| {
        if contains(e.span, offset)
            && best.is_none_or(|(b, _)| span_len(e.span) <= span_len(b.span))
        {
            *best = Some((e, fs));
        }
    });
}

fn span_len(s: Span) -> u32 {
    s.end - s.start
}

fn value_hover(cx: &Context<'_>, model: &Model, offset: usize) -> Option<String> {
    let (expr, fs) = expr_at(model, offset)?;
    if matches!(expr.kind, ExprKind::Str(_)) {
        return None;
    }
    let values = Values::load(cx.uri, cx.document.text(), cx.buffers);
    let q = values.number(expr)?;
    let written = &cx.document.text()[expr.span.start as usize..expr.span.end as usize];
    let mut out = format!(
        "`{written}`: {}\n\nSI: **{}**",
        conv_units::describe(q.dim),
        si_text(q)
    );
    if let Some(FieldType::Quantity(units)) = fs.map(|f| f.ty) {
        let unit = units
            .iter()
            .find(|u| conv_sema::fields::accepts(conv_sema::fields::dim_of(u), q.dim))
            .unwrap_or(&units[0]);
        out.push_str(&format!(
            "\n\nin `{}`'s unit: **{}**",
            fs.map_or("", |f| f.name),
            conv_sema::fields::show(q.value, unit)
        ));
    }
    Some(out)
}
