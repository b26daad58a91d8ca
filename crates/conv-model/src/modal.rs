//! Modal analysis of the discretised belt: the undamped natural frequencies
//! of the ring of lumped units, with a modal damping ratio per mode.
//!
//! Model. The degrees of freedom are the belt displacements of the ring's
//! nodes (positive in the direction of travel, see `ring.rs`) plus, for a
//! gravity take-up, the carriage displacement `y` (positive where it
//! lengthens the belt path). Every ring element is a Kelvin-Voigt element
//! whose extension is `x[from] - x[to]`; the take-up element's path runs
//! round the take-up pulley, so a carriage displacement `y` adds `2 y` to its
//! extension. The stiffness matrix `K` and the damping matrix `C` are
//! assembled from these extensions; the mass matrix `M` is diagonal.
//!
//! Drive condition. Two boundary conditions at the drive pulley rim are
//! offered. `belt_modes_held` holds the rim still: during a start the TCU's
//! acceleration feedback, a locked motor on its Kloss curve (whose slope and
//! gear-reflected rotor inertia are huge at the belt) or a VFD's speed loop
//! impose the rim's motion, so this is the condition the run has, and the
//! one the design check uses. `belt_modes` leaves the rim free with the bare
//! drive chain's inertia, the condition of a shift with the clutch open.
//!
//! Drive inertia (free rim). A drive pulley node carries no translating mass
//! in the ring (its inertia belongs to the drive chain), but for small
//! oscillations the drive chain moves with the pulley rim, so the node gets
//! the chain's inertia reflected to the belt: `J / r_d^2` with
//! `J = J_pulley + J_r + i_r^2 (J_t + i_g1^2 J_i)`, gear 1 engaged (the
//! first ramp, where the belt is least stretched and the waves matter most).
//! The motor rotor is included only when the drive has no clutch: during a
//! ramp the clutch slips, so the torque it passes is set by the TCU and not by
//! the rotor's motion, and the rotor drops out of the belt's dynamics.
//! Efficiencies are left out: they describe power lost in transmission, not
//! stored energy, and the eigenproblem is the conservative part of the model.
//!
//! Massless degrees of freedom (a gravity take-up without carriage mass, a
//! pulley node of zero mass) are removed by static (Guyan) condensation,
//! `x_b = -K_bb^-1 K_ba x_a`. For the take-up carriage this is exact: a
//! massless carriage under a constant counterweight force keeps the take-up
//! element's tension constant, which is the same as cutting that element out
//! of the stiffness. The damping matrix is condensed with the same
//! transformation, which is exact when damping is proportional to stiffness
//! (as it is for belt elements whose stiffness and damping are spread the same
//! way).
//!
//! Solution. With `M` diagonal and positive, `K phi = w^2 M phi` becomes the
//! ordinary symmetric problem `(M^-1/2 K M^-1/2) u = w^2 u`, `phi = M^-1/2 u`,
//! solved with faer's self-adjoint eigen solver; the `phi` come out
//! mass-normalised (`phi^T M phi = 1`). Modal damping ratios are
//! `zeta_i = phi_i^T C phi_i / (2 w_i)`, which neglects the coupling of modes
//! through off-diagonal modal damping terms.

use crate::ring::{NodeKind, Ring};
use conv_sema::scenario::{Drive, Scenario, TakeUp};
use faer::linalg::solvers::Solve;
use faer::{Mat, Side};

/// Eigenvalues `w^2` below this fraction of the largest are rigid-body modes:
/// floating-point noise in the eigenvalues of `M^-1/2 K M^-1/2` is of order
/// machine epsilon (2.2e-16) times the largest eigenvalue, and a real elastic
/// mode of a belt is not nine orders of magnitude below the highest one.
const RIGID_TOLERANCE: f64 = 1e-9;

/// Natural modes of a belt, rigid-body modes removed.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Modes {
    /// Natural angular frequencies, rad/s, ascending.
    pub omegas: Vec<f64>,
    /// Modal damping ratio of each mode (same order as `omegas`).
    pub damping_ratios: Vec<f64>,
    /// Mass-normalised mode shapes (same order), one entry per degree of
    /// freedom of the model (for a belt: the ring's nodes, then the take-up
    /// carriage if it has one).
    pub shapes: Vec<Vec<f64>>,
}

impl Modes {
    /// Period of the lowest elastic mode, s.
    pub fn fundamental_period(&self) -> Option<f64> {
        self.omegas
            .first()
            .filter(|w| **w > 0.0)
            .map(|w| 2.0 * std::f64::consts::PI / w)
    }

    /// Damping ratio of the lowest elastic mode.
    pub fn fundamental_damping(&self) -> Option<f64> {
        self.damping_ratios.first().copied()
    }
}

