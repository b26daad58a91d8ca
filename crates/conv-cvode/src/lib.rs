//! A small, safe wrapper around the SUNDIALS CVODE stiff ODE integrator.
//!
//! This is the only crate of the project that contains `unsafe` code: everything
//! else talks to CVODE through the types defined here and never sees a raw pointer.
//!
//! # What the wrapper guarantees
//!
//! * **RAII.** A [`Solver`] owns every SUNDIALS object it creates (the
//!   `SUNContext`, the state and scratch `N_Vector`s, the `SUNMatrix`, the
//!   `SUNLinearSolver` and the CVODE memory) together with the user's
//!   [`OdeSystem`]. Dropping the solver frees them in the order SUNDIALS requires
//!   (`CVodeFree`, `SUNLinSolFree`, `SUNMatDestroy`, `N_VDestroy`,
//!   `SUNContext_Free`), also when construction fails half-way.
//! * **No unwinding into C.** Every callback that CVODE calls (right-hand side,
//!   Jacobian, root functions, error handler) catches panics. A panic or a
//!   [`RhsError::Fatal`] stops the integration and is reported as
//!   [`CvodeError::Callback`] with the original message.
//! * **Typed errors, silent library.** SUNDIALS' default error handler and logger
//!   are replaced, so the library never prints to stdout or stderr. Failure flags
//!   are turned into [`CvodeError::Solver`], which names the routine and the flag,
//!   carries the message SUNDIALS produced and a plain-English likely cause.
//!   Inputs are checked in Rust before they reach C ([`CvodeError::InvalidInput`]).
//! * **No global state.** Each solver has its own `SUNContext`, so any number of
//!   solvers may coexist. A solver may be moved to another thread (it is `Send`
//!   when the system is), but it is not `Sync`.
//!
//! The integrator is always CVODE's BDF method with a Newton iteration and a
//! direct (dense or band) linear solver, which is the right choice for stiff
//! problems.
//!
//! # Example
//!
//! ```
//! use conv_cvode::{LinearSolver, OdeSystem, Options, RhsError, Solver, Step};
//!
//! /// Exponential decay y' = -k y.
//! struct Decay {
//!     k: f64,
//! }
//!
//! impl OdeSystem for Decay {
//!     fn len(&self) -> usize {
//!         1
//!     }
//!     fn rhs(&mut self, _t: f64, y: &[f64], ydot: &mut [f64]) -> Result<(), RhsError> {
//!         ydot[0] = -self.k * y[0];
//!         Ok(())
//!     }
//! }
//!
//! let options = Options {
//!     rtol: 1e-8,
//!     atol: 1e-12.into(),
//!     linear_solver: LinearSolver::Dense,
//!     ..Options::default()
//! };
//! let mut solver = Solver::new(Decay { k: 2.0 }, 0.0, &[1.0], options)?;
//! match solver.step_to(1.0)? {
//!     Step::Reached(t) => assert_eq!(t, 1.0),
//!     other => panic!("unexpected {other:?}"),
//! }
//! let exact = (-2.0f64).exp();
//! assert!((solver.y()[0] - exact).abs() < 1e-6 * exact);
//! assert!(solver.stats().steps > 0);
//! # Ok::<(), conv_cvode::CvodeError>(())
//! ```

#![deny(unsafe_op_in_unsafe_fn)]
#![warn(missing_docs)]

use std::ffi::{c_char, c_int, c_long, c_void, CStr};
use std::fmt;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::ptr;

use sundials_sys as sys;

mod band_lu;
mod band_solver;

use band_lu::BandShape;
use band_solver::{BandSolver, SavedJacobian};

// ---------------------------------------------------------------------------
// Public types
// ---------------------------------------------------------------------------

/// Failure reported by a user callback (right-hand side, Jacobian or roots).
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum RhsError {
    /// The values could not be computed at this point, but a smaller step may
    /// succeed (for example a square root of a slightly negative number).
    /// CVODE retries with a reduced step size.
    Recoverable,
    /// The model cannot continue; the integration stops and
    /// [`Solver::step_to`] returns [`CvodeError::Callback`] with this message.
    Fatal(String),
}

/// The ODE `y' = f(t, y)`, with an optional analytic Jacobian and root functions.
///
/// [`len`](OdeSystem::len), [`has_jacobian`](OdeSystem::has_jacobian) and
/// [`num_roots`](OdeSystem::num_roots) are read once, when the [`Solver`] is
/// created; changing their answers afterwards has no effect.
pub trait OdeSystem {
    /// Number of state components.
    fn len(&self) -> usize;

    /// Whether the system has no state components (such a system cannot be
    /// integrated and is rejected by [`Solver::new`]).
    fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Right-hand side: write `f(t, y)` into `ydot` (both have length `len()`).
    /// `ydot` arrives filled with zeros, so only non-zero entries need to be set.
    fn rhs(&mut self, t: f64, y: &[f64], ydot: &mut [f64]) -> Result<(), RhsError>;

    /// Jacobian `J = df/dy` at `(t, y)`, where `fy = f(t, y)`, written into
    /// `jac`. The matrix is zeroed by CVODE before each call, so only non-zero
    /// entries need to be set. Only called when
    /// [`has_jacobian`](OdeSystem::has_jacobian) returns true; otherwise CVODE
    /// uses its own difference-quotient approximation.
    fn jacobian(
        &mut self,
        _t: f64,
        _y: &[f64],
        _fy: &[f64],
        _jac: &mut JacobianMut<'_>,
    ) -> Result<(), RhsError> {
        Err(RhsError::Fatal("no analytic Jacobian".into()))
    }

    /// Whether [`jacobian`](OdeSystem::jacobian) is implemented.
    fn has_jacobian(&self) -> bool {
        false
    }

    /// Number of root functions `g_k(t, y)`.
    fn num_roots(&self) -> usize {
        0
    }

    /// Root functions: write `g_k(t, y)` into `g[k]` for `k < num_roots()`
    /// (`g` arrives filled with zeros; every entry should be written, since a
    /// root function that is identically zero is useless to CVODE).
    /// CVODE locates sign changes of each `g_k` and stops there.
    fn roots(&mut self, _t: f64, _y: &[f64], _g: &mut [f64]) -> Result<(), RhsError> {
        Ok(())
    }
}

/// Storage layout of a [`JacobianMut`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Layout {
    /// Column-major `n x n`: element `(i, j)` at `j * n + i`.
    Dense,
    /// SUNDIALS band storage: column `j` starts at `j * ldim`; its diagonal is at
    /// offset `stored_upper`, so element `(i, j)` is at
    /// `j * ldim + stored_upper + i - j` for `j - upper <= i <= j + lower`.
    Band {
        upper: usize,
        lower: usize,
        stored_upper: usize,
        ldim: usize,
    },
}

/// Mutable view of the Jacobian matrix handed to [`OdeSystem::jacobian`].
///
/// Rows and columns are zero-based. For a band matrix only entries with
/// [`in_band`](JacobianMut::in_band) true exist: [`set`](JacobianMut::set) and
/// [`add`](JacobianMut::add) panic on entries outside the band (inside the
/// callback this becomes a [`CvodeError::Callback`]), because silently dropping
/// them would give a wrong Newton matrix.
pub struct JacobianMut<'a> {
    data: &'a mut [f64],
    n: usize,
    layout: Layout,
}

impl<'a> JacobianMut<'a> {
    /// Wraps a column-major dense `n x n` buffer, for testing a Jacobian
    /// routine without running CVODE.
    ///
    /// # Panics
    /// If `data.len() != n * n`.
    pub fn from_dense(data: &'a mut [f64], n: usize) -> Self {
        assert_eq!(
            data.len(),
            n * n,
            "dense Jacobian buffer must hold n*n values"
        );
        JacobianMut {
            data,
            n,
            layout: Layout::Dense,
        }
    }

    /// Number of `f64` values a buffer for [`from_band`](JacobianMut::from_band)
    /// must hold.
    pub fn band_buffer_len(n: usize, upper: usize, lower: usize) -> usize {
        n * (upper + lower + 1)
    }

    /// Wraps a band buffer (upper and lower bandwidths as given, length
    /// [`band_buffer_len`](JacobianMut::band_buffer_len)), for testing a
    /// Jacobian routine's respect of the band without running CVODE.
    ///
    /// # Panics
    /// If the buffer has the wrong length.
    pub fn from_band(data: &'a mut [f64], n: usize, upper: usize, lower: usize) -> Self {
        assert_eq!(
            data.len(),
            Self::band_buffer_len(n, upper, lower),
            "band Jacobian buffer has the wrong length"
        );
        JacobianMut {
            data,
            n,
            layout: Layout::Band {
                upper,
                lower,
                stored_upper: upper,
                ldim: upper + lower + 1,
            },
        }
    }

    /// Matrix dimension `n` (the matrix is `n x n`).
    pub fn n(&self) -> usize {
        self.n
    }

