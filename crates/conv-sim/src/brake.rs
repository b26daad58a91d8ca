//! A `stop brake`'s brake on a shaft of the programme drive (docs/model.md,
//! "The brake"): a Coulomb (stick-slip) brake. Sliding, it passes its torque
//! `T_b(t)` against the shaft's rotation (`Chain::brake_sliding_torque`);
//! when the shaft's speed falls through zero under it (the root `s w`,
//! `Model::brake_root_value`) it sticks: the chain is held at rest as by a
//! holdback (`Chain::held`), the brake carrying the torque the statics of
//! the held system need, up to `T_b(t)`. When that torque exceeds `T_b(t)`
//! (the root `T_b(t) - |T_held|`) it slides again, in the direction of the
//! torque it could no longer hold.

use crate::model::Model;

/// The brake of the programme drive's shaft stops it at the state `y`:
/// stuck if it can hold the torque the held chain needs, or sliding on in
/// that torque's direction if it cannot (the torque beyond its own turns
/// the shaft the other way at once; so a brake that is too weak never
/// holds, and a slide never starts against its own heat). Returns the
/// kinetic energy the stop removes, J (>= 0: the shafts' speeds were
/// within the root's tolerance of zero), and whether it stuck.
pub fn lock(model: &mut Model, t: f64, y: &mut [f64]) -> (f64, bool) {
    let before = model.stored_energy(y);
    crate::holdback::bring_held_shafts_to_rest(model, 0, y);
    model.mode.brake_locked = true;
    let held = model.drive_now_of(0, t, y).brake_held_torque.v;
    let capacity = model.chain(0, None).brake_capacity(t);
    if held.abs() > capacity {
        slide(model, held);
    }
    (before - model.stored_energy(y), model.mode.brake_locked)
}

/// The stuck brake breaks away: it slides in the direction of the torque it
/// held at `t` (positive: the belt pulls the shaft forward).
pub fn release(model: &mut Model, t: f64, y: &[f64]) {
    let held = model.drive_now_of(0, t, y).brake_held_torque.v;
    slide(model, held);
}

fn slide(model: &mut Model, held: f64) {
    model.mode.brake_locked = false;
    model.mode.brake_slip_dir = if held < 0.0 { -1.0 } else { 1.0 };
}

/// The slide's direction as the brake begins to act: the braked shaft's
/// (forward when it is at rest).
pub fn begin(model: &mut Model, y: &[f64]) {
    model.mode.brake_locked = false;
    model.mode.brake_slip_dir = if model.braked_shaft_speed(y) < 0.0 {
        -1.0
    } else {
        1.0
    };
}
