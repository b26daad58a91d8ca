//! What is recorded at an output time: accelerations from the right-hand
//! side, jerks from `J f + df/dt`, tensions and each drive's signals.

use super::*;

impl Model {
    /// Everything recorded at one output time, from the model's own
    /// right-hand side: accelerations are `f(t, y)`, jerks are
    /// `d f / dt = J f + df/dt` with the analytic Jacobian (belt rows have no
    /// explicit time dependence; the drive's comes from the dual numbers).
    pub fn observe(&mut self, t: f64, y: &[f64]) {
        // `eval_rhs` writes every rate (`ydot_buf`), so the buffer is not
        // cleared first: on a 2,000-unit belt that was 5 % of the recording.
        let mut ydot = std::mem::take(&mut self.ydot_buf);
        let d = self.eval_rhs(t, y, &mut ydot);
        // While the pulley grips, the slip's rate is the rate of a stiff
        // state (the creep relaxes at `F_cap / (v_c m_w)`, 10^5 to 10^6 /s):
        // at an output it carries the solver's error in the tensions at the
        // pulley divided by the small wrap mass, and through `J f` it would
        // put that error into the jerks next to the pulley (vfd-sine's front
        // jerk: noise of 0.5 m/s^3 on a true 0.05). Its true value is the
        // creep's slow drift, `d/dt (v_c artanh(F / F_cap))`, so the jerks
        // take it as zero; once the belt slips the law is flat, the state is
        // not stiff, and its rate is used as it is.
        for k in 0..self.drive_count() {
            let chain = self.chain(k, None);
            let slip_rate = chain.block.pulley_slip_speed;
            if !chain.grip.slipping(y[slip_rate]) {
                ydot[slip_rate] = 0.0;
            }
        }
        // `J f` accumulated entry by entry, without assembling the band
        // matrix: building and zeroing the matrix and reading it back was most
        // of the cost of a run (docs/performance.md). The quadrature columns
        // are left out, as the Jacobian leaves them out. Only the rows the
        // jerks read are walked (`JacobianRows::Jerks`: the recorded nodes'
        // and the output shafts', with the drive evaluations `eval_rhs` has
        // just made), and only the rows written are cleared afterwards:
        // zeroing all of `J f` (and allocating the node vectors) at every
        // output was a fifth of the recording of a 2,000-unit belt, and
        // walking every drive row with a second evaluation of each chain a
        // third of an output of the paper's example.
        let mut product = std::mem::take(&mut self.jf_buf);
        let mut rows_written = std::mem::take(&mut self.jf_rows);
        let quadrature = self.layout.quadrature;
        let recorded = std::mem::take(&mut self.recorded_list);
        let nodes = (!self.recorded_nodes.is_empty()).then_some(recorded.as_slice());
        self.jacobian_entries(t, y, JacobianRows::Jerks { nodes }, |row, col, v| {
            if col < quadrature {
                product[row] += v * ydot[col];
                rows_written.push(row);
            }
        });
        self.recorded_list = recorded;
        let n = self.layout.nodes;
        let mut obs = std::mem::take(&mut self.observation);
        if obs.node_accel.len() != n {
            obs.node_accel = vec![0.0; n];
            obs.node_jerk = vec![0.0; n];
        }
        let l = &self.layout;
        let mut belt_node = |i: usize| {
            if l.is_belt_node(i) {
                obs.node_accel[i] = ydot[l.node_v[i]];
                obs.node_jerk[i] = product[l.node_v[i]];
            }
        };
        if self.recorded_nodes.is_empty() {
            (1..n).for_each(&mut belt_node);
        } else {
            self.recorded_list.iter().copied().for_each(&mut belt_node);
        }
        // A drive pulley's node records its rim.
        obs.drives.clear();
        for (k, at) in self.eval_buf.iter().enumerate() {
            let (e, powers) = (&at.eval, &at.powers);
            let b = &l.drives[k];
            let rho = self.drive_rho(k);
            let output_jerk = product[b.output_speed] + e.output_dot.d[I_T];
            obs.node_accel[b.node] = rho * ydot[b.output_speed];
            obs.node_jerk[b.node] = rho * output_jerk;
            let (tight, loose) = self.side_elements(b.node);
            obs.drives.push(DriveObservation {
                losses: crate::second_law::LossRates {
                    clutch_heat: powers[1],
                    drive_losses: powers[2],
                    belt_damping: 0.0,
                    resistance: 0.0,
                    pulley_slip_heat: powers[3],
                },
                motor_power: powers[0],
                motor_speed: e.motor_speed,
                motor_torque: e.motor_torque.v,
                clutch_torque: e.clutch_torque.v,
                tight_tension: self.tension_buf[tight],
                loose_tension: self.tension_buf[loose],
                output_accel: ydot[b.output_speed],
                output_jerk,
            });
        }
        obs.output_jerk = obs.drives[0].output_jerk;
        obs.motor_speed = d.motor_speed;
        obs.motor_torque = d.motor_torque.v;
        obs.clutch_torque = d.clutch_torque.v;
        obs.output_accel = ydot[l.output_speed];
        obs.commanded_belt_accel = d.commanded_output_accel * self.rho;
        obs.commanded_belt_speed = self.programme.speed(t);
        obs.losses = crate::second_law::LossRates {
            clutch_heat: ydot[quadrature + layout::Q_CLUTCH],
            drive_losses: ydot[quadrature + layout::Q_DRIVE],
            belt_damping: ydot[quadrature + layout::Q_BELT],
            resistance: ydot[quadrature + layout::Q_RESISTANCE],
            pulley_slip_heat: ydot[quadrature + layout::Q_PULLEY_SLIP],
        };
        for &row in &rows_written {
            product[row] = 0.0;
        }
        rows_written.clear();
        self.observation = obs;
        self.jf_rows = rows_written;
        self.jf_buf = product;
        self.ydot_buf = ydot;
    }

    /// What the last `observe` saw.
    pub fn observation(&self) -> &Observation {
        &self.observation
    }

    /// Every element's tension at the state the right-hand side last saw
    /// (after `observe`: the output's), N; element `j` runs from node `j`
    /// to node `j + 1`.
    pub fn tensions(&self) -> &[f64] {
        &self.tension_buf
    }

    /// Limits the recorded accelerations and jerks to these belt nodes (node
    /// 0, the head, is always recorded through the drive). Nodes not listed
    /// read 0 in `Observation::node_accel` and `node_jerk`.
    pub fn record_only(&mut self, nodes: &[usize]) {
        let mut mask = vec![false; self.layout.nodes];
        for &i in nodes {
            if let Some(m) = mask.get_mut(i) {
                *m = true;
            }
        }
        self.recorded_list = (0..self.layout.nodes).filter(|&i| mask[i]).collect();
        self.recorded_nodes = mask;
    }
}
