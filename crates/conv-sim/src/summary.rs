//! The run's summary: final values, extremes with their times, one row per
//! gear step, the tension envelope of every belt element, pulley slip, the
//! take-up's travel, the energy balance and solver statistics. The recorder
//! builds it while the run goes, so that nothing but the trace is kept.

use conv_model::programme::PhaseKind;
use conv_sema::scenario::{ProbeQuantity, ProbeTarget, Scenario, Signal};
use serde::Serialize;

use crate::layout;
use crate::model::{Model, TakeUpModel};
use crate::second_law;
use crate::trace::{DriveSeries, ProbeSeries, StrandSeries, Trace};
use crate::verdict::Verdict;
use crate::SolverStats;

/// The version of summary.json's layout (`docs/schemas/summary.schema.json`
/// describes it): bumped when a field is renamed, removed or changes
/// meaning or unit; adding a field keeps it.
pub const SUMMARY_SCHEMA_VERSION: u32 = 1;

#[derive(Clone, Debug, Serialize)]
pub struct Summary {
    /// [`SUMMARY_SCHEMA_VERSION`].
    pub schema_version: u32,
    pub scenario: String,
    /// The recorded (head) drive: what turns the belt and how it starts.
    pub drive: DriveSummary,
    /// Every drive, the programme drive first, then in loop order: where it
    /// sits, how it shares the load, its tensions, torque and slip margin.
    pub drives: Vec<DriveResult>,
    /// s.
    pub end_time: f64,
    /// s.
    pub end_of_start: f64,
    pub signals: Vec<SignalSummary>,
    pub gears: Vec<GearSummary>,
    pub envelope: Vec<ElementEnvelope>,
    pub slip: SlipSummary,
    pub take_up: Option<TakeUpSummary>,
    /// The stop after the start (`stop.rs`); absent without one.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub stop: Option<crate::stop::StopSummary>,
    /// Every drive trip (`trip { ... }`): which drive, when; absent from
    /// summary.json without one.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub trips: Vec<crate::condition::TripSummary>,
    /// Every element that went slack: when, for how long, its least tension
    /// (`slack.rs`).
    pub slack: Vec<crate::slack::ElementSlack>,
    pub energy: EnergyBalance,
    pub stats: SolverStats,
    pub verdicts: Vec<Verdict>,
    /// What the run found that a reader must know, with a stable code each
    /// (`codes.rs`): for now, a belt that went slack.
    pub warnings: Vec<RunWarning>,
    /// The allowable and sag-limit tensions the standard verdicts use
    /// (`standard::tension_limits`), for the envelope figure.
    pub tension_limits: crate::standard::TensionLimits,
    /// The head motor's torque-speed curve, (rad/s, N*m), for the figure
    /// of the drive's path against it.
    pub motor_curve: Vec<(f64, f64)>,
}

/// What the recorded drive is made of, so that a report shows what fits it:
/// gears and a clutch for an AMT start, neither for a VFD start.
#[derive(Clone, Debug, Serialize)]
pub struct DriveSummary {
    pub name: String,
    /// `induction` (Kloss curve) or `vfd` (speed-controlled).
    pub motor: &'static str,
    pub clutch: bool,
    /// An AMT gear table.
    pub gearbox: bool,
    /// `segmented` (one trapezoid per gear, eq. 5) or `curve` (one classical
    /// curve, eq. 1-4).
    pub start: &'static str,
}

impl DriveSummary {
    fn of(s: &Scenario, model: &Model) -> DriveSummary {
        let drive = s.drives.get(conv_model::programme::head_drive_index(s));
        DriveSummary {
            name: model.drive.name.clone(),
            motor: match drive.map(|d| &d.motor) {
                Some(conv_sema::scenario::Motor::Vfd(_)) => "vfd",
                _ => "induction",
            },
            clutch: drive.is_some_and(|d| d.clutch.is_some()),
            gearbox: drive.is_some_and(|d| d.gearbox.is_some()),
            start: match s.start {
                conv_sema::scenario::Start::Segmented(_) => "segmented",
                conv_sema::scenario::Start::Curve(_) => "curve",
            },
        }
    }
}

/// One drive's results (summary.json's `drives`).
#[derive(Clone, Debug, Serialize)]
pub struct DriveResult {
    pub name: String,
    /// The ring node of its pulley (`head`, `tail`, ...).
    pub place: String,
    /// `programme` (runs the start programme), `follower` (follows the
    /// programme drive's torque), `speed_loop` (a VFD on its own speed
    /// loop) or `kloss` (an induction motor on its curve).
    pub sharing: &'static str,
    /// A follower's torque ratio.
    pub torque_ratio: Option<f64>,
    /// A VFD's speed droop (0 for none); `None` without a speed loop.
    pub droop: Option<f64>,
    /// s.
    pub start_delay: f64,
    /// Final tight-side (arriving) and loose-side (leaving) tension, N.
    pub final_tight_tension: f64,
    pub final_loose_tension: f64,
    /// Largest tight-side tension, N.
    pub max_tight_tension: Peak,
    /// N*m.
    pub final_motor_torque: f64,
    /// Largest |motor torque|, N*m.
    pub max_motor_torque: Peak,
    /// Least `F_2 (e^(mu alpha) - 1) / (F_1 - F_2)` of its pulley.
    pub least_slip_margin: Peak,
    /// Largest |slip speed| of the belt on its pulley, m/s.
    pub max_slip_speed: Peak,
    /// When the tight/loose ratio at its pulley first exceeded
    /// e^(mu alpha) (eq. 14), s: the drive's own slip root, located by the
    /// solver between outputs, or the first output with a margin below 1
    /// when that came first; `None` if it never did.
    pub first_slip_time: Option<f64>,
    /// When the belt first slipped on its pulley rather than crept (slip
    /// speed beyond `GRIP_LIMIT_IN_CREEP_SPEEDS` creep speeds), s: the
    /// drive's own root, or the first such output when that came first.
    pub first_belt_slip_time: Option<f64>,
}

