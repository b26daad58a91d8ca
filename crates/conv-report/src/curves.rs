//! `convc curves`: the classical soft-start curves (eq. 1-4) side by side for
//! one target speed and start time, optionally with the segmented programme
//! of a scenario (eq. 5) - peak acceleration, peak jerk and when they occur,
//! as a table and as the paper's figure 1.

use conv_model::curves::{
    classical_accel, classical_jerk, classical_speed, peak_accel_at, peak_jerk_at,
};
use conv_model::programme::{Command, Programme};
use conv_sema::scenario::CurveKind;
use conv_units::sig;
use serde::Serialize;

use crate::plot::{render_svg, Chart, Legend, Line};
use crate::table::Table;
use crate::ReportError;

/// One curve's peaks.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CurveRow {
    /// "sine (eq. 1)", ...
    pub curve: String,
    /// m/s^2.
    pub peak_acceleration: f64,
    /// s.
    pub peak_acceleration_at: f64,
    /// Largest |jerk|, m/s^3.
    pub peak_jerk: f64,
    /// s.
    pub peak_jerk_at: f64,
    /// Speed reached at the end, m/s.
    pub final_speed: f64,
    /// Length of the start, s.
    pub duration: f64,
}

/// The comparison `convc curves` prints.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Comparison {
    /// m/s.
    pub target_speed: f64,
    /// s.
    pub time: f64,
    pub trapezoid_n: u32,
    pub rows: Vec<CurveRow>,
    /// The scenario's programme, when one was given.
    pub programme: Option<CurveRow>,
    #[serde(skip)]
    segmented: Option<Programme>,
}

/// The four classical curves in the paper's order, with their equations.
pub fn kinds(n: u32) -> [(CurveKind, String); 4] {
    [
        (CurveKind::Sine, "sine (eq. 1)".to_string()),
        (CurveKind::Triangular, "triangular (eq. 2)".to_string()),
        (
            CurveKind::Trapezoid { n },
            format!("trapezoidal N={n} (eq. 3)"),
        ),
        (CurveKind::Parabolic, "parabolic (eq. 4)".to_string()),
    ]
}

/// Compares eq. 1-4 for target speed `v_b` (m/s) reached in `t_total` (s).
pub fn compare(v_b: f64, t_total: f64, n: u32) -> Comparison {
    let rows = kinds(n)
        .into_iter()
        .map(|(kind, curve)| {
            let a = peak_accel_at(kind, v_b, t_total);
            let j = peak_jerk_at(kind, v_b, t_total);
            CurveRow {
                curve,
                peak_acceleration: a.value,
                peak_acceleration_at: a.at,
                peak_jerk: j.value,
                peak_jerk_at: j.at,
                final_speed: classical_speed(kind, v_b, t_total, t_total),
                duration: t_total,
            }
        })
        .collect();
    Comparison {
        target_speed: v_b,
        time: t_total,
        trapezoid_n: n,
        rows,
        programme: None,
        segmented: None,
    }
}

impl Comparison {
    /// Adds the scenario's programme (segmented or classical) as a row and a
    /// panel of the figure.
    pub fn with_programme(mut self, name: &str, p: Programme) -> Comparison {
        let (a, j) = match &p.command {
            Command::Segmented(c) => {
                // Each N = 4 trapezoid peaks at a_kmax from a quarter of its
                // ramp on, and its jerk a_kmax / (T_k / 4) starts at once.
                let mut a = (0.0, 0.0);
                let mut j = (0.0, 0.0);
                for s in &c.segments {
                    if s.ramp <= 0.0 {
                        continue;
                    }
                    if s.a_max.abs() > a.0 {
                        a = (s.a_max.abs(), s.start + s.ramp / 4.0);
                    }
                    let jerk = (s.a_max / (s.ramp / 4.0)).abs();
                    if jerk > j.0 {
                        j = (jerk, s.start);
                    }
                }
                (a, j)
            }
            Command::Curve {
                kind,
                target_speed,
                time,
            } => {
                let a = peak_accel_at(*kind, *target_speed, *time);
                let j = peak_jerk_at(*kind, *target_speed, *time);
                ((a.value, a.at), (j.value, j.at))
            }
        };
        self.programme = Some(CurveRow {
            curve: format!("{name} programme"),
            peak_acceleration: a.0,
            peak_acceleration_at: a.1,
            peak_jerk: j.0,
            peak_jerk_at: j.1,
            final_speed: p.speed(p.end_of_start),
            duration: p.end_of_start,
        });
        self.segmented = Some(p);
        self
    }

    fn all_rows(&self) -> impl Iterator<Item = &CurveRow> {
        self.rows.iter().chain(self.programme.iter())
    }

