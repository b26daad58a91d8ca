//! The belt loop cut into lumped units: a closed ring of nodes joined by
//! Kelvin-Voigt elements (eq. 16, 17).
//!
//! Layout and direction. The scenario lists belt elements from the head pulley
//! out along the carrying strand, round the tail and back along the return
//! strand - the layout as drawn. The belt *travels* the other way: the carrying
//! strand runs toward the head, so `carry.unit[1]` is the front of the upper belt
//! (next to the head, tight side) and the last carry unit is its rear; the
//! return strand leaves the head (loose side). Node 0 is the head drive pulley;
//! nodes 1.. follow the listed order, so the belt travels from node `j + 1`
//! to node `j` (indices mod n): node `j` is downstream of node `j + 1`.
//! Element `j` joins node `j` and node `(j + 1) % n`. With belt displacements
//! `x` measured positive in the direction of travel, element `j` is stretched
//! when its downstream end runs ahead of its upstream end:
//! `T_j = k_j (x[j] - x[j+1] + e_j) + c_j (v[j] - v[j+1])`, with `e_j` the
//! initial (pre-tension) extension. Element 0 (head <- carry.unit[1]) is the
//! head drive's tight side; element n-1 (last return node -> head) its loose
//! side.

use conv_sema::scenario::{BeltElement, DriveLocation, End, Per, Scenario, TakeUp};

