//! The hand-made fixture run directory `tests/fixtures/run-small`: a
//! two-gear start sampled every 0.1 s for 20 s, built from closed-form
//! formulas so that every number the report derives from it can be stated
//! exactly in the tests. The numbers need no physical truth; they only need
//! the shapes a report must handle (ramps, holds, a shift with a speed loss
//! and a jerk spike, a rear probe that lags the front).
//!
//! The formulas, with t = i / 10 s and i = 0..=200:
//! - programme: gear 1 ramps on [0, 4) with an N = 4 trapezoid of plateau
//!   0.18 m/s^2 and holds on [4, 9); the shift takes [9, 10): release 9.0,
//!   open 9.1, neutral 9.2, select 9.3, engage_gear 9.4-9.5, close_gap 9.6,
//!   touch 9.7-9.9 (neutral to engage_gear report gear 0); gear 2 ramps on
//!   [10, 14) with plateau 0.12 m/s^2 and holds on [14, 17); then `run`.
//! - front.acceleration = the commanded trapezoid in ramp and hold, -0.05 in
//!   every shift phase, 0 in run; front.jerk = the trapezoid's jerk (plateau /
//!   (T/4) on the first quarter, minus that on the last), -0.8 in release,
//!   +0.3 in touch, 0 in the other shift phases; front.speed is the
//!   trapezoidal-rule integral of front.acceleration (exact on the ramps,
//!   whose kinks fall on samples); position likewise from the speed.
//! - rear.* = front.* delayed by 0.5 s (5 samples, zero before), with
//!   acceleration and jerk scaled by 0.9.
//! - front.tension = 60000 + 250000 a_front N; rear.tension = 40000 +
//!   200000 a_rear N; head.tight_tension = front.tension + 5000 N;
//!   head.loose_tension = 33000 - 2000 a_front N; slip margin =
//!   F2 (4 - 1) / (F1 - F2) (e^(mu alpha) = 4).
//! - head.output_speed = front.speed / 0.5 m * 10 rad/s per m/s (pulley
//!   radius 0.5 m, reducer 10); output acceleration and jerk are 20 times
//!   the front's; motor speed 155 rad/s; motor torque 2000 + 5000 a_front
//!   N*m; clutch torque the motor torque in ramp, hold and run, 0 in shifts;
//!   clutch heat grows 2000 J per sample in ramp.
//!
//! `summary.json` states the programme's windows, designed speeds and
//! verdicts consistent with these formulas. Regenerate the committed files
//! with `UPDATE_FIXTURE=1 cargo test -p conv-report --test report`.

#![allow(dead_code)]

use std::fmt::Write;
use std::path::PathBuf;

pub const N: usize = 200;
pub const EULER: f64 = 4.0;

pub fn fixture_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/run-small")
}

pub fn phase(i: usize) -> &'static str {
    match i {
        0..=39 => "ramp",
        40..=89 => "hold",
        90 => "release",
        91 => "open",
        92 => "neutral",
        93 => "select",
        94..=95 => "engage_gear",
        96 => "close_gap",
        97..=99 => "touch",
        100..=139 => "ramp",
        140..=169 => "hold",
        _ => "run",
    }
}

pub fn gear(i: usize) -> u32 {
    match i {
        0..=91 => 1,
        92..=95 => 0,
        _ => 2,
    }
}

fn time(i: usize) -> f64 {
    i as f64 / 10.0
}

/// (start, ramp, plateau) of the two trapezoids.
const SEGMENTS: [(f64, f64, f64); 2] = [(0.0, 4.0, 0.18), (10.0, 4.0, 0.12)];

fn trapezoid(t: f64) -> (f64, f64) {
    for (start, ramp, a) in SEGMENTS {
        let tau = t - start;
        if (0.0..ramp).contains(&tau) {
            let q = ramp / 4.0;
            return if tau <= q {
                (a * tau / q, a / q)
            } else if tau < ramp - q {
                (a, 0.0)
            } else {
                (a * (ramp - tau) / q, -a / q)
            };
        }
    }
    (0.0, 0.0)
}