    /// The comparison table.
    pub fn table(&self) -> Table {
        let mut t = Table::new(&[
            ("curve", ""),
            ("peak acceleration", "m/s^2"),
            ("at", "s"),
            ("peak jerk", "m/s^3"),
            ("at", "s"),
            ("final speed", "m/s"),
            ("duration", "s"),
        ]);
        for r in self.all_rows() {
            t.push(vec![
                r.curve.clone(),
                sig(r.peak_acceleration, 4),
                sig(r.peak_acceleration_at, 4),
                sig(r.peak_jerk, 4),
                sig(r.peak_jerk_at, 4),
                sig(r.final_speed, 4),
                sig(r.duration, 4),
            ]);
        }
        t
    }

    /// The plain-text comparison.
    pub fn render_text(&self) -> String {
        format!(
            "Start curves to {} m/s in {} s (Li & Li 2022, section 2)\n{}",
            sig(self.target_speed, 4),
            sig(self.time, 4),
            self.table().to_text("")
        )
    }

    /// The JSON comparison, pretty-printed.
    pub fn render_json(&self) -> String {
        let mut s = serde_json::to_string_pretty(self)
            .unwrap_or_else(|e| format!("{{\"error\": \"{e}\"}}"));
        s.push('\n');
        s
    }

    /// The charts of figure 1: acceleration and jerk of eq. 1-4 over the
    /// start, and the programme's acceleration when one was given.
    pub fn charts(&self) -> Vec<Chart> {
        let (v_b, tt, n) = (self.target_speed, self.time, self.trapezoid_n);
        let samples = 1200;
        let grid: Vec<f64> = (0..=samples)
            .map(|i| tt * i as f64 / samples as f64)
            .collect();
        let lines = |f: fn(CurveKind, f64, f64, f64) -> f64| -> Vec<Line> {
            kinds(n)
                .into_iter()
                .map(|(kind, label)| Line {
                    label,
                    points: grid.iter().map(|&t| (t, f(kind, v_b, tt, t))).collect(),
                    command: false,
                })
                .collect()
        };
        let mut out = vec![
            Chart {
                id: "curves-acceleration".into(),
                title: format!(
                    "Start curves: acceleration ({} m/s in {} s)",
                    sig(v_b, 3),
                    sig(tt, 3)
                ),
                paper: "paper fig. 1".into(),
                x_label: "time t [s]".into(),
                y_label: "acceleration a [m/s^2]".into(),
                lines: lines(classical_accel),
                shade: Vec::new(),
                legend: Legend::UpperRight,
            },
            Chart {
                id: "curves-jerk".into(),
                title: "Start curves: jerk".into(),
                paper: "paper fig. 1 (derivative)".into(),
                x_label: "time t [s]".into(),
                y_label: "jerk j [m/s^3]".into(),
                lines: lines(classical_jerk),
                shade: Vec::new(),
                legend: Legend::UpperRight,
            },
        ];
        if let (Some(p), Some(row)) = (&self.segmented, &self.programme) {
            let end = p.end_of_start.max(f64::MIN_POSITIVE);
            let steps = 4000;
            let t: Vec<f64> = (0..=steps).map(|i| end * i as f64 / steps as f64).collect();
            out.push(Chart {
                id: "curves-programme".into(),
                title: format!("{}: commanded acceleration", row.curve),
                paper: "paper eq. 5 (segmented curve)".into(),
                x_label: "time t [s]".into(),
                y_label: "acceleration a [m/s^2]".into(),
                lines: vec![Line {
                    label: row.curve.clone(),
                    points: t.iter().map(|&x| (x, p.accel(x))).collect(),
                    command: false,
                }],
                shade: Vec::new(),
                legend: Legend::UpperRight,
            });
        }
        out
    }

    /// Figure 1 as one SVG document: the charts stacked vertically.
    pub fn render_svg(&self) -> Result<String, ReportError> {
        let charts = self.charts();
        let mut body = String::new();
        let mut y = 0;
        for c in &charts {
            let svg = render_svg(c)?;
            // Each chart is its own <svg> nested at its offset; the outer
            // document only positions them.
            let inner = svg
                .trim_start()
                .strip_prefix("<svg")
                .map(|rest| format!("<svg y=\"{y}\"{rest}"))
                .unwrap_or(svg);
            body.push_str(&inner);
            body.push('\n');
            y += crate::plot::HEIGHT;
        }
        Ok(format!(
            "<svg width=\"{w}\" height=\"{y}\" viewBox=\"0 0 {w} {y}\" xmlns=\"http://www.w3.org/2000/svg\">\n{body}</svg>\n",
            w = crate::plot::WIDTH
        ))
    }
}

#[cfg(test)]
mod tests {
    //! The paper's rankings (Li & Li 2022, section 2) from first principles: the
    //! curves are written out again here from the reference's table and
    //! their peaks found by dense sampling, independent of conv-model's
    //! closed-form peaks; then the comparison's own rows must agree.

