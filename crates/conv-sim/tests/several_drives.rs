//! Several drives against results derived without the simulator
//! (docs/validation.md, "Several drives"): a drive split into two like
//! halves gives the one drive's belt response, a tail drive's settled
//! tensions are the loop's statics, droop shares by the speed the drives
//! have in common, and the energy balance of a two-drive run closes.

mod common;

use conv_sim::SimResult;

fn run(relative: &str) -> SimResult {
    conv_sim::simulate(&common::load_scenario(relative), &mut |_| {}).expect("simulation runs")
}

/// The trace column `name`.
fn series(r: &SimResult, name: &str) -> Vec<f64> {
    r.trace
        .columns()
        .into_iter()
        .find(|c| c.name == name)
        .unwrap_or_else(|| panic!("no column {name}"))
        .values
        .to_vec()
}

/// The mean of the last `count` values: the settled value of a signal
/// whose residual ringing is well below the tolerance.
fn settled(values: &[f64], count: usize) -> f64 {
    let tail = &values[values.len() - count..];
    tail.iter().sum::<f64>() / count as f64
}

fn largest_gap(a: &[f64], b: impl Fn(usize) -> f64) -> f64 {
    a.iter()
        .enumerate()
        .map(|(i, v)| (v - b(i)).abs())
        .fold(0.0, f64::max)
}

#[test]
fn two_like_drives_sharing_one_to_one_give_the_one_drives_belt_response() {
    // The one drive and its two halves have the same pulley inertia at the
    // head and at `head2` (1,000 kg at each rim), and together the same
    // torque law: the master's loop has half the gain and its integral
    // half the state, and the follower adds as much again. So the belt
    // cannot tell them apart, and each half carries half the torque.
    let one = run("tests/scenarios/tandem-one-drive.conv");
    let two = run("tests/scenarios/tandem-two-drives.conv");
    assert_eq!(one.trace.time, two.trace.time, "the same output times");
    // The follower's coupling to its master is in the band here (they are
    // neighbours in the state order): without it Newton's iteration failed
    // to converge 6,041 times and the run took 10,674 steps against the one
    // drive's 867.
    assert!(
        two.stats.steps <= 2 * one.stats.steps,
        "two drives took {} steps, one drive {} (nonlinear failures {})",
        two.stats.steps,
        one.stats.steps,
        two.stats.nonlin_conv_fails
    );
    same_belt_response(&one, &two, 3.0, 0.005);
    let whole = series(&one, "head.motor_torque");
    let peak_torque = whole.iter().map(|t| t.abs()).fold(0.0, f64::max);
    for half in ["head.motor_torque", "second.motor_torque"] {
        let torque = series(&two, half);
        let gap = largest_gap(&torque, |i| 0.5 * whole[i]);
        assert!(
            gap <= 0.005 * 0.5 * peak_torque,
            "{half} differs from half the one drive's torque by {gap} N*m (peak half {} N*m)",
            0.5 * peak_torque
        );
    }
}

#[test]
fn a_followers_torque_is_its_ratio_times_the_masters_at_every_output() {
    let r = run("tests/scenarios/head-tail-statics.conv");
    let master = series(&r, "head.motor_torque");
    let follower = series(&r, "tail.motor_torque");
    for (i, (m, f)) in master.iter().zip(&follower).enumerate() {
        assert!(
            (f - 0.5 * m).abs() <= 1e-9 * m.abs().max(1.0),
            "output {i}: follower {f} N*m, master {m} N*m"
        );
    }
}

#[test]
fn a_tail_drives_settled_tensions_are_the_loops_statics() {
    // Settled at constant speed every node balances: the tension rises by
    // each unit's running resistance in the direction of travel (the belt
    // leaves the head on the return strand, turns round the tail and comes
    // back on the carrying strand), and falls by a drive's force across its
    // pulley. The gravity take-up behind the head holds the head's loose
    // side at F_t / 2. The two like chains pass the same fraction of their
    // motor torque to the belt (the same reducer, the same speed), so the
    // follower's 1:2 torque is a 1:2 force: F_tail = r R / (1 + r),
    // F_head = R / (1 + r), with R = R_carry + R_return the whole
    // resistance at speed (the tanh smoothing is 1 to 1e-100 at 3 m/s).
    let (take_up, r_carry, r_return, ratio) = (80e3, 30e3, 10e3, 0.5);
    let resistance = r_carry + r_return;
    let f_tail = ratio * resistance / (1.0 + ratio);
    let head_loose = take_up / 2.0;
    let tail_tight = head_loose + r_return;
    let tail_loose = tail_tight - f_tail;
    let head_tight = tail_loose + r_carry;
    let r = run("tests/scenarios/head-tail-statics.conv");
    for (name, hand) in [
        ("head.loose_tension", head_loose),
        ("tail.tight_tension", tail_tight),
        ("tail.loose_tension", tail_loose),
        ("head.tight_tension", head_tight),
    ] {
        let value = settled(&series(&r, name), 20);
        assert!(
            (value - hand).abs() <= 0.005 * hand,
            "{name}: settled {value} N, hand statics {hand} N"
        );
    }
}

#[test]
fn droop_shares_the_load_by_the_speed_each_drive_runs_at() {
    // Two like drives with speed loops of their own and the same droop d,
    // settled: each loop's integral has removed its error, so each motor
    // runs on its droop line w_k = w_ref - c T_k, c = d w_rated / T_lim
    // (the reference is the rated speed once the curve has ended). The
    // belt has one speed, so the two motors differ only by the creep of the
    // belt on their pulleys, u_k / rho: the torques differ by
    // (u_tail - u_head) / (rho c), and nearly share the load equally.
    let r = run("tests/scenarios/head-tail-droop.conv");
    let rated = 1485.0 * std::f64::consts::PI / 30.0;
    let (droop, limit) = (0.05, 4000.0);
    let c = droop * rated / limit;
    let rho = 0.5 / (rated * 0.5 / 3.0);
    let at = |name: &str| settled(&series(&r, name), 20);
    for drive in ["head", "tail"] {
        let torque = at(&format!("{drive}.motor_torque"));
        let speed = at(&format!("{drive}.motor_speed"));
        let line = rated - c * torque;
        assert!(
            (speed - line).abs() <= 1e-5 * rated,
            "{drive}: motor at {speed} rad/s, its droop line at {torque} N*m gives {line} rad/s"
        );
    }
    let (head, tail) = (at("head.motor_torque"), at("tail.motor_torque"));
    let creep = at("tail.pulley_slip_speed") - at("head.pulley_slip_speed");
    let expected_gap = creep / (rho * c);
    assert!(
        ((head - tail) - expected_gap).abs() <= 0.005 * head,
        "torques {head} and {tail} N*m differ by {}, the creep by {expected_gap} N*m",
        head - tail
    );
    // And the force they share is the loop's resistance (hand statics).
    let force =
        |drive: &str| at(&format!("{drive}.tight_tension")) - at(&format!("{drive}.loose_tension"));
    let total = force("head") + force("tail");
    assert!(
        (total - 40e3).abs() <= 0.005 * 40e3,
        "drive forces sum to {total} N, the resistance is 40 kN"
    );
}

