//! The state vector's layout.
//!
//! ```text
//! [ w_m, w_i, theta_o, w_o, (x_a), (z) ]     drive block (x_a only with a dry clutch,
//!                                             z only with a VFD: its speed loop's integral)
//! [ s, u ]                                    the belt on the drive pulley (node 0):
//!                                             how far and how fast the rim runs
//!                                             ahead of it (`pulley_slip`)
//! [ x, v ] of belt nodes 1, n-1, 2, n-2, ...  the two strands interleaved from the head
//!                                             (a further drive's block [w_m, w_i, theta_o, w_o,
//!                                             (x_a), (z), s, u] takes its pulley node's place)
//! [ y, y' ]                                   gravity or winch take-up carriage, placed
//!                                             right after the later of its element's two nodes
//! [ W_m, Q_c, D_drive, D_belt, W_res, Q_p ]   energy quadratures (outside the Jacobian)
//! [ Q_p,k per drive ]                         each drive's own pulley slip heat
//! [ W_tu ]                                    a winch take-up's work on the belt, a
//!                                             quadrature appended by `Model::new`
//! [ Q_c,k per drive ]                         each drive's own clutch heat, appended by
//!                                             `Model::new` when a further drive has a clutch
//! ```
//!
//! Node 0 is the belt on the head drive pulley, at `x_0 = theta_o r_d / i_r - s`
//! and `v_0 = w_o r_d / i_r - u`. Its states are the slip, not the belt's
//! own position and speed, because the slip is what the friction law is
//! steep in: while the pulley grips `u` is of the order of the creep speed,
//! and the solver's relative tolerance on a small `u` resolves the friction
//! force, where on the belt's speed (metres per second) it would leave an
//! error of `F_cap / v_c` times `rtol |v|`, which the jerks would show. The
//! two states sit next to the drive block, inside the band. Interleaving the strands keeps ring
//! neighbours within two node slots of each other, so the Jacobian is banded
//! with bandwidths that do not grow with the number of units.

/// Number of energy quadrature states.
pub const QUADRATURES: usize = 6;
/// Motor work, J.
pub const Q_MOTOR: usize = 0;
/// Clutch slip heat, J.
pub const Q_CLUTCH: usize = 1;
/// Drive-chain damping and efficiency losses, J.
pub const Q_DRIVE: usize = 2;
/// Belt (Kelvin-Voigt damper) losses, J.
pub const Q_BELT: usize = 3;
/// Work done against the running resistance, J.
pub const Q_RESISTANCE: usize = 4;
/// Heat of the belt slipping (and creeping) on the drive pulley, J.
pub const Q_PULLEY_SLIP: usize = 5;

/// The states of one drive: its chain and the belt on its pulley.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DriveBlock {
    /// The ring node of the drive's pulley.
    pub node: usize,
    pub motor_speed: usize,
    pub input_speed: usize,
    pub output_angle: usize,
    pub output_speed: usize,
    pub actuator: Option<usize>,
    /// The integral state of a VFD's PI speed loop, N*m.
    pub speed_loop: Option<usize>,
    /// `s`: how far the drive pulley's rim has run ahead of the belt on it, m.
    pub pulley_slip_distance: usize,
    /// `u`: the rim's speed less the belt's on the pulley, m/s.
    pub pulley_slip_speed: usize,
}

