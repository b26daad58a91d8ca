//! Drives CVODE through the programme: one integration per phase, stops at
//! every output time, root-found clutch events, and the discontinuities
//! (gear change with synchroniser, clutch lock-up and break-away) applied
//! between integrations followed by a re-initialisation.

use std::time::Instant;

use conv_cvode::{LinearSolver, OdeSystem, Options, Solver, Step, Tolerance};
use conv_model::drive::{ClutchModel, MotorModel};
use conv_model::programme::{Phase, PhaseKind};
use conv_sema::scenario::Scenario;

use crate::chatter::{self, Chatter};
use crate::model::{DriveRoots, Model, TakeUpModel, ROOT_TAKE_UP};
use crate::summary::{EventSide, Recorder};
use crate::{second_law, verdict, SimError, SimResult, SolverStats};

/// The highest BDF order CVODE may use (see the comment at its use).
const MAX_BDF_ORDER: i32 = 2;

/// CVODE's safety factor on the Newton iteration's convergence test (see the
/// comment at its use).
const NONLINEAR_CONVERGENCE_COEFFICIENT: f64 = 0.05;

pub fn simulate(scenario: &Scenario, progress: &mut dyn FnMut(f64)) -> Result<SimResult, SimError> {
    let started = Instant::now();
    let mut model = Model::new(scenario)?;
    // The phases to run: the planned programme's, and once a stop's
    // condition has held, the programme planned with the stop at that time
    // (`condition.rs`).
    let mut phases: Vec<Phase> = model.programme.phases.clone();
    let dt = scenario.simulate.output_every.si;
    if dt <= 0.0 {
        return Err(SimError::Invalid(
            "simulate.output_every must be positive".into(),
        ));
    }
    let mut y = model.initial_state();
    let stored_start = model.stored_energy(&y);
    let atol = absolute_tolerances(&model, scenario);
    // The slip is known to within the speed tolerances of the two shafts it
    // is the difference of: below that, its sign is noise.
    // With several clutch drives, the coarsest of their resolutions.
    model.slip_resolution = (0..model.drive_count())
        .filter(|&k| k == 0 || model.has_clutch(k))
        .map(|k| {
            let b = &model.layout.drives[k];
            atol[b.motor_speed] + atol[b.input_speed]
        })
        .fold(0.0, f64::max);
    let mut event_energy = 0.0;
    let energy = enter_phase(&mut model, &phases[0], &mut y);
    add_event_energy(&mut event_energy, energy, &model, &y, 0.0)?;
    let mut recorder = Recorder::new(scenario, &model);
    let mut stop_recorder = crate::stop::StopRecorder::new(scenario, &model);
    model.record_only(&recorder.recorded_nodes());

    let (upper, lower) = (model.upper, model.lower);
    let len = model.layout.len;
    // The band solver pays off once the band is clearly narrower than the
    // matrix; tiny systems use the dense one.
    let banded = len > 2 * (upper + lower + 1);
    let linear_solver = if banded {
        LinearSolver::Band { upper, lower }
    } else {
        LinearSolver::Dense
    };
    let options = Options {
        rtol: scenario.simulate.rtol.si,
        atol: Tolerance::Vector(atol),
        linear_solver,
        max_steps: conv_sema::resources::MAX_SOLVER_STEPS as i64,
        max_step: scenario.simulate.max_step.si.max(0.0),
        init_step: 0.0,
        // BDF of order 3 to 5 is not A-stable: near the imaginary axis it
        // amplifies lightly damped oscillations, and the belt's Kelvin-Voigt
        // modes have damping ratios of a few per mille when the belt is
        // stiff. Order 2 is A-stable and keeps spurious ringing out of the
        // accelerations and jerks (docs/model.md, "Integrator").
        max_order: Some(MAX_BDF_ORDER),
        // Half CVODE's default of 0.1. A drive pulley's slip speed is a very
        // stiff state (its own eigenvalue -6e7 /s in the two-AMT tandem
        // start, with a tolerance of a few nm/s from `absolute_tolerances`):
        // a Newton iteration stopped at the default left it off its slow
        // manifold by tens of its tolerances, and the next step then failed
        // CVODE's error test down to h = 3e-7 s (that start at 15.305 s for
        // rtol 0.95e-6 and 0.998e-6: tests/several_drives.rs). At 0.05 none
        // of 14 tolerances from 0.95e-6 to 1.1e-6 fails, and the paper's
        // per-gear peaks stay as close to the converged reference
        // (docs/performance.md, "2026-12-22, evening").
        nonlinear_convergence_coefficient: Some(NONLINEAR_CONVERGENCE_COEFFICIENT),
    };
    let mut stats = SolverStats {
        states: len,
        band_upper: if banded { upper } else { 0 },
        band_lower: if banded { lower } else { 0 },
        ..SolverStats::default()
    };
    recorder.record(0.0, &y, &mut model)?;
    progress(0.0);
    let mut solver = Solver::new(model, 0.0, &y, options).map_err(|source| SimError::Solver {
        t: 0.0,
        phase: phases[0].kind.name(),
        step: 1,
        source,
    })?;
    let mut next_output = 1usize;
    // Events that must not repeat without progress (`chatter.rs`).
    let mut clutch_chatter = Chatter::default();
    let mut holdback_chatter = Chatter::default();
    let mut brake_chatter = Chatter::default();
    let mut take_up_chatter = Chatter::default();
    // When the further drives are switched on and when a drive trips (its
    // torque's rate jumps there: `Chain::motor_torque`), in time order.
    let mut switch_ons: Vec<f64> = {
        let model = solver.system();
        model
            .further
            .iter()
            .map(|f| f.start_delay)
            .chain(
                model
                    .trips
                    .iter()
                    .flatten()
                    .filter_map(|trip| trip.at().map(|at| at.si)),
            )
            .filter(|&t| t > 0.0)
            .collect()
    };
    switch_ons.sort_by(f64::total_cmp);

    // When a stopping belt came to rest and stays there (`stop::at_rest`):
    // the run ends then, not at `simulate.until`.
    let mut at_rest: Option<f64> = None;
    // When a holdback last locked, while it stays locked.
    let mut holdback_locked_at: Option<f64> = None;
    // When the brake last stuck, while it stays stuck.
    let mut brake_locked_at: Option<f64> = None;
    // A stop on a condition: the scenario with the stop at the time the
    // condition held, once it has (`Stop::fired_at`). From then on the run,
    // its verdicts and its summary read this scenario, whose timeline is the
    // one a stop written at that time has: the run-time timeline.
    let mut fired_scenario: Option<Scenario> = None;
    let mut index = 0;
    'phases: while index < phases.len() {
        let phase = &phases[index].clone();
        let fail = |source| SimError::Solver {
            t: phase.start,
            phase: phase.kind.name(),
            step: phase.step + 1,
            source,
        };
        if index > 0 {
            let mut y = solver.y().to_vec();
            // The peaks see both sides of the boundary (the state before it
            // in the phase that ends, after it in the one that begins):
            // `Recorder::record_event_instant`.
            recorder.record_event_instant(
                phase.start,
                &y,
                solver.system_mut(),
                EventSide::Judged,
            )?;
            let energy = enter_phase(solver.system_mut(), phase, &mut y);
            add_event_energy(&mut event_energy, energy, solver.system(), &y, phase.start)?;
            recorder.record_event_instant(
                phase.start,
                &y,
                solver.system_mut(),
                EventSide::Judged,
            )?;
            if phase.kind.is_stop() {
                stop_recorder.begin(phase.start, &y, solver.system());
                // A belt already at or below the rest speed when the stop
                // begins gives the rest root no crossing to find: it is at
                // rest now, if the resistance holds it, and the run ends
                // here (its last output is the run phase's).
                let model = solver.system();
                if model.mean_belt_speed(&y) <= model.rest_speed()
                    && crate::stop::stays_at_rest(model)
                {
                    at_rest = Some(phase.start);
                    stats.add(solver.stats());
                    solver.reinit(phase.start, &y).map_err(fail)?;
                    break 'phases;
                }
            }
            stats.add(solver.stats());
            stats.reinits += 1;
            solver.reinit(phase.start, &y).map_err(fail)?;
        }
        solver.set_stop_time(phase.end).map_err(fail)?;
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-9 * a.abs().max(1.0);
        loop {
            let t_now = solver.t();
            if t_now >= phase.end || close(t_now, phase.end) {
                break;
            }
            // A further drive switched on, or a drive tripping, inside this
            // phase: its torque starts (or starts to fall) there, so the
            // solver stops and starts afresh at that time instead of
            // stepping over the jump.
            if let Some(&at) = switch_ons.first() {
                if close(t_now, at) || t_now > at {
                    switch_ons.remove(0);
                    let y = solver.y().to_vec();
                    restart(&mut solver, &mut stats, t_now, &y, phase.end).map_err(fail)?;
                    continue;
                }
                if at < phase.end {
                    solver.set_stop_time(at).map_err(fail)?;
                }
            }
            let output_time = next_output as f64 * dt;
            let (target, is_output) = if close(output_time, phase.end) {
                (phase.end, true)
            } else if output_time < phase.end {
                (output_time, true)
            } else {
                (phase.end, false)
            };
            let step = solver.step_to(target).map_err(|source| SimError::Solver {
                t: solver.t(),
                phase: phase.kind.name(),
                step: phase.step + 1,
                source,
            })?;
            match step {
                Step::Reached(t) | Step::StopTime(t) => {
                    if is_output && close(t, target) {
                        let y = solver.y().to_vec();
                        recorder.record(t, &y, solver.system_mut())?;
                        stop_recorder.record(t, &y, solver.system());
                        next_output += 1;
                        progress(t);
                    }
                    // A carriage let go at its stop and now inside its travel
                    // goes back to the ordinary stop root (`take_up.rs`).
                    let y = solver.y().to_vec();
                    if crate::take_up::leave_stop_if_inside(solver.system_mut(), &y) {
                        restart(&mut solver, &mut stats, t, &y, phase.end).map_err(fail)?;
                    }
                }
                Step::Root { t, roots } => {
                    let mut y = solver.y().to_vec();
                    let model = solver.system_mut();
                    // The state at the root, before any event changes it.
                    recorder.record_event_instant(t, &y, model, EventSide::AtRoot)?;
                    // The stop's condition holding (`condition.rs`): the
                    // timeline is planned with the stop at `t`, and the
                    // phase loop below enters the stop's phase there as it
                    // enters a stop written at that time.
                    let condition_fired =
                        roots[model.condition_root()] < 0 && model.programme.stop.is_none();
                    if condition_fired {
                        let mut fired = scenario.clone();
                        fired.stop = fired.stop.map(|stop| stop.fired_at(t));
                        model.programme = conv_model::programme::Programme::from_scenario(&fired)
                            .map_err(|e| SimError::Invalid(e.to_string()))?;
                        fired_scenario = Some(fired);
                    }
                    // A drive's trip condition holding: it is the trip
                    // written at `t` from here, and the solver restarts at
                    // `t` as at a timed trip (its torque's rate jumps).
                    let mut trip_fired = false;
                    for k in 0..model.drive_count() {
                        let pending = model.trips[k].clone().filter(|trip| trip.at().is_none());
                        if let (Some(trip), true) = (pending, roots[model.trip_root(k)] < 0) {
                            model.trips[k] = Some(trip.fired_at(t));
                            trip_fired = true;
                        }
                    }
                    let mut pulley_roots_found = false;
                    for k in 0..model.drive_count() {
                        let r = model.drive_roots(k);
                        if roots[r.pulley_slip] != 0 {
                            recorder.note_pulley_slip_crossing(k, t, roots[r.pulley_slip] < 0);
                        }
                        if roots[r.belt_slip] < 0 {
                            recorder.note_belt_slip(k, t);
                        }
                        pulley_roots_found |= roots[r.pulley_slip] != 0 || roots[r.belt_slip] != 0;
                    }
                    // A pulley's slip reserve is exactly zero while the belt
                    // is slack on both its sides (`F_2 (e^(mu alpha) - 1) -
                    // (F_1 - F_2)` with F_1 = F_2 = 0), a root function
                    // identically zero on which CVODE's next step stops with
                    // "root found at and very near t" (CV_ILL_INPUT; a tail
                    // pulley on an empty light belt,
                    // tests/scenarios/head-tail-amt-slack-tail.conv). As for
                    // a clutch root rising from zero below, a restart at t
                    // lets its start-up check set that root function aside
                    // until it leaves zero; only then, so that an ordinary
                    // crossing keeps its integration history.
                    let pulley_root_at_zero = pulley_roots_found && {
                        let mut g = vec![0.0; model.num_roots()];
                        model.roots(t, &y, &mut g).is_ok()
                            && (0..model.drive_count()).any(|k| {
                                let r = model.drive_roots(k);
                                g[r.pulley_slip] == 0.0 || g[r.belt_slip] == 0.0
                            })
                    };
                    // The stopping belt's mean speed reaching the rest
                    // speed: if the resistance can hold it there, the belt
                    // is at rest and the run ends (`stop.rs`); if not (an
                    // incline's weight beyond it) it runs back, and the run
                    // goes on to show it.
                    if roots[model.rest_root()] < 0 && crate::stop::stays_at_rest(model) {
                        recorder.record(t, &y, model)?;
                        stop_recorder.record(t, &y, model);
                        progress(t);
                        at_rest = Some(t);
                        break 'phases;
                    }
                    // A holdback locking as its shaft turns back, or letting
                    // go as the belt pulls forward (`holdback.rs`).
                    let mut holdback_changed = false;
                    for k in 0..model.drive_count() {
                        if roots[model.holdback_root(k)] >= 0 {
                            continue;
                        }
                        if model.mode_of(k).holdback_locked {
                            crate::holdback::release(model, k);
                            holdback_locked_at = None;
                            // The belt pulls forward again from rest under
                            // the brake: it holds what it can (`brake.rs`).
                            if k == 0
                                && model.mode.phase == PhaseKind::Brake
                                && model.programme.stop.and_then(|s| s.brake).is_some()
                            {
                                let (energy, stuck) = crate::brake::lock(model, t, &mut y);
                                add_event_energy(&mut event_energy, energy, model, &y, t)?;
                                brake_locked_at = stuck.then_some(t);
                            }
                        } else {
                            let energy = crate::holdback::lock(model, k, &mut y);
                            add_event_energy(&mut event_energy, energy, model, &y, t)?;
                            holdback_locked_at = Some(t);
                        }
                        holdback_changed = true;
                        if let Some(window) = holdback_chatter.note(t, dt) {
                            return Err(SimError::EventChatter {
                                what: format!(
                                    "the holdback of `{}` locks and lets go",
                                    model.drive_params(k).name
                                ),
                                t,
                                phase: phase.kind.name(),
                                events: chatter::LIMIT,
                                window,
                            });
                        }
                    }
                    // The brake stopping its shaft and sticking, or breaking
                    // away (`brake.rs`).
                    let brake_root = model.brake_root();
                    let brake_changed = roots[brake_root] != 0;
                    if brake_changed {
                        if let Some(window) = brake_chatter.note(t, dt) {
                            return Err(SimError::EventChatter {
                                what: "the brake sticks and breaks away".to_string(),
                                t,
                                phase: phase.kind.name(),
                                events: chatter::LIMIT,
                                window,
                            });
                        }
                    }
                    if roots[brake_root] < 0 {
                        if model.mode.brake_locked {
                            crate::brake::release(model, t, &y);
                            brake_locked_at = None;
                        } else {
                            let (energy, stuck) = crate::brake::lock(model, t, &mut y);
                            add_event_energy(&mut event_energy, energy, model, &y, t)?;
                            brake_locked_at = stuck.then_some(t);
                        }
                    }
                    // The take-up's carriage reaching an end stop, or let go
                    // by it (`take_up.rs`).
                    let mut take_up_changed = false;
                    if roots[ROOT_TAKE_UP] < 0 {
                        if let Some((event, energy)) = crate::take_up::apply(model, &mut y) {
                            add_event_energy(&mut event_energy, energy, model, &y, t)?;
                            recorder.note_take_up(t, event);
                            take_up_changed = true;
                            if let Some(window) = take_up_chatter.note(t, dt) {
                                return Err(SimError::EventChatter {
                                    what: "the take-up carriage meets its end stop and leaves it"
                                        .to_string(),
                                    t,
                                    phase: phase.kind.name(),
                                    events: chatter::LIMIT,
                                    window,
                                });
                            }
                        }
                    } else {
                        // A carriage let go at its stop and now inside its
                        // travel: the ordinary root, from a restart.
                        take_up_changed = crate::take_up::leave_stop_if_inside(model, &y);
                    }
                    // A take-up root rising from zero is no event, but it may
                    // read zero again a roundoff step later ("root found at
                    // and very near t"): a restart sets it aside, as for a
                    // clutch root below.
                    take_up_changed |= roots[ROOT_TAKE_UP] > 0;
                    let mut changed = false;
                    let mut rising = false;
                    // Every drive's clutch: only a root function falling
                    // through zero is an event: the slip reaching zero in its
                    // direction, the holding limit falling below the torque.
                    // One rising from zero (as right after a lock-up, when
                    // the torque the locked system needs is just the limit)
                    // is not.
                    for k in 0..model.drive_count() {
                        let DriveRoots {
                            lock, breakaway, ..
                        } = model.drive_roots(k);
                        rising |= roots[lock] > 0 || roots[breakaway] > 0;
                        let mut this = false;
                        if roots[lock] < 0 && !model.mode_of(k).locked {
                            let (energy, locked) = lock_clutch(model, k, t, &mut y);
                            add_event_energy(&mut event_energy, energy, model, &y, t)?;
                            if locked && k == 0 {
                                recorder.note_lock(t, model.mode.step);
                            }
                            this = true;
                        } else if roots[breakaway] < 0 && model.mode_of(k).locked {
                            open_clutch(model, k, t, &y);
                            this = true;
                        } else if roots[breakaway] < 0 && model.mode_of(k).leaving_lock {
                            // The slip that started from zero has grown past
                            // the resolution in its direction: the plain lock
                            // root watches it from here (`Model::roots`). No
                            // event, but the root functions changed.
                            model.mode_mut(k).leaving_lock = false;
                            rising = true;
                        }
                        if this {
                            // A pass-through or a break-away leaves the slip
                            // at zero; the direction chosen for it must still
                            // agree with the slip that follows.
                            let (energy, locked) = align_slip_direction(model, k, t, &mut y);
                            add_event_energy(&mut event_energy, energy, model, &y, t)?;
                            if locked && k == 0 {
                                recorder.note_lock(t, model.mode.step);
                            }
                            changed = true;
                        }
                    }
                    if changed {
                        stats.clutch_events += 1;
                        if let Some(window) = clutch_chatter.note(t, dt) {
                            return Err(SimError::ClutchChatter {
                                t,
                                phase: phase.kind.name(),
                                events: chatter::LIMIT,
                                window,
                            });
                        }
                    }
                    // A clutch event or a take-up stop changes the right-hand
                    // side; a clutch root rising from zero is no event, but
                    // the slip (or the holding margin) may graze zero so
                    // slowly that it still reads zero a roundoff step later,
                    // and CVODE then stops with "root found at and very near
                    // t" (CV_ILL_INPUT) on the next step. A restart at t lets
                    // its start-up check set such a root function aside
                    // until it leaves zero (the generator's seed 7110,
                    // tests/generated). Each restarts the solver at t.
                    if changed
                        || take_up_changed
                        || holdback_changed
                        || brake_changed
                        || rising
                        || pulley_root_at_zero
                        || trip_fired
                    {
                        // And the state the event left, which the outputs
                        // after it see only as the transient decays.
                        if changed || take_up_changed || holdback_changed || brake_changed {
                            recorder.record_event_instant(t, &y, model, EventSide::Judged)?;
                        }
                        restart(&mut solver, &mut stats, t, &y, phase.end).map_err(fail)?;
                    }
                    if condition_fired {
                        break;
                    }
                }
            }
        }
        index += 1;
        // A condition that held in this phase ended it there: the phases
        // from here on are the fired programme's, the next its stop's.
        if fired_scenario.is_some() && !phases.iter().any(|p| p.kind.is_stop()) {
            phases = solver.system().programme.phases.clone();
            index = phases
                .iter()
                .position(|p| p.kind.is_stop())
                .unwrap_or(phases.len());
        }
    }
    stats.add(solver.stats());
    let y_end = solver.y().to_vec();
    let t_end = solver.t();
    let model = solver.into_system();
    // A belt a holdback has caught is at rest once its mean speed is within
    // the rest speed at the end (the run goes on to `until` to let the
    // holdback's torque settle): at rest since the holdback locked.
    if at_rest.is_none()
        && model.mode.phase.is_stop()
        && model.mean_belt_speed(&y_end).abs() <= model.rest_speed()
    {
        at_rest = holdback_locked_at.or(brake_locked_at);
    }
    stats.wall_time_s = started.elapsed().as_secs_f64();
    // The stop's condition, as written, and when it held (`condition.rs`).
    let condition = scenario
        .stop
        .as_ref()
        .and_then(|stop| stop.trigger.condition());
    let condition_fired_at = fired_scenario
        .as_ref()
        .and_then(|s| s.stop.as_ref())
        .and_then(|stop| stop.at())
        .map(|at| at.si);
    // Everything after the run reads the run-time timeline: a stop or a
    // trip on a condition that held is the one written at its time.
    let written = scenario;
    let run_scenario =
        if fired_scenario.is_some() || model.trip_conditions.iter().any(Option::is_some) {
            let mut run = fired_scenario.take().unwrap_or_else(|| scenario.clone());
            for (k, &index) in model.scenario_drives.iter().enumerate() {
                run.drives[index].trip = model.trips[k].clone();
            }
            Some(run)
        } else {
            None
        };
    let scenario = run_scenario.as_ref().unwrap_or(scenario);
    let stored_change = model.stored_energy(&y_end) - stored_start;
    let (trace, mut summary) = recorder.finish(
        scenario,
        &model,
        t_end,
        &y_end,
        stored_change,
        event_energy,
        stats,
    );
    summary.stop = stop_recorder.finish(at_rest);
    summary.trips = crate::condition::trip_summaries(written, scenario);
    if let (Some(stop), Some(condition)) = (summary.stop.as_mut(), condition) {
        stop.condition = Some(condition.text.clone());
    }
    let standard_values =
        |value| crate::standard::standard_value(value, scenario, &model, &trace, &summary);
    let mut verdicts = verdict::evaluate_with(scenario, &trace, &standard_values);
    verdicts.push(crate::slack::carry_slack_verdict(scenario, &summary.slack));
    if let (TakeUpModel::Gravity { travel, .. }, Some(take_up)) = (model.take_up, &summary.take_up)
    {
        if travel.is_finite() {
            verdicts.push(crate::take_up::stop_verdict(scenario, &take_up.stops));
        }
    }
    verdicts.extend(crate::standard::verdicts(
        scenario, &model, &trace, &summary,
    ));
    verdict::fill_units(&mut verdicts, &trace);
    verdicts.extend(crate::stop::verdicts(&model, summary.stop.as_ref()));
    if let Some(condition) = condition {
        verdicts.push(crate::condition::verdict(
            condition,
            condition_fired_at,
            model.programme.until,
        ));
    }
    verdicts.extend(crate::condition::trip_verdicts(
        written,
        scenario,
        summary.stop.as_ref().map(|stop| stop.at),
        model.programme.until,
    ));
    summary.verdicts = verdicts.clone();
    Ok(SimResult {
        trace,
        summary,
        verdicts,
        stats,
    })
}

