//! Parser tests: what each construct becomes, and that syntax errors are
//! reported in words at the right place while the rest of the file survives.

use conv_syntax::ast::*;
use conv_syntax::{parse, FileId};

fn parse_ok(text: &str) -> File {
    let parsed = parse(FileId(0), text);
    assert!(
        parsed.diagnostics.is_empty(),
        "unexpected diagnostics: {:#?}",
        parsed.diagnostics
    );
    parsed.file
}

fn first_block(file: &File) -> &Block {
    file.items
        .iter()
        .find_map(|i| match i {
            Item::Block(b) => Some(b),
            _ => None,
        })
        .expect("a block")
}

fn field<'a>(block: &'a Block, name: &str) -> &'a Field {
    block
        .entries
        .iter()
        .find_map(|e| match e {
            Entry::Field(f) if f.name.name == name => Some(f),
            _ => None,
        })
        .unwrap_or_else(|| panic!("field {name}"))
}

#[test]
fn the_design_sketch_parses() {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../../shared/design/language-sketch.conv"
    ));
    // The sketch lives beside the checkout; a bare clone without it skips nothing
    // else, so only parse it when present.
    if let Ok(text) = text {
        let file = parse_ok(&text);
        assert!(file.items.len() >= 10);
    }
}

#[test]
fn fields_on_one_line_split_where_the_next_name_starts() {
    let file = parse_ok("reducer { ratio = 10   inertia = 31.5 kg*m^2   efficiency = 100 % }");
    let b = first_block(&file);
    assert_eq!(b.entries.len(), 3);
    match &field(b, "ratio").value.kind {
        ExprKind::Number { value, unit, .. } => {
            assert_eq!(*value, 10.0);
            assert!(unit.is_none());
        }
        other => panic!("{other:?}"),
    }
    match &field(b, "inertia").value.kind {
        ExprKind::Number { unit: Some(u), .. } => assert_eq!(u.text, "kg*m^2"),
        other => panic!("{other:?}"),
    }
    match &field(b, "efficiency").value.kind {
        ExprKind::Number { unit: Some(u), .. } => assert_eq!(u.text, "%"),
        other => panic!("{other:?}"),
    }
}

#[test]
fn a_unit_never_crosses_a_line_break() {
    let file =
        parse_ok("belt {\n  segment carry { units = 10\n  }\n  pulley tail { mass = 2632 kg }\n}");
    let b = first_block(&file);
    assert_eq!(b.entries.len(), 2);
}

#[test]
fn per_qualifier_is_not_a_unit() {
    let file = parse_ok("belt { stiffness = 81250 N/m per loop }");
    let f = field(first_block(&file), "stiffness");
    assert_eq!(f.per.as_ref().map(|p| p.name.as_str()), Some("loop"));
    match &f.value.kind {
        ExprKind::Number { unit: Some(u), .. } => assert_eq!(u.text, "N/m"),
        other => panic!("{other:?}"),
    }
}

#[test]
fn operators_bind_as_in_mathematics() {
    let file = parse_ok("let x = 1 + 2 * 3 ^ 2 ^ 2 - -4 m");
    let Item::Let(l) = &file.items[0] else {
        panic!()
    };
    // ((1 + (2 * (3 ^ (2 ^ 2)))) - (-(4 m)))
    let ExprKind::Binary {
        op: BinOp::Sub,
        lhs,
        rhs,
        ..
    } = &l.value.kind
    else {
        panic!("{:?}", l.value)
    };
    assert!(matches!(rhs.kind, ExprKind::Neg(_)));
    let ExprKind::Binary {
        op: BinOp::Add,
        rhs: mul,
        ..
    } = &lhs.kind
    else {
        panic!()
    };
    let ExprKind::Binary {
        op: BinOp::Mul,
        rhs: pow,
        ..
    } = &mul.kind
    else {
        panic!()
    };
    let ExprKind::Binary {
        op: BinOp::Pow,
        rhs: inner,
        ..
    } = &pow.kind
    else {
        panic!()
    };
    assert!(matches!(
        inner.kind,
        ExprKind::Binary { op: BinOp::Pow, .. }
    ));
}

#[test]
fn a_unit_binds_tighter_than_spaced_operators() {
    let file = parse_ok("let x = 2 m * y\nlet z = 3 m/s^2");
    let Item::Let(l) = &file.items[0] else {
        panic!()
    };
    assert!(matches!(
        l.value.kind,
        ExprKind::Binary { op: BinOp::Mul, .. }
    ));
    let Item::Let(l) = &file.items[1] else {
        panic!()
    };
    match &l.value.kind {
        ExprKind::Number { unit: Some(u), .. } => assert_eq!(u.text, "m/s^2"),
        other => panic!("{other:?}"),
    }
}