    /// `Some((upper, lower))` bandwidths for a band matrix, `None` for dense.
    pub fn bandwidths(&self) -> Option<(usize, usize)> {
        match self.layout {
            Layout::Dense => None,
            Layout::Band { upper, lower, .. } => Some((upper, lower)),
        }
    }

    /// Whether `(row, col)` is a stored entry: inside the matrix and, for a band
    /// matrix, within `col - upper <= row <= col + lower`.
    pub fn in_band(&self, row: usize, col: usize) -> bool {
        self.index(row, col).is_some()
    }

    fn index(&self, row: usize, col: usize) -> Option<usize> {
        if row >= self.n || col >= self.n {
            return None;
        }
        match self.layout {
            Layout::Dense => Some(col * self.n + row),
            Layout::Band {
                upper,
                lower,
                stored_upper,
                ldim,
            } => {
                // The band condition is written without subtraction so that it
                // cannot underflow for entries far from the diagonal.
                if row + upper >= col && row <= col + lower {
                    Some(col * ldim + stored_upper + row - col)
                } else {
                    None
                }
            }
        }
    }

    fn index_or_panic(&self, row: usize, col: usize) -> usize {
        match self.index(row, col) {
            Some(i) => i,
            None => panic!(
                "Jacobian entry ({row}, {col}) is outside the {} matrix of size {}",
                match self.bandwidths() {
                    Some((u, l)) => format!("band (upper {u}, lower {l})"),
                    None => "dense".to_string(),
                },
                self.n
            ),
        }
    }

    /// Sets `J[row, col] = v`.
    ///
    /// # Panics
    /// If the entry is outside the matrix or outside the band.
    pub fn set(&mut self, row: usize, col: usize, v: f64) {
        let i = self.index_or_panic(row, col);
        self.data[i] = v;
    }

    /// Adds `v` to `J[row, col]`.
    ///
    /// # Panics
    /// If the entry is outside the matrix or outside the band.
    pub fn add(&mut self, row: usize, col: usize, v: f64) {
        let i = self.index_or_panic(row, col);
        self.data[i] += v;
    }

    /// Returns `J[row, col]`; entries outside the band are zero.
    ///
    /// # Panics
    /// If `row` or `col` is not less than `n`.
    pub fn get(&self, row: usize, col: usize) -> f64 {
        assert!(
            row < self.n && col < self.n,
            "Jacobian entry ({row}, {col}) is outside the matrix of size {}",
            self.n
        );
        self.index(row, col).map_or(0.0, |i| self.data[i])
    }
}

impl fmt::Debug for JacobianMut<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("JacobianMut")
            .field("n", &self.n)
            .field("bandwidths", &self.bandwidths())
            .finish()
    }
}

/// Direct linear solver used inside CVODE's Newton iteration.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LinearSolver {
    /// Dense LU factorisation.
    Dense,
    /// Band LU factorisation with the given bandwidths: `J[i, j]` may be non-zero
    /// only for `j - upper <= i <= j + lower`. Both must be less than `n`.
    ///
    /// This crate's own band solver: SUNDIALS' arithmetic, bit for bit, but
    /// each column worked only as far as its entries are not exactly zero, and
    /// the Newton matrix `I - gamma J` written in one pass (see `band_lu.rs`).
    Band {
        /// Upper bandwidth.
        upper: usize,
        /// Lower bandwidth.
        lower: usize,
    },
    /// SUNDIALS' own band solver (`SUNLinSol_Band`, with CVODE's default
    /// Newton-matrix update), with the same bandwidths as [`Band`](Self::Band).
    /// It gives the same results; it is kept so that this can be tested and
    /// the two measured against each other.
    SundialsBand {
        /// Upper bandwidth.
        upper: usize,
        /// Lower bandwidth.
        lower: usize,
    },
}

/// Absolute tolerance: one value for all components or one per component.
#[derive(Debug, Clone, PartialEq)]
pub enum Tolerance {
    /// The same absolute tolerance for every component.
    Scalar(f64),
    /// One absolute tolerance per component (length must equal `n`).
    Vector(Vec<f64>),
}

impl From<f64> for Tolerance {
    fn from(v: f64) -> Self {
        Tolerance::Scalar(v)
    }
}

impl From<Vec<f64>> for Tolerance {
    fn from(v: Vec<f64>) -> Self {
        Tolerance::Vector(v)
    }
}

impl From<&[f64]> for Tolerance {
    fn from(v: &[f64]) -> Self {
        Tolerance::Vector(v.to_vec())
    }
}

/// Integrator settings.
#[derive(Debug, Clone, PartialEq)]
pub struct Options {
    /// Relative tolerance (`>= 0`, finite).
    pub rtol: f64,
    /// Absolute tolerance(s) (`>= 0`, finite; a component may have zero
    /// absolute tolerance only if `rtol > 0`).
    pub atol: Tolerance,
    /// Linear solver for the Newton iteration.
    pub linear_solver: LinearSolver,
    /// Maximum number of internal steps per [`Solver::step_to`] call (`> 0`).
    pub max_steps: i64,
    /// Maximum step size; `0` means unlimited.
    pub max_step: f64,
    /// First step size to try; `0` lets CVODE choose.
    pub init_step: f64,
    /// Maximum BDF order (1..=5); `None` keeps CVODE's default of 5.
    pub max_order: Option<i32>,
    /// The safety factor in the Newton iteration's convergence test
    /// (`CVodeSetNonlinConvCoef`, finite and `> 0`): the iteration stops once
    /// its estimated error is below this fraction of the local error test's
    /// bound. `None` keeps CVODE's default of 0.1.
    pub nonlinear_convergence_coefficient: Option<f64>,
}

impl Default for Options {
    /// `rtol = 1e-6`, `atol = 1e-10`, dense solver, 10 000 steps per call
    /// (CVODE's own default of 500 is easily exceeded by long start-up
    /// simulations), no step limits, default order.
    fn default() -> Self {
        Options {
            rtol: 1e-6,
            atol: Tolerance::Scalar(1e-10),
            linear_solver: LinearSolver::Dense,
            max_steps: 10_000,
            max_step: 0.0,
            init_step: 0.0,
            max_order: None,
            nonlinear_convergence_coefficient: None,
        }
    }
}

/// Why [`Solver::step_to`] returned.
#[derive(Debug, Clone, PartialEq)]
pub enum Step {
    /// The requested output time was reached; `y()` is the solution there
    /// ([`Solver::step_past`]: the end of the step that reached or passed it).
    Reached(f64),
    /// A root function changed sign at `t`. `roots[k]` is `0` if `g_k` has no
    /// root here, `+1` if it crossed zero increasing and `-1` if decreasing.
    Root {
        /// Time of the root.
        t: f64,
        /// Direction flags from `CVodeGetRootInfo`, one per root function.
        roots: Vec<i32>,
    },
    /// The stop time set by [`Solver::set_stop_time`] was reached (the stop
    /// time is then cleared).
    StopTime(f64),
}

/// Cumulative integrator counters (since creation; CVODE resets them on
/// [`Solver::reinit`]).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Stats {
    /// Internal steps taken.
    pub steps: i64,
    /// Right-hand side evaluations by the integrator.
    pub rhs_evals: i64,
    /// Right-hand side evaluations spent on difference-quotient Jacobians.
    pub lin_rhs_evals: i64,
    /// Jacobian evaluations (analytic or difference-quotient).
    pub jac_evals: i64,
    /// Linear solver setups (factorisations).
    pub lin_setups: i64,
    /// Local error test failures.
    pub err_test_fails: i64,
    /// Nonlinear (Newton) iterations.
    pub nonlin_iters: i64,
    /// Nonlinear convergence failures.
    pub nonlin_conv_fails: i64,
    /// Root function evaluations.
    pub root_evals: i64,
}

/// Everything that can go wrong while creating or running a [`Solver`].
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CvodeError {
    /// A CVODE routine returned a failure flag.
    // Times at fixed significant digits: `{t}` printed 1e-300 with 300 decimals.
    #[error(
        "{routine} failed with {name} ({flag}) at t = {t:.6e}: {message} (likely cause: {cause})"
    )]
    Solver {
        /// The SUNDIALS routine that failed, e.g. `"CVode"`.
        routine: &'static str,
        /// The numeric flag it returned.
        flag: i32,
        /// The flag's name, e.g. `"CV_TOO_MUCH_WORK"`.
        name: &'static str,
        /// The time the integrator had reached.
        t: f64,
        /// The message SUNDIALS' error handler produced (may be empty).
        message: String,
        /// A short plain-English likely cause.
        cause: &'static str,
    },
    /// A user callback reported [`RhsError::Fatal`] or panicked.
    #[error("model callback failed at t = {t:.6e}: {message}")]
    Callback {
        /// The time argument of the failing callback.
        t: f64,
        /// The fatal error's message or the panic message.
        message: String,
    },
    /// An argument was rejected before calling into SUNDIALS.
    #[error("invalid input: {0}")]
    InvalidInput(String),
    /// SUNDIALS could not allocate the named object.
    #[error("SUNDIALS could not allocate {0}")]
    Allocation(&'static str),
}