    use super::*;
    use std::f64::consts::PI;

    fn accel(name: &str, n: f64, v: f64, tt: f64, t: f64) -> f64 {
        match name {
            "sine" => PI * v / (2.0 * tt) * (PI * t / tt).sin(),
            "triangular" if t <= tt / 2.0 => 4.0 * v * t / (tt * tt),
            "triangular" => 4.0 * v * (1.0 / tt - t / (tt * tt)),
            "trapezoid" => {
                let ts = tt / n;
                if t <= ts {
                    n * n * v * t / ((n - 1.0) * tt * tt)
                } else if t < tt - ts {
                    n * v / ((n - 1.0) * tt)
                } else {
                    n * n * v * (tt - t) / ((n - 1.0) * tt * tt)
                }
            }
            _ => 6.0 * v * (t / (tt * tt) - t * t / (tt * tt * tt)),
        }
    }

    /// Peak |a| and peak |da/dt| by sampling and finite differences.
    fn sampled_peaks(name: &str, n: f64, v: f64, tt: f64) -> (f64, f64) {
        let k = 200_000;
        let h = tt / k as f64;
        let mut a_max: f64 = 0.0;
        let mut j_max: f64 = 0.0;
        for i in 0..k {
            let (t0, t1) = (i as f64 * h, (i + 1) as f64 * h);
            let (a0, a1) = (accel(name, n, v, tt, t0), accel(name, n, v, tt, t1));
            a_max = a_max.max(a0.abs()).max(a1.abs());
            j_max = j_max.max(((a1 - a0) / h).abs());
        }
        (a_max, j_max)
    }

    fn order(values: &[(&str, f64)]) -> Vec<String> {
        let mut v = values.to_vec();
        v.sort_by(|a, b| b.1.total_cmp(&a.1));
        v.into_iter().map(|(n, _)| n.to_string()).collect()
    }

    fn rankings(n: u32) -> (Vec<String>, Vec<String>) {
        let (v, tt) = (4.32, 40.0);
        let names = ["sine", "triangular", "trapezoid", "parabolic"];
        let peaks: Vec<(f64, f64)> = names
            .iter()
            .map(|name| sampled_peaks(name, f64::from(n), v, tt))
            .collect();
        let a: Vec<(&str, f64)> = names.iter().zip(&peaks).map(|(n, p)| (*n, p.0)).collect();
        let j: Vec<(&str, f64)> = names.iter().zip(&peaks).map(|(n, p)| (*n, p.1)).collect();
        // The comparison's closed-form rows agree with the sampled peaks.
        let c = compare(v, tt, n);
        for (row, p) in c.rows.iter().zip(&peaks) {
            assert!(
                (row.peak_acceleration - p.0).abs() < 1e-4 * p.0,
                "{row:?} vs {p:?}"
            );
            assert!((row.peak_jerk - p.1).abs() < 1e-3 * p.1, "{row:?} vs {p:?}");
            assert!((row.final_speed - v).abs() < 1e-9);
        }
        (order(&a), order(&j))
    }

    #[test]
    fn peak_acceleration_ranks_triangular_sine_parabolic_trapezoidal() {
        for n in [4, 5, 8] {
            assert_eq!(
                rankings(n).0,
                ["triangular", "sine", "parabolic", "trapezoid"],
                "N = {n}"
            );
        }
    }

    #[test]
    fn peak_jerk_ranks_parabolic_first_for_n_4_and_trapezoidal_first_above() {
        assert_eq!(
            rankings(4).1,
            ["parabolic", "trapezoid", "sine", "triangular"]
        );
        for n in [5, 6, 10] {
            assert_eq!(
                rankings(n).1,
                ["trapezoid", "parabolic", "sine", "triangular"],
                "N = {n}"
            );
        }
    }

    #[test]
    fn reference_peak_values_for_n_4() {
        // Li & Li 2022, section 2: a in units of v_b/T, j in units of v_b/T^2.
        let c = compare(1.0, 1.0, 4);
        let expect = [(1.571, 4.935), (2.0, 4.0), (1.333, 5.333), (1.5, 6.0)];
        for (row, (a, j)) in c.rows.iter().zip(expect) {
            assert!((row.peak_acceleration - a).abs() < 5e-4, "{row:?}");
            assert!((row.peak_jerk - j).abs() < 5e-4, "{row:?}");
        }
    }

    #[test]
    fn figure_one_has_four_curves_per_panel() {
        let svg = compare(4.32, 40.0, 4).render_svg().unwrap();
        let series = svg.matches("<polyline").filter(|_| true).count();
        assert!(series >= 8, "{series}");
        assert!(svg.contains("acceleration a [m/s^2]"));
        assert!(svg.contains("jerk j [m/s^3]"));
        assert!(svg.contains("parabolic (eq. 4)"));
    }
}