#[test]
fn the_two_drive_examples_energy_balance_closes() {
    let r = run("../../examples/two-drives/head-tail.conv");
    let e = &r.summary.energy;
    assert!(
        e.relative_residual.abs() <= 1e-3,
        "energy balance residual {} of the motor work",
        e.relative_residual
    );
    // Each pulley's slip heat is a quadrature of its own; they add up to
    // the balance's one.
    let own: f64 = ["head", "tail"]
        .iter()
        .map(|d| {
            *series(&r, &format!("{d}.pulley_slip_heat"))
                .last()
                .expect("outputs")
        })
        .sum();
    assert!(
        (own - e.pulley_slip_heat).abs() <= 1e-9 * e.pulley_slip_heat.abs().max(1.0),
        "the drives' slip heats add up to {own} J, the balance has {} J",
        e.pulley_slip_heat
    );
    for (name, loss) in [
        ("drive losses", e.drive_losses),
        ("belt damping", e.belt_damping),
        ("resistance", e.resistance_work),
        ("pulley slip heat", e.pulley_slip_heat),
    ] {
        assert!(loss >= 0.0, "{name} {loss} J");
    }
}

#[test]
fn a_delayed_drive_gives_no_torque_before_its_start_delay() {
    let mut s = common::load_scenario("tests/scenarios/head-tail-statics.conv");
    let tail = drive_index(&s, "tail");
    let delay = 5.0;
    s.drives[tail].start_delay.si = delay;
    let r = conv_sim::simulate(&s, &mut |_| {}).expect("simulation runs");
    let master = series(&r, "head.motor_torque");
    let follower = series(&r, "tail.motor_torque");
    let (mut before, mut after) = (0, 0);
    for (i, &t) in r.trace.time.iter().enumerate() {
        if t < delay - 1e-9 {
            before += 1;
            assert_eq!(follower[i], 0.0, "t = {t} s, before the switch-on");
        } else {
            after += 1;
            assert!(
                (follower[i] - 0.5 * master[i]).abs() <= 1e-9 * master[i].abs().max(1.0),
                "t = {t} s: follower {} N*m, master {} N*m",
                follower[i],
                master[i]
            );
        }
    }
    assert!(
        before > 10 && after > 10,
        "{before} outputs before, {after} after"
    );
    assert!(
        r.stats.reinits >= 2,
        "the solver restarts at the switch-on ({} reinits)",
        r.stats.reinits
    );
}

/// The analytic Jacobian of a model with several drives against central
/// differences, at a state where every drive turns and every belt node moves
/// at about the belt speed: the further drives' rows, their tensions'
/// columns and a follower's entries in its master's columns. Those entries
/// are left out only where they fall outside the band
/// (`Model::follower_pattern`, a tail follower); there the difference is
/// expected and nothing else may differ.
fn jacobian_matches_differences(relative: &str) {
    jacobian_matches_differences_with(relative, &|_| {});
}

/// [`jacobian_matches_differences`] with the model's discrete state set by
/// `modes` first (a clutch locked or slipping).
fn jacobian_matches_differences_with(relative: &str, modes: &dyn Fn(&mut conv_sim::model::Model)) {
    let s = common::load_scenario(relative);
    let mut model = conv_sim::model::Model::new(&s).expect("model builds");
    modes(&mut model);
    let l = model.layout.clone();
    let n = l.len;
    let mut y = model.initial_state();
    let mut seed = 0x5eed_u64;
    let mut next = || {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((seed >> 11) as f64) / ((1u64 << 53) as f64) * 2.0 - 1.0
    };
    for (k, b) in l.drives.iter().enumerate() {
        let rho = model.drive_rho(k);
        y[b.output_speed] = (2.0 + 0.1 * next()) / rho;
        y[b.motor_speed] = y[b.output_speed];
        y[b.input_speed] = y[b.output_speed];
        y[b.output_angle] = 0.01 * next() / rho;
        y[b.pulley_slip_speed] = 1e-4 * next();
        if let Some(z) = b.speed_loop {
            y[z] = 300.0 * next();
        }
        // A slipping clutch: the motor ahead of the input shaft.
        y[b.motor_speed] *= 1.0 + 0.05 * (1.0 + next());
        if let Some(a) = b.actuator {
            y[a] = 0.006 + 0.001 * next();
        }
    }
    for i in 1..l.nodes {
        if l.is_belt_node(i) {
            y[l.node_x[i]] = 0.01 * next();
            y[l.node_v[i]] = 2.0 + 0.1 * next();
        }
    }
    let t = 5.0;
    let mut dense = vec![0.0; n * n];
    {
        let mut jac = conv_cvode::JacobianMut::from_dense(&mut dense, n);
        model.eval_jacobian(t, &y, &mut jac);
    }
    let left_out: Vec<(usize, usize)> = model
        .follower_pattern()
        .into_iter()
        .filter(|&(r, c)| c > r + model.upper || r > c + model.lower)
        .collect();
    for col in 0..l.quadrature {
        let h = 1e-6 * y[col].abs().max(0.1);
        let (mut plus, mut minus) = (y.clone(), y.clone());
        plus[col] += h;
        minus[col] -= h;
        let (mut fp, mut fm) = (vec![0.0; n], vec![0.0; n]);
        model.eval_rhs(t, &plus, &mut fp);
        model.eval_rhs(t, &minus, &mut fm);
        for row in 0..l.quadrature {
            let fd = (fp[row] - fm[row]) / (2.0 * h);
            let an = dense[col * n + row];
            if left_out.contains(&(row, col)) {
                assert_eq!(an, 0.0, "a left-out entry is zero");
                continue;
            }
            let scale = fd.abs().max(an.abs()).max(1e-6);
            // The difference quotient's own roundoff: the rates it divides
            // are known to a few ulps each.
            let roundoff = 4.0 * f64::EPSILON * fp[row].abs().max(fm[row].abs()) / h;
            assert!(
                (fd - an).abs() <= 1e-5 * scale + 1e-7 + roundoff,
                "{relative}: d({})/d({}) analytic {an} vs difference {fd}",
                l.name(row, &[]),
                l.name(col, &[]),
            );
        }
    }
}

