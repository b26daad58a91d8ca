//! Integration tests of the safe CVODE wrapper against problems with known
//! solutions (analytic or published in the SUNDIALS examples).

// Index loops mirror the mathematical notation (component i of several
// vectors at once), which reads better here than zipped iterators.
#![allow(clippy::needless_range_loop)]

use conv_cvode::{
    CvodeError, JacobianMut, LinearSolver, OdeSystem, Options, RhsError, Solver, Step, Tolerance,
};

fn rel_err(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

// ---------------------------------------------------------------------------
// 1. Exponential decay
// ---------------------------------------------------------------------------

struct Decay {
    k: f64,
    analytic: bool,
    rhs_calls: usize,
}

impl OdeSystem for Decay {
    fn len(&self) -> usize {
        1
    }
    fn rhs(&mut self, _t: f64, y: &[f64], ydot: &mut [f64]) -> Result<(), RhsError> {
        self.rhs_calls += 1;
        ydot[0] = -self.k * y[0];
        Ok(())
    }
    fn has_jacobian(&self) -> bool {
        self.analytic
    }
    fn jacobian(
        &mut self,
        _t: f64,
        _y: &[f64],
        _fy: &[f64],
        jac: &mut JacobianMut<'_>,
    ) -> Result<(), RhsError> {
        jac.set(0, 0, -self.k);
        Ok(())
    }
}

fn decay(k: f64, analytic: bool) -> Decay {
    Decay {
        k,
        analytic,
        rhs_calls: 0,
    }
}

fn tight(linear_solver: LinearSolver) -> Options {
    Options {
        rtol: 1e-8,
        atol: Tolerance::Scalar(1e-14),
        linear_solver,
        ..Options::default()
    }
}

#[test]
fn exponential_decay_all_solver_variants() {
    let k = 0.7;
    for linear_solver in [
        LinearSolver::Dense,
        LinearSolver::Band { upper: 0, lower: 0 },
    ] {
        for analytic in [false, true] {
            let mut s = Solver::new(decay(k, analytic), 0.0, &[1.0], tight(linear_solver)).unwrap();
            for i in 1..=100 {
                let t_out = 0.1 * i as f64;
                assert_eq!(s.step_to(t_out).unwrap(), Step::Reached(t_out));
                assert_eq!(s.t(), t_out);
                let exact = (-k * t_out).exp();
                let e = rel_err(s.y()[0], exact);
                assert!(
                    e < 1e-6,
                    "{linear_solver:?} analytic={analytic} t={t_out}: rel err {e}"
                );
            }
            let stats = s.stats();
            assert!(stats.steps > 0 && stats.rhs_evals > 0);
            assert!(stats.jac_evals > 0, "{stats:?}");
            if analytic {
                // An analytic Jacobian costs no extra right-hand side calls.
                assert_eq!(stats.lin_rhs_evals, 0);
            } else {
                assert!(stats.lin_rhs_evals > 0);
            }
            let calls = s.system().rhs_calls;
            let system = s.into_system();
            assert_eq!(system.rhs_calls, calls);
            assert!(calls as i64 >= stats.rhs_evals);
        }
    }
}

// ---------------------------------------------------------------------------
// 2. Stiff linear system y' = A y, A = V diag(l) V^-1
// ---------------------------------------------------------------------------

/// Hand-picked V with det 2 and its exact inverse.
const V: [[f64; 3]; 3] = [[1.0, 1.0, 0.0], [0.0, 1.0, 1.0], [1.0, 0.0, 1.0]];
const V_INV: [[f64; 3]; 3] = [[0.5, -0.5, 0.5], [0.5, 0.5, -0.5], [-0.5, 0.5, 0.5]];
const LAMBDA: [f64; 3] = [-1.0, -1000.0, -1e5];

/// Returns V diag(d) V^-1.
fn v_diag_vinv(d: [f64; 3]) -> [[f64; 3]; 3] {
    let mut m = [[0.0; 3]; 3];
    for (i, row) in m.iter_mut().enumerate() {
        for (j, entry) in row.iter_mut().enumerate() {
            *entry = (0..3).map(|k| V[i][k] * d[k] * V_INV[k][j]).sum();
        }
    }
    m
}

fn mat_vec(m: &[[f64; 3]; 3], x: &[f64]) -> [f64; 3] {
    let mut out = [0.0; 3];
    for i in 0..3 {
        out[i] = (0..3).map(|j| m[i][j] * x[j]).sum();
    }
    out
}

struct Linear {
    a: [[f64; 3]; 3],
    analytic: bool,
}

impl OdeSystem for Linear {
    fn len(&self) -> usize {
        3
    }
    fn rhs(&mut self, _t: f64, y: &[f64], ydot: &mut [f64]) -> Result<(), RhsError> {
        ydot.copy_from_slice(&mat_vec(&self.a, y));
        Ok(())
    }
    fn has_jacobian(&self) -> bool {
        self.analytic
    }
    fn jacobian(
        &mut self,
        _t: f64,
        _y: &[f64],
        _fy: &[f64],
        jac: &mut JacobianMut<'_>,
    ) -> Result<(), RhsError> {
        for i in 0..3 {
            for j in 0..3 {
                jac.set(i, j, self.a[i][j]);
            }
        }
        Ok(())
    }
}

#[test]
fn stiff_linear_system_matches_matrix_exponential() {
    let a = v_diag_vinv(LAMBDA);
    // Sanity check of the test's own algebra: V V^-1 = I.
    let id = v_diag_vinv([1.0; 3]);
    for (i, row) in id.iter().enumerate() {
        for (j, &v) in row.iter().enumerate() {
            assert_eq!(v, if i == j { 1.0 } else { 0.0 });
        }
    }
    // V^-1 y0 = [1.5, -0.5, 2.5], so all three modes are present initially.
    let y0 = [1.0, 2.0, 4.0];
    // The difference-quotient Jacobian is inaccurate for this badly scaled A
    // (entries of 5e4 acting on a solution of 1e-5 at t = 10): with atol 1e-12
    // its Newton iterations fail repeatedly, and its global error is several
    // times larger. That variant therefore runs with a tighter rtol and a looser
    // atol, and is checked against an error bound that includes atol.
    for (analytic, rtol, atol) in [(true, 1e-8, 1e-12), (false, 1e-9, 1e-10)] {
        let mut s = Solver::new(
            Linear { a, analytic },
            0.0,
            &y0,
            Options {
                rtol,
                atol: Tolerance::Scalar(atol),
                max_steps: 100_000,
                ..Options::default()
            },
        )
        .unwrap();
        for t in [0.1, 1.0, 10.0] {
            assert_eq!(s.step_to(t).unwrap(), Step::Reached(t));
            let exact = mat_vec(&v_diag_vinv(LAMBDA.map(|l| (l * t).exp())), &y0);
            let scale = exact.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            for i in 0..3 {
                let e = (s.y()[i] - exact[i]).abs();
                assert!(
                    e < 1e-6 * scale + 10.0 * atol,
                    "analytic={analytic} t={t} i={i}: err {e}, scale {scale}"
                );
            }
        }
        // A stiff problem solved by BDF takes far fewer steps than an explicit
        // method would need (stability alone would demand about 1e6 steps).
        assert!(s.stats().steps < 5_000, "{:?}", s.stats());
    }
}

// ---------------------------------------------------------------------------
// 3. Robertson kinetics (SUNDIALS example cvRoberts_dns)
// ---------------------------------------------------------------------------

struct Robertson {
    analytic: bool,
}

impl OdeSystem for Robertson {
    fn len(&self) -> usize {
        3
    }
    fn rhs(&mut self, _t: f64, y: &[f64], ydot: &mut [f64]) -> Result<(), RhsError> {
        let (y1, y2, y3) = (y[0], y[1], y[2]);
        ydot[0] = -0.04 * y1 + 1e4 * y2 * y3;
        ydot[2] = 3e7 * y2 * y2;
        ydot[1] = -ydot[0] - ydot[2];
        Ok(())
    }
    fn has_jacobian(&self) -> bool {
        self.analytic
    }
    fn jacobian(
        &mut self,
        _t: f64,
        y: &[f64],
        _fy: &[f64],
        jac: &mut JacobianMut<'_>,
    ) -> Result<(), RhsError> {
        let (y2, y3) = (y[1], y[2]);
        jac.set(0, 0, -0.04);
        jac.set(0, 1, 1e4 * y3);
        jac.set(0, 2, 1e4 * y2);
        jac.set(1, 0, 0.04);
        jac.set(1, 1, -1e4 * y3 - 6e7 * y2);
        jac.set(1, 2, -1e4 * y2);
        jac.set(2, 1, 6e7 * y2);
        Ok(())
    }
    fn num_roots(&self) -> usize {
        2
    }
    fn roots(&mut self, _t: f64, y: &[f64], g: &mut [f64]) -> Result<(), RhsError> {
        g[0] = y[0] - 1e-4;
        g[1] = y[2] - 0.01;
        Ok(())
    }
}

#[test]
fn robertson_matches_published_example_output() {
    for analytic in [true, false] {
        let mut s = Solver::new(
            Robertson { analytic },
            0.0,
            &[1.0, 0.0, 0.0],
            Options {
                rtol: 1e-4,
                atol: vec![1e-8, 1e-14, 1e-6].into(),
                linear_solver: LinearSolver::Dense,
                ..Options::default()
            },
        )
        .unwrap();
        let mut roots = Vec::new();
        let mut outputs = Vec::new();
        let mut t_out = 0.4;
        for _ in 0..12 {
            loop {
                match s.step_to(t_out).unwrap() {
                    Step::Root { t, roots: r } => roots.push((t, r, s.y().to_vec())),
                    Step::Reached(t) => {
                        outputs.push((t, s.y().to_vec()));
                        break;
                    }
                    Step::StopTime(t) => panic!("no stop time was set, got one at {t}"),
                }
            }
            t_out *= 10.0;
        }
        assert_eq!(roots.len(), 2, "analytic={analytic}: {roots:?}");
        // y3 reaches 0.01 (increasing) first, y1 falls to 1e-4 much later.
        let (t, r, y) = &roots[0];
        assert_eq!(r, &vec![0, 1]);
        assert!(rel_err(*t, 2.6391e-1) < 1e-3, "t = {t}");
        assert!((y[2] - 0.01).abs() < 1e-6);
        let (t, r, y) = &roots[1];
        assert_eq!(r, &vec![-1, 0]);
        assert!(rel_err(*t, 2.0790e7) < 1e-2, "t = {t}");
        assert!((y[0] - 1e-4).abs() < 1e-7);

        let (t, y) = &outputs[0];
        assert_eq!(*t, 0.4);
        assert!(rel_err(y[0], 9.8517e-1) < 1e-3, "{y:?}");
        assert!(rel_err(y[1], 3.3864e-5) < 1e-2, "{y:?}");
        assert!(rel_err(y[2], 1.4794e-2) < 1e-2, "{y:?}");
        let (t, y) = outputs.last().unwrap();
        assert_eq!(*t, 4e10);
        // At 4e10 y1 and y2 are far below their absolute tolerances (1e-8 and
        // 1e-14 with rtol 1e-4), so they are controlled only to a few atol, and
        // SUNDIALS releases differ here: older example outputs print
        // y1 = 5.2e-8, y2 = 2.08e-13, recent ones 6.9e-8, 2.77e-13. The check
        // is therefore absolute, at a few times the absolute tolerance.
        assert!((y[0] - 5.2e-8).abs() < 3e-8, "{y:?}");
        assert!((y[1] - 2.08e-13).abs() < 1e-13, "{y:?}");
        assert!((y[2] - 1.0).abs() < 1e-6, "{y:?}");
        // At late times y2 is in quasi-steady state: y1' ~ 0 balances
        // 0.04 y1 against 1e4 y2 y3, so y2 ~ 0.04 y1 / (1e4 y3).
        assert!(rel_err(y[1], 0.04 * y[0] / (1e4 * y[2])) < 1e-2, "{y:?}");
        // Mass is conserved by the model, so also by the discretisation (BDF is
        // linear in f, and the three derivatives sum to zero).
        assert!((y.iter().sum::<f64>() - 1.0).abs() < 1e-6);

        let stats = s.stats();
        assert!(stats.root_evals > 0 && stats.jac_evals > 0, "{stats:?}");
    }
}

// ---------------------------------------------------------------------------
// 4. Falling ball with a bounce
// ---------------------------------------------------------------------------

const G: f64 = 9.81;

struct Ball;

impl OdeSystem for Ball {
    fn len(&self) -> usize {
        2
    }
    fn rhs(&mut self, _t: f64, y: &[f64], ydot: &mut [f64]) -> Result<(), RhsError> {
        ydot[0] = y[1];
        ydot[1] = -G;
        Ok(())
    }
    fn num_roots(&self) -> usize {
        1
    }
    fn roots(&mut self, _t: f64, y: &[f64], g: &mut [f64]) -> Result<(), RhsError> {
        g[0] = y[0];
        Ok(())
    }
}

#[test]
fn falling_ball_root_and_bounce() {
    let h = 10.0;
    let t_hit = (2.0 * h / G).sqrt();
    let mut s = Solver::new(
        Ball,
        0.0,
        &[h, 0.0],
        Options {
            rtol: 1e-10,
            atol: Tolerance::Scalar(1e-12),
            ..Options::default()
        },
    )
    .unwrap();
    let Step::Root { t, roots } = s.step_to(10.0).unwrap() else {
        panic!("expected the ball to hit the ground");
    };
    assert_eq!(roots, vec![-1]);
    assert!((t - t_hit).abs() < 1e-7, "t = {t}, exact {t_hit}");
    assert_eq!(s.t(), t);
    assert!(s.y()[0].abs() < 1e-7);
    assert!((s.y()[1] + G * t_hit).abs() < 1e-6);

    // An elastic bounce: the ball leaves the ground with the impact speed, so
    // it flies for 2 v / g = 2 t_hit and lands again at 3 t_hit.
    let v = -s.y()[1];
    s.reinit(t, &[0.0, v]).unwrap();
    assert_eq!(s.t(), t);
    let Step::Root { t: t2, roots } = s.step_to(10.0).unwrap() else {
        panic!("expected a second impact");
    };
    assert_eq!(roots, vec![-1]);
    assert!(
        (t2 - 3.0 * t_hit).abs() < 1e-6,
        "t2 = {t2}, exact {}",
        3.0 * t_hit
    );
}

#[test]
fn stop_time_is_honoured() {
    let mut s = Solver::new(decay(1.0, false), 0.0, &[1.0], tight(LinearSolver::Dense)).unwrap();
    s.set_stop_time(0.25).unwrap();
    assert_eq!(s.step_to(1.0).unwrap(), Step::StopTime(0.25));
    assert!(rel_err(s.y()[0], (-0.25f64).exp()) < 1e-6);
    // The stop time is cleared once reached.
    assert_eq!(s.step_to(1.0).unwrap(), Step::Reached(1.0));
    assert!(s.set_stop_time(f64::NAN).is_err());
}

// ---------------------------------------------------------------------------
// 5. Failures: callbacks, invalid input, too much work
// ---------------------------------------------------------------------------

#[derive(Clone, Copy, PartialEq)]
enum Failure {
    PanicRhs,
    FatalRhs,
    PanicJac,
    FatalRoot,
    RecoverableOnce,
    AlwaysRecoverable,
}

struct Faulty {
    mode: Failure,
    recovered: bool,
}

impl OdeSystem for Faulty {
    fn len(&self) -> usize {
        1
    }
    fn rhs(&mut self, t: f64, y: &[f64], ydot: &mut [f64]) -> Result<(), RhsError> {
        match self.mode {
            Failure::PanicRhs if t > 0.5 => panic!("boom at t = {t}"),
            Failure::FatalRhs if t > 0.5 => {
                return Err(RhsError::Fatal("pressure went negative".into()))
            }
            Failure::RecoverableOnce if t > 0.5 && !self.recovered => {
                self.recovered = true;
                return Err(RhsError::Recoverable);
            }
            Failure::AlwaysRecoverable => return Err(RhsError::Recoverable),
            _ => {}
        }
        ydot[0] = -y[0];
        Ok(())
    }
    fn has_jacobian(&self) -> bool {
        self.mode == Failure::PanicJac
    }
    fn jacobian(
        &mut self,
        _t: f64,
        _y: &[f64],
        _fy: &[f64],
        _jac: &mut JacobianMut<'_>,
    ) -> Result<(), RhsError> {
        panic!("jacobian exploded")
    }
    fn num_roots(&self) -> usize {
        usize::from(self.mode == Failure::FatalRoot)
    }
    fn roots(&mut self, t: f64, _y: &[f64], g: &mut [f64]) -> Result<(), RhsError> {
        if t > 0.5 {
            Err(RhsError::Fatal("root function broke".into()))
        } else {
            g[0] = 1.0;
            Ok(())
        }
    }
}

fn faulty(mode: Failure) -> Solver<Faulty> {
    Solver::new(
        Faulty {
            mode,
            recovered: false,
        },
        0.0,
        &[1.0],
        Options::default(),
    )
    .unwrap()
}

#[test]
fn panicking_rhs_is_reported_not_unwound() {
    let mut s = faulty(Failure::PanicRhs);
    match s.step_to(1.0) {
        Err(CvodeError::Callback { t, message }) => {
            assert!(t > 0.5);
            assert!(message.contains("boom"), "{message}");
        }
        other => panic!("expected a callback error, got {other:?}"),
    }
    // The solver is still usable: it stopped at the last good step.
    assert!(s.t() <= 0.5 + 1e-12);
    let t = s.t();
    let y = s.y().to_vec();
    s.system_mut().mode = Failure::RecoverableOnce;
    s.reinit(t, &y).unwrap();
    assert_eq!(s.step_to(1.0).unwrap(), Step::Reached(1.0));
}

#[test]
fn fatal_rhs_is_reported_with_its_message() {
    let mut s = faulty(Failure::FatalRhs);
    let err = s.step_to(1.0).unwrap_err();
    assert_eq!(
        err,
        CvodeError::Callback {
            t: match &err {
                CvodeError::Callback { t, .. } => *t,
                _ => f64::NAN,
            },
            message: "pressure went negative".into()
        }
    );
    assert!(err.to_string().contains("pressure went negative"));
}

#[test]
fn panicking_jacobian_and_fatal_root_are_reported() {
    let mut s = faulty(Failure::PanicJac);
    match s.step_to(1.0) {
        Err(CvodeError::Callback { message, .. }) => {
            assert!(message.contains("jacobian exploded"), "{message}")
        }
        other => panic!("expected a callback error, got {other:?}"),
    }
    let mut s = faulty(Failure::FatalRoot);
    match s.step_to(1.0) {
        Err(CvodeError::Callback { message, .. }) => {
            assert_eq!(message, "root function broke")
        }
        other => panic!("expected a callback error, got {other:?}"),
    }
}

#[test]
fn recoverable_rhs_errors_are_retried_or_reported() {
    let mut s = faulty(Failure::RecoverableOnce);
    assert_eq!(s.step_to(1.0).unwrap(), Step::Reached(1.0));
    assert!(s.system().recovered);
    assert!(rel_err(s.y()[0], (-1.0f64).exp()) < 1e-4);

    // A recoverable failure at the very first call cannot be cured by a
    // smaller step, so CVODE gives up with its own flag.
    let mut s = faulty(Failure::AlwaysRecoverable);
    match s.step_to(1.0) {
        Err(CvodeError::Solver {
            routine,
            name,
            message,
            ..
        }) => {
            assert_eq!(routine, "CVode");
            assert_eq!(name, "CV_FIRST_RHSFUNC_ERR");
            assert!(!message.is_empty());
        }
        other => panic!("expected a solver error, got {other:?}"),
    }
}

fn expect_invalid<T: std::fmt::Debug>(r: Result<T, CvodeError>, needle: &str) {
    match r {
        Err(CvodeError::InvalidInput(msg)) => assert!(msg.contains(needle), "{msg}"),
        other => panic!("expected InvalidInput containing {needle:?}, got {other:?}"),
    }
}

#[test]
fn invalid_input_is_rejected_before_c() {
    let opts = Options::default;
    expect_invalid(
        Solver::new(decay(1.0, false), 0.0, &[1.0, 2.0], opts()),
        "length",
    );
    expect_invalid(
        Solver::new(
            decay(1.0, false),
            0.0,
            &[1.0],
            Options {
                rtol: -1e-6,
                ..opts()
            },
        ),
        "rtol",
    );
    expect_invalid(
        Solver::new(
            decay(1.0, false),
            0.0,
            &[1.0],
            Options {
                atol: vec![1e-8, 1e-8].into(),
                ..opts()
            },
        ),
        "atol",
    );
    expect_invalid(
        Solver::new(
            decay(1.0, false),
            0.0,
            &[1.0],
            Options {
                rtol: 0.0,
                atol: 0.0.into(),
                ..opts()
            },
        ),
        "zero",
    );
    expect_invalid(
        Solver::new(
            decay(1.0, false),
            0.0,
            &[1.0],
            Options {
                linear_solver: LinearSolver::Band { upper: 1, lower: 0 },
                ..opts()
            },
        ),
        "band",
    );
    expect_invalid(
        Solver::new(decay(1.0, false), 0.0, &[f64::NAN], opts()),
        "finite",
    );
    expect_invalid(
        Solver::new(decay(1.0, false), f64::INFINITY, &[1.0], opts()),
        "t0",
    );
    expect_invalid(
        Solver::new(
            decay(1.0, false),
            0.0,
            &[1.0],
            Options {
                max_order: Some(6),
                ..opts()
            },
        ),
        "max_order",
    );
    for c in [0.0, -0.1, f64::NAN, f64::INFINITY] {
        expect_invalid(
            Solver::new(
                decay(1.0, false),
                0.0,
                &[1.0],
                Options {
                    nonlinear_convergence_coefficient: Some(c),
                    ..opts()
                },
            ),
            "nonlinear_convergence_coefficient",
        );
    }
    expect_invalid(
        Solver::new(
            decay(1.0, false),
            0.0,
            &[1.0],
            Options {
                max_steps: 0,
                ..opts()
            },
        ),
        "max_steps",
    );

    let mut s = Solver::new(decay(1.0, false), 0.0, &[1.0], opts()).unwrap();
    expect_invalid(s.reinit(0.0, &[]), "length");
    expect_invalid(s.step_to(f64::NAN), "finite");
    let mut out = [0.0; 2];
    expect_invalid(s.dky(0.0, 1, &mut out), "length");
}

#[test]
fn too_few_steps_gives_too_much_work() {
    let mut s = Solver::new(
        decay(1.0, false),
        0.0,
        &[1.0],
        Options {
            max_steps: 5,
            ..tight(LinearSolver::Dense)
        },
    )
    .unwrap();
    match s.step_to(100.0) {
        Err(CvodeError::Solver {
            routine,
            flag,
            name,
            t,
            message,
            cause,
        }) => {
            assert_eq!(routine, "CVode");
            assert_eq!(name, "CV_TOO_MUCH_WORK");
            assert_eq!(flag, -1);
            assert!(t > 0.0 && t < 100.0);
            assert_eq!(s.t(), t);
            assert!(message.contains("mxstep"), "{message}");
            assert!(cause.contains("step limit"), "{cause}");
        }
        other => panic!("expected CV_TOO_MUCH_WORK, got {other:?}"),
    }
    // Each call gets a fresh budget, so the integration can be continued.
    let mut last = s.t();
    for _ in 0..1000 {
        match s.step_to(100.0) {
            Ok(Step::Reached(t)) => {
                last = t;
                break;
            }
            Err(CvodeError::Solver { name, t, .. }) => {
                assert_eq!(name, "CV_TOO_MUCH_WORK");
                assert!(t > last);
                last = t;
            }
            other => panic!("unexpected {other:?}"),
        }
    }
    assert_eq!(last, 100.0);
}

#[test]
fn dky_outside_last_step_is_a_solver_error() {
    let mut s = Solver::new(decay(1.0, false), 0.0, &[1.0], Options::default()).unwrap();
    s.step_to(1.0).unwrap();
    let mut out = [0.0];
    match s.dky(-5.0, 0, &mut out) {
        Err(CvodeError::Solver { name, message, .. }) => {
            assert_eq!(name, "CV_BAD_T");
            assert!(!message.is_empty());
        }
        other => panic!("expected CV_BAD_T, got {other:?}"),
    }
}

// ---------------------------------------------------------------------------
// 6. Band Jacobian: 1-D heat equation on 50 interior points
// ---------------------------------------------------------------------------

struct Heat {
    n: usize,
    inv_dx2: f64,
    analytic: bool,
    write_outside_band: bool,
}

impl Heat {
    fn new(n: usize, analytic: bool) -> Self {
        let dx = 1.0 / (n as f64 + 1.0);
        Heat {
            n,
            inv_dx2: 1.0 / (dx * dx),
            analytic,
            write_outside_band: false,
        }
    }
}

impl OdeSystem for Heat {
    fn len(&self) -> usize {
        self.n
    }
    fn rhs(&mut self, _t: f64, u: &[f64], du: &mut [f64]) -> Result<(), RhsError> {
        let n = self.n;
        for i in 0..n {
            let left = if i > 0 { u[i - 1] } else { 0.0 };
            let right = if i + 1 < n { u[i + 1] } else { 0.0 };
            du[i] = (left - 2.0 * u[i] + right) * self.inv_dx2;
        }
        Ok(())
    }
    fn has_jacobian(&self) -> bool {
        self.analytic
    }
    fn jacobian(
        &mut self,
        _t: f64,
        _y: &[f64],
        _fy: &[f64],
        jac: &mut JacobianMut<'_>,
    ) -> Result<(), RhsError> {
        if self.write_outside_band {
            jac.set(0, self.n - 1, 1.0);
        }
        for i in 0..self.n {
            jac.set(i, i, -2.0 * self.inv_dx2);
            if i > 0 {
                jac.set(i, i - 1, self.inv_dx2);
            }
            if i + 1 < self.n {
                assert!(jac.in_band(i, i + 1));
                jac.add(i, i + 1, self.inv_dx2);
            }
        }
        Ok(())
    }
}

#[test]
fn heat_equation_band_matches_dense_and_exact() {
    let n = 50;
    let dx = 1.0 / (n as f64 + 1.0);
    let pi = std::f64::consts::PI;
    // sin(pi x) sampled on the grid is an eigenvector of the discrete Laplacian
    // with eigenvalue -4/dx^2 sin^2(pi dx / 2), which gives the exact solution
    // of the semi-discrete system.
    let u0: Vec<f64> = (1..=n).map(|i| (pi * i as f64 * dx).sin()).collect();
    let lambda = -4.0 / (dx * dx) * (pi * dx / 2.0).sin().powi(2);
    let opts = |linear_solver| Options {
        rtol: 1e-10,
        atol: Tolerance::Scalar(1e-12),
        linear_solver,
        ..Options::default()
    };
    let mut band = Solver::new(
        Heat::new(n, true),
        0.0,
        &u0,
        opts(LinearSolver::Band { upper: 1, lower: 1 }),
    )
    .unwrap();
    let mut dense = Solver::new(Heat::new(n, false), 0.0, &u0, opts(LinearSolver::Dense)).unwrap();
    for t in [0.01, 0.05, 0.1, 0.2] {
        // Interleaving the two solvers also checks that they do not share state.
        assert_eq!(band.step_to(t).unwrap(), Step::Reached(t));
        assert_eq!(dense.step_to(t).unwrap(), Step::Reached(t));
        let decay = (lambda * t).exp();
        for i in 0..n {
            let (b, d) = (band.y()[i], dense.y()[i]);
            assert!((b - d).abs() < 1e-8, "t={t} i={i}: band {b} dense {d}");
            let exact = decay * u0[i];
            assert!((b - exact).abs() < 1e-7, "t={t} i={i}: {b} vs {exact}");
        }
    }
    let stats = band.stats();
    assert!(stats.jac_evals > 0, "{stats:?}");
    assert_eq!(
        stats.lin_rhs_evals, 0,
        "analytic Jacobian needs no DQ calls"
    );
    assert!(dense.stats().lin_rhs_evals > 0);

    // Writing outside the declared band is a bug in the model; it is caught.
    let mut bad = Heat::new(n, true);
    bad.write_outside_band = true;
    let mut s = Solver::new(
        bad,
        0.0,
        &u0,
        opts(LinearSolver::Band { upper: 1, lower: 1 }),
    )
    .unwrap();
    match s.step_to(0.1) {
        Err(CvodeError::Callback { message, .. }) => {
            assert!(message.contains("outside the band"), "{message}")
        }
        other => panic!("expected a callback error, got {other:?}"),
    }
}

// ---------------------------------------------------------------------------
// 7. dky(t, 1) is consistent with the right-hand side
// ---------------------------------------------------------------------------

#[test]
fn dky_first_derivative_matches_rhs() {
    let mut a_sys = Linear {
        a: v_diag_vinv([-1.0, -3.0, -10.0]),
        analytic: true,
    };
    let y0 = [1.0, -2.0, 0.5];
    let mut s = Solver::new(
        Linear {
            a: a_sys.a,
            analytic: true,
        },
        0.0,
        &y0,
        Options {
            rtol: 1e-9,
            atol: Tolerance::Scalar(1e-12),
            ..Options::default()
        },
    )
    .unwrap();
    let mut dy = [0.0; 3];
    let mut f = [0.0; 3];
    for i in 1..=20 {
        let t = 0.1 * i as f64;
        s.step_to(t).unwrap();
        s.dky(t, 1, &mut dy).unwrap();
        let y = s.y().to_vec();
        a_sys.rhs(t, &y, &mut f).unwrap();
        let scale = f.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        for k in 0..3 {
            let e = (dy[k] - f[k]).abs() / scale;
            assert!(e < 1e-5, "t={t} k={k}: dky {} rhs {} err {e}", dy[k], f[k]);
        }
        // k = 0 reproduces the returned state.
        s.dky(t, 0, &mut dy).unwrap();
        for k in 0..3 {
            assert!((dy[k] - y[k]).abs() <= 1e-14 * y[k].abs().max(1.0));
        }
    }
}

// ---------------------------------------------------------------------------
// Ownership and threads
// ---------------------------------------------------------------------------

#[test]
fn solver_can_move_to_another_thread() {
    let mut s = Solver::new(decay(2.0, true), 0.0, &[1.0], tight(LinearSolver::Dense)).unwrap();
    s.step_to(0.5).unwrap();
    let handle = std::thread::spawn(move || {
        s.step_to(1.0).unwrap();
        s.y()[0]
    });
    let y = handle.join().unwrap();
    assert!(rel_err(y, (-2.0f64).exp()) < 1e-6);
}

#[test]
fn many_solvers_coexist_and_drop_cleanly() {
    let mut solvers: Vec<_> = (1..=8)
        .map(|k| {
            Solver::new(
                decay(k as f64, k % 2 == 0),
                0.0,
                &[1.0],
                tight(LinearSolver::Dense),
            )
            .unwrap()
        })
        .collect();
    for step in 1..=10 {
        let t = 0.1 * step as f64;
        for s in &mut solvers {
            s.step_to(t).unwrap();
        }
    }
    for (i, s) in solvers.iter().enumerate() {
        let k = (i + 1) as f64;
        assert!(rel_err(s.y()[0], (-k).exp()) < 1e-6);
    }
    // Dropping some early and converting others back exercises both paths.
    let systems: Vec<Decay> = solvers.drain(4..).map(Solver::into_system).collect();
    assert_eq!(systems.len(), 4);
    drop(solvers);
}

/// A stiff nonlinear chain with a reaction term, so that Newton matrices change
/// with the state and pivoting happens, declared with a band wider than it uses
/// (as a conveyor's drive block widens the band for the whole belt).
struct ReactionChain {
    n: usize,
    analytic: bool,
}

impl OdeSystem for ReactionChain {
    fn len(&self) -> usize {
        self.n
    }
    fn rhs(&mut self, _t: f64, u: &[f64], du: &mut [f64]) -> Result<(), RhsError> {
        for i in 0..self.n {
            let left = if i > 0 { u[i - 1] } else { 1.0 };
            let right = if i + 1 < self.n { u[i + 1] } else { 0.0 };
            // Diffusion, a stiff reaction, and a drift that couples two ahead.
            let ahead = if i + 2 < self.n { u[i + 2] } else { 0.0 };
            du[i] = 400.0 * (left - 2.0 * u[i] + right) - 1e4 * u[i] * u[i] * u[i] + 3.0 * ahead;
        }
        Ok(())
    }
    fn has_jacobian(&self) -> bool {
        self.analytic
    }
    fn jacobian(
        &mut self,
        _t: f64,
        u: &[f64],
        _fy: &[f64],
        jac: &mut JacobianMut<'_>,
    ) -> Result<(), RhsError> {
        for i in 0..self.n {
            jac.set(i, i, -800.0 - 3e4 * u[i] * u[i]);
            if i > 0 {
                jac.set(i, i - 1, 400.0);
            }
            if i + 1 < self.n {
                jac.set(i, i + 1, 400.0);
            }
            if i + 2 < self.n {
                jac.set(i, i + 2, 3.0);
            }
        }
        Ok(())
    }
}

/// The crate's band solver is SUNDIALS' arithmetic without the additions of
/// exact zeros: the same trajectory bit for bit and the same counters, with an
/// analytic Jacobian (our Newton-matrix update) and with CVODE's
/// difference-quotient one (CVODE's update, our factorisation).
#[test]
fn band_solver_gives_sundials_band_results_bit_for_bit() {
    for analytic in [true, false] {
        let run = |linear_solver| {
            let n = 40;
            let options = Options {
                rtol: 1e-8,
                atol: Tolerance::Scalar(1e-10),
                linear_solver,
                max_order: Some(2),
                ..Options::default()
            };
            let u0: Vec<f64> = (0..n).map(|i| 0.5 * (i as f64 * 0.3).cos().abs()).collect();
            let mut solver = Solver::new(ReactionChain { n, analytic }, 0.0, &u0, options).unwrap();
            let mut outputs = Vec::new();
            for k in 1..=40 {
                let t = k as f64 * 0.005;
                assert_eq!(solver.step_to(t).unwrap(), Step::Reached(t));
                outputs.extend(solver.y().iter().map(|v| v.to_bits()));
            }
            (outputs, solver.stats())
        };
        let (ours, our_stats) = run(LinearSolver::Band { upper: 5, lower: 4 });
        let (theirs, their_stats) = run(LinearSolver::SundialsBand { upper: 5, lower: 4 });
        assert!(our_stats.lin_setups > 5, "{our_stats:?}");
        assert_eq!(our_stats, their_stats, "analytic Jacobian: {analytic}");
        assert!(
            ours == theirs,
            "trajectories differ (analytic Jacobian: {analytic})"
        );
    }
}

// ---------------------------------------------------------------------------
// 8. One step at a time: `step_past` with the outputs interpolated by `dky`
// ---------------------------------------------------------------------------

/// Runs `system` to `end` with outputs every `dt` and a stop time at `stop`,
/// by `step_to` (`one_step = false`) or by `step_past` with every output
/// interpolated by `dky` (`one_step = true`); returns each output's time and
/// state, and the counters.
fn outputs<S: OdeSystem>(
    system: S,
    y0: &[f64],
    options: Options,
    dt: f64,
    stop: f64,
    end: f64,
    one_step: bool,
) -> (Vec<(f64, Vec<f64>)>, conv_cvode::Stats) {
    let mut s = Solver::new(system, 0.0, y0, options).unwrap();
    s.set_stop_time(stop).unwrap();
    let mut out = Vec::new();
    let mut state = vec![0.0; y0.len()];
    let mut next = 1;
    while (next as f64 * dt) <= end {
        let t_out = next as f64 * dt;
        if !one_step {
            match s.step_to(t_out).unwrap() {
                Step::Reached(t) => {
                    assert_eq!(t, t_out);
                    out.push((t, s.y().to_vec()));
                    next += 1;
                }
                Step::StopTime(t) => assert_eq!(t, stop),
                other => panic!("unexpected {other:?}"),
            }
            continue;
        }
        let t_step = match s.step_past(t_out).unwrap() {
            Step::Reached(t) => {
                assert!(t >= t_out, "a step that did not reach {t_out}: {t}");
                t
            }
            Step::StopTime(t) => {
                assert_eq!(t, stop);
                t
            }
            other => panic!("unexpected {other:?}"),
        };
        while next as f64 * dt <= t_step && next as f64 * dt <= end {
            let t = next as f64 * dt;
            s.dky(t, 0, &mut state).unwrap();
            out.push((t, state.clone()));
            next += 1;
        }
    }
    (out, s.stats())
}

/// Without roots, stepping one step at a time and interpolating the outputs
/// is what CVODE's output mode does inside: the same steps (the first one
/// sized from the first output time, the stop time hit exactly) and the same
/// interpolated outputs, bit for bit.
#[test]
fn step_past_with_interpolated_outputs_gives_step_to_results_bit_for_bit() {
    let options = Options {
        rtol: 1e-4,
        atol: Tolerance::Scalar(1e-8),
        linear_solver: LinearSolver::Band { upper: 2, lower: 1 },
        ..Options::default()
    };
    let chain = || ReactionChain {
        n: 12,
        analytic: true,
    };
    let y0 = vec![0.0; 12];
    let (by_step_to, stats_to) = outputs(chain(), &y0, options.clone(), 0.05, 0.237, 10.0, false);
    let (by_step_past, stats_past) = outputs(chain(), &y0, options, 0.05, 0.237, 10.0, true);
    assert_eq!(by_step_to.len(), 200);
    assert!(by_step_to == by_step_past, "outputs differ");
    assert_eq!(stats_to, stats_past);
    assert!(
        stats_to.steps < 200,
        "the test needs several outputs per step: {} steps",
        stats_to.steps
    );
}

/// A system whose root function never reaches zero, so that both ways take
/// the same steps: CVODE's output mode evaluates it at the end of every step
/// and again at every output time inside a step; `step_past` once per step
/// (and once at the start, `cvRcheck1`).
struct DecayWatched;

impl OdeSystem for DecayWatched {
    fn len(&self) -> usize {
        1
    }
    fn rhs(&mut self, _t: f64, y: &[f64], ydot: &mut [f64]) -> Result<(), RhsError> {
        ydot[0] = -y[0];
        Ok(())
    }
    fn num_roots(&self) -> usize {
        1
    }
    fn roots(&mut self, _t: f64, y: &[f64], g: &mut [f64]) -> Result<(), RhsError> {
        g[0] = y[0] + 1.0;
        Ok(())
    }
}

#[test]
fn step_past_evaluates_the_roots_once_per_step() {
    let options = tight(LinearSolver::Dense);
    let (a, stats_to) = outputs(DecayWatched, &[1.0], options.clone(), 0.01, 5.0, 3.0, false);
    let (b, stats_past) = outputs(DecayWatched, &[1.0], options, 0.01, 5.0, 3.0, true);
    assert!(a == b, "outputs differ");
    assert_eq!(stats_to.steps, stats_past.steps);
    assert_eq!(stats_past.root_evals, stats_past.steps + 1);
    // Every output time that falls inside a step costs CVODE's output mode
    // one more evaluation: 300 outputs, of which at most one per step lies
    // on a step's end.
    assert!(
        stats_to.root_evals >= stats_past.root_evals + 300 - stats_past.steps,
        "step_to {} against step_past {} root evaluations",
        stats_to.root_evals,
        stats_past.root_evals
    );
}

/// Roots are found within the step that crosses them, and after a root the
/// next call returns the rest of that step without taking a new one.
#[test]
fn step_past_finds_roots_and_returns_the_rest_of_their_step() {
    let h = 10.0;
    let t_hit = (2.0 * h / G).sqrt();
    let mut s = Solver::new(
        Ball,
        0.0,
        &[h, 0.0],
        Options {
            rtol: 1e-10,
            atol: Tolerance::Scalar(1e-12),
            ..Options::default()
        },
    )
    .unwrap();
    let Step::Root { t, roots } = s.step_past(10.0).unwrap() else {
        panic!("expected the ball to hit the ground");
    };
    assert_eq!(roots, vec![-1]);
    assert!((t - t_hit).abs() < 1e-7, "t = {t}, exact {t_hit}");
    assert_eq!(s.t(), t);
    assert!(s.y()[0].abs() < 1e-7);
    let steps = s.stats().steps;
    // Without a reinit the ball falls on through the ground: the rest of the
    // step that found the root, then a new step each call.
    let Step::Reached(t_end) = s.step_past(t).unwrap() else {
        panic!("expected the rest of the step");
    };
    assert!(t_end > t);
    assert_eq!(s.stats().steps, steps, "no new step for the rest of one");
    assert!(s.y()[0] < 0.0);
}

#[test]
fn step_past_returns_at_the_stop_time_and_clears_it() {
    let mut s = Solver::new(decay(1.0, false), 0.0, &[1.0], tight(LinearSolver::Dense)).unwrap();
    s.set_stop_time(0.25).unwrap();
    let mut last = Step::Reached(0.0);
    for _ in 0..1000 {
        last = s.step_past(1.0).unwrap();
        if last != Step::Reached(s.t()) || s.t() >= 1.0 {
            break;
        }
        assert!(s.t() < 0.25);
    }
    assert_eq!(last, Step::StopTime(0.25));
    assert!(rel_err(s.y()[0], (-0.25f64).exp()) < 1e-6);
    // Cleared once reached: the next call steps on past 1.
    let Step::Reached(t) = s.step_past(1.0).unwrap() else {
        panic!("the stop time was not cleared");
    };
    assert!(t >= 1.0);
    // And after a restart at it (the stop time survives a reinit).
    s.set_stop_time(2.0).unwrap();
    s.reinit(1.5, &[1.0]).unwrap();
    let Step::StopTime(t) = s.step_past(3.0).unwrap() else {
        panic!("the stop time after a reinit was passed");
    };
    assert_eq!(t, 2.0);
}

#[test]
fn step_past_keeps_the_step_budget() {
    let mut s = Solver::new(
        decay(1.0, false),
        0.0,
        &[1.0],
        Options {
            max_steps: 5,
            ..tight(LinearSolver::Dense)
        },
    )
    .unwrap();
    match s.step_past(100.0) {
        Err(CvodeError::Solver {
            routine,
            name,
            t,
            message,
            ..
        }) => {
            assert_eq!(routine, "CVode");
            assert_eq!(name, "CV_TOO_MUCH_WORK");
            assert_eq!(s.stats().steps, 5);
            assert_eq!(s.t(), t);
            assert!(message.contains("mxstep"), "{message}");
        }
        other => panic!("expected CV_TOO_MUCH_WORK, got {other:?}"),
    }
}

/// A smaller convergence coefficient asks the Newton iteration for more: on
/// the stiff Robertson problem it iterates more often per step and solves
/// the steps' nonlinear systems closer, so the run is not the default's.
#[test]
fn nonlinear_convergence_coefficient_reaches_cvode() {
    let run = |c: Option<f64>| {
        let mut s = Solver::new(
            Robertson { analytic: true },
            0.0,
            &[1.0, 0.0, 0.0],
            Options {
                rtol: 1e-4,
                atol: Tolerance::Vector(vec![1e-8, 1e-14, 1e-6]),
                nonlinear_convergence_coefficient: c,
                ..Options::default()
            },
        )
        .unwrap();
        s.clear_stop_time().unwrap();
        let mut t_out = 0.4;
        while t_out < 4e4 {
            match s.step_to(t_out).unwrap() {
                Step::Reached(_) => t_out *= 10.0,
                Step::Root { .. } | Step::StopTime(_) => {}
            }
        }
        s.stats()
    };
    let default = run(None);
    assert_eq!(run(Some(0.1)), default, "0.1 is CVODE's default");
    let strict = run(Some(0.001));
    assert!(
        strict.nonlin_iters as f64 / strict.steps as f64
            > default.nonlin_iters as f64 / default.steps as f64,
        "iterations per step: {strict:?} against {default:?}"
    );
}
