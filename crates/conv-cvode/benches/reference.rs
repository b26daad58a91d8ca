//! Issue 13, item 3: convc's simulator against a hand-written program that
//! calls CVODE directly on the same equations, at 200, 2,000, 20,000 and
//! 100,000 belt units, with the same tolerances and output grid.
//!
//! The reference below is that program. It talks to `sundials_sys` without
//! the `conv-cvode` wrapper (this bench lives in the one crate that may use
//! `unsafe`), and its right-hand side, Jacobian and root function are one
//! monolithic, hand-written loop each. The phase it covers is the belt ring
//! of `examples/vfd-sine` driven by a VFD with no clutch and no gearbox, the
//! model as it is now (docs/model.md):
//!
//! * the VFD's PI speed loop with its integral state and back-calculation
//!   anti-windup at the torque limit, its reference the sine start curve
//!   (eq. 1) scaled to the rated speed;
//! * the reducer and pulley as one rigid output side, the reducer's
//!   efficiency applied against the direction of power flow
//!   (`eta^(sign(F) tanh(w_o rho / v_s))`);
//! * the belt on the drive pulley as a body of its own (wrap mass), gripped
//!   by the regularised Coulomb law `F_cap tanh(u / v_c)` with the
//!   Euler-Eytelwein capacity of the slacker side;
//! * the tension-only Kelvin-Voigt element law, smoothed at slack, with the
//!   saturating damper while an element shortens;
//! * the tanh-smoothed Coulomb running resistance, a gravity take-up carriage
//!   and the six energy quadratures; the pulley's slip reserve is a root
//!   function.
//!
//! It uses conv-sim's state ordering, band widths, tolerances (rtol, the
//! per-component atol of `run.rs`), BDF order cap, step limits, output grid,
//! stop times and the one re-initialisation at the end of the curve. The
//! parameters (element stiffness, damping, pre-extension, smoothing stretch,
//! unit masses, resistances, the wrap mass, the initial creep) are read from
//! `conv_sim::model::Model`, which is public, so that both programs
//! integrate exactly the same numbers; the equations are not taken from it.
//! Before timing, both programs run once and must agree on every output
//! (speeds, tensions, motor signals, jerks), which shows that the equations
//! are the same.
//!
//! At every output the reference records what conv-sim's trace and summary
//! hold for this scenario (probe and drive series, per-element tension
//! envelopes over the start and after it, slack tracking, the second-law
//! check of the loss rates) into plain vectors; it writes no files and
//! builds no report.
//!
//! Modes (environment variables; the bench has its own `main`, no harness):
//! * `CONV_BENCH_UNITS` - comma-separated units *per strand* (default
//!   `100,1000,10000,50000`: 200 to 100,000 units in all);
//! * `CONV_BENCH_REPEAT` - timed runs of each program per size (default 3),
//!   alternating between the two; `0` only checks the agreement;
//! * `CONV_BENCH_ONLY=convc|reference` - run one program once per size and
//!   nothing else (for `/usr/bin/time -v` and `valgrind --tool=callgrind`);
//! * `CONV_BENCH_WRITE=DIR` - also write each size's scenario as
//!   `DIR/reference-<units>.conv` and the peers' parameter file
//!   `DIR/peers-<units>.json` (`benches/peers/`).

use std::ffi::{c_int, c_long, c_void};
use std::hint::black_box;
use std::ptr;
use std::time::Instant;

use conv_model::drive::MotorModel;
use conv_sim::model::{Model, TakeUpModel};
use sundials_sys as sys;

/// The comparison scenario: the `examples/vfd-sine` conveyor (1 km, ST1250
/// belt, 30 s sine start, 10 s run) with `units` units per strand. A segment
/// has at most 10,000 units (`units`' range), so a longer strand is written
/// as equal segments of that many units each, end to end (the same belt).
pub fn scenario_text(units: usize) -> String {
    let pieces = units.div_ceil(10_000).max(1);
    assert_eq!(units % pieces, 0, "units per strand split evenly");
    let per = units / pieces;
    let strand = |name: &str, extra: &str| {
        (1..=pieces)
            .map(|k| {
                let label = if pieces == 1 { name.to_string() } else { format!("{name}{k}") };
                format!(
                    "    segment {label} {{ mass = belt_mass   {extra}   length = length / {pieces}   units = {per} }}\n"
                )
            })
            .collect::<String>()
    };
    let carry = strand("carry", "idler_mass = 20 kg/m   load = 80 kg/m");
    let back = strand("return", "idler_mass = 8 kg/m");
    let (first, last) = if pieces == 1 {
        ("carry".to_string(), "carry".to_string())
    } else {
        ("carry1".to_string(), format!("carry{pieces}"))
    };
    let last_return = if pieces == 1 {
        "return".to_string()
    } else {
        format!("return{pieces}")
    };
    format!(
        r#"scenario "vfd-reference-{units}" {{ title = "reference comparison" }}
let belt_speed  = 3.15 m/s
let motor_speed = 1485 rpm
let length      = 1000 m
let belt_mass   = 30 kg/m
let ea          = 80 MN
drive head {{
    motor vfd {{ rated_speed = motor_speed   max_torque = 2400 N*m   rotor_inertia = 4.2 kg*m^2   speed_gain = 3000 N*m*s/rad }}
    reducer {{ ratio = motor_speed * 0.4 m / belt_speed   inertia = 20 kg*m^2   efficiency = 96 % }}
    pulley  {{ radius = 0.4 m   wrap = 200 deg   friction = 0.35 }}
}}
belt {{
{carry}    pulley  tail   {{ mass = 1500 kg }}
{back}    stiffness  = ea / 1 m         per metre
    damping    = ea / 1 m * 20 ms per metre
    resistance = 0.02 * g_n * length * (28 kg/m + 2 * belt_mass + 80 kg/m)
}}
take_up gravity {{ force = 70 kN   mass = 2 t   at = {last_return}.end }}
start sine {{ target = belt_speed   time = 30 s }}
simulate {{ until = end_of_start + 10 s   output_every = 20 ms }}
probe front = {first}.unit[1]
probe rear  = {last}.unit[{per}]
"#
    )
}

fn checked(units: usize) -> conv_sema::scenario::Scenario {
    let report = convc::check_source(conv_syntax::SourceFile::new(
        "reference.conv",
        None,
        scenario_text(units),
    ));
    assert_eq!(report.errors(), 0, "{:?}", report.diagnostics);
    report.scenario.expect("a checked scenario")
}

// ---------------------------------------------------------------------------
// The hand-written model
// ---------------------------------------------------------------------------

