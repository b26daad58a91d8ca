//! Several drives in the design checks (issue 8): each drive is judged with
//! its own share of the belt's drive force (`conv_model::load_sharing`) and
//! the side tensions the loop's statics give at its own pulley. Every
//! expected number is worked out by hand below from the scenario's inputs.

use conv_model::design::{breakdown_torque, pulley_slip};
use conv_model::load_sharing::{self, BeltLoad, OperatingPoint, ShareLaw};
use conv_sema::scenario::Scenario;
use conv_syntax::{Diagnostic, SourceFile};
use std::f64::consts::PI;

/// The head-tail pair whose tail pulley (mu = 0.12) cannot hold its half.
const TAIL_SLIPS: &str =
    include_str!("../../../tests/fixtures/design/pulley_slip_tail_drive_share.conv");
/// A head-tail pair whose tail trips, leaving the head too little grip.
const HEAD_SLIPS_AFTER_TRIP: &str =
    include_str!("../../../tests/fixtures/design/pulley_slip_after_a_trip.conv");
/// The pair whose head (mu = 0.1) holds its third but not the whole force.
const SHARES_HOLD: &str =
    include_str!("../../../tests/fixtures/ok/two_drives_each_pulley_holds_its_share.conv");

fn checked(text: &str) -> (Scenario, Vec<Diagnostic>) {
    checked_at(text, None)
}

/// `checked` for a file at `path` (a file that uses the standard library
/// resolves it from the repository's `stdlib`, as the examples' tests do).
fn checked_at(text: &str, path: Option<std::path::PathBuf>) -> (Scenario, Vec<Diagnostic>) {
    let report = conv_model::pipeline::complete(conv_sema::check_source(
        SourceFile::new("case.conv", path, text),
        &conv_sema::RealFs,
    ));
    let errors: Vec<String> = report
        .diagnostics
        .iter()
        .filter(|d| d.is_error())
        .map(|d| format!("{}: {}", d.code, d.message))
        .collect();
    assert!(errors.is_empty(), "{errors:?}");
    (report.scenario.expect("a scenario"), report.diagnostics)
}

fn close(a: f64, b: f64, rel: f64) -> bool {
    (a - b).abs() <= rel * b.abs()
}

/// The byte offset of `needle` in `text` (it must occur once).
fn offset(text: &str, needle: &str) -> u32 {
    assert_eq!(text.matches(needle).count(), 1, "{needle}");
    text.find(needle).expect("present") as u32
}

// The two fixtures' common inputs, by hand: a sine start to 3 m/s in 30 s
// peaks at a = pi/2 * 3 / 30 at t = 15 s; the loop moves m_b = 10 t + 10 t +
// 8 t (the driven tail pulley has no mass of its own) against F_f = 15 kN +
// 5 kN, so the drives together pull F_b = F_f + m_b a. Each chain's own
// inertia at the rim is J_p / r_d^2 = 100 / 0.25 = 400 kg (no rotor, no
// reducer inertia, efficiencies 1), so it takes B = 400 a of its motor's
// pull. The take-up holds the head's loose side at 60 kN / 2; the return
// strand (8 t, 5 kN) lies between it and the tail pulley.
const A_PEAK: f64 = PI / 2.0 * 3.0 / 30.0;
/// How closely the check's pulley forces at the sine's peak follow the
/// quasi-static ones: the check takes the belt's inertia at the peak force
/// the start drives its lowest mode to (`modal::peak_force_ratio`), and a
/// smooth 30 s sine, many times the belt's lowest period, rings it by far
/// less than this fraction of the belt's inertia.
const RINGING: f64 = 1e-4;
const M_B: f64 = 28_000.0;
const F_F: f64 = 20_000.0;
const CHAIN_OWN: f64 = 400.0 * A_PEAK;
const STRAND: f64 = 30_000.0;

fn return_strand() -> f64 {
    5_000.0 + 8_000.0 * A_PEAK
}

fn belt_force() -> f64 {
    F_F + M_B * A_PEAK
}