/// Adds the energy an event removed (synchroniser, lock-up alignment) to the
/// running total after checking that it is not negative beyond roundoff: a
/// kinetic-energy difference `1/2 J (w_1^2 - w_2^2)` is resolved to
/// `J |w| slip_resolution` (`second_law`).
fn add_event_energy(
    total: &mut f64,
    energy: f64,
    model: &Model,
    y: &[f64],
    t: f64,
) -> Result<(), SimError> {
    // Summed over the drives: each drive's events add their own roundoff.
    let bound: f64 = (0..model.drive_count())
        .map(|k| {
            let (p, b) = (model.drive_params(k), &model.layout.drives[k]);
            let inertia = p.motor_inertia + p.gearbox.input_inertia;
            let speed = y[b.motor_speed].abs().max(y[b.input_speed].abs());
            inertia * speed * model.slip_resolution
        })
        .sum();
    second_law::check_event(
        "event energy (synchroniser or clutch lock-up)",
        energy,
        bound,
        t,
        model.mode.phase,
    )?;
    *total += energy;
    Ok(())
}

/// Absolute tolerances per state. The scenario's `atol` is for belt
/// displacements; speeds get `atol / output_every` (a displacement error of
/// one tolerance per output interval), shaft angles and speeds the same
/// belt-rim values converted through `r_d / i_r` (and the largest gear ratio
/// for the motor and input shaft), the clutch actuator `rtol` of its full
/// travel, and the energy integrals the work of the strand tension over one
/// displacement tolerance.
fn absolute_tolerances(model: &Model, s: &Scenario) -> Vec<f64> {
    let l = &model.layout;
    let atol_x = s.simulate.atol.si;
    let atol_v = atol_x / s.simulate.output_every.si;
    let mut atol = vec![atol_x; l.len];
    for i in 1..l.nodes {
        if l.is_belt_node(i) {
            atol[l.node_x[i]] = atol_x;
            atol[l.node_v[i]] = atol_v;
        }
    }
    let strand_tension = s.take_up.strand_tension();
    for k in 0..model.drive_count() {
        let chain = model.chain(k, None);
        let b = chain.block;
        let rho = chain.rho;
        let g_max = chain
            .drive
            .gearbox
            .ratios
            .iter()
            .copied()
            .fold(1.0, f64::max);
        atol[b.motor_speed] = atol_v / rho * g_max;
        atol[b.input_speed] = atol_v / rho * g_max;
        atol[b.output_angle] = atol_x / rho;
        atol[b.output_speed] = atol_v / rho;
        if let (Some(a), ClutchModel::Dry(d)) = (b.actuator, &chain.drive.clutch) {
            atol[a] = s.simulate.rtol.si * d.max_travel;
        }
        if let (Some(z), MotorModel::Vfd(v)) = (b.speed_loop, &chain.drive.motor) {
            atol[z] = s.simulate.rtol.si * v.max_torque;
        }
        // The slip on the drive pulley: its distance like a displacement; its
        // speed to the accuracy at which the friction law's steep creep part
        // resolves the force as well as the neighbouring element resolves its
        // tension (`k atol`): `u` to `k atol v_c / F_cap`, with the capacity at
        // twice the take-up's strand tension, and no looser than a belt speed.
        atol[b.pulley_slip_distance] = atol_x;
        let capacity = chain.grip.pulley.slip_capacity(2.0 * strand_tension);
        let (tight, loose) = model.side_elements(b.node);
        let stiffness = model.stiffness[tight].min(model.stiffness[loose]);
        atol[b.pulley_slip_speed] = if capacity > 0.0 {
            (stiffness * atol_x * chain.grip.pulley.creep_speed / capacity).min(atol_v)
        } else {
            atol_v
        };
    }
    if let Some((cy, cv)) = l.carriage {
        atol[cy] = atol_x;
        atol[cv] = atol_v;
    }
    let strand = strand_tension;
    for slot in atol.iter_mut().skip(l.quadrature) {
        *slot = strand * atol_x;
    }
    atol
}