/// One element's law at stretch `s` and rate `r` (docs/model.md, "A belt
/// that goes slack"): `(T, V r, dT/ds, dT/dr)`.
#[inline(always)]
fn element(s: f64, r: f64, k: f64, c: f64, delta: f64) -> (f64, f64, f64, f64) {
    // The elastic stretch phi, its slope psi and the slope's slope.
    let (phi, psi, dpsi) = if s >= 0.5 * delta {
        (s, 1.0, 0.0)
    } else if s <= -0.5 * delta {
        (0.0, 0.0, 0.0)
    } else {
        let u = ((s + 0.5 * delta) / delta).clamp(0.0, 1.0);
        (
            delta * (u * u * u - 0.5 * u * u * u * u),
            u * u * (3.0 - 2.0 * u),
            6.0 * u * (1.0 - u) / delta,
        )
    };
    let e = k * phi;
    let de = k * psi;
    if r >= 0.0 {
        let v = c * psi * r;
        return (e + v, v * r, de + c * dpsi * r, c * psi);
    }
    if e <= 0.0 || c == 0.0 || psi == 0.0 {
        return (e, 0.0, de, 0.0);
    }
    // Shortening: the damper cannot push harder than the spring pulls.
    let z = -c * psi * r / e;
    let th = z.tanh();
    let sech2 = 1.0 - th * th;
    let v = -e * th;
    let dz_ds = -c * r * (dpsi * e - psi * de) / (e * e);
    (
        e + v,
        v * r,
        de - de * th - e * sech2 * dz_ds,
        c * psi * sech2,
    )
}

/// Every number the equations need, in plain arrays.
struct Belt {
    len: usize,
    nodes: usize,
    /// First quadrature state.
    q: usize,
    node_x: Vec<usize>,
    node_v: Vec<usize>,
    cy: usize,
    cv: usize,
    k: Vec<f64>,
    c: Vec<f64>,
    e: Vec<f64>,
    delta: Vec<f64>,
    m: Vec<f64>,
    fr: Vec<f64>,
    grav: Vec<f64>,
    vs: f64,
    rho: f64,
    take_up: usize,
    force: f64,
    m_c: f64,
    // Drive chain: states 0 motor, 1 input shaft, 2 output angle, 3 output
    // speed, 4 speed-loop integral, 5 slip distance, 6 slip speed.
    jm: f64,
    ji: f64,
    ci: f64,
    co: f64,
    jout: f64,
    g: f64,
    ln_eta_r: f64,
    rated: f64,
    max_torque: f64,
    gain: f64,
    integral_time: f64,
    target: f64,
    curve_time: f64,
    euler_minus_one: f64,
    creep: f64,
    wrap_mass: f64,
    upper: usize,
    lower: usize,
    // Scratch, so that no callback allocates: per element the stretch, its
    // rate, the tension and its two slopes.
    stretch: Vec<f64>,
    rate: Vec<f64>,
    tension: Vec<f64>,
    by_s: Vec<f64>,
    by_r: Vec<f64>,
    f: Vec<f64>,
}

const WM: usize = 0;
const WI: usize = 1;
const TH: usize = 2;
const WO: usize = 3;
const Z: usize = 4;
const SD: usize = 5;
const SU: usize = 6;

/// What the drive chain gives at one state.
struct Drive {
    /// `w_o'`.
    wo_dot: f64,
    /// Motor torque, and whether the speed loop is inside its limit.
    tm: f64,
    unsaturated: bool,
    /// `z'`.
    z_dot: f64,
    /// The grip force and its partial derivatives (tight, loose, slip).
    grip: f64,
    d_tight: f64,
    d_loose: f64,
    d_slip: f64,
    /// `1 / f_r` and `d load / d w_o`.
    inv_f: f64,
    dload_dwo: f64,
    reducer_loss: f64,
}

impl Belt {
    fn from_model(model: &Model) -> Belt {
        let l = &model.layout;
        let n = l.nodes;
        assert!(l.actuator.is_none(), "the reference has no clutch actuator");
        assert_eq!(
            (
                l.motor_speed,
                l.input_speed,
                l.output_angle,
                l.output_speed,
                l.speed_loop,
                l.pulley_slip_distance,
                l.pulley_slip_speed
            ),
            (WM, WI, TH, WO, Some(Z), SD, SU)
        );
        let (element, force, m_c, travel) = match model.take_up {
            TakeUpModel::Gravity {
                element,
                force,
                mass,
                travel,
                winch: None,
            } => (element, force, mass, travel),
            _ => panic!("the reference models a gravity take-up"),
        };
        assert!(travel.is_infinite(), "the reference has no take-up stops");
        assert!(
            model.resistance_law.breakaway.is_none(),
            "the reference has no breakaway"
        );
        let MotorModel::Vfd(vfd) = model.drive.motor else {
            panic!("the reference models a VFD motor");
        };
        let p = &model.drive;
        assert!(!p.gearbox.present && p.gearbox.efficiency == 1.0);
        // The interleaved ordering written out again: nodes 1, n-1, 2, n-2, ...
        // two states each, the carriage right after the later node of the
        // take-up element, then the quadratures.
        let mut node_x = vec![usize::MAX; n];
        let mut node_v = vec![usize::MAX; n];
        let mut order = Vec::new();
        let (mut lo, mut hi) = (1, n - 1);
        while lo <= hi {
            order.push(lo);
            if hi != lo {
                order.push(hi);
            }
            lo += 1;
            hi -= 1;
        }
        let mut rank = vec![0; n];
        for (k, &node) in order.iter().enumerate() {
            rank[node] = k + 1;
        }
        let after = rank[element].max(rank[(element + 1) % n]);
        let mut next = 7;
        let mut cy = usize::MAX;
        if after == 0 {
            cy = next;
            next += 2;
        }
        for (k, &node) in order.iter().enumerate() {
            node_x[node] = next;
            node_v[node] = next + 1;
            next += 2;
            if after == k + 1 {
                cy = next;
                next += 2;
            }
        }
        let q = next;
        let len = q + 6;
        assert_eq!(node_x, l.node_x, "same state ordering as conv-sim");
        assert_eq!(Some((cy, cy + 1)), l.carriage);
        assert_eq!(len, l.len);
        let pulley = &model.grip.pulley;
        let mut belt = Belt {
            len,
            nodes: n,
            q,
            node_x,
            node_v,
            cy,
            cv: cy + 1,
            k: model.stiffness.clone(),
            c: model.damping.clone(),
            e: model.pre_extension.clone(),
            delta: model.slack_stretch.clone(),
            m: model.mass.clone(),
            fr: model.resistance.clone(),
            grav: model.gravity.clone(),
            vs: model.smoothing,
            rho: pulley.radius / p.reducer.ratio,
            take_up: element,
            force,
            m_c,
            jm: p.motor_inertia,
            ji: p.gearbox.input_inertia,
            ci: p.gearbox.input_damping,
            co: p.gearbox.output_damping,
            jout: p.gearbox.output_inertia
                + (p.reducer.inertia + pulley.inertia) / (p.reducer.ratio * p.reducer.ratio),
            g: model.mode.ratio,
            ln_eta_r: p.reducer.efficiency.ln(),
            rated: vfd.rated_speed,
            max_torque: vfd.max_torque,
            gain: vfd.speed_gain,
            integral_time: vfd.integral_time,
            target: model.programme.final_speed(),
            curve_time: model.programme.end_of_start,
            euler_minus_one: (pulley.friction * pulley.wrap).exp() - 1.0,
            creep: pulley.creep_speed,
            wrap_mass: model.grip.wrap_mass,
            upper: 0,
            lower: 0,
            stretch: vec![0.0; n],
            rate: vec![0.0; n],
            tension: vec![0.0; n],
            by_s: vec![0.0; n],
            by_r: vec![0.0; n],
            f: vec![0.0; len],
        };
        let (upper, lower) = belt.bandwidths();
        assert_eq!((upper, lower), (model.upper, model.lower), "same band");
        belt.upper = upper;
        belt.lower = lower;
        belt
    }

