//! Hover on a field name: its dimension, default and meaning from the
//! schema.

use crate::document::{Document, Position};
use conv_syntax::ast::{Block, Entry, Item};

/// Hover text for the field name under `pos`.
pub fn hover(doc: &Document, pos: Position) -> Option<String> {
    let offset = doc.offset(pos);
    let parsed = conv_syntax::parse(conv_syntax::FileId(0), doc.text());
    for item in &parsed.file.items {
        let block = match item {
            Item::Block(b) => b,
            Item::Template(t) => &t.block,
            _ => continue,
        };
        if let Some(h) = hover_in(block, conv_sema::schema::TOP_LEVEL, offset) {
            return Some(h);
        }
    }
    None
}

fn hover_in(
    block: &Block,
    specs: &[&'static conv_sema::schema::BlockSpec],
    offset: usize,
) -> Option<String> {
    if !(block.span.start as usize <= offset && offset <= block.span.end as usize) {
        return None;
    }
    let type_label = block.labels.first().map(|l| l.text());
    let spec = specs
        .iter()
        .copied()
        .filter(|s| s.kind == block.kind.name)
        .find(|s| s.type_name.is_none() || s.type_name.map(str::to_string) == type_label)?;
    for entry in &block.entries {
        match entry {
            Entry::Block(child) => {
                if let Some(h) = hover_in(child, spec.children, offset) {
                    return Some(h);
                }
            }
            Entry::Field(f)
                if (f.name.span.start as usize..=f.name.span.end as usize).contains(&offset) =>
            {
                let fs = spec.field(&f.name.name)?;
                let ty = match fs.ty {
                    conv_sema::schema::FieldType::Quantity(units) => {
                        format!("quantity [{}]", units.join(" or "))
                    }
                    conv_sema::schema::FieldType::Count => "whole number".into(),
                    conv_sema::schema::FieldType::Text => "string".into(),
                    conv_sema::schema::FieldType::List(u) => format!("list of [{u}]"),
                    conv_sema::schema::FieldType::Location => "place in the belt loop".into(),
                };
                let default = match fs.default {
                    conv_sema::schema::Default::Required => "required".to_string(),
                    conv_sema::schema::Default::Optional => "optional".to_string(),
                    conv_sema::schema::Default::Value(_, shown) => format!("default {shown}"),
                };
                return Some(format!(
                    "**{}** `{}.{}` - {ty}, {default}\n\n{}",
                    fs.name,
                    conv_sema::fields::block_title(spec),
                    fs.name,
                    fs.doc
                ));
            }
            _ => {}
        }
    }
    None
}