#[derive(Clone, Debug, PartialEq)]
pub struct Ring {
    pub nodes: Vec<Node>,
    /// `elements[j]` joins `nodes[j]` and `nodes[(j + 1) % n]`.
    pub elements: Vec<Element>,
    /// The element whose path runs round the take-up pulley, if there is a
    /// take-up: a carriage displacement `y` lengthens its path by `2 y`.
    pub take_up_element: Option<usize>,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Node {
    /// `head`, `carry.unit[3]`, `tail`: how reports and probes name it.
    pub name: String,
    pub kind: NodeKind,
    /// Translating mass, kg. Zero for a drive pulley node: the drive's
    /// inertia belongs to the drive chain.
    pub mass: f64,
    /// Magnitude of the Coulomb-like running resistance acting on this node, N.
    pub resistance: f64,
    /// The component of gravity along the belt that opposes travel at this
    /// node, N (m g sin(delta)); negative where the belt runs downhill, zero on
    /// level belts.
    pub gravity_force: f64,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum NodeKind {
    /// The rim of drive `drive`'s pulley.
    DrivePulley { drive: usize },
    /// Unit `unit` (1-based) of belt element `element` (a segment).
    Unit { element: usize, unit: usize },
    /// A non-driven pulley of the loop (belt element `element`).
    Pulley { element: usize },
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Element {
    pub from: usize,
    pub to: usize,
    /// N/m.
    pub stiffness: f64,
    /// N*s/m.
    pub damping: f64,
    /// m, when the segment lengths are known.
    pub length: Option<f64>,
}

impl Ring {
    pub fn len(&self) -> usize {
        self.nodes.len()
    }

    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }

    /// Index of the node for unit `unit` (1-based) of belt element `element`.
    pub fn unit_node(&self, element: usize, unit: usize) -> Option<usize> {
        self.nodes
            .iter()
            .position(|n| n.kind == NodeKind::Unit { element, unit })
    }

    pub fn pulley_node(&self, element: usize) -> Option<usize> {
        self.nodes.iter().position(|n| match n.kind {
            NodeKind::Pulley { element: e } => e == element,
            NodeKind::DrivePulley { .. } => false,
            NodeKind::Unit { .. } => false,
        })
    }

    pub fn drive_node(&self, drive: usize) -> Option<usize> {
        self.nodes
            .iter()
            .position(|n| n.kind == NodeKind::DrivePulley { drive })
    }

    /// Total translating mass of the ring, kg.
    pub fn total_mass(&self) -> f64 {
        self.nodes.iter().map(|n| n.mass).sum()
    }

    pub fn total_resistance(&self) -> f64 {
        self.nodes.iter().map(|n| n.resistance).sum()
    }
}

/// Standard gravity, m/s^2.
pub const G: f64 = 9.80665;

/// Cuts the scenario's belt into the ring. The head drive (the drive at
/// `DriveLocation::Head`) is node 0; a drive at a loop pulley replaces that
/// pulley's node.
pub fn discretise(s: &Scenario) -> Ring {
    let belt = &s.belt;
    let head_drive = s
        .drives
        .iter()
        .position(|d| d.at == DriveLocation::Head)
        .unwrap_or(0);
    let mut nodes = vec![Node {
        name: s
            .drives
            .get(head_drive)
            .map_or_else(|| "head".to_string(), |d| d.name.clone()),
        kind: NodeKind::DrivePulley { drive: head_drive },
        mass: 0.0,
        resistance: 0.0,
        gravity_force: 0.0,
    }];
    // Lengths of the elements that end at each node (for per-metre values).
    let mut lengths: Vec<Option<f64>> = vec![None];

    // Resistance: explicit per-segment values first, the rest of the belt's
    // total spread in proportion to moving mass over the other segments.
    let explicit: f64 = belt
        .segments()
        .filter_map(|seg| seg.resistance.map(|r| r.si))
        .sum();
    let shared_mass: f64 = belt
        .segments()
        .filter(|seg| seg.resistance.is_none())
        .map(|seg| seg.mass.si + seg.load.si)
        .sum();
    let remaining = belt.resistance.map_or(0.0, |r| r.si - explicit).max(0.0);

    for (index, element) in belt.elements.iter().enumerate() {
        match element {
            BeltElement::Segment(seg) => {
                let n = seg.units.max(1);
                let unit_mass = (seg.mass.si + seg.load.si) / n as f64;
                let unit_resistance = match seg.resistance {
                    Some(r) => r.si / n as f64,
                    None if shared_mass > 0.0 => remaining * unit_mass / shared_mass,
                    None => 0.0,
                };
                let unit_length = seg.length.map(|l| l.si / n as f64);
                // A positive lift means the segment rises from its listed start to
                // its listed end; the belt travels from end to start, so it
                // descends and gravity helps it along: the force opposing travel
                // is -m g (lift / length) per unit.
                let gravity_force = match seg.length {
                    Some(l) if l.si > 0.0 => -unit_mass * G * seg.lift.si / l.si,
                    _ => 0.0,
                };
                for unit in 1..=n {
                    nodes.push(Node {
                        name: format!("{}.unit[{unit}]", seg.name),
                        kind: NodeKind::Unit {
                            element: index,
                            unit,
                        },
                        mass: unit_mass,
                        resistance: unit_resistance,
                        gravity_force,
                    });
                    lengths.push(unit_length);
                }
            }
            BeltElement::Pulley(p) => {
                let driven = s
                    .drives
                    .iter()
                    .position(|d| d.at == DriveLocation::Pulley(index));
                nodes.push(Node {
                    name: p.name.clone(),
                    kind: match driven {
                        Some(drive) => NodeKind::DrivePulley { drive },
                        None => NodeKind::Pulley { element: index },
                    },
                    mass: p.mass.si,
                    resistance: 0.0,
                    gravity_force: 0.0,
                });
                lengths.push(None);
            }
        }
    }

    let n = nodes.len();
    let element_value = |spread: &conv_sema::scenario::Spread, length: Option<f64>| match spread.per
    {
        Per::Loop => spread.value.si * n as f64,
        Per::Unit => spread.value.si,
        Per::Metre => match length {
            Some(l) if l > 0.0 => spread.value.si / l,
            _ => spread.value.si,
        },
    };
    let elements = (0..n)
        .map(|j| {
            // The element from node j to node j+1 has the length of the unit it
            // leads into (the unit at j+1), or of unit j on the way out.
            let length = lengths[(j + 1) % n].or(lengths[j]);
            Element {
                from: j,
                to: (j + 1) % n,
                stiffness: element_value(&belt.stiffness, length),
                damping: element_value(&belt.damping, length),
                length,
            }
        })
        .collect();

    let take_up_element = match &s.take_up {
        TakeUp::Gravity { at, .. } | TakeUp::Fixed { at, .. } => {
            // The element that leaves the located node: after the last unit for
            // `seg.end`, before the first for `seg.start`.
            let node_of = |element: usize, end: End| -> Option<usize> {
                let candidates: Vec<usize> = nodes
                    .iter()
                    .enumerate()
                    .filter(|(_, node)| match node.kind {
                        NodeKind::Unit { element: e, .. } | NodeKind::Pulley { element: e } => {
                            e == element
                        }
                        NodeKind::DrivePulley { .. } => {
                            belt.elements.get(element).is_some_and(|el| {
                                matches!(el, BeltElement::Pulley(_)) && node.name == el.name()
                            })
                        }
                    })
                    .map(|(i, _)| i)
                    .collect();
                match end {
                    End::End => candidates.last().copied(),
                    End::Start => candidates.first().map(|&i| (i + n - 1) % n),
                }
            };
            node_of(at.element, at.end)
        }
    };

    Ring {
        nodes,
        elements,
        take_up_element,
    }
}