impl DriveResult {
    fn of_every(
        s: &Scenario,
        model: &Model,
        trace: &Trace,
        slip_roots: &[Option<f64>],
        belt_slip_roots: &[Option<f64>],
    ) -> Vec<DriveResult> {
        // The earlier of a root and the first output that shows the event.
        let first = |root: Option<f64>, sampled: Option<f64>| match (root, sampled) {
            (Some(a), Some(b)) => Some(a.min(b)),
            (a, b) => a.or(b),
        };
        let fold = |values: &[f64], better: fn(f64, f64) -> bool, map: fn(f64) -> f64| {
            let mut best: Option<Peak> = None;
            for (&v, &t) in values.iter().zip(&trace.time) {
                let v = map(v);
                if v.is_finite() && best.is_none_or(|b| better(v, b.value)) {
                    best = Some(Peak { value: v, time: t });
                }
            }
            best.unwrap_or_default()
        };
        let larger: fn(f64, f64) -> bool = |a, b| a > b;
        let smaller: fn(f64, f64) -> bool = |a, b| a < b;
        (0..model.drive_count())
            .filter_map(|k| {
                let series = trace.drives.get(k)?;
                let drive = s.drives.get(model.scenario_drives[k])?;
                let node = model.layout.drives[k].node;
                let (sharing, droop) = match (&drive.motor, &drive.follows) {
                    _ if k == 0 => (
                        "programme",
                        match &drive.motor {
                            conv_sema::scenario::Motor::Vfd(v) => Some(v.droop.si),
                            _ => None,
                        },
                    ),
                    (_, Some(_)) => ("follower", None),
                    _ if model.has_clutch(k) => ("programme_share", None),
                    (conv_sema::scenario::Motor::Vfd(v), None) => ("speed_loop", Some(v.droop.si)),
                    (conv_sema::scenario::Motor::Induction(_), None) => ("kloss", None),
                };
                Some(DriveResult {
                    name: series.name.clone(),
                    place: model.ring.nodes[node].name.clone(),
                    sharing,
                    torque_ratio: drive.follows.as_ref().map(|f| f.torque_ratio.si),
                    droop,
                    start_delay: drive.start_delay.si,
                    final_tight_tension: series.tight_tension.last().copied().unwrap_or(0.0),
                    final_loose_tension: series.loose_tension.last().copied().unwrap_or(0.0),
                    max_tight_tension: fold(&series.tight_tension, larger, |v| v),
                    final_motor_torque: series.motor_torque.last().copied().unwrap_or(0.0),
                    max_motor_torque: fold(&series.motor_torque, larger, f64::abs),
                    least_slip_margin: fold(&series.slip_margin, smaller, |v| v),
                    max_slip_speed: fold(&series.pulley_slip_speed, larger, f64::abs),
                    first_slip_time: first(
                        slip_roots.get(k).copied().flatten(),
                        series
                            .slip_margin
                            .iter()
                            .zip(&trace.time)
                            .find(|(m, _)| **m < 1.0)
                            .map(|(_, &t)| t),
                    ),
                    first_belt_slip_time: first(
                        belt_slip_roots.get(k).copied().flatten(),
                        series
                            .pulley_slip_speed
                            .iter()
                            .zip(&trace.time)
                            .find(|(u, _)| model.chain(k, None).grip.slipping(**u))
                            .map(|(_, &t)| t),
                    ),
                })
            })
            .collect()
    }
}

/// A warning of the run: code, one sentence, where, when and how much.
#[derive(Clone, Debug, Serialize)]
pub struct RunWarning {
    pub code: &'static str,
    pub message: String,
    /// The place in the belt loop (or the drive) it concerns.
    pub place: String,
    /// s.
    pub time: f64,
    /// The deciding value, in `unit`.
    pub value: f64,
    pub unit: &'static str,
}

#[derive(Clone, Debug, Serialize)]
pub struct SignalSummary {
    pub name: String,
    pub unit: &'static str,
    pub final_value: f64,
    pub max: f64,
    pub max_time: f64,
    pub min: f64,
    pub min_time: f64,
}

/// A peak value and when it happened.
#[derive(Clone, Copy, Debug, Default, Serialize)]
pub struct Peak {
    pub value: f64,
    pub time: f64,
}

#[derive(Clone, Debug, Serialize)]
pub struct NamedPeak {
    pub name: String,
    pub value: f64,
    pub time: f64,
}