#[test]
fn a_tandems_jacobian_matches_differences_follower_entries_included() {
    jacobian_matches_differences("tests/scenarios/tandem-two-drives.conv");
}

#[test]
fn a_tail_drives_jacobian_matches_differences() {
    jacobian_matches_differences("tests/scenarios/head-tail-statics.conv");
    jacobian_matches_differences("tests/scenarios/head-tail-droop.conv");
}

#[test]
fn the_papers_amt_drive_split_into_two_like_halves_gives_its_belt_response() {
    // The one AMT drive and its two halves (tests/scenarios/li2022-tandem-*):
    // each half has half the motor's breakdown torque at the same speeds, half
    // the clutch capacity and half the AMT's and reducer's inertias and
    // damping; each pulley has what the one drive's head pulley has, and the
    // one-drive belt has its rim mass as the idler `head2`. The one TCU asks
    // each clutch for its share of eq. 23 - half the belt, its own chain -
    // so together they ask what the one drive asks, and the belt cannot tell
    // them apart. Their torques need not be half each at every instant: while
    // both clutches are locked each motor sits on its own Kloss curve (682
    // N*m per rad/s), and a millimetre per second between the two pulleys'
    // rims (creep, the link between them) moves the two halves apart by
    // hundreds of N*m in opposite directions; over the start each does half
    // the work.
    let one = run("tests/scenarios/li2022-tandem-one-amt.conv");
    let two = run("tests/scenarios/li2022-tandem-two-amt.conv");
    assert_eq!(one.trace.time, two.trace.time, "the same output times");
    same_belt_response(&one, &two, 4.32, 0.03);
    // The torque the belt sees is the two clutches' sum.
    let whole = series(&one, "head.clutch_torque");
    let peak_torque = whole.iter().map(|t| t.abs()).fold(0.0, f64::max);
    let (a, b) = (
        series(&two, "head.clutch_torque"),
        series(&two, "second.clutch_torque"),
    );
    let sum_gap = largest_gap(&whole, |i| a[i] + b[i]);
    assert!(
        sum_gap <= 0.03 * peak_torque,
        "the halves' clutch torques add up to within {sum_gap} N*m of the one drive's (peak {peak_torque} N*m)"
    );
    // Each half does half the one drive's motor work.
    let work = |r: &SimResult, name: &str| {
        let torque = series(r, &format!("{name}.motor_torque"));
        let speed = series(r, &format!("{name}.motor_speed"));
        let dt = r.trace.time[1] - r.trace.time[0];
        torque
            .iter()
            .zip(&speed)
            .map(|(t, w)| t * w * dt)
            .sum::<f64>()
    };
    let whole_work = work(&one, "head");
    for half in ["head", "second"] {
        let w = work(&two, half);
        assert!(
            (w - 0.5 * whole_work).abs() <= 0.03 * 0.5 * whole_work,
            "{half} did {w} J, half the one drive's is {} J",
            0.5 * whole_work
        );
    }
    // Both shares are recorded as such.
    let sharing: Vec<&str> = two.summary.drives.iter().map(|d| d.sharing).collect();
    assert_eq!(sharing, ["programme", "programme_share"]);
}

#[test]
fn two_amt_drives_energy_balance_closes_and_each_clutch_heat_is_its_own() {
    let r = run("tests/scenarios/li2022-tandem-two-amt.conv");
    let e = &r.summary.energy;
    assert!(
        e.relative_residual.abs() <= 1e-3,
        "energy balance residual {} of the motor work",
        e.relative_residual
    );
    for (name, loss) in [
        ("clutch heat", e.clutch_heat),
        ("drive losses", e.drive_losses),
        ("belt damping", e.belt_damping),
        ("resistance", e.resistance_work),
        ("pulley slip heat", e.pulley_slip_heat),
    ] {
        assert!(loss >= 0.0, "{name} {loss} J");
    }
    // Each clutch's heat is a quadrature of its own, never falling, and the
    // two add up to the balance's one.
    let mut own = 0.0;
    for d in ["head", "second"] {
        let heat = series(&r, &format!("{d}.clutch_heat"));
        for pair in heat.windows(2) {
            assert!(
                pair[1] >= pair[0] - 1e-6 * pair[0].abs().max(1.0),
                "{d}: clutch heat falls"
            );
        }
        let last = *heat.last().expect("outputs");
        assert!(last > 0.0, "{d}'s clutch slipped, so it heated");
        own += last;
    }
    assert!(
        (own - e.clutch_heat).abs() <= 1e-9 * e.clutch_heat.abs().max(1.0),
        "the drives' clutch heats add up to {own} J, the balance has {} J",
        e.clutch_heat
    );
}