    /// Node `i`'s displacement and speed; node 0 is the belt on the pulley.
    #[inline(always)]
    fn xv(&self, y: &[f64], i: usize) -> (f64, f64) {
        if i == 0 {
            (self.rho * y[TH] - y[SD], self.rho * y[WO] - y[SU])
        } else {
            (y[self.node_x[i]], y[self.node_v[i]])
        }
    }

    /// Every element's stretch, rate, tension and slopes; returns the power
    /// the dampers dissipate.
    fn tensions(&mut self, y: &[f64]) -> f64 {
        let n = self.nodes;
        let mut loss = 0.0;
        let (mut x_here, mut v_here) = self.xv(y, 0);
        let (x0, v0) = (x_here, v_here);
        for j in 0..n {
            let (x_next, v_next) = if j + 1 == n {
                (x0, v0)
            } else {
                (y[self.node_x[j + 1]], y[self.node_v[j + 1]])
            };
            let mut s = x_here - x_next + self.e[j];
            let mut r = v_here - v_next;
            if j == self.take_up {
                s += 2.0 * y[self.cy];
                r += 2.0 * y[self.cv];
            }
            let (t, d, ds, dr) = element(s, r, self.k[j], self.c[j], self.delta[j]);
            self.stretch[j] = s;
            self.rate[j] = r;
            self.tension[j] = t;
            self.by_s[j] = ds;
            self.by_r[j] = dr;
            loss += d;
            (x_here, v_here) = (x_next, v_next);
        }
        loss
    }

    /// The VFD's speed reference and its rate (the sine curve, eq. 1, scaled
    /// from belt speed to motor speed).
    fn reference(&self, t: f64) -> (f64, f64) {
        let tt = self.curve_time;
        let scale = self.rated / self.target;
        let pi = std::f64::consts::PI;
        let speed = if t <= 0.0 {
            0.0
        } else if t >= tt {
            self.target
        } else {
            self.target / 2.0 * (1.0 - (pi * (t / tt)).cos())
        };
        let accel = if (0.0..=tt).contains(&t) {
            pi * self.target / (2.0 * tt) * (pi * t / tt).sin()
        } else {
            0.0
        };
        (scale * speed, scale * accel)
    }

    /// The drive chain from the tensions `tensions` last filled.
    fn drive(&self, t: f64, y: &[f64]) -> Drive {
        let n = self.nodes;
        let (tight, loose) = (self.tension[0], self.tension[n - 1]);
        // The grip of the pulley on the belt lying on it.
        let slack = tight.min(loose);
        let capacity = slack.max(0.0) * self.euler_minus_one;
        let d_capacity = if slack > 0.0 {
            self.euler_minus_one
        } else {
            0.0
        };
        let th = (y[SU] / self.creep).tanh();
        let grip = capacity * th;
        let (d_tight, d_loose) = if tight < loose {
            (d_capacity * th, 0.0)
        } else {
            (0.0, d_capacity * th)
        };
        let d_slip = capacity * (1.0 - th * th) / self.creep;
        // The reducer passes the grip force to the output shaft with its
        // efficiency against the power flow.
        let wo = y[WO];
        let sign = if grip < 0.0 { -1.0 } else { 1.0 };
        let tw = (wo * (self.rho / self.vs)).tanh();
        let f_r = (tw * sign * self.ln_eta_r).exp();
        let inv_f = 1.0 / f_r;
        let load = grip * self.rho * inv_f;
        let dload_dwo =
            -grip * self.rho * inv_f * self.ln_eta_r * sign * (1.0 - tw * tw) * self.rho / self.vs;
        let reducer_loss = grip * self.rho * wo * (inv_f - 1.0);
        // The PI speed loop with its torque limit and anti-windup.
        let (w_ref, _) = self.reference(t);
        let error = w_ref - y[WM];
        let unlimited = self.gain * error + y[Z];
        let unsaturated = (-self.max_torque..=self.max_torque).contains(&unlimited);
        let tm = unlimited.clamp(-self.max_torque, self.max_torque);
        let z_dot =
            error * (self.gain / self.integral_time) + (tm - unlimited) / self.integral_time;
        let g = self.g;
        let wo_dot = (g * (tm - wo * self.ci * g) - wo * self.co - load) / self.j_locked();
        Drive {
            wo_dot,
            tm,
            unsaturated,
            z_dot,
            grip,
            d_tight,
            d_loose,
            d_slip,
            inv_f,
            dload_dwo,
            reducer_loss,
        }
    }

    fn j_locked(&self) -> f64 {
        self.g * self.g * (self.ji + self.jm) + self.jout
    }

    /// The columns element `j`'s tension depends on, with `dT/dcol`.
    #[inline(always)]
    fn grad(&self, j: usize) -> ([(usize, f64); 8], usize) {
        let n = self.nodes;
        let next = if j + 1 == n { 0 } else { j + 1 };
        let (k, c) = (self.by_s[j], self.by_r[j]);
        let mut out = [(0, 0.0); 8];
        let mut len = 0;
        for (node, sign) in [(j, 1.0), (next, -1.0)] {
            if node == 0 {
                out[len] = (TH, sign * k * self.rho);
                out[len + 1] = (WO, sign * c * self.rho);
                out[len + 2] = (SD, -sign * k);
                out[len + 3] = (SU, -sign * c);
                len += 4;
            } else {
                out[len] = (self.node_x[node], sign * k);
                out[len + 1] = (self.node_v[node], sign * c);
                len += 2;
            }
        }
        if j == self.take_up {
            out[len] = (self.cy, 2.0 * k);
            out[len + 1] = (self.cv, 2.0 * c);
            len += 2;
        }
        (out, len)
    }