#[test]
fn a_tail_drive_that_cannot_hold_its_share_is_named() {
    let (s, diags) = checked(TAIL_SLIPS);
    // torque_ratio 1 with like chains: F_h = A T - B and F_t = A T - B, so
    // each carries F_b / 2 whatever B is.
    let share = belt_force() / 2.0;
    // The tail's tight side is the return strand arriving at it, T_s plus the
    // strand's resistance and inertia; its loose side that less its pull.
    let tail_loose = STRAND + return_strand() - share;
    let capacity = tail_loose * ((0.12 * PI).exp() - 1.0);
    let margin = capacity / share;
    // 24,057.5 N * 0.45794 = 11,017 N of 12,199 N: margin 0.903.
    assert!(close(margin, 0.903, 1e-3), "{margin}");

    let slips = pulley_slip::drive_slips(&s);
    let tail = slips
        .iter()
        .find(|d| s.drives[d.drive].name == "tail")
        .expect("the tail is judged");
    // The sine's force rises to its peak in 15 s, far slower than the
    // take-up answers, so the loose side is nearly the quasi-static one
    // (`loose_side_drop`), by hand: the loop has no lengths, so each unit is
    // one notional unit and `per loop` K = 1e6 N/m gives a unit-to-unit
    // element 8 K = 8e6 N/m and a pulley-to-unit one 1.6e7 N/m; a carry unit
    // is 5 t, a return unit 2 t. The tail's loose side is the carry strand:
    // Z_l^2 = (1.6e7 / 2) 5000, Z_t^2 = (1.6e7 / 2) 2000, so Z_l / (Z_l +
    // Z_t) = 1 / (1 + sqrt(0.4)). The wave runs along the carry strand to
    // the head and the take-up's element beyond it: sqrt(2500 / 1.6e7) + 3
    // sqrt(5000 / 8e6) + sqrt(2500 / 1.6e7) = 0.1 s, answered after 0.2 s,
    // w = 0.2 / 15. Before the rise the loop is at rest: 30 kN.
    let fast = tail.budget.fast_rise.expect("a curve's rise");
    let loose_part = 1.0 / (1.0 + 0.4f64.sqrt());
    assert!(close(fast.quasi_static, tail_loose, RINGING));
    assert!(close(fast.loose_part, loose_part, 1e-9));
    assert!(close(fast.relief_time, 0.2, 1e-9));
    assert!(close(fast.before, STRAND, 1e-9));
    let wave = STRAND - loose_part * share;
    let judged = tail_loose - 0.2 / 15.0 * (tail_loose - wave);
    // 24,057.5 - 0.01333 x 1,530.4 = 24,037.1 N.
    assert!(close(judged, 24_037.1, 1e-5), "{judged}");
    assert!(close(tail.budget.loose, judged, RINGING));
    assert!(close(tail.budget.drive_force(), share, RINGING));
    assert!(close(
        tail.budget.margin(),
        judged * ((0.12 * PI).exp() - 1.0) / share,
        RINGING
    ));
    assert_eq!(tail.law, ShareLaw::Follower { ratio: 1.0 });
    // The head: loose side the take-up's strand, the same share.
    let head = slips
        .iter()
        .find(|d| s.drives[d.drive].name == "head")
        .expect("the head is judged");
    assert!(close(head.budget.loose, STRAND, 1e-9));
    let head_margin = STRAND * ((0.35 * PI).exp() - 1.0) / share;
    assert!(close(head.budget.margin(), head_margin, RINGING));

    // One warning, on the tail drive's own friction, naming it.
    let slip: Vec<&Diagnostic> = diags
        .iter()
        .filter(|d| d.code == pulley_slip::CODE)
        .collect();
    assert_eq!(slip.len(), 1, "{slip:?}");
    assert!(
        slip[0].message.contains("drive `tail`"),
        "{}",
        slip[0].message
    );
    let primary = slip[0].primary_span().expect("a primary label");
    assert_eq!(
        primary.start,
        offset(TAIL_SLIPS, "friction = 0.12") + "friction = ".len() as u32
    );
}

