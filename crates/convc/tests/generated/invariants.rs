//! The invariants every run must satisfy, each derived from first principles
//! (energy, the second law, statics, kinematics of the programme) and read
//! from the run's trace and summary - never from the simulator's own checks.
//! The expected values come from the checked scenario (the front end's SI
//! values), so a fixture file needs nothing but its text.

use conv_model::programme::PhaseKind;
use conv_sema::scenario::{Clutch, Motor, Scenario, Start, TakeUp};
use conv_sim::SimResult;

/// One broken invariant.
#[derive(Clone, Debug)]
pub struct Violation {
    pub invariant: &'static str,
    pub detail: String,
}

/// The relative energy residual a run may leave. CVODE integrates the
/// powers as quadratures with rtol = 1e-6 (the default every generated case
/// uses); the residual is the accumulated local error of those quadratures
/// plus the closed-form stored energy, so it scales with rtol. 1e-4 leaves
/// two decades above the observed worst case (docs/validation.md).
pub const ENERGY_RESIDUAL: f64 = 1e-4;

/// How close the settled end state must be to statics, relative to the
/// force scale (resistance + |lift| + loose side). The generator simulates
/// five decay times of the lowest belt mode after the start, so the
/// remaining transient is below e^-5 = 0.7 % of the start's excitation,
/// itself a fraction of the drive force.
pub const STATICS: f64 = 2e-3;

/// A speed-controlled drive settles within this fraction of its target
/// (issue 7: a real drive is PI; P-only droops by several per cent).
pub const SPEED_CONTROL: f64 = 1e-3;

/// The last value of a series.
fn last(v: &[f64]) -> f64 {
    *v.last().unwrap_or(&f64::NAN)
}

fn push(out: &mut Vec<Violation>, invariant: &'static str, detail: String) {
    out.push(Violation { invariant, detail });
}

/// What the invariants need to know about a scenario, read from the checked
/// scenario (SI).
pub struct Facts {
    /// F_f, N.
    pub resistance: f64,
    /// Net force of gravity against travel, N (positive: the belt lifts).
    pub lift: f64,
    pub smoothing: f64,
    /// r_d / i_r: belt speed per output-shaft rad/s.
    pub rim: f64,
    pub reducer_efficiency: f64,
    pub gear_efficiency: f64,
    pub top_gear: f64,
    pub input_damping: f64,
    pub output_damping: f64,
    /// Torque scale of the drive (breakdown torque or torque limit), N*m.
    pub torque_scale: f64,
}

impl Facts {
    pub fn of(s: &Scenario) -> Facts {
        let belt = &s.belt;
        let explicit: f64 = belt
            .segments()
            .filter_map(|seg| seg.resistance.map(|r| r.si))
            .sum();
        let resistance = belt.resistance.map_or(explicit, |r| r.si.max(explicit));
        // A segment whose listed start is lower than its end: the belt, which
        // travels from end to start, descends; gravity opposes travel by
        // -m g lift / length over its mass m.
        let lift = belt
            .segments()
            .map(|seg| match seg.length {
                Some(l) if l.si > 0.0 => -(seg.mass.si + seg.load.si) * G_N * seg.lift.si / l.si,
                _ => 0.0,
            })
            .sum();
        // The programme drive's chain, read as every drive's is.
        let chain = ChainFacts::of(&s.drives[0]);
        Facts {
            resistance,
            lift,
            smoothing: belt.resistance_smoothing.si,
            rim: chain.rim,
            reducer_efficiency: chain.reducer_efficiency,
            gear_efficiency: chain.gear_efficiency,
            top_gear: chain.top_gear,
            input_damping: chain.input_damping,
            output_damping: chain.output_damping,
            torque_scale: chain.torque_scale,
        }
    }
}

pub const G_N: f64 = 9.80665;