/// One gear step, from its ramp start to the end of its hold (the shift
/// that leads into it is not part of it).
#[derive(Clone, Debug, Serialize)]
pub struct GearSummary {
    /// 1-based gear number.
    pub gear: usize,
    pub start: f64,
    pub end: f64,
    /// m/s.
    pub designed_speed: f64,
    /// Speed of the belt on the head pulley at the end of the window, m/s
    /// (the rim runs ahead of it when it slips).
    pub achieved_speed: f64,
    /// Largest |belt acceleration| over the probes, m/s^2.
    pub peak_acceleration: Peak,
    /// Largest |belt jerk| over the probes, m/s^3.
    pub peak_jerk: Peak,
    /// Largest |AMT output-shaft jerk|, rad/s^3.
    pub peak_output_jerk: Peak,
    /// The tight side and every probe.
    pub peak_tensions: Vec<NamedPeak>,
    /// Every probe's largest |acceleration| (`<probe>.acceleration`), m/s^2.
    pub peak_accelerations: Vec<NamedPeak>,
    /// Every probe's largest |jerk| (`<probe>.jerk`), m/s^3.
    pub peak_jerks: Vec<NamedPeak>,
    pub least_slip_margin: Peak,
    /// Slip heat generated inside the window, J.
    pub clutch_heat: f64,
    pub motor_peak_torque: Peak,
    /// When the clutch locked in this window, if it did.
    pub lock_time: Option<f64>,
}

#[derive(Clone, Debug, Serialize)]
pub struct ElementEnvelope {
    pub element: usize,
    /// Names of the nodes it joins (downstream first).
    pub from: String,
    pub to: String,
    pub max: Peak,
    pub min: Peak,
    /// Tension at the end of the run, N.
    pub final_value: f64,
    /// Where the element lies: its centre's distance from the head pulley
    /// along the loop in layout order (out along the carrying strand, round
    /// the tail, back along the return), m; `None` unless every segment has
    /// a length.
    pub position: Option<f64>,
    /// The element's length, m, when known.
    pub length: Option<f64>,
    /// The belt segment the element belongs to (its name): an element joins
    /// two units of one segment, or a unit and the pulley at its end.
    pub segment: String,
    /// The extremes during the start (outputs at or before `end_of_start`,
    /// or before the stop when a stop during the start cuts it),
    /// which the standard verdicts judge against the momentary limits.
    pub during_start: Option<Extremes>,
    /// The extremes after the start, judged against the steady limits.
    pub after_start: Option<Extremes>,
}

/// The largest and least value of one series within a window.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct Extremes {
    pub max: Peak,
    pub min: Peak,
}

impl Extremes {
    fn first(value: f64, time: f64) -> Extremes {
        let p = Peak { value, time };
        Extremes { max: p, min: p }
    }

    fn add(this: &mut Option<Extremes>, value: f64, time: f64) {
        match this {
            None => *this = Some(Extremes::first(value, time)),
            Some(e) => {
                bigger(&mut e.max, value, time);
                smaller(&mut e.min, value, time);
            }
        }
    }
}

#[derive(Clone, Debug, Serialize)]
pub struct SlipSummary {
    /// e^(mu alpha).
    pub euler_factor: f64,
    /// First time the tight/loose ratio exceeded e^(mu alpha) (eq. 14).
    pub first_slip_time: Option<f64>,
    /// Outputs at which the margin was below 1.
    pub samples_slipping: usize,
    pub least_margin: Peak,
    /// The least friction coefficient that would have avoided slip over
    /// the whole run: ln(F_1 / F_2) / alpha at its largest.
    pub required_friction: f64,
    /// v_c of the pulley's regularised Coulomb law, m/s.
    pub creep_speed: f64,
    /// m_w, the belt lying on the pulley, kg.
    pub wrap_mass: f64,
    /// First output at which the belt slipped on the pulley rather than
    /// crept (slip speed beyond `GRIP_LIMIT_IN_CREEP_SPEEDS` creep speeds).
    pub first_belt_slip_time: Option<f64>,
    /// Outputs at which the belt slipped.
    pub samples_belt_slipping: usize,
    /// Largest |rim speed - belt speed| on the pulley, m/s.
    pub max_slip_speed: Peak,
    /// Largest slip (and creep) heat rate F_grip u, W.
    pub max_slip_power: Peak,
    /// Largest |rim travel - belt travel| on the pulley, m.
    pub max_slip_distance: Peak,
    /// Rim travel minus belt travel at the end of the run, m.
    pub final_slip_distance: f64,
    /// Heat the slip (and creep) on the pulley dissipated over the run, J.
    pub slip_heat: f64,
}

#[derive(Clone, Debug, Serialize)]
pub struct TakeUpSummary {
    pub min_position: Peak,
    pub max_position: Peak,
    /// Available travel either way, m.
    pub travel: f64,
    /// The carriage used up its travel and reached an end stop.
    pub travel_exceeded: bool,
    /// Its contact with the end stops: hits, time held, stop force.
    pub stops: crate::take_up::StopSummary,
}

/// Motor work against where it went, J. `residual = motor_work (+ take-up
/// work) - (stored change + losses)`; it closes to the solver tolerance
/// because every power is integrated as a quadrature state.
#[derive(Clone, Debug, Serialize)]
pub struct EnergyBalance {
    pub motor_work: f64,
    pub stored_change: f64,
    pub clutch_heat: f64,
    pub drive_losses: f64,
    pub belt_damping: f64,
    pub resistance_work: f64,
    /// Heat of the belt's slip (and creep) on the drive pulley.
    pub pulley_slip_heat: f64,
    /// Energy the synchroniser and clutch lock-ups removed at the speed jumps.
    pub events: f64,
    /// Work a winch take-up did on the belt, `int 2 T_tu y' dt`, J: a
    /// source beside the motor's work (absent for the other take-ups, whose
    /// counterweight's work is part of the stored change).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub take_up_work: Option<f64>,
    pub residual: f64,
    pub relative_residual: f64,
}

