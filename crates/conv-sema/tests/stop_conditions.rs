//! Stops on a condition (`stop coast { when { front.speed >= 4 m/s } }`):
//! what the checker makes of the `when` block - the signal and limit an
//! expectation's lowering gives, in SI - and every way it refuses one, with
//! its code. The expected numbers are unit conversions done by hand.

use conv_sema::scenario::*;
use conv_sema::timeline::Timeline;
use conv_sema::{check_source, Checked, RealFs};
use conv_syntax::SourceFile;

const BASE: &str = r#"
scenario "t" { title = "test" }
drive head {
    motor induction { synchronous_speed = 1500 rpm  rated_speed = 1485 rpm  breakdown_torque = 4.45667 kN*m  critical_slip = 4.16 % }
    clutch torque_controlled { capacity = 4000 N*m }
    gearbox amt { input_inertia = 0.135 kg*m^2  output_inertia = 10 kg*m^2  gears = [3, 2, 1]  shift { release = 150 ms } }
    reducer { ratio = 10 }
    pulley { radius = 500 mm  friction = 0.45 }
}
belt {
    segment carry { mass = 40 kg/m  load = 2 t  length = 1 km  units = 4 }
    pulley tail { mass = 100 kg }
    segment return { mass = 1000 kg  units = 2 }
    stiffness = 1e6 N/m per unit
    damping = 100 N*s/m per loop
    resistance = 10 kN
}
take_up gravity { force = 20 kN  mass = 1 t  at = return.end }
start segmented { gear 1 { ramp = 4 s  hold = 5 s }  gear 2 { ramp = 4 s  hold = 3 s } }
STOP
simulate { until = end_of_start + 60 s }
probe front = carry.unit[1]
"#;

fn check(stop: &str) -> Checked {
    let text = BASE.replace("STOP", stop);
    check_source(SourceFile::new("t.conv", None, &text), &RealFs)
}

/// The codes of the file's diagnostics.
fn codes(stop: &str) -> Vec<&'static str> {
    let c = check(stop);
    assert!(c.scenario.is_none() || c.diagnostics.iter().all(|d| !d.is_error()));
    c.diagnostics.iter().map(|d| d.code).collect()
}

#[test]
fn a_speed_condition_lowers_to_the_probe_and_its_si_limit() {
    let c = check("stop coast { when { front.speed >= 90 m/min } }");
    assert!(c.diagnostics.is_empty(), "{:#?}", c.diagnostics);
    let s = c.scenario.expect("a scenario");
    let stop = s.stop.as_ref().expect("a stop");
    assert!(stop.at().is_none());
    let condition = stop.trigger.condition().expect("a condition");
    assert_eq!(
        condition.signal,
        ConditionSignal::Probe {
            probe: 0,
            quantity: ProbeQuantity::Speed
        }
    );
    // 90 m/min = 1.5 m/s.
    assert!((condition.value.si - 1.5).abs() < 1e-12);
    assert!(condition.rising());
    assert_eq!(condition.text, "front.speed >= 90 m/min");
}

#[test]
fn a_drive_speed_condition_lowers_in_rad_per_s() {
    let s = check("stop brake { when { head.output_speed >= 60 rpm }  torque = 5 kN*m }")
        .scenario
        .expect("a scenario");
    let condition = s
        .stop
        .as_ref()
        .unwrap()
        .trigger
        .condition()
        .unwrap()
        .clone();
    assert_eq!(
        condition.signal,
        ConditionSignal::Drive {
            drive: 0,
            quantity: DriveQuantity::OutputSpeed
        }
    );
    // 60 rpm = 2 pi rad/s.
    assert!((condition.value.si - 2.0 * std::f64::consts::PI).abs() < 1e-12);
}