// ---------------------------------------------------------------------------
// Flag names and likely causes
// ---------------------------------------------------------------------------

/// Which family of return flags a routine uses: the CVODE core (`CV_*`) or the
/// CVODE linear solver interface (`CVLS_*`), whose numbers overlap.
#[derive(Clone, Copy)]
enum Family {
    Cv,
    Ls,
}

fn flag_name(family: Family, flag: c_int) -> &'static str {
    match family {
        Family::Cv => match flag {
            sys::CV_TOO_MUCH_WORK => "CV_TOO_MUCH_WORK",
            sys::CV_TOO_MUCH_ACC => "CV_TOO_MUCH_ACC",
            sys::CV_ERR_FAILURE => "CV_ERR_FAILURE",
            sys::CV_CONV_FAILURE => "CV_CONV_FAILURE",
            sys::CV_LINIT_FAIL => "CV_LINIT_FAIL",
            sys::CV_LSETUP_FAIL => "CV_LSETUP_FAIL",
            sys::CV_LSOLVE_FAIL => "CV_LSOLVE_FAIL",
            sys::CV_RHSFUNC_FAIL => "CV_RHSFUNC_FAIL",
            sys::CV_FIRST_RHSFUNC_ERR => "CV_FIRST_RHSFUNC_ERR",
            sys::CV_REPTD_RHSFUNC_ERR => "CV_REPTD_RHSFUNC_ERR",
            sys::CV_UNREC_RHSFUNC_ERR => "CV_UNREC_RHSFUNC_ERR",
            sys::CV_RTFUNC_FAIL => "CV_RTFUNC_FAIL",
            sys::CV_NLS_INIT_FAIL => "CV_NLS_INIT_FAIL",
            sys::CV_NLS_SETUP_FAIL => "CV_NLS_SETUP_FAIL",
            sys::CV_CONSTR_FAIL => "CV_CONSTR_FAIL",
            sys::CV_NLS_FAIL => "CV_NLS_FAIL",
            sys::CV_MEM_FAIL => "CV_MEM_FAIL",
            sys::CV_MEM_NULL => "CV_MEM_NULL",
            sys::CV_ILL_INPUT => "CV_ILL_INPUT",
            sys::CV_NO_MALLOC => "CV_NO_MALLOC",
            sys::CV_BAD_K => "CV_BAD_K",
            sys::CV_BAD_T => "CV_BAD_T",
            sys::CV_BAD_DKY => "CV_BAD_DKY",
            sys::CV_TOO_CLOSE => "CV_TOO_CLOSE",
            sys::CV_VECTOROP_ERR => "CV_VECTOROP_ERR",
            sys::CV_CONTEXT_ERR => "CV_CONTEXT_ERR",
            sys::CV_UNRECOGNIZED_ERR => "CV_UNRECOGNIZED_ERR",
            _ => "CV_UNKNOWN_FLAG",
        },
        Family::Ls => match flag {
            -1 => "CVLS_MEM_NULL",
            -2 => "CVLS_LMEM_NULL",
            -3 => "CVLS_ILL_INPUT",
            -4 => "CVLS_MEM_FAIL",
            -5 => "CVLS_PMEM_NULL",
            -6 => "CVLS_JACFUNC_UNRECVR",
            -7 => "CVLS_JACFUNC_RECVR",
            -8 => "CVLS_SUNMAT_FAIL",
            -9 => "CVLS_SUNLS_FAIL",
            _ => "CVLS_UNKNOWN_FLAG",
        },
    }
}

impl CvodeError {
    /// What went wrong, in plain words and without SUNDIALS' own message or
    /// flag (those are for [`detail`](CvodeError::detail)): what a user
    /// reads first.
    pub fn plain(&self) -> String {
        match self {
            CvodeError::Solver { name, .. } => match *name {
                "CV_TOO_MUCH_WORK" => {
                    "it used up its step limit before reaching the next output".to_string()
                }
                "CV_TOO_MUCH_ACC" => {
                    "the accuracy asked is finer than the machine's arithmetic allows".to_string()
                }
                "CV_ERR_FAILURE" => {
                    "its error estimate stayed above the tolerances even at the smallest steps"
                        .to_string()
                }
                "CV_CONV_FAILURE" => "its Newton iteration kept failing to converge".to_string(),
                "CV_RHSFUNC_FAIL"
                | "CV_FIRST_RHSFUNC_ERR"
                | "CV_REPTD_RHSFUNC_ERR"
                | "CV_UNREC_RHSFUNC_ERR" => {
                    "the model's equations gave no finite value there".to_string()
                }
                _ => "the integrator stopped with an internal failure".to_string(),
            },
            CvodeError::Callback { message, .. } => {
                format!("the model's equations failed: {message}")
            }
            CvodeError::InvalidInput(message) => format!("it was given {message}"),
            CvodeError::Allocation(what) => format!("there was no memory for {what}"),
        }
    }

    /// SUNDIALS' own report (routine, flag and message), for a developer or
    /// a bug report; the likely cause is left to the caller's help line.
    pub fn detail(&self) -> String {
        match self {
            CvodeError::Solver {
                routine,
                flag,
                name,
                t,
                message,
                ..
            } => format!("{routine} returned {name} ({flag}) at t = {t:.6e}: {message}"),
            other => other.to_string(),
        }
    }
}

fn likely_cause(name: &str) -> &'static str {
    match name {
        "CV_TOO_MUCH_WORK" => {
            "the solver reached its step limit before the output time: the model is very stiff or chatters (a clutch locking and slipping in turn), or the largest step allowed is far too small for the horizon"
        }
        "CV_TOO_MUCH_ACC" => {
            "the requested accuracy is finer than machine precision allows; loosen rtol/atol"
        }
        "CV_ERR_FAILURE" => {
            "the model changes abruptly there (a switch the run does not stop at) or one state is far stiffer than the rest; try a slightly different `simulate.rtol` or a smaller `simulate.max_step`, and report the case with its file"
        }
        "CV_CONV_FAILURE" => {
            "the Newton iteration kept failing to converge: the right-hand side jumps (a switch that no event stops at) or changes too fast for the tolerances; try tighter rtol/atol or a smaller largest step"
        }
        "CV_LSETUP_FAIL" => {
            "the linear solver setup failed: the Jacobian callback failed or the Newton matrix is singular"
        }
        "CV_LSOLVE_FAIL" => "the linear solve failed unrecoverably",
        "CV_LINIT_FAIL" => "the linear solver could not be initialised",
        "CV_RHSFUNC_FAIL" => "the right-hand side failed unrecoverably",
        "CV_FIRST_RHSFUNC_ERR" => {
            "the right-hand side failed recoverably at the very first call, so no smaller step can help; check the initial state"
        }
        "CV_REPTD_RHSFUNC_ERR" => {
            "the right-hand side kept reporting recoverable errors even after step reductions"
        }
        "CV_UNREC_RHSFUNC_ERR" => {
            "the right-hand side reported a recoverable error that could not be recovered from"
        }
        "CV_RTFUNC_FAIL" => "a root function failed",
        "CV_ILL_INPUT" | "CVLS_ILL_INPUT" => {
            "an argument was out of range, e.g. an output time behind the current time or beyond the stop time, or a zero error weight"
        }
        "CV_BAD_T" => {
            "the time is outside the last step taken; the interpolant is only valid there"
        }
        "CV_BAD_K" => "the derivative order is larger than the current method order",
        "CV_TOO_CLOSE" => "the output time is too close to the initial time to start",
        "CV_MEM_FAIL" | "CVLS_MEM_FAIL" => "out of memory",
        "CV_MEM_NULL" | "CVLS_MEM_NULL" | "CVLS_LMEM_NULL" => {
            "internal error: CVODE memory missing"
        }
        "CVLS_JACFUNC_UNRECVR" | "CVLS_JACFUNC_RECVR" => "the Jacobian callback failed",
        "CVLS_SUNMAT_FAIL" | "CVLS_SUNLS_FAIL" => {
            "the matrix or linear solver rejected the operation"
        }
        _ => "unexpected SUNDIALS failure",
    }
}

// ---------------------------------------------------------------------------
// Data shared with the C callbacks
// ---------------------------------------------------------------------------

/// Messages recorded by the SUNDIALS error handler since the last C call.
#[derive(Default)]
struct ErrorLog {
    messages: Vec<String>,
}

/// The `user_data` handed to CVODE: the system plus what the trampolines need
/// to report failures back to Rust.
struct UserData<S> {
    system: S,
    n: usize,
    n_roots: usize,
    /// Set by a trampoline when the callback returned `Fatal` or panicked, so
    /// that `step_to` can report the real reason instead of CVODE's flag.
    failure: Option<(f64, String)>,
    /// Copy of `y` used only if CVODE ever passes the same vector as input and
    /// output, so that the callback never sees aliasing `&` and `&mut` slices.
    y_copy: Vec<f64>,
    /// The last Jacobian, for [`LinearSolver::Band`]'s Newton-matrix updates
    /// (`None` for the other solvers, which use CVODE's own copy).
    saved_jacobian: Option<SavedJacobian>,
}