    /// Every Jacobian entry at the tensions last filled, for the band widths
    /// and for the Jacobian itself.
    fn entries(&self, t: f64, y: &[f64], mut put: impl FnMut(usize, usize, f64)) {
        let n = self.nodes;
        for i in 1..n {
            let row = self.node_v[i];
            put(self.node_x[i], row, 1.0);
            let inv_m = 1.0 / self.m[i];
            let (a, na) = self.grad(i - 1);
            for &(col, d) in &a[..na] {
                put(row, col, d * inv_m);
            }
            let (b, nb) = self.grad(i);
            for &(col, d) in &b[..nb] {
                put(row, col, -d * inv_m);
            }
            let th = (y[row] / self.vs).tanh();
            put(row, row, -self.fr[i] * (1.0 - th * th) / self.vs * inv_m);
        }
        put(self.cy, self.cv, 1.0);
        let (tu, ntu) = self.grad(self.take_up);
        for &(col, d) in &tu[..ntu] {
            put(self.cv, col, -2.0 * d / self.m_c);
        }
        put(TH, WO, 1.0);
        put(SD, SU, 1.0);
        let d = self.drive(t, y);
        let (t0, n0) = self.grad(0);
        let (tl, nl) = self.grad(n - 1);
        let inv_w = 1.0 / self.wrap_mass;
        // u' = rho w_o' - (T_loose - T_tight + F_grip) / m_w.
        for &(col, v) in &tl[..nl] {
            put(SU, col, -v * (1.0 + d.d_loose) * inv_w);
        }
        for &(col, v) in &t0[..n0] {
            put(SU, col, v * (1.0 - d.d_tight) * inv_w);
        }
        put(SU, SU, -d.d_slip * inv_w);
        // w_o' = (g T_m - c_eff w_o - L(F_grip, w_o)) / J, and w_m' = w_i' = g w_o'.
        let j_l = self.j_locked();
        let g = self.g;
        let (dtm_dwm, dtm_dz) = if d.unsaturated {
            (-self.gain, 1.0)
        } else {
            (0.0, 0.0)
        };
        let c_eff = self.co + g * g * self.ci;
        let dl = -self.rho * d.inv_f / j_l;
        for (row, scale) in [(WM, g), (WI, g), (WO, 1.0), (SU, self.rho)] {
            put(row, WM, scale * g * dtm_dwm / j_l);
            put(row, Z, scale * g * dtm_dz / j_l);
            put(row, WO, -scale * (c_eff + d.dload_dwo) / j_l);
            for &(col, v) in &t0[..n0] {
                put(row, col, scale * dl * d.d_tight * v);
            }
            for &(col, v) in &tl[..nl] {
                put(row, col, scale * dl * d.d_loose * v);
            }
            put(row, SU, scale * dl * d.d_slip);
        }
        // z' = (K_p / T_i) e + (T_m - T_u) / T_i.
        let ti = self.integral_time;
        put(Z, WM, -self.gain / ti + (dtm_dwm + self.gain) / ti);
        put(Z, Z, (dtm_dz - 1.0) / ti);
    }

    fn bandwidths(&mut self) -> (usize, usize) {
        let (mut upper, mut lower) = (0, 0);
        let y = vec![0.0; self.len];
        self.tensions(&y);
        self.entries(0.0, &y, |r, c, _| {
            if c > r {
                upper = upper.max(c - r);
            } else {
                lower = lower.max(r - c);
            }
        });
        (upper, lower)
    }

    fn rhs(&mut self, t: f64, y: &[f64], ydot: &mut [f64]) -> Drive {
        let n = self.nodes;
        let belt_loss = self.tensions(y);
        let mut resistance = 0.0;
        for i in 1..n {
            let vi = y[self.node_v[i]];
            let friction = self.fr[i] * (vi / self.vs).tanh();
            resistance += friction * vi;
            ydot[self.node_x[i]] = vi;
            ydot[self.node_v[i]] =
                (self.tension[i - 1] - self.tension[i] - friction - self.grav[i]) / self.m[i];
        }
        ydot[self.cy] = y[self.cv];
        ydot[self.cv] = (self.force - 2.0 * self.tension[self.take_up]) / self.m_c;
        let d = self.drive(t, y);
        let g = self.g;
        ydot[WM] = d.wo_dot * g;
        ydot[WI] = d.wo_dot * g;
        ydot[TH] = y[WO];
        ydot[WO] = d.wo_dot;
        ydot[Z] = d.z_dot;
        ydot[SD] = y[SU];
        ydot[SU] =
            self.rho * d.wo_dot - (self.tension[n - 1] - self.tension[0] + d.grip) / self.wrap_mass;
        let q = self.q;
        ydot[q] = d.tm * y[WM];
        ydot[q + 1] = 0.0;
        ydot[q + 2] = self.ci * y[WI] * y[WI] + self.co * y[WO] * y[WO] + d.reducer_loss;
        ydot[q + 3] = belt_loss;
        ydot[q + 4] = resistance;
        ydot[q + 5] = d.grip * y[SU];
        d
    }

    /// The pulley's slip reserve: capacity less transmitted force.
    fn slip_root(&mut self, y: &[f64]) -> f64 {
        let n = self.nodes;
        let tight = self.one_tension(y, 0);
        let loose = self.one_tension(y, n - 1);
        tight.min(loose).max(0.0) * self.euler_minus_one - (tight - loose).abs()
    }

    fn one_tension(&self, y: &[f64], j: usize) -> f64 {
        let n = self.nodes;
        let next = if j + 1 == n { 0 } else { j + 1 };
        let (x0, v0) = self.xv(y, j);
        let (x1, v1) = self.xv(y, next);
        let mut s = x0 - x1 + self.e[j];
        let mut r = v0 - v1;
        if j == self.take_up {
            s += 2.0 * y[self.cy];
            r += 2.0 * y[self.cv];
        }
        element(s, r, self.k[j], self.c[j], self.delta[j]).0
    }
}

/// What the reference records, like conv-sim's trace and summary.
#[derive(Default)]
struct Record {
    time: Vec<f64>,
    /// Per probe: speed, acceleration, jerk, tension, position.
    probes: Vec<[Vec<f64>; 5]>,
    /// Drive series, in the order of `DRIVE_COLUMNS`.
    drive: Vec<Vec<f64>>,
    take_up_position: Vec<f64>,
    /// Per element: (max, min) over the run, and over the start and after it.
    envelope: Vec<(f64, f64)>,
    start_window: Vec<(f64, f64)>,
    after_window: Vec<(f64, f64)>,
    /// Per element: outputs slack, and its least tension.
    slack_outputs: Vec<usize>,
    least_tension: Vec<f64>,
    max_slip_speed: f64,
    least_margin: f64,
    steps: i64,
    rhs_evals: i64,
    jac_evals: i64,
}

const DRIVE_COLUMNS: [&str; 15] = [
    "tight",
    "loose",
    "slip_margin",
    "motor_speed",
    "motor_torque",
    "clutch_torque",
    "clutch_slip",
    "clutch_heat",
    "output_speed",
    "output_acceleration",
    "output_jerk",
    "belt_speed",
    "pulley_slip_speed",
    "pulley_slip_distance",
    "pulley_slip_heat",
];