#[test]
fn a_further_amt_drives_belt_slip_root_fires_when_the_rigid_belts_statics_say() {
    // tests/scenarios/head-tail-amt-slip.conv: two like AMT drives, the
    // tail's pulley with mu = 0.1. The belt is stiff enough to move as one
    // body, so while both pulleys grip it accelerates at the programme's
    // a(t), and each drive's pulley passes its half of the rigid belt's
    // eq. 23 (the TCU's law for its share): F_grip = (M a + F_f) / 2, M the
    // belt with the belt lying on both pulleys. The tail pulls the return
    // strand, which leaves the head at the take-up's F_t / 2, so its tight
    // side is F_1 = F_t / 2 + R_return + m_return a; the belt on the tail
    // pulley (m_w) takes F_grip - (F_1 - F_2) = m_w a. The grip law is
    // F_grip = F_cap tanh(u / v_c), F_cap = F_2 (e^(mu alpha) - 1) (eq. 14),
    // quasi-static but for one effect: as the creep grows, the tail's rim
    // runs ahead of its belt, and its chain (m_c at the rim: J_i i_g^2 plus
    // the output side, over (r_d / i_r)^2) takes part of the clutch's torque,
    // so the grip lags the share. With `feedback_gain = 0` the ideal clutch
    // passes eq. 23 exactly, its own chain's part m_c a_cmd included, so the
    // rigid system is two equations:
    //   m_c (a_rim - a_cmd) = (M a_cmd + F_f) / 2 - F_grip   (tail chain)
    //   M a_b = F_grip,head + F_grip - F_f,  F_grip,head = (M a_cmd + F_f) / 2
    //           + m_c (a_cmd - a_b)   (the head grips: its rim is the belt)
    // with u' = a_rim - a_b; the belt slips when u reaches 3 v_c.
    // Integrated here by explicit Euler in 1 us steps (the grip's time
    // constant m_w v_c / F_cap is 50 us).
    // Gear 1's ramp rises as a(t) = 4 a_max (t - t_0) / T_1 with
    // a_max = v_1 / (0.75 T_1) (eq. 5), v_1 = n_rated r_d / (i_g i_r); the
    // creep speed v_c is the default 1 mm/s.
    let (take_up, resistance, friction, wrap) = (7000.0, 1000.0, 0.1, std::f64::consts::PI);
    let (m_strand, length, radius) = (2000.0, 50.0, 0.5);
    // Resistance shared by moving mass: half on each strand.
    let r_return = resistance / 2.0;
    // The belt on each of the two pulleys: 40 kg/m over r alpha.
    let wrap_mass = m_strand / length * radius * wrap;
    let mass = 2.0 * m_strand + 2.0 * wrap_mass;
    let v1 = 1485.0 * std::f64::consts::PI / 30.0 * radius / (3.888 * 10.0);
    let ramp = 4.0;
    let a_max = v1 / (0.75 * ramp);
    let rho = radius / 10.0;
    let chain_mass = (0.05 * 3.888 * 3.888 + 0.5 + (1.0 + 10.0) / 100.0) / (rho * rho);
    let (creep, euler) = (1e-3, (friction * wrap).exp());
    let onset_after_ramp_start = {
        let (mut t, mut u, mut a_b) = (0.0_f64, 0.0_f64, 0.0_f64);
        let h = 1e-6;
        loop {
            let a_cmd = a_max * 4.0 * t / ramp;
            let share = 0.5 * (mass * a_cmd + resistance);
            let tight = take_up / 2.0 + r_return + m_strand * a_b;
            let grip_law = |loose: f64| loose * (euler - 1.0) * (u / creep).tanh();
            // F_2 = F_1 - F_grip + m_w a_b, and F_grip follows from F_2:
            // solved by fixed-point iteration (a contraction: e^(mu alpha) - 1 < 1).
            let mut grip = 0.0;
            for _ in 0..50 {
                grip = grip_law(tight - grip + wrap_mass * a_b);
            }
            let a_rim = a_cmd + (share - grip) / chain_mass;
            a_b = (share + chain_mass * a_cmd + grip - resistance) / (mass + chain_mass);
            u += h * (a_rim - a_b);
            t += h;
            if u >= 3.0 * creep || t > ramp / 4.0 {
                break t;
            }
        }
    };
    // The grip limit by the quasi-static creep law alone, for comparison:
    // F_grip = tanh(3) F_cap, F_grip = c (F_1 + m_w a), c = q / (1 + q),
    // q = tanh(3) (e^(mu alpha) - 1).
    let q = 3.0_f64.tanh() * (euler - 1.0);
    let c = q / (1.0 + q);
    let a_s = (c * (take_up / 2.0 + r_return) - resistance / 2.0)
        / (mass / 2.0 - c * (m_strand + wrap_mass));
    assert!(
        a_s > 0.0 && a_s < a_max && onset_after_ramp_start < ramp / 4.0,
        "the hand calculation puts the onset in the ramp's rise"
    );
    let quasi_static = a_s * ramp / (4.0 * a_max);
    assert!(
        onset_after_ramp_start > quasi_static,
        "the chain's share delays the slip: {onset_after_ramp_start} s after {quasi_static} s"
    );
    let s = common::load_scenario("tests/scenarios/head-tail-amt-slip.conv");
    let programme = conv_model::programme::Programme::from_scenario(&s).expect("plans");
    let ramp_start = programme.steps[0].ramp_start;
    let onset = ramp_start + onset_after_ramp_start;
    let r = conv_sim::simulate(&s, &mut |_| {}).expect("simulation runs");
    let tail = r
        .summary
        .drives
        .iter()
        .find(|d| d.name == "tail")
        .expect("a tail drive");
    let root = tail
        .first_belt_slip_time
        .expect("the belt slips on the tail pulley");
    // The rigid belt against the elastic belt (its stiffness and damping,
    // the wrap's share of the units' mass): within 2 % of the ramp's rise to
    // the onset (measured: 1.0 %, 6 ms late).
    let rise = onset - ramp_start;
    assert!(
        (root - onset).abs() <= 0.02 * rise,
        "tail belt-slip root at {root} s, the hand statics give {onset} s"
    );
    // The root lies between outputs, before the first output that shows
    // the slip and within one output interval of it.
    let slip_speed = series(&r, "tail.pulley_slip_speed");
    let dt = r.trace.time[1] - r.trace.time[0];
    let grip_limit = conv_sim::pulley_slip::GRIP_LIMIT_IN_CREEP_SPEEDS * 1e-3;
    let sampled = r
        .trace
        .time
        .iter()
        .zip(&slip_speed)
        .find(|(_, u)| u.abs() > grip_limit)
        .map(|(t, _)| *t)
        .expect("an output with the belt slipping");
    assert!(
        root < sampled && sampled - root <= dt + 1e-9,
        "root {root} s, first sampled slip {sampled} s"
    );
    // The head pulley holds.
    let head = &r.summary.drives[0];
    assert!(
        head.first_belt_slip_time.is_none(),
        "the belt slipped on the head at {:?}",
        head.first_belt_slip_time
    );
}

/// Sets every drive with a clutch of `model` locked or slipping.
fn set_clutches(model: &mut conv_sim::model::Model, locked: bool) {
    for k in 0..model.drive_count() {
        if model.has_clutch(k) {
            model.mode_mut(k).locked = locked;
        }
    }
}

#[test]
fn two_amt_drives_jacobian_matches_differences_slipping_and_locked() {
    for relative in [
        "tests/scenarios/li2022-tandem-two-amt.conv",
        "tests/scenarios/head-tail-amt-slip.conv",
        "tests/scenarios/head-tail-amt-dry.conv",
    ] {
        for locked in [false, true] {
            jacobian_matches_differences_with(relative, &|m| set_clutches(m, locked));
        }
    }
}