/// What one drive needs of the layout: where it sits and which optional
/// states it has.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DriveSlots {
    /// The ring node of its pulley (0 for the programme drive).
    pub node: usize,
    /// A dry clutch's actuator travel.
    pub dry_clutch: bool,
    /// A VFD speed loop's integral (not for a follower, which has none).
    pub speed_loop: bool,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Layout {
    pub nodes: usize,
    /// The programme drive's states (also `drives[0]`): the paper's
    /// programme, the TCU and the run's events read them by these names.
    pub motor_speed: usize,
    pub input_speed: usize,
    pub output_angle: usize,
    pub output_speed: usize,
    pub actuator: Option<usize>,
    /// The integral state of a VFD's PI speed loop, N*m.
    pub speed_loop: Option<usize>,
    /// `s`: how far the drive pulley's rim has run ahead of the belt on it, m.
    pub pulley_slip_distance: usize,
    /// `u`: the rim's speed less the belt's on the pulley, m/s.
    pub pulley_slip_speed: usize,
    /// Every drive's block, the programme drive's first, then in the order
    /// `Model::new` lists them (the loop order, `drives_in_loop`).
    pub drives: Vec<DriveBlock>,
    /// Per node, the index into `drives` of the drive whose pulley it is.
    pub node_drive: Vec<Option<usize>>,
    /// Index of node `i`'s displacement (unused for a drive pulley's node).
    pub node_x: Vec<usize>,
    /// Index of node `i`'s speed (unused for a drive pulley's node).
    pub node_v: Vec<usize>,
    /// `(y, y')` of a gravity take-up carriage.
    pub carriage: Option<(usize, usize)>,
    /// The quadrature of a winch take-up's work on the belt, `int 2 T_tu y'
    /// dt` (J), the last state; `None` for the other take-ups, whose state
    /// vector (and so the solver's error norm) it leaves as it was.
    pub take_up_work: Option<usize>,
    /// First quadrature state; also the size of the Jacobian's active block.
    pub quadrature: usize,
    /// With several drives, per drive the quadrature of its own pulley's
    /// slip heat, J, after the common ones (whose `Q_PULLEY_SLIP` is the sum
    /// over the drives); empty with one drive, whose slip heat is
    /// `Q_PULLEY_SLIP` itself (an extra state would change the solver's
    /// error norm, and so its steps, for nothing). Read it through
    /// [`Layout::slip_heat`].
    pub drive_slip_heat: Vec<usize>,
    /// With further drives that have clutches, per drive the quadrature of
    /// its own clutch's slip heat, J (`Q_CLUTCH` is the sum), appended by
    /// `Model::new` after everything else; empty otherwise, for the reason
    /// `drive_slip_heat` is. Read it through [`Layout::clutch_heat`].
    pub drive_clutch_heat: Vec<usize>,
    pub len: usize,
}

impl Layout {
    /// `carriage_nodes` are the two nodes of the take-up element when a
    /// gravity take-up carriage is modelled; `speed_loop` asks for a VFD's
    /// integral state. One drive, at node 0.
    pub fn new(
        nodes: usize,
        dry_clutch: bool,
        speed_loop: bool,
        carriage_nodes: Option<(usize, usize)>,
    ) -> Layout {
        Layout::with_drives(
            nodes,
            &[DriveSlots {
                node: 0,
                dry_clutch,
                speed_loop,
            }],
            carriage_nodes,
        )
    }