/// Every invariant of one run. `lift_override` replaces the scenario's net
/// lift force where the generator knows the physical one (idlers are not
/// lifted; finding 6 of issue 7).
pub fn check(s: &Scenario, r: &SimResult, lift_override: Option<f64>) -> Vec<Violation> {
    let mut out = Vec::new();
    let mut facts = Facts::of(s);
    let scenario_lift = facts.lift;
    if let Some(l) = lift_override {
        facts.lift = l;
    }
    energy(r, &mut out);
    second_law(r, &facts, &mut out);
    clutch_programme(s, r, &facts, &mut out);
    settled_statics(s, r, &facts, &mut out);
    if let Some(l) = lift_override {
        // Where the scenario's lift differs from the physical one, say so:
        // the language lifts everything in `mass` (finding 6 of issue 7).
        if (l - scenario_lift).abs() > STATICS * (facts.resistance + l.abs()) {
            let d = &r.trace.drives[0];
            let v = last(&d.output_speed) * facts.rim;
            let with_scenario_lift =
                facts.resistance * (v / facts.smoothing).tanh() + scenario_lift;
            let closes = ((last(&d.tight_tension) - last(&d.loose_tension)) - with_scenario_lift)
                .abs()
                <= STATICS * (facts.resistance + scenario_lift.abs() + s.take_up.strand_tension());
            for v in out.iter_mut().filter(|v| v.invariant == "settled statics") {
                v.detail.push_str(&format!(
                    " (the scenario's own lift, idlers included, is {scenario_lift:.6e} N; with it statics {})",
                    if closes { "close: the idlers are lifted" } else { "do not close either" }
                ));
            }
        }
    }
    settled_drive(s, r, &facts, &mut out);
    follower_torque(s, r, &mut out);
    settled_shares(s, r, &facts, &mut out);
    clutch_shares(s, r, &facts, &mut out);
    take_up_stops(s, r, &facts, &mut out);
    slack_is_reported(r, &mut out);
    // The standard verdicts (safety factor, sag, motor rating) judge the
    // generated design, which is drawn at random and may well overload its
    // motor; they are not invariants of a correct simulation.
    let overshoot = rigid_speed_loop_error(s);
    for v in r.verdicts.iter().filter(|v| !v.standard) {
        // The stop verdict judges the design (a short travel is drawn to
        // reach its stop); what the model owes is that it fails exactly when
        // a stop force above its limit was recorded (`take_up_stops`).
        if v.text
            .starts_with("the take-up carriage is not held at its end stops")
        {
            continue;
        }
        // A VFD's PI loop cannot follow the end of a start curve, where the
        // acceleration falls, without an error (a type-2 loop's error grows
        // with the curve's jerk); a drive that misses the start verdict's
        // tolerance that way is a finding about the design, not about the
        // simulator. The rigid-drive prediction says which way the verdict
        // must go wherever it is clear of the tolerance's edge.
        if let (true, Some(error)) = (v.text.starts_with("the start completes"), overshoot) {
            let tolerance = v.tolerance / v.target.abs();
            if error.abs() > tolerance + SPEED_LOOP_BAND && v.passed {
                push(
                    &mut out,
                    "built-in verdict",
                    format!(
                        "`{}` passed with value {} at {:.3} s, but a rigid drive's speed loop ends the curve {:+.3} % off its target",
                        v.text, v.value, v.time, 100.0 * error
                    ),
                );
            }
            if error.abs() >= tolerance - SPEED_LOOP_BAND {
                continue;
            }
        }
        if v.passed {
            continue;
        }
        // A drive pulley slipping as the carriage hits its end stop judges
        // the design, not the simulator: falling outward, the counterweight
        // is braked by the take-up element's damping `c_j 2 y_dot` as well as
        // its stretch, and that force goes when the carriage stops (at once
        // at the rigid stop, over the buffer's stroke at a real one), which
        // the fixed take-up's counterweight sizing the generator uses for a
        // short travel does not cover (seed 7372: 2 x 0.146 m/s x 5.6e5
        // N*s/m = 164 kN of the 160 kN the loose side lost; docs/model.md,
        // "Take-up stops").
        if v.text.starts_with("no slip on the drive pulley") && at_a_stop_hit(r, v.time) {
            continue;
        }
        // A drive pulley the checker said would slip (or fall below its
        // required margin) judges the design: `convc check` warned, which is
        // all a design check owes (seed 7696: a tail drive's loose side in a
        // ramp faster than its take-up can answer, `loose_side_drop`).
        if v.text.starts_with("no slip on the drive pulley") && slip_was_warned(s, &v.text) {
            continue;
        }
        push(
            &mut out,
            "built-in verdict",
            format!("`{}` failed: value {} at {:.3} s", v.text, v.value, v.time),
        );
    }
    out
}

/// Whether `conv::design::pulley_slip` warns about the drive a slip
/// verdict names (the name between its first pair of backticks; the only
/// drive when it names none).
fn slip_was_warned(s: &Scenario, verdict: &str) -> bool {
    let named = verdict.split('`').nth(1);
    conv_model::design::pulley_slip::check(s)
        .iter()
        .any(|d| match named {
            Some(name) => d.message.contains(&format!("drive `{name}` ")),
            None => true,
        })
}

/// Motor work = change of stored energy + every loss.
fn energy(r: &SimResult, out: &mut Vec<Violation>) {
    let e = &r.summary.energy;
    let (relative, gross) = gross_relative_residual(e);
    // A NaN residual fails too.
    let within = relative.abs() <= ENERGY_RESIDUAL;
    if !within {
        push(
            out,
            "energy balance",
            format!(
                "residual {:.4e} J is {relative:.3e} of the {gross:.4e} J that flowed (motor work {:.4e} J), above {ENERGY_RESIDUAL:e}",
                e.residual, e.motor_work
            ),
        );
    }
}

/// The energy residual relative to the gross energy that flowed, and that
/// gross flow. On a downhill belt the motor may do little work while gravity
/// releases much more into the losses, and the residual is an error of those
/// flows, not of the motor work alone.
pub fn gross_relative_residual(e: &conv_sim::summary::EnergyBalance) -> (f64, f64) {
    let gross = e.motor_work.abs()
        + e.stored_change.abs()
        + e.clutch_heat.abs()
        + e.drive_losses.abs()
        + e.belt_damping.abs()
        + e.resistance_work.abs()
        + e.pulley_slip_heat.abs()
        + e.events.abs();
    (e.residual / gross.max(f64::MIN_POSITIVE), gross)
}

/// No loss may be negative: the clutch heat never decreases, the clutch never
/// passes torque against its slip, and every loss integral ends non-negative.
fn second_law(r: &SimResult, f: &Facts, out: &mut Vec<Violation>) {
    let e = &r.summary.energy;
    let scale = e.motor_work.abs().max(1.0);
    for (name, value) in [
        ("clutch heat", e.clutch_heat),
        ("drive losses", e.drive_losses),
        ("belt damping", e.belt_damping),
        ("resistance work", e.resistance_work),
        ("pulley slip heat", e.pulley_slip_heat),
    ] {
        if value < -1e-9 * scale {
            push(
                out,
                "second law",
                format!("{name} ends at {value:.4e} J (negative)"),
            );
        }
    }
    let t = &r.trace;
    // Each drive's own clutch (issue 8: several AMT drives, each clutch's
    // heat its own quadrature).
    for d in &t.drives {
        clutch_second_law(t, d, f, scale, out);
    }
}

