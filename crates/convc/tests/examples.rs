//! Every shipped example checks as its comments say it does.

use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn codes(rel: &str) -> (Vec<&'static str>, Vec<&'static str>) {
    let report = convc::check_path(&root().join(rel)).expect("example is readable");
    let errors = report
        .diagnostics
        .iter()
        .filter(|d| d.is_error())
        .map(|d| d.code)
        .collect();
    let warnings = report
        .diagnostics
        .iter()
        .filter(|d| !d.is_error())
        .map(|d| d.code)
        .collect();
    (errors, warnings)
}

#[test]
fn the_paper_as_printed_is_rejected_for_slip_and_drag_only() {
    let (errors, warnings) = codes("examples/li2022/as-printed.conv");
    // The slip is a warning (the simulator models it); the drag an error.
    assert!(
        warnings.contains(&"conv::design::pulley_slip"),
        "{warnings:?}"
    );
    assert!(
        errors.contains(&"conv::design::implausible_drag"),
        "{errors:?}"
    );
    // The drag also leaves the motor short of torque: the same finding seen
    // from the motor's side. Nothing else may fire.
    for code in &errors {
        assert!(
            [
                "conv::design::implausible_drag",
                "conv::design::breakdown_torque"
            ]
            .contains(code),
            "spurious {code}"
        );
    }
    assert!(
        warnings
            .iter()
            .all(|w| ["conv::design::belt_waves", "conv::design::pulley_slip"].contains(w)),
        "{warnings:?}"
    );
}

#[test]
fn the_reproduction_checks_clean_apart_from_the_explained_warnings() {
    // The belt's waves (its ramps are shorter than three periods of the
    // lowest mode) and what they do to the pulley's grip: the ringing mode
    // asks 1.74 times the belt's inertia of the pulley in gear 1, more than
    // mu = 0.45 holds, and the run slips (the example's header).
    let (errors, warnings) = codes("examples/li2022/amt-8-gear.conv");
    assert!(errors.is_empty(), "{errors:?}");
    assert_eq!(
        warnings,
        ["conv::design::pulley_slip", "conv::design::belt_waves"]
    );
}

#[test]
fn rubber_lagging_slips() {
    // The slip is predicted as a warning and simulated: the scenario runs.
    let (errors, warnings) = codes("examples/variants/rubber-lagging.conv");
    assert!(errors.is_empty(), "{errors:?}");
    assert!(
        warnings.contains(&"conv::design::pulley_slip"),
        "{warnings:?}"
    );
}

#[test]
fn the_other_examples_are_clean() {
    for rel in [
        "examples/vfd-sine/vfd-sine.conv",
        "examples/incline-trapezoid/incline-trapezoid.conv",
        "examples/overland/overland-3km.conv",
        "examples/two-drives/head-tail.conv",
        "examples/two-drives/head-tail-amt.conv",
        "examples/two-drives/tail-trip.conv",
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
    ] {
        let (errors, warnings) = codes(rel);
        assert!(
            errors.is_empty() && warnings.is_empty(),
            "{rel}: {errors:?} {warnings:?}"
        );
    }
}
