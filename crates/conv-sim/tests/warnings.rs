//! The run's warnings: a belt that goes into compression is named, with the
//! time and the least tension, and a run that stays in tension has no
//! warning. Before the warning existed the paper run's -2.1 kN in the first
//! shift went unmentioned (issue 7, finding 7).

mod common;

#[test]
fn compression_is_named_with_its_element_time_and_force() {
    let s = common::li2022_scenario();
    let r = conv_sim::simulate(&s, &mut |_| {}).expect("runs");
    let compression: Vec<_> = r
        .summary
        .warnings
        .iter()
        .filter(|w| w.code == conv_sim::codes::SIM_COMPRESSION)
        .collect();
    assert_eq!(compression.len(), 1, "{:?}", r.summary.warnings);
    let w = compression[0];
    // The deepest element of the envelope, found here independently.
    let deepest = r
        .summary
        .envelope
        .iter()
        .min_by(|a, b| a.min.value.total_cmp(&b.min.value))
        .unwrap();
    assert!(deepest.min.value < 0.0);
    assert_eq!(w.place, format!("{} -> {}", deepest.from, deepest.to));
    assert_eq!((w.value, w.time), (deepest.min.value, deepest.min.time));
    assert!(w.message.contains(&w.place) && w.message.contains("compression"));
    // The paper's compression is in the carry strand, between units.
    assert!(w.place.starts_with("carry.unit["), "{}", w.place);
}

#[test]
fn a_belt_in_tension_has_no_warning() {
    let s = common::small_scenario(20.0);
    let r = conv_sim::simulate(&s, &mut |_| {}).expect("runs");
    let least = r
        .summary
        .envelope
        .iter()
        .map(|e| e.min.value)
        .fold(f64::INFINITY, f64::min);
    assert!(least > 0.0, "the small conveyor stays in tension: {least} N");
    assert!(r.summary.warnings.is_empty(), "{:?}", r.summary.warnings);
}