/// One drive's clutch: its heat never steps back, its torque never acts
/// against its slip. `scale` is the run's motor work (J, at least 1).
fn clutch_second_law(
    t: &conv_sim::trace::Trace,
    d: &conv_sim::trace::DriveSeries,
    f: &Facts,
    scale: f64,
    out: &mut Vec<Violation>,
) {
    // The heat is a quadrature, integrated to the run's relative tolerance
    // (1e-6, the default every generated case uses): between two outputs it
    // may step back by that much of its value without any negative rate
    // (the rate itself is checked at every output by the simulator,
    // `conv::sim::second_law`). Ten times rtol of the value, plus roundoff
    // of the whole flow, separates integration error from a loss of the
    // wrong sign (seed 7095 steps back 3e-7 of its 6.6 kJ in a hold).
    for i in 1..t.len() {
        let heat_tol = 1e-9 * scale + 1e-5 * d.clutch_heat[i - 1].abs();
        if d.clutch_heat[i] < d.clutch_heat[i - 1] - heat_tol {
            push(
                out,
                "second law",
                format!(
                    "drive `{}`: clutch heat falls from {:.6e} J to {:.6e} J at {:.3} s ({})",
                    d.name,
                    d.clutch_heat[i - 1],
                    d.clutch_heat[i],
                    t.time[i],
                    t.phase[i].name()
                ),
            );
            break;
        }
    }
    // The power into the clutch facings, T_c (w_m - w_i), is the heat rate:
    // a clutch passes torque in the direction of its slip.
    for i in 0..t.len() {
        let power = d.clutch_torque[i] * d.clutch_slip[i];
        let tol = 1e-7 * f.torque_scale * (d.motor_speed[i].abs() + 1.0);
        if power < -tol {
            push(
                out,
                "second law",
                format!(
                    "drive `{}`: clutch torque {:.4e} N*m against its slip {:.4e} rad/s at {:.3} s ({}): {:.4e} W",
                    d.name,
                    d.clutch_torque[i],
                    d.clutch_slip[i],
                    t.time[i],
                    t.phase[i].name(),
                    power
                ),
            );
            break;
        }
    }
}

/// The belt is tension-only (`element_law`): no element may carry
/// compression, and a slack element is reported by the run's warning
/// exactly when the summary lists slack elements.
fn slack_is_reported(r: &SimResult, out: &mut Vec<Violation>) {
    let least = r
        .summary
        .envelope
        .iter()
        .map(|e| e.min.value)
        .fold(f64::INFINITY, f64::min);
    if least < 0.0 {
        push(
            out,
            "slack is reported",
            format!("an element carries compression, {least:.4e} N"),
        );
    }
    let warned = r
        .summary
        .warnings
        .iter()
        .any(|w| w.code == "conv::sim::slack");
    let slack = !r.summary.slack.is_empty();
    if warned != slack {
        push(
            out,
            "slack is reported",
            format!(
                "slack warning {warned}, {} slack elements",
                r.summary.slack.len()
            ),
        );
    }
}

/// The clutch follows the programme: open (no torque) when the shift
/// sequence opens it, locked at the end of every hold long enough to close
/// the slip.
/// Every AMT drive's: the one TCU shifts them all at the programme's phase
/// boundaries (docs/model.md, "Several AMT drives").
fn clutch_programme(s: &Scenario, r: &SimResult, f: &Facts, out: &mut Vec<Violation>) {
    for dr in &r.trace.drives {
        if let Some(d) = s.drives.get(dr.index) {
            clutch_programme_of(s, r, d, dr, f, out);
        }
    }
}

fn clutch_programme_of(
    s: &Scenario,
    r: &SimResult,
    d: &conv_sema::scenario::Drive,
    dr: &conv_sim::trace::DriveSeries,
    f: &Facts,
    out: &mut Vec<Violation>,
) {
    let (Some(clutch), Start::Segmented(seg)) = (&d.clutch, &s.start) else {
        return;
    };
    let t = &r.trace;
    let dry = matches!(clutch, Clutch::Dry(_));
    // An ideal clutch has no torque from the end of the release to the end
    // of the gap; a dry clutch's actuator lags, so it is judged in the
    // close-gap phase only (the generator leaves eight actuator time
    // constants before it).
    for i in 0..t.len() {
        let open = match t.phase[i] {
            PhaseKind::Open | PhaseKind::Neutral | PhaseKind::Select | PhaseKind::EngageGear => {
                !dry
            }
            PhaseKind::CloseGap => true,
            _ => false,
        };
        let limit = if dry { 1e-3 } else { 1e-9 } * f.torque_scale;
        if open && dr.clutch_torque[i].abs() > limit {
            push(
                out,
                "clutch opens when commanded",
                format!(
                    "drive `{}`: clutch torque {:.4e} N*m at {:.3} s in the {} phase (the programme has opened the clutch)",
                    d.name,
                    dr.clutch_torque[i],
                    t.time[i],
                    t.phase[i].name()
                ),
            );
            break;
        }
    }
    // The TCU closes the slip over half the hold at a constant acceleration
    // (docs/model.md); a belt still ringing from a ramp shorter than its
    // lowest period can pull the output back faster than that, so the lock
    // is owed only where ramp and hold both last at least that period (and
    // the hold a few outputs).
    let period = lowest_period_bound(s);
    let min_hold = (4.0 * s.simulate.output_every.si).max(0.5).max(period);
    for (k, step) in seg.gears.iter().enumerate() {
        if step.hold.si < min_hold || step.ramp.si < period {
            continue;
        }
        let gear = k as u32 + 1;
        let Some(i) = (0..t.len())
            .rev()
            .find(|&i| t.phase[i] == PhaseKind::Hold && t.gear[i] == gear)
        else {
            push(
                out,
                "clutch locked after each hold",
                format!("drive `{}`: no output in gear {gear}'s hold", d.name),
            );
            continue;
        };
        let slip = dr.clutch_slip[i];
        if slip.abs() > 1e-6 * dr.motor_speed[i].abs() + 1e-9 {
            push(
                out,
                "clutch locked after each hold",
                format!(
                    "drive `{}`, gear {gear}: clutch still slips {slip:.4e} rad/s at {:.3} s, the end of its {:.3} s hold",
                    d.name, t.time[i], step.hold.si
                ),
            );
        }
    }
    let slip = last(&dr.clutch_slip);
    if slip.abs() > 1e-6 * last(&dr.motor_speed).abs() + 1e-9 {
        push(
            out,
            "clutch locked after each hold",
            format!(
                "drive `{}`: the clutch still slips {slip:.4e} rad/s at the end of the run",
                d.name
            ),
        );
    }
}

/// An upper bound of the belt's lowest period: the loop as a uniform string
/// of its total mass and compliance, held at the drive and free at the
/// take-up, rings at a quarter wave, T = 4 sqrt(m C); a drive that is free
/// too (or a fixed take-up) only raises the frequency.
pub fn lowest_period_bound(s: &Scenario) -> f64 {
    let ring = conv_model::ring::discretise(s);
    let compliance: f64 = ring.elements.iter().map(|e| 1.0 / e.stiffness).sum();
    4.0 * (s.belt.total_mass() * compliance).sqrt()
}