fn command_speed(t: f64) -> f64 {
    SEGMENTS
        .iter()
        .map(|&(start, ramp, a)| {
            let tau = (t - start).clamp(0.0, ramp);
            if tau <= ramp / 4.0 {
                2.0 * a * tau * tau / ramp
            } else if tau < 0.75 * ramp {
                a * ramp / 8.0 + a * (tau - ramp / 4.0)
            } else {
                let q = ramp - tau;
                0.75 * a * ramp - 2.0 * a * q * q / ramp
            }
        })
        .sum()
}

pub struct Series {
    pub cmd_a: Vec<f64>,
    pub cmd_v: Vec<f64>,
    pub front: [Vec<f64>; 5],
    pub rear: [Vec<f64>; 5],
    pub drive: Vec<Vec<f64>>,
}

fn integrate(a: &[f64]) -> Vec<f64> {
    let mut v = vec![0.0; a.len()];
    for i in 1..a.len() {
        v[i] = v[i - 1] + 0.05 * (a[i - 1] + a[i]);
    }
    v
}

pub fn series() -> Series {
    let idx: Vec<usize> = (0..=N).collect();
    let cmd_a: Vec<f64> = idx.iter().map(|&i| trapezoid(time(i)).0).collect();
    let cmd_v: Vec<f64> = idx.iter().map(|&i| command_speed(time(i))).collect();
    let fa: Vec<f64> = idx
        .iter()
        .map(|&i| match phase(i) {
            "ramp" | "hold" => trapezoid(time(i)).0,
            "run" => 0.0,
            _ => -0.05,
        })
        .collect();
    let fj: Vec<f64> = idx
        .iter()
        .map(|&i| match phase(i) {
            "ramp" | "hold" => trapezoid(time(i)).1,
            "release" => -0.8,
            "touch" => 0.3,
            _ => 0.0,
        })
        .collect();
    let fv = integrate(&fa);
    let fx = integrate(&fv);
    let ft: Vec<f64> = fa.iter().map(|a| 60000.0 + 250000.0 * a).collect();
    let delay = |x: &[f64], k: f64| -> Vec<f64> {
        idx.iter()
            .map(|&i| if i >= 5 { k * x[i - 5] } else { 0.0 })
            .collect()
    };
    let ra = delay(&fa, 0.9);
    let rj = delay(&fj, 0.9);
    let rv = delay(&fv, 1.0);
    let rx = delay(&fx, 1.0);
    let rt: Vec<f64> = ra.iter().map(|a| 40000.0 + 200000.0 * a).collect();
    let tight: Vec<f64> = ft.iter().map(|f| f + 5000.0).collect();
    let loose: Vec<f64> = fa.iter().map(|a| 33000.0 - 2000.0 * a).collect();
    let margin: Vec<f64> = tight
        .iter()
        .zip(&loose)
        .map(|(f1, f2)| f2 * (EULER - 1.0) / (f1 - f2))
        .collect();
    let motor_speed = vec![155.0; N + 1];
    let motor_torque: Vec<f64> = fa.iter().map(|a| 2000.0 + 5000.0 * a).collect();
    let clutch_torque: Vec<f64> = idx
        .iter()
        .map(|&i| match phase(i) {
            "ramp" | "hold" | "run" => motor_torque[i],
            _ => 0.0,
        })
        .collect();
    let output_speed: Vec<f64> = fv.iter().map(|v| v / 0.5 * 10.0).collect();
    let clutch_slip: Vec<f64> = output_speed.iter().map(|w| 155.0 - w).collect();
    let mut heat = vec![0.0; N + 1];
    for i in 1..=N {
        heat[i] = heat[i - 1] + if phase(i) == "ramp" { 2000.0 } else { 0.0 };
    }
    let oa: Vec<f64> = fa.iter().map(|a| a * 20.0).collect();
    let oj: Vec<f64> = fj.iter().map(|j| j * 20.0).collect();
    Series {
        cmd_a,
        cmd_v,
        front: [fv, fa, fj, ft, fx],
        rear: [rv, ra, rj, rt, rx],
        drive: vec![
            tight,
            loose,
            margin,
            motor_speed,
            motor_torque,
            clutch_torque,
            clutch_slip,
            heat,
            output_speed,
            oa,
            oj,
        ],
    }
}