/// One belt element's running record: its tension envelope over the run,
/// its extremes during the start and after it, its slack, and its tension
/// at the last output. Kept together so that an output updates them in one
/// pass over the elements (four passes were a sixth of the recording of a
/// 2,000-unit belt).
#[derive(Clone, Debug)]
struct ElementRecord {
    max: Peak,
    min: Peak,
    during_start: Option<Extremes>,
    after_start: Option<Extremes>,
    slack: crate::slack::SlackTrack,
    final_value: f64,
}

struct GearAcc {
    summary: GearSummary,
    heat_start: Option<f64>,
    heat_end: f64,
}

/// Builds the trace and the running extremes.
pub struct Recorder {
    trace: Trace,
    gears: Vec<GearAcc>,
    /// Per element, in ring order.
    elements: Vec<ElementRecord>,
    /// s (`simulate.output_every`): an element's slack time is its count of
    /// slack outputs times this.
    output_every: f64,
    slip: SlipSummary,
    take_up: Option<(Peak, Peak)>,
    slip_start: Option<f64>,
    /// Per drive, the first time its slip root fell through zero.
    drive_slip_roots: Vec<Option<f64>>,
    /// Per drive, the first time its belt-slip root fell through zero.
    drive_belt_slip_roots: Vec<Option<f64>>,
    stops: crate::take_up::StopRecorder,
}

/// The programme drive's readings a trace row and the extremes both take
/// from the observed state, read once per recorded state.
struct HeadReadings {
    tight: f64,
    loose: f64,
    margin: f64,
    heat: f64,
    slip_speed: f64,
    slip_distance: f64,
    slip_heat: f64,
}

impl HeadReadings {
    fn at(model: &Model, y: &[f64]) -> HeadReadings {
        let tensions = model.tensions();
        let l = &model.layout;
        let (tight, loose) = (tensions[0], tensions[l.nodes - 1]);
        HeadReadings {
            tight,
            loose,
            margin: model.drive.pulley.slip_margin(tight, loose),
            heat: y[l.clutch_heat(0)],
            slip_speed: model.pulley_slip_speed(y),
            slip_distance: y[l.pulley_slip_distance],
            slip_heat: y[l.slip_heat(0)],
        }
    }
}

/// Which side of an event a state recorded between outputs is on.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum EventSide {
    /// The state at a root, before the event changes it. A loss rate that
    /// changes sign there (a brake's or a clutch's slip speed crossing
    /// zero) is zero only within the root's tolerance: a sliding brake at
    /// its stick root read -7.3e-9 W. Its loss rates are not judged; the
    /// outputs on either side and the state the event leaves are.
    AtRoot,
    /// A phase boundary's two sides and the state an event leaves: judged
    /// as an output is.
    Judged,
}

/// What a recorded state is: an output on the grid, or the state on one
/// side of an event between outputs (`Recorder::record_event_instant`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Sample {
    Output,
    EventInstant,
}

fn bigger(p: &mut Peak, value: f64, time: f64) {
    if value > p.value {
        *p = Peak { value, time };
    }
}

fn smaller(p: &mut Peak, value: f64, time: f64) {
    if value < p.value {
        *p = Peak { value, time };
    }
}

impl Recorder {
    /// The belt nodes whose accelerations and jerks the trace and summary
    /// read: the probes', or the head's when there is no probe.
    pub fn recorded_nodes(&self) -> Vec<usize> {
        let mut nodes: Vec<usize> = if self.trace.probes.is_empty() {
            vec![0]
        } else {
            self.trace.probes.iter().map(|p| p.node).collect()
        };
        nodes.extend(self.trace.strands.iter().flat_map(|s| s.nodes()));
        nodes
    }

