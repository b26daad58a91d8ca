//! The recorded time series: one sample per `simulate.output_every`. Only
//! the quantities reported are kept (never the full state history), so
//! memory is O(states + probes x samples).

use conv_model::programme::PhaseKind;

#[derive(Clone, Debug, Default, PartialEq)]
pub struct Trace {
    /// s.
    pub time: Vec<f64>,
    pub phase: Vec<PhaseKind>,
    /// Engaged gear, 1-based; 0 in neutral.
    pub gear: Vec<u32>,
    /// The TCU's commanded belt acceleration (after its ramp re-plan), m/s^2.
    pub commanded_acceleration: Vec<f64>,
    /// The programme's designed belt speed, m/s.
    pub commanded_speed: Vec<f64>,
    pub probes: Vec<ProbeSeries>,
    pub drives: Vec<DriveSeries>,
    /// Gravity take-up carriage travel from its initial position, m (empty
    /// for a fixed take-up).
    pub take_up_position: Vec<f64>,
}

#[derive(Clone, Debug, Default, PartialEq)]
pub struct ProbeSeries {
    pub name: String,
    /// Ring node index.
    pub node: usize,
    /// m/s.
    pub speed: Vec<f64>,
    /// m/s^2, from the right-hand side.
    pub acceleration: Vec<f64>,
    /// m/s^3, from `J f + df/dt`.
    pub jerk: Vec<f64>,
    /// Tension of the element leaving the node downstream, N.
    pub tension: Vec<f64>,
    /// Displacement from the initial position, m.
    pub position: Vec<f64>,
}

#[derive(Clone, Debug, Default, PartialEq)]
pub struct DriveSeries {
    pub name: String,
    /// F_1 (element 0), N.
    pub tight_tension: Vec<f64>,
    /// F_2 (element n-1), N.
    pub loose_tension: Vec<f64>,
    /// F_2 (e^(mu alpha) - 1) / (F_1 - F_2); infinite when nothing is transmitted.
    pub slip_margin: Vec<f64>,
    /// rad/s.
    pub motor_speed: Vec<f64>,
    /// N*m.
    pub motor_torque: Vec<f64>,
    /// N*m (the internal torque while locked).
    pub clutch_torque: Vec<f64>,
    /// Motor minus input-shaft speed, rad/s.
    pub clutch_slip: Vec<f64>,
    /// J.
    pub clutch_heat: Vec<f64>,
    /// AMT output-shaft speed, rad/s.
    pub output_speed: Vec<f64>,
    /// rad/s^2.
    pub output_acceleration: Vec<f64>,
    /// rad/s^3.
    pub output_jerk: Vec<f64>,
}

/// One named column of the trace, for CSV and summaries.
pub struct Column<'a> {
    pub name: String,
    pub unit: &'static str,
    pub values: &'a [f64],
}

impl Trace {
    pub fn len(&self) -> usize {
        self.time.len()
    }

    pub fn is_empty(&self) -> bool {
        self.time.is_empty()
    }

    /// Every numeric column except time, in CSV order.
    pub fn columns(&self) -> Vec<Column<'_>> {
        let mut out = vec![
            Column {
                name: "command.acceleration".into(),
                unit: "m/s^2",
                values: &self.commanded_acceleration,
            },
            Column {
                name: "command.speed".into(),
                unit: "m/s",
                values: &self.commanded_speed,
            },
        ];
        for p in &self.probes {
            let n = &p.name;
            out.extend([
                Column {
                    name: format!("{n}.speed"),
                    unit: "m/s",
                    values: &p.speed,
                },
                Column {
                    name: format!("{n}.acceleration"),
                    unit: "m/s^2",
                    values: &p.acceleration,
                },
                Column {
                    name: format!("{n}.jerk"),
                    unit: "m/s^3",
                    values: &p.jerk,
                },
                Column {
                    name: format!("{n}.tension"),
                    unit: "N",
                    values: &p.tension,
                },
                Column {
                    name: format!("{n}.position"),
                    unit: "m",
                    values: &p.position,
                },
            ]);
        }
        for d in &self.drives {
            let n = &d.name;
            out.extend([
                Column {
                    name: format!("{n}.tight_tension"),
                    unit: "N",
                    values: &d.tight_tension,
                },
                Column {
                    name: format!("{n}.loose_tension"),
                    unit: "N",
                    values: &d.loose_tension,
                },
                Column {
                    name: format!("{n}.slip_margin"),
                    unit: "1",
                    values: &d.slip_margin,
                },
                Column {
                    name: format!("{n}.motor_speed"),
                    unit: "rad/s",
                    values: &d.motor_speed,
                },
                Column {
                    name: format!("{n}.motor_torque"),
                    unit: "N*m",
                    values: &d.motor_torque,
                },
                Column {
                    name: format!("{n}.clutch_torque"),
                    unit: "N*m",
                    values: &d.clutch_torque,
                },
                Column {
                    name: format!("{n}.clutch_slip"),
                    unit: "rad/s",
                    values: &d.clutch_slip,
                },
                Column {
                    name: format!("{n}.clutch_heat"),
                    unit: "J",
                    values: &d.clutch_heat,
                },
                Column {
                    name: format!("{n}.output_speed"),
                    unit: "rad/s",
                    values: &d.output_speed,
                },
                Column {
                    name: format!("{n}.output_acceleration"),
                    unit: "rad/s^2",
                    values: &d.output_acceleration,
                },
                Column {
                    name: format!("{n}.output_jerk"),
                    unit: "rad/s^3",
                    values: &d.output_jerk,
                },
            ]);
        }
        if !self.take_up_position.is_empty() {
            out.push(Column {
                name: "take_up.position".into(),
                unit: "m",
                values: &self.take_up_position,
            });
        }
        out
    }
}