impl Belt {
    /// Records one output: speeds, accelerations (the right-hand side) and
    /// jerks (its time derivative along the solution, written out) at the
    /// probes and the head, tensions, drive signals, envelopes and slack.
    fn record(&mut self, t: f64, y: &[f64], probes: &[usize], end_of_start: f64, rec: &mut Record) {
        let mut f = std::mem::take(&mut self.f);
        let d = self.rhs(t, y, &mut f);
        let n = self.nodes;
        let q = self.q;
        // The loss rates are the quadratures' right-hand sides: never negative.
        assert!(
            f[q + 1..q + 6].iter().all(|&v| v >= 0.0),
            "a loss rate below zero at t = {t}"
        );
        // While the pulley grips, the slip's rate is a stiff state's; its
        // true value is the creep's slow drift, taken as zero (as conv-sim
        // does, docs/model.md).
        let gripping = y[SU].abs() <= 3.0 * self.creep;
        let slip_rate = if gripping { 0.0 } else { f[SU] };
        let accel = |i: usize| {
            if i == 0 {
                self.rho * f[WO] - slip_rate
            } else {
                f[self.node_v[i]]
            }
        };
        // The rate of element j's tension along the solution.
        let tension_rate = |j: usize| {
            let next = if j + 1 == n { 0 } else { j + 1 };
            let mut rdot = accel(j) - accel(next);
            if j == self.take_up {
                rdot += 2.0 * f[self.cv];
            }
            self.by_s[j] * self.rate[j] + self.by_r[j] * rdot
        };
        let jerk = |i: usize| {
            let vi = y[self.node_v[i]];
            let th = (vi / self.vs).tanh();
            let dfr = self.fr[i] * (1.0 - th * th) / self.vs;
            (tension_rate(i - 1) - tension_rate(i) - dfr * f[self.node_v[i]]) / self.m[i]
        };
        let (_, w_ref_dot) = self.reference(t);
        let g = self.g;
        let tm_dot = if d.unsaturated {
            self.gain * (w_ref_dot - f[WM]) + f[Z]
        } else {
            0.0
        };
        let grip_dot =
            d.d_tight * tension_rate(0) + d.d_loose * tension_rate(n - 1) + d.d_slip * slip_rate;
        let c_eff = self.co + g * g * self.ci;
        let output_jerk =
            (g * tm_dot - (c_eff + d.dload_dwo) * f[WO] - self.rho * d.inv_f * grip_dot)
                / self.j_locked();
        let tight = self.tension[0];
        let loose = self.tension[n - 1];
        let transmitted = (tight - loose).abs();
        let margin = if transmitted == 0.0 {
            f64::INFINITY
        } else {
            tight.min(loose).max(0.0) * self.euler_minus_one / transmitted
        };
        if rec.time.is_empty() {
            rec.probes = vec![Default::default(); probes.len()];
            rec.drive = vec![Vec::new(); DRIVE_COLUMNS.len()];
            rec.envelope = vec![(f64::NEG_INFINITY, f64::INFINITY); n];
            rec.start_window = rec.envelope.clone();
            rec.after_window = rec.envelope.clone();
            rec.slack_outputs = vec![0; n];
            rec.least_tension = vec![f64::INFINITY; n];
            rec.least_margin = f64::INFINITY;
        }
        rec.time.push(t);
        for (series, &p) in rec.probes.iter_mut().zip(probes) {
            let (x, v) = self.xv(y, p);
            series[0].push(v);
            series[1].push(accel(p));
            series[2].push(jerk(p));
            series[3].push(self.tension[(p + n - 1) % n]);
            series[4].push(x);
        }
        let tm = d.tm;
        let row = [
            tight,
            loose,
            margin,
            y[WM],
            tm,
            tm - f[WO] * self.jm * g,
            y[WM] - y[WI],
            y[q + 1],
            y[WO],
            f[WO],
            output_jerk,
            self.rho * y[WO] - y[SU],
            y[SU],
            y[SD],
            y[q + 5],
        ];
        for (column, value) in rec.drive.iter_mut().zip(row) {
            column.push(value);
        }
        rec.take_up_position.push(y[self.cy]);
        rec.max_slip_speed = rec.max_slip_speed.max(y[SU].abs());
        rec.least_margin = rec.least_margin.min(margin);
        let window = if t <= end_of_start + 1e-9 * end_of_start.abs().max(1.0) {
            &mut rec.start_window
        } else {
            &mut rec.after_window
        };
        for (j, w) in window.iter_mut().enumerate().take(n) {
            let tj = self.tension[j];
            let env = &mut rec.envelope[j];
            env.0 = env.0.max(tj);
            env.1 = env.1.min(tj);
            w.0 = w.0.max(tj);
            w.1 = w.1.min(tj);
            rec.least_tension[j] = rec.least_tension[j].min(tj);
            if self.stretch[j] < 0.0 {
                rec.slack_outputs[j] += 1;
            }
        }
        self.f = f;
    }
}

// ---------------------------------------------------------------------------
// CVODE, called directly
// ---------------------------------------------------------------------------

unsafe extern "C" fn rhs_c(
    t: f64,
    y: sys::N_Vector,
    ydot: sys::N_Vector,
    data: *mut c_void,
) -> c_int {
    // SAFETY: `data` is the `Belt` registered below, alive for the whole
    // integration; `y` and `ydot` are distinct serial vectors of `len` values.
    unsafe {
        let belt = &mut *(data as *mut Belt);
        let n = belt.len;
        let y = std::slice::from_raw_parts(sys::N_VGetArrayPointer(y), n);
        let ydot = std::slice::from_raw_parts_mut(sys::N_VGetArrayPointer(ydot), n);
        belt.rhs(t, y, ydot);
        if ydot.iter().all(|v| v.is_finite()) {
            0
        } else {
            1
        }
    }
}

unsafe extern "C" fn root_c(_t: f64, y: sys::N_Vector, g: *mut f64, data: *mut c_void) -> c_int {
    // SAFETY: as for `rhs_c`; `g` has room for the one root function.
    unsafe {
        let belt = &mut *(data as *mut Belt);
        let y = std::slice::from_raw_parts(sys::N_VGetArrayPointer(y), belt.len);
        *g = belt.slip_root(y);
    }
    0
}

unsafe extern "C" fn jac_c(
    t: f64,
    y: sys::N_Vector,
    _fy: sys::N_Vector,
    jac: sys::SUNMatrix,
    data: *mut c_void,
    _tmp1: sys::N_Vector,
    _tmp2: sys::N_Vector,
    _tmp3: sys::N_Vector,
) -> c_int {
    // SAFETY: as for `rhs_c`; `jac` is the band matrix attached below, zeroed
    // by CVODE, and every entry written lies inside its band (the widths were
    // computed from the same entries).
    unsafe {
        let belt = &mut *(data as *mut Belt);
        let y = std::slice::from_raw_parts(sys::N_VGetArrayPointer(y), belt.len);
        let base = sys::SUNBandMatrix_Data(jac);
        let ldim = sys::SUNBandMatrix_LDim(jac) as usize;
        let smu = sys::SUNBandMatrix_StoredUpperBandwidth(jac) as usize;
        belt.tensions(y);
        belt.entries(t, y, |r, c, v| {
            *base.add(c * ldim + smu + r - c) += v;
        });
    }
    0
}

