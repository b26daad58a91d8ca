//! The analytic Jacobian: its entries for CVODE's band matrix and for the
//! jerks' product `J f` at an output, the pattern it fills and the band it
//! needs (docs/model.md, section 7).

use super::*;

impl Model {
    /// The analytic Jacobian of the non-quadrature states. The quadrature
    /// rows are left out on purpose: they depend on every speed and would
    /// fill the band, and since nothing depends on them, Newton's iteration
    /// converges for them without their rows (their columns are zero). So
    /// are a follower's entries in its master's columns when they fall
    /// outside the band (a tail drive following the head: docs/model.md,
    /// "Several drives"); `observe` keeps them for the jerks.
    pub fn eval_jacobian(&mut self, t: f64, y: &[f64], jac: &mut JacobianMut<'_>) {
        let (upper, lower) = (self.upper, self.lower);
        self.jacobian_entries(t, y, JacobianRows::All, |row, col, v| {
            if col <= row + upper && row <= col + lower {
                jac.add(row, col, v);
            }
        });
    }

    /// Walks every Jacobian entry `(row, col, value)` (an entry may come more
    /// than once; the values add up), for the band matrix CVODE factors and
    /// for the product `J f` of the jerks in [`observe`](Model::observe),
    /// which then needs no matrix at all. Returns the drive evaluation.
    /// `rows` says which rows: all of them, or only those the jerks read
    /// ([`JacobianRows::Jerks`]), which reuse what `eval_rhs` has just
    /// evaluated for the same state.
    pub(super) fn jacobian_entries(
        &mut self,
        t: f64,
        y: &[f64],
        rows: JacobianRows<'_>,
        mut put: impl FnMut(usize, usize, f64),
    ) -> DriveEval {
        let n = self.layout.nodes;
        let all = matches!(rows, JacobianRows::All);
        if all {
            self.fill_tensions(y);
        }
        let model: &Model = self;
        match rows {
            JacobianRows::Jerks { nodes: Some(nodes) } => {
                for &i in nodes {
                    model.belt_jacobian_row(i, y, &mut put);
                }
            }
            _ => {
                for i in 1..n {
                    model.belt_jacobian_row(i, y, &mut put);
                }
            }
        }
        let l = &self.layout;
        if let (Some((cy, cv)), TakeUpModel::Gravity { element, mass, .. }, true, None) =
            (l.carriage, self.take_up, all, self.take_up_stop)
        {
            put(cy, cv, 1.0);
            if let Some(w) = self.take_up_winch() {
                let (_, by_tension, by_speed) = w.drum_accel(self.tension_buf[element], y[cv]);
                put(cv, cv, by_speed);
                for &(col, dv) in self.tension_gradient(element).entries() {
                    put(cv, col, by_tension * dv);
                }
            } else {
                for &(col, dv) in self.tension_gradient(element).entries() {
                    put(cv, col, -2.0 * dv / mass);
                }
            }
        }
        let tensions = &self.tension_buf;
        let mut master = None;
        let mut first = None;
        // The programme drive's rows of its torque command (its motor-speed,
        // speed-loop ... columns and its grip), for a follower's entries.
        let mut master_torque = D::c(0.0);
        let mut master_grip = (Gradient::default(), Gradient::default(), Grip::default());
        for k in 0..self.drive_count() {
            let chain = self.chain(k, master);
            let b = chain.block;
            let (tight_element, loose_element) = self.side_elements(b.node);
            let grip = chain.grip.grip(
                tensions[tight_element],
                tensions[loose_element],
                y[b.pulley_slip_speed],
            );
            // The jerks' rows are taken at the state `eval_rhs` has just
            // evaluated: its drive evaluation is the one the chain would give
            // again (the same function of the same state and grip).
            let d = if all {
                chain.drive_eval(t, y, grip.force)
            } else {
                self.eval_buf[k].eval
            };
            if all {
                put(b.output_angle, b.output_speed, 1.0);
            }
            let (tight, loose) = (
                self.tension_gradient(tight_element),
                self.tension_gradient(loose_element),
            );
            if k == 0 {
                master = Some(Model::master_command(&d));
                first = Some(d);
                master_torque = d.motor_torque;
                master_grip = (tight, loose, grip);
            }
            let own = (&tight, &loose, &grip);
            let inv_wrap = 1.0 / chain.grip.wrap_mass;
            if all {
                // The slip: `u' = rho w_o' - (T_loose - T_tight + F_grip) / m_w`;
                // the rim's part comes with the drive rows below.
                put(b.pulley_slip_distance, b.pulley_slip_speed, 1.0);
                for &(col, dv) in loose.entries() {
                    put(b.pulley_slip_speed, col, -dv * inv_wrap);
                }
                for &(col, dv) in tight.entries() {
                    put(b.pulley_slip_speed, col, dv * inv_wrap);
                }
                grip_entries(
                    -inv_wrap,
                    &mut put,
                    b.pulley_slip_speed,
                    own,
                    b.pulley_slip_speed,
                );
            }
            let drive_rows = [
                (Some(b.motor_speed), d.motor_dot),
                (Some(b.input_speed), d.input_dot),
                (Some(b.output_speed), d.output_dot),
                (Some(b.pulley_slip_speed), d.output_dot * chain.rho),
                (b.actuator, d.actuator_dot),
                (b.speed_loop, d.speed_loop_dot),
            ];
            let m = self.layout.drives[0];
            for (row, value) in drive_rows {
                let Some(row) = row else { continue };
                // The jerks read only the output shaft's row.
                if !all && row != b.output_speed {
                    continue;
                }
                put(row, b.motor_speed, value.d[I_WM]);
                put(row, b.input_speed, value.d[I_WI]);
                put(row, b.output_speed, value.d[I_WO]);
                if let Some(a) = b.actuator {
                    put(row, a, value.d[I_XA]);
                }
                if let Some(z) = b.speed_loop {
                    put(row, z, value.d[I_Z]);
                }
                let dl = value.d[I_L];
                if dl != 0.0 {
                    grip_entries(dl, &mut put, row, own, b.pulley_slip_speed);
                }
                // A follower's dependence on the master's torque command,
                // by the chain rule through the master's own columns.
                let by_master = value.d[I_MASTER_TORQUE];
                if chain.follows.is_some() && by_master != 0.0 {
                    let c = master_torque;
                    put(row, m.motor_speed, by_master * c.d[I_WM]);
                    put(row, m.input_speed, by_master * c.d[I_WI]);
                    put(row, m.output_speed, by_master * c.d[I_WO]);
                    if let Some(a) = m.actuator {
                        put(row, a, by_master * c.d[I_XA]);
                    }
                    if let Some(z) = m.speed_loop {
                        put(row, z, by_master * c.d[I_Z]);
                    }
                    if c.d[I_L] != 0.0 {
                        let (mt, ml, mg) = &master_grip;
                        grip_entries(
                            by_master * c.d[I_L],
                            &mut put,
                            row,
                            (mt, ml, mg),
                            m.pulley_slip_speed,
                        );
                    }
                }
            }
        }
        first.unwrap_or_else(|| unreachable!("the model has a programme drive"))
    }