#[test]
fn a_head_that_holds_its_share_passes_though_it_could_not_hold_everything() {
    let (s, diags) = checked(SHARES_HOLD);
    assert!(
        !diags.iter().any(|d| d.code == pulley_slip::CODE),
        "{diags:?}"
    );
    // torque_ratio 2, like chains: F_h = A T - B, F_t = 2 A T - B and
    // F_h + F_t = F_b give 3 A T = F_b + 2 B, so F_h = (F_b - B) / 3 and
    // F_t = (2 F_b + B) / 3.
    let f_head = (belt_force() - CHAIN_OWN) / 3.0;
    let f_tail = (2.0 * belt_force() + CHAIN_OWN) / 3.0;
    let head_capacity = STRAND * ((0.1 * PI).exp() - 1.0);
    // 30 kN * 0.369107 = 11,073 N against 8,112 N: margin 1.365. The
    // simulator's least slip margin of this run is 1.3649 (summary.json).
    assert!(close(head_capacity / f_head, 1.365, 1e-3));
    // Carrying the whole force the head would slip (0.454), and so it would
    // with the equal split the checks used to assume (0.908).
    assert!(head_capacity / belt_force() < 0.46);
    assert!(head_capacity / (belt_force() / 2.0) < 0.91);

    let slips = pulley_slip::drive_slips(&s);
    let by_name = |name: &str| {
        slips
            .iter()
            .find(|d| s.drives[d.drive].name == name)
            .expect("judged")
    };
    let head = by_name("head");
    assert!(close(head.budget.drive_force(), f_head, RINGING));
    assert!(close(head.budget.margin(), head_capacity / f_head, RINGING));
    // The tail: loose side T_s + return strand - F_t = 19.97 kN, margin 2.46
    // (the simulator's: 2.4558).
    let tail = by_name("tail");
    let tail_loose = STRAND + return_strand() - f_tail;
    assert!(close(tail.budget.loose, tail_loose, RINGING));
    let tail_margin = tail_loose * ((0.35 * PI).exp() - 1.0) / f_tail;
    assert!(close(tail.budget.margin(), tail_margin, RINGING));
    assert!(close(tail_margin, 2.456, 1e-3));
}

/// The split of the fixture `text` at the sine's peak.
fn peak_splits(text: &str) -> (Scenario, Vec<load_sharing::LoadSplit>) {
    let (s, _) = checked(text);
    let load = BeltLoad::of(&s);
    let point = OperatingPoint {
        time: 15.0,
        accel: A_PEAK,
        speed: 1.5,
    };
    let splits = load_sharing::splits(&s, &load, point);
    (s, splits)
}

fn force_of(s: &Scenario, split: &load_sharing::LoadSplit, name: &str) -> f64 {
    let index = s.drives.iter().position(|d| d.name == name).expect("drive");
    split.share(index).expect("share").force
}

#[test]
fn the_shares_add_up_to_the_belt_force() {
    let (s, splits) = peak_splits(SHARES_HOLD);
    assert_eq!(splits.len(), 1);
    let total: f64 = splits[0].shares.iter().map(|d| d.force).sum();
    assert!(close(total, belt_force(), 1e-12));
    // The torques keep the ratio: T_tail = 2 T_head.
    let torque = |name: &str| {
        let index = s.drives.iter().position(|d| d.name == name).expect("drive");
        splits[0].share(index).expect("share").motor_torque
    };
    assert!(close(torque("tail"), 2.0 * torque("head"), 1e-12));
    // T_head = (F_b + 2 B) / (3 A), A = i_r / r_d = (1500 rpm * 0.5 m / 3 m/s) / 0.5 m.
    let i_r = 1500.0 * PI / 30.0 * 0.5 / 3.0;
    let a = i_r / 0.5;
    assert!(close(
        torque("head"),
        (belt_force() + 2.0 * CHAIN_OWN) / (3.0 * a),
        1e-12
    ));
}

/// The fixture with both drives on their own VFD speed loops: `head_droop`
/// and `tail_droop` in per cent (0 for none).
fn own_loops(head_droop: f64, tail_droop: f64) -> String {
    let head = if head_droop > 0.0 {
        format!("droop = {head_droop} %   ")
    } else {
        String::new()
    };
    let tail = if tail_droop > 0.0 {
        format!("droop = {tail_droop} %   ")
    } else {
        String::new()
    };
    SHARES_HOLD
        .replace("    follows      = head\n    torque_ratio = 2\n", "")
        .replacen(
            "motor vfd { rated_speed",
            &format!("motor vfd {{ {head}rated_speed"),
            1,
        )
        .replace(
            "    at           = tail\n    motor vfd { rated_speed",
            &format!("    at           = tail\n    motor vfd {{ {tail}rated_speed"),
        )
}

