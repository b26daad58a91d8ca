//! Issue 3, section 6, third target: `convc simulate` within 1.2x of a
//! hand-written Rust program that calls CVODE directly on the same equations
//! with the same tolerances and output grid.
//!
//! The reference below is that program. It talks to `sundials_sys` without
//! the `conv-cvode` wrapper (this bench lives in the one crate that may use
//! `unsafe`), and its right-hand side, Jacobian and root function are one
//! monolithic, hand-written loop each. The phase it covers is the belt ring
//! driven through a locked drive chain in one gear: a VFD motor whose speed
//! reference follows a sine start curve (eq. 1), no clutch and no gearbox, the
//! reducer and pulley as one rigid output side, Kelvin-Voigt belt elements,
//! the tanh-smoothed Coulomb resistance, a gravity take-up carriage and the
//! five energy quadratures; the pulley slip margin is a root function.
//! It uses conv-sim's state ordering, band widths, tolerances (rtol, the
//! per-component atol of `run.rs`), BDF order cap, step limits, output grid,
//! stop times and the one re-initialisation at the end of the curve.
//!
//! The parameters (element stiffness, damping, pre-extension, unit masses and
//! resistances) are read from `conv_sim::model::Model`, which is public, so
//! that both programs integrate exactly the same numbers; the equations are
//! not taken from it. Before timing, both programs run once and must agree
//! (final tensions and speeds, and the step count), which shows that the
//! equations are the same.
//!
//! What the reference leaves out is stated in docs/performance.md: no
//! clutch, no AMT shifts, no TCU; at every output it records the same
//! quantities as conv-sim's trace (speeds, accelerations, jerks, tensions,
//! positions at the probes, drive signals, the per-element tension envelope)
//! but into plain vectors, and it writes no files and builds no summary.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use std::ffi::{c_int, c_long, c_void};
use std::hint::black_box;
use std::ptr;

use conv_model::drive::MotorModel;
use conv_sim::model::{Model, TakeUpModel};
use sundials_sys as sys;