    /// The Jacobian's rows of belt node `i` (its displacement's and its
    /// speed's); nothing for a drive pulley's node, whose rows are its
    /// drive's.
    fn belt_jacobian_row(&self, i: usize, y: &[f64], put: &mut impl FnMut(usize, usize, f64)) {
        let l = &self.layout;
        if i == 0 || !l.is_belt_node(i) {
            return;
        }
        let row = l.node_v[i];
        put(l.node_x[i], l.node_v[i], 1.0);
        let inv_m = 1.0 / self.mass[i];
        for &(col, dv) in self.tension_gradient(i - 1).entries() {
            put(row, col, dv * inv_m);
        }
        for &(col, dv) in self.tension_gradient(i).entries() {
            put(row, col, -dv * inv_m);
        }
        let (_, dfriction) = self.resistance_force(i, y[l.node_v[i]]);
        put(row, l.node_v[i], -dfriction * inv_m);
    }

    /// Every `(row, col)` the banded Jacobian holds, from the layout alone
    /// (a follower's entries in its master's columns are not in it: see
    /// `eval_jacobian`).
    pub fn pattern(&self) -> Vec<(usize, usize)> {
        let n = self.layout.nodes;
        let l = &self.layout;
        let mut out = Vec::new();
        let grads: Vec<Vec<usize>> = (0..n)
            .map(|j| {
                self.tension_gradient(j)
                    .entries()
                    .iter()
                    .map(|&(c, _)| c)
                    .collect()
            })
            .collect();
        for i in 1..n {
            if !l.is_belt_node(i) {
                continue;
            }
            out.push((l.node_x[i], l.node_v[i]));
            out.push((l.node_v[i], l.node_v[i]));
            for &c in grads[i - 1].iter().chain(&grads[i]) {
                out.push((l.node_v[i], c));
            }
        }
        if let Some((cy, cv)) = l.carriage {
            out.push((cy, cv));
            for &c in &grads[self.take_up_element()] {
                out.push((cv, c));
            }
        }
        for b in &l.drives {
            let (tight, loose) = self.side_elements(b.node);
            out.push((b.output_angle, b.output_speed));
            // The slip: its rate is the rim's acceleration (a drive row) less
            // the belt's on the pulley (its two sides and the grip).
            out.push((b.pulley_slip_distance, b.pulley_slip_speed));
            out.push((b.pulley_slip_speed, b.pulley_slip_speed));
            let mut drive_cols = vec![b.motor_speed, b.input_speed, b.output_speed];
            drive_cols.extend(b.actuator);
            drive_cols.extend(b.speed_loop);
            drive_cols.extend(grads[tight].iter().chain(&grads[loose]).copied());
            let mut drive_rows = vec![
                b.motor_speed,
                b.input_speed,
                b.output_speed,
                b.pulley_slip_speed,
            ];
            drive_rows.extend(b.actuator);
            drive_rows.extend(b.speed_loop);
            for &r in &drive_rows {
                for &c in &drive_cols {
                    out.push((r, c));
                }
            }
        }
        out
    }