#[test]
fn the_planned_timeline_of_a_stop_on_a_condition_keeps_the_whole_start() {
    let s = check("stop coast { when { front.speed >= 1 m/s } }")
        .scenario
        .expect("a scenario");
    let timeline = Timeline::of(&s).expect("plans");
    // Every step may begin: nothing is cut before the run finds the time.
    assert_eq!(timeline.interrupted_at, None);
    assert_eq!(timeline.steps_begun().len(), 2);
    assert_eq!(timeline.stop, None);
    assert_eq!(timeline.pending_stop, Some(StopKind::Coast));
    // Fired at 6 s (gear 2's shift is at 9 s) it is the timeline of a stop
    // written `at = 6 s`: the start cut there, one step begun.
    let stop = s.stop.as_ref().unwrap().fired_at(6.0);
    assert_eq!(stop.at().map(|v| v.si), Some(6.0));
    let fired = Timeline::of(&Scenario {
        stop: Some(stop),
        ..s.clone()
    })
    .expect("plans");
    assert_eq!(fired.interrupted_at, Some(6.0));
    assert_eq!(fired.steps_begun().len(), 1);
    assert_eq!(fired.stop.map(|t| t.at), Some(6.0));
    assert_eq!(fired.pending_stop, None);
}

#[test]
fn at_and_when_together_or_neither_are_refused() {
    assert_eq!(
        codes("stop coast { at = 5 s  when { front.speed >= 1 m/s } }"),
        ["conv::schema::conflict"]
    );
    assert_eq!(codes("stop coast { }"), ["conv::schema::missing_field"]);
    assert_eq!(
        codes("stop brake { torque = 5 kN*m }"),
        ["conv::schema::missing_field"]
    );
}

#[test]
fn a_condition_is_one_comparison_without_aggregate_tolerance_or_equality() {
    let form = ["conv::expect::form"];
    assert_eq!(codes("stop coast { when { } }"), form);
    assert_eq!(
        codes("stop coast { when { front.speed >= 1 m/s  front.position >= 2 m } }"),
        form
    );
    assert_eq!(
        codes("stop coast { when { max(front.speed) >= 1 m/s } }"),
        form
    );
    assert_eq!(codes("stop coast { when { front.speed == 1 m/s } }"), form);
    assert_eq!(
        codes("stop coast { when { front.speed >= 1 m/s +- 1 % } }"),
        form
    );
}

#[test]
fn a_condition_names_a_signal_of_one_place_in_its_dimension() {
    // A misspelt probe: the expectations' did-you-mean.
    let c = check("stop coast { when { fornt.speed >= 1 m/s } }");
    let d = &c.diagnostics[0];
    assert_eq!(d.code, "conv::expect::signal");
    assert!(d.help.as_deref().unwrap_or("").contains("front"), "{d:#?}");
    // A misspelt quantity.
    assert_eq!(
        codes("stop coast { when { front.sped >= 1 m/s } }"),
        ["conv::expect::signal"]
    );
    // Not a function of the state at one place.
    for signal in ["front.acceleration", "belt.speed", "carry.speed"] {
        let unit = if signal.ends_with("acceleration") {
            "m/s^2"
        } else {
            "m/s"
        };
        assert_eq!(
            codes(&format!("stop coast {{ when {{ {signal} >= 1 {unit} }} }}")),
            ["conv::expect::signal"],
            "{signal}"
        );
    }
    // The limit in the signal's dimension.
    assert_eq!(
        codes("stop coast { when { front.speed >= 1 m } }"),
        ["conv::units::mismatch"]
    );
}

#[test]
fn a_rising_condition_that_holds_with_the_belt_at_rest_is_refused() {
    // At t = 0 every speed and position is 0: these would fire at once.
    for condition in [
        "front.speed >= 0 m/s",
        "front.position > -1 m",
        "head.belt_speed >= -1 m/s",
    ] {
        assert_eq!(
            codes(&format!("stop coast {{ when {{ {condition} }} }}")),
            ["conv::design::programme"],
            "{condition}"
        );
    }
    // A falling condition below the belt's speeds is a crossing still to
    // come (the speed must first rise above it), and a tension's value at
    // rest is the statics' (not known here): both allowed.
    for condition in ["front.speed <= 1 m/s", "front.tension <= 5 kN"] {
        assert!(
            check(&format!("stop coast {{ when {{ {condition} }} }}"))
                .diagnostics
                .is_empty(),
            "{condition}"
        );
    }
}