#[test]
fn a_further_dry_clutchs_actuator_is_in_the_band_next_to_its_pulley() {
    let s = common::load_scenario("tests/scenarios/head-tail-amt-dry.conv");
    let model = conv_sim::model::Model::new(&s).expect("model builds");
    let tail = model.layout.drives[1];
    let actuator = tail
        .actuator
        .expect("the tail's dry clutch has an actuator state");
    // The block is contiguous: the actuator between the output shaft and
    // the slip, as in the programme drive's block.
    assert_eq!(actuator, tail.output_speed + 1);
    assert_eq!(tail.pulley_slip_distance, actuator + 1);
    let pattern = model.pattern();
    for row in [
        tail.motor_speed,
        tail.input_speed,
        tail.output_speed,
        actuator,
    ] {
        assert!(
            pattern.contains(&(row, actuator)),
            "({row}, {actuator}) in the pattern"
        );
        assert!(
            pattern.contains(&(actuator, row)),
            "({actuator}, {row}) in the pattern"
        );
    }
    let (upper, lower) = model.bandwidths();
    let one = conv_sim::model::Model::new(&common::load_scenario(
        "tests/scenarios/head-tail-amt-slip.conv",
    ))
    .expect("model builds");
    let (u1, l1) = one.bandwidths();
    // One more state in each block widens the band by one at most.
    assert!(
        upper <= u1 + 1 && lower <= l1 + 1,
        "band {upper}/{lower}, without x_a {u1}/{l1}"
    );
}

#[test]
fn two_amt_drives_under_a_curve_start_share_by_their_motors_capacity() {
    // examples/two-drives/head-tail-amt.conv under a sine start instead of
    // the segmented programme: the AMT drives stay in the gear whose
    // designed speed is nearest the target (`curve_gear`), and the TCU's
    // clutches follow the curve. The head's motor has twice the tail's
    // breakdown torque at the same gears, so its share of the belt is 2/3
    // and the tail's 1/3 (`Model::new`): while both clutches slip, the
    // tail's clutch torque is half the head's but for their own chains'
    // inertia terms (the tail pulley's 62.5 kg*m^2 is 0.3 % of its share of
    // the belt at the output shaft) and each drive's own feedback. That
    // feedback is strong (its gain over the chain's own inertia, k i_g / J,
    // is hundreds): it holds each rim on the curve, so from rest the split is
    // the one the belt's stretch between the pulleys gives, and it drifts to
    // the shares over the first seconds (the ratio measured 0.39 at 1 s,
    // 0.47 at 2 s, 0.49 at 4 s); the check starts at 5 s.
    let example = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../examples/two-drives/head-tail-amt.conv");
    let text = std::fs::read_to_string(&example).expect("example readable");
    let programme = "start segmented from li2022_programme { }";
    assert!(text.contains(programme), "the example's start");
    let curve = text.replace(programme, "start sine { target = 4.32 m/s   time = 60 s }");
    let path =
        std::env::temp_dir().join(format!("head-tail-amt-curve-{}.conv", std::process::id()));
    std::fs::write(&path, curve).expect("temporary file");
    let checked = conv_sema::check_file(&path).expect("readable");
    let _ = std::fs::remove_file(&path);
    let s = checked.scenario.expect("the curve variant lowers");
    assert!(
        conv_model::runnable::check(&s).is_empty(),
        "check accepts two AMT drives under a curve start"
    );
    let r = conv_sim::simulate(&s, &mut |_| {}).expect("simulation runs");
    assert!(
        r.summary.energy.relative_residual.abs() <= 1e-3,
        "energy residual {}",
        r.summary.energy.relative_residual
    );
    let head = series(&r, "head.clutch_torque");
    let tail = series(&r, "tail.clutch_torque");
    let head_slip = series(&r, "head.clutch_slip");
    let tail_slip = series(&r, "tail.clutch_slip");
    let peak = head.iter().map(|t| t.abs()).fold(0.0, f64::max);
    let (mut compared, mut worst, mut head_impulse, mut tail_impulse) = (0, 0.0_f64, 0.0, 0.0);
    for i in 0..head.len() {
        if r.trace.time[i] >= 5.0 && head_slip[i] != 0.0 && tail_slip[i] != 0.0 {
            compared += 1;
            worst = worst.max((tail[i] - 0.5 * head[i]).abs());
            head_impulse += head[i];
            tail_impulse += tail[i];
        }
    }
    // The belt's modes ring in the split (measured: 20 N*m, 2.8 % of the
    // half peak, at worst; 0.505 over the curve).
    assert!(
        worst <= 0.04 * 0.5 * peak,
        "tail and half the head's clutch torque differ by {worst} N*m (half peak {} N*m)",
        0.5 * peak
    );
    let ratio = tail_impulse / head_impulse;
    assert!(
        (ratio - 0.5).abs() <= 0.02 * 0.5,
        "over the curve the tail's clutch torque is {ratio} of the head's"
    );
    assert!(
        compared > 100,
        "{compared} outputs with both clutches slipping"
    );
}

#[test]
fn every_induction_motor_gets_its_own_thermal_verdict() {
    // The example's tail motor with a 60 kW nameplate instead of 100 kW:
    // its Kloss curve (and so its share of the start, 1/3 by breakdown
    // torque) is unchanged, its rated torque 60 kW / 1485 rpm = 385.8 N*m.
    // The tail passes F_f / 3 = 16,940 N at the rim once running, 16,940 N
    // * 0.5 m / (1.8 * 10) = 470.6 N*m at its motor in gear 8, above that
    // rating; before, only the programme drive's motor had a thermal
    // verdict, and the run passed every verdict with the tail overloaded.
    let mut s = common::load_scenario("../../examples/two-drives/head-tail-amt.conv");
    let tail = s
        .drives
        .iter_mut()
        .find(|d| d.name == "tail")
        .expect("the tail drive");
    let conv_sema::scenario::Motor::Induction(m) = &mut tail.motor else {
        panic!("the example's tail motor is an induction motor");
    };
    let nameplate = m.rated_power.as_mut().expect("a rated power");
    nameplate.si = 60e3;
    let rated_speed = m.rated_speed.si;
    let rated_torque = 60e3 / rated_speed;
    assert!((rated_torque - 385.8).abs() < 0.1, "{rated_torque}");
    let r = conv_sim::simulate(&s, &mut |_| {}).expect("simulation runs");
    let thermal = |name: &str| {
        r.verdicts
            .iter()
            .find(|v| {
                v.text
                    .starts_with(&format!("motor of `{name}`: rms torque"))
            })
            .unwrap_or_else(|| panic!("no thermal verdict for `{name}`"))
    };
    let tail = thermal("tail");
    assert!((tail.target - rated_torque).abs() < 1e-6, "{tail:?}");
    // The verdict's value is the rms of the tail's own motor torque over
    // the start (the exact integral of the linear interpolant's square).
    let torque = series(&r, "tail.motor_torque");
    let end = r.summary.end_of_start;
    let (mut integral, mut covered) = (0.0, 0.0);
    for i in 1..r.trace.time.len() {
        let (t0, t1) = (r.trace.time[i - 1], r.trace.time[i]);
        if t1 > end + 1e-9 {
            break;
        }
        let (a, b) = (torque[i - 1], torque[i]);
        integral += (t1 - t0) * (a * a + a * b + b * b) / 3.0;
        covered = t1;
    }
    let rms = (integral / covered).sqrt();
    assert!(
        (tail.value - rms).abs() < 1e-3 * rms,
        "{} against {rms}",
        tail.value
    );
    assert!(!tail.passed, "the 60 kW tail is overloaded: {tail:?}");
    // The head keeps its own verdict, against its own 200 kW nameplate.
    let head = thermal("head");
    assert!((head.target - 200e3 / rated_speed).abs() < 1e-6, "{head:?}");
    assert!(head.passed, "{head:?}");
}

