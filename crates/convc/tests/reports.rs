//! The text and JSON reports of every shipped example that simulates, as a
//! reviewer reads them. Numbers are printed at fixed significant digits by the
//! report; the solver's counters are left out because they describe the
//! integrator's path, not the conveyor, and need not be identical on every
//! machine.

use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// The examples that check without errors and therefore simulate.
const SIMULATED: &[&str] = &[
    "examples/li2022/amt-8-gear.conv",
    "examples/variants/stiff-belt.conv",
    "examples/variants/rubber-lagging.conv",
    "examples/vfd-sine/vfd-sine.conv",
    "examples/incline-trapezoid/incline-trapezoid.conv",
    "examples/variants/short-take-up.conv",
    "examples/two-drives/head-tail.conv",
    "examples/two-drives/head-tail-amt.conv",
    "examples/two-drives/tail-trip.conv",
    "examples/variants/winch-take-up.conv",
    "examples/stops/coast-stop.conv",
    "examples/stops/emergency-stop.conv",
    "examples/stops/emergency-stop-3km.conv",
    "examples/stops/incline-holdback.conv",
    "examples/stops/incline-runback.conv",
    "examples/stops/power-failure-during-start.conv",
    "examples/stops/power-failure-at-speed.conv",
    "examples/stops/downhill-brake.conv",
    "examples/stops/ramp-stop.conv",
    "examples/stops/downhill-ramp-stop.conv",
];

fn without_solver_text(text: &str) -> String {
    let mut out = Vec::new();
    let mut skipping = false;
    for line in text.lines() {
        if line == "Solver" {
            skipping = true;
            continue;
        }
        if skipping {
            // The section ends at the next heading (a line followed by an
            // underline) or a blank line after its body.
            if line.is_empty() {
                skipping = false;
            }
            continue;
        }
        out.push(line);
    }
    out.join("\n")
}

fn without_solver_json(v: &mut serde_json::Value) {
    match v {
        serde_json::Value::Object(map) => {
            map.remove("solver");
            map.remove("stats");
            for value in map.values_mut() {
                without_solver_json(value);
            }
        }
        serde_json::Value::Array(items) => items.iter_mut().for_each(without_solver_json),
        _ => {}
    }
}

/// The documented schema of summary.json (docs/schemas/summary.schema.json).
fn summary_validator() -> jsonschema::Validator {
    let path = root().join("docs/schemas/summary.schema.json");
    let schema: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(path).expect("the schema exists"))
            .expect("the schema is JSON");
    jsonschema::options()
        .with_draft(jsonschema::Draft::Draft202012)
        .should_validate_formats(true)
        .build(&schema)
        .expect("the summary schema compiles")
}

fn schema_errors(validator: &jsonschema::Validator, summary: &serde_json::Value) -> Vec<String> {
    validator
        .iter_errors(summary)
        .map(|e| format!("{e} at {}", e.instance_path))
        .collect()
}

/// What the program wrote is what the schema documents, field by field
/// (every object of the schema forbids undocumented fields); and the
/// schema is strict enough to notice a field gone or added.
fn summary_matches_its_schema(rel: &str, path: &Path) {
    let validator = summary_validator();
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(path).expect("summary.json written"))
            .expect("summary.json is JSON");
    let errors = schema_errors(&validator, &summary);
    assert!(
        errors.is_empty(),
        "{rel}: summary.json against its schema:\n{}",
        errors.join("\n")
    );
    assert_eq!(
        summary["schema_version"],
        conv_sim::summary::SUMMARY_SCHEMA_VERSION
    );

    let mut without_unit = summary.clone();
    without_unit["verdicts"][0]
        .as_object_mut()
        .expect("a verdict")
        .remove("unit");
    assert!(
        !schema_errors(&validator, &without_unit).is_empty(),
        "{rel}: a verdict without its unit passed"
    );
    let mut undocumented = summary.clone();
    undocumented["gears"][0]["undocumented"] = serde_json::json!(1.0);
    assert!(
        !schema_errors(&validator, &undocumented).is_empty(),
        "{rel}: an undocumented field passed"
    );
}

/// The report shows only what the drive has: a VFD start has no gears, no
/// AMT and no clutch (before, its report had a "Gears" table with an "AMT
/// output" column and "clutch heat 0"); and no table is wider than nine
/// columns whatever the number of probes (before, the per-gear table had
/// 5 + 5 per probe + 4 columns and ran off the page).
fn report_fits_the_drive(
    rel: &str,
    scenario: &conv_sema::scenario::Scenario,
    built: &conv_report::Report,
) {
    let text = conv_report::text::render_text(built);
    let drive = &scenario.drives[0];
    if drive.gearbox.is_none() {
        for word in ["Gears", "gear ", "AMT", "shift"] {
            assert!(
                !text.contains(word),
                "{rel}: `{word}` in a report without a gearbox:\n{text}"
            );
        }
    } else {
        assert!(text.contains("AMT output"), "{rel}");
    }
    if drive.clutch.is_none() {
        assert!(
            !text.contains("clutch"),
            "{rel}: a clutch in a report without one:\n{text}"
        );
    }
    for section in conv_report::text::sections(built) {
        for table in &section.tables {
            assert!(
                table.header.len() <= 9,
                "{rel}: section `{}` has a table of {} columns",
                section.id,
                table.header.len()
            );
        }
    }
}

#[test]
fn reports_of_every_simulated_example() {
    for rel in SIMULATED {
        let report = convc::check_path(&root().join(rel)).expect("readable");
        assert_eq!(report.errors(), 0, "{rel}: {:#?}", report.diagnostics);
        let scenario = report.scenario.expect("a scenario");
        let result = conv_sim::simulate(&scenario, &mut |_| {}).expect("the example simulates");
        let dir = tempfile::tempdir().expect("temp dir");
        conv_sim::write_outputs(&result, &scenario, dir.path()).expect("outputs written");
        summary_matches_its_schema(rel, &dir.path().join("summary.json"));
        let run = conv_report::load(dir.path()).expect("run dir loads");
        let built = conv_report::build(&run, None);
        let name = scenario.name.clone();
        report_fits_the_drive(rel, &scenario, &built);
        insta::assert_snapshot!(
            format!("{name}.text"),
            without_solver_text(&conv_report::text::render_text(&built))
        );
        let mut json: serde_json::Value =
            serde_json::from_str(&conv_report::report::render_json(&built))
                .expect("report JSON parses");
        without_solver_json(&mut json);
        insta::assert_json_snapshot!(format!("{name}.json"), json);
    }
}