impl<S> UserData<S> {
    /// Converts the outcome of a user callback into CVODE's return convention
    /// (0 success, 1 recoverable, -1 fatal), recording fatal messages.
    fn finish(&mut self, t: f64, outcome: std::thread::Result<Result<(), RhsError>>) -> c_int {
        match outcome {
            Ok(Ok(())) => 0,
            Ok(Err(RhsError::Recoverable)) => 1,
            Ok(Err(RhsError::Fatal(message))) => {
                self.failure.get_or_insert((t, message));
                -1
            }
            Err(payload) => {
                let message = panic_message(payload.as_ref());
                self.failure.get_or_insert((t, format!("panic: {message}")));
                -1
            }
        }
    }
}

fn panic_message(payload: &(dyn std::any::Any + Send)) -> String {
    if let Some(s) = payload.downcast_ref::<&str>() {
        (*s).to_string()
    } else if let Some(s) = payload.downcast_ref::<String>() {
        s.clone()
    } else {
        "unknown panic payload".to_string()
    }
}

/// Copies a C string owned by SUNDIALS into a Rust `String`.
///
/// # Safety
/// `p` must be null or point to a NUL-terminated string valid for the call.
unsafe fn c_string(p: *const c_char) -> Option<String> {
    if p.is_null() {
        None
    } else {
        // SAFETY: the caller guarantees `p` is a valid NUL-terminated string.
        Some(unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned())
    }
}

// ---------------------------------------------------------------------------
// Trampolines (C -> Rust)
// ---------------------------------------------------------------------------

/// Error handler pushed on the context's handler stack in place of SUNDIALS'
/// default, which would print to stderr.
unsafe extern "C" fn error_handler(
    _line: c_int,
    func: *const c_char,
    _file: *const c_char,
    msg: *const c_char,
    err_code: sys::SUNErrCode,
    err_user_data: *mut c_void,
    _sunctx: sys::SUNContext,
) {
    // Nothing here may unwind into C, so the whole body is guarded.
    let _ = catch_unwind(AssertUnwindSafe(|| {
        if err_user_data.is_null() {
            return;
        }
        // SAFETY: `err_user_data` is the `ErrorLog` pointer registered in
        // `Solver::new`; it stays valid until after `SUNContext_Free`, and no
        // Rust reference to it is alive while SUNDIALS code runs.
        let log = unsafe { &mut *(err_user_data as *mut ErrorLog) };
        // SAFETY: SUNDIALS passes NUL-terminated strings (or null) valid for the
        // duration of the call; `SUNGetErrMsg` returns a static string.
        let text = unsafe { c_string(msg) }
            .or_else(|| unsafe { c_string(sys::SUNGetErrMsg(err_code)) })
            .unwrap_or_default();
        // SAFETY: as above.
        let func = unsafe { c_string(func) }.unwrap_or_default();
        let entry = if func.is_empty() {
            text
        } else {
            format!("{func}: {text}")
        };
        // The log is bounded so that a pathological loop of errors cannot grow
        // memory without limit.
        if log.messages.len() < 16 {
            log.messages.push(entry);
        }
    }));
}

/// Returns the data pointer of a serial `N_Vector`.
///
/// # Safety
/// `v` must be a valid serial `N_Vector`.
unsafe fn nv_data(v: sys::N_Vector) -> *mut f64 {
    // SAFETY: guaranteed by the caller.
    unsafe { sys::N_VGetArrayPointer(v) }
}

unsafe extern "C" fn rhs_trampoline<S: OdeSystem>(
    t: sys::sunrealtype,
    y: sys::N_Vector,
    ydot: sys::N_Vector,
    user_data: *mut c_void,
) -> c_int {
    // SAFETY: `user_data` is the `UserData<S>` registered with
    // `CVodeSetUserData`; it outlives the CVODE memory, CVODE calls one callback
    // at a time, and the `Solver` holds no reference to it while inside `CVode`
    // (the call is made through `&mut self`).
    let data = unsafe { &mut *(user_data as *mut UserData<S>) };
    let n = data.n;
    // SAFETY: CVODE passes valid serial vectors of length `n` (created from our
    // `N_VNew_Serial` template).
    let (y_ptr, ydot_ptr) = unsafe { (nv_data(y), nv_data(ydot)) };
    if y_ptr.is_null() || ydot_ptr.is_null() {
        data.failure
            .get_or_insert((t, "CVODE passed a vector without data".into()));
        return -1;
    }
    let UserData { system, y_copy, .. } = data;
    let aliased = ptr::eq(y_ptr, ydot_ptr);
    if aliased {
        // The same storage must not be seen as both `&` and `&mut`, so the
        // input is copied before the output buffer is cleared.
        y_copy.clear();
        // SAFETY: `y_ptr` points to `n` initialised f64 values (the state), and
        // the temporary slice ends before the buffer is written.
        y_copy.extend_from_slice(unsafe { std::slice::from_raw_parts(y_ptr, n) });
    }
    // SAFETY: `ydot_ptr` points to `n` writable f64 values owned by CVODE for
    // the duration of this call. CVODE may hand over freshly allocated,
    // uninitialised storage, and a Rust slice must only cover initialised
    // values, so it is zeroed first (all-zero bits are 0.0).
    unsafe { ptr::write_bytes(ydot_ptr, 0, n) };
    let outcome = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: `ydot_ptr` now points to `n` initialised values that nothing
        // else references during the callback.
        let ydot = unsafe { std::slice::from_raw_parts_mut(ydot_ptr, n) };
        let y: &[f64] = if aliased {
            y_copy
        } else {
            // SAFETY: `y_ptr` points to `n` initialised f64 values that do not
            // overlap `ydot` (distinct serial vectors never share storage).
            unsafe { std::slice::from_raw_parts(y_ptr, n) }
        };
        system.rhs(t, y, ydot)
    }));
    data.finish(t, outcome)
}

unsafe extern "C" fn root_trampoline<S: OdeSystem>(
    t: sys::sunrealtype,
    y: sys::N_Vector,
    gout: *mut sys::sunrealtype,
    user_data: *mut c_void,
) -> c_int {
    // SAFETY: see `rhs_trampoline`.
    let data = unsafe { &mut *(user_data as *mut UserData<S>) };
    let (n, n_roots) = (data.n, data.n_roots);
    // SAFETY: CVODE passes a valid serial vector of length `n`.
    let y_ptr = unsafe { nv_data(y) };
    if y_ptr.is_null() || gout.is_null() {
        data.failure
            .get_or_insert((t, "CVODE passed a null root buffer".into()));
        return -1;
    }
    // SAFETY: `gout` is CVODE's array of `nrtfn == n_roots` writable values.
    // It may be uninitialised, and a Rust slice must only cover initialised
    // values, so it is zeroed first (all-zero bits are 0.0).
    unsafe { ptr::write_bytes(gout, 0, n_roots) };
    let system = &mut data.system;
    let outcome = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: `y_ptr` points to `n` initialised values; `gout` is CVODE's
        // separate array of `n_roots` values, so the two slices do not overlap.
        let (y, g) = unsafe {
            (
                std::slice::from_raw_parts(y_ptr as *const f64, n),
                std::slice::from_raw_parts_mut(gout, n_roots),
            )
        };
        system.roots(t, y, g)
    }));
    data.finish(t, outcome)
}