/// F_1 - F_2 = resistance + net lift at constant speed; a gravity take-up
/// holds its strand at F_t / 2; a fixed take-up keeps the loop's length.
fn settled_statics(s: &Scenario, r: &SimResult, f: &Facts, out: &mut Vec<Violation>) {
    let t = &r.trace;
    let d = &t.drives[0];
    let loose = last(&d.loose_tension);
    let v = last(&d.output_speed) * f.rim;
    let expected = f.resistance * (v / f.smoothing).tanh() + f.lift;
    let strand = s.take_up.strand_tension();
    let scale = f.resistance + f.lift.abs() + strand;
    // With several drives each pulley pulls its share; their tension
    // differences together balance the belt (issue 8).
    let pulled: f64 = t
        .drives
        .iter()
        .map(|d| last(&d.tight_tension) - last(&d.loose_tension))
        .sum();
    if (pulled - expected).abs() > STATICS * scale {
        push(
            out,
            "settled statics",
            format!(
                "sum of F1 - F2 over {} drive(s) = {:.6e} N at the end, statics give resistance + lift = {:.6e} N + {:.6e} N = {:.6e} N",
                t.drives.len(),
                pulled,
                f.resistance * (v / f.smoothing).tanh(),
                f.lift,
                expected
            ),
        );
    }
    let take_up_loose = s.take_up.at().element + 1 == s.belt.elements.len()
        && s.take_up.at().end == conv_sema::scenario::End::End;
    match &s.take_up {
        // Held at its stop, the take-up no longer sets the tension
        // (`take_up_stops` judges the loop's length instead).
        TakeUp::Gravity { force, .. } if take_up_loose && !held_at_end(r) => {
            if (loose - force.si / 2.0).abs() > STATICS * scale {
                push(
                    out,
                    "settled statics",
                    format!(
                        "loose side {:.6e} N at the end, the gravity take-up gives F_t / 2 = {:.6e} N",
                        loose,
                        force.si / 2.0
                    ),
                );
            }
        }
        TakeUp::Fixed { .. } => {
            // The loop's length is fixed: sum over the elements of
            // (T_final - T_rest) / k is zero once the damping forces have
            // died out (the displacements telescope round the ring).
            let (_, stretch, compliance) = stretch_against_rest(s, r, strand);
            let mean_change = stretch / compliance;
            if mean_change.abs() > STATICS * scale {
                push(
                    out,
                    "settled statics",
                    format!(
                        "the fixed take-up's loop changed length: the final tensions imply a mean change of {mean_change:.4e} N against rest"
                    ),
                );
            }
        }
        // A winch holds its set tension once settled, as the counterweight
        // holds F_t / 2: its tension error decays as exp(-omega_b t), and the
        // generator settles for 12 / omega_b (e^-12 of the error is left).
        TakeUp::Winch { set_tension, .. } if take_up_loose => {
            if (loose - set_tension.si).abs() > STATICS * scale {
                push(
                    out,
                    "settled statics",
                    format!(
                        "loose side {:.6e} N at the end, the winch take-up holds T_set = {:.6e} N",
                        loose, set_tension.si
                    ),
                );
            }
        }
        TakeUp::Gravity { .. } | TakeUp::Winch { .. } => {}
    }
}

/// One drive's chain as the settled-drive invariant reads it.
struct ChainFacts {
    rim: f64,
    reducer_efficiency: f64,
    gear_efficiency: f64,
    top_gear: f64,
    input_damping: f64,
    output_damping: f64,
    torque_scale: f64,
}

impl ChainFacts {
    fn of(d: &conv_sema::scenario::Drive) -> ChainFacts {
        let (gear_efficiency, top_gear, input_damping, output_damping) = match &d.gearbox {
            Some(g) => (
                g.efficiency.si,
                g.gears.last().map_or(1.0, |x| x.si),
                g.input_damping.si,
                g.output_damping.si,
            ),
            None => (1.0, 1.0, 0.0, 0.0),
        };
        ChainFacts {
            rim: d.pulley.radius.si / d.reducer.ratio.si,
            reducer_efficiency: d.reducer.efficiency.si,
            gear_efficiency,
            top_gear,
            input_damping,
            output_damping,
            torque_scale: match &d.motor {
                Motor::Induction(m) => m.breakdown_torque.si,
                Motor::Vfd(v) => v.max_torque.si,
            },
        }
    }
}

/// Every drive at the end: its torque balances its own pulley's tension
/// difference through its chain's efficiencies and damping (per-drive
/// settled statics, issue 8); a VFD with its own loop sits at its reference,
/// lowered by its droop line `d n_rated T / T_lim`; an induction motor sits
/// on its Kloss curve.
fn settled_drive(s: &Scenario, r: &SimResult, _f: &Facts, out: &mut Vec<Violation>) {
    for d in &r.trace.drives {
        let Some(drive) = s.drives.get(d.index) else {
            continue;
        };
        settled_chain(drive, d, out);
    }
}

