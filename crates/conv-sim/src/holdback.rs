//! The holdback (backstop) on a drive pulley's shaft (docs/model.md,
//! "Holdback"): a one-way clutch. Free, it lets the pulley turn forward;
//! when the output shaft starts to turn back (its root `w_o + w_lock`
//! falling through zero, `Model::holdback_root_value`) it locks: the output
//! shaft, the input shaft in gear and the motor behind a locked clutch are
//! brought to rest (the little kinetic energy they had at `-w_lock` is the
//! event's loss) and held there (`Chain::held`), the holdback carrying the
//! torque the belt's weight puts on them. It lets go when that torque falls
//! through zero, the belt pulling the pulley forward again.

use crate::model::Model;

/// Locks drive `k`'s holdback at the state `y`, bringing the shafts it holds
/// to rest. Returns the kinetic energy that removes, J (>= 0).
pub fn lock(model: &mut Model, k: usize, y: &mut [f64]) -> f64 {
    let before = model.stored_energy(y);
    bring_held_shafts_to_rest(model, k, y);
    model.mode_mut(k).holdback_locked = true;
    before - model.stored_energy(y)
}

/// Brings the shafts a lock on drive `k`'s output side holds to rest: the
/// output shaft, the input shaft in gear, the motor behind a locked clutch
/// (`Chain::held`). The holdback's lock and a brake sticking
/// (`brake::lock`) both do this.
pub fn bring_held_shafts_to_rest(model: &Model, k: usize, y: &mut [f64]) {
    let b = model.layout.drives[k];
    let rho = model.drive_rho(k);
    let mode = model.mode_of(k).clone();
    // The rim stops, not the belt on it: the slip takes up the rim's jump,
    // as at a synchroniser's impact.
    y[b.pulley_slip_speed] -= rho * y[b.output_speed];
    y[b.output_speed] = 0.0;
    if mode.gear.is_some() {
        y[b.input_speed] = 0.0;
        if mode.locked {
            y[b.motor_speed] = 0.0;
        }
    }
}

/// Lets drive `k`'s holdback go: the belt pulls the pulley forward again.
pub fn release(model: &mut Model, k: usize) {
    model.mode_mut(k).holdback_locked = false;
}