#[test]
fn a_further_clutch_that_never_locks_fails_its_verdict() {
    // The example's tail clutch with a capacity of 300 N*m: the tail's
    // share of the running belt, F_f / 3 = 16,940 N at its rim, is 16,940 N
    // * 0.5 m / (1.8 * 10) = 470.6 N*m at its clutch in gear 8, so the
    // clutch cannot lock and slips on at its capacity while the head takes
    // the rest (its pulley given more grip, 210 deg at mu = 0.6, so that it
    // does not slip). Before, such a run passed every verdict, with the
    // tail's clutch heating at 300 N*m times its slip for as long as the
    // belt runs.
    let mut s = common::load_scenario("../../examples/two-drives/head-tail-amt.conv");
    let locked = |r: &SimResult, name: &str| {
        r.verdicts
            .iter()
            .find(|v| {
                v.text
                    .starts_with(&format!("the clutch of `{name}` is locked"))
            })
            .unwrap_or_else(|| panic!("no clutch verdict for `{name}`"))
            .clone()
    };
    let plain = conv_sim::simulate(&s, &mut |_| {}).expect("simulation runs");
    let v = locked(&plain, "tail");
    assert!(v.passed, "the example's tail clutch locks: {v:?}");
    // Beside a further clutch the programme drive's clutch has the verdict
    // too: a locked tail can hold the belt's speed while the head's clutch
    // slips on, and the start verdict, which reads the belt, then passes
    // (the generator's seed 7392, tests/generated).
    let v = locked(&plain, "head");
    assert!(v.passed, "the example's head clutch locks: {v:?}");
    for d in &mut s.drives {
        match d.name.as_str() {
            "tail" => {
                let Some(conv_sema::scenario::Clutch::TorqueControlled { capacity, .. }) =
                    &mut d.clutch
                else {
                    panic!("the example's tail clutch is torque-controlled");
                };
                capacity.si = 300.0;
            }
            "head" => {
                d.pulley.wrap.si = 210f64.to_radians();
                d.pulley.friction.si = 0.6;
            }
            _ => {}
        }
    }
    // The example's expectations are for its own tail clutch.
    s.expectations.clear();
    let r = conv_sim::simulate(&s, &mut |_| {}).expect("simulation runs");
    let slip = series(&r, "tail.clutch_slip");
    let last = *slip.last().expect("outputs");
    assert!(
        last > 0.1,
        "the weak clutch still slips at the end: {last} rad/s"
    );
    let v = locked(&r, "tail");
    assert!(!v.passed, "{v:?}");
    assert_eq!(v.value, last, "the deciding value is the last slip");
    // The head's pulley holds, so this verdict is the one that fails.
    let failed: Vec<_> = r
        .verdicts
        .iter()
        .filter(|v| !v.passed && v.not_applicable.is_none())
        .collect();
    assert_eq!(failed.len(), 1, "{failed:#?}");
}

#[test]
fn a_slack_further_pulley_does_not_stop_the_solver() {
    // Both sides of the tail pulley slack: its slip reserve is exactly zero
    // for as long as they are, a root function identically zero, on which
    // CVODE stopped with CV_ILL_INPUT ("root found at and very near t").
    let r = run("tests/scenarios/head-tail-amt-slack-tail.conv");
    let tight = series(&r, "tail.tight_tension");
    let loose = series(&r, "tail.loose_tension");
    assert!(
        tight
            .iter()
            .zip(&loose)
            .any(|(a, b)| *a == 0.0 && *b == 0.0),
        "the scenario slackens both sides of the tail pulley: the least of the larger side's tension is {} N",
        tight
            .iter()
            .zip(&loose)
            .map(|(a, b)| a.max(*b))
            .fold(f64::INFINITY, f64::min)
    );
    let e = &r.summary.energy;
    assert!(
        e.relative_residual.abs() < 1e-3,
        "the balance closes: {}",
        e.relative_residual
    );
}

/// The split run `two` moves the belt as the one-drive run `one` does: the
/// front probe's speed within 0.5 % of the `target` speed at every output,
/// its tension within `tension_fraction` of the one-drive run's peak.
fn same_belt_response(one: &SimResult, two: &SimResult, target: f64, tension_fraction: f64) {
    let (v1, v2) = (series(one, "front.speed"), series(two, "front.speed"));
    let speed_gap = largest_gap(&v2, |i| v1[i]);
    assert!(
        speed_gap <= 0.005 * target,
        "front speed differs by {speed_gap} m/s (0.5 % of {target} m/s allowed)"
    );
    let (f1, f2) = (series(one, "front.tension"), series(two, "front.tension"));
    let peak_tension = f1.iter().copied().fold(0.0, f64::max);
    let tension_gap = largest_gap(&f2, |i| f1[i]);
    assert!(
        tension_gap <= tension_fraction * peak_tension,
        "front tension differs by {tension_gap} N of {peak_tension} N"
    );
}