pub fn trace_csv() -> String {
    let s = series();
    let mut out = String::from(
        "time[s],phase,gear,command.acceleration[m/s^2],command.speed[m/s],\
front.speed[m/s],front.acceleration[m/s^2],front.jerk[m/s^3],front.tension[N],front.position[m],\
rear.speed[m/s],rear.acceleration[m/s^2],rear.jerk[m/s^3],rear.tension[N],rear.position[m],\
head.tight_tension[N],head.loose_tension[N],head.slip_margin[1],head.motor_speed[rad/s],\
head.motor_torque[N*m],head.clutch_torque[N*m],head.clutch_slip[rad/s],head.clutch_heat[J],\
head.output_speed[rad/s],head.output_acceleration[rad/s^2],head.output_jerk[rad/s^3]\n",
    );
    for i in 0..=N {
        write!(out, "{:.6},{},{}", time(i), phase(i), gear(i)).unwrap();
        let row = [&s.cmd_a, &s.cmd_v]
            .into_iter()
            .chain(s.front.iter())
            .chain(s.rear.iter())
            .chain(s.drive.iter());
        for col in row {
            write!(out, ",{:.9e}", col[i]).unwrap();
        }
        out.push('\n');
    }
    out
}

fn peak(v: f64, t: f64) -> serde_json::Value {
    serde_json::json!({ "value": v, "time": t })
}