fn settled_chain(
    drive: &conv_sema::scenario::Drive,
    d: &conv_sim::trace::DriveSeries,
    out: &mut Vec<Violation>,
) {
    let f = ChainFacts::of(drive);
    let (tight, loose) = (last(&d.tight_tension), last(&d.loose_tension));
    let w_o = last(&d.output_speed);
    let w_m = last(&d.motor_speed);
    let i_g = if drive.gearbox.is_some() {
        f.top_gear
    } else {
        1.0
    };
    // A transmission stage loses (1 - eta) of the power it passes, whichever
    // way it flows: the torque on the side the power comes from is the
    // other side's divided by eta when it flows toward the belt, multiplied
    // by eta when the belt drives the motor (a downhill belt).
    let through = |torque: f64, eta: f64| {
        if torque * w_o >= 0.0 {
            torque / eta
        } else {
            torque * eta
        }
    };
    // Output shaft: i_g T_mesh = L + C_o w_o (through eta_g), with
    // L = (F1 - F2) r_d / i_r through eta_r; input shaft: T_m = T_mesh + C_i w_i
    // (clutch locked, constant speed).
    let load = through((tight - loose) * f.rim, f.reducer_efficiency);
    let expected_torque =
        through(load + f.output_damping * w_o, f.gear_efficiency) / i_g + f.input_damping * w_m;
    let motor_torque = last(&d.motor_torque);
    if (motor_torque - expected_torque).abs() > STATICS * f.torque_scale.max(expected_torque.abs())
    {
        push(
            out,
            "settled drive",
            format!(
                "drive `{}`: motor torque {motor_torque:.6e} N*m at the end; its pulley's F1 - F2 = {:.6e} N through its chain needs {expected_torque:.6e} N*m",
                drive.name,
                tight - loose
            ),
        );
    }
    if (w_m - i_g * w_o).abs() > 1e-6 * w_m.abs() + 1e-9 {
        push(
            out,
            "settled drive",
            format!(
                "drive `{}`: motor {w_m:.6e} rad/s and output shaft {w_o:.6e} rad/s do not turn as one through gear ratio {i_g}",
                drive.name
            ),
        );
    }
    match &drive.motor {
        // A follower has no speed loop: its speed is the belt's.
        Motor::Vfd(_) if drive.follows.is_some() => {}
        Motor::Vfd(v) => {
            let droop = v.droop.si * v.rated_speed.si / v.max_torque.si;
            let target = v.rated_speed.si - droop * motor_torque;
            if ((w_m - target) / target).abs() > SPEED_CONTROL {
                push(
                    out,
                    "speed control settles",
                    format!(
                        "drive `{}`: VFD motor at {:.6} rpm at the end, its target (less its droop) is {:.6} rpm ({:+.3} %)",
                        drive.name,
                        w_m * 30.0 / std::f64::consts::PI,
                        target * 30.0 / std::f64::consts::PI,
                        100.0 * (w_m - target) / target
                    ),
                );
            }
        }
        Motor::Induction(m) => {
            // On the Kloss curve (eq. 25) at the measured speed.
            let n1 = m.synchronous_speed.si;
            let (t_max, s_m) = (m.breakdown_torque.si, m.critical_slip.si);
            let slip = (n1 - w_m) / n1;
            let kloss = 2.0 * t_max * slip * s_m / (slip * slip + s_m * s_m);
            if (kloss - motor_torque).abs() > 1e-6 * t_max {
                push(
                    out,
                    "settled drive",
                    format!(
                        "drive `{}`: motor torque {motor_torque:.6e} N*m is off its Kloss curve ({kloss:.6e} N*m at {w_m:.6e} rad/s)",
                        drive.name
                    ),
                );
            }
        }
    }
}

/// A follower's torque is `torque_ratio` times the programme drive's,
/// within its own limit, at every output from its `start_delay` on, and
/// zero before (docs/model.md, "Master-follower").
fn follower_torque(s: &Scenario, r: &SimResult, out: &mut Vec<Violation>) {
    let t = &r.trace;
    let Some(master) = t.drives.first() else {
        return;
    };
    for d in t.drives.iter().skip(1) {
        let Some(drive) = s.drives.get(d.index) else {
            continue;
        };
        let (Some(follows), Motor::Vfd(v)) = (&drive.follows, &drive.motor) else {
            continue;
        };
        let ratio = follows.torque_ratio.si;
        let limit = v.max_torque.si;
        let delay = drive.start_delay.si;
        for (i, &time) in t.time.iter().enumerate() {
            // The solver restarts at the delay; an output on it may be
            // either side.
            if (time - delay).abs() <= 1e-9 * delay.max(1.0) {
                continue;
            }
            let expected = if time < delay {
                0.0
            } else {
                (ratio * master.motor_torque[i]).clamp(-limit, limit)
            };
            if (d.motor_torque[i] - expected).abs() > 1e-9 * limit {
                push(
                    out,
                    "follower torque ratio",
                    format!(
                        "drive `{}` at {time:.3} s: torque {:.6e} N*m, {ratio} x the master's {:.6e} N*m is {expected:.6e} N*m",
                        drive.name, d.motor_torque[i], master.motor_torque[i]
                    ),
                );
                return;
            }
        }
    }
}

/// The design checks' load-sharing law (`conv_model::load_sharing`, the one
/// formula every per-drive check judges by) gives the settled pulley forces
/// the run settles to, where the law is a torque law (master-follower). A
/// droop line's share is not held to it: its torque moves by `T_lim / d`
/// per unit of relative speed error, so the speed loops' own settling
/// tolerance (`SPEED_CONTROL`) already allows a fifth of `T_lim` at d = 0.5 %
/// (docs/validation.md, "Generated scenarios"); each droop drive is held to
/// its own droop line instead (`settled_drive`), and all together to the
/// belt's statics (`settled_statics`).
fn settled_shares(s: &Scenario, r: &SimResult, f: &Facts, out: &mut Vec<Violation>) {
    let t = &r.trace;
    let droops = s
        .drives
        .iter()
        .any(|d| matches!(&d.motor, Motor::Vfd(v) if v.droop.si > 0.0));
    // AMT drives share by their motors once locked (`clutch_shares`).
    let clutches = s.drives.iter().skip(1).any(|d| d.clutch.is_some());
    if t.drives.len() < 2 || droops || clutches {
        return;
    }
    let Some(mut point) = conv_model::load_sharing::settled_point(s) else {
        return;
    };
    let head = &t.drives[0];
    point.speed = last(&head.output_speed) * f.rim;
    let mut load = conv_model::load_sharing::BeltLoad::of(s);
    // The resistance at the settled speed (its tanh smoothing) and the
    // physical lift, as the settled statics take them.
    load.resistance = f.resistance * (point.speed / f.smoothing).tanh();
    load.lift = f.lift;
    let splits = conv_model::load_sharing::splits(s, &load, point);
    let [split] = splits.as_slice() else {
        return;
    };
    let scale = f.resistance + f.lift.abs() + s.take_up.strand_tension();
    for d in &t.drives {
        let Some(share) = split.share(d.index) else {
            continue;
        };
        let pulled = last(&d.tight_tension) - last(&d.loose_tension);
        if (pulled - share.force).abs() > STATICS * scale {
            push(
                out,
                "settled shares",
                format!(
                    "drive `{}` pulls F1 - F2 = {pulled:.6e} N at the end; load_sharing ({}) gives {:.6e} N",
                    d.name,
                    share.law.describe(),
                    share.force
                ),
            );
        }
    }
}