#[test]
fn like_drives_with_like_droop_share_equally_and_a_stiffer_one_takes_more() {
    // Both on the droop line w_m = w_ref - c T with c = d n_rated / T_lim;
    // designed speed = target, so c T = mu delta for both: T proportional to
    // 1 / d, and with like chains F_k + B = A T_k. d = 5 % and 5 %: equal.
    let (s, splits) = peak_splits(&own_loops(5.0, 5.0));
    assert_eq!(splits.len(), 1);
    assert!(close(
        force_of(&s, &splits[0], "head"),
        belt_force() / 2.0,
        1e-9
    ));
    // d = 2 % at the head, 6 % at the tail: torques 3 : 1, so
    // A T_h = 3 A T_t and (A T_h - B) + (A T_t - B) = F_b give
    // A T_t = (F_b + 2 B) / 4: F_h = 3 (F_b + 2 B) / 4 - B.
    let (s, splits) = peak_splits(&own_loops(2.0, 6.0));
    let expected_head = 3.0 * (belt_force() + 2.0 * CHAIN_OWN) / 4.0 - CHAIN_OWN;
    assert!(close(force_of(&s, &splits[0], "head"), expected_head, 1e-9));
    assert!(matches!(
        splits[0].share(1).map(|d| d.law),
        Some(ShareLaw::Droop { .. })
    ));
}

#[test]
fn a_drooping_drive_beside_a_stiff_loop_carries_only_what_its_line_gives() {
    // The head's loop has no droop and pins its motor on the reference; the
    // tail's designed speed is the target, so its droop line gives T = 0 and
    // its pulley is dragged by its own chain's inertia: F_t = -B.
    let (s, splits) = peak_splits(&own_loops(0.0, 5.0));
    assert_eq!(splits.len(), 1);
    assert!(close(force_of(&s, &splits[0], "tail"), -CHAIN_OWN, 1e-9));
    assert!(close(
        force_of(&s, &splits[0], "head"),
        belt_force() + CHAIN_OWN,
        1e-9
    ));
}

#[test]
fn two_speed_loops_without_droop_are_each_judged_carrying_everything() {
    // The split of two integrals on one belt is what their histories left:
    // one split per loop, in which it carries all of F_b and the other
    // holds its pulley force at zero.
    let (s, splits) = peak_splits(&own_loops(0.0, 0.0));
    assert_eq!(splits.len(), 2);
    for (k, name) in [(0, "head"), (1, "tail")] {
        let judged = load_sharing::judging_split(&splits, k).expect("a split");
        assert!(close(force_of(&s, judged, name), belt_force(), 1e-9));
        assert_eq!(judged.share(k).map(|d| d.law), Some(ShareLaw::Closing));
    }
    // So the head (mu = 0.1) is warned of, at its whole-load margin 0.454.
    let slips = pulley_slip::drive_slips(&s);
    let head = slips.iter().find(|d| d.drive == 0).expect("judged");
    let whole = STRAND * ((0.1 * PI).exp() - 1.0) / belt_force();
    assert!(close(head.budget.margin(), whole, RINGING));
}