/// The comparison scenario: the `examples/vfd-sine` conveyor (1 km, ST1250
/// belt, 30 s sine start, 10 s run) with `units` units per strand.
fn scenario_text(units: usize) -> String {
    format!(
        r#"scenario "vfd-reference-{units}" {{ title = "reference comparison" }}
let belt_speed = 3.15 m/s
let length     = 1000 m
let belt_mass  = 30 kg/m
let ea         = 80 MN
drive head {{
    motor vfd {{ rated_speed = 1485 rpm   max_torque = 2400 N*m   rotor_inertia = 4.2 kg*m^2 }}
    reducer {{ ratio = 1485 rpm * 0.4 m / belt_speed   inertia = 20 kg*m^2   efficiency = 96 % }}
    pulley  {{ radius = 0.4 m   wrap = 200 deg   friction = 0.35 }}
}}
belt {{
    segment carry  {{ mass = belt_mass + 20 kg/m   load = 80 kg/m   length = length   units = {units} }}
    pulley  tail   {{ mass = 1500 kg }}
    segment return {{ mass = belt_mass + 8 kg/m    length = length   units = {units} }}
    stiffness  = ea / 1 m              per metre
    damping    = ea / 1 m * 20 ms      per metre
    resistance = 0.02 * g_n * length * (28 kg/m + 2 * belt_mass + 80 kg/m)
}}
take_up gravity {{ force = 60 kN   mass = 2 t   at = return.end }}
start sine {{ target = belt_speed   time = 30 s }}
simulate {{ until = end_of_start + 10 s   output_every = 20 ms }}
probe front = carry.unit[1]
probe rear  = carry.unit[{units}]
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
    m: Vec<f64>,
    fr: Vec<f64>,
    grav: Vec<f64>,
    vs: f64,
    rho: f64,
    take_up: usize,
    force: f64,
    m_c: f64,
    // Drive chain (state 0 motor, 1 input shaft, 2 output angle, 3 output speed).
    jm: f64,
    ji: f64,
    ci: f64,
    co: f64,
    jout: f64,
    g: f64,
    eta_g: f64,
    eta_r: f64,
    rated: f64,
    max_torque: f64,
    gain: f64,
    target: f64,
    curve_time: f64,
    euler_minus_one: f64,
    upper: usize,
    lower: usize,
    // Scratch, so that no callback allocates.
    tension: Vec<f64>,
    rate: Vec<f64>,
    f: Vec<f64>,
}

const WM: usize = 0;
const WI: usize = 1;
const TH: usize = 2;
const WO: usize = 3;

impl Belt {
    fn from_model(model: &Model) -> Belt {
        let l = &model.layout;
        let n = l.nodes;
        assert!(l.actuator.is_none(), "the reference has no clutch actuator");
        assert_eq!(
            (l.motor_speed, l.input_speed, l.output_angle, l.output_speed),
            (WM, WI, TH, WO)
        );
        let (element, force, m_c) = match model.take_up {
            TakeUpModel::Gravity {
                element,
                force,
                mass,
                ..
            } => (element, force, mass),
            TakeUpModel::Fixed { .. } => panic!("the reference models a gravity take-up"),
        };
        let MotorModel::Vfd(vfd) = model.drive.motor else {
            panic!("the reference models a VFD motor");
        };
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
        let rank = |node: usize| {
            if node == 0 {
                0
            } else {
                1 + order.iter().position(|&x| x == node).unwrap()
            }
        };
        let after = rank(element).max(rank((element + 1) % n));
        let mut next = 4;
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
        let len = q + 5;
        assert_eq!(node_x, l.node_x, "same state ordering as conv-sim");
        assert_eq!(Some((cy, cy + 1)), l.carriage);
        assert_eq!(len, l.len);
        let p = &model.drive;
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
            m: model.mass.clone(),
            fr: model.resistance.clone(),
            grav: model.gravity.clone(),
            vs: model.smoothing,
            rho: p.pulley.radius / p.reducer.ratio,
            take_up: element,
            force,
            m_c,
            jm: p.motor_inertia,
            ji: p.gearbox.input_inertia,
            ci: p.gearbox.input_damping,
            co: p.gearbox.output_damping,
            jout: p.gearbox.output_inertia
                + (p.reducer.inertia + p.pulley.inertia) / (p.reducer.ratio * p.reducer.ratio),
            g: model.mode.ratio,
            eta_g: p.gearbox.efficiency,
            eta_r: p.reducer.efficiency,
            rated: vfd.rated_speed,
            max_torque: vfd.max_torque,
            gain: vfd.speed_gain,
            target: model.programme.final_speed(),
            curve_time: model.programme.end_of_start,
            euler_minus_one: (p.pulley.friction * p.pulley.wrap).exp() - 1.0,
            upper: 0,
            lower: 0,
            tension: vec![0.0; n],
            rate: vec![0.0; n],
            f: vec![0.0; len],
        };
        let (upper, lower) = belt.bandwidths();
        assert_eq!((upper, lower), (model.upper, model.lower), "same band");
        belt.upper = upper;
        belt.lower = lower;
        belt
    }

    /// The columns element `j`'s tension depends on, with `dT/dcol`.
    fn grad(&self, j: usize) -> ([(usize, f64); 6], usize) {
        let n = self.nodes;
        let next = (j + 1) % n;
        let mut out = [(0, 0.0); 6];
        let mut len = 0;
        for (node, sign) in [(j, 1.0), (next, -1.0)] {
            if node == 0 {
                out[len] = (TH, sign * self.k[j] * self.rho);
                out[len + 1] = (WO, sign * self.c[j] * self.rho);
            } else {
                out[len] = (self.node_x[node], sign * self.k[j]);
                out[len + 1] = (self.node_v[node], sign * self.c[j]);
            }
            len += 2;
        }
        if j == self.take_up {
            out[len] = (self.cy, 2.0 * self.k[j]);
            out[len + 1] = (self.cv, 2.0 * self.c[j]);
            len += 2;
        }
        (out, len)
    }

    /// Every Jacobian entry, for the band widths and for the Jacobian itself.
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
        // Locked chain in gear: w_o' = (eta g T_m(w_m) - c_eff w_o - L) / J_l,
        // and w_m' = w_i' = g w_o'.
        let j_l = self.j_locked();
        let c_eff = self.co + self.eta_g * self.g * self.g * self.ci;
        let dtm = self.motor_slope(t, y);
        let load = self.rho / self.eta_r;
        let (t0, n0) = self.grad(0);
        let (tl, nl) = self.grad(n - 1);
        for (row, scale) in [(WM, self.g), (WI, self.g), (WO, 1.0)] {
            put(row, WM, scale * self.eta_g * self.g * dtm / j_l);
            put(row, WO, -scale * c_eff / j_l);
            let dl = -scale / j_l * load;
            for &(col, d) in &t0[..n0] {
                put(row, col, dl * d);
            }
            for &(col, d) in &tl[..nl] {
                put(row, col, -dl * d);
            }
        }
    }

    fn bandwidths(&self) -> (usize, usize) {
        let (mut upper, mut lower) = (0, 0);
        let y = vec![0.0; self.len];
        self.entries(0.0, &y, |r, c, _| {
            if c > r {
                upper = upper.max(c - r);
            } else {
                lower = lower.max(r - c);
            }
        });
        (upper, lower)
    }

    fn j_locked(&self) -> f64 {
        self.jout + self.eta_g * self.g * self.g * (self.ji + self.jm)
    }

    /// The VFD's speed reference and its rate (the sine curve, eq. 1).
    fn reference(&self, t: f64) -> (f64, f64) {
        let tt = self.curve_time;
        let scale = self.rated / self.target;
        let pi = std::f64::consts::PI;
        let speed = if t <= 0.0 {
            0.0
        } else if t >= tt {
            self.target
        } else {
            self.target / 2.0 * (1.0 - (pi * t / tt).cos())
        };
        let accel = if (0.0..=tt).contains(&t) {
            pi * self.target / (2.0 * tt) * (pi * t / tt).sin()
        } else {
            0.0
        };
        (scale * speed, scale * accel)
    }

    fn motor_torque(&self, t: f64, y: &[f64]) -> f64 {
        let (w_ref, _) = self.reference(t);
        (self.gain * (w_ref - y[WM])).clamp(-self.max_torque, self.max_torque)
    }

    /// Whether the speed loop is inside its torque limit at `(t, y)`.
    fn unsaturated(&self, t: f64, y: &[f64]) -> bool {
        let (w_ref, _) = self.reference(t);
        (self.gain * (w_ref - y[WM])).abs() <= self.max_torque
    }

    /// `dT_m / dw_m`: minus the gain inside the torque limit, zero outside.
    fn motor_slope(&self, t: f64, y: &[f64]) -> f64 {
        if self.unsaturated(t, y) {
            -self.gain
        } else {
            0.0
        }
    }

    fn rhs(&mut self, t: f64, y: &[f64], ydot: &mut [f64]) {
        let n = self.nodes;
        let x = |i: usize| {
            if i == 0 {
                self.rho * y[TH]
            } else {
                y[self.node_x[i]]
            }
        };
        let v = |i: usize| {
            if i == 0 {
                self.rho * y[WO]
            } else {
                y[self.node_v[i]]
            }
        };
        let mut belt_loss = 0.0;
        for j in 0..n {
            let next = if j + 1 == n { 0 } else { j + 1 };
            let mut s = x(j) - x(next) + self.e[j];
            let mut r = v(j) - v(next);
            if j == self.take_up {
                s += 2.0 * y[self.cy];
                r += 2.0 * y[self.cv];
            }
            self.tension[j] = self.k[j] * s + self.c[j] * r;
            belt_loss += self.c[j] * r * r;
        }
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
        let load = (self.tension[0] - self.tension[n - 1]) * self.rho / self.eta_r;
        let tm = self.motor_torque(t, y);
        let (g, eta) = (self.g, self.eta_g);
        let c_eff = self.co + eta * g * g * self.ci;
        let wo_dot = (tm * eta * g - y[WO] * c_eff - load) / self.j_locked();
        ydot[WM] = wo_dot * g;
        ydot[WI] = wo_dot * g;
        ydot[TH] = y[WO];
        ydot[WO] = wo_dot;
        let clutch = tm - wo_dot * self.jm * g;
        let mesh = clutch - wo_dot * self.ji * g - y[WO] * self.ci * g;
        let q = self.q;
        ydot[q] = tm * y[WM];
        ydot[q + 1] = 0.0;
        ydot[q + 2] = self.ci * y[WI] * y[WI]
            + self.co * y[WO] * y[WO]
            + (1.0 - eta) * g * y[WO] * mesh
            + (1.0 - self.eta_r) * load * y[WO];
        ydot[q + 3] = belt_loss;
        ydot[q + 4] = resistance;
    }

    fn slip_root(&self, y: &[f64]) -> f64 {
        let (tight, loose) = (self.tension_at(y, 0), self.tension_at(y, self.nodes - 1));
        tight.min(loose) * self.euler_minus_one - (tight - loose).abs()
    }

    fn tension_at(&self, y: &[f64], j: usize) -> f64 {
        let n = self.nodes;
        let next = (j + 1) % n;
        let x = |i: usize| {
            if i == 0 {
                self.rho * y[TH]
            } else {
                y[self.node_x[i]]
            }
        };
        let v = |i: usize| {
            if i == 0 {
                self.rho * y[WO]
            } else {
                y[self.node_v[i]]
            }
        };
        let mut s = x(j) - x(next) + self.e[j];
        let mut r = v(j) - v(next);
        if j == self.take_up {
            s += 2.0 * y[self.cy];
            r += 2.0 * y[self.cv];
        }
        self.k[j] * s + self.c[j] * r
    }
}