/// The largest force a drive pulley that imposes the acceleration
/// `shape(t)` (peak 1, zero after `duration`, s) puts on a belt whose lowest
/// mode, with the pulley held, has (undamped) period `period` (s) and
/// damping ratio `zeta`, over the quasi-static force: the belt's stretch
/// behind the pulley `s` obeys `s'' + 2 zeta w s' + w^2 s = a(t)` (the belt's
/// mass lags the pulley), and the pulley pulls `m (w^2 s + 2 zeta w s')`,
/// where quasi-statics has `m a`. Integrated from rest (classical
/// Runge-Kutta, 200 steps per period or per `duration`, whichever is
/// shorter) over the shape and two periods after it; the largest value is
/// returned. A slow shape gives 1, a step 2 (undamped), a pulse short
/// against the period less than 1; a heavily damped belt passes the force
/// through its dampers (near 1). 1 without an elastic mode.
pub fn peak_force_ratio(shape: &dyn Fn(f64) -> f64, duration: f64, period: f64, zeta: f64) -> f64 {
    if !(period > 0.0 && period.is_finite() && duration > 0.0 && duration.is_finite()) {
        return 1.0;
    }
    let zeta = zeta.max(0.0);
    let w = 2.0 * std::f64::consts::PI / period;
    let end = duration + 2.0 * period;
    let steps = ((end / (period.min(duration) / 200.0)).ceil() as usize).clamp(1, 2_000_000);
    let dt = end / steps as f64;
    let input = |t: f64| if t <= duration { shape(t) } else { 0.0 };
    let rate = |t: f64, s: f64, v: f64| (v, input(t) - 2.0 * zeta * w * v - w * w * s);
    let (mut s, mut v) = (0.0, 0.0);
    let mut best = 0.0f64;
    for i in 0..steps {
        let t = i as f64 * dt;
        let k1 = rate(t, s, v);
        let k2 = rate(t + dt / 2.0, s + dt / 2.0 * k1.0, v + dt / 2.0 * k1.1);
        let k3 = rate(t + dt / 2.0, s + dt / 2.0 * k2.0, v + dt / 2.0 * k2.1);
        let k4 = rate(t + dt, s + dt * k3.0, v + dt * k3.1);
        s += dt / 6.0 * (k1.0 + 2.0 * k2.0 + 2.0 * k3.0 + k4.0);
        v += dt / 6.0 * (k1.1 + 2.0 * k2.1 + 2.0 * k3.1 + k4.1);
        best = best.max(w * w * s + 2.0 * zeta * w * v);
    }
    best
}

/// The acceleration of a segmented gear's ramp over its duration `ramp`,
/// peak 1: it rises over the first quarter, holds for the half, falls over
/// the last quarter (eq. 5, N = 4).
pub fn trapezoid_shape(ramp: f64) -> impl Fn(f64) -> f64 {
    let quarter = ramp / 4.0;
    move |t: f64| {
        if t <= 0.0 || t >= ramp {
            0.0
        } else if t < quarter {
            t / quarter
        } else if t <= 3.0 * quarter {
            1.0
        } else {
            (ramp - t) / quarter
        }
    }
}

/// A linear spring-damper acting on a combination of degrees of freedom: its
/// extension is `sum(coefficient * x[dof])`, its tension
/// `stiffness * extension + damping * d(extension)/dt`.
#[derive(Clone, Debug, PartialEq)]
pub struct Spring {
    pub dofs: Vec<(usize, f64)>,
    /// N/m.
    pub stiffness: f64,
    /// N*s/m.
    pub damping: f64,
}

impl Spring {
    /// An ordinary element between two degrees of freedom, extension `x[a] - x[b]`.
    pub fn between(a: usize, b: usize, stiffness: f64, damping: f64) -> Spring {
        Spring {
            dofs: vec![(a, 1.0), (b, -1.0)],
            stiffness,
            damping,
        }
    }
}

/// The degrees of freedom of a belt's modal model: masses and springs.
#[derive(Clone, Debug, PartialEq)]
pub struct ModalModel {
    /// Mass of each degree of freedom, kg.
    pub masses: Vec<f64>,
    pub springs: Vec<Spring>,
}

/// The belt's translating inertia, kg, that drive `d` adds at its pulley rim
/// with gear 1 engaged (see the module documentation for why).
pub fn drive_reflected_mass(d: &Drive) -> f64 {
    let r = d.pulley.radius.si;
    if r <= 0.0 {
        return 0.0;
    }
    let i_r = d.reducer.ratio.si;
    let rotor = if d.clutch.is_none() {
        d.motor_shaft_inertia()
    } else {
        0.0
    };
    let reducer_input = d.flywheel_inertia(conv_sema::scenario::FlywheelShaft::ReducerInput);
    // Inertia at the gearbox output shaft: J_t plus the input side through gear 1.
    let at_gear_output = match &d.gearbox {
        Some(g) => {
            let i_g = g.gears.first().map_or(1.0, |v| v.si);
            g.output_inertia.si + reducer_input + i_g * i_g * (g.input_inertia.si + rotor)
        }
        None => rotor + reducer_input,
    };
    let at_pulley = d.pulley.inertia.si + d.reducer.inertia.si + i_r * i_r * at_gear_output;
    at_pulley / (r * r)
}