    /// The layout of a ring with several drives; `drives[0]` is the
    /// programme drive at node 0. Each drive's block takes the place of its
    /// node in the interleaved order, so that it sits between the states of
    /// its two ring neighbours and the band stays as narrow as with one
    /// drive (a block is wider than a node's two states, by its own size).
    pub fn with_drives(
        nodes: usize,
        drives: &[DriveSlots],
        carriage_nodes: Option<(usize, usize)>,
    ) -> Layout {
        let mut next = 0;
        let mut take = |count: usize| {
            let at = next;
            next += count;
            at
        };
        let mut node_drive = vec![None; nodes];
        for (k, d) in drives.iter().enumerate() {
            if let Some(slot) = node_drive.get_mut(d.node) {
                *slot = Some(k);
            }
        }
        let mut blocks: Vec<Option<DriveBlock>> = vec![None; drives.len()];
        let mut block_for = |k: usize, take: &mut dyn FnMut(usize) -> usize| {
            let d = drives[k];
            let motor_speed = take(1);
            let input_speed = take(1);
            let output_angle = take(1);
            let output_speed = take(1);
            let actuator = d.dry_clutch.then(|| take(1));
            let speed_loop = d.speed_loop.then(|| take(1));
            let pulley_slip_distance = take(1);
            let pulley_slip_speed = take(1);
            blocks[k] = Some(DriveBlock {
                node: d.node,
                motor_speed,
                input_speed,
                output_angle,
                output_speed,
                actuator,
                speed_loop,
                pulley_slip_distance,
                pulley_slip_speed,
            });
        };
        // Node 0 (the programme drive) comes first of all.
        block_for(0, &mut take);
        let mut node_x = vec![usize::MAX; nodes];
        let mut node_v = vec![usize::MAX; nodes];
        let order = interleaved_order(nodes);
        // The carriage follows whichever of its element's nodes comes last in
        // the order (node 0 is the drive block, which comes first of all).
        let rank = |node: usize| {
            if node == 0 {
                0
            } else {
                1 + order.iter().position(|&n| n == node).unwrap_or(0)
            }
        };
        let carriage_after = carriage_nodes.map(|(a, b)| rank(a).max(rank(b)));
        let mut carriage = None;
        if carriage_after == Some(0) {
            let y = take(2);
            carriage = Some((y, y + 1));
        }
        for (k, &node) in order.iter().enumerate() {
            match node_drive[node] {
                Some(drive) => block_for(drive, &mut take),
                None => {
                    let x = take(2);
                    node_x[node] = x;
                    node_v[node] = x + 1;
                }
            }
            if carriage_after == Some(k + 1) {
                let y = take(2);
                carriage = Some((y, y + 1));
            }
        }
        let quadrature = take(QUADRATURES);
        let own_heats = if drives.len() > 1 { drives.len() } else { 0 };
        let drive_slip_heat: Vec<usize> = (0..own_heats).map(|_| take(1)).collect();
        let drives: Vec<DriveBlock> = blocks.into_iter().flatten().collect();
        let first = drives[0];
        Layout {
            nodes,
            motor_speed: first.motor_speed,
            input_speed: first.input_speed,
            output_angle: first.output_angle,
            output_speed: first.output_speed,
            actuator: first.actuator,
            speed_loop: first.speed_loop,
            pulley_slip_distance: first.pulley_slip_distance,
            pulley_slip_speed: first.pulley_slip_speed,
            drives,
            node_drive,
            node_x,
            node_v,
            carriage,
            take_up_work: None,
            quadrature,
            drive_slip_heat,
            drive_clutch_heat: Vec::new(),
            len: next,
        }
    }

    /// The state holding drive `k`'s own slip heat, J.
    pub fn slip_heat(&self, k: usize) -> usize {
        self.drive_slip_heat
            .get(k)
            .copied()
            .unwrap_or(self.quadrature + Q_PULLEY_SLIP)
    }

    /// The state holding drive `k`'s own clutch heat, J.
    pub fn clutch_heat(&self, k: usize) -> usize {
        self.drive_clutch_heat
            .get(k)
            .copied()
            .unwrap_or(self.quadrature + Q_CLUTCH)
    }

    /// Whether node `i` is a belt node with states of its own (not a drive
    /// pulley's, whose belt is the rim less the slip).
    pub fn is_belt_node(&self, i: usize) -> bool {
        self.node_drive.get(i).is_some_and(|d| d.is_none())
    }