unsafe extern "C" fn jac_trampoline<S: OdeSystem>(
    t: sys::sunrealtype,
    y: sys::N_Vector,
    fy: sys::N_Vector,
    jac: sys::SUNMatrix,
    user_data: *mut c_void,
    _tmp1: sys::N_Vector,
    _tmp2: sys::N_Vector,
    _tmp3: sys::N_Vector,
) -> c_int {
    // SAFETY: see `rhs_trampoline`.
    let data = unsafe { &mut *(user_data as *mut UserData<S>) };
    let n = data.n;
    // SAFETY: CVODE passes valid serial vectors of length `n`.
    let (y_ptr, fy_ptr) = unsafe { (nv_data(y), nv_data(fy)) };
    if y_ptr.is_null() || fy_ptr.is_null() || jac.is_null() {
        data.failure
            .get_or_insert((t, "CVODE passed a null Jacobian argument".into()));
        return -1;
    }
    // SAFETY: `jac` is the dense or band matrix we attached with
    // `CVodeSetLinearSolver`; the accessors only read its content struct.
    let (mat_ptr, mat_len, layout) = unsafe {
        match sys::SUNMatGetID(jac) {
            sys::SUNMatrix_ID_SUNMATRIX_BAND => (
                sys::SUNBandMatrix_Data(jac),
                sys::SUNBandMatrix_LData(jac),
                Layout::Band {
                    upper: sys::SUNBandMatrix_UpperBandwidth(jac) as usize,
                    lower: sys::SUNBandMatrix_LowerBandwidth(jac) as usize,
                    stored_upper: sys::SUNBandMatrix_StoredUpperBandwidth(jac) as usize,
                    ldim: sys::SUNBandMatrix_LDim(jac) as usize,
                },
            ),
            _ => (
                sys::SUNDenseMatrix_Data(jac),
                sys::SUNDenseMatrix_LData(jac),
                Layout::Dense,
            ),
        }
    };
    if mat_ptr.is_null() || mat_len < 0 {
        data.failure
            .get_or_insert((t, "CVODE passed a Jacobian without data".into()));
        return -1;
    }
    let system = &mut data.system;
    let outcome = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: `y` and `fy` are distinct CVODE vectors of length `n`, read
        // only; the matrix data is a separate allocation of `mat_len` values
        // that CVODE lets us write during this call. Every index computed by
        // `JacobianMut` is bounds-checked against `mat_len` by the slice.
        let (y, fy, storage) = unsafe {
            (
                std::slice::from_raw_parts(y_ptr as *const f64, n),
                std::slice::from_raw_parts(fy_ptr as *const f64, n),
                std::slice::from_raw_parts_mut(mat_ptr, mat_len as usize),
            )
        };
        let mut view = JacobianMut {
            data: storage,
            n,
            layout,
        };
        system.jacobian(t, y, fy, &mut view)
    }));
    data.finish(t, outcome)
}

// ---------------------------------------------------------------------------
// Solver
// ---------------------------------------------------------------------------

/// A CVODE (BDF) integrator that owns its [`OdeSystem`] and all SUNDIALS objects.
///
/// The solver is `Send` when `S` is: SUNDIALS keeps no global or thread-local
/// state, so moving all of a context's objects to another thread together is
/// safe. It is not `Sync`, because a `SUNContext` must not be used from two
/// threads at once.
pub struct Solver<S: OdeSystem> {
    ctx: sys::SUNContext,
    mem: *mut c_void,
    y: sys::N_Vector,
    scratch: sys::N_Vector,
    matrix: sys::SUNMatrix,
    lin_solver: sys::SUNLinearSolver,
    /// Content of `lin_solver` for [`LinearSolver::Band`] (null otherwise);
    /// heap-allocated (via `Box::into_raw`) so that its address, held by
    /// SUNDIALS, is stable; freed after the linear solver.
    band_solver: *mut BandSolver,
    /// Heap-allocated (via `Box::into_raw`) so that its address, registered as
    /// CVODE user data, is stable and no `Box` uniqueness is asserted while C
    /// holds the pointer.
    user: *mut UserData<S>,
    /// Heap-allocated for the same reason; registered with the error handler.
    errlog: *mut ErrorLog,
    n: usize,
    n_roots: usize,
    t: f64,
    linear_solver: LinearSolver,
    /// The stop time CVODE holds (`set_stop_time`), until it is reached or
    /// cleared: [`Solver::step_past`] needs it to make CVODE's one-step mode
    /// return at it.
    stop_time: Option<f64>,
    /// [`Options::max_steps`], which [`Solver::step_past`] enforces itself
    /// (CVODE's own budget counts steps per call, and it takes one per call).
    max_steps: i64,
}

// SAFETY: all SUNDIALS objects reachable from the solver belong to its own
// context, SUNDIALS (serial build, no OpenMP/pthreads vectors) has no global or
// thread-local mutable state, and the raw pointers are never shared outside the
// solver; so transferring the whole solver to another thread is sound when the
// system itself may be transferred. `Sync` is deliberately not implemented.
unsafe impl<S: OdeSystem + Send> Send for Solver<S> {}

impl<S: OdeSystem> fmt::Debug for Solver<S> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Solver")
            .field("n", &self.n)
            .field("n_roots", &self.n_roots)
            .field("t", &self.t)
            .field("linear_solver", &self.linear_solver)
            .finish_non_exhaustive()
    }
}

fn invalid<T>(msg: impl Into<String>) -> Result<T, CvodeError> {
    Err(CvodeError::InvalidInput(msg.into()))
}

fn check_state(what: &str, y: &[f64], n: usize) -> Result<(), CvodeError> {
    if y.len() != n {
        return invalid(format!(
            "{what} has length {}, but the system has {n} components",
            y.len()
        ));
    }
    if let Some(i) = y.iter().position(|v| !v.is_finite()) {
        return invalid(format!("{what}[{i}] = {} is not finite", y[i]));
    }
    Ok(())
}

fn validate_options(options: &Options, n: usize) -> Result<(), CvodeError> {
    let rtol = options.rtol;
    if !rtol.is_finite() || rtol < 0.0 {
        return invalid(format!("rtol = {rtol} must be finite and >= 0"));
    }
    let atol: &[f64] = match &options.atol {
        Tolerance::Scalar(a) => std::slice::from_ref(a),
        Tolerance::Vector(v) => {
            if v.len() != n {
                return invalid(format!(
                    "atol has length {}, but the system has {n} components",
                    v.len()
                ));
            }
            v
        }
    };
    for (i, &a) in atol.iter().enumerate() {
        if !a.is_finite() || a < 0.0 {
            return invalid(format!("atol[{i}] = {a} must be finite and >= 0"));
        }
        // A zero weight denominator would make CVODE fail on the first step
        // with a less helpful message.
        if a == 0.0 && rtol == 0.0 {
            return invalid(format!("atol[{i}] and rtol are both zero"));
        }
    }
    if let LinearSolver::Band { upper, lower } | LinearSolver::SundialsBand { upper, lower } =
        options.linear_solver
    {
        if upper >= n || lower >= n {
            return invalid(format!(
                "band widths (upper {upper}, lower {lower}) must be less than n = {n}"
            ));
        }
    }
    if options.max_steps <= 0 {
        return invalid(format!("max_steps = {} must be > 0", options.max_steps));
    }
    if c_long::try_from(options.max_steps).is_err() {
        return invalid(format!("max_steps = {} is too large", options.max_steps));
    }
    if !options.max_step.is_finite() || options.max_step < 0.0 {
        return invalid(format!(
            "max_step = {} must be finite and >= 0 (0 = unlimited)",
            options.max_step
        ));
    }
    if !options.init_step.is_finite() {
        return invalid(format!("init_step = {} must be finite", options.init_step));
    }
    if let Some(q) = options.max_order {
        if !(1..=5).contains(&q) {
            return invalid(format!("max_order = {q} must be in 1..=5 for BDF"));
        }
    }
    if let Some(c) = options.nonlinear_convergence_coefficient {
        if !c.is_finite() || c <= 0.0 {
            return invalid(format!(
                "nonlinear_convergence_coefficient = {c} must be finite and > 0"
            ));
        }
    }
    Ok(())
}

impl<S: OdeSystem> Solver<S> {
    /// Creates a BDF integrator for `system` starting at `(t0, y0)`.
    pub fn new(system: S, t0: f64, y0: &[f64], options: Options) -> Result<Self, CvodeError> {
        let n = system.len();
        if n == 0 {
            return invalid("the system has no components");
        }
        if !t0.is_finite() {
            return invalid(format!("t0 = {t0} is not finite"));
        }
        check_state("y0", y0, n)?;
        validate_options(&options, n)?;
        let n_roots = system.num_roots();
        let n_roots_c = match c_int::try_from(n_roots) {
            Ok(v) => v,
            Err(_) => return invalid(format!("{n_roots} root functions are too many")),
        };
        let n_c = match sys::sunindextype::try_from(n) {
            Ok(v) => v,
            Err(_) => return invalid(format!("n = {n} is too large")),
        };
        let has_jacobian = system.has_jacobian();

        // The solver is assembled with null handles first, so that an early
        // return below frees exactly what was created (Drop skips nulls).
        let mut solver = Solver {
            ctx: ptr::null_mut(),
            mem: ptr::null_mut(),
            y: ptr::null_mut(),
            scratch: ptr::null_mut(),
            matrix: ptr::null_mut(),
            lin_solver: ptr::null_mut(),
            band_solver: ptr::null_mut(),
            user: Box::into_raw(Box::new(UserData {
                system,
                n,
                n_roots,
                failure: None,
                y_copy: Vec::with_capacity(n),
                saved_jacobian: None,
            })),
            errlog: Box::into_raw(Box::<ErrorLog>::default()),
            n,
            n_roots,
            t: t0,
            linear_solver: options.linear_solver,
            stop_time: None,
            max_steps: options.max_steps,
        };
        solver.init_c(t0, y0, n_c, n_roots_c, has_jacobian, &options)?;
        Ok(solver)
    }