/// Builds the modal model of the scenario's belt: one degree of freedom per
/// ring node, plus the carriage of a gravity take-up.
pub fn belt_model(s: &Scenario, ring: &Ring) -> ModalModel {
    let mut masses: Vec<f64> = ring
        .nodes
        .iter()
        .map(|node| match node.kind {
            NodeKind::DrivePulley { drive } => {
                node.mass + s.drives.get(drive).map_or(0.0, drive_reflected_mass)
            }
            NodeKind::Unit { .. } | NodeKind::Pulley { .. } => node.mass,
        })
        .collect();
    let mut springs: Vec<Spring> = ring
        .elements
        .iter()
        .map(|e| Spring::between(e.from, e.to, e.stiffness, e.damping))
        .collect();
    if let (TakeUp::Gravity { mass, .. }, Some(j)) = (&s.take_up, ring.take_up_element) {
        let carriage = masses.len();
        masses.push(mass.si);
        if let Some(spring) = springs.get_mut(j) {
            spring.dofs.push((carriage, 2.0));
        }
    }
    ModalModel { masses, springs }
}

/// Natural modes of the scenario's belt with the drive pulleys free (see the
/// module documentation).
pub fn belt_modes(s: &Scenario, ring: &Ring) -> Modes {
    let model = belt_model(s, ring);
    solve_modes(&model.masses, &model.springs)
}

/// Natural modes of the scenario's belt with every drive pulley rim held
/// (it does not move): the condition of a start, where the TCU's
/// acceleration feedback, a locked motor on its steep Kloss curve behind the
/// gearbox, or a VFD's speed loop impose the pulley's motion whatever the
/// belt does. The rim's degrees of freedom are removed and the elements that
/// end there are tied to ground. Holding a degree of freedom is the limit of
/// an infinite mass there, and added mass only lowers frequencies, so the
/// held fundamental period is never shorter than the free one. Shapes keep
/// one entry per degree of freedom of `belt_model`, zero at the held rims.
pub fn belt_modes_held(s: &Scenario, ring: &Ring) -> Modes {
    let model = belt_model(s, ring);
    let held: Vec<bool> = (0..model.masses.len())
        .map(|i| {
            ring.nodes
                .get(i)
                .is_some_and(|n| matches!(n.kind, NodeKind::DrivePulley { .. }))
        })
        .collect();
    held_modes(&model, &held)
}

/// Modes of `model` with the degrees of freedom marked in `held` fixed.
fn held_modes(model: &ModalModel, held: &[bool]) -> Modes {
    let mut index = vec![None; model.masses.len()];
    let mut masses = Vec::new();
    for (i, &m) in model.masses.iter().enumerate() {
        if !held[i] {
            index[i] = Some(masses.len());
            masses.push(m);
        }
    }
    let springs: Vec<Spring> = model
        .springs
        .iter()
        .filter_map(|s| {
            let dofs: Vec<(usize, f64)> = s
                .dofs
                .iter()
                .filter_map(|&(d, c)| index.get(d).copied().flatten().map(|r| (r, c)))
                .collect();
            (!dofs.is_empty()).then_some(Spring {
                dofs,
                stiffness: s.stiffness,
                damping: s.damping,
            })
        })
        .collect();
    let mut modes = solve_modes(&masses, &springs);
    for shape in &mut modes.shapes {
        let reduced = std::mem::take(shape);
        *shape = index
            .iter()
            .map(|r| r.and_then(|r| reduced.get(r).copied()).unwrap_or(0.0))
            .collect();
    }
    modes
}

/// Assembles the symmetric matrix of `value(spring)` over the springs.
fn assemble(n: usize, springs: &[Spring], value: impl Fn(&Spring) -> f64) -> Mat<f64> {
    let mut m = Mat::<f64>::zeros(n, n);
    for spring in springs {
        let v = value(spring);
        for &(a, ca) in &spring.dofs {
            for &(b, cb) in &spring.dofs {
                if a < n && b < n {
                    m[(a, b)] += v * ca * cb;
                }
            }
        }
    }
    m
}

/// Takes rows `rows` and columns `cols` of `m`.
fn block(m: &Mat<f64>, rows: &[usize], cols: &[usize]) -> Mat<f64> {
    Mat::from_fn(rows.len(), cols.len(), |i, j| m[(rows[i], cols[j])])
}