/// Starts the integration afresh at `t` from `y` (after a jump or a change
/// of the right-hand side CVODE keeps no history across), counting the
/// restart and carrying the solver's counters over, and stops it again at
/// `stop`.
fn restart(
    solver: &mut Solver<Model>,
    stats: &mut SolverStats,
    t: f64,
    y: &[f64],
    stop: f64,
) -> Result<(), conv_cvode::CvodeError> {
    stats.add(solver.stats());
    stats.reinits += 1;
    solver.reinit(t, y)?;
    solver.set_stop_time(stop)
}

/// Switches the model into `phase` at its start and applies the phase's
/// discontinuities to the state `y`, for every drive that goes through the
/// programme's phases: the programme drive, and each further drive with a
/// clutch and an AMT, which the one TCU shifts at the same phase boundaries
/// with its own gear table, clutch and synchroniser (docs/model.md, "Several
/// AMT drives"). Returns the kinetic energy the phase's events dissipate
/// (the synchronisers' impacts, lock-ups' speed alignments), J: never
/// negative beyond roundoff.
fn enter_phase(model: &mut Model, phase: &Phase, y: &mut [f64]) -> f64 {
    let mut energy = enter_phase_of(model, 0, phase, y);
    for k in 1..model.drive_count() {
        if model.has_clutch(k) {
            energy += enter_phase_of(model, k, phase, y);
        }
    }
    energy
}