    /// Creates and configures all SUNDIALS objects (called once from `new`).
    fn init_c(
        &mut self,
        t0: f64,
        y0: &[f64],
        n_c: sys::sunindextype,
        n_roots_c: c_int,
        has_jacobian: bool,
        options: &Options,
    ) -> Result<(), CvodeError> {
        // SAFETY: `SUNContext_Create` writes a new context into `self.ctx`; with
        // MPI disabled the communicator must be `SUN_COMM_NULL`.
        let rc = unsafe { sys::SUNContext_Create(sys::SUN_COMM_NULL, &mut self.ctx) };
        if rc != 0 || self.ctx.is_null() {
            self.ctx = ptr::null_mut();
            return Err(CvodeError::Allocation("SUNContext"));
        }
        // SAFETY: `self.ctx` is a valid context. The default handler, which
        // logs to stderr, is replaced by ours; its user data (`self.errlog`)
        // lives until after `SUNContext_Free`. The logger is removed so that
        // CVODE warnings are not printed either: with this build's logging
        // level (warnings and errors only) SUNDIALS checks the logger for null
        // before every use (`SUNLogger_QueueMsg` returns an error code).
        unsafe {
            if sys::SUNContext_ClearErrHandlers(self.ctx) != 0
                || sys::SUNContext_PushErrHandler(
                    self.ctx,
                    Some(error_handler),
                    self.errlog as *mut c_void,
                ) != 0
                || sys::SUNContext_SetLogger(self.ctx, ptr::null_mut()) != 0
            {
                return Err(CvodeError::Allocation("SUNDIALS error handler"));
            }
        }

        // SAFETY: `self.ctx` is valid; the returned vectors are owned by `self`.
        unsafe {
            self.y = sys::N_VNew_Serial(n_c, self.ctx);
            if self.y.is_null() {
                return Err(CvodeError::Allocation("state N_Vector"));
            }
            self.scratch = sys::N_VNew_Serial(n_c, self.ctx);
            if self.scratch.is_null() {
                return Err(CvodeError::Allocation("scratch N_Vector"));
            }
        }
        self.y_mut_slice().copy_from_slice(y0);

        // SAFETY: `self.ctx` is valid; the memory block is owned by `self`.
        self.mem = unsafe { sys::CVodeCreate(sys::CV_BDF, self.ctx) };
        if self.mem.is_null() {
            return Err(CvodeError::Allocation("CVODE memory"));
        }
        // SAFETY: `self.mem` and `self.y` are valid; CVODE copies `y` into its
        // own history array.
        let rc = unsafe { sys::CVodeInit(self.mem, Some(rhs_trampoline::<S>), t0, self.y) };
        self.check("CVodeInit", rc, Family::Cv)?;

        match &options.atol {
            Tolerance::Scalar(a) => {
                // SAFETY: `self.mem` is valid.
                let rc = unsafe { sys::CVodeSStolerances(self.mem, options.rtol, *a) };
                self.check("CVodeSStolerances", rc, Family::Cv)?;
            }
            Tolerance::Vector(v) => {
                // SAFETY: `self.ctx` is valid. CVODE clones the absolute
                // tolerance vector, so the temporary is destroyed right after
                // the call whatever its outcome.
                let rc = unsafe {
                    let tmp = sys::N_VNew_Serial(n_c, self.ctx);
                    if tmp.is_null() {
                        return Err(CvodeError::Allocation("tolerance N_Vector"));
                    }
                    std::slice::from_raw_parts_mut(nv_data(tmp), self.n).copy_from_slice(v);
                    let rc = sys::CVodeSVtolerances(self.mem, options.rtol, tmp);
                    sys::N_VDestroy(tmp);
                    rc
                };
                self.check("CVodeSVtolerances", rc, Family::Cv)?;
            }
        }

        // SAFETY: `self.mem` is valid and `self.user` outlives it (freed in
        // Drop after `CVodeFree`).
        let rc = unsafe { sys::CVodeSetUserData(self.mem, self.user as *mut c_void) };
        self.check("CVodeSetUserData", rc, Family::Cv)?;

        // SAFETY: `self.ctx` and `self.y` are valid; matrix and solver are
        // owned by `self` and freed in Drop.
        unsafe {
            match options.linear_solver {
                LinearSolver::Dense => {
                    self.matrix = sys::SUNDenseMatrix(n_c, n_c, self.ctx);
                    if self.matrix.is_null() {
                        return Err(CvodeError::Allocation("dense SUNMatrix"));
                    }
                    self.lin_solver = sys::SUNLinSol_Dense(self.y, self.matrix, self.ctx);
                }
                LinearSolver::Band { upper, lower }
                | LinearSolver::SundialsBand { upper, lower } => {
                    // Bandwidths were checked to be < n, so they fit.
                    self.matrix = sys::SUNBandMatrix(
                        n_c,
                        upper as sys::sunindextype,
                        lower as sys::sunindextype,
                        self.ctx,
                    );
                    if self.matrix.is_null() {
                        return Err(CvodeError::Allocation("band SUNMatrix"));
                    }
                    if matches!(options.linear_solver, LinearSolver::Band { .. }) {
                        let shape = BandShape::new(self.n, upper, lower);
                        self.band_solver = Box::into_raw(Box::new(BandSolver::new(shape)));
                        self.lin_solver =
                            band_solver::new_linear_solver(self.ctx, self.band_solver);
                    } else {
                        self.lin_solver = sys::SUNLinSol_Band(self.y, self.matrix, self.ctx);
                    }
                }
            }
            if self.lin_solver.is_null() {
                return Err(CvodeError::Allocation("SUNLinearSolver"));
            }
        }
        // SAFETY: all three handles are valid and compatible (created above).
        let rc = unsafe { sys::CVodeSetLinearSolver(self.mem, self.lin_solver, self.matrix) };
        self.check("CVodeSetLinearSolver", rc, Family::Ls)?;
        if let (true, LinearSolver::Band { upper, lower }) = (has_jacobian, options.linear_solver) {
            // SAFETY: no CVODE call is in progress, so nothing else refers to
            // the user data.
            unsafe {
                (*self.user).saved_jacobian =
                    Some(SavedJacobian::new(BandShape::new(self.n, upper, lower)));
            }
            // SAFETY: `self.mem` is valid with a band matrix attached.
            let rc =
                unsafe { sys::CVodeSetLinSysFn(self.mem, Some(band_solver::linear_system::<S>)) };
            self.check("CVodeSetLinSysFn", rc, Family::Ls)?;
        } else if has_jacobian {
            // SAFETY: `self.mem` is valid with a linear solver attached.
            let rc = unsafe { sys::CVodeSetJacFn(self.mem, Some(jac_trampoline::<S>)) };
            self.check("CVodeSetJacFn", rc, Family::Ls)?;
        }

        // SAFETY (all calls in this block): `self.mem` is valid and the values
        // were validated in `validate_options`.
        unsafe {
            let rc = sys::CVodeSetMaxNumSteps(self.mem, options.max_steps as c_long);
            self.check("CVodeSetMaxNumSteps", rc, Family::Cv)?;
            let rc = sys::CVodeSetMaxStep(self.mem, options.max_step);
            self.check("CVodeSetMaxStep", rc, Family::Cv)?;
            let rc = sys::CVodeSetInitStep(self.mem, options.init_step);
            self.check("CVodeSetInitStep", rc, Family::Cv)?;
            if let Some(q) = options.max_order {
                let rc = sys::CVodeSetMaxOrd(self.mem, q);
                self.check("CVodeSetMaxOrd", rc, Family::Cv)?;
            }
            if let Some(c) = options.nonlinear_convergence_coefficient {
                let rc = sys::CVodeSetNonlinConvCoef(self.mem, c);
                self.check("CVodeSetNonlinConvCoef", rc, Family::Cv)?;
            }
            if n_roots_c > 0 {
                let rc = sys::CVodeRootInit(self.mem, n_roots_c, Some(root_trampoline::<S>));
                self.check("CVodeRootInit", rc, Family::Cv)?;
            }
        }
        Ok(())
    }

    fn y_mut_slice(&mut self) -> &mut [f64] {
        // SAFETY: `self.y` is a valid serial vector of length `n` owned by
        // `self`; `&mut self` guarantees no other reference to its data exists
        // and CVODE is not running.
        unsafe { std::slice::from_raw_parts_mut(nv_data(self.y), self.n) }
    }

    fn clear_logs(&mut self) {
        // SAFETY: both pointers are valid for the solver's lifetime and no
        // other reference exists while we hold `&mut self` outside C calls.
        unsafe {
            (*self.errlog).messages.clear();
            (*self.user).failure = None;
        }
    }

    fn take_message(&mut self) -> String {
        // SAFETY: see `clear_logs`.
        let log = unsafe { &mut *self.errlog };
        let message = log.messages.join("; ");
        log.messages.clear();
        message
    }

    fn take_callback_failure(&mut self) -> Option<CvodeError> {
        // SAFETY: see `clear_logs`.
        let failure = unsafe { (*self.user).failure.take() };
        failure.map(|(t, message)| CvodeError::Callback { t, message })
    }