/// Solves `K phi = w^2 M phi` for the model with diagonal masses `masses`
/// and springs `springs`; rigid-body modes are dropped. Returns no modes when
/// the model has no positive mass, or when its massless degrees of freedom
/// cannot be condensed (a massless part that no spring holds).
pub fn solve_modes(masses: &[f64], springs: &[Spring]) -> Modes {
    let n = masses.len();
    if n > DENSE_MAX {
        return sparse_lowest_modes(masses, springs);
    }
    let k_full = assemble(n, springs, |s| s.stiffness);

    let massive: Vec<usize> = (0..n).filter(|&i| masses[i] > 0.0).collect();
    // A massless degree of freedom that no spring touches does not move and
    // carries no energy; leaving it out keeps the condensation well-posed.
    let massless: Vec<usize> = (0..n)
        .filter(|&i| masses[i] <= 0.0 && k_full[(i, i)] > 0.0)
        .collect();
    let na = massive.len();
    if na == 0 {
        return Modes::default();
    }

    let k_aa = block(&k_full, &massive, &massive);
    // x_b = -X x_a with X = K_bb^-1 K_ba (static condensation).
    let (k_red, x) = if massless.is_empty() {
        (k_aa, Mat::<f64>::zeros(0, na))
    } else {
        let k_bb = block(&k_full, &massless, &massless);
        let k_ba = block(&k_full, &massless, &massive);
        let x = k_bb.full_piv_lu().solve(&k_ba);
        let residual = &k_bb * &x - &k_ba;
        let scale = k_ba.norm_max().max(f64::MIN_POSITIVE);
        if !x.norm_max().is_finite() || residual.norm_max() > 1e-8 * scale {
            return Modes::default();
        }
        let k_ab = block(&k_full, &massive, &massless);
        let k_red = &k_aa - &k_ab * &x;
        (k_red, x)
    };

    let inv_sqrt_m: Vec<f64> = massive.iter().map(|&i| 1.0 / masses[i].sqrt()).collect();
    let a = Mat::from_fn(na, na, |i, j| {
        // Symmetrise: condensation leaves round-off asymmetry that the
        // self-adjoint solver would otherwise silently ignore on one side.
        0.5 * (k_red[(i, j)] + k_red[(j, i)]) * inv_sqrt_m[i] * inv_sqrt_m[j]
    });
    // Eigenvalues of every mode; mode shapes (and so damping ratios) of the
    // lowest ones. A small system gets all shapes from one full
    // decomposition; a long belt gets the values only (a third of the work)
    // and the shapes of its lowest modes by inverse iteration on the sparse
    // matrix, which keeps `convc check` of a 2,000-line scenario fast.
    let (lambdas, vectors): (Vec<f64>, Vec<Vec<f64>>) = if na <= FULL_DECOMPOSITION_MAX {
        let Ok(evd) = a.self_adjoint_eigen(Side::Lower) else {
            return Modes::default();
        };
        let values = evd.S().column_vector();
        let u = evd.U();
        (
            (0..na).map(|i| values[i]).collect(),
            (0..na)
                .map(|i| (0..na).map(|r| u[(r, i)]).collect())
                .collect(),
        )
    } else {
        let Ok(values) = a.self_adjoint_eigenvalues(Side::Lower) else {
            return Modes::default();
        };
        let vectors = lowest_vectors(&a, &values, DETAILED_MODES);
        (values, vectors)
    };
    let lambda_max = lambdas.iter().copied().fold(0.0_f64, f64::max);

    let mut modes = Modes::default();
    for (i, &lambda) in lambdas.iter().enumerate() {
        if lambda_max <= 0.0 || lambda <= RIGID_TOLERANCE * lambda_max {
            continue;
        }
        let omega = lambda.sqrt();
        modes.omegas.push(omega);
        let Some(u) = vectors.get(i).filter(|v| !v.is_empty()) else {
            continue;
        };
        let phi_a: Vec<f64> = (0..na).map(|r| u[r] * inv_sqrt_m[r]).collect();
        let mut shape = vec![0.0; n];
        for (r, &dof) in massive.iter().enumerate() {
            shape[dof] = phi_a[r];
        }
        for (b, &dof) in massless.iter().enumerate() {
            shape[dof] = -(0..na).map(|c| x[(b, c)] * phi_a[c]).sum::<f64>();
        }
        // phi^T C phi summed spring by spring on the full shape: the same as
        // phi_a^T C_red phi_a (the condensed massless DOFs follow x_b = -X x_a),
        // but O(springs) per mode instead of O(n^2).
        let c_modal: f64 = springs
            .iter()
            .map(|s| {
                let stretch: f64 = s.dofs.iter().map(|&(dof, coef)| coef * shape[dof]).sum();
                s.damping * stretch * stretch
            })
            .sum();
        modes.damping_ratios.push(c_modal / (2.0 * omega));
        modes.shapes.push(shape);
    }
    modes
}