    /// Upper and lower bandwidths of [`pattern`](Model::pattern).
    pub fn bandwidths(&self) -> (usize, usize) {
        band_of(&self.pattern())
    }

    /// The entries of the followers' rows in their master's chain columns
    /// (not in [`pattern`](Model::pattern); `Model::new` decides whether the
    /// band holds them).
    pub fn follower_pattern(&self) -> Vec<(usize, usize)> {
        let m = self.layout.drives[0];
        let mut master_cols = vec![m.motor_speed, m.input_speed, m.output_speed];
        master_cols.extend(m.actuator);
        master_cols.extend(m.speed_loop);
        let mut out = Vec::new();
        for (k, f) in self.further.iter().enumerate() {
            if f.torque_ratio.is_none() {
                continue;
            }
            let b = self.layout.drives[k + 1];
            for r in [
                b.motor_speed,
                b.input_speed,
                b.output_speed,
                b.pulley_slip_speed,
            ] {
                for &c in &master_cols {
                    out.push((r, c));
                }
            }
        }
        out
    }
}

/// The grip's partial derivatives in row `row`, times `factor`, column by
/// column: through the two side tensions (its capacity) and the slip speed
/// `rho w_o - v_w` (state `slip`). A generic function rather than a closure
/// over `&mut dyn FnMut`, so that each entry is not a call through a
/// pointer.
pub(super) fn grip_entries(
    factor: f64,
    put: &mut impl FnMut(usize, usize, f64),
    row: usize,
    (tight, loose, grip): (&Gradient, &Gradient, &Grip),
    slip: usize,
) {
    for &(col, dv) in tight.entries() {
        put(row, col, factor * grip.d_tight * dv);
    }
    for &(col, dv) in loose.entries() {
        put(row, col, factor * grip.d_loose * dv);
    }
    put(row, slip, factor * grip.d_slip);
}

/// The partial derivatives of one element's tension: at most two nodes with
/// a displacement and a speed each (a drive pulley's node with four: the
/// output shaft's angle and speed and the slip's two states), and the
/// take-up carriage's two states.
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct Gradient {
    entries: [(usize, f64); 10],
    len: usize,
}

impl Gradient {
    pub(super) fn push(&mut self, col: usize, value: f64) {
        self.entries[self.len] = (col, value);
        self.len += 1;
    }

    pub(super) fn entries(&self) -> &[(usize, f64)] {
        &self.entries[..self.len]
    }
}

/// Upper and lower bandwidths of a set of `(row, col)` entries.
pub(super) fn band_of(entries: &[(usize, usize)]) -> (usize, usize) {
    let mut upper = 0;
    let mut lower = 0;
    for &(r, c) in entries {
        if c > r {
            upper = upper.max(c - r);
        } else {
            lower = lower.max(r - c);
        }
    }
    (upper, lower)
}