    fn current_time(&self) -> f64 {
        let mut t = self.t;
        if !self.mem.is_null() {
            // SAFETY: `self.mem` is valid; the call only reads it. If CVODE has
            // not taken a step yet it reports an error and we keep `self.t`.
            let rc = unsafe { sys::CVodeGetCurrentTime(self.mem, &mut t) };
            if rc != 0 {
                t = self.t;
            }
        }
        t
    }

    fn solver_error(
        &mut self,
        routine: &'static str,
        flag: c_int,
        family: Family,
        t: f64,
    ) -> CvodeError {
        let name = flag_name(family, flag);
        CvodeError::Solver {
            routine,
            flag,
            name,
            t,
            message: self.take_message(),
            cause: likely_cause(name),
        }
    }

    fn check(
        &mut self,
        routine: &'static str,
        flag: c_int,
        family: Family,
    ) -> Result<(), CvodeError> {
        if flag < 0 {
            let t = self.current_time();
            Err(self.solver_error(routine, flag, family, t))
        } else {
            Ok(())
        }
    }

    /// Number of state components.
    pub fn len(&self) -> usize {
        self.n
    }

    /// Always false: a solver has at least one component.
    pub fn is_empty(&self) -> bool {
        false
    }

    /// Stops the integration exactly at `t_stop`: a later [`step_to`](Solver::step_to)
    /// beyond it returns [`Step::StopTime`]. CVODE will not step past `t_stop`,
    /// which is how a known discontinuity is approached. The stop time is
    /// cleared once reached and survives [`reinit`](Solver::reinit) otherwise.
    pub fn set_stop_time(&mut self, t_stop: f64) -> Result<(), CvodeError> {
        if !t_stop.is_finite() {
            return invalid(format!("stop time {t_stop} is not finite"));
        }
        self.clear_logs();
        // SAFETY: `self.mem` is valid.
        let rc = unsafe { sys::CVodeSetStopTime(self.mem, t_stop) };
        self.check("CVodeSetStopTime", rc, Family::Cv)?;
        self.stop_time = Some(t_stop);
        Ok(())
    }

    /// Removes a stop time set by [`set_stop_time`](Solver::set_stop_time).
    pub fn clear_stop_time(&mut self) -> Result<(), CvodeError> {
        self.clear_logs();
        // SAFETY: `self.mem` is valid.
        let rc = unsafe { sys::CVodeClearStopTime(self.mem) };
        self.check("CVodeClearStopTime", rc, Family::Cv)?;
        self.stop_time = None;
        Ok(())
    }

    /// Integrates to `t_out` (CVODE's `CV_NORMAL` mode, interpolating the
    /// solution at `t_out`), stopping early at a root or at the stop time.
    ///
    /// On error the state is the last successful step's solution and
    /// [`t`](Solver::t) its time.
    pub fn step_to(&mut self, t_out: f64) -> Result<Step, CvodeError> {
        if !t_out.is_finite() {
            return invalid(format!("output time {t_out} is not finite"));
        }
        let flag = self.call_cvode(t_out, sys::CV_NORMAL);
        self.step_outcome(flag)
    }

    /// Integrates until an internal step reaches or passes `t_out`, and
    /// returns at the end of that step without interpolating (CVODE's
    /// `CV_ONE_STEP` mode, called step after step): [`t`](Solver::t) may lie
    /// beyond `t_out`, and [`dky`](Solver::dky) gives the solution anywhere
    /// within the last step, so a caller with many output times interpolates
    /// them itself. Stops early at a root or at the stop time, as
    /// [`step_to`](Solver::step_to); a root is then bracketed by the step
    /// alone, where `step_to` also splits the step at `t_out`, so the two
    /// locate a root to within CVODE's root tolerance of each other but not
    /// always to the same bits, and a pair of sign changes within one step
    /// that `step_to`'s split would separate is not seen.
    ///
    /// The steps themselves are `step_to`'s: the first step after creation
    /// or [`reinit`](Solver::reinit) is sized from `t_out` as there, and
    /// [`Options::max_steps`] bounds the steps of one call. On error the
    /// state is the last successful step's solution.
    ///
    pub fn step_past(&mut self, t_out: f64) -> Result<Step, CvodeError> {
        if !t_out.is_finite() {
            return invalid(format!("output time {t_out} is not finite"));
        }
        let forward = t_out >= self.t;
        let mut steps = 0i64;
        loop {
            // After the first step CVODE reads `tout` only to decide whether
            // to return at the stop time (it does when `tout` is not before
            // it); before it, `tout` sizes the first step, as in `step_to`.
            let tout = match self.stop_time {
                Some(stop) if self.steps_since_init() > 0 => stop,
                _ => t_out,
            };
            let flag = self.call_cvode(tout, sys::CV_ONE_STEP);
            let step = self.step_outcome(flag)?;
            match step {
                Step::Reached(t) => {
                    // A step that ends exactly at the stop time without
                    // CVODE's stop-time return (after a root inside that
                    // step, one-step mode returns the step's end as such):
                    // the stop time is reached all the same.
                    if self.stop_time == Some(t) {
                        self.clear_stop_time()?;
                        return Ok(Step::StopTime(t));
                    }
                    if (forward && t >= t_out) || (!forward && t <= t_out) {
                        return Ok(step);
                    }
                }
                Step::StopTime(_) | Step::Root { .. } => return Ok(step),
            }
            steps += 1;
            if steps >= self.max_steps {
                let t = self.t;
                return Err(CvodeError::Solver {
                    routine: "CVode",
                    flag: sys::CV_TOO_MUCH_WORK,
                    name: "CV_TOO_MUCH_WORK",
                    t,
                    message: format!(
                        "at t = {t:.6e}, mxstep = {} steps taken before reaching tout = {t_out:.6e}",
                        self.max_steps
                    ),
                    cause: likely_cause("CV_TOO_MUCH_WORK"),
                });
            }
        }
    }

    /// Internal steps since creation or the last [`reinit`](Solver::reinit).
    fn steps_since_init(&self) -> i64 {
        let mut steps: c_long = 0;
        // SAFETY: `self.mem` is valid; the getter only reads a counter.
        let rc = unsafe { sys::CVodeGetNumSteps(self.mem, &mut steps) };
        if rc == 0 {
            steps as i64
        } else {
            0
        }
    }

    /// One call of `CVode` towards `tout` in mode `itask`; returns its flag
    /// and keeps [`t`](Solver::t) at the time it returned.
    fn call_cvode(&mut self, tout: f64, itask: c_int) -> c_int {
        self.clear_logs();
        let mut tret = self.t;
        // SAFETY: `self.mem` and `self.y` are valid; `&mut self` guarantees
        // no Rust reference into `y` or the user data is alive while CVODE runs
        // the callbacks.
        let flag = unsafe { sys::CVode(self.mem, tout, self.y, &mut tret, itask) };
        if tret.is_finite() {
            self.t = tret;
        }
        flag
    }

    /// What a `CVode` call's flag means for the caller.
    fn step_outcome(&mut self, flag: c_int) -> Result<Step, CvodeError> {
        if let Some(err) = self.take_callback_failure() {
            self.take_message();
            return Err(err);
        }
        match flag {
            sys::CV_ROOT_RETURN => {
                let mut roots: Vec<c_int> = vec![0; self.n_roots];
                // SAFETY: `roots` has room for `nrtfn` ints, as CVODE requires.
                let rc = unsafe { sys::CVodeGetRootInfo(self.mem, roots.as_mut_ptr()) };
                self.check("CVodeGetRootInfo", rc, Family::Cv)?;
                Ok(Step::Root { t: self.t, roots })
            }
            sys::CV_TSTOP_RETURN => {
                self.stop_time = None;
                Ok(Step::StopTime(self.t))
            }
            f if f >= 0 => Ok(Step::Reached(self.t)),
            f => {
                let t = self.t;
                Err(self.solver_error("CVode", f, Family::Cv, t))
            }
        }
    }

    /// Time of the last returned solution.
    pub fn t(&self) -> f64 {
        self.t
    }

    /// State at [`t`](Solver::t).
    pub fn y(&self) -> &[f64] {
        // SAFETY: `self.y` is a valid serial vector of length `n` owned by
        // `self`; CVODE writes it only during calls that take `&mut self`, so
        // the data cannot change while this borrow lives.
        unsafe { std::slice::from_raw_parts(nv_data(self.y) as *const f64, self.n) }
    }