/// [`enter_phase`] for model drive `k`. The programme drive comes first:
/// the TCU re-plans a ramp once, from the programme drive's measured belt
/// speed, and every drive follows that one re-planned curve.
fn enter_phase_of(model: &mut Model, k: usize, phase: &Phase, y: &mut [f64]) -> f64 {
    let b = model.layout.drives[k];
    let t = phase.start;
    // The clutch torque at the end of the previous phase, for a release.
    let before = model.drive_now_of(k, t, y);
    let mut energy = 0.0;
    let old_gear = model.mode_of(k).gear;
    let old_phase = model.mode_of(k).phase;
    let clutch = model.drive_params(k).clutch.clone();
    // The synchroniser acts on the input shaft and the output side, not on
    // the motor: a clutch still locked
    // when a new gear is engaged is opened first, so that the motor keeps
    // its speed (the jump then creates the slip whose sign sets the
    // direction below). An ideal clutch is open whenever the programme
    // commands it open (it transmits the commanded torque, which is zero);
    // a dry clutch opens when eq. 7 at its opening travel can no longer hold
    // the torque (the break-away root), and until then it may carry motor
    // and input shaft through neutral as one body.
    let synchroniser_acts = phase.gear.is_some() && phase.gear != old_gear;
    let ideal_opens =
        matches!(clutch, ClutchModel::TorqueControlled { .. }) && clutch_commanded_open(phase.kind);
    if model.mode_of(k).locked
        && !matches!(clutch, ClutchModel::None)
        && (synchroniser_acts || ideal_opens)
    {
        open_clutch(model, k, t, y);
    }
    {
        let mode = model.mode_mut(k);
        mode.phase = phase.kind;
        mode.phase_start = phase.start;
        mode.phase_end = phase.end;
        mode.step = phase.step;
        mode.gear = phase.gear;
    }
    let rho = model.drive_rho(k);
    if let Some(g) = phase.gear {
        let p = model.drive_params(k);
        let ratio = p.gearbox.ratios[g];
        let (input_inertia, output_inertia) = (p.gearbox.input_inertia, p.output_side_inertia());
        model.mode_mut(k).ratio = ratio;
        if old_gear != Some(g) {
            // The synchroniser brings the input shaft and the output side to
            // one speed in the new gear: a plastic impact that conserves the
            // angular momentum about the output shaft (the clutch is open,
            // so the motor takes no part), and the cone dissipates the
            // energy of the relative motion (`synchroniser::impact`).
            let jump = crate::synchroniser::impact(
                input_inertia,
                output_inertia,
                ratio,
                y[b.input_speed],
                y[b.output_speed],
            );
            energy += jump.energy;
            // The impact jolts the shafts, not the belt on the pulley: the
            // slip takes up the rim's jump.
            y[b.pulley_slip_speed] += rho * (jump.output_speed - y[b.output_speed]);
            y[b.output_speed] = jump.output_speed;
            y[b.input_speed] = jump.input_speed;
        }
    }
    match phase.kind {
        PhaseKind::Ramp => {
            let scale = if k == 0 {
                let speed = rho * y[b.output_speed];
                model.programme.ramp_scale(phase.step, speed)
            } else {
                model.mode.accel_scale
            };
            let mode = model.mode_mut(k);
            mode.accel_scale = scale;
            mode.closing_accel = 0.0;
            mode.closing_feedback = None;
        }
        PhaseKind::Hold | PhaseKind::Run => {
            let motor_inertia = model.drive_params(k).motor_inertia;
            let plan = model.programme.steps[phase.step.min(model.programme.steps.len() - 1)];
            let mode = model.mode_mut(k);
            // A clutch still slipping when the last hold ends into the run
            // keeps the hold's slip-closing law (its end and its bias): the
            // run is the same step in the same gear, and the TCU goes on
            // closing the slip it planned to close. Re-planned from the
            // slip at the run's start, the bias (a quarter of that slip)
            // could be all but zero - beside a further drive that holds the
            // belt's speed the slip had nearly closed - and without it the
            // law only creeps towards zero: the head's clutch of the
            // generator's seed 7392 still slipped 0.02 rad/s 14 s after the
            // programme, its slip decaying as exp(-t / 8 s).
            let still_closing = phase.kind == PhaseKind::Run
                && old_phase == PhaseKind::Hold
                && !mode.locked
                && mode.closing_feedback.is_some();
            mode.closing_on_curve = None;
            if phase.kind == PhaseKind::Run
                && old_phase == PhaseKind::Hold
                && !mode.locked
                && mode.gear.is_some()
                && motor_inertia <= 0.0
            {
                // A motor without rotor inertia whose clutch still slips
                // after the last hold: the run closes the slip on the
                // motor's curve (`model::CurveClosing`), aiming a quarter of
                // the slip below the input shaft's speed.
                let slip = before.motor_speed - y[b.input_speed];
                if slip > 0.0 {
                    mode.closing_on_curve = Some(crate::model::CurveClosing {
                        start: t,
                        time: crate::model::slip_closing_time(&plan),
                        bias: 0.25 * slip,
                    });
                }
            }
            if !still_closing {
                mode.closing_accel = 0.0;
                mode.closing_feedback = None;
                if !mode.locked && mode.gear.is_some() {
                    // Close the remaining slip at a constant output acceleration
                    // over half the hold (a quarter of the ramp when there is no
                    // hold), so that the clutch locks gently.
                    let closing_time = crate::model::slip_closing_time(&plan);
                    let slip = (before.motor_speed - y[b.input_speed]) / mode.ratio;
                    mode.closing_accel = slip.max(0.0) / closing_time;
                    if motor_inertia > 0.0 && slip > 0.0 {
                        // A motor with rotor inertia does not stay at the speed
                        // it had at the hold's start: relieved of the ramp's
                        // torque it speeds up (a VFD's speed loop even
                        // overshoots), so a constant acceleration planned from
                        // the slip at the start falls short. The TCU closes the
                        // slip it measures instead, by the same time; aiming a
                        // tenth of the initial slip beyond zero makes the slip
                        // cross zero (the lock root) rather than creep towards it.
                        mode.closing_feedback = Some(crate::model::SlipClosing {
                            end: t + closing_time,
                            shortest: closing_time / 10.0,
                            bias: 0.25 * slip * mode.ratio,
                        });
                    }
                }
            }
        }
        // The power goes off: the TCU commands nothing from here on, and the
        // actuator holds the ideal clutch's clamp where it was - a locked
        // clutch holds up to the limit it had, a slipping one passes the
        // torque it passed (docs/model.md, "Stops during the start"). A later
        // phase of the same stop (the brake after its delay) finds the
        // value the stop set.
        kind if kind.is_stop() => {
            let held = if model.mode_of(k).locked {
                before.clutch_limit
            } else {
                before.clutch_torque.v.abs()
            };
            model.mode_mut(k).stop_clutch_torque = held;
        }
        PhaseKind::Release => {
            // The ideal clutch's torque falls from the torque it held to
            // zero over the release (`Model::clutch_request`). Stuck, it
            // holds what the locked system needs within that ramp and breaks
            // away (the root) in the direction of that torque when it no
            // longer can. The ramp starts the torque the run resolves,
            // `rtol` of the capacity, above the torque held, so that the
            // break-away root starts positive and the break-away is always a
            // zero crossing the solver locates. Started at exactly the torque
            // held, the root started at zero and its direction had to be
            // guessed: a look-ahead of one explicit Euler step (a millionth of
            // the phase) read the first 0.3 us, in which the belt's creep on
            // the tail pulley of the generator's seed 7579 raised the needed
            // torque 3e-7 N*m above the ramp, and opened the clutch forward,
            // while over the next microsecond the needed torque fell below
            // the ramp and the slip ran backwards (tests/generated). Before
            // that the clutch opened here at once in the direction of the
            // torque it held, which failed when the belt pulled the drive
            // forward (tests/clutch.rs).
            let held = before.clutch_torque.v.abs();
            let margin = match clutch {
                ClutchModel::TorqueControlled { capacity } if model.mode_of(k).locked => {
                    model.relative_tolerance * capacity
                }
                _ => 0.0,
            };
            model.mode_mut(k).release_torque = held + margin;
        }
        _ => {}
    }
    if k == 0 && phase.kind == PhaseKind::Brake {
        crate::brake::begin(model, y);
    }
    // The jumps above (the synchroniser's above all) can leave the slip with
    // the other sign than the direction the clutch last slipped in.
    let (lock_energy, _) = align_slip_direction(model, k, t, y);
    energy + lock_energy
}