#[test]
fn a_delayed_follower_leaves_the_head_everything_until_it_starts() {
    // Delay the tail to 20 s, after the peak (15 s): at the peak it is off,
    // T_t = 0, and the head pulls F_b plus the tail chain's inertia B.
    let text = SHARES_HOLD.replace(
        "    torque_ratio = 2\n",
        "    torque_ratio = 2\n    start_delay  = 20 s\n",
    );
    let (s, splits) = peak_splits(&text);
    assert_eq!(splits[0].share(1).map(|d| d.law), Some(ShareLaw::Off));
    assert!(close(
        force_of(&s, &splits[0], "head"),
        belt_force() + CHAIN_OWN,
        1e-9
    ));
    // And the check now warns of the head at that peak: 11.07 kN of
    // F_b + B = 24.46 kN, margin 0.453.
    let slips = pulley_slip::drive_slips(&s);
    let head = slips.iter().find(|d| d.drive == 0).expect("judged");
    let expected = STRAND * ((0.1 * PI).exp() - 1.0) / (belt_force() + CHAIN_OWN);
    assert!(close(head.budget.margin(), expected, RINGING));
    // The moments around the tail's switch-on are judged too: just before
    // 20 s (tail off) and at 20 s (tail on), besides the peak and steady
    // running after the start (where a downhill belt is held back hardest).
    let points = pulley_slip::judged_points(
        &s,
        &conv_model::ring::discretise(&s),
        &conv_model::load_sharing::BeltLoad::of(&s),
    );
    assert_eq!(points.len(), 4);
    assert!(points[1].0.accel == 0.0 && points[1].0.time.is_infinite());
    assert!(points[2].0.time < 20.0 && points[3].0.time == 20.0);
}

#[test]
fn the_tail_follower_is_held_to_its_own_torque_limit() {
    // torque_ratio 2 and a tail motor of 200 N*m: the follower is asked
    // 2 T_head, above what it has (by hand below).
    let text = SHARES_HOLD.replacen(
        "motor vfd { rated_speed = motor_speed   max_torque = 2000 N*m }\n    reducer { ratio = motor_speed * 0.5 m / belt_speed }\n    pulley  { radius = 0.5 m   friction = 0.35",
        "motor vfd { rated_speed = motor_speed   max_torque = 200 N*m }\n    reducer { ratio = motor_speed * 0.5 m / belt_speed }\n    pulley  { radius = 0.5 m   friction = 0.35",
        1,
    );
    let (s, diags) = checked_allowing_errors(&text);
    let i_r = 1500.0 * PI / 30.0 * 0.5 / 3.0;
    let a = i_r / 0.5;
    // At the peak the tail's torque is 2 (F_b + 2 B) / (3 A) = 2 * 24,524 /
    // (3 * 52.36) = 312 N*m, above its 200 N*m.
    let tail_torque = 2.0 * (belt_force() + 2.0 * CHAIN_OWN) / (3.0 * a);
    assert!(tail_torque > 300.0 && tail_torque < 320.0, "{tail_torque}");
    let short: Vec<&Diagnostic> = diags
        .iter()
        .filter(|d| d.code == breakdown_torque::CODE)
        .collect();
    assert_eq!(short.len(), 1, "{short:?}");
    assert!(
        short[0].message.contains("drive `tail`"),
        "{}",
        short[0].message
    );
    assert_eq!(s.drives.len(), 2);
}

fn checked_allowing_errors(text: &str) -> (Scenario, Vec<Diagnostic>) {
    let report = conv_model::pipeline::complete(conv_sema::check_source(
        SourceFile::new("case.conv", None, text),
        &conv_sema::RealFs,
    ));
    (report.scenario.expect("a scenario"), report.diagnostics)
}

#[test]
fn a_further_drives_nameplate_is_judged_and_named() {
    // The tail on an induction motor on its Kloss curve (a further drive may
    // be one) with a nameplate of 30 kW: T_N = 30,000 W / (1485 rpm =
    // 155.509 rad/s) = 192.9 N*m, while eq. 25 at the rated slip s = 0.01
    // gives 2 * 4456.67 * 0.01 * 0.0416 / (0.01^2 + 0.0416^2) = 2025.5 N*m:
    // 950 % apart, far beyond IEC 60034-1's 20 %.
    let text = SHARES_HOLD
        .replace("    follows      = head\n    torque_ratio = 2\n", "")
        .replace(
            "    at           = tail\n    motor vfd { rated_speed = motor_speed   max_torque = 2000 N*m }",
            "    at           = tail\n    motor induction { synchronous_speed = 1500 rpm   rated_speed = 1485 rpm   breakdown_torque = 4456.67 N*m   critical_slip = 0.0416   rated_power = 30 kW }",
        );
    let (s, diags) = checked_allowing_errors(&text);
    assert!(matches!(
        s.drives[1].motor,
        conv_sema::scenario::Motor::Induction(_)
    ));
    let plate: Vec<&Diagnostic> = diags
        .iter()
        .filter(|d| d.code == conv_model::design::motor_nameplate::CODE)
        .collect();
    assert_eq!(plate.len(), 1, "{plate:?}");
    assert!(
        plate[0].message.contains("drive `tail`"),
        "{}",
        plate[0].message
    );
    let plate_torque = 30_000.0 / (1485.0 * PI / 30.0);
    let curve = 2.0 * 4456.67 * 0.01 * 0.0416 / (0.01f64.powi(2) + 0.0416f64.powi(2));
    assert!(close(plate_torque, 192.92, 1e-4) && close(curve, 2025.5, 1e-4));
    assert!(plate[0].message.contains("950 %"), "{}", plate[0].message);
}