    /// Writes the `k`-th derivative of CVODE's interpolating polynomial at `t`
    /// into `out` (`CVodeGetDky`). `t` must lie within the last internal step
    /// and `k` must not exceed the current order; `k = 1` gives `y'(t)`.
    pub fn dky(&mut self, t: f64, k: i32, out: &mut [f64]) -> Result<(), CvodeError> {
        if out.len() != self.n {
            return invalid(format!(
                "dky output has length {}, but the system has {} components",
                out.len(),
                self.n
            ));
        }
        if k < 0 {
            return invalid(format!("derivative order k = {k} must be >= 0"));
        }
        if !t.is_finite() {
            return invalid(format!("dky time {t} is not finite"));
        }
        self.clear_logs();
        // SAFETY: `self.mem` and `self.scratch` (length n) are valid.
        let rc = unsafe { sys::CVodeGetDky(self.mem, t, k, self.scratch) };
        self.check("CVodeGetDky", rc, Family::Cv)?;
        // SAFETY: `self.scratch` is a valid serial vector of length `n` owned
        // by `self` and not otherwise borrowed.
        let src =
            unsafe { std::slice::from_raw_parts(nv_data(self.scratch) as *const f64, self.n) };
        out.copy_from_slice(src);
        Ok(())
    }

    /// Restarts the integration at `(t0, y0)`, e.g. after a discontinuity,
    /// keeping tolerances, linear solver, Jacobian and root functions
    /// (`CVodeReInit`). Counters in [`stats`](Solver::stats) restart from zero.
    pub fn reinit(&mut self, t0: f64, y0: &[f64]) -> Result<(), CvodeError> {
        if !t0.is_finite() {
            return invalid(format!("t0 = {t0} is not finite"));
        }
        check_state("y0", y0, self.n)?;
        self.clear_logs();
        self.y_mut_slice().copy_from_slice(y0);
        // SAFETY: `self.mem` and `self.y` are valid; CVODE copies `y`.
        let rc = unsafe { sys::CVodeReInit(self.mem, t0, self.y) };
        self.check("CVodeReInit", rc, Family::Cv)?;
        self.t = t0;
        Ok(())
    }

    /// The system being integrated.
    pub fn system(&self) -> &S {
        // SAFETY: `self.user` is valid until Drop; CVODE only touches it during
        // `&mut self` calls, so a shared borrow tied to `&self` cannot alias a
        // mutable one.
        unsafe { &(*self.user).system }
    }

    /// Mutable access to the system, e.g. to change a parameter between
    /// steps (follow with [`reinit`](Solver::reinit) if that makes `f`
    /// discontinuous).
    pub fn system_mut(&mut self) -> &mut S {
        // SAFETY: as for `system`, with exclusivity from `&mut self`.
        unsafe { &mut (*self.user).system }
    }

    /// Integrator counters.
    pub fn stats(&self) -> Stats {
        type Getter = unsafe extern "C" fn(*mut c_void, *mut c_long) -> c_int;
        let get = |f: Getter| -> i64 {
            let mut v: c_long = 0;
            // SAFETY: `self.mem` is valid with a linear solver attached, and
            // the getters only read counters from it into `v`.
            let rc = unsafe { f(self.mem, &mut v) };
            if rc == 0 {
                v as i64
            } else {
                0
            }
        };
        Stats {
            steps: get(sys::CVodeGetNumSteps),
            rhs_evals: get(sys::CVodeGetNumRhsEvals),
            lin_rhs_evals: get(sys::CVodeGetNumLinRhsEvals),
            jac_evals: get(sys::CVodeGetNumJacEvals),
            lin_setups: get(sys::CVodeGetNumLinSolvSetups),
            err_test_fails: get(sys::CVodeGetNumErrTestFails),
            nonlin_iters: get(sys::CVodeGetNumNonlinSolvIters),
            nonlin_conv_fails: get(sys::CVodeGetNumNonlinSolvConvFails),
            root_evals: get(sys::CVodeGetNumGEvals),
        }
    }

    /// Frees all SUNDIALS objects and returns the system.
    pub fn into_system(mut self) -> S {
        self.free_c();
        let user = std::mem::replace(&mut self.user, ptr::null_mut());
        // SAFETY: `user` came from `Box::into_raw` in `new` and, with CVODE
        // freed and the field nulled, nothing else refers to it; Drop will skip it.
        let user = unsafe { Box::from_raw(user) };
        user.system
    }

    /// Frees the SUNDIALS objects in the required order; idempotent.
    fn free_c(&mut self) {
        // SAFETY: each handle is either null (skipped) or a valid object created
        // in `init_c` and owned solely by `self`; each is nulled after freeing.
        // CVODE memory refers to the linear solver, matrix and vectors, so it
        // goes first; the context goes last because every object refers to it.
        unsafe {
            if !self.mem.is_null() {
                sys::CVodeFree(&mut self.mem);
                self.mem = ptr::null_mut();
            }
            if !self.lin_solver.is_null() {
                sys::SUNLinSolFree(self.lin_solver);
                self.lin_solver = ptr::null_mut();
            }
            if !self.matrix.is_null() {
                sys::SUNMatDestroy(self.matrix);
                self.matrix = ptr::null_mut();
            }
            if !self.scratch.is_null() {
                sys::N_VDestroy(self.scratch);
                self.scratch = ptr::null_mut();
            }
            if !self.y.is_null() {
                sys::N_VDestroy(self.y);
                self.y = ptr::null_mut();
            }
            if !self.ctx.is_null() {
                sys::SUNContext_Free(&mut self.ctx);
                self.ctx = ptr::null_mut();
            }
        }
    }
}

impl<S: OdeSystem> Drop for Solver<S> {
    fn drop(&mut self) {
        self.free_c();
        // SAFETY: the pointers came from `Box::into_raw` (or were nulled by
        // `into_system`), and after `free_c` no C object refers to them.
        unsafe {
            if !self.band_solver.is_null() {
                drop(Box::from_raw(self.band_solver));
                self.band_solver = ptr::null_mut();
            }
            if !self.user.is_null() {
                drop(Box::from_raw(self.user));
                self.user = ptr::null_mut();
            }
            if !self.errlog.is_null() {
                drop(Box::from_raw(self.errlog));
                self.errlog = ptr::null_mut();
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn band_indexing_matches_sundials_layout() {
        // n = 4, upper 1, lower 2: ldim 4, column j starts at 4j, diagonal at +1.
        let mut buf = vec![0.0; JacobianMut::band_buffer_len(4, 1, 2)];
        let mut j = JacobianMut::from_band(&mut buf, 4, 1, 2);
        assert!(j.in_band(0, 1));
        assert!(!j.in_band(0, 2));
        assert!(j.in_band(3, 1));
        assert!(!j.in_band(3, 0));
        j.set(2, 1, 7.0);
        assert_eq!(j.get(2, 1), 7.0);
        assert_eq!(j.get(0, 3), 0.0);
        // Column 1 starts at 4; the diagonal is at offset 1; row 2 is one below.
        assert_eq!(buf[4 + 1 + 1], 7.0);
    }

    #[test]
    #[should_panic(expected = "outside")]
    fn band_set_outside_panics() {
        let mut buf = vec![0.0; JacobianMut::band_buffer_len(3, 0, 0)];
        let mut j = JacobianMut::from_band(&mut buf, 3, 0, 0);
        j.set(0, 1, 1.0);
    }

    #[test]
    fn flag_names() {
        assert_eq!(flag_name(Family::Cv, -1), "CV_TOO_MUCH_WORK");
        assert_eq!(flag_name(Family::Ls, -1), "CVLS_MEM_NULL");
        assert!(likely_cause("CV_TOO_MUCH_WORK").contains("step limit"));
    }

    #[test]
    fn failure_times_print_at_fixed_significant_digits() {
        let err = CvodeError::Solver {
            routine: "CVode",
            flag: -1,
            name: "CV_TOO_MUCH_WORK",
            t: 1e-300,
            message: String::new(),
            cause: likely_cause("CV_TOO_MUCH_WORK"),
        };
        let text = err.to_string();
        assert!(text.contains("at t = 1.000000e-300:"), "{text}");
        assert!(text.len() < 400, "{text}");
    }

    #[test]
    fn the_plain_words_leave_sundials_report_to_the_detail() {
        let err = CvodeError::Solver {
            routine: "CVode",
            flag: -3,
            name: "CV_ERR_FAILURE",
            t: 15.3051,
            message: "cvHandleFailure: At t = 15.3051 and h = 3.2e-07, the error test failed repeatedly or with |h| = hmin.".into(),
            cause: likely_cause("CV_ERR_FAILURE"),
        };
        let plain = err.plain();
        assert_eq!(
            plain,
            "its error estimate stayed above the tolerances even at the smallest steps"
        );
        for raw in ["CV_", "cvHandleFailure", "hmin"] {
            assert!(!plain.contains(raw), "{plain}");
        }
        let detail = err.detail();
        assert!(
            detail.starts_with(
                "CVode returned CV_ERR_FAILURE (-3) at t = 1.530510e1: cvHandleFailure"
            ),
            "{detail}"
        );
        // The likely cause is the help line's, not repeated in the detail.
        assert!(!detail.contains("likely cause"), "{detail}");
        // And the help names scenario settings, not solver internals.
        let cause = likely_cause("CV_ERR_FAILURE");
        assert!(
            cause.contains("simulate.rtol") && !cause.contains("reinit"),
            "{cause}"
        );
    }
}