/// True in the phases in which the programme commands the clutch open: from
/// the end of the release to the touch point.
pub(crate) fn clutch_commanded_open(kind: PhaseKind) -> bool {
    matches!(
        kind,
        PhaseKind::Open
            | PhaseKind::Neutral
            | PhaseKind::Select
            | PhaseKind::EngageGear
            | PhaseKind::CloseGap
    )
}

/// Ends drive `k`'s locked state. The slip that starts from zero takes the
/// direction of the torque the clutch held: a positive torque (the motor
/// driving the input shaft) lets the input shaft fall behind the motor.
fn open_clutch(model: &mut Model, k: usize, t: f64, y: &[f64]) {
    let held = model.drive_now_of(k, t, y).clutch_torque.v;
    let mode = model.mode_mut(k);
    mode.locked = false;
    mode.slip_dir = if held < 0.0 { -1.0 } else { 1.0 };
    mode.leaving_lock = true;
}

/// Makes drive `k`'s slip direction agree with the actual slip after a jump
/// of the state or the mode (phase entry, synchroniser, lock-up, break-away,
/// re-initialisation). A slipping clutch transmits its torque in the
/// direction `slip_dir`, so `slip_dir (w_m - w_i) >= 0` is what keeps the
/// clutch heat rate `T_c (w_m - w_i)` non-negative and the lock root able to
/// cross zero; a direction left over from before the jump would brake the
/// output for the rest of the run.
///
/// With rotor inertia the motor speed is a state and the direction is the
/// sign of the slip. Without it the motor speed follows from the torque the
/// clutch draws, so the slip depends on the direction: at most one direction
/// is consistent (the motor runs slower than at no load when it drives and
/// faster when it is driven). If neither is, the motor can turn at the input
/// shaft's speed with a torque the clutch can carry, and the clutch locks.
/// A slip within `slip_resolution` of zero (a clutch that has just opened or
/// passed through) keeps its direction: the lock root watches its sign.
/// Returns the energy of a lock-up's speed alignment and whether it locked.
fn align_slip_direction(model: &mut Model, k: usize, t: f64, y: &mut [f64]) -> (f64, bool) {
    if model.mode_of(k).locked || !model.has_clutch(k) {
        return (0.0, false);
    }
    let resolution = model.slip_resolution;
    let input = model.layout.drives[k].input_speed;
    let current = model.mode_of(k).slip_dir;
    let slip_with = |model: &mut Model, direction: f64| {
        model.mode_mut(k).slip_dir = direction;
        direction * (model.drive_now_of(k, t, y).motor_speed - y[input])
    };
    // A slip beyond the resolution in the direction chosen is a slip under
    // way: the lock root is the plain one again.
    let kept = slip_with(model, current);
    if kept > resolution {
        model.mode_mut(k).leaving_lock = false;
        return (0.0, false);
    }
    if slip_with(model, -current) > resolution {
        model.mode_mut(k).leaving_lock = false;
        return (0.0, false);
    }
    model.mode_mut(k).slip_dir = current;
    if kept >= -resolution {
        return (0.0, false);
    }
    lock_clutch(model, k, t, y)
}

