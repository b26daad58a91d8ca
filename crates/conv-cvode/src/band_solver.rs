//! The band linear solver CVODE's Newton iteration calls: [`BandLu`] behind
//! SUNDIALS' generic `SUNLinearSolver` interface, and the function that forms
//! the Newton matrix `A = I - gamma J` from the saved Jacobian.
//!
//! Both replace SUNDIALS pieces with the same arithmetic (see `band_lu.rs`):
//! the solver skips the exact zeros of the conveyor's Jacobian, and the
//! linear-system function writes `A` in one pass where CVODE's default
//! (`cvLsLinSys`) zeroes `A`, copies the saved Jacobian into it and scales it,
//! three passes over the whole band storage at every Newton-matrix update.

use std::ffi::c_void;
use std::os::raw::c_int;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::ptr;

use sundials_sys as sys;

use crate::band_lu::{BandLu, BandShape};
use crate::{nv_data, JacobianMut, Layout, OdeSystem, RhsError, UserData};

/// The linear solver's state; CVODE holds a pointer to it as the solver's
/// content. Owned by [`crate::Solver`] (boxed, so its address is stable),
/// freed after the CVODE memory.
#[derive(Debug)]
pub(crate) struct BandSolver {
    lu: BandLu,
    /// The failing column of the last factorisation (0 when it succeeded),
    /// which SUNDIALS asks for as `lastflag`.
    last_flag: sys::sunindextype,
}

impl BandSolver {
    pub(crate) fn new(shape: BandShape) -> Self {
        BandSolver {
            lu: BandLu::new(shape),
            last_flag: 0,
        }
    }
}

/// The Jacobian as last evaluated, kept between Newton-matrix updates (what
/// CVODE's `savedJ` is for its own linear-system function).
#[derive(Debug)]
pub(crate) struct SavedJacobian {
    shape: BandShape,
    values: Vec<f64>,
}

impl SavedJacobian {
    pub(crate) fn new(shape: BandShape) -> Self {
        SavedJacobian {
            shape,
            values: vec![0.0; shape.storage_len()],
        }
    }
}

/// Creates a `SUNLinearSolver` whose content is `state`.
///
/// # Safety
/// `ctx` must be a valid context and `state` must stay valid (and not be
/// accessed through another reference while CVODE runs) until the returned
/// solver is freed with `SUNLinSolFree`.
pub(crate) unsafe fn new_linear_solver(
    ctx: sys::SUNContext,
    state: *mut BandSolver,
) -> sys::SUNLinearSolver {
    // SAFETY: `ctx` is valid (caller); the new object's `ops` table is
    // allocated and zeroed by SUNDIALS, and only filled here.
    unsafe {
        let ls = sys::SUNLinSolNewEmpty(ctx);
        if ls.is_null() {
            return ls;
        }
        let ops = (*ls).ops;
        (*ops).gettype = Some(get_type);
        (*ops).getid = Some(get_id);
        (*ops).setup = Some(setup);
        (*ops).solve = Some(solve);
        (*ops).lastflag = Some(last_flag);
        (*ops).free = Some(free);
        (*ls).content = state as *mut c_void;
        ls
    }
}

unsafe extern "C" fn get_type(_ls: sys::SUNLinearSolver) -> sys::SUNLinearSolver_Type {
    sys::SUNLinearSolver_Type_SUNLINEARSOLVER_DIRECT
}

unsafe extern "C" fn get_id(_ls: sys::SUNLinearSolver) -> sys::SUNLinearSolver_ID {
    sys::SUNLinearSolver_ID_SUNLINEARSOLVER_CUSTOM
}

unsafe extern "C" fn last_flag(ls: sys::SUNLinearSolver) -> sys::sunindextype {
    // SAFETY: `ls` is the solver made by `new_linear_solver`; its content is
    // the live `BandSolver` (read only here).
    unsafe {
        let state = (*ls).content as *const BandSolver;
        if state.is_null() {
            return 0;
        }
        (*state).last_flag
    }
}

/// Frees the `SUNLinearSolver` object but not its content, which Rust owns.
/// (Without this, `SUNLinSolFree` would pass the content to C's `free`.)
unsafe extern "C" fn free(ls: sys::SUNLinearSolver) -> sys::SUNErrCode {
    if ls.is_null() {
        return 0;
    }
    // SAFETY: `ls` was made by `SUNLinSolNewEmpty`; with the content detached,
    // `SUNLinSolFreeEmpty` frees exactly the ops table and the object.
    unsafe {
        (*ls).content = ptr::null_mut();
        sys::SUNLinSolFreeEmpty(ls);
    }
    0
}

/// The band storage of `a` as a slice, if it has the expected shape.
///
/// # Safety
/// `a` must be a valid band `SUNMatrix` that nothing else accesses while the
/// returned slice lives.
unsafe fn band_storage<'a>(a: sys::SUNMatrix, shape: &BandShape) -> Option<&'a mut [f64]> {
    if a.is_null() {
        return None;
    }
    // SAFETY: guaranteed by the caller; the accessors read the content struct.
    unsafe {
        if sys::SUNMatGetID(a) != sys::SUNMatrix_ID_SUNMATRIX_BAND {
            return None;
        }
        let (data, len) = (sys::SUNBandMatrix_Data(a), sys::SUNBandMatrix_LData(a));
        if data.is_null() || len < 0 || len as usize != shape.storage_len() {
            return None;
        }
        Some(std::slice::from_raw_parts_mut(data, len as usize))
    }
}