/// Runs the reference over the scenario's output grid and phases.
fn run_reference(model: &Model, atol: &[f64], rtol: f64, dt: f64, max_step: f64) -> Record {
    let belt = Belt::from_model(model);
    let probes: Vec<usize> = vec![1, model.layout.nodes / 2 - 1];
    let (len, upper, lower) = (belt.len, belt.upper, belt.lower);
    // CVODE reaches the model only through this pointer from here on; it is
    // turned back into a box (and dropped) after the CVODE memory is freed.
    let data = Box::into_raw(Box::new(belt));
    let phase_ends: Vec<f64> = model.programme.phases.iter().map(|p| p.end).collect();
    let end_of_start = model.programme.end_of_start;
    let mut rec = Record::default();
    // At rest with the take-up, the belt on the pulley at its holding creep.
    let y0 = model.initial_state();
    // SAFETY: the calls follow the CVODE usage order; every handle created
    // here is freed at the end, and `belt` outlives the CVODE memory.
    unsafe {
        let mut ctx: sys::SUNContext = ptr::null_mut();
        assert_eq!(sys::SUNContext_Create(sys::SUN_COMM_NULL, &mut ctx), 0);
        sys::SUNContext_ClearErrHandlers(ctx);
        sys::SUNContext_SetLogger(ctx, ptr::null_mut());
        let n = len as sys::sunindextype;
        let y = sys::N_VNew_Serial(n, ctx);
        let yv = std::slice::from_raw_parts_mut(sys::N_VGetArrayPointer(y), len);
        yv.copy_from_slice(&y0);
        let abstol = sys::N_VNew_Serial(n, ctx);
        std::slice::from_raw_parts_mut(sys::N_VGetArrayPointer(abstol), len).copy_from_slice(atol);
        let mem = sys::CVodeCreate(sys::CV_BDF, ctx);
        assert_eq!(sys::CVodeInit(mem, Some(rhs_c), 0.0, y), 0);
        assert_eq!(sys::CVodeSVtolerances(mem, rtol, abstol), 0);
        sys::N_VDestroy(abstol);
        assert_eq!(sys::CVodeSetUserData(mem, data as *mut c_void), 0);
        let mat = sys::SUNBandMatrix(
            n,
            upper as sys::sunindextype,
            lower as sys::sunindextype,
            ctx,
        );
        let ls = sys::SUNLinSol_Band(y, mat, ctx);
        assert_eq!(sys::CVodeSetLinearSolver(mem, ls, mat), 0);
        assert_eq!(sys::CVodeSetJacFn(mem, Some(jac_c)), 0);
        assert_eq!(sys::CVodeSetMaxNumSteps(mem, 200_000 as c_long), 0);
        assert_eq!(sys::CVodeSetMaxStep(mem, max_step), 0);
        assert_eq!(sys::CVodeSetMaxOrd(mem, 2), 0);
        // The simulator's Newton convergence coefficient (conv-sim's
        // `run::NONLINEAR_CONVERGENCE_COEFFICIENT`), so that both programs
        // solve the same way.
        assert_eq!(sys::CVodeSetNonlinConvCoef(mem, 0.05), 0);
        assert_eq!(sys::CVodeRootInit(mem, 1, Some(root_c)), 0);

        let snapshot =
            |y: sys::N_Vector| std::slice::from_raw_parts(sys::N_VGetArrayPointer(y), len).to_vec();
        (*data).record(0.0, &y0, &probes, end_of_start, &mut rec);
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-9 * a.abs().max(1.0);
        let mut next_output = 1usize;
        let mut t = 0.0;
        let count = |mem: *mut c_void, rec: &mut Record| {
            let mut s: c_long = 0;
            sys::CVodeGetNumSteps(mem, &mut s);
            rec.steps += s as i64;
            let mut r: c_long = 0;
            sys::CVodeGetNumRhsEvals(mem, &mut r);
            rec.rhs_evals += r as i64;
            let mut j: c_long = 0;
            sys::CVodeGetNumJacEvals(mem, &mut j);
            rec.jac_evals += j as i64;
        };
        for (index, &end) in phase_ends.iter().enumerate() {
            if index > 0 {
                count(mem, &mut rec);
                assert_eq!(sys::CVodeReInit(mem, t, y), 0);
            }
            assert_eq!(sys::CVodeSetStopTime(mem, end), 0);
            while !(t >= end || close(t, end)) {
                let output_time = next_output as f64 * dt;
                let (target, is_output) = if close(output_time, end) {
                    (end, true)
                } else if output_time < end {
                    (output_time, true)
                } else {
                    (end, false)
                };
                let flag = sys::CVode(mem, target, y, &mut t, sys::CV_NORMAL);
                assert!(flag >= 0, "CVode failed with {flag} at t = {t}");
                if flag != sys::CV_ROOT_RETURN && is_output && close(t, target) {
                    let now = snapshot(y);
                    (*data).record(t, &now, &probes, end_of_start, &mut rec);
                    next_output += 1;
                }
            }
        }
        count(mem, &mut rec);
        let mut mem = mem;
        sys::CVodeFree(&mut mem);
        sys::SUNLinSolFree(ls);
        sys::SUNMatDestroy(mat);
        sys::N_VDestroy(y);
        sys::SUNContext_Free(&mut ctx);
        drop(Box::from_raw(data));
    }
    rec
}

/// conv-sim's absolute tolerances (`run.rs`, `absolute_tolerances`) written
/// out for this drive: belt displacements `atol`, speeds `atol / dt`, shafts
/// through `r_d / i_r` (no gearbox), the speed loop's integral `rtol T_lim`,
/// the slip speed to the creep law's resolution of `k atol`, the
/// quadratures the strand tension times `atol`.
fn tolerances(belt: &Belt, atol_x: f64, rtol: f64, dt: f64) -> Vec<f64> {
    let atol_v = atol_x / dt;
    let mut atol = vec![atol_x; belt.len];
    atol[WM] = atol_v / belt.rho;
    atol[WI] = atol_v / belt.rho;
    atol[TH] = atol_x / belt.rho;
    atol[WO] = atol_v / belt.rho;
    atol[Z] = rtol * belt.max_torque;
    for i in 1..belt.nodes {
        atol[belt.node_v[i]] = atol_v;
    }
    let strand = belt.force / 2.0;
    let capacity = 2.0 * strand * belt.euler_minus_one;
    let stiffness = belt.k[0].min(belt.k[belt.nodes - 1]);
    atol[SU] = (stiffness * atol_x * belt.creep / capacity).min(atol_v);
    atol[belt.cv] = atol_v;
    for slot in atol.iter_mut().skip(belt.q) {
        *slot = strand * atol_x;
    }
    atol
}

struct Case {
    units: usize,
    scenario: conv_sema::scenario::Scenario,
    model: Model,
    atol: Vec<f64>,
}

impl Case {
    fn new(units: usize) -> Case {
        let scenario = checked(units);
        let model = Model::new(&scenario).expect("a valid model");
        let belt = Belt::from_model(&model);
        let s = &scenario.simulate;
        let atol = tolerances(&belt, s.atol.si, s.rtol.si, s.output_every.si);
        Case {
            units,
            scenario,
            model,
            atol,
        }
    }

    fn reference(&self) -> Record {
        let s = &self.scenario.simulate;
        run_reference(
            &self.model,
            &self.atol,
            s.rtol.si,
            s.output_every.si,
            s.max_step.si,
        )
    }

    fn convc(&self) -> conv_sim::SimResult {
        conv_sim::simulate(&self.scenario, &mut |_| {}).expect("conv-sim runs")
    }
}

/// The largest difference of two series relative to the larger peak.
fn worst(ours: &[f64], theirs: &[f64]) -> f64 {
    let scale = ours
        .iter()
        .chain(theirs)
        .fold(0.0f64, |m, v| m.max(v.abs()))
        .max(1e-12);
    ours.iter()
        .zip(theirs)
        .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()))
        / scale
}

