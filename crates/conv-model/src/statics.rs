//! Statics of the belt loop: the element tensions the ring holds at rest and
//! the ones it settles to while running. The simulator starts from
//! `rest_tensions` (its pre-extensions) and, with the drive holding a steady
//! speed, settles to `running_tensions(.., 0.0)`; the design checks read the
//! same tensions, so both use one formula.
//!
//! Balance. With the ring's conventions (`ring.rs`: the belt travels from
//! node `i + 1` to node `i`, element `i - 1` is downstream of node `i`), a
//! node other than the drive pulley moving forward at a uniform acceleration
//! `a` balances `T_(i-1) = T_i + w_i` with `w_i = F_r,i + G_i + m_i a`
//! (full resistance: at running speed `tanh(v / v_s)` is 1; at rest `w_i` is
//! the gravity force `G_i` alone). Walking from the take-up element in both
//! directions to the drive pulley, which closes the balance, gives every
//! tension up to one constant: the tension of the take-up element.
//!
//! Take-up. A gravity take-up holds its element at `F_t / 2` (its pulley
//! carries two strands). A fixed take-up holds the loop's path length instead:
//! since the node displacements cancel round a closed ring, the sum of the
//! element extensions `sum T_j / k_j` stays what the pretension made it at
//! rest, which fixes the constant. Running, the tight side rises and the rest
//! of the loop must give the stretch back: the loose side falls below the
//! pretension.

use crate::ring::Ring;
use conv_sema::scenario::TakeUp;

/// Element tensions of the ring at rest, N: the take-up element carries the
/// take-up's strand tension (`F_t / 2`, or the pretension of a fixed take-up)
/// and each node's gravity force is carried by its upstream element.
pub fn rest_tensions(ring: &Ring, take_up: &TakeUp) -> Vec<f64> {
    let profile = walk(ring, |i| ring.nodes[i].gravity_force);
    profile
        .iter()
        .map(|p| take_up.strand_tension() + p)
        .collect()
}

/// Element tensions of the ring running forward at a uniform acceleration
/// `accel` (m/s^2; 0 for the settled running state), N: every node carries its
/// full running resistance, its gravity force and `m_i accel`, and the
/// take-up either holds its element at `F_t / 2` (gravity) or keeps the
/// loop's total stretch at its value at rest (fixed).
pub fn running_tensions(ring: &Ring, take_up: &TakeUp, accel: f64) -> Vec<f64> {
    running_tensions_with_drives(ring, take_up, accel, &[])
}

/// [`running_tensions`] with further drives pulling: `drive_forces` lists
/// `(node, F_k)`, each further drive's pulley node and the tension
/// difference `F_k = T_k - T_(k-1)` its pulley puts into the belt (N; a
/// `conv_model::load_sharing` split). At such a node the balance reads
/// `T_(k-1) = T_k - F_k`; the programme drive (node 0) closes the loop and
/// takes the rest. An entry for node 0 is ignored.
pub fn running_tensions_with_drives(
    ring: &Ring,
    take_up: &TakeUp,
    accel: f64,
    drive_forces: &[(usize, f64)],
) -> Vec<f64> {
    let profile = walk(ring, |i| {
        let node = &ring.nodes[i];
        let pull: f64 = drive_forces
            .iter()
            .filter(|(n, _)| *n == i)
            .map(|(_, f)| f)
            .sum();
        node.resistance + node.gravity_force + node.mass * accel - pull
    });
    let level = match take_up {
        // A winch holds its set tension once its loop has settled, as the
        // counterweight holds F_t / 2.
        TakeUp::Gravity { .. } | TakeUp::Winch { .. } => take_up.strand_tension(),
        TakeUp::Fixed { .. } => {
            // sum (c + P_j) / k_j = sum T0_j / k_j.
            let rest = rest_tensions(ring, take_up);
            let compliance: f64 = ring.elements.iter().map(|e| 1.0 / e.stiffness).sum();
            let stretch: f64 = ring
                .elements
                .iter()
                .zip(rest.iter().zip(&profile))
                .map(|(e, (t0, p))| (t0 - p) / e.stiffness)
                .sum();
            stretch / compliance
        }
    };
    profile.iter().map(|p| level + p).collect()
}

/// The gravity take-up carriage's travel from its position at rest to the one
/// that gives the element tensions `tensions`, m (positive where it lengthens
/// the belt path): the loop's extra stretch `sum (T_j - T0_j) / k_j` is taken
/// up by the carriage, whose travel `y` lengthens the path by `2 y`.
pub fn take_up_travel(ring: &Ring, take_up: &TakeUp, tensions: &[f64]) -> f64 {
    let rest = rest_tensions(ring, take_up);
    let stretch: f64 = ring
        .elements
        .iter()
        .zip(tensions.iter().zip(&rest))
        .map(|(e, (t, t0))| (t - t0) / e.stiffness)
        .sum();
    stretch / 2.0
}

/// The tensions relative to the take-up element's, N, from each node's load
/// `load(i)`: `P_tu = 0`, and `T_(i-1) = T_i + load(i)` walking from the
/// take-up element to the drive pulley (node 0) both ways.
fn walk(ring: &Ring, load: impl Fn(usize) -> f64) -> Vec<f64> {
    let n = ring.len();
    let mut profile = vec![0.0; n];
    if n == 0 {
        return profile;
    }
    let take_up = ring.take_up_element.unwrap_or(n - 1).min(n - 1);
    for j in take_up + 1..n {
        profile[j] = profile[j - 1] - load(j);
    }
    for j in (0..take_up).rev() {
        profile[j] = profile[j + 1] + load(j + 1);
    }
    profile
}