/// Compares a run with N units against the same conveyor with 2N: statics are
/// exact for any N, so the settled values agree closely; the start's peaks
/// differ by the lumping error of the belt's waves, bounded by `peak_bound`.
pub fn compare_refined(coarse: &SimResult, fine: &SimResult, peak_bound: f64) -> Vec<Violation> {
    let mut out = Vec::new();
    let (a, b) = (&coarse.trace.drives[0], &fine.trace.drives[0]);
    let scale = last(&a.tight_tension)
        .abs()
        .max(last(&a.loose_tension).abs());
    for (name, x, y) in [
        ("tight side", last(&a.tight_tension), last(&b.tight_tension)),
        ("loose side", last(&a.loose_tension), last(&b.loose_tension)),
    ] {
        if (x - y).abs() > STATICS * scale {
            push(
                &mut out,
                "N and 2N units agree",
                format!("final {name}: {x:.6e} N with N units, {y:.6e} N with 2N"),
            );
        }
    }
    let (va, vb) = (last(&a.output_speed), last(&b.output_speed));
    if (va - vb).abs() > SPEED_CONTROL * va.abs().max(1e-9) {
        push(
            &mut out,
            "N and 2N units agree",
            format!("final output speed: {va:.6e} rad/s with N units, {vb:.6e} with 2N"),
        );
    }
    let peak = |v: &[f64]| v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let (pa, pb) = (peak(&a.tight_tension), peak(&b.tight_tension));
    if (pa - pb).abs() > peak_bound * pa.abs() {
        push(
            &mut out,
            "N and 2N units agree",
            format!(
                "peak tight side: {pa:.6e} N with N units, {pb:.6e} N with 2N ({:+.2} %, bound {:.1} %)",
                100.0 * (pb - pa) / pa,
                100.0 * peak_bound
            ),
        );
    }
    out
}

/// How far from the start verdict's tolerance the rigid-drive prediction of
/// a VFD's speed-loop error must be for the verdict's outcome to be
/// required, as a fraction of the target speed. The rigid drive leaves out
/// the belt's elasticity, the resistance's smoothing through zero speed and
/// the take-up's motion. Over the 103 single-VFD curve starts among seeds
/// 7000-7399 it predicts the elastic run's error at end_of_start within
/// 0.15 % of the target speed (the worst, seed 7167: +0.80 % for +0.95 %;
/// seed 7245: +1.97 % for +2.04 %), and the band leaves 0.1 % beyond that.
pub const SPEED_LOOP_BAND: f64 = 2.5e-3;

/// The relative speed error, (w_m - w_ref) / w_ref, at which a VFD following
/// a start curve ends that curve, predicted for a rigid drive: the belt, its
/// load, idler rolls and loop pulleys, the reducer and the pulley reduced to
/// the motor shaft as one inertia J, the running load L (resistance and net
/// lift through the reducer) from the first motion on, and the PI law of
/// docs/model.md section 2 with its torque limit and back-calculation,
///
///     J w_dot = T_m - L,   T_u = K_p e + z,   T_m = clamp(T_u, +-T_lim),
///     z_dot = (K_p / T_i) e + (T_m - T_u) / T_i,   e = w_ref - w,
///
/// integrated with explicit Euler steps far below the loop's time scale.
/// `None` for any other drive (an induction motor, a segmented start, a
/// gearbox, several drives, droop).
pub fn rigid_speed_loop_error(s: &Scenario) -> Option<f64> {
    let Start::Curve(_) = &s.start else {
        return None;
    };
    let (head, drive) = s.programme_drive()?;
    let Motor::Vfd(v) = &drive.motor else {
        return None;
    };
    if drive.gearbox.is_some() || drive.clutch.is_some() || v.droop.si != 0.0 {
        return None;
    }
    let rim = drive.pulley.radius.si / drive.reducer.ratio.si;
    // Followers with the head's rim ratio (the generator's like chains) add
    // `torque_ratio` times the head's torque, within their own limit, from
    // their start delay on, and their chains' inertia (issue 8); any other
    // further drive leaves the start unpredicted.
    let mut followers = Vec::new();
    for (k, d) in s.drives.iter().enumerate() {
        if k == head {
            continue;
        }
        let (Some(f), Motor::Vfd(fv)) = (&d.follows, &d.motor) else {
            return None;
        };
        let follower_rim = d.pulley.radius.si / d.reducer.ratio.si;
        if (follower_rim - rim).abs() > 1e-12 * rim
            || d.reducer.efficiency.si != drive.reducer.efficiency.si
        {
            return None;
        }
        let inertia = fv.rotor_inertia.si
            + (d.reducer.inertia.si + d.pulley.inertia.si) / d.reducer.ratio.si.powi(2);
        followers.push((
            f.torque_ratio.si,
            fv.max_torque.si,
            d.start_delay.si,
            inertia,
        ));
    }
    let programme = conv_model::programme::Programme::from_scenario(s).ok()?;
    let target = programme.final_speed();
    if target <= 0.0 {
        return None;
    }
    let belt_mass: f64 = s
        .belt
        .elements
        .iter()
        .map(|e| match e {
            conv_sema::scenario::BeltElement::Segment(seg) => seg.moving_mass(),
            conv_sema::scenario::BeltElement::Pulley(p) => p.mass.si,
        })
        .sum();
    let inertia = v.rotor_inertia.si
        + (drive.reducer.inertia.si + drive.pulley.inertia.si) / drive.reducer.ratio.si.powi(2)
        + belt_mass * rim * rim
        + followers.iter().map(|f| f.3).sum::<f64>();
    let facts = Facts::of(s);
    let load = (facts.resistance + facts.lift) * rim / drive.reducer.efficiency.si;
    let (gain, integral_time, limit) = (v.speed_gain.si, v.integral_time.si, v.max_torque.si);
    let scale = v.rated_speed.si / target;
    let end = programme.end_of_start;
    // The loop's fastest time scale is J / K_p (or T_i); a hundredth of it
    // per step keeps the explicit steps accurate, and a loop too fast for
    // five million steps is left unpredicted (its error is negligible).
    let fastest = (inertia / gain).min(integral_time);
    let steps = (end / (1e-2 * fastest)).clamp(2e5, 5e6).ceil();
    let dt = end / steps;
    if dt > 0.05 * fastest {
        return None;
    }
    let (mut w, mut z) = (0.0_f64, 0.0_f64);
    for k in 0..steps as usize {
        let t = k as f64 * dt;
        let reference = scale * programme.speed(t);
        let error = reference - w;
        let unlimited = gain * error + z;
        let master = unlimited.clamp(-limit, limit);
        z += dt * (gain / integral_time * error + (master - unlimited) / integral_time);
        let torque = master
            + followers
                .iter()
                .filter(|f| t >= f.2)
                .map(|f| (f.0 * master).clamp(-f.1, f.1))
                .sum::<f64>();
        // At rest the belt's static load holds it until the motor overcomes it.
        if w > 0.0 || torque > load {
            w = (w + dt * (torque - load) / inertia).max(0.0);
        }
    }
    let reference = scale * programme.speed(end);
    Some((w - reference) / reference)
}