#[test]
fn expectations_with_tolerances() {
    let file = parse_ok(
        "expect {\n max(belt.acceleration) <= 0.3 m/s^2\n final(front.speed) == 4.32 m/s +- 1 %\n}",
    );
    let b = first_block(&file);
    let Entry::Assert(a) = &b.entries[1] else {
        panic!()
    };
    assert_eq!(a.compare, Compare::Eq);
    assert!(a.tolerance.is_some());
    assert!(matches!(a.rhs.kind, ExprKind::Number { .. }));
}

#[test]
fn uses_labels_templates_and_probes() {
    let file = parse_ok(
        "use std::motors::ie3_300kw\nuse \"site.conv\"\ntemplate t = gearbox amt { gears = [3, 2, 1] }\nprobe front = carry.unit[1]\nstart segmented { gear 1 { ramp = 4 s } }\nmotor induction from ie3_300kw { }",
    );
    assert!(
        matches!(&file.items[0], Item::Use(UseDecl { source: UseSource::Module(p), .. }) if p.len() == 3)
    );
    assert!(matches!(
        &file.items[1],
        Item::Use(UseDecl {
            source: UseSource::File { name: None, .. },
            ..
        })
    ));
    assert!(matches!(&file.items[2], Item::Template(_)));
    let Item::Probe(p) = &file.items[3] else {
        panic!()
    };
    assert!(matches!(&p.target.kind, ExprKind::Path { rest, .. } if rest.len() == 2));
    let Item::Block(b) = &file.items[4] else {
        panic!()
    };
    let Entry::Block(g) = &b.entries[0] else {
        panic!()
    };
    assert_eq!(g.labels[0].kind, LabelKind::Int(1));
    let Item::Block(m) = &file.items[5] else {
        panic!()
    };
    assert_eq!(m.from.as_ref().map(|f| f.name.as_str()), Some("ie3_300kw"));
}

#[test]
fn spans_are_byte_offsets_even_after_non_ascii_text() {
    let text = "// Förderband – Antrieb\nlet größe = 5 kN";
    let file = parse_ok(text);
    let Item::Let(l) = &file.items[0] else {
        panic!()
    };
    assert_eq!(&text[l.name.span.range()], "größe");
    assert_eq!(&text[l.value.span.range()], "5 kN");
}

#[test]
fn comments_nest_and_are_skipped() {
    let file = parse_ok("/* a /* nested */ comment */ let a = 1 // tail\n");
    assert_eq!(file.items.len(), 1);
}

#[test]
fn one_bad_item_does_not_hide_the_others() {
    let text = "let a = \nlet b = 2 m\nbelt { stiffness: 5 }\nlet c = 3 s\n";
    let parsed = parse(FileId(0), text);
    assert_eq!(parsed.diagnostics.len(), 2, "{:#?}", parsed.diagnostics);
    let names: Vec<_> = parsed
        .file
        .items
        .iter()
        .filter_map(|i| match i {
            Item::Let(l) => Some(l.name.name.clone()),
            _ => None,
        })
        .collect();
    assert_eq!(names, ["b", "c"]);
    let colon = &parsed.diagnostics[1];
    assert_eq!(colon.code, "conv::syntax::unexpected");
    assert_eq!(&text[colon.primary_span().unwrap().range()], ":");
    assert!(colon.help.as_deref().unwrap().contains("name = value"));
}

#[test]
fn unterminated_things_get_their_own_codes() {
    let p = parse(FileId(0), "scenario \"abc {\n}");
    assert_eq!(p.diagnostics[0].code, "conv::syntax::unterminated_string");
    let p = parse(FileId(0), "belt {\n segment carry { units = 3 }\n");
    assert_eq!(p.diagnostics[0].code, "conv::syntax::unclosed_block");
    let p = parse(FileId(0), "let a = 1 /* open");
    assert_eq!(p.diagnostics[0].code, "conv::syntax::unterminated_comment");
}

#[test]
fn spans_end_at_the_last_token_not_at_a_trailing_comment() {
    let text = "probe front = carry.unit[1]   // the front\nbelt { stiffness = 5 N/m per loop   // whole loop\n}";
    let file = parse_ok(text);
    let Item::Probe(p) = &file.items[0] else {
        panic!()
    };
    assert_eq!(&text[p.target.span.range()], "carry.unit[1]");
    assert_eq!(&text[p.span.range()], "probe front = carry.unit[1]");
    let f = field(first_block(&file), "stiffness");
    assert_eq!(&text[f.span.range()], "stiffness = 5 N/m per loop");
}