/// The solver's state and the band storage of `a`, for `setup` and `solve`.
///
/// # Safety
/// `ls` must be a solver made by `new_linear_solver` whose state is alive and
/// not otherwise referenced (CVODE calls one solver operation at a time), and
/// `a` the band matrix attached with it, which CVODE does not touch during
/// the operation.
unsafe fn solver_and_matrix<'a>(
    ls: sys::SUNLinearSolver,
    a: sys::SUNMatrix,
) -> Option<(&'a mut BandSolver, &'a mut [f64])> {
    // SAFETY: guaranteed by the caller.
    unsafe {
        let state = ((*ls).content as *mut BandSolver).as_mut()?;
        let shape = state.lu.shape();
        let storage = band_storage(a, &shape)?;
        Some((state, storage))
    }
}

/// `SUNLinSolSetup`: factors `A` in place.
unsafe extern "C" fn setup(ls: sys::SUNLinearSolver, a: sys::SUNMatrix) -> c_int {
    // Nothing here may unwind into C: the factorisation asserts its shapes.
    let outcome = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: `ls` is ours and `a` the band matrix attached with it
        // (see `solver_and_matrix`).
        unsafe {
            let Some((state, storage)) = solver_and_matrix(ls, a) else {
                return -1;
            };
            match state.lu.factor(storage) {
                Ok(()) => {
                    state.last_flag = 0;
                    0
                }
                Err(column) => {
                    // A zero pivot is recoverable for CVODE (it retries with a
                    // smaller step), as with SUNDIALS' own band solver.
                    state.last_flag = column as sys::sunindextype;
                    sys::SUNLS_LUFACT_FAIL as c_int
                }
            }
        }
    }));
    outcome.unwrap_or(-1)
}

/// `SUNLinSolSolve`: `x = A^-1 b` with the factors of the last setup.
unsafe extern "C" fn solve(
    ls: sys::SUNLinearSolver,
    a: sys::SUNMatrix,
    x: sys::N_Vector,
    b: sys::N_Vector,
    _tol: sys::sunrealtype,
) -> c_int {
    let outcome = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: as in `setup`; `x` and `b` are serial vectors of length n.
        // They may be the same vector, so the right-hand side is copied into
        // `x` through raw pointers before `x` is borrowed as a slice.
        unsafe {
            let Some((state, storage)) = solver_and_matrix(ls, a) else {
                return -1;
            };
            let shape = state.lu.shape();
            let (x_ptr, b_ptr) = (nv_data(x), nv_data(b));
            if x_ptr.is_null() || b_ptr.is_null() {
                return -1;
            }
            if !ptr::eq(x_ptr, b_ptr) {
                ptr::copy_nonoverlapping(b_ptr, x_ptr, shape.n);
            }
            let x = std::slice::from_raw_parts_mut(x_ptr, shape.n);
            state.lu.solve(storage, x);
            state.last_flag = 0;
            0
        }
    }));
    outcome.unwrap_or(-1)
}

/// CVODE's linear-system function (`CVodeSetLinSysFn`): evaluates the
/// Jacobian when CVODE asks for a fresh one (`jok` false), and writes
/// `A = I - gamma J` from the saved Jacobian.
pub(crate) unsafe extern "C" fn linear_system<S: OdeSystem>(
    t: sys::sunrealtype,
    y: sys::N_Vector,
    fy: sys::N_Vector,
    a: sys::SUNMatrix,
    jok: c_int,
    jcur: *mut c_int,
    gamma: sys::sunrealtype,
    user_data: *mut c_void,
    _tmp1: sys::N_Vector,
    _tmp2: sys::N_Vector,
    _tmp3: sys::N_Vector,
) -> c_int {
    // SAFETY: `user_data` is the `UserData<S>` registered with CVODE (see
    // `rhs_trampoline`); CVODE calls one callback at a time.
    let data = unsafe { &mut *(user_data as *mut UserData<S>) };
    let n = data.n;
    let UserData {
        system,
        saved_jacobian,
        ..
    } = data;
    // Nothing here may unwind into C: the whole body is guarded.
    let outcome = catch_unwind(AssertUnwindSafe(|| {
        let Some(saved) = saved_jacobian.as_mut() else {
            return Err(RhsError::Fatal(
                "the band solver has no saved Jacobian".into(),
            ));
        };
        let shape = saved.shape;
        // SAFETY: `a` is the band matrix attached with the solver; CVODE does
        // not touch it during this call.
        let Some(storage) = (unsafe { band_storage(a, &shape) }) else {
            return Err(RhsError::Fatal(
                "CVODE passed a Newton matrix of another shape".into(),
            ));
        };
        // SAFETY: CVODE passes valid serial vectors of length `n`.
        let (y_ptr, fy_ptr) = unsafe { (nv_data(y), nv_data(fy)) };
        if jcur.is_null() || y_ptr.is_null() || fy_ptr.is_null() {
            return Err(RhsError::Fatal(
                "CVODE passed a null linear-system argument".into(),
            ));
        }
        if jok == 0 {
            // SAFETY: `jcur` is CVODE's flag, checked non-null above.
            unsafe { *jcur = 1 };
            saved.values.fill(0.0);
            // SAFETY: `y` and `fy` are distinct CVODE vectors of length `n`,
            // read only during the call, and separate from the matrix.
            let (y, fy) = unsafe {
                (
                    std::slice::from_raw_parts(y_ptr as *const f64, n),
                    std::slice::from_raw_parts(fy_ptr as *const f64, n),
                )
            };
            let mut view = JacobianMut {
                data: &mut saved.values,
                n,
                layout: Layout::Band {
                    upper: shape.upper,
                    lower: shape.lower,
                    stored_upper: shape.stored_upper,
                    ldim: shape.ldim,
                },
            };
            system.jacobian(t, y, fy, &mut view)?;
        } else {
            // SAFETY: as above.
            unsafe { *jcur = 0 };
        }
        shape.write_system(gamma, &saved.values, storage);
        Ok(())
    }));
    data.finish(t, outcome)
}