/// Whether the gravity carriage is held at an end stop when the run ends.
fn held_at_end(r: &SimResult) -> bool {
    r.summary
        .take_up
        .as_ref()
        .is_some_and(|t| t.stops.held_at_end.is_some())
}

/// A further AMT drive's settled share (issue 8). Locked, each induction
/// motor sits on its Kloss curve at the speed its gears give its rim
/// (docs/model.md, "Locked, the shares are the motors'"). The generator's
/// further AMT drive is the programme drive's chain scaled by f in every
/// torque, damping and inertia referred to the motor, with the same ratio
/// from motor to rim in every gear (`conveyor::FurtherAmtSpec`), so its
/// pulley force at motor speed w is `F_t(w) = f F_h(w)`, `F_h` the head's
/// chain statics (`settled_chain`) solved for the pulley force. With the
/// share `s = f / (1 + f)` that `clutch_drive_shares` gives from the rim
/// capacities, `F_t - s (F_h + F_t) = s (F_h(w_t) - F_h(w_h))`: the tail's
/// share is `s` exactly where both motors turn at one speed, and off it only
/// by what the head's curve gives for the two motors' difference of speed
/// (each pulley's creep, at most about `v_c` of rim speed). That difference,
/// evaluated at the run's own motor speeds, plus the statics tolerance, is
/// the bound. VFD AMT drives hold their rated speeds with PI loops, which
/// leave the split to their integrals' histories: not judged.
fn clutch_shares(s: &Scenario, r: &SimResult, f: &Facts, out: &mut Vec<Violation>) {
    let t = &r.trace;
    if t.drives.len() != 2 {
        return;
    }
    let (Some(head), Some(tail)) = (
        s.drives.get(t.drives[0].index),
        s.drives.get(t.drives[1].index),
    ) else {
        return;
    };
    let (Motor::Induction(m), Some(_), Some(_)) = (&head.motor, &head.clutch, &tail.clutch) else {
        return;
    };
    let (Ok(hp), Ok(tp)) = (
        conv_model::drive::DriveParams::from_scenario(head),
        conv_model::drive::DriveParams::from_scenario(tail),
    ) else {
        return;
    };
    let Some(shares) = conv_model::load_sharing::clutch_drive_shares(0, &[&hp, &tp]) else {
        return;
    };
    let share = shares[1];
    let hc = ChainFacts::of(head);
    // The head's pulley force at motor speed w, locked in its top gear,
    // power toward the belt (settled_chain's balance solved for F1 - F2).
    let head_force = |w: f64| {
        let n1 = m.synchronous_speed.si;
        let slip = (n1 - w) / n1;
        let (t_max, s_m) = (m.breakdown_torque.si, m.critical_slip.si);
        let torque = 2.0 * t_max * slip * s_m / (slip * slip + s_m * s_m);
        let w_o = w / hc.top_gear;
        hc.reducer_efficiency / hc.rim
            * (hc.gear_efficiency * hc.top_gear * (torque - hc.input_damping * w)
                - hc.output_damping * w_o)
    };
    let (dh, dt) = (&t.drives[0], &t.drives[1]);
    let pulled = |d: &conv_sim::trace::DriveSeries| last(&d.tight_tension) - last(&d.loose_tension);
    let (f_h, f_t) = (pulled(dh), pulled(dt));
    let (w_h, w_t) = (last(&dh.motor_speed), last(&dt.motor_speed));
    let deviation = f_t - share * (f_h + f_t);
    let explained = share * (head_force(w_t) - head_force(w_h)).abs();
    let scale = f.resistance + f.lift.abs() + s.take_up.strand_tension();
    if (deviation.abs() - explained).max(0.0) > STATICS * scale || !deviation.is_finite() {
        push(
            out,
            "AMT clutch shares",
            format!(
                "drive `{}` pulls {f_t:.6e} N of {:.6e} N at the end, {:.4} of it; clutch_drive_shares gives {share:.4}; the motors' speeds ({w_h:.6e}, {w_t:.6e} rad/s) explain {explained:.4e} N of the {deviation:.4e} N off it",
                tail.name,
                f_h + f_t,
                f_t / (f_h + f_t)
            ),
        );
    }
}