/// What the reference records at each output, like conv-sim's trace.
#[derive(Default)]
struct Record {
    time: Vec<f64>,
    columns: Vec<Vec<f64>>,
    envelope: Vec<(f64, f64)>,
    final_tight: f64,
    final_loose: f64,
    final_front_speed: f64,
    steps: i64,
    rhs_evals: i64,
}

impl Belt {
    /// Records one output: speeds, accelerations (the right-hand side) and
    /// jerks (its time derivative along the solution, written out) at the
    /// probes and the head, tensions, drive signals and the envelope.
    fn record(&mut self, t: f64, y: &[f64], probes: &[usize], rec: &mut Record) {
        let mut f = std::mem::take(&mut self.f);
        self.rhs(t, y, &mut f);
        let n = self.nodes;
        let v = |i: usize| {
            if i == 0 {
                self.rho * y[WO]
            } else {
                y[self.node_v[i]]
            }
        };
        let a = |i: usize| {
            if i == 0 {
                self.rho * f[WO]
            } else {
                f[self.node_v[i]]
            }
        };
        // Tension rates along the solution.
        for j in 0..n {
            let next = (j + 1) % n;
            let mut r = v(j) - v(next);
            let mut rdot = a(j) - a(next);
            if j == self.take_up {
                r += 2.0 * y[self.cv];
                rdot += 2.0 * f[self.cv];
            }
            self.rate[j] = self.k[j] * r + self.c[j] * rdot;
        }
        let jerk = |i: usize| {
            let vi = y[self.node_v[i]];
            let th = (vi / self.vs).tanh();
            let dfr = self.fr[i] * (1.0 - th * th) / self.vs;
            (self.rate[i - 1] - self.rate[i] - dfr * f[self.node_v[i]]) / self.m[i]
        };
        let tm = self.motor_torque(t, y);
        let (w_ref, w_ref_dot) = self.reference(t);
        let tm_dot = if self.unsaturated(t, y) {
            self.gain * (w_ref_dot - f[WM])
        } else {
            0.0
        };
        let c_eff = self.co + self.eta_g * self.g * self.g * self.ci;
        let load_dot = (self.rate[0] - self.rate[n - 1]) * self.rho / self.eta_r;
        let output_jerk =
            (self.eta_g * self.g * tm_dot - c_eff * f[WO] - load_dot) / self.j_locked();
        let tight = self.tension[0];
        let loose = self.tension[n - 1];
        let margin = if tight == loose {
            f64::INFINITY
        } else {
            tight.min(loose) * self.euler_minus_one / (tight - loose).abs()
        };
        let mut row = Vec::with_capacity(32);
        row.extend([
            self.target * w_ref / self.rated,
            self.target * w_ref_dot / self.rated,
        ]);
        for &p in probes {
            row.extend([
                v(p),
                a(p),
                jerk(p),
                self.tension[(p + n - 1) % n],
                y[self.node_x[p]],
            ]);
        }
        row.extend([
            tight,
            loose,
            margin,
            y[WM],
            tm,
            tm - f[WO] * self.jm * self.g,
            0.0,
            y[self.q + 1],
            y[WO],
            f[WO],
            output_jerk,
            y[self.cy],
        ]);
        rec.time.push(t);
        if rec.columns.is_empty() {
            rec.columns = vec![Vec::new(); row.len()];
            rec.envelope = vec![(f64::NEG_INFINITY, f64::INFINITY); n];
        }
        for (c, value) in rec.columns.iter_mut().zip(row) {
            c.push(value);
        }
        for (env, &tj) in rec.envelope.iter_mut().zip(&self.tension) {
            env.0 = env.0.max(tj);
            env.1 = env.1.min(tj);
        }
        rec.final_tight = tight;
        rec.final_loose = loose;
        rec.final_front_speed = v(probes[0]);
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
    }
    0
}

