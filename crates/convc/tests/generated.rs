//! Generated scenarios and mesh convergence (issue 7): at least 100 seeded
//! cases in every `cargo test`, more with `CONVC_GENERATED_CASES=2000` (from
//! seed `CONVC_GENERATED_FIRST`, 7000 unless given); one seed replayed with
//! `CONVC_GENERATED_SEED=123` (prints its text). Every
//! failure the generator found is a fixture under tests/fixtures/generated.
//! docs/validation.md, "Generated scenarios", describes the invariants.

#[path = "generated/mod.rs"]
mod generator;

use generator::{conveyor, invariants, run_seed, run_text};
use std::path::{Path, PathBuf};

/// The first seed of the CI set; case i uses seed FIRST_SEED + i.
const FIRST_SEED: u64 = 7_000;
const CI_CASES: u64 = 100;

/// The first seed of a run: `CONVC_GENERATED_FIRST`, else the CI set's, so
/// that a longer run can go on where an earlier one stopped.
fn first_seed() -> u64 {
    std::env::var("CONVC_GENERATED_FIRST")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(FIRST_SEED)
}

fn case_count() -> u64 {
    std::env::var("CONVC_GENERATED_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(CI_CASES)
}

fn report(outcomes: &[generator::Outcome]) -> String {
    let mut text = String::new();
    for o in outcomes.iter().filter(|o| !o.violations.is_empty()) {
        text.push_str(&format!("\n=== seed {} ===\n", o.seed));
        for v in &o.violations {
            text.push_str(&format!("  [{}] {}\n", v.invariant, v.detail));
        }
    }
    if let Some(o) = outcomes.iter().find(|o| !o.violations.is_empty()) {
        text.push_str(&format!(
            "\nfirst failing case (seed {}), replay with CONVC_GENERATED_SEED={}:\n{}",
            o.seed, o.seed, o.text
        ));
    }
    text
}

#[test]
fn generated_scenarios_satisfy_every_invariant() {
    let seeds: Vec<u64> = match std::env::var("CONVC_GENERATED_SEED") {
        Ok(s) => vec![s.parse().expect("CONVC_GENERATED_SEED is a number")],
        Err(_) => (first_seed()..first_seed() + case_count()).collect(),
    };
    let mut outcomes = Vec::new();
    for &seed in &seeds {
        let started = std::time::Instant::now();
        let o = run_seed(seed);
        if seeds.len() == 1 {
            println!("{}", o.text);
            if let Ok((scenario, _)) = run_text("case.conv", &o.text) {
                if let Some(error) = invariants::rigid_speed_loop_error(&scenario) {
                    println!(
                        "a rigid drive's speed loop ends the curve {:+.3} % off its target",
                        100.0 * error
                    );
                }
            }
            // CONVC_GENERATED_OUT=DIR writes the case (DIR/case.conv) and its
            // run (the run directory DIR/run: trace.csv, summary.json) for a
            // closer look. The run directory is its own folder: convc replaces
            // a run directory as a whole and refuses one that holds other
            // files, such as the case.
            if let (Ok(dir), Some(result)) = (std::env::var("CONVC_GENERATED_OUT"), &o.result) {
                let dir = PathBuf::from(dir);
                std::fs::create_dir_all(&dir).expect("output folder");
                std::fs::write(dir.join("case.conv"), &o.text).expect("writable");
                let (scenario, _) = run_text("case.conv", &o.text).expect("the case runs");
                conv_sim::write_outputs(result, &scenario, &dir.join("run")).expect("writable run");
            }
        }
        let residual = o.result.as_ref().map_or(f64::NAN, |r| {
            invariants::gross_relative_residual(&r.summary.energy).0
        });
        // What the case draws of issue 8's features, to count them.
        let features = [
            ("follows = head", " [tail follower]"),
            ("droop =", " [droop]"),
            ("start_delay =", " [start delay]"),
            ("take_up winch", " [winch]"),
        ]
        .iter()
        .filter(|(needle, _)| o.text.contains(needle))
        .map(|(_, tag)| *tag)
        .collect::<String>();
        // And of the further AMT drive and the short take-up travel.
        let tail_amt = if o.text.matches("gearbox amt").count() == 2 {
            " [tail AMT]"
        } else {
            ""
        };
        let short_travel = match o.result.as_ref().and_then(|r| r.summary.take_up.as_ref()) {
            Some(t) if o.text.contains("take_up gravity") && o.text.contains("   travel = ") => {
                if t.stops.held_at_end.is_some() {
                    " [short travel, held at end]"
                } else if t.stops.hits > 0 {
                    " [short travel, stop hit]"
                } else {
                    " [short travel, stop not reached]"
                }
            }
            _ => "",
        };
        let features = format!("{features}{tail_amt}{short_travel}");
        println!(
            "seed {seed}: {} violation(s), {:.2} s, energy residual {residual:.2e} of the gross flow{features}",
            o.violations.len(),
            started.elapsed().as_secs_f64()
        );
        outcomes.push(o);
    }
    let failing: Vec<u64> = outcomes
        .iter()
        .filter(|o| !o.violations.is_empty())
        .map(|o| o.seed)
        .collect();
    assert!(
        failing.is_empty(),
        "{} of {} generated cases break an invariant: {failing:?}\n{}",
        failing.len(),
        outcomes.len(),
        report(&outcomes)
    );
}

/// The peak tight-side tension of N and 2N units may differ by this much.
/// The peak is set by the belt's lowest mode, whose lumped frequency is in
/// error by about (pi / 2N)^2 / 24 relative for N units per strand (a
/// lumped quarter-wave string; 0.6 % at N = 4, exact length assumed); the
/// start excites it for one to three periods, so the peak's phase and
/// height move by a few times that. 5 % holds the coarsest generated cut
/// (2 units) with room; docs/validation.md gives the observed spread.
const REFINEMENT_PEAK_BOUND: f64 = 0.05;

/// How many generated cases are also run with every segment cut twice as
/// finely.
const REFINED_CASES: usize = 12;

#[test]
fn n_and_2n_units_agree() {
    let mut failures = Vec::new();
    let mut compared = 0;
    let mut seed = FIRST_SEED;
    while compared < REFINED_CASES {
        let c = conveyor::generate(seed);
        seed += 1;
        // Coarse cases only: the comparison runs the fine one too.
        if c.total_units() > 12 {
            continue;
        }
        compared += 1;
        let coarse = run_text("coarse.conv", &c.to_conv());
        let fine = run_text("fine.conv", &c.refined(2).to_conv());
        match (coarse, fine) {
            (Ok((_, a)), Ok((_, b))) => {
                let peak = |r: &conv_sim::SimResult| {
                    r.trace.drives[0]
                        .tight_tension
                        .iter()
                        .copied()
                        .fold(f64::NEG_INFINITY, f64::max)
                };
                println!(
                    "seed {}: {} units, peak tight side {:+.3} % with 2N",
                    c.seed,
                    c.total_units(),
                    100.0 * (peak(&b) / peak(&a) - 1.0)
                );
                for v in invariants::compare_refined(&a, &b, REFINEMENT_PEAK_BOUND) {
                    failures.push(format!("seed {}: [{}] {}", c.seed, v.invariant, v.detail));
                }
            }
            (a, b) => {
                for v in a.err().into_iter().chain(b.err()).flatten() {
                    failures.push(format!("seed {}: [{}] {}", c.seed, v.invariant, v.detail));
                }
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// A level two-strand belt with a gravity take-up at the loose side, belt
/// values per metre, cut into `units` units per strand.
fn convergence_scenario(units: usize) -> String {
    format!(
        r#"scenario "mesh-convergence" {{ title = "take-up travel against units" }}
drive head {{
    motor vfd {{ rated_speed = 1485 rpm   max_torque = 2500 N*m   rotor_inertia = 2 kg*m^2 }}
    reducer {{ ratio = 1485 rpm * 0.5 m / (3 m/s)   inertia = 10 kg*m^2 }}
    pulley  {{ radius = 0.5 m   friction = 0.4 }}
}}
belt {{
    segment carry  {{ mass = 40 kg/m   load = 60 kg/m   length = {L} m   units = {units} }}
    pulley  tail   {{ mass = 800 kg }}
    segment return {{ mass = 35 kg/m   length = {L} m   units = {units} }}
    stiffness  = {EA} N/m per metre
    damping    = {EA} * {TAU} s * 1 N/m per metre
    resistance = {F} N
}}
take_up gravity {{ force = 40 kN   mass = 1500 kg   at = return.end }}
start sine {{ target = 3 m/s   time = 20 s }}
simulate {{ until = end_of_start + 40 s   output_every = 100 ms   rtol = 1e-9   atol = 1e-10 m }}
"#,
        L = CONVERGENCE_LENGTH,
        EA = CONVERGENCE_EA,
        TAU = CONVERGENCE_TAU,
        F = CONVERGENCE_RESISTANCE,
    )
}

const CONVERGENCE_LENGTH: f64 = 300.0;
const CONVERGENCE_EA: f64 = 3e7;
const CONVERGENCE_TAU: f64 = 0.4;
const CONVERGENCE_RESISTANCE: f64 = 6000.0;

/// The settled take-up travel in the continuum limit. At constant speed the
/// tension rises in the direction of travel by the resistance per metre:
/// from F_2 at the head along the return strand (w_r per metre), then along
/// the carrying strand (w_c). The gravity take-up keeps F_2 = F_t / 2, the
/// rest tension, so the loop stretches by
/// dL = int (T - F_t/2) / EA ds = L/EA (F_r/2 + F_r + F_c/2),
/// and the carriage, which takes up both strands, travels dL / 2. The
/// resistance is shared by moving mass: F_c / F_r = (40 + 60) / 35.
fn settled_take_up_travel_limit() -> f64 {
    let (carry, ret) = (40.0 + 60.0, 35.0);
    let f_c = CONVERGENCE_RESISTANCE * carry / (carry + ret);
    let f_r = CONVERGENCE_RESISTANCE * ret / (carry + ret);
    let stretch = CONVERGENCE_LENGTH / CONVERGENCE_EA * (1.5 * f_r + 0.5 * f_c);
    stretch / 2.0
}

/// With the loop's exact length the lumped statics are exact, not merely
/// convergent: each element carries the continuum tension at its midpoint
/// and the tension is linear along a strand, so the sum of element
/// stretches is the integral. The travel must therefore match the limit at
/// every unit count (to the solver's tolerance); a loop 2L(1 + 1/N) long, the
/// old lumping (finding 3 of issue 7), is 1/N off.
#[test]
fn settled_take_up_travel_is_exact_for_every_unit_count() {
    let limit = settled_take_up_travel_limit();
    let mut worst: f64 = 0.0;
    for units in [4, 8, 16, 32] {
        let (_, r) = run_text("convergence.conv", &convergence_scenario(units))
            .unwrap_or_else(|v| panic!("convergence case with {units} units: {v:?}"));
        let y = *r.trace.take_up_position.last().expect("a gravity take-up");
        let error = y.abs() / limit - 1.0;
        println!("units {units:>2}: travel {y:.9e} m, limit {limit:.9e} m, error {error:+.3e}");
        worst = worst.max(error.abs());
    }
    assert!(
        worst < 1e-6,
        "the settled take-up travel is off its statics limit by up to {worst:.3e} (relative)"
    );
}

/// A one-segment loop (no loop pulley, so the belt is uniform), level,
/// without resistance, with a fixed take-up, cut into `units` units, and a
/// VFD whose speed loop is stiff enough to hold the pulley rim on the curve.
fn ringing_scenario(units: usize) -> String {
    format!(
        r#"scenario "ringing" {{ title = "fundamental period against units" }}
drive head {{
    motor vfd {{ rated_speed = 1485 rpm   max_torque = 1e9 N*m   rotor_inertia = 1 kg*m^2   speed_gain = 1e8 N*m*s/rad }}
    reducer {{ ratio = 1485 rpm * 0.5 m / (3 m/s)   inertia = 10 kg*m^2 }}
    pulley  {{ radius = 0.5 m   friction = 0.4 }}
}}
belt {{
    segment strand {{ mass = {MU} kg/m   length = {L} m   units = {units} }}
    stiffness = {EA} N/m per metre
    damping   = {EA} * {TAU} s * 1 N/m per metre
}}
take_up fixed {{ pretension = 50 kN   at = strand.end }}
start trapezoid {{ target = 3 m/s   time = 15 s }}
simulate {{ until = end_of_start + 14 s   output_every = 2 ms   rtol = 1e-9   atol = 1e-10 m }}
probe middle = strand.unit[{middle}]
"#,
        middle = units.div_ceil(2),
        MU = RINGING_MU,
        L = RINGING_LENGTH,
        EA = RINGING_EA,
        TAU = ringing_relaxation_time(),
    )
}

const RINGING_MU: f64 = 50.0;
const RINGING_LENGTH: f64 = 400.0;
const RINGING_EA: f64 = 2e7;

/// The continuum loop held at the rim at both ends is a fixed-fixed string:
/// w_1 = (pi / L) sqrt(EA / mu).
fn ringing_limit() -> f64 {
    std::f64::consts::PI / RINGING_LENGTH * (RINGING_EA / RINGING_MU).sqrt()
}

/// Kelvin-Voigt damping c = tau k gives every mode, lumped or continuous,
/// the damping ratio w tau / 2; 2 % for the fundamental.
fn ringing_relaxation_time() -> f64 {
    2.0 * 0.02 / ringing_limit()
}

/// The fundamental angular frequency of the free ringing after the start,
/// from the zero crossings of the speed of the loop's middle unit relative
/// to the rim (linear interpolation between outputs), undamped:
/// w_d = w sqrt(1 - (w tau / 2)^2). At the middle of a fixed-fixed string
/// the even modes have a node, so the second mode cannot shift the
/// crossings; the third decays three times faster than the first.
fn ringing_frequency(r: &conv_sim::SimResult, from: f64) -> f64 {
    let t = &r.trace.time;
    // Relative to the rim, so that the speed loop's slow settling does not
    // shift the crossings.
    let rim = 0.5 / (1485.0 * std::f64::consts::PI / 30.0 * 0.5 / 3.0);
    let f: Vec<f64> = r.trace.probes[0]
        .speed
        .iter()
        .zip(&r.trace.drives[0].output_speed)
        .map(|(v, w)| v - w * rim)
        .collect();
    let mut crossings = Vec::new();
    for i in 1..t.len() {
        if t[i - 1] >= from && f[i - 1].signum() != f[i].signum() {
            crossings.push(t[i - 1] + (t[i] - t[i - 1]) * f[i - 1] / (f[i - 1] - f[i]));
        }
    }
    // Whole periods only, so that an offset of the mean tension (the
    // crossings of a shifted sine alternate early and late) cancels.
    if crossings.len() % 2 == 0 {
        crossings.pop();
    }
    assert!(crossings.len() >= 11, "too few crossings: {crossings:?}");
    let half_periods = (crossings.len() - 1) as f64;
    let damped =
        std::f64::consts::PI * half_periods / (crossings[crossings.len() - 1] - crossings[0]);
    let tau = ringing_relaxation_time();
    ((1.0 - (1.0 - tau * tau * damped * damped).sqrt()) / (tau * tau / 2.0)).sqrt()
}

/// The lumped loop's fundamental converges to the string's at second order:
/// with exact element lengths (units at the centres of equal sub-lengths,
/// half elements at the head) the held chain's w_1 is (2c/h) sin(pi h / 2L),
/// h = L/N, an error of -(pi/N)^2/24. The modes come from
/// `conv_model::modal::belt_modes_held` of the checked scenario (the same
/// discretisation the run integrates); the run itself must ring at that
/// frequency, which ties the modal analysis, the integrator and the limit
/// together.
#[test]
fn belt_ringing_frequency_converges_at_second_order_in_units() {
    let limit = ringing_limit();
    let mut errors = Vec::new();
    for units in [5, 9, 17, 33] {
        let (s, r) = run_text("ringing.conv", &ringing_scenario(units))
            .unwrap_or_else(|v| panic!("ringing case with {units} units: {v:?}"));
        let ring = conv_model::ring::discretise(&s);
        let modal = 2.0 * std::f64::consts::PI
            / conv_model::modal::belt_modes_held(&s, &ring)
                .fundamental_period()
                .expect("an elastic mode");
        let run = ringing_frequency(&r, 15.0 + 2.0);
        println!(
            "units {units:>2}: w_1 modal {modal:.9} rad/s, run {run:.9} rad/s, limit {limit:.9} rad/s, error {:+.3e}",
            modal / limit - 1.0
        );
        // The zero-crossing estimate is good to a few 1e-4 (the third mode
        // and the speed loop still move the crossings a little).
        assert!(
            (run / modal - 1.0).abs() < 2e-3,
            "{units} units: the run rings at {run} rad/s, the modal analysis says {modal} rad/s"
        );
        errors.push((units, (modal / limit - 1.0).abs()));
    }
    let orders: Vec<f64> = errors
        .windows(2)
        .map(|w| (w[0].1 / w[1].1).ln() / (w[1].0 as f64 / w[0].0 as f64).ln())
        .collect();
    println!("observed orders {orders:?}");
    assert!(
        orders.iter().all(|&p| p >= 1.8),
        "observed orders {orders:?} (errors {errors:?})"
    );
}

/// The folder of the generator's regression fixtures: every case that broke
/// an invariant, reduced to its text (first lines: seed, invariant, finding).
fn generated_fixtures_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/generated")
}

/// The fixtures (`.conv`) in `dir`, sorted; none if the folder is missing
/// (the open findings' folder is, while every finding is fixed).
fn fixture_paths(dir: &Path) -> Vec<PathBuf> {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return Vec::new();
    };
    let mut paths: Vec<PathBuf> = entries
        .map(|e| e.expect("directory entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "conv"))
        .collect();
    paths.sort();
    paths
}

/// Every fixture in `paths` run through the invariants: the violations, one
/// line each.
fn fixture_violations(paths: &[PathBuf]) -> Vec<String> {
    let mut failures = Vec::new();
    for path in paths {
        let text = std::fs::read_to_string(path).expect("readable fixture");
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        let violations = match run_text(&name, &text) {
            Err(v) => v,
            Ok((s, r)) => invariants::check(&s, &r, None),
        };
        for v in violations {
            failures.push(format!("{name}: [{}] {}", v.invariant, v.detail));
        }
    }
    failures
}

#[test]
fn generated_fixtures_satisfy_every_invariant() {
    let dir = generated_fixtures_dir();
    let paths = fixture_paths(&dir);
    assert!(!paths.is_empty(), "no fixtures in {}", dir.display());
    let failures = fixture_violations(&paths);
    assert!(failures.is_empty(), "\n{}", failures.join("\n"));
}

/// Open findings of the generator: model bugs found and reported, not yet
/// fixed, under tests/generated/open (each header gives the seed, what broke,
/// the expectation and its source). Run with `-- --ignored`; when one is
/// fixed, move its fixture up to tests/generated, where
/// `generated_fixtures_satisfy_every_invariant` keeps it fixed.
#[test]
#[ignore = "open findings (seeds 8511, 8633, 8751, 8870, 8917: tests/generated/open)"]
fn open_generated_findings_satisfy_every_invariant() {
    let failures = fixture_violations(&fixture_paths(&generated_fixtures_dir().join("open")));
    assert!(failures.is_empty(), "\n{}", failures.join("\n"));
}

/// The CI set draws engineering-form cases (issue 10: a belt class and
/// width, `incline`, `capacity` and `idlers`, a third of them with the
/// class's `damping_ratio`), so the invariants above run over those inputs
/// too; and a drawn case's text is the engineering form, which checks.
#[test]
fn generated_cases_cover_the_engineering_inputs() {
    let cases: Vec<conveyor::Conveyor> = (FIRST_SEED..FIRST_SEED + CI_CASES)
        .map(conveyor::generate)
        .collect();
    let engineering: Vec<&conveyor::Conveyor> =
        cases.iter().filter(|c| c.engineering.is_some()).collect();
    let with_ratio = engineering
        .iter()
        .filter(|c| {
            c.engineering
                .as_ref()
                .is_some_and(|e| e.damping_ratio.is_some())
        })
        .count();
    assert!(
        engineering.len() >= 10 && with_ratio >= 3,
        "{} engineering cases, {with_ratio} with a damping ratio",
        engineering.len()
    );
    let loaded = engineering
        .iter()
        .find(|c| c.segments.iter().any(|s| s.load > 0.0 && s.lift != 0.0))
        .expect("a loaded, inclined engineering case");
    let text = loaded.to_conv();
    for written in [
        "class steel_cord",
        "width = ",
        "incline = ",
        "capacity = ",
        "idlers {",
    ] {
        assert!(text.contains(written), "no `{written}` in\n{text}");
    }
    for plain in ["lift = ", "load = ", "idler_mass = ", "stiffness = "] {
        assert!(!text.contains(plain), "`{plain}` in\n{text}");
    }
    let (scenario, _) = run_text("engineering.conv", &text).expect("the case checks");
    // The class gives back the generator's belt mass per metre and EA.
    let seg = scenario.belt.segments().next().expect("a segment");
    let q_b = seg.mass.si / seg.length.expect("a length").si;
    assert!((q_b / loaded.segments[0].belt - 1.0).abs() < 1e-6, "{q_b}");
}

/// The CI set draws further AMT drives (issue 8), each with its mistuned
/// twin, and short gravity take-up travels (issue 10), so the invariants of
/// docs/validation.md ("AMT clutch shares", "mistuned AMT drive refused",
/// "take-up end stops") run in every `cargo test`; a further drive's designed
/// belt speed is the head's in every gear, `n r_t / (i_g,t i_r,t)` against
/// `n r_d / (i_g i_r)` (the same rated speed n), to roundoff in the drawn
/// values (the text's 7 digits then keep it within 1e-6, and every such run
/// passing `runnable`'s 1 % shows it), and the twin's gear is 3 % off.
#[test]
fn generated_cases_cover_further_amt_drives_and_short_travels() {
    let cases: Vec<conveyor::Conveyor> = (FIRST_SEED..FIRST_SEED + CI_CASES)
        .map(conveyor::generate)
        .collect();
    let further: Vec<&conveyor::Conveyor> =
        cases.iter().filter(|c| c.further_amt.is_some()).collect();
    let short = cases
        .iter()
        .filter(|c| {
            matches!(
                c.take_up,
                conveyor::TakeUpSpec::Gravity {
                    travel: Some(_),
                    ..
                }
            )
        })
        .count();
    assert!(
        further.len() >= 10 && short >= 8,
        "{} further AMT drives, {short} short travels",
        further.len()
    );
    for c in &further {
        let f = c.further_amt.as_ref().unwrap();
        let head = c.gearbox.as_ref().unwrap();
        for (i_g, i_g_t) in head.gears.iter().zip(&f.gearbox.gears) {
            let head_speed = c.pulley_radius / (i_g * c.reducer_ratio);
            let tail_speed = f.pulley_radius / (i_g_t * f.reducer_ratio);
            assert!(
                (tail_speed / head_speed - 1.0).abs() < 1e-12,
                "seed {}: {tail_speed} against {head_speed}",
                c.seed
            );
        }
        let twin = c.mistuned().expect("a twin");
        let off = twin.further_amt.as_ref().unwrap();
        let k = off.mistuned_gear;
        let ratio = off.gearbox.gears[k] / f.gearbox.gears[k];
        assert!((ratio - 1.03).abs() < 1e-12 || (ratio - 0.97).abs() < 1e-12);
    }
}