/// A gravity take-up's end stops (docs/model.md, "Take-up stops"): the
/// carriage never passes `travel`; the stop force is >= 0 at every output,
/// and non-zero only with the carriage at a stop; the built-in stop verdict
/// fails exactly when a stop force above its limit was recorded, and the
/// take-up travel verdict (|y| <= travel) holds, the stop being the limit;
/// the summary counts a hit whenever an output finds the carriage at a
/// stop. Settled, the loop's length closes: the elements' stretch from rest
/// is the path the carriage added, `sum (T_j - T_j,rest) / k_j = 2 y` (free
/// or held; held, that fixes the take-up's tension, and the stop carries
/// `sign(y) (F_t - 2 T_tu)`).
/// The belt's stretch at the end against its rest, `sum (T_final - T_rest) / k`,
/// and the loop's compliance `sum 1 / k`, with the rest tensions built from the
/// take-up's strand tension `strand` at its element and the nodes' gravity
/// between; also the take-up element. A fixed take-up's loop keeps its length
/// (the stretch is zero), a gravity take-up's carriage takes up twice its path.
fn stretch_against_rest(s: &Scenario, r: &SimResult, strand: f64) -> (usize, f64, f64) {
    let ring = conv_model::ring::discretise(s);
    let n = ring.len();
    let tu = ring.take_up_element.unwrap_or(n - 1);
    let mut rest = vec![0.0; n];
    rest[tu] = strand;
    for j in tu + 1..n {
        rest[j] = rest[j - 1] - ring.nodes[j].gravity_force;
    }
    for j in (0..tu).rev() {
        rest[j] = rest[j + 1] + ring.nodes[j + 1].gravity_force;
    }
    let (mut stretch, mut compliance) = (0.0, 0.0);
    for (j, env) in r.summary.envelope.iter().enumerate() {
        let k = ring.elements[j].stiffness;
        stretch += (env.final_value - rest[j]) / k;
        compliance += 1.0 / k;
    }
    (tu, stretch, compliance)
}

fn take_up_stops(s: &Scenario, r: &SimResult, f: &Facts, out: &mut Vec<Violation>) {
    let TakeUp::Gravity { force, travel, .. } = &s.take_up else {
        return;
    };
    let Some(summary) = &r.summary.take_up else {
        return;
    };
    let t = &r.trace;
    let (y, stop) = (&t.take_up_position, &t.take_up_stop_force);
    let scale = f.resistance + f.lift.abs() + s.take_up.strand_tension();
    let travel = travel.si;
    if travel.is_finite() {
        let at_stop = |x: f64| (x.abs() - travel).abs() <= 1e-9 * travel;
        for i in 0..t.len() {
            if y[i].abs() > travel * (1.0 + 1e-9) {
                push(
                    out,
                    "take-up end stops",
                    format!(
                        "the carriage is at {:.6e} m at {:.3} s, past its travel {travel:.6e} m",
                        y[i], t.time[i]
                    ),
                );
                break;
            }
            if stop[i] < -1e-9 * scale || (stop[i] > 0.0 && !at_stop(y[i])) {
                push(
                    out,
                    "take-up end stops",
                    format!(
                        "stop force {:.6e} N at {:.3} s with the carriage at {:.6e} m (travel {travel:.6e} m)",
                        stop[i], t.time[i], y[i]
                    ),
                );
                break;
            }
        }
        let reached = y.iter().any(|&x| at_stop(x));
        if reached && summary.stops.hits == 0 {
            push(
                out,
                "take-up end stops",
                "an output finds the carriage at its stop, the summary counts no hit".into(),
            );
        }
        let limit = s.limits.max_take_up_stop_force.si;
        let recorded = stop.iter().fold(0.0_f64, |m, &x| m.max(x)) > limit;
        for v in r.verdicts.iter().filter(|v| {
            v.text
                .starts_with("the take-up carriage is not held at its end stops")
        }) {
            if v.passed == recorded {
                push(
                    out,
                    "take-up end stops",
                    format!(
                        "`{}` {} with a largest stop force of {:.6e} N (limit {limit:.6e} N)",
                        v.text,
                        if v.passed { "passed" } else { "failed" },
                        v.value
                    ),
                );
            }
        }
        for v in r
            .verdicts
            .iter()
            .filter(|v| v.text.starts_with("take-up travel within its limit") && !v.passed)
        {
            push(
                out,
                "take-up end stops",
                format!(
                    "`{}` failed with {:.6e} m: the stop is the limit",
                    v.text, v.value
                ),
            );
        }
    }
    // The loop's length at the end: the same telescoping sum as a fixed
    // take-up's, with the carriage's path 2 y.
    let (tu, stretch, compliance) = stretch_against_rest(s, r, force.si / 2.0);
    let y_end = last(y);
    let mismatch = (stretch - 2.0 * y_end) / compliance;
    if mismatch.abs() > STATICS * scale {
        push(
            out,
            "take-up end stops",
            format!(
                "the loop's length does not close at the end: the tensions stretch it by {stretch:.6e} m, the carriage at {y_end:.6e} m adds 2 y (a mean tension of {mismatch:.4e} N unaccounted)"
            ),
        );
    }
    if let Some(at) = summary.stops.held_at_end {
        let tension = r.summary.envelope[tu].final_value;
        let expected = at.signum() * (force.si - 2.0 * tension);
        let last_force = last(stop);
        if (last_force - expected).abs() > STATICS * scale || expected < -STATICS * scale {
            push(
                out,
                "take-up end stops",
                format!(
                    "held at {at:.6e} m at the end with a stop force of {last_force:.6e} N; F_t - 2 T_tu = {:.6e} N - 2 x {tension:.6e} N gives {expected:.6e} N",
                    force.si
                ),
            );
        }
    }
}

/// Whether time `t` lies in the output interval in which the carriage hit a
/// stop (the stop force rising from 0 to above it between two outputs) or
/// the one after it.
fn at_a_stop_hit(r: &SimResult, t: f64) -> bool {
    let (time, force) = (&r.trace.time, &r.trace.take_up_stop_force);
    (1..force.len().min(time.len())).any(|i| {
        let after = time.get(i + 1).copied().unwrap_or(time[i]);
        force[i - 1] == 0.0 && force[i] > 0.0 && t >= time[i - 1] && t <= after
    })
}