/// Above this many degrees of freedom a dense matrix (n^2 memory, n^3 work)
/// costs more than an editor's check can spend (a 456-node belt took 30 ms
/// for its eigenvalues alone, 20,000 units would need gigabytes). Such
/// systems get their lowest modes from the sparse matrix.
const DENSE_MAX: usize = 256;

/// How many of the lowest modes (rigid ones included) the sparse path finds.
const SPARSE_MODES: usize = 3;

/// The lowest modes of a large system without ever forming a dense matrix:
/// `A = M^-1/2 K M^-1/2` is assembled sparse from the springs, factorised
/// once with a small positive shift (so that it is regular despite the
/// rigid-body mode), and inverse iteration with deflation against the modes
/// already found gives the lowest eigenpairs in turn. A massless degree of
/// freedom gets a tiny mass: that adds a very high mode and leaves the low
/// ones, which are all the design checks need, unchanged to round-off.
/// `omegas` then holds only the modes found.
fn sparse_lowest_modes(masses: &[f64], springs: &[Spring]) -> Modes {
    use faer::sparse::{SparseColMat, Triplet};
    let n = masses.len();
    let mean = masses.iter().filter(|m| **m > 0.0).sum::<f64>() / n as f64;
    if mean <= 0.0 {
        return Modes::default();
    }
    let inv_sqrt_m: Vec<f64> = masses
        .iter()
        .map(|&m| 1.0 / m.max(1e-9 * mean).sqrt())
        .collect();
    let mut triplets = Vec::new();
    let mut row_sums = vec![0.0; n];
    for spring in springs {
        for &(a, ca) in &spring.dofs {
            for &(b, cb) in &spring.dofs {
                if a < n && b < n {
                    let v = spring.stiffness * ca * cb * inv_sqrt_m[a] * inv_sqrt_m[b];
                    triplets.push(Triplet::new(a, b, v));
                    row_sums[a] += v.abs();
                }
            }
        }
    }
    // Gershgorin: no eigenvalue exceeds the largest absolute row sum.
    let lambda_bound = row_sums.iter().copied().fold(0.0_f64, f64::max);
    if lambda_bound <= 0.0 {
        return Modes::default();
    }
    let shift = 1e-9 * lambda_bound;
    let mut shifted = triplets.clone();
    shifted.extend((0..n).map(|i| Triplet::new(i, i, shift)));
    let (Ok(a), Ok(a_shifted)) = (
        SparseColMat::<usize, f64>::try_new_from_triplets(n, n, &triplets),
        SparseColMat::<usize, f64>::try_new_from_triplets(n, n, &shifted),
    ) else {
        return Modes::default();
    };
    let Ok(lu) = a_shifted.sp_lu() else {
        return Modes::default();
    };
    let mut found: Vec<(f64, Mat<f64>)> = Vec::new();
    for k in 0..SPARSE_MODES {
        let mut v = Mat::from_fn(n, 1, |i, _| {
            1.0 + ((i + 7 * k) as f64 * 0.618_033_988_75).fract()
        });
        let mut lambda = 0.0;
        for _ in 0..200 {
            for (_, u) in &found {
                let proj = (u.transpose() * &v)[(0, 0)];
                v -= u * faer::Scale(proj);
            }
            let norm = v.norm_l2();
            if !norm.is_finite() || norm == 0.0 {
                return Modes::default();
            }
            v *= faer::Scale(1.0 / norm);
            let next = (&a * &v).transpose() * &v;
            let converged =
                (next[(0, 0)] - lambda).abs() <= 1e-12 * next[(0, 0)].abs() + 1e-15 * lambda_bound;
            lambda = next[(0, 0)];
            if converged {
                break;
            }
            v = faer::linalg::solvers::Solve::solve(&lu, &v);
        }
        found.push((lambda, v));
    }
    let mut modes = Modes::default();
    for (lambda, u) in found {
        if lambda <= RIGID_TOLERANCE * lambda_bound {
            continue;
        }
        let omega = lambda.sqrt();
        let shape: Vec<f64> = (0..n).map(|i| u[(i, 0)] * inv_sqrt_m[i]).collect();
        let c_modal: f64 = springs
            .iter()
            .map(|s| {
                let stretch: f64 = s
                    .dofs
                    .iter()
                    .filter(|(d, _)| *d < n)
                    .map(|&(d, c)| c * shape[d])
                    .sum();
                s.damping * stretch * stretch
            })
            .sum();
        modes.omegas.push(omega);
        modes.damping_ratios.push(c_modal / (2.0 * omega));
        modes.shapes.push(shape);
    }
    modes
}

/// Systems up to this size get every mode shape from a full decomposition.
const FULL_DECOMPOSITION_MAX: usize = 64;
/// Larger systems get shapes (and damping ratios) for this many of their
/// lowest modes, rigid ones included; the design checks use the fundamental.
const DETAILED_MODES: usize = 4;