#[test]
fn after_a_tail_drive_trips_the_head_carries_the_whole_resistance() {
    // head-tail-trip.conv is head-tail-statics.conv with the tail drive
    // tripping at t_trip = 40 s (20 s after the 20 s start), tau = 1 s, and
    // the run 60 s beyond. From the trip the follower's torque is its ratio
    // times the master's command times exp(-(t - t_trip) / tau), exactly
    // (docs/model.md, "A drive trip"); 60 tau later it is e^-60 of it, so
    // the settled belt is driven by the head alone: across the head pulley
    // the tension falls by the whole resistance R = R_carry + R_return, the
    // tail pulley (no drag in its chain: no gearbox, and a reducer passing
    // no torque loses nothing) passes the tension through, and the take-up
    // holds the head's loose side at F_t / 2.
    let (take_up, r_carry, r_return, ratio, t_trip, tau) = (80e3, 30e3, 10e3, 0.5, 40.0, 1.0);
    let resistance = r_carry + r_return;
    let r = run("tests/scenarios/head-tail-trip.conv");
    let time = r.trace.time.clone();
    let master = series(&r, "head.motor_torque");
    let follower = series(&r, "tail.motor_torque");
    let mut after_trip = 0;
    for (i, ((t, m), f)) in time.iter().zip(&master).zip(&follower).enumerate() {
        let factor = if *t < t_trip {
            1.0
        } else {
            after_trip += 1;
            (-(t - t_trip) / tau).exp()
        };
        let hand = ratio * m * factor;
        assert!(
            (f - hand).abs() <= 1e-9 * m.abs().max(1.0),
            "output {i} at {t} s: follower {f} N*m, ratio x master x exp(-(t - t_trip)/tau) = {hand} N*m"
        );
    }
    assert!(after_trip > 500, "only {after_trip} outputs after the trip");
    // Before the trip the tail carried its third (the statics of
    // `a_tail_drives_settled_tensions_are_the_loops_statics`); just before
    // the trip the tail's pulley passes r R / (1 + r).
    let before = time
        .iter()
        .position(|&t| t >= t_trip - 1e-9)
        .expect("the trip is in the run")
        - 1;
    let tail_force_before =
        series(&r, "tail.tight_tension")[before] - series(&r, "tail.loose_tension")[before];
    let hand_before = ratio * resistance / (1.0 + ratio);
    assert!(
        (tail_force_before - hand_before).abs() <= 0.005 * hand_before,
        "tail force before the trip {tail_force_before} N, hand {hand_before} N"
    );
    let head_loose = take_up / 2.0;
    let tail_tight = head_loose + r_return;
    let tail_loose = tail_tight;
    let head_tight = tail_loose + r_carry;
    for (name, hand) in [
        ("head.loose_tension", head_loose),
        ("tail.tight_tension", tail_tight),
        ("tail.loose_tension", tail_loose),
        ("head.tight_tension", head_tight),
    ] {
        let value = settled(&series(&r, name), 20);
        assert!(
            (value - hand).abs() <= 0.005 * hand,
            "{name}: settled {value} N, hand statics {hand} N"
        );
    }
    let head_force = settled(&series(&r, "head.tight_tension"), 20)
        - settled(&series(&r, "head.loose_tension"), 20);
    assert!(
        (head_force - resistance).abs() <= 0.005 * resistance,
        "head tight - loose {head_force} N, the whole resistance {resistance} N"
    );
    let e = &r.summary.energy;
    assert!(
        e.relative_residual.abs() <= 1e-3,
        "energy balance residual {} of the motor work",
        e.relative_residual
    );
    for (name, loss) in [
        ("drive losses", e.drive_losses),
        ("belt damping", e.belt_damping),
        ("resistance", e.resistance_work),
        ("pulley slip heat", e.pulley_slip_heat),
    ] {
        assert!(loss >= 0.0, "{name} {loss} J");
    }
    // Per-drive verdicts go on through the trip, and pass by hand: the head
    // alone needs R r_d / (i_r eta) = 40 kN x 0.5 m / (25.92 x 0.95) = 812
    // N*m of its 4000 N*m, and its pulley holds F_2 (e^(mu alpha) - 1) =
    // 40 kN x (e^(0.35 x 200 deg) - 1) = 95.7 kN against the 40 kN it passes
    // (margin 2.4 >= 1); the tripped tail passes no force.
    for drive in ["head", "tail"] {
        assert!(
            r.verdicts
                .iter()
                .any(|v| v.text.contains(drive) || v.series.contains(drive)),
            "no verdict judges drive {drive}"
        );
    }
    let failed: Vec<&str> = r
        .verdicts
        .iter()
        .filter(|v| !v.passed)
        .map(|v| v.text.as_str())
        .collect();
    assert!(failed.is_empty(), "verdicts failed: {failed:?}");
}

#[test]
fn a_tripping_master_takes_its_followers_torque_down_with_it() {
    // The master (head) trips instead: its followers' command is its
    // torque, so the follower's torque stays ratio x the master's, both
    // falling as exp(-(t - t_trip) / tau) times what the loop asks. With no
    // drive left the belt runs down; the model's outputs still close the
    // energy balance with no negative loss.
    let mut s = common::load_scenario("tests/scenarios/head-tail-trip.conv");
    let tail = drive_index(&s, "tail");
    let head = drive_index(&s, "head");
    let trip = s.drives[tail].trip.take().expect("the tail trips");
    s.drives[head].trip = Some(trip);
    let r = conv_sim::simulate(&s, &mut |_| {}).expect("simulation runs");
    let time = r.trace.time.clone();
    let master = series(&r, "head.motor_torque");
    let follower = series(&r, "tail.motor_torque");
    for (i, (m, f)) in master.iter().zip(&follower).enumerate() {
        assert!(
            (f - 0.5 * m).abs() <= 1e-9 * m.abs().max(1.0),
            "output {i}: follower {f} N*m, master {m} N*m"
        );
    }
    let last = *master.last().expect("outputs");
    assert!(
        last.abs() <= 1e-12 * 4000.0,
        "the tripped master's torque 60 tau after the trip is {last} N*m at {} s",
        time.last().unwrap()
    );
    let e = &r.summary.energy;
    assert!(
        e.relative_residual.abs() <= 1e-3,
        "residual {}",
        e.relative_residual
    );
    for loss in [
        e.drive_losses,
        e.belt_damping,
        e.resistance_work,
        e.pulley_slip_heat,
    ] {
        assert!(loss >= 0.0, "loss {loss} J");
    }
}

/// The Jacobian at t = 5 s, 0.5 s after a trip of model drive `k` (the
/// trip of head-tail-trip.conv's tail moved there): the falling factor
/// scales every partial of the tripped torque, and a tripped VFD's frozen
/// integral has no partials.
fn trip_jacobian_matches_differences(k: usize) {
    jacobian_matches_differences_with("tests/scenarios/head-tail-trip.conv", &|model| {
        let trip = model.trips[1]
            .clone()
            .expect("the tail trips")
            .fired_at(4.5);
        model.trips[1] = None;
        model.trips[k] = Some(trip);
    });
}