    pub fn new(s: &Scenario, model: &Model) -> Recorder {
        let probes = s
            .probes
            .iter()
            .map(|p| {
                let node = match p.target {
                    ProbeTarget::Unit { element, unit } => model.ring.unit_node(element, unit),
                    ProbeTarget::Pulley { element } => model.ring.pulley_node(element),
                }
                .unwrap_or(0);
                ProbeSeries {
                    name: p.name.clone(),
                    node,
                    ..ProbeSeries::default()
                }
            })
            .collect();
        // One series per drive, the programme drive's first (`Model::chain`).
        let drives = (0..model.drive_count())
            .map(|k| DriveSeries {
                name: model.chain(k, None).drive.name.clone(),
                index: model.scenario_drives[k],
                ..DriveSeries::default()
            })
            .collect();
        let peak_names: Vec<String> =
            std::iter::once(format!("{}.tight_tension", model.drive.name))
                .chain(s.probes.iter().map(|p| format!("{}.tension", p.name)))
                .collect();
        let named = |quantity: &str| -> Vec<NamedPeak> {
            s.probes
                .iter()
                .map(|p| NamedPeak {
                    name: format!("{}.{quantity}", p.name),
                    value: 0.0,
                    time: 0.0,
                })
                .collect()
        };
        // The gear steps the run begins, each window ending at the stop when
        // a stop during the start cuts it: a gear after the cut is never
        // engaged, and the coast-down is no part of the step it cuts.
        let start_ends = model.programme.start_ends();
        let gears = model
            .programme
            .steps_begun()
            .iter()
            .map(|plan| GearAcc {
                summary: GearSummary {
                    gear: plan.gear_number,
                    start: plan.ramp_start,
                    end: plan.hold_end.min(start_ends),
                    designed_speed: plan.designed_speed,
                    achieved_speed: 0.0,
                    peak_acceleration: Peak::default(),
                    peak_jerk: Peak::default(),
                    peak_output_jerk: Peak::default(),
                    peak_tensions: peak_names
                        .iter()
                        .map(|name| NamedPeak {
                            name: name.clone(),
                            value: f64::NEG_INFINITY,
                            time: 0.0,
                        })
                        .collect(),
                    peak_accelerations: named("acceleration"),
                    peak_jerks: named("jerk"),
                    least_slip_margin: Peak {
                        value: f64::INFINITY,
                        time: 0.0,
                    },
                    clutch_heat: 0.0,
                    motor_peak_torque: Peak::default(),
                    lock_time: None,
                },
                heat_start: None,
                heat_end: 0.0,
            })
            .collect();
        let n = model.layout.nodes;
        // Strand-wide signals are recorded only when an expectation asks.
        let mut strands: Vec<StrandSeries> = Vec::new();
        for e in &s.expectations {
            let (element, quantity) = match e.signal {
                Signal::Strand { element, quantity } => (Some(element), quantity),
                Signal::Belt(quantity) => (None, quantity),
                _ => continue,
            };
            if !strands
                .iter()
                .any(|x| x.element == element && x.quantity == quantity)
            {
                let owner = element.map_or("belt", |i| s.belt.elements[i].name());
                let name = format!("{owner}.{}", crate::verdict::probe_quantity_name(quantity));
                strands.push(StrandSeries::new(name, element, quantity, &model.ring));
            }
        }
        let mut trace = Trace {
            probes,
            drives,
            strands,
            ..Trace::default()
        };
        // One sample per output from 0 to `until`, and one more at a phase
        // end that falls between two outputs.
        let samples = conv_sema::resources::output_samples(s) + model.programme.phases.len() as f64;
        trace.reserve(
            samples.min(usize::MAX as f64) as usize,
            model.layout.carriage.is_some(),
        );
        Recorder {
            trace,
            gears,
            elements: vec![
                ElementRecord {
                    max: Peak {
                        value: f64::NEG_INFINITY,
                        time: 0.0,
                    },
                    min: Peak {
                        value: f64::INFINITY,
                        time: 0.0,
                    },
                    during_start: None,
                    after_start: None,
                    slack: crate::slack::SlackTrack::default(),
                    final_value: 0.0,
                };
                n
            ],
            output_every: s.simulate.output_every.si,
            slip: SlipSummary {
                euler_factor: model.drive.pulley.euler_factor(),
                first_slip_time: None,
                samples_slipping: 0,
                least_margin: Peak {
                    value: f64::INFINITY,
                    time: 0.0,
                },
                required_friction: 0.0,
                creep_speed: model.grip.pulley.creep_speed,
                wrap_mass: model.grip.wrap_mass,
                first_belt_slip_time: None,
                samples_belt_slipping: 0,
                max_slip_speed: Peak::default(),
                max_slip_power: Peak::default(),
                max_slip_distance: Peak::default(),
                final_slip_distance: 0.0,
                slip_heat: 0.0,
            },
            take_up: model.layout.carriage.map(|_| {
                (
                    Peak {
                        value: f64::INFINITY,
                        time: 0.0,
                    },
                    Peak {
                        value: f64::NEG_INFINITY,
                        time: 0.0,
                    },
                )
            }),
            slip_start: None,
            drive_slip_roots: vec![None; model.drive_count()],
            drive_belt_slip_roots: vec![None; model.drive_count()],
            stops: crate::take_up::StopRecorder::new(s.simulate.output_every.si),
        }
    }

    /// Drive `k`'s belt began to slip on its pulley (its belt-slip root).
    pub fn note_belt_slip(&mut self, k: usize, t: f64) {
        if let Some(first) = self.drive_belt_slip_roots.get_mut(k) {
            first.get_or_insert(t);
        }
    }

    /// A zero crossing of drive `k`'s slip root: `starts` when the margin
    /// fell below 1.
    pub fn note_pulley_slip_crossing(&mut self, k: usize, t: f64, starts: bool) {
        if starts {
            if let Some(first) = self.drive_slip_roots.get_mut(k) {
                first.get_or_insert(t);
            }
        }
        if starts && k == 0 {
            self.slip_start.get_or_insert(t);
            if self.slip.first_slip_time.is_none() {
                self.slip.first_slip_time = Some(t);
            }
        }
    }

    fn stops_hit(&self) -> bool {
        self.stops.hits() > 0
    }

    /// A take-up end-stop event (`take_up::apply`).
    pub fn note_take_up(&mut self, t: f64, event: crate::take_up::StopEvent) {
        self.stops.note(t, event);
    }

    pub fn note_lock(&mut self, t: f64, step: usize) {
        if let Some(g) = self.gears.get_mut(step) {
            let s = &mut g.summary;
            if s.lock_time.is_none() && t >= s.start && t <= s.end {
                s.lock_time = Some(t);
            }
        }
    }

    /// Records one output (a trace row and the run's extremes) and checks
    /// its loss rates (`second_law`).
    pub fn record(
        &mut self,
        t: f64,
        y: &[f64],
        model: &mut Model,
    ) -> Result<(), second_law::Violation> {
        Self::observe_and_check(t, y, model)?;
        let model: &Model = model;
        let head = HeadReadings::at(model, y);
        self.push_trace_row(t, y, model, &head);
        self.add_extremes(t, y, model, &head, Sample::Output);
        Ok(())
    }

