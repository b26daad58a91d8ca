//! Slack belt: which elements went slack, when, for how long and how low
//! their tension fell (`Summary::slack`), the run's warning about it
//! (`conv::sim::slack`) and the built-in verdict on the carry strand during
//! the start (`limits.max_carry_slack_time`).
//!
//! An element is slack while its stretch is below zero: its tension is then
//! below `3/32 T_delta`, the law's value at zero stretch, and the linear
//! element of earlier versions would have carried compression there
//! (`element_law`, docs/model.md "A belt that goes slack"). Times are read at
//! the outputs, so a duration is the number of outputs at which the element
//! was slack times `simulate.output_every`.

use conv_model::ring::{NodeKind, Ring};
use conv_sema::scenario::Scenario;
use serde::Serialize;

use crate::summary::{Peak, RunWarning};
use crate::verdict::Verdict;

/// One element that went slack during the run.
#[derive(Clone, Debug, Serialize)]
pub struct ElementSlack {
    pub element: usize,
    /// The two nodes it joins, downstream first: `carry.unit[7] -> carry.unit[8]`.
    pub place: String,
    /// Whether it belongs to the carry strand (head to the first loop pulley).
    pub carry: bool,
    /// First and last output at which it was slack, s.
    pub first_time: f64,
    pub last_time: f64,
    /// Time slack over the whole run, s.
    pub duration: f64,
    /// Time slack up to `end_of_start`, s.
    pub duration_in_start: f64,
    /// How many separate times it went slack.
    pub episodes: usize,
    /// Its least tension over the run and when, N.
    pub least_tension: Peak,
}

/// One element's slack from output to output. The recorder keeps one per
/// element beside the element's tension envelope and updates both in its
/// one pass over the elements (`summary::Recorder::record`).
#[derive(Clone, Debug, Default)]
pub struct SlackTrack {
    slack: bool,
    first_time: Option<f64>,
    last_time: f64,
    outputs: usize,
    outputs_in_start: usize,
    episodes: usize,
    least: Option<Peak>,
}

impl SlackTrack {
    /// One output at time `t` (`in_start`: at or before `end_of_start`,
    /// `summary::in_start`): the element's stretch (m) and tension (N).
    #[inline]
    pub fn record(&mut self, t: f64, in_start: bool, stretch: f64, tension: f64) {
        if self.least.is_none_or(|p| tension < p.value) {
            self.least = Some(Peak {
                value: tension,
                time: t,
            });
        }
        let slack = stretch < 0.0;
        if slack {
            if !self.slack {
                self.episodes += 1;
            }
            self.first_time.get_or_insert(t);
            self.last_time = t;
            self.outputs += 1;
            if in_start {
                self.outputs_in_start += 1;
            }
        }
        self.slack = slack;
    }
}

/// The elements that went slack, in loop order, from every element's track
/// (element `j` the `j`-th); `output_every` turns a count of outputs into a
/// duration.
pub fn slack_elements<'a>(
    tracks: impl Iterator<Item = &'a SlackTrack>,
    ring: &Ring,
    output_every: f64,
) -> Vec<ElementSlack> {
    let n = ring.len();
    let carry = carry_elements(ring);
    tracks
        .enumerate()
        .filter_map(|(j, track)| {
            let first_time = track.first_time?;
            Some(ElementSlack {
                element: j,
                place: format!("{} -> {}", ring.nodes[j].name, ring.nodes[(j + 1) % n].name),
                carry: j < carry,
                first_time,
                last_time: track.last_time,
                duration: track.outputs as f64 * output_every,
                duration_in_start: track.outputs_in_start as f64 * output_every,
                episodes: track.episodes,
                least_tension: track.least.unwrap_or_default(),
            })
        })
        .collect()
}

/// The number of elements of the carry strand: the belt from the head pulley
/// to the first loop pulley of the layout (the tail in a head-to-tail
/// layout), elements `0 .. p` for the pulley at node `p`. A loop without a
/// pulley has its first segment as the carry strand.
pub fn carry_elements(ring: &Ring) -> usize {
    let n = ring.len();
    let first_segment = ring.nodes.get(1).and_then(|node| match node.kind {
        NodeKind::Unit { element, .. } => Some(element),
        _ => None,
    });
    (1..n)
        .find(|&i| match ring.nodes[i].kind {
            NodeKind::Pulley { .. } | NodeKind::DrivePulley { .. } => true,
            NodeKind::Unit { element, .. } => Some(element) != first_segment,
        })
        .unwrap_or(n)
}

/// The run's warning when any element went slack: how many, and the one
/// slack longest, with its first time and least tension.
pub fn slack_warning(slack: &[ElementSlack], elements: usize) -> Option<RunWarning> {
    let longest = slack.iter().max_by(|a, b| {
        a.duration
            .total_cmp(&b.duration)
            .then(b.least_tension.value.total_cmp(&a.least_tension.value))
    })?;
    let others = match slack.len() {
        1 => String::new(),
        k => format!(" ({k} of {elements} elements went slack)"),
    };
    Some(RunWarning {
        code: crate::codes::SIM_SLACK,
        message: format!(
            "the belt goes slack: the element {} is slack from t = {} s for {} s in all, \
             least tension {} N{others}; a slack belt sags between the idlers and its \
             tension wave travels on only when it is taut again",
            longest.place,
            conv_units::sig(longest.first_time, 4),
            conv_units::sig(longest.duration, 3),
            conv_units::sig(longest.least_tension.value, 3),
        ),
        place: longest.place.clone(),
        time: longest.first_time,
        value: longest.duration,
        unit: "s",
    })
}

/// Every run's verdict on the carry strand during the start: no carry
/// element may be slack for longer than `limits.max_carry_slack_time`
/// (default 0 s) before `end_of_start`. A slack carry strand lets the belt
/// sag between the idlers and spill its load, and the drive's torque then
/// reaches the tail only when the belt is taut again. The deciding value is
/// the longest such time, the element its series, its first slack time the
/// time.
pub fn carry_slack_verdict(s: &Scenario, slack: &[ElementSlack]) -> Verdict {
    let limit = s.limits.max_carry_slack_time.si;
    let worst = slack
        .iter()
        .filter(|e| e.carry && e.duration_in_start > 0.0)
        .max_by(|a, b| a.duration_in_start.total_cmp(&b.duration_in_start));
    let (value, time, series) = match worst {
        Some(e) => (e.duration_in_start, e.first_time, e.place.clone()),
        None => (0.0, 0.0, "carry strand".to_string()),
    };
    Verdict::at_most(
        format!(
            "the carry strand does not go slack during the start (slack time per element <= {})",
            conv_sema::fields::show(limit, "s")
        ),
        series,
        value,
        time,
        limit,
    )
}