    /// Human-readable name of state `i`, for messages and tests.
    pub fn name(&self, i: usize, node_names: &[String]) -> String {
        for (k, b) in self.drives.iter().enumerate() {
            // The programme drive's states keep their plain names.
            let prefix = if k == 0 {
                String::new()
            } else {
                format!(
                    "{} ",
                    node_names.get(b.node).map_or("drive", |n| n.as_str())
                )
            };
            let fixed = [
                (Some(b.motor_speed), "motor speed"),
                (Some(b.input_speed), "input-shaft speed"),
                (Some(b.output_angle), "output-shaft angle"),
                (Some(b.output_speed), "output-shaft speed"),
                (b.actuator, "clutch actuator travel"),
                (b.speed_loop, "VFD speed-loop integral"),
                (Some(b.pulley_slip_distance), "drive-pulley slip distance"),
                (Some(b.pulley_slip_speed), "drive-pulley slip speed"),
            ];
            if let Some((_, name)) = fixed.iter().find(|(at, _)| *at == Some(i)) {
                return format!("{prefix}{name}");
            }
        }
        if let Some((y, yd)) = self.carriage {
            if i == y {
                return "take-up carriage position".into();
            }
            if i == yd {
                return "take-up carriage speed".into();
            }
        }
        for (node, name) in node_names.iter().enumerate().take(self.nodes).skip(1) {
            if !self.is_belt_node(node) {
                continue;
            }
            if self.node_x[node] == i {
                return format!("{name} displacement");
            }
            if self.node_v[node] == i {
                return format!("{name} speed");
            }
        }
        let names = [
            "motor work",
            "clutch heat",
            "drive losses",
            "belt damping",
            "resistance work",
            "pulley slip heat",
        ];
        names
            .get(i.wrapping_sub(self.quadrature))
            .map_or_else(|| format!("state {i}"), |n| (*n).to_string())
    }
}

/// Belt nodes 1..n-1 in the order 1, n-1, 2, n-2, ...: alternately from the
/// two sides of the head, so that each node's ring neighbours are at most two
/// places away.
pub fn interleaved_order(nodes: usize) -> Vec<usize> {
    let mut order = Vec::with_capacity(nodes.saturating_sub(1));
    let (mut low, mut high) = (1, nodes.saturating_sub(1));
    while low <= high && high > 0 {
        order.push(low);
        if high != low {
            order.push(high);
        }
        low += 1;
        high -= 1;
    }
    order
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn interleaving_covers_every_node_once() {
        for n in 2..9 {
            let mut order = interleaved_order(n);
            order.sort_unstable();
            assert_eq!(order, (1..n).collect::<Vec<_>>(), "n = {n}");
        }
        assert_eq!(interleaved_order(6), vec![1, 5, 2, 4, 3]);
    }

    #[test]
    fn carriage_sits_after_its_later_node() {
        // Take-up on the element from node 4 to node 0 (the loose side) of a
        // 6-node ring: order 1, 5, 2, 4, 3, so the carriage follows node 4.
        let l = Layout::new(6, false, false, Some((4, 0)));
        let (y, _) = l.carriage.unwrap();
        assert_eq!(y, l.node_v[4] + 1);
        assert_eq!(l.len, 4 + 2 + 2 * 5 + 2 + QUADRATURES);
        assert_eq!(l.slip_heat(0), l.quadrature + Q_PULLEY_SLIP);
    }

    #[test]
    fn a_further_drive_takes_its_node_place_in_the_order() {
        // A 7-node ring with a second drive at node 4: order 1, 6, 2, 5, 3, 4,
        // so the drive's block follows node 3's states and nothing follows it
        // but the quadratures.
        let slots = [
            DriveSlots {
                node: 0,
                dry_clutch: false,
                speed_loop: true,
            },
            DriveSlots {
                node: 4,
                dry_clutch: false,
                speed_loop: false,
            },
        ];
        let l = Layout::with_drives(7, &slots, None);
        let tail = l.drives[1];
        assert_eq!(tail.motor_speed, l.node_v[3] + 1);
        assert_eq!(l.node_drive[4], Some(1));
        assert!(!l.is_belt_node(4) && l.is_belt_node(3));
        assert_eq!(l.len, 7 + 2 * 5 + 6 + QUADRATURES + 2);
        assert_eq!(
            l.drive_slip_heat,
            vec![l.quadrature + QUADRATURES, l.quadrature + QUADRATURES + 1]
        );
        assert_eq!(tail.pulley_slip_speed + 1, l.quadrature);
    }
}