    /// Records the state on one side of an event between outputs (a clutch
    /// locking or breaking away, a phase boundary, a take-up stop): its
    /// loss rates are checked and it enters the run's peaks and extremes,
    /// but not the trace, whose rows stay on the output grid, nor the
    /// counts of outputs. A peak right after an event is a transient
    /// that decays within a millisecond or so (the output-shaft jerk after
    /// a clutch lock-up); sampled only on the output grid it would be
    /// whatever the first output after it happens to catch, ill-conditioned
    /// and far below the true peak (docs/validation.md, "Peaks at events").
    pub fn record_event_instant(
        &mut self,
        t: f64,
        y: &[f64],
        model: &mut Model,
        side: EventSide,
    ) -> Result<(), second_law::Violation> {
        match side {
            EventSide::Judged => Self::observe_and_check(t, y, model)?,
            EventSide::AtRoot => model.observe(t, y),
        }
        let head = HeadReadings::at(model, y);
        self.add_extremes(t, y, model, &head, Sample::EventInstant);
        Ok(())
    }

    /// Evaluates the model's observation at `(t, y)` and checks every loss
    /// rate in it.
    fn observe_and_check(
        t: f64,
        y: &[f64],
        model: &mut Model,
    ) -> Result<(), second_law::Violation> {
        model.observe(t, y);
        let model: &Model = model;
        let obs = model.observation();
        second_law::check_rates(
            &obs.losses,
            obs.clutch_torque.abs() * model.slip_resolution,
            t,
            model.mode.phase,
        )?;
        // Every drive's own losses, so that one drive's gain cannot hide in
        // another's loss.
        for d in &obs.drives {
            second_law::check_rates(
                &d.losses,
                d.clutch_torque.abs() * model.slip_resolution,
                t,
                model.mode.phase,
            )?;
        }
        Ok(())
    }

    /// One trace row from the observation `observe_and_check` made.
    fn push_trace_row(&mut self, t: f64, y: &[f64], model: &Model, head: &HeadReadings) {
        let obs = model.observation();
        let tensions = model.tensions();
        // The rest only reads the model: borrowing its layout instead of
        // cloning it saves two allocations per output.
        let l = &model.layout;
        let n = l.nodes;
        let tr = &mut self.trace;
        tr.time.push(t);
        tr.phase.push(model.mode.phase);
        tr.gear.push(model.mode.gear.map_or(0, |g| g as u32 + 1));
        tr.commanded_acceleration.push(obs.commanded_belt_accel);
        tr.commanded_speed.push(obs.commanded_belt_speed);
        let node_speed = |i: usize| model.node_rim_speed(y, i);
        let node_pos = |i: usize| model.node_rim_position(y, i);
        for p in &mut tr.probes {
            p.speed.push(node_speed(p.node));
            p.acceleration.push(obs.node_accel[p.node]);
            p.jerk.push(obs.node_jerk[p.node]);
            p.tension.push(tensions[(p.node + n - 1) % n]);
            p.position.push(node_pos(p.node));
        }
        for strand in &mut tr.strands {
            let q = strand.quantity;
            strand.observe(t, |i| match q {
                ProbeQuantity::Speed => node_speed(i),
                ProbeQuantity::Acceleration => obs.node_accel[i],
                ProbeQuantity::Jerk => obs.node_jerk[i],
                ProbeQuantity::Tension => tensions[i],
                ProbeQuantity::Position => node_pos(i),
            });
        }
        {
            let d = &mut tr.drives[0];
            d.tight_tension.push(head.tight);
            d.loose_tension.push(head.loose);
            d.slip_margin.push(head.margin);
            d.motor_speed.push(obs.motor_speed);
            d.motor_torque.push(obs.motor_torque);
            d.clutch_torque.push(obs.clutch_torque);
            d.clutch_slip.push(obs.motor_speed - y[l.input_speed]);
            d.clutch_heat.push(head.heat);
            d.output_speed.push(y[l.output_speed]);
            d.output_acceleration.push(obs.output_accel);
            d.output_jerk.push(obs.output_jerk);
            d.belt_speed.push(model.pulley_belt_speed(y));
            d.pulley_slip_speed.push(head.slip_speed);
            d.pulley_slip_distance.push(head.slip_distance);
            d.pulley_slip_heat.push(head.slip_heat);
        }
        // The further drives: the belt on each pulley from the rim less the
        // slip, its slip heat and (with a clutch) its clutch heat its own
        // quadratures (`Layout::drive_slip_heat`, `drive_clutch_heat`); a
        // direct drive's clutch torque is its motor's and its heat zero.
        for (k, (d, o)) in tr.drives.iter_mut().zip(&obs.drives).enumerate().skip(1) {
            let chain = model.chain(k, None);
            let b = chain.block;
            let belt = chain.rho * y[b.output_speed] - y[b.pulley_slip_speed];
            d.tight_tension.push(o.tight_tension);
            d.loose_tension.push(o.loose_tension);
            d.slip_margin.push(
                chain
                    .drive
                    .pulley
                    .slip_margin(o.tight_tension, o.loose_tension),
            );
            d.motor_speed.push(o.motor_speed);
            d.motor_torque.push(o.motor_torque);
            d.clutch_torque.push(o.clutch_torque);
            d.clutch_slip.push(o.motor_speed - y[b.input_speed]);
            d.clutch_heat.push(if model.has_clutch(k) {
                y[l.clutch_heat(k)]
            } else {
                0.0
            });
            d.output_speed.push(y[b.output_speed]);
            d.output_acceleration.push(o.output_accel);
            d.output_jerk.push(o.output_jerk);
            d.belt_speed.push(belt);
            d.pulley_slip_speed.push(y[b.pulley_slip_speed]);
            d.pulley_slip_distance.push(y[b.pulley_slip_distance]);
            d.pulley_slip_heat.push(y[l.slip_heat(k)]);
        }
        if let Some((cy, _)) = l.carriage {
            // Held, the carriage is at its stop: the solver's interpolation
            // of the constant state can put it an ulp past (seed 7041 of the
            // generator failed the travel verdict by 8.7e-19 m).
            let position = crate::take_up::recorded_position(model, y, cy);
            tr.take_up_position.push(position);
            tr.take_up_stop_force
                .push(crate::take_up::stop_force(model, y));
        }
    }