#[test]
fn a_tripped_followers_jacobian_matches_differences() {
    trip_jacobian_matches_differences(1);
}

#[test]
fn a_tripped_masters_jacobian_matches_differences() {
    trip_jacobian_matches_differences(0);
}

/// The index of the scenario's drive `name`.
fn drive_index(s: &conv_sema::scenario::Scenario, name: &str) -> usize {
    s.drives
        .iter()
        .position(|d| d.name == name)
        .unwrap_or_else(|| panic!("a drive `{name}`"))
}

/// head-tail-trip.conv with its `trip` line replaced, through the real
/// front end.
fn trip_edited(trip: &str) -> conv_sema::scenario::Scenario {
    let written = "trip { drive = tail   at = end_of_start + 20 s   time_constant = 1 s }";
    common::scenario_edited("tests/scenarios/head-tail-trip.conv", &[(written, trip)])
}

#[test]
fn a_trip_on_a_condition_happens_where_it_holds_as_the_timed_trip_there() {
    // The tail drive trips when the belt at the front of the carrying
    // strand has travelled 90 m. By hand: the 20 s sine start to 3 m/s
    // covers v T / 2 = 30 m (the curve is symmetric about T / 2), and at
    // 3 m/s the next 60 m take 20 s: the condition holds near 40 s, the
    // timed trip's time in head-tail-trip.conv (the elastic belt's front
    // lags the curve by its stretch, a few tenths of a second here).
    let s = trip_edited(
        "trip { drive = tail   when { front.position >= 90 m }   time_constant = 1 s }\nprobe front = carry.unit[1]",
    );
    let r = conv_sim::simulate(&s, &mut |_| {}).expect("runs");
    let fired = r
        .verdicts
        .iter()
        .find(|v| v.series == "tail.trip_condition")
        .expect("the trip condition's verdict");
    assert!(fired.passed, "{fired:?}");
    let at = fired.time;
    assert!(
        (at - 40.0).abs() <= 0.5,
        "the trip condition held at {at} s, by hand near 40 s"
    );
    // The front's recorded position at the root is the limit.
    let position = &r.trace.probes[0].position;
    let i = r
        .trace
        .time
        .partition_point(|&t| t <= at)
        .clamp(1, position.len() - 1);
    let (t0, t1) = (r.trace.time[i - 1], r.trace.time[i]);
    let x = position[i - 1] + (position[i] - position[i - 1]) * (at - t0) / (t1 - t0);
    assert!(
        (x - 90.0).abs() <= 1e-3 * 90.0,
        "front at {x} m at the root"
    );
    // From the root the follower's torque falls as exp(-(t - at) / tau)
    // times its ratio of the master's, exactly as a timed trip at `at`.
    let master = series(&r, "head.motor_torque");
    let follower = series(&r, "tail.motor_torque");
    for ((t, m), f) in r.trace.time.iter().zip(&master).zip(&follower) {
        let factor = if *t < at {
            1.0
        } else {
            (-(t - at) / 1.0).exp()
        };
        assert!(
            (f - 0.5 * m * factor).abs() <= 1e-9 * m.abs().max(1.0),
            "at {t} s: follower {f} N*m, master {m} N*m"
        );
    }
    // The same trip written at that time runs the same: final tensions
    // and speeds agree to 1e-4.
    let timed = trip_edited(&format!(
        "trip {{ drive = tail   at = {at:.17} s   time_constant = 1 s }}\nprobe front = carry.unit[1]"
    ));
    let rt = conv_sim::simulate(&timed, &mut |_| {}).expect("runs");
    for name in [
        "head.tight_tension",
        "head.loose_tension",
        "front.speed",
        "head.motor_torque",
    ] {
        let (a, b) = (
            *series(&r, name).last().unwrap(),
            *series(&rt, name).last().unwrap(),
        );
        assert!(
            (a - b).abs() <= 1e-4 * b.abs().max(1.0),
            "{name}: {a} on the condition, {b} timed"
        );
    }
    assert!(r.summary.energy.relative_residual.abs() <= 1e-3);
    let failed: Vec<&str> = r
        .verdicts
        .iter()
        .filter(|v| !v.passed)
        .map(|v| v.text.as_str())
        .collect();
    assert!(failed.is_empty(), "verdicts failed: {failed:?}");
}

#[test]
fn a_trip_condition_that_never_holds_fails_the_run() {
    let s = trip_edited(
        "trip { drive = tail   when { front.position >= 10 km }   time_constant = 1 s }\nprobe front = carry.unit[1]",
    );
    let r = conv_sim::simulate(&s, &mut |_| {}).expect("runs");
    let v = r
        .verdicts
        .iter()
        .find(|v| v.series == "tail.trip_condition")
        .expect("the trip condition's verdict");
    assert!(!v.passed && v.text.contains("never"), "{v:?}");
    // The tail drove to the end: its torque never fell.
    let follower = series(&r, "tail.motor_torque");
    assert!(follower.last().is_some_and(|t| *t > 0.0));
}

/// Found while measuring CVODE's one-step mode (docs/performance.md,
/// "2026-12-22, evening"): the two-AMT tandem start failed with CVODE's
/// repeated error-test failures at t = 15.305 s (the hold of gear 2, both
/// clutches locked) for tolerances next to the file's own - rtol = 0.95e-6
/// and 0.998e-6 (1e-6 itself and twelve other values between 0.98e-6 and
/// 1.1e-6 ran). The failing component was the head drive's pulley-slip
/// speed, a state with its own eigenvalue of -5.9e7 /s and a tolerance of
/// 5e-9 m/s, which the Newton iteration had left 66 tolerances off its slow
/// manifold; with the convergence coefficient halved (`run.rs`,
/// `NONLINEAR_CONVERGENCE_COEFFICIENT`) all fourteen run. Each run must
/// finish.
#[test]
fn the_tandem_amt_start_runs_at_tolerances_next_to_its_own() {
    for rtol in [0.95e-6, 0.998e-6] {
        let mut s = common::load_scenario("tests/scenarios/li2022-tandem-two-amt.conv");
        s.simulate.rtol.si = rtol;
        if let Err(e) = conv_sim::simulate(&s, &mut |_| {}) {
            panic!("rtol = {rtol}: {e}");
        }
    }
}
