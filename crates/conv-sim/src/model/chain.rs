//! One drive's chain at a state: motor, clutch and TCU request, gearbox,
//! reducer, brake and holdback, evaluated on dual numbers so that the time
//! derivative comes with the value (docs/model.md, sections 2 and 5). A
//! [`Chain`] is a drive's parameters and mode borrowed from the [`Model`].

use super::*;

impl Chain<'_> {
    /// The efficiency factor of a transmission stage of efficiency `eta`
    /// whose torque has the sign of `torque` and turns with the output
    /// shaft: `f = eta^(sign(T) tanh(w_o r_d / (i_r v_s)))`. Below 1 when
    /// power flows forward (torque and speed of one sign: the stage passes
    /// `f` times its input), above 1 when it flows back (the stage then
    /// passes `1 / f` of what comes back in), so its loss `(1 - f) P` is never
    /// negative. The speed enters through the belt's own rest smoothing
    /// `v_s`, so the factor is continuous through rest; it jumps only where
    /// the torque is zero, where the torque it multiplies is zero too.
    fn directed_efficiency(&self, eta: f64, torque: f64, wo: D) -> D {
        if eta == 1.0 {
            return D::c(1.0);
        }
        let sign = if torque < 0.0 { -1.0 } else { 1.0 };
        let direction = (wo * (self.rho / self.smoothing)).tanh() * sign;
        (direction * eta.ln()).exp()
    }

    /// The brake's torque at `t`, N*m at its shaft: its full torque `T_b`
    /// scaled by its ramp (`TimedBrake::share`), in the brake phase; 0
    /// before it. A Coulomb brake slides with this torque and holds up to it.
    pub(crate) fn brake_capacity(&self, t: f64) -> f64 {
        match self.brake {
            Some(b) if self.mode.phase == PhaseKind::Brake => b.torque * b.share(t).0,
            _ => 0.0,
        }
    }

    /// The sliding brake's torque at its shaft, as a dual in time:
    /// `T_b(t) s`, against the slide's direction `s` (`Mode::brake_slip_dir`),
    /// which the run keeps the sign of the shaft's speed (the lock root
    /// `s w` stops the slide at zero), so that its heat `T_b(t) s w` is
    /// never negative (docs/model.md, "The brake"). Zero while the brake is
    /// stuck (`Chain::held` gives its torque then) and while a holdback
    /// holds the shaft at rest.
    fn brake_sliding_torque(&self, t: D) -> D {
        match self.brake {
            Some(b)
                if self.mode.phase == PhaseKind::Brake
                    && !self.mode.brake_locked
                    && !self.mode.holdback_locked =>
            {
                let (share, rate) = b.share(t.v);
                t.map(share, rate) * (b.torque * self.mode.brake_slip_dir)
            }
            _ => D::c(0.0),
        }
    }

    /// The sliding brake's torque as the chain's equations take it: at the
    /// output shaft (`T_b / i_r` from the pulley shaft through the rigid
    /// reducer, `T_b` on the reducer's input) and at the motor shaft.
    fn brake_loads(&self, t: D) -> (D, D) {
        let torque = self.brake_sliding_torque(t);
        match self.brake.map(|b| b.on) {
            Some(Shaft::Pulley) => (torque / self.drive.reducer.ratio, D::c(0.0)),
            Some(Shaft::ReducerInput) => (torque, D::c(0.0)),
            Some(Shaft::Motor) => (D::c(0.0), torque),
            None => (D::c(0.0), D::c(0.0)),
        }
    }

    /// Belt load torque at the AMT output shaft for the tension difference
    /// `force = F_1 - F_2`: `L = force r_d / (i_r f_r)`, `f_r` the reducer's
    /// efficiency factor (`directed_efficiency`).
    fn reducer_load(&self, force: D, wo: D) -> D {
        let f = self.directed_efficiency(self.drive.reducer.efficiency, force.v, wo);
        force * self.rho / f
    }

    /// Motor torque as a dual in time, motor speed and the speed-loop
    /// integral `z`, with the integral's rate (zero for an induction motor).
    /// The VFD's PI law is documented at [`conv_model::drive::Vfd`].
    ///
    /// Before its `start_delay` a drive is off: no torque, its loop idle. A
    /// follower's torque is its ratio times the master's command, within its
    /// own limit, with no loop of its own. With a droop `d` the reference is
    /// lowered by `c T`, `c = d w_rated / T_lim`, and the law
    /// `T = K_p (w_ref - c T - w) + z` is solved for `T` (docs/model.md,
    /// "Load sharing"); `d = 0` is the plain PI loop.
    fn motor_torque(&self, t: D, wm: D, z: D) -> (D, D) {
        let (torque, integral_dot) = self.powered_motor_torque(t, wm, z);
        // A tripped drive's torque falls as exp(-(t - t_trip) / tau) from
        // its trip (docs/model.md, "A drive trip"); the run restarts the
        // solver there (`run::simulate`), where the factor's rate jumps. A
        // follower of a tripped master has the master's falling command
        // already; its own trip multiplies its own torque. A tripped VFD's
        // loop integral is frozen, as at a stop: its converter has tripped,
        // and an integral running on against the falling torque would only
        // wind up.
        match self.trip {
            Some(trip) if trip.at().is_some_and(|at| t.v >= at.si) => {
                let (factor, rate) = trip.torque_factor(t.v);
                (torque * t.map(factor, rate), D::c(0.0))
            }
            _ => (torque, integral_dot),
        }
    }

    /// The motor torque with the power on (before any trip), and the VFD
    /// loop integral's rate: see `motor_torque`.
    fn powered_motor_torque(&self, t: D, wm: D, z: D) -> (D, D) {
        // After a stop the power is off at every drive (the programme
        // drive's phase is the one timeline's): no torque, and a VFD's loop
        // integral frozen, since its converter no longer runs.
        if t.v < self.start_delay || self.model.mode.phase.is_power_off() {
            return (D::c(0.0), D::c(0.0));
        }
        if let Some((ratio, master)) = self.follows {
            let limit = self.drive.motor.max_torque();
            return ((master * ratio).clamp(-limit, limit), D::c(0.0));
        }
        match &self.drive.motor {
            MotorModel::Kloss(k) => (wm.map(k.torque(wm.v), k.torque_slope(wm.v)), D::c(0.0)),
            MotorModel::Vfd(v) => {
                let droop = v.droop * v.rated_speed / v.max_torque;
                let unlimited = ((self.vfd_reference(v, t) - wm) * v.speed_gain + z)
                    / (1.0 + v.speed_gain * droop);
                let torque = unlimited.clamp(-v.max_torque, v.max_torque);
                let error = self.vfd_reference(v, t) - wm - torque * droop;
                let integral_dot =
                    error * v.integral_gain() + (torque - unlimited) / v.integral_time;
                (torque, integral_dot)
            }
        }
    }

    /// The VFD's speed reference as a dual in time, rad/s: the programme's
    /// command (the start curve, and in a ramp stop the ramp down to zero:
    /// `Programme::speed`) scaled to the rated speed, or the rated speed
    /// behind a clutch.
    fn vfd_reference(&self, v: &conv_model::drive::Vfd, t: D) -> D {
        if self.vfd_follows_curve {
            let target = self.programme.final_speed();
            let scale = if target > 0.0 {
                v.rated_speed / target
            } else {
                0.0
            };
            t.map(
                scale * self.programme.speed(t.v),
                scale * self.programme.accel(t.v),
            )
        } else {
            D::c(v.rated_speed)
        }
    }

    /// The TCU's estimate of the belt resistance from the output-shaft speed,
    /// with the same tanh smoothing the plant uses, so that the request is
    /// zero at rest and the start has no torque jump.
    /// With several AMT drives each estimates its `share` of it.
    fn estimated_resistance(&self, wo: D) -> D {
        ((wo * (self.rho / self.smoothing)).tanh() * self.total_resistance + self.total_gravity)
            * self.share
    }

    /// Eq. 23 at output-shaft acceleration `alpha` and speed `wo`.
    fn feed_forward_torque(&self, alpha: D, wo: D) -> D {
        self.feed_forward
            .clutch_torque(self.mode.ratio, alpha, wo, self.estimated_resistance(wo))
    }

    /// Commanded output-shaft acceleration in the current phase (eq. 20/21:
    /// `w_o_dot = a_b i_r / r_d`), as a dual in time.
    fn commanded_output_accel(&self, t: D, slip: D) -> D {
        match self.mode.phase {
            // On the start's ramp, and on a ramp stop's (where only a VFD
            // drives, and this is what its command column shows).
            PhaseKind::Ramp | PhaseKind::RampDown => {
                let scale = self.mode.accel_scale / self.rho;
                t.map(
                    scale * self.programme.accel(t.v),
                    scale * self.programme.jerk(t.v),
                )
            }
            PhaseKind::Hold | PhaseKind::Run => match self.mode.closing_feedback {
                Some(c) => {
                    let remaining = if c.end - t.v > c.shortest {
                        D::c(c.end) - t
                    } else {
                        D::c(c.shortest)
                    };
                    (slip.clamp(0.0, f64::INFINITY) + c.bias) / (remaining * self.mode.ratio)
                }
                None => D::c(self.mode.closing_accel),
            },
            _ => D::c(0.0),
        }
    }

    /// The clutch torque the TCU asks for (before the clutch's capacity).
    /// `accel_at` gives the output-shaft acceleration the plant would have
    /// for a given clutch torque (for the feedback on measured acceleration);
    /// `None` means the clutch torque does not follow the request at once
    /// (dry clutch), and `measured` is used instead.
    fn clutch_request(&self, t: D, wo: D, slip: D, load: D, measured: Option<D>) -> D {
        let phase = self.mode.phase;
        let tau = |t: D| {
            (t - self.mode.phase_start) / (self.mode.phase_end - self.mode.phase_start).max(1e-12)
        };
        // The control law (feed-forward plus feedback) scaled by `share`:
        // 1 while accelerating or holding, rising from 0 to 1 over the touch
        // phase so that the torque reaches the law's value at the ramp start
        // without a step.
        let law = |share: D| -> D {
            let alpha = self.commanded_output_accel(t, slip);
            let ff = self.feed_forward_torque(alpha, wo);
            let g = self.mode.ratio;
            let k = self.feedback_gain * self.feed_forward.inertia_term(g);
            match measured {
                Some(acc) => share * (ff + (alpha - acc) * k),
                None => {
                    // Ideal clutch: the transmitted torque is the request,
                    // and the measured acceleration depends on it. Solving
                    // T = s [FF + k (alpha - (f g T - C w_o - L) / J)] for T
                    // closes the algebraic loop exactly. The mesh's
                    // efficiency factor f depends on the direction of the
                    // power the solution sends through it: the measured
                    // acceleration rises with T, so exactly one direction is
                    // consistent; forward is tried first.
                    let p = &self.drive;
                    let eta = p.gearbox.efficiency;
                    let solve = |f: D| {
                        let j_f = f * (g * g * p.gearbox.input_inertia) + p.output_side_inertia();
                        let c_f = f * (g * g * p.gearbox.input_damping) + p.gearbox.output_damping;
                        let numerator = share * (ff + alpha * k + (wo * c_f + load) * k / j_f);
                        numerator / (share * f * (k * g) / j_f + 1.0)
                    };
                    let forward = solve(self.directed_efficiency(eta, 1.0, wo));
                    if eta == 1.0
                        || self
                            .mesh_direction(forward, wo, load, p.gearbox.input_inertia)
                            .v
                            >= 0.0
                    {
                        forward
                    } else {
                        solve(self.directed_efficiency(eta, -1.0, wo))
                    }
                }
            }
        };
        match phase {
            PhaseKind::Ramp | PhaseKind::Hold | PhaseKind::Run => law(D::c(1.0)),
            PhaseKind::Touch => law(tau(t)),
            PhaseKind::Release => (D::c(1.0) - tau(t)) * self.mode.release_torque,
            _ => D::c(0.0),
        }
    }

    /// A quantity with the sign of the torque in the gear mesh when the
    /// input-shaft torque is `torque` and `coupled` is the inertia turning
    /// with the input shaft (J_i, plus J_m while locked):
    /// `T_mesh = torque - coupled i_g w_o_dot - C_i i_g w_o` with the output
    /// side's own equation for `w_o_dot` gives
    /// `T_mesh (1 + f i_g^2 coupled / J_out) = A`,
    /// `A = torque - C_i i_g w_o + coupled i_g (C_o w_o + L) / J_out`, whatever
    /// the efficiency factor f. Only called with an efficiency below 1, when
    /// a gearbox (so `J_out > 0`) is present.
    fn mesh_direction(&self, torque: D, wo: D, load: D, coupled: f64) -> D {
        let p = &self.drive.gearbox;
        let g = self.mode.ratio;
        let jout = self.drive.output_side_inertia();
        torque - wo * (p.input_damping * g) + (wo * p.output_damping + load) * (coupled * g / jout)
    }

    /// The output side in gear, driven through the mesh by `torque` at the
    /// input shaft (eq. 6 and 8 with the efficiency factor applied against
    /// the power flow): `(J_out + f i_g^2 coupled) w_o_dot = f i_g (torque -
    /// C_i i_g w_o) - C_o w_o - L`. Returns `w_o_dot` and the mesh's loss
    /// `(1 - f) i_g w_o T_mesh`, whose sign is exact: `T_mesh` is computed as
    /// a positive multiple of `A` (`mesh_direction`), and `f` is below 1
    /// exactly when `A` and `w_o` have one sign.
    fn geared(&self, torque: D, wo: D, load: D, coupled: f64) -> (D, f64) {
        let p = &self.drive.gearbox;
        let g = self.mode.ratio;
        let jout = self.drive.output_side_inertia();
        let direction =
            (p.efficiency < 1.0).then(|| self.mesh_direction(torque, wo, load, coupled));
        let f = match direction {
            Some(a) => self.directed_efficiency(p.efficiency, a.v, wo),
            None => D::c(1.0),
        };
        let denominator = f * (g * g * coupled) + jout;
        let output_dot =
            (f * g * (torque - wo * (p.input_damping * g)) - wo * p.output_damping - load)
                / denominator;
        let mesh_loss = match direction {
            Some(a) => (1.0 - f.v) * g * wo.v * (a.v * jout / denominator.v),
            None => 0.0,
        };
        (output_dot, mesh_loss)
    }

    /// Evaluates the drive chain. `force` is the tension difference
    /// `F_1 - F_2` at the drive pulley.
    pub fn drive_eval(&self, t: f64, y: &[f64], force: f64) -> DriveEval {
        let free = self.drive_eval_free(t, y, force);
        if self.mode.holdback_locked || self.mode.brake_locked {
            self.held(free)
        } else {
            free
        }
    }

    /// The chain held by its locked holdback (docs/model.md, "Holdback"):
    /// the output shaft is at rest (`w_o = 0`, `w_o_dot = 0`), with it the
    /// input shaft in gear and the motor while the clutch is locked. The
    /// holdback's torque is what the free chain's output equation lacks to
    /// keep it at rest: `T_hb = -J_eff w_o_dot,free` at the output shaft,
    /// `J_eff = J_out + i_g^2 J_coupled` (`J_coupled` the input shaft, with
    /// the rotor while locked; the efficiency factors are 1 at rest), and
    /// `i_r` times that at the pulley shaft. It is linear in the free
    /// acceleration, so its derivatives (the Jacobian's) follow from it.
    ///
    /// A stuck brake holds the chain the same way (docs/model.md, "The
    /// brake"): the torque is then the brake's, `J_eff w_o_dot,free` at the
    /// output shaft (positive against forward rotation), referred to its
    /// shaft: `i_r` times it at the pulley, itself at the reducer's input,
    /// `1 / i_g` times it at the motor (a motor-shaft brake is on a drive
    /// without a clutch, whose motor is geared to the output shaft).
    fn held(&self, mut d: DriveEval) -> DriveEval {
        let p = &self.drive;
        let in_gear = self.mode.gear.is_some();
        let coupled = if self.mode.locked {
            p.gearbox.input_inertia + p.motor_inertia
        } else {
            p.gearbox.input_inertia
        };
        let g = self.mode.ratio;
        let effective = if in_gear {
            p.output_side_inertia() + g * g * coupled
        } else {
            p.output_side_inertia()
        };
        let needed = d.output_dot * effective;
        if self.mode.brake_locked {
            d.brake_held_torque = match self.brake.map(|b| b.on) {
                Some(Shaft::Pulley) | None => needed * p.reducer.ratio,
                Some(Shaft::ReducerInput) => needed,
                Some(Shaft::Motor) => needed / g,
            };
        } else {
            d.holdback_torque = -needed * p.reducer.ratio;
        }
        let zero = D::c(0.0);
        d.output_dot = zero;
        if in_gear {
            d.input_dot = zero;
            if self.mode.locked {
                d.motor_dot = zero;
                // The locked clutch passes the motor's torque, the rotor
                // no longer accelerating.
                d.clutch_torque = d.motor_torque;
            }
        }
        d
    }

    /// [`drive_eval`](Self::drive_eval) without the holdback's lock.
    fn drive_eval_free(&self, t: f64, y: &[f64], force: f64) -> DriveEval {
        let l = self.block;
        let p = &self.drive;
        let t = D::var(t, I_T);
        let wm = D::var(y[l.motor_speed], I_WM);
        let wi = D::var(y[l.input_speed], I_WI);
        let wo = D::var(y[l.output_speed], I_WO);
        let xa = D::var(l.actuator.map_or(0.0, |i| y[i]), I_XA);
        let z = D::var(l.speed_loop.map_or(0.0, |i| y[i]), I_Z);
        let force = D::var(force, I_L);
        // A brake on the pulley shaft or the reducer's input loads the
        // output shaft as the belt does (through a rigid reducer: it acts on
        // the pulley's side); one on the motor shaft takes its torque from
        // the motor's.
        let (brake_on_output, brake_on_motor) = self.brake_loads(t);
        let brake_loss = brake_on_output.v * wo.v + brake_on_motor.v * wm.v;
        let load = self.reducer_load(force, wo) + brake_on_output;
        // The reducer passes L w_o in and (F_1 - F_2) v_rim out; written as
        // a product whose sign is exact (see `directed_efficiency`).
        let reducer_loss = {
            let f = self
                .directed_efficiency(p.reducer.efficiency, force.v, wo)
                .v;
            force.v * self.rho * wo.v * (1.0 / f - 1.0)
        };
        let (motor_torque, speed_loop_dot) = self.motor_torque(t, wm, z);
        // What turns the motor shaft: the motor's torque less a brake on it.
        let shaft_torque = motor_torque - brake_on_motor;
        let g = self.mode.ratio;
        let (jm, ji, ci, co) = (
            p.motor_inertia,
            p.gearbox.input_inertia,
            p.gearbox.input_damping,
            p.gearbox.output_damping,
        );
        let jout = p.output_side_inertia();
        let in_gear = self.mode.gear.is_some();
        // The slip the TCU measures (a state difference; only used by the
        // slip-closing law of a motor with rotor inertia).
        let slip = wm - wi;
        let commanded_output_accel = self.commanded_output_accel(t, slip).v;
        let zero = D::c(0.0);

        // Actuator travel of a dry clutch follows its command with a first-order lag.
        let actuator = |command: D| -> D {
            match &p.clutch {
                ClutchModel::Dry(d) => (command - xa) / d.actuator_time,
                _ => zero,
            }
        };
        // Without power (a stop phase) the actuator neither opens nor closes
        // the clutch: its travel, and with it eq. 7's torque, stays where
        // the stop found it (docs/model.md, "Stops during the start").
        let held_actuator = |rate: D| -> D {
            if self.mode.phase.is_power_off() {
                zero
            } else {
                rate
            }
        };
        // The travel command for a requested torque. A request of no torque
        // holds the clutch at its touch point, where eq. 7 transmits nothing,
        // not fully open: `travel_for` jumps from 0 to the touch point as the
        // request passes zero, and a slipping clutch whose request hovers
        // there (the tail's of the generator's seed 7002, in its holds) made
        // the actuator's rate jump by `x_0 / tau_a`, on which the Newton
        // iteration failed 35,000 times. The clutch is fully open only where
        // the programme opens it (`run::clutch_commanded_open`).
        let dry_travel_for = |torque: D| -> D {
            match &p.clutch {
                ClutchModel::Dry(d) => {
                    let x = d.travel_for(torque.v).max(d.touch_point);
                    let slope = d.torque_slope(x);
                    let inside = torque.v > 0.0 && x < d.max_travel && slope > 0.0;
                    torque.map(x, if inside { 1.0 / slope } else { 0.0 })
                }
                _ => zero,
            }
        };

        if self.mode.locked {
            let (motor_dot, input_dot, output_dot, clutch_torque, mesh_loss);
            let mut synchroniser_loss = 0.0;
            if in_gear {
                let (accel, loss) = self.geared(shaft_torque, wo, load, ji + jm);
                output_dot = accel;
                mesh_loss = loss;
                motor_dot = output_dot * g;
                input_dot = motor_dot;
                clutch_torque = shaft_torque - output_dot * (jm * g);
            } else {
                let ts = self.synchroniser_torque(wi, wo, jm + ji);
                synchroniser_loss = self.synchroniser_power(ts, wi, wo);
                motor_dot = (shaft_torque - wi * ci - ts) / (jm + ji);
                input_dot = motor_dot;
                output_dot = (-(wo * co) - load + ts * self.synchroniser_ratio()) / jout;
                clutch_torque = shaft_torque - motor_dot * jm;
                mesh_loss = 0.0;
            }
            let (limit, actuator_dot) = match &p.clutch {
                ClutchModel::None => (f64::INFINITY, zero),
                // In the release the TCU lowers the ideal clutch's torque
                // from the torque it held to zero: stuck, it holds what the
                // locked system needs up to that falling ramp, and breaks
                // away (the root) in the direction of that torque.
                // With the power off it holds up to the limit it had at the
                // stop (`Mode::stop_clutch_torque`).
                ClutchModel::TorqueControlled { capacity } => {
                    let limit = if self.mode.phase == PhaseKind::Release {
                        self.clutch_request(t, wo, slip, load, Some(zero)).v
                    } else if self.mode.phase.is_power_off() {
                        self.mode.stop_clutch_torque
                    } else {
                        *capacity
                    };
                    (limit.min(*capacity), zero)
                }
                ClutchModel::Dry(d) => {
                    // Locked, the actuator is held at full travel, except
                    // while the programme opens the clutch: in the release it
                    // follows the falling torque, then it goes to open, and
                    // the lock breaks when eq. 7 can no longer carry the
                    // torque (or, at the latest, when the opening phases
                    // begin: `run::enter_phase`). With the power off the
                    // actuator holds its travel (`held_actuator`).
                    let command = if self.mode.phase == PhaseKind::Release {
                        dry_travel_for(self.clutch_request(t, wo, slip, load, Some(zero)))
                    } else if crate::run::clutch_commanded_open(self.mode.phase) {
                        zero
                    } else {
                        D::c(d.max_travel)
                    };
                    (d.torque_at(xa.v), held_actuator(actuator(command)))
                }
            };
            return DriveEval {
                motor_dot,
                input_dot,
                output_dot,
                actuator_dot,
                motor_torque,
                clutch_torque,
                clutch_limit: limit,
                mesh_loss,
                reducer_loss,
                synchroniser_loss,
                speed_loop_dot,
                commanded_output_accel,
                motor_speed: wm.v,
                holdback_torque: D::c(0.0),
                brake_loss,
                brake_held_torque: D::c(0.0),
            };
        }

        // Slipping: the clutch passes its torque in the direction of slip.
        let plant_accel = |tc: D| self.geared(tc, wo, load, ji).0;
        let request_of = |law: D| match self.mode.closing_on_curve {
            Some(c) if self.mode.phase == PhaseKind::Run => {
                let share = ((t - c.start) / c.time.max(1e-12)).clamp(0.0, 1.0);
                let on_curve = self.motor_torque(t, wi - c.bias, z).0;
                law + (on_curve - law) * share
            }
            _ => law,
        };
        let (clutch_torque, limit, actuator_dot) = match &p.clutch {
            ClutchModel::TorqueControlled { capacity } => {
                let request = if self.mode.phase.is_power_off() {
                    D::c(self.mode.stop_clutch_torque)
                } else if in_gear {
                    request_of(self.clutch_request(t, wo, slip, load, None))
                } else {
                    zero
                };
                let tc = request.clamp(0.0, *capacity);
                (tc * self.mode.slip_dir, tc.v, zero)
            }
            ClutchModel::Dry(d) => {
                let capacity = xa.map(d.torque_at(xa.v), d.torque_slope(xa.v));
                let tc = capacity * self.mode.slip_dir;
                let request = if in_gear {
                    request_of(self.clutch_request(t, wo, slip, load, Some(plant_accel(tc))))
                } else {
                    zero
                };
                // Fully open where the programme opens the clutch (out of
                // gear the request is zero), at least at the touch point
                // otherwise.
                let command = if in_gear && !crate::run::clutch_commanded_open(self.mode.phase) {
                    dry_travel_for(request.clamp(0.0, f64::INFINITY))
                } else {
                    zero
                };
                (tc, capacity.v, held_actuator(actuator(command)))
            }
            ClutchModel::None => (zero, f64::INFINITY, zero),
        };
        // A motor without rotor inertia cannot turn on its own: its speed is
        // set by the torque the clutch draws (the inverse of its curve), its
        // state is not integrated, and it cannot give more than its maximum.
        let (motor_torque, clutch_torque, motor_dot, motor_speed, speed_loop_dot) =
            if jm <= 0.0 && self.model.mode.phase.is_power_off() {
                // With the power off such a rotor has no torque, so the clutch
                // can pass none (whatever clamp it holds: nothing reacts it);
                // the massless rotor turns with the input shaft. Taking its
                // speed from the motor curve instead would let the clutch draw
                // the curve's torque from a motor without power.
                (zero, zero, zero, wi.v, zero)
            } else if jm <= 0.0 {
                let cap = p.motor.max_torque();
                let tc = clutch_torque.clamp(-cap, cap);
                let (speed, loop_dot) = match &p.motor {
                    MotorModel::Kloss(k) => (k.speed_for_torque(tc.v), zero),
                    MotorModel::Vfd(v) => {
                        // The loop's error is what its law needs for this torque:
                        // `e = (T - z) / K_p` inside the limit.
                        let reference = self.vfd_reference(v, t);
                        let speed = v.speed_for_torque(reference.v, tc.v, z.v);
                        let error = (tc - z) / v.speed_gain;
                        (speed, error * v.integral_gain())
                    }
                };
                (tc, tc, zero, speed, loop_dot)
            } else {
                (
                    motor_torque,
                    clutch_torque,
                    (shaft_torque - clutch_torque) / jm,
                    wm.v,
                    speed_loop_dot,
                )
            };
        let (input_dot, output_dot, mesh_loss, synchroniser_loss) = if in_gear {
            let (output_dot, mesh_loss) = self.geared(clutch_torque, wo, load, ji);
            (output_dot * g, output_dot, mesh_loss, 0.0)
        } else {
            let ts = self.synchroniser_torque(wi, wo, ji);
            (
                (clutch_torque - wi * ci - ts) / ji,
                (-(wo * co) - load + ts * self.synchroniser_ratio()) / jout,
                0.0,
                self.synchroniser_power(ts, wi, wo),
            )
        };
        DriveEval {
            motor_dot,
            input_dot,
            output_dot,
            actuator_dot,
            motor_torque,
            clutch_torque,
            clutch_limit: limit,
            mesh_loss,
            reducer_loss,
            synchroniser_loss,
            speed_loop_dot,
            commanded_output_accel,
            motor_speed,
            holdback_torque: D::c(0.0),
            brake_loss,
            brake_held_torque: D::c(0.0),
        }
    }

    /// The ratio of the gear the synchroniser engages: the gear of the step
    /// the shift leads into (shift phases belong to that step).
    /// The drive's own gear table gives the ratio (a further AMT drive's
    /// may differ from the programme drive's).
    fn synchroniser_ratio(&self) -> f64 {
        self.programme
            .steps
            .get(self.mode.step)
            .and_then(|step| self.drive.gearbox.ratios.get(step.gear))
            .copied()
            .unwrap_or(self.mode.ratio)
    }

    /// The synchroniser's friction torque on the input shaft during
    /// `EngageGear`, N*m (its reaction, `i_g T_s`, acts on the output side).
    /// It is viscous in the slip `w_i - i_g w_o`, so it always opposes the
    /// slip and its power `T_s (w_i - i_g w_o)` is a loss. Its coefficient
    /// `c_s = J_in / tau`, `tau = duration / 6`, makes the slip decay at
    /// least as fast as `exp(-t / tau)`:
    ///
    /// ```text
    /// slip_dot = -T_s (1/J_in + i_g^2/J_out,eff) <= -slip / tau
    /// ```
    ///
    /// whatever share of the reaction the output side passes on to the belt
    /// (J_out,eff is the output side's inertia with as much of the belt as
    /// follows it; a stiff belt makes it large, so the coefficient is sized
    /// for the input shaft alone), and at most 0.25 % of the slip is left
    /// when the gear is engaged; the plastic impact at `CloseGap`
    /// (`synchroniser::impact`) removes that remainder. Momentum flows
    /// between the shafts over the phase, while the elastic belt takes part;
    /// an instantaneous impact of the whole difference would exclude the belt
    /// and jolt the pulley (docs/model.md, "Synchroniser"). `input_inertia`
    /// is the input shaft's (with the motor's when the clutch is locked).
    fn synchroniser_torque(&self, wi: D, wo: D, input_inertia: f64) -> D {
        if self.mode.phase != PhaseKind::EngageGear {
            return D::c(0.0);
        }
        let coefficient = crate::synchroniser::coefficient(
            input_inertia,
            self.mode.phase_end - self.mode.phase_start,
        );
        let g = self.synchroniser_ratio();
        (wi - wo * g) * coefficient
    }

    /// The synchroniser's loss, `T_s (w_i - i_g w_o)`, W: a square times a
    /// positive coefficient, so >= 0 exactly.
    fn synchroniser_power(&self, ts: D, wi: D, wo: D) -> f64 {
        ts.v * (wi.v - self.synchroniser_ratio() * wo.v)
    }
}