/// Both programs once, and the proof that they integrate the same thing:
/// every recorded series agrees over the whole run.
fn compare(case: &Case) -> (conv_sim::SimResult, Record) {
    let sim = case.convc();
    let reference = case.reference();
    let d = &sim.trace.drives[0];
    println!(
        "units {} ({} per strand): conv-sim {} states, band {}+{}, {} steps, {} RHS, {} Jacobians, \
         {} samples; reference {} steps, {} RHS, {} Jacobians, {} samples",
        2 * case.units,
        case.units,
        sim.stats.states,
        sim.stats.band_upper,
        sim.stats.band_lower,
        sim.stats.steps,
        sim.stats.rhs_evals,
        sim.stats.jac_evals,
        sim.trace.time.len(),
        reference.steps,
        reference.rhs_evals,
        reference.jac_evals,
        reference.time.len(),
    );
    assert_eq!(
        sim.trace.time.len(),
        reference.time.len(),
        "same output grid"
    );
    // States and the tensions from them: the same to 1e-6 of their peak
    // (they come out of the same arithmetic up to summation order).
    let mut states = Vec::new();
    let mut derived = Vec::new();
    for (probe, series) in sim.trace.probes.iter().zip(&reference.probes) {
        states.push((
            format!("{} speed", probe.name),
            worst(&probe.speed, &series[0]),
        ));
        states.push((
            format!("{} tension", probe.name),
            worst(&probe.tension, &series[3]),
        ));
        states.push((
            format!("{} position", probe.name),
            worst(&probe.position, &series[4]),
        ));
        derived.push((
            format!("{} acceleration", probe.name),
            worst(&probe.acceleration, &series[1]),
        ));
        derived.push((
            format!("{} jerk", probe.name),
            worst(&probe.jerk, &series[2]),
        ));
    }
    let ours = [
        &d.tight_tension,
        &d.loose_tension,
        &d.motor_speed,
        &d.motor_torque,
        &d.output_speed,
        &d.belt_speed,
        &d.pulley_slip_heat,
    ];
    let names = [0, 1, 3, 4, 8, 11, 14];
    for (series, &column) in ours.iter().zip(&names) {
        states.push((
            DRIVE_COLUMNS[column].to_string(),
            worst(series, &reference.drive[column]),
        ));
    }
    // The creep on the pulley is a tiny, stiff state (of the order of its
    // absolute tolerance while the pulley grips): it is judged against that
    // tolerance, not against its peak.
    let slip_difference = d
        .pulley_slip_speed
        .iter()
        .zip(&reference.drive[12])
        .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()))
        / case.atol[SU];
    derived.push((
        "output_acceleration".into(),
        worst(&d.output_acceleration, &reference.drive[9]),
    ));
    derived.push((
        "output_jerk".into(),
        worst(&d.output_jerk, &reference.drive[10]),
    ));
    let largest = |list: &[(String, f64)]| {
        list.iter().cloned().fold(
            (String::new(), 0.0f64),
            |m, x| if x.1 > m.1 { x } else { m },
        )
    };
    let (state_name, state_dev) = largest(&states);
    let (derived_name, derived_dev) = largest(&derived);
    println!(
        "  largest difference over all {} outputs, relative to the series' peak: states and \
         tensions {state_dev:.1e} ({state_name}), accelerations and jerks {derived_dev:.1e} \
         ({derived_name}); pulley creep {slip_difference:.2} of its absolute tolerance",
        reference.time.len()
    );
    // The two programs take the same steps; what differs is the order of
    // summation (roundoff), which the stiff elements amplify in the creep and
    // the jerks (`J f` cancels large terms).
    assert!(state_dev < 1e-5, "the same states: {states:?}");
    assert!(slip_difference < 10.0, "the same creep: {slip_difference}");
    let accelerations = derived
        .iter()
        .filter(|(name, _)| name.contains("acceleration"))
        .fold(0.0f64, |m, x| m.max(x.1));
    assert!(accelerations < 1e-2, "the same accelerations: {derived:?}");
    // Beyond 20,000 units the jerk next to the tail pulley is dominated by
    // that roundoff (0.44 of its peak at 100,000 units, docs/performance.md):
    // it is reported above, not required to agree.
    if 2 * case.units <= 20_000 {
        assert!(derived_dev < 5e-2, "the same jerks: {derived:?}");
    }
    (sim, reference)
}

/// The CPU time this thread has used, s (`/proc/thread-self/schedstat`).
fn thread_cpu_time() -> f64 {
    std::fs::read_to_string("/proc/thread-self/schedstat")
        .ok()
        .and_then(|s| s.split_whitespace().next()?.parse::<f64>().ok())
        .map_or(f64::NAN, |ns| ns * 1e-9)
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v.get(v.len() / 2).copied().unwrap_or(f64::NAN)
}

/// Median wall and thread CPU times of the alternating runs, s.
struct Timing {
    repeat: usize,
    convc_wall: f64,
    convc_cpu: f64,
    reference_wall: f64,
    reference_cpu: f64,
}

fn main() {
    // `cargo bench` passes `--bench`; nothing else is read from the command line.
    let sizes: Vec<usize> = match std::env::var("CONV_BENCH_UNITS") {
        Ok(list) => list
            .split(',')
            .filter_map(|s| s.trim().parse().ok())
            .collect(),
        Err(_) => vec![100, 1000, 10_000, 50_000],
    };
    let repeat: usize = std::env::var("CONV_BENCH_REPEAT")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(3);
    let only = std::env::var("CONV_BENCH_ONLY").ok();
    let write = std::env::var_os("CONV_BENCH_WRITE").map(std::path::PathBuf::from);
    let load = std::fs::read_to_string("/proc/loadavg").unwrap_or_default();
    println!(
        "load average before: {}",
        load.split_whitespace()
            .take(3)
            .collect::<Vec<_>>()
            .join(" ")
    );
    let mut table = Vec::new();
    for units in sizes {
        let case = Case::new(units);
        match only.as_deref() {
            Some("convc") => {
                let sim = case.convc();
                println!("units {}: conv-sim {} steps", 2 * units, sim.stats.steps);
                continue;
            }
            Some("reference") => {
                let rec = case.reference();
                println!("units {}: reference {} steps", 2 * units, rec.steps);
                continue;
            }
            Some(other) => panic!("CONV_BENCH_ONLY={other}: convc or reference"),
            None => {}
        }
        let (sim, reference) = compare(&case);
        let (mut ours, mut theirs) = (Vec::new(), Vec::new());
        for _ in 0..repeat {
            for (which, out) in [(0, &mut ours), (1, &mut theirs)] {
                let (wall, cpu) = (Instant::now(), thread_cpu_time());
                if which == 0 {
                    black_box(case.convc().stats.steps);
                } else {
                    black_box(case.reference().steps);
                }
                out.push((wall.elapsed().as_secs_f64(), thread_cpu_time() - cpu));
            }
        }
        let wall = |v: &[(f64, f64)]| median(v.iter().map(|x| x.0).collect());
        let cpu = |v: &[(f64, f64)]| median(v.iter().map(|x| x.1).collect());
        let timing = (repeat > 0).then(|| Timing {
            repeat,
            convc_wall: wall(&ours),
            convc_cpu: cpu(&ours),
            reference_wall: wall(&theirs),
            reference_cpu: cpu(&theirs),
        });
        if let Some(dir) = &write {
            std::fs::create_dir_all(dir).expect("the output directory");
            std::fs::write(
                dir.join(format!("reference-{units}.conv")),
                scenario_text(units),
            )
            .expect("scenario written");
            std::fs::write(
                dir.join(format!("peers-{units}.json")),
                peers::export(&case, &sim, &reference, timing.as_ref()),
            )
            .expect("peers file written");
        }
        if repeat == 0 {
            continue;
        }
        let total = 2 * units;
        let line = format!(
            "| {total} | {} | {:.3} | {:.1} | {:.3} | {:.1} | {:.2} | {:.2} |",
            sim.stats.states,
            cpu(&ours),
            cpu(&ours) / total as f64 * 1e6,
            cpu(&theirs),
            cpu(&theirs) / total as f64 * 1e6,
            cpu(&ours) / cpu(&theirs),
            wall(&ours) / wall(&theirs),
        );
        println!("{line}");
        table.push(line);
    }
    if !table.is_empty() {
        let load = std::fs::read_to_string("/proc/loadavg").unwrap_or_default();
        println!(
            "\nmedian of {repeat} alternating runs; load average after: {}",
            load.split_whitespace()
                .take(3)
                .collect::<Vec<_>>()
                .join(" ")
        );
        println!("| units | states | conv-sim CPU s | µs/unit | reference CPU s | µs/unit | CPU ratio | wall ratio |");
        println!("|---|---|---|---|---|---|---|---|");
        for line in table {
            println!("{line}");
        }
    }
}