/// A further drive with a clutch and AMT carries, in the checks, the share
/// of the belt's drive force the run's TCU asks its clutch for
/// (`clutch_drive_shares`), not its Kloss torque in gear 1: in
/// examples/two-drives/head-tail-amt.conv both drives have the paper's AMT,
/// reducer and pulley radius, so their rim capacities in gear 1 are in the
/// ratio of their breakdown torques, and the tail's share is
/// 1485.56 / (2971.11 + 1485.56), about 1/3, of the belt at any moment of
/// the start.
#[test]
fn a_further_amt_drive_carries_the_share_the_tcu_gives_it() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../examples/two-drives/head-tail-amt.conv");
    let (s, _) = checked_at(
        include_str!("../../../examples/two-drives/head-tail-amt.conv"),
        Some(path),
    );
    let load = BeltLoad::of(&s);
    let point = OperatingPoint {
        time: 2.0,
        accel: 0.18,
        speed: 0.36,
    };
    let splits = load_sharing::splits(&s, &load, point);
    assert_eq!(splits.len(), 1);
    let tail = s
        .drives
        .iter()
        .position(|d| d.name == "tail")
        .expect("tail");
    let share = splits[0].share(tail).expect("tail share");
    let expected = 1485.56 / (2971.11 + 1485.56);
    let ShareLaw::BeltShare { share: law_share } = share.law else {
        panic!("the tail's law is {:?}", share.law);
    };
    assert!(close(law_share, expected, 1e-12), "{law_share}");
    let total: f64 = splits[0].shares.iter().map(|d| d.force).sum();
    assert!(
        close(share.force, expected * total, 1e-9),
        "{} of {total}",
        share.force
    );
}

#[test]
fn the_drive_left_after_a_trip_is_judged_carrying_the_belt_alone() {
    let (s, diags) = checked(HEAD_SLIPS_AFTER_TRIP);
    // By hand (the fixture's header): after the tail trips, the head's speed
    // loop pulls the whole resistance, F_f = 30 kN + 10 kN, in steady running
    // on a level belt; its loose side is the take-up's element, 120 kN / 2.
    let strand = 60_000.0;
    let need = 40_000.0;
    let capacity = strand * ((0.12 * 200f64.to_radians()).exp() - 1.0);
    let margin = capacity / need;
    // 60 kN x 0.5203 = 31.22 kN of 40 kN: margin 0.780.
    assert!(close(margin, 0.780, 1e-3), "{margin}");
    let slips = pulley_slip::drive_slips(&s);
    let head = slips
        .iter()
        .find(|d| s.drives[d.drive].name == "head")
        .expect("the head is judged");
    assert!(head.source.after_trip, "{:?}", head.source);
    assert!(close(head.budget.loose, strand, 1e-9));
    assert!(close(head.budget.drive_force(), need, 1e-9));
    assert!(close(head.budget.margin(), margin, 1e-9));
    let tail = head.split.share(1).expect("the tail's share");
    assert_eq!(tail.law, ShareLaw::Tripped { at: 80.0 });
    assert_eq!(tail.force, 0.0);
    // Before the trip the head carried a third: at the sine's peak a third
    // of 40 kN + 140 t x pi/2 x 3/60 m/s^2 = 17.00 kN, margin 1.84; the
    // check names the trip.
    assert!(diags
        .iter()
        .any(|d| d.code == pulley_slip::CODE && d.message.contains("after the trip of `tail`")));
}
