//! The paper's example as the checker lowers it from
//! `examples/li2022/amt-8-gear.conv`.

mod common;

use std::path::Path;

fn load(name: &str) -> conv_sema::scenario::Scenario {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../examples/li2022")
        .join(name);
    let checked = conv_sema::check_file(&path).expect("example readable");
    checked
        .scenario
        .unwrap_or_else(|| panic!("example does not lower: {:#?}", checked.diagnostics))
}

#[test]
fn amt_8_gear_example_reaches_the_paper_end_state() {
    let s = load("amt-8-gear.conv");
    let r = conv_sim::simulate(&s, &mut |_| {}).expect("runs");
    let last = r.trace.len() - 1;
    let d = &r.trace.drives[0];
    let front = r.trace.probes[0].speed[last];
    assert!((front - 4.32).abs() < 0.01 * 4.32, "final speed {front}");
    let rpm = d.output_speed[last] / common::RPM;
    assert!((rpm - 827.06).abs() < 0.005 * 827.06, "output {rpm} rpm");
    for v in &r.verdicts {
        println!(
            "{} -> {} ({}, value {})",
            v.text, v.passed, v.series, v.value
        );
    }
}