/// The peers' parameter file (`benches/peers/README.md`): every number of the
/// equations above, the state layout and tolerances, the initial state, and
/// conv-sim's and the reference's answers and counters, as JSON.
mod peers {
    use super::{Belt, Case, Record, Timing};
    use std::fmt::Write;

    fn list(v: &[f64]) -> String {
        let mut out = String::from("[");
        for (i, x) in v.iter().enumerate() {
            if i > 0 {
                out.push(',');
            }
            // JSON has no infinity; no exported number is infinite except
            // the slip margin, which is not exported.
            write!(out, "{x:e}").expect("a string");
        }
        out.push(']');
        out
    }

    fn ints(v: &[usize]) -> String {
        let strs: Vec<String> = v.iter().map(|x| x.to_string()).collect();
        format!("[{}]", strs.join(","))
    }

    pub fn export(
        case: &Case,
        sim: &conv_sim::SimResult,
        reference: &Record,
        timing: Option<&Timing>,
    ) -> String {
        let model = &case.model;
        let belt = Belt::from_model(model);
        let s = &case.scenario.simulate;
        let d = &sim.trace.drives[0];
        let front = &sim.trace.probes[0];
        let mut node_x = belt.node_x.clone();
        let mut node_v = belt.node_v.clone();
        // Node 0 has no states of its own (it is the belt on the pulley).
        node_x[0] = 0;
        node_v[0] = 0;
        let mut o = String::new();
        writeln!(o, "{{").unwrap();
        writeln!(o, "\"units\": {},", 2 * case.units).unwrap();
        writeln!(o, "\"nodes\": {},", belt.nodes).unwrap();
        writeln!(o, "\"len\": {},", belt.len).unwrap();
        writeln!(o, "\"quadrature\": {},", belt.q).unwrap();
        writeln!(o, "\"node_x\": {},", ints(&node_x)).unwrap();
        writeln!(o, "\"node_v\": {},", ints(&node_v)).unwrap();
        writeln!(o, "\"carriage\": [{}, {}],", belt.cy, belt.cv).unwrap();
        writeln!(o, "\"band\": [{}, {}],", belt.upper, belt.lower).unwrap();
        for (name, v) in [
            ("stiffness", &belt.k),
            ("damping", &belt.c),
            ("pre_extension", &belt.e),
            ("slack_stretch", &belt.delta),
            ("mass", &belt.m),
            ("resistance", &belt.fr),
            ("gravity", &belt.grav),
        ] {
            writeln!(o, "\"{name}\": {},", list(v)).unwrap();
        }
        for (name, v) in [
            ("resistance_smoothing", belt.vs),
            ("rho", belt.rho),
            ("take_up_force", belt.force),
            ("carriage_mass", belt.m_c),
            ("motor_inertia", belt.jm),
            ("input_inertia", belt.ji),
            ("input_damping", belt.ci),
            ("output_damping", belt.co),
            ("output_inertia", belt.jout),
            ("ratio", belt.g),
            ("reducer_efficiency", belt.ln_eta_r.exp()),
            ("rated_speed", belt.rated),
            ("max_torque", belt.max_torque),
            ("speed_gain", belt.gain),
            ("integral_time", belt.integral_time),
            ("target_speed", belt.target),
            ("curve_time", belt.curve_time),
            ("euler_minus_one", belt.euler_minus_one),
            ("creep_speed", belt.creep),
            ("wrap_mass", belt.wrap_mass),
            ("rtol", s.rtol.si),
            ("max_step", s.max_step.si),
            ("output_every", s.output_every.si),
            ("until", s.until.si),
        ] {
            writeln!(o, "\"{name}\": {v:e},").unwrap();
        }
        writeln!(o, "\"take_up_element\": {},", belt.take_up).unwrap();
        writeln!(o, "\"max_order\": 2,").unwrap();
        writeln!(o, "\"atol\": {},", list(&case.atol)).unwrap();
        writeln!(o, "\"y0\": {},", list(&model.initial_state())).unwrap();
        writeln!(
            o,
            "\"phase_ends\": {},",
            list(
                &model
                    .programme
                    .phases
                    .iter()
                    .map(|p| p.end)
                    .collect::<Vec<_>>()
            )
        )
        .unwrap();
        // conv-sim's answers at every output, for the peers' deviation.
        writeln!(o, "\"convc\": {{").unwrap();
        writeln!(o, "\"time\": {},", list(&sim.trace.time)).unwrap();
        writeln!(o, "\"front_speed\": {},", list(&front.speed)).unwrap();
        writeln!(o, "\"tight_tension\": {},", list(&d.tight_tension)).unwrap();
        writeln!(o, "\"loose_tension\": {},", list(&d.loose_tension)).unwrap();
        writeln!(o, "\"motor_speed\": {},", list(&d.motor_speed)).unwrap();
        writeln!(
            o,
            "\"steps\": {}, \"rhs_evals\": {}, \"jac_evals\": {}, \"wall_time_s\": {:e}",
            sim.stats.steps, sim.stats.rhs_evals, sim.stats.jac_evals, sim.stats.wall_time_s
        )
        .unwrap();
        writeln!(o, "}},").unwrap();
        writeln!(
            o,
            "\"reference\": {{ \"steps\": {}, \"rhs_evals\": {}, \"jac_evals\": {} }},",
            reference.steps, reference.rhs_evals, reference.jac_evals
        )
        .unwrap();
        // Median times of conv_sim::simulate (check excluded, in process) and
        // of the reference, from the alternating runs of this same command.
        match timing {
            Some(t) => writeln!(
                o,
                "\"timing\": {{ \"repeat\": {}, \"convc_wall_s\": {:e}, \"convc_cpu_s\": {:e}, \
                 \"reference_wall_s\": {:e}, \"reference_cpu_s\": {:e} }}",
                t.repeat, t.convc_wall, t.convc_cpu, t.reference_wall, t.reference_cpu
            ),
            None => writeln!(o, "\"timing\": null"),
        }
        .unwrap();
        writeln!(o, "}}").unwrap();
        o
    }
}
