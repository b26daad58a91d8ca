//! The schema table is data: these tests keep it self-consistent.

use conv_sema::schema::{
    all_specs, Default, FieldType, DRIVE_QUANTITIES, PROBE_QUANTITIES, TAKE_UP_QUANTITIES,
};
use conv_units::parse_unit;

#[test]
fn every_unit_in_the_schema_parses() {
    for spec in all_specs() {
        for f in spec.fields {
            let units: Vec<&str> = match f.ty {
                FieldType::Quantity(u) => u.to_vec(),
                FieldType::List(u) => vec![u],
                _ => vec![],
            };
            for u in units {
                assert!(
                    parse_unit(u).is_ok(),
                    "{}.{}: unit `{u}`",
                    spec.kind,
                    f.name
                );
            }
        }
    }
    for (name, u) in PROBE_QUANTITIES
        .iter()
        .chain(DRIVE_QUANTITIES)
        .chain(TAKE_UP_QUANTITIES)
    {
        assert!(parse_unit(u).is_ok(), "{name}: unit `{u}`");
    }
}

#[test]
fn defaults_lie_inside_their_ranges() {
    for spec in all_specs() {
        for f in spec.fields {
            if let Default::Value(v, shown) = f.default {
                assert!(
                    f.range.contains(v),
                    "{}.{} default {shown} outside its range",
                    spec.kind,
                    f.name
                );
            }
        }
    }
}

#[test]
fn field_names_are_unique_per_block_and_documented() {
    for spec in all_specs() {
        for (i, f) in spec.fields.iter().enumerate() {
            assert!(!f.doc.is_empty(), "{}.{} has no doc", spec.kind, f.name);
            assert!(
                spec.fields[i + 1..].iter().all(|g| g.name != f.name),
                "{}.{} twice",
                spec.kind,
                f.name
            );
        }
        assert!(!spec.doc.is_empty(), "{} has no doc", spec.kind);
    }
}

#[test]
fn every_stdlib_module_parses_cleanly() {
    for (name, text) in conv_sema::loader::STDLIB {
        let parsed = conv_syntax::parse(conv_syntax::FileId(0), text);
        assert!(
            parsed.diagnostics.is_empty(),
            "std::{name}: {:?}",
            parsed.diagnostics
        );
    }
}

#[test]
fn every_needed_field_exists_and_plausible_ranges_lie_inside_the_range() {
    for spec in all_specs() {
        for f in spec.fields {
            for needed in f.needs {
                assert!(
                    spec.field(needed).is_some() && *needed != f.name,
                    "{}.{} needs `{needed}`, which is not another field of the block",
                    spec.kind,
                    f.name
                );
            }
            if let Some(p) = f.plausible {
                for bound in [p.min, p.max].into_iter().flatten() {
                    assert!(
                        f.range.contains(bound),
                        "{}.{}: plausible bound {bound} outside the range",
                        spec.kind,
                        f.name
                    );
                }
            }
        }
    }
}