pub fn summary_json() -> String {
    let s = series();
    let fv = &s.front[0];
    let margin = &s.drive[2];
    let (mi, mv) =
        margin.iter().enumerate().fold(
            (0, f64::INFINITY),
            |b, (i, &m)| if m < b.1 { (i, m) } else { b },
        );
    let final_speed = fv[N];
    let final_rpm = s.drive[8][N] * 30.0 / std::f64::consts::PI;
    let verdict = |text: &str,
                   passed: bool,
                   value: f64,
                   time: f64,
                   series: &str,
                   compare: &str,
                   target: f64,
                   tolerance: f64,
                   margin: f64| {
        serde_json::json!({
            "text": text, "passed": passed, "value": value, "time": time, "series": series,
            "compare": compare, "target": target, "tolerance": tolerance, "margin": margin
        })
    };
    let rpm = std::f64::consts::PI / 30.0;
    // The verdicts carry no `unit`: the report then reads it from the
    // trace header, as it does for a run written before summary.json had
    // the field.
    let json = serde_json::json!({
        "schema_version": 1,
        "scenario": "fixture-two-gears",
        "drive": {
            "name": "head", "motor": "induction", "clutch": true, "gearbox": true,
            "start": "segmented"
        },
        "end_time": 20.0,
        "end_of_start": 17.0,
        "signals": [],
        "gears": [
            {
                "gear": 1, "start": 0.0, "end": 9.0, "designed_speed": 0.54,
                "achieved_speed": fv[90],
                "peak_acceleration": peak(0.18, 1.0), "peak_jerk": peak(0.18, 0.0),
                "peak_output_jerk": peak(3.6, 0.0),
                "peak_tensions": [
                    {"name": "head.tight_tension", "value": 110000.0, "time": 1.0},
                    {"name": "front.tension", "value": 105000.0, "time": 1.0},
                    {"name": "rear.tension", "value": 72400.0, "time": 1.5}
                ],
                "peak_accelerations": [
                    {"name": "front.acceleration", "value": 0.18, "time": 1.0},
                    {"name": "rear.acceleration", "value": 0.162, "time": 1.5}
                ],
                "peak_jerks": [
                    {"name": "front.jerk", "value": 0.18, "time": 0.0},
                    {"name": "rear.jerk", "value": 0.162, "time": 0.5}
                ],
                "least_slip_margin": peak(mv, time(mi)),
                "clutch_heat": 78000.0,
                "motor_peak_torque": peak(2900.0, 1.0),
                "lock_time": 4.0
            },
            {
                "gear": 2, "start": 10.0, "end": 17.0, "designed_speed": 0.9,
                "achieved_speed": fv[170],
                "peak_acceleration": peak(0.12, 11.0), "peak_jerk": peak(0.27, 10.2),
                "peak_output_jerk": peak(2.4, 10.0),
                "peak_tensions": [
                    {"name": "head.tight_tension", "value": 95000.0, "time": 11.0},
                    {"name": "front.tension", "value": 90000.0, "time": 11.0},
                    {"name": "rear.tension", "value": 61600.0, "time": 11.5}
                ],
                "peak_accelerations": [
                    {"name": "front.acceleration", "value": 0.12, "time": 11.0},
                    {"name": "rear.acceleration", "value": 0.108, "time": 11.5}
                ],
                "peak_jerks": [
                    {"name": "front.jerk", "value": 0.12, "time": 10.0},
                    {"name": "rear.jerk", "value": 0.27, "time": 10.2}
                ],
                "least_slip_margin": {"value": null, "time": 0.0},
                "clutch_heat": 80000.0,
                "motor_peak_torque": peak(2600.0, 11.0),
                "lock_time": null
            }
        ],
        "envelope": [
            {"element": 0, "from": "head", "to": "carry.unit[1]", "max": peak(110000.0, 1.0), "min": peak(64750.0, 9.0)},
            {"element": 1, "from": "carry.unit[1]", "to": "carry.unit[2]", "max": peak(105000.0, 1.0), "min": peak(47500.0, 9.0)},
            {"element": 2, "from": "carry.unit[2]", "to": "tail", "max": peak(72400.0, 1.5), "min": peak(31000.0, 9.5)},
            {"element": 3, "from": "tail", "to": "head", "max": peak(33100.0, 9.0), "min": peak(32640.0, 1.0)}
        ],
        "slip": {
            "euler_factor": EULER, "first_slip_time": null, "samples_slipping": 0,
            "least_margin": peak(mv, time(mi)),
            "required_friction": (110000.0f64 / 32640.0).ln() / std::f64::consts::PI
        },
        "take_up": null,
        "energy": {
            "motor_work": 1.0e6, "stored_change": 4.0e5, "clutch_heat": 1.58e5, "drive_losses": 2.0e4,
            "belt_damping": 3.0e4, "resistance_work": 3.9e5, "events": 2.0e3, "residual": 0.0,
            "relative_residual": 0.0
        },
        "stats": {
            "steps": 1234, "rhs_evals": 2345, "jac_evals": 56, "lin_setups": 120, "err_test_fails": 3,
            "nonlin_conv_fails": 0, "root_evals": 40, "reinits": 9, "clutch_events": 2, "states": 30,
            "band_upper": 3, "band_lower": 3, "wall_time_s": 0.5
        },
        "verdicts": [
            verdict("final(front.speed) == 0.9 m/s +- 2 %", (final_speed - 0.9).abs() <= 0.018,
                    final_speed, 20.0, "front.speed", "==", 0.9, 0.018, 0.018 - (final_speed - 0.9).abs()),
            verdict("max(belt.acceleration) <= 0.2 m/s^2", true, 0.18, 1.0, "front.acceleration",
                    "<=", 0.2, 0.0, 0.02),
            verdict("min(head.slip_margin) >= 1.2", mv >= 1.2, mv, time(mi), "head.slip_margin",
                    ">=", 1.2, 0.0, mv - 1.2),
            verdict("final(head.output_speed) == 162 rpm +- 1 %", (final_rpm - 162.0).abs() <= 1.62,
                    s.drive[8][N], 20.0, "head.output_speed", "==", 162.0 * rpm, 1.62 * rpm,
                    (1.62 - (final_rpm - 162.0).abs()) * rpm)
        ]
    });
    let mut text = serde_json::to_string_pretty(&json).unwrap();
    text.push('\n');
    text
}