/// Handles a zero crossing of drive `k`'s clutch slip. The bodies lock if
/// the clutch can hold the torque the locked system needs; otherwise they
/// pass through and the slip changes sign. Returns the energy of the speed
/// alignment and whether the clutch locked.
fn lock_clutch(model: &mut Model, k: usize, t: f64, y: &mut [f64]) -> (f64, bool) {
    let b = model.layout.drives[k];
    let slipping = model.drive_now_of(k, t, y);
    // An ideal clutch transmits the commanded torque, which is zero while
    // the programme opens it, so it cannot stick then. A dry clutch's
    // friction is eq. 7 at its travel whatever the programme commands: while
    // its actuator is still past the touch point it sticks like anywhere
    // else (and breaks away when the opening travel can no longer hold the
    // torque), as it may carry motor and input shaft through neutral when it
    // was locked at the opening. Passed through instead, the light input
    // shaft, dragged back by the friction, met the motor again at once: the
    // slip ran against its direction with negative heat (-24 W at 4.32 s in
    // the generator's seed 7677's neutral) or, with the lock root shifted
    // for a slip leaving zero, chattered (50 events in 4.3 ms at 59.29 s).
    let opening = clutch_commanded_open(model.mode_of(k).phase)
        && !matches!(model.drive_params(k).clutch, ClutchModel::Dry(_));
    if slipping.clutch_limit <= 0.0 || opening {
        // Nothing holds the bodies together (or the programme is opening
        // an ideal clutch): they pass through and the slip changes sign.
        let mode = model.mode_mut(k);
        mode.slip_dir = -mode.slip_dir;
        mode.leaving_lock = true;
        return (0.0, false);
    }
    let mut trial = y.to_vec();
    let jm = model.drive_params(k).motor_inertia;
    let ji = model.drive_params(k).gearbox.input_inertia;
    let (wm, wi) = (slipping.motor_speed, y[b.input_speed]);
    let common = if model.mode_of(k).gear.is_some() {
        wi
    } else {
        (jm * wm + ji * wi) / (jm + ji)
    };
    trial[b.motor_speed] = common;
    trial[b.input_speed] = common;
    model.mode_mut(k).locked = true;
    let locked = model.drive_now_of(k, t, &trial);
    // The root is located to within the slip resolution, so the torque the
    // locked system needs is known only to within the motor curve's slope
    // times that slip. This matters for a motor without inertia: at the
    // root its speed is the curve's speed for the clutch torque, so the
    // torque the locked system needs *is* the clutch's limit, and roundoff
    // alone would decide between locking and a pass-through in the wrong
    // direction.
    let tolerance = locked.motor_torque.d[crate::dual::I_WM].abs() * model.slip_resolution;
    if locked.clutch_torque.v.abs() > locked.clutch_limit + tolerance {
        // The clutch cannot hold the torque the locked system needs: it
        // slips in the direction of that torque (at a pass-through, the
        // opposite of the slip that just ended).
        let mode = model.mode_mut(k);
        mode.locked = false;
        mode.slip_dir = if locked.clutch_torque.v < 0.0 {
            -1.0
        } else {
            1.0
        };
        mode.leaving_lock = true;
        return (0.0, false);
    }
    model.mode_mut(k).leaving_lock = false;
    let energy = 0.5 * jm * (wm * wm - common * common) + 0.5 * ji * (wi * wi - common * common);
    y.copy_from_slice(&trial);
    (energy, true)
}