    /// The run's peaks and extremes at one recorded state. Counts of
    /// outputs (slack, slipping), first and final values come from outputs
    /// only (`Sample::Output`); an event instant adds only to maxima and
    /// minima.
    fn add_extremes(
        &mut self,
        t: f64,
        y: &[f64],
        model: &Model,
        head: &HeadReadings,
        sample: Sample,
    ) {
        let output = sample == Sample::Output;
        let obs = model.observation();
        let tensions = model.tensions();
        let l = &model.layout;
        let n = l.nodes;
        bigger(&mut self.slip.max_slip_speed, head.slip_speed.abs(), t);
        bigger(
            &mut self.slip.max_slip_power,
            obs.losses.pulley_slip_heat,
            t,
        );
        bigger(
            &mut self.slip.max_slip_distance,
            head.slip_distance.abs(),
            t,
        );
        if output {
            self.slip.final_slip_distance = head.slip_distance;
            self.slip.slip_heat = head.slip_heat;
            if model.grip.slipping(head.slip_speed) {
                self.slip.samples_belt_slipping += 1;
                self.slip.first_belt_slip_time.get_or_insert(t);
            }
        }
        if let Some((cy, _)) = l.carriage {
            let position = crate::take_up::recorded_position(model, y, cy);
            if output {
                let stop_force = crate::take_up::stop_force(model, y);
                self.stops.record(t, model.take_up_stop, stop_force);
            }
            if let Some((lo, hi)) = &mut self.take_up {
                smaller(lo, position, t);
                bigger(hi, position, t);
            }
        }
        // One pass over the elements, with the stretches `observe` has
        // just evaluated at this state.
        let stretches = model.last_stretches();
        // A stop during the start ends the start's window at the stop.
        let during_start = in_start(t, model.programme.start_ends());
        for ((element, &tension), &stretch) in self.elements.iter_mut().zip(tensions).zip(stretches)
        {
            bigger(&mut element.max, tension, t);
            smaller(&mut element.min, tension, t);
            let window = if during_start {
                &mut element.during_start
            } else {
                &mut element.after_start
            };
            Extremes::add(window, tension, t);
            if output {
                element.slack.record(t, during_start, stretch, tension);
                element.final_value = tension;
            }
        }
        smaller(&mut self.slip.least_margin, head.margin, t);
        if output && head.margin < 1.0 {
            self.slip.samples_slipping += 1;
            if self.slip.first_slip_time.is_none() {
                self.slip.first_slip_time = Some(t);
            }
        }
        if head.tight > 0.0 && head.loose > 0.0 {
            let required = (head.tight.max(head.loose) / head.tight.min(head.loose)).ln()
                / model.drive.pulley.wrap;
            self.slip.required_friction = self.slip.required_friction.max(required);
        }

        let phase = model.mode.phase;
        if matches!(phase, PhaseKind::Ramp | PhaseKind::Hold) {
            if let Some(g) = self.gears.get_mut(model.mode.step) {
                let s = &mut g.summary;
                if output {
                    s.achieved_speed = model.pulley_belt_speed(y);
                }
                let probes = &self.trace.probes;
                let head_node = [0usize];
                let probe_nodes = probes.iter().map(|p| p.node);
                let probe_nodes = head_node
                    .iter()
                    .copied()
                    .filter(|_| probes.is_empty())
                    .chain(probe_nodes);
                for node in probe_nodes {
                    bigger(&mut s.peak_acceleration, obs.node_accel[node].abs(), t);
                    bigger(&mut s.peak_jerk, obs.node_jerk[node].abs(), t);
                }
                for ((p, a), j) in probes
                    .iter()
                    .zip(&mut s.peak_accelerations)
                    .zip(&mut s.peak_jerks)
                {
                    for (peak, value) in [(a, obs.node_accel[p.node]), (j, obs.node_jerk[p.node])] {
                        if value.abs() > peak.value {
                            peak.value = value.abs();
                            peak.time = t;
                        }
                    }
                }
                bigger(&mut s.peak_output_jerk, obs.output_jerk.abs(), t);
                let tensions = std::iter::once(head.tight)
                    .chain(probes.iter().map(|p| tensions[(p.node + n - 1) % n]));
                for (peak, value) in s.peak_tensions.iter_mut().zip(tensions) {
                    if value > peak.value {
                        peak.value = value;
                        peak.time = t;
                    }
                }
                smaller(&mut s.least_slip_margin, head.margin, t);
                bigger(&mut s.motor_peak_torque, obs.motor_torque.abs(), t);
                if output {
                    g.heat_start.get_or_insert(head.heat);
                    g.heat_end = head.heat;
                }
            }
        }
    }