/// Unit eigenvectors of the symmetric matrix `a` for its `count` lowest
/// eigenvalues (given, ascending), by shifted inverse iteration with a sparse
/// LU: `a` comes from a chain of springs, so it has a few entries per row.
/// Entries the iteration cannot produce are left empty.
fn lowest_vectors(a: &Mat<f64>, values: &[f64], count: usize) -> Vec<Vec<f64>> {
    use faer::sparse::{SparseColMat, Triplet};
    let n = a.nrows();
    let scale = values
        .iter()
        .fold(0.0_f64, |m, v| m.max(v.abs()))
        .max(f64::MIN_POSITIVE);
    let mut out = Vec::new();
    for &lambda in values.iter().take(count) {
        // Shift just below the eigenvalue so that A - sigma I is regular and
        // the wanted mode dominates every solve.
        let sigma = lambda - 1e-7 * scale.max(lambda.abs());
        let mut triplets = Vec::new();
        for j in 0..n {
            for i in 0..n {
                let v = a[(i, j)] - if i == j { sigma } else { 0.0 };
                if v != 0.0 {
                    triplets.push(Triplet::new(i, j, v));
                }
            }
        }
        let Ok(shifted) = SparseColMat::<usize, f64>::try_new_from_triplets(n, n, &triplets) else {
            out.push(Vec::new());
            continue;
        };
        let Ok(lu) = shifted.sp_lu() else {
            out.push(Vec::new());
            continue;
        };
        // A deterministic, non-symmetric start so that no mode is missed by
        // symmetry.
        let mut v = Mat::from_fn(n, 1, |i, _| 1.0 + (i as f64 * 0.618_033_988_75).fract());
        for _ in 0..4 {
            v = faer::linalg::solvers::Solve::solve(&lu, &v);
            let norm = v.norm_l2();
            if !norm.is_finite() || norm == 0.0 {
                break;
            }
            v *= faer::Scale(1.0 / norm);
        }
        // Keep it only if it really is an eigenvector of this eigenvalue.
        let av = a * &v;
        let residual = (&av - &v * faer::Scale(lambda)).norm_l2();
        if residual <= 1e-6 * scale {
            out.push((0..n).map(|i| v[(i, 0)]).collect());
        } else {
            out.push(Vec::new());
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    fn close(a: f64, b: f64, rel: f64) -> bool {
        (a - b).abs() <= rel * b.abs().max(1e-300)
    }

    #[test]
    fn two_masses_one_spring() {
        // w^2 = k (1/m1 + 1/m2); the rigid translation is dropped.
        let (m1, m2, k, c) = (3.0, 5.0, 200.0, 4.0);
        let modes = solve_modes(&[m1, m2], &[Spring::between(0, 1, k, c)]);
        assert_eq!(modes.omegas.len(), 1);
        let w = (k * (1.0 / m1 + 1.0 / m2)).sqrt();
        assert!(close(modes.omegas[0], w, 1e-12));
        // Damping proportional to stiffness: zeta = c w / (2 k).
        assert!(close(modes.damping_ratios[0], c * w / (2.0 * k), 1e-12));
        assert!(close(
            modes.fundamental_period().unwrap_or(0.0),
            2.0 * PI / w,
            1e-12
        ));
    }

    #[test]
    fn uniform_ring_matches_the_analytic_spectrum() {
        // n equal masses m joined in a ring by springs k:
        // w_j = 2 sqrt(k/m) sin(pi j / n), j = 1..n-1 (j = 0 is rigid).
        let (n, m, k) = (12usize, 2.0, 50.0);
        let springs: Vec<Spring> = (0..n)
            .map(|j| Spring::between(j, (j + 1) % n, k, 0.0))
            .collect();
        let modes = solve_modes(&vec![m; n], &springs);
        let mut expected: Vec<f64> = (1..n)
            .map(|j| 2.0 * (k / m).sqrt() * (PI * j as f64 / n as f64).sin())
            .collect();
        expected.sort_by(f64::total_cmp);
        assert_eq!(modes.omegas.len(), n - 1);
        for (w, e) in modes.omegas.iter().zip(&expected) {
            assert!(close(*w, *e, 1e-10), "{w} vs {e}");
        }
    }

    #[test]
    fn uniform_fixed_free_chain() {
        // n masses, the first tied to ground by a spring, each to the next:
        // w_j = 2 sqrt(k/m) sin((2j - 1) pi / (2 (2n + 1))), j = 1..n.
        // The ground spring is a spring with one end only: its extension is
        // the first mass's displacement.
        let (n, m, k) = (8usize, 1.5, 30.0);
        let mut springs = vec![Spring {
            dofs: vec![(0, 1.0)],
            stiffness: k,
            damping: 0.0,
        }];
        springs.extend((0..n - 1).map(|j| Spring::between(j, j + 1, k, 0.0)));
        let modes = solve_modes(&vec![m; n], &springs);
        assert_eq!(modes.omegas.len(), n);
        for (j, w) in modes.omegas.iter().enumerate() {
            let jj = (j + 1) as f64;
            let e =
                2.0 * (k / m).sqrt() * ((2.0 * jj - 1.0) * PI / (2.0 * (2 * n + 1) as f64)).sin();
            assert!(close(*w, e, 1e-10), "mode {jj}: {w} vs {e}");
        }
    }

    #[test]
    fn a_long_chain_gets_its_lowest_shapes_by_inverse_iteration() {
        // Above FULL_DECOMPOSITION_MAX: values for every mode, shapes for the
        // lowest. Free-free chain, w_j = 2 sqrt(k/m) sin(j pi / (2n)); with
        // damping proportional to stiffness (c = beta k) every mode has
        // zeta_j = beta w_j / 2.
        let (n, m, k, beta) = (150usize, 3.0, 4.0e4, 0.01);
        let springs: Vec<Spring> = (0..n - 1)
            .map(|j| Spring::between(j, j + 1, k, beta * k))
            .collect();
        let modes = solve_modes(&vec![m; n], &springs);
        assert_eq!(modes.omegas.len(), n - 1);
        for (j, w) in modes.omegas.iter().enumerate() {
            let e = 2.0 * (k / m).sqrt() * (((j + 1) as f64) * PI / (2.0 * n as f64)).sin();
            assert!(close(*w, e, 1e-8), "mode {}: {w} vs {e}", j + 1);
        }
        assert_eq!(modes.shapes.len(), DETAILED_MODES - 1);
        for (i, shape) in modes.shapes.iter().enumerate() {
            let w = modes.omegas[i];
            assert!(
                close(modes.damping_ratios[i], beta * w / 2.0, 1e-6),
                "zeta {i}"
            );
            // Rayleigh quotient of the shape is w^2.
            let ke: f64 = (0..n - 1)
                .map(|j| k * (shape[j] - shape[j + 1]).powi(2))
                .sum();
            let me: f64 = shape.iter().map(|x| m * x * x).sum();
            assert!(close(ke / me, w * w, 1e-8), "rayleigh {i}");
        }
    }

    #[test]
    fn a_very_long_chain_takes_the_sparse_path() {
        // Above DENSE_MAX: only the lowest modes, from sparse inverse
        // iteration. Free-free chain: w_j = 2 sqrt(k/m) sin(j pi / (2n)),
        // zeta_j = beta w_j / 2 for stiffness-proportional damping.
        let (n, m, k, beta) = (4000usize, 2.0, 1.0e8, 1e-3);
        let springs: Vec<Spring> = (0..n - 1)
            .map(|j| Spring::between(j, j + 1, k, beta * k))
            .collect();
        let modes = solve_modes(&vec![m; n], &springs);
        assert_eq!(modes.omegas.len(), SPARSE_MODES - 1);
        for (j, w) in modes.omegas.iter().enumerate() {
            let e = 2.0 * (k / m).sqrt() * (((j + 1) as f64) * PI / (2.0 * n as f64)).sin();
            assert!(close(*w, e, 1e-6), "mode {}: {w} vs {e}", j + 1);
            assert!(
                close(modes.damping_ratios[j], beta * w / 2.0, 1e-6),
                "zeta {}",
                j + 1
            );
        }
    }

    #[test]
    fn uniform_free_free_chain() {
        // w_j = 2 sqrt(k/m) sin(j pi / (2n)), j = 1..n-1.
        let (n, m, k) = (10usize, 4.0, 90.0);
        let springs: Vec<Spring> = (0..n - 1)
            .map(|j| Spring::between(j, j + 1, k, 0.0))
            .collect();
        let modes = solve_modes(&vec![m; n], &springs);
        assert_eq!(modes.omegas.len(), n - 1);
        for (j, w) in modes.omegas.iter().enumerate() {
            let e = 2.0 * (k / m).sqrt() * (((j + 1) as f64) * PI / (2.0 * n as f64)).sin();
            assert!(close(*w, e, 1e-10), "{w} vs {e}");
        }
    }

    #[test]
    fn massless_carriage_cuts_the_take_up_element() {
        // A ring whose element 0 also runs round a massless carriage: the
        // constant-force carriage removes that element, leaving a free-free
        // chain of the other n - 1 elements.
        let (n, m, k) = (6usize, 1.0, 10.0);
        let mut springs: Vec<Spring> = (0..n)
            .map(|j| Spring::between(j, (j + 1) % n, k, 0.0))
            .collect();
        springs[0].dofs.push((n, 2.0));
        let mut masses = vec![m; n];
        masses.push(0.0);
        let modes = solve_modes(&masses, &springs);
        assert_eq!(modes.omegas.len(), n - 1);
        for (j, w) in modes.omegas.iter().enumerate() {
            let e = 2.0 * (k / m).sqrt() * (((j + 1) as f64) * PI / (2.0 * n as f64)).sin();
            assert!(close(*w, e, 1e-9), "{w} vs {e}");
        }
        // The carriage keeps the element at constant length: its shape entry
        // makes the element's extension vanish in every mode.
        for shape in &modes.shapes {
            let ext = shape[0] - shape[1] + 2.0 * shape[n];
            assert!(ext.abs() < 1e-9, "{ext}");
        }
    }

    #[test]
    fn rayleigh_quotient_of_each_mode_is_its_eigenvalue() {
        // An irregular ring with a heavy carriage: masses, stiffnesses and
        // damping all differ from element to element.
        let masses = vec![7.0, 2.0, 3.5, 1.0, 9.0, 4.0, 6.0];
        let n = masses.len() - 1;
        let mut springs: Vec<Spring> = (0..n)
            .map(|j| Spring::between(j, (j + 1) % n, 100.0 + 37.0 * j as f64, 1.0 + j as f64))
            .collect();
        springs[n - 1].dofs.push((n, 2.0));
        let modes = solve_modes(&masses, &springs);
        assert_eq!(modes.omegas.len(), masses.len() - 1);
        let k = assemble(masses.len(), &springs, |s| s.stiffness);
        let c = assemble(masses.len(), &springs, |s| s.damping);
        for (i, shape) in modes.shapes.iter().enumerate() {
            let quad = |m: &Mat<f64>| {
                let mut q = 0.0;
                for r in 0..shape.len() {
                    for s in 0..shape.len() {
                        q += shape[r] * m[(r, s)] * shape[s];
                    }
                }
                q
            };
            let mass: f64 = shape.iter().zip(&masses).map(|(p, m)| p * p * m).sum();
            assert!(close(mass, 1.0, 1e-10), "mass-normalised");
            let w2 = modes.omegas[i] * modes.omegas[i];
            assert!(close(quad(&k) / mass, w2, 1e-9));
            assert!(close(
                modes.damping_ratios[i],
                quad(&c) / (2.0 * modes.omegas[i]),
                1e-12
            ));
        }
        assert!(modes.omegas.windows(2).all(|w| w[0] <= w[1]));
    }
}

#[cfg(test)]
mod peak_force_ratio_tests {
    use super::{peak_force_ratio, trapezoid_shape};
    use std::f64::consts::PI;

    #[test]
    fn an_undamped_ramp_that_holds_has_the_closed_form_factor() {
        // Undamped, a load rising linearly over t_r and then held: after the
        // rise s / s_st = 1 - (sin w t - sin w (t - t_r)) / (w t_r), whose
        // peak is 1 + |sin x| / x with x = pi t_r / T.
        for (rise, period) in [(1.0, 5.85), (0.3, 2.0), (2.5, 3.0)] {
            let hold = move |t: f64| (t / rise).min(1.0);
            let x = PI * rise / period;
            let closed = 1.0 + x.sin().abs() / x;
            let f = peak_force_ratio(&hold, rise + 3.0 * period, period, 0.0);
            assert!(
                (f - closed).abs() < 1e-4,
                "{rise} {period}: {f} against {closed}"
            );
        }
    }

    #[test]
    fn slow_ramps_are_quasi_static_and_short_pulses_pass_little() {
        // Twenty periods: the rise's two kinks leave a transient of at most
        // 2 / (w t_r) (each a ramp's |sin x| / x, x = w t_r / 2, at most
        // 1 / x), and the damper adds 2 zeta / (w t_r) while the stretch
        // grows: with w = 2 pi / 5 and t_r = 25 s, at most 1.070.
        let f = peak_force_ratio(&trapezoid_shape(100.0), 100.0, 5.0, 0.1);
        let w = 2.0 * PI / 5.0;
        assert!(f >= 1.0 && f <= 1.0 + (2.0 + 0.2) / (w * 25.0), "{f}");
        // A ramp of 0.04 periods: an impulse m dv, whose answer is about
        // w dv = w 0.75 T_r (undamped): 2 pi 0.04 x 0.75 = 0.19.
        let f = peak_force_ratio(&trapezoid_shape(0.32), 0.32, 8.0, 0.0);
        assert!((f - 2.0 * PI * 0.04 * 0.75).abs() < 0.01, "{f}");
    }

    #[test]
    fn a_heavily_damped_belt_passes_the_force_through_its_dampers() {
        // zeta = 20: the damper ties the mass to the pulley, force ~ m a.
        let f = peak_force_ratio(&trapezoid_shape(0.8), 0.8, 3.4, 20.0);
        assert!((f - 1.0).abs() < 0.05, "{f}");
        assert_eq!(peak_force_ratio(&trapezoid_shape(1.0), 1.0, 0.0, 0.1), 1.0);
    }
}