unsafe extern "C" fn root_c(_t: f64, y: sys::N_Vector, g: *mut f64, data: *mut c_void) -> c_int {
    // SAFETY: as for `rhs_c`; `g` has room for the one root function.
    unsafe {
        let belt = &*(data as *const Belt);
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
        let belt = &*(data as *const Belt);
        let y = std::slice::from_raw_parts(sys::N_VGetArrayPointer(y), belt.len);
        let base = sys::SUNBandMatrix_Data(jac);
        let ldim = sys::SUNBandMatrix_LDim(jac) as usize;
        let smu = sys::SUNBandMatrix_StoredUpperBandwidth(jac) as usize;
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
    let mut rec = Record::default();
    // A VFD that performs the curve starts everything from rest.
    let y0 = vec![0.0; len];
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
        assert_eq!(sys::CVodeRootInit(mem, 1, Some(root_c)), 0);

        let snapshot =
            |y: sys::N_Vector| std::slice::from_raw_parts(sys::N_VGetArrayPointer(y), len).to_vec();
        (*data).record(0.0, &y0, &probes, &mut rec);
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-9 * a.abs().max(1.0);
        let mut next_output = 1usize;
        let mut t = 0.0;
        let mut steps_before = 0;
        for (index, &end) in phase_ends.iter().enumerate() {
            if index > 0 {
                let mut s: c_long = 0;
                sys::CVodeGetNumSteps(mem, &mut s);
                steps_before += s as i64;
                let mut r: c_long = 0;
                sys::CVodeGetNumRhsEvals(mem, &mut r);
                rec.rhs_evals += r as i64;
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
                    (*data).record(t, &now, &probes, &mut rec);
                    next_output += 1;
                }
            }
        }
        let mut s: c_long = 0;
        sys::CVodeGetNumSteps(mem, &mut s);
        rec.steps = steps_before + s as i64;
        let mut r: c_long = 0;
        sys::CVodeGetNumRhsEvals(mem, &mut r);
        rec.rhs_evals += r as i64;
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
/// through `r_d / i_r` and the largest gear ratio, the quadratures the strand
/// tension times `atol`.
fn tolerances(belt: &Belt, model: &Model, atol_x: f64, dt: f64) -> Vec<f64> {
    let atol_v = atol_x / dt;
    let g_max = model
        .drive
        .gearbox
        .ratios
        .iter()
        .copied()
        .fold(1.0, f64::max);
    let mut atol = vec![atol_x; belt.len];
    atol[WM] = atol_v / belt.rho * g_max;
    atol[WI] = atol_v / belt.rho * g_max;
    atol[TH] = atol_x / belt.rho;
    atol[WO] = atol_v / belt.rho;
    for i in 1..belt.nodes {
        atol[belt.node_v[i]] = atol_v;
    }
    atol[belt.cv] = atol_v;
    for slot in atol.iter_mut().skip(belt.q) {
        *slot = belt.force / 2.0 * atol_x;
    }
    atol
}

struct Case {
    scenario: conv_sema::scenario::Scenario,
    model: Model,
    atol: Vec<f64>,
}

impl Case {
    fn new(units: usize) -> Case {
        let scenario = checked(units);
        let model = Model::new(&scenario).expect("a valid model");
        let belt = Belt::from_model(&model);
        let atol = tolerances(
            &belt,
            &model,
            scenario.simulate.atol.si,
            scenario.simulate.output_every.si,
        );
        Case {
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
}

/// Both programs once, and the proof that they integrate the same thing.
fn compare(case: &Case, units: usize) {
    let sim = conv_sim::simulate(&case.scenario, &mut |_| {}).expect("conv-sim runs");
    let reference = case.reference();
    let d = &sim.trace.drives[0];
    let tight = *d.tight_tension.last().unwrap();
    let loose = *d.loose_tension.last().unwrap();
    let front = *sim.trace.probes[0].speed.last().unwrap();
    let rel = |a: f64, b: f64| (a - b).abs() / b.abs().max(1e-12);
    println!(
        "units {units}: conv-sim {} states, {} steps, {} RHS, {} samples, tight {tight:.3} N, \
         loose {loose:.3} N, front {front:.6} m/s; reference {} steps, {} RHS, {} samples, \
         tight {:.3} N, loose {:.3} N, front {:.6} m/s",
        sim.stats.states,
        sim.stats.steps,
        sim.stats.rhs_evals,
        sim.trace.time.len(),
        reference.steps,
        reference.rhs_evals,
        reference.time.len(),
        reference.final_tight,
        reference.final_loose,
        reference.final_front_speed,
    );
    assert_eq!(
        sim.trace.time.len(),
        reference.time.len(),
        "same output grid"
    );
    assert!(
        rel(reference.final_tight, tight) < 1e-6,
        "same tight tension"
    );
    assert!(
        rel(reference.final_loose, loose) < 1e-6,
        "same loose tension"
    );
    assert!(
        rel(reference.final_front_speed, front) < 1e-6,
        "same belt speed"
    );
    // The recorded jerks come from the same derivative: conv-sim's `J f + df/dt`
    // with the assembled Jacobian, the reference's written-out tension rates.
    let worst = |ours: &[f64], theirs: &[f64]| {
        let scale = theirs.iter().fold(0.0f64, |m, v| m.max(v.abs())).max(1e-12);
        ours.iter()
            .zip(theirs)
            .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()))
            / scale
    };
    let front_jerk = worst(&reference.columns[4], &sim.trace.probes[0].jerk);
    let head_jerk = worst(&reference.columns[22], &d.output_jerk);
    println!("  largest jerk difference over the run: front {front_jerk:.2e}, output shaft {head_jerk:.2e} (relative to the peak)");
    assert!(front_jerk < 1e-3 && head_jerk < 1e-3, "same jerks");
}

fn bench_reference(c: &mut Criterion) {
    // `CONV_BENCH_ONCE=1` runs the comparison once per size and times
    // nothing, for instruction counts under `valgrind --tool=callgrind`.
    let once = std::env::var_os("CONV_BENCH_ONCE").is_some();
    let mut group = c.benchmark_group("conv-sim vs hand-written CVODE");
    group.sample_size(10);
    // `CONV_BENCH_UNITS` (a comma-separated list of units per strand) picks
    // the sizes, to count one size at a time.
    let sizes: Vec<usize> = match std::env::var("CONV_BENCH_UNITS") {
        Ok(list) => list
            .split(',')
            .filter_map(|s| s.trim().parse().ok())
            .collect(),
        Err(_) => vec![20, 500],
    };
    for units in sizes {
        let case = Case::new(units);
        compare(&case, units);
        if once {
            continue;
        }
        let total = 2 * units;
        group.bench_with_input(
            BenchmarkId::new("conv-sim simulate", total),
            &case,
            |b, case| {
                b.iter(|| {
                    black_box(
                        conv_sim::simulate(&case.scenario, &mut |_| {})
                            .expect("ok")
                            .stats
                            .steps,
                    )
                })
            },
        );
        group.bench_with_input(BenchmarkId::new("reference", total), &case, |b, case| {
            b.iter(|| black_box(case.reference().steps))
        });
    }
    group.finish();
}

criterion_group!(benches, bench_reference);
criterion_main!(benches);