    #[allow(clippy::too_many_arguments)]
    pub fn finish(
        mut self,
        s: &Scenario,
        model: &Model,
        t_end: f64,
        y_end: &[f64],
        stored_change: f64,
        events: f64,
        stats: SolverStats,
    ) -> (Trace, Summary) {
        let signals = self
            .trace
            .columns()
            .into_iter()
            .filter(|c| !c.values.is_empty())
            .map(|c| {
                let mut max = Peak {
                    value: f64::NEG_INFINITY,
                    time: 0.0,
                };
                let mut min = Peak {
                    value: f64::INFINITY,
                    time: 0.0,
                };
                for (&v, &t) in c.values.iter().zip(&self.trace.time) {
                    bigger(&mut max, v, t);
                    smaller(&mut min, v, t);
                }
                SignalSummary {
                    name: c.name,
                    unit: c.unit,
                    final_value: *c.values.last().unwrap_or(&f64::NAN),
                    max: max.value,
                    max_time: max.time,
                    min: min.value,
                    min_time: min.time,
                }
            })
            .collect();
        let node_name = |i: usize| model.ring.nodes[i].name.clone();
        let n = model.layout.nodes;
        let positions = element_positions(&model.ring);
        let envelope: Vec<ElementEnvelope> = self
            .elements
            .iter()
            .enumerate()
            .map(|(j, element)| ElementEnvelope {
                element: j,
                from: node_name(j),
                to: node_name((j + 1) % n),
                max: element.max,
                min: element.min,
                final_value: element.final_value,
                position: positions.as_ref().map(|p| p[j]),
                length: model.ring.elements[j].length,
                segment: element_segment(&model.ring, j)
                    .map_or_else(String::new, |e| s.belt.elements[e].name().to_string()),
                during_start: element.during_start,
                after_start: element.after_start,
            })
            .collect();
        for g in &mut self.gears {
            g.summary.clutch_heat = g.heat_end - g.heat_start.unwrap_or(g.heat_end);
        }
        let q = model.layout.quadrature;
        let motor_work = y_end[q + layout::Q_MOTOR];
        let clutch_heat = y_end[q + layout::Q_CLUTCH];
        let drive_losses = y_end[q + layout::Q_DRIVE];
        let belt_damping = y_end[q + layout::Q_BELT];
        let resistance_work = y_end[q + layout::Q_RESISTANCE];
        let pulley_slip_heat = y_end[q + layout::Q_PULLEY_SLIP];
        let take_up_work = model.layout.take_up_work.map(|w| y_end[w]);
        let residual = motor_work + take_up_work.unwrap_or(0.0)
            - (stored_change
                + clutch_heat
                + pulley_slip_heat
                + drive_losses
                + belt_damping
                + resistance_work
                + events);
        let scale = (motor_work.abs() + take_up_work.unwrap_or(0.0).abs()).max(f64::MIN_POSITIVE);
        let take_up = match (self.take_up, model.take_up) {
            (Some((lo, hi)), TakeUpModel::Gravity { travel, .. }) => Some(TakeUpSummary {
                min_position: lo,
                max_position: hi,
                travel,
                travel_exceeded: self.stops_hit(),
                stops: self.stops.clone().finish(),
            }),
            _ => None,
        };
        let slack = crate::slack::slack_elements(
            self.elements.iter().map(|element| &element.slack),
            &model.ring,
            self.output_every,
        );
        let warnings = crate::slack::slack_warning(&slack, n).into_iter().collect();
        let summary = Summary {
            schema_version: SUMMARY_SCHEMA_VERSION,
            scenario: s.name.clone(),
            drive: DriveSummary::of(s, model),
            drives: DriveResult::of_every(
                s,
                model,
                &self.trace,
                &self.drive_slip_roots,
                &self.drive_belt_slip_roots,
            ),
            end_time: t_end,
            end_of_start: model.programme.end_of_start,
            signals,
            gears: self.gears.into_iter().map(|g| g.summary).collect(),
            envelope,
            slip: self.slip,
            take_up,
            // Filled in by the run from its `stop::StopRecorder`.
            stop: None,
            // Filled in by the run (`condition::trip_summaries`).
            trips: Vec::new(),
            slack,
            energy: EnergyBalance {
                motor_work,
                stored_change,
                clutch_heat,
                drive_losses,
                belt_damping,
                resistance_work,
                pulley_slip_heat,
                events,
                take_up_work,
                residual,
                relative_residual: residual / scale,
            },
            stats,
            verdicts: Vec::new(),
            warnings,
            tension_limits: crate::standard::tension_limits(s),
            motor_curve: crate::standard::motor_curve(model),
        };
        (self.trace, summary)
    }
}

/// Whether an output at `t` belongs to the start: at or before
/// `end_of_start`, with the roundoff of output times that are multiples of
/// the output interval allowed for.
pub fn in_start(t: f64, end_of_start: f64) -> bool {
    t <= end_of_start + 1e-9 * end_of_start.abs().max(1.0)
}

/// The centre of every ring element along the loop from the head, in
/// layout order, m; `None` unless every element's length is known.
pub fn element_positions(ring: &conv_model::ring::Ring) -> Option<Vec<f64>> {
    let mut out = Vec::with_capacity(ring.elements.len());
    let mut start = 0.0;
    for e in &ring.elements {
        let l = e.length?;
        out.push(start + l / 2.0);
        start += l;
    }
    Some(out)
}

/// The belt segment (index into `Belt::elements`) ring element `j` belongs
/// to: one of its two nodes is a unit of that segment (the other a unit of
/// the same segment or the pulley at its end).
pub fn element_segment(ring: &conv_model::ring::Ring, j: usize) -> Option<usize> {
    let n = ring.len();
    [j, (j + 1) % n]
        .into_iter()
        .find_map(|i| match ring.nodes[i].kind {
            conv_model::ring::NodeKind::Unit { element, .. } => Some(element),
            _ => None,
        })
}
