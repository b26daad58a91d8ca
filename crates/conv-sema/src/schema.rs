//! The schema: every block kind, its label, its fields with their expected
//! dimension, default, range and meaning. This one table drives checking,
//! suggestions, hover text and the field tables of docs/language.md.

/// What a field's value must be.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum FieldType {
    /// A quantity of one of these dimensions, given as unit expressions
    /// (`"N*m"`); the first is the preferred one, shown in messages.
    Quantity(&'static [&'static str]),
    /// A whole number.
    Count,
    /// A string.
    Text,
    /// A list of quantities of this dimension.
    List(&'static str),
    /// A place in the belt loop: `return.end`, `carry.start`, or a pulley name.
    Location,
    /// The name of a `drive` block of the scenario (`follows = head`).
    DriveName,
    /// A list of the belt's segment names: `[carry, incline]`.
    Segments,
    /// A shaft of the drive: `motor`, `reducer_input` or `pulley`
    /// (`scenario::Shaft`).
    Shaft,
    /// The name of a start curve: `sine`, `triangular`, `trapezoid` or
    /// `parabolic` (`scenario::CurveKind::NAMES`).
    Curve,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Default {
    /// No default: the field must be written.
    Required,
    /// Optional with no value when absent.
    Optional,
    /// This value in SI units, with how the docs show it.
    Value(f64, &'static str),
}

/// Allowed range in SI units; `None` is unbounded.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Range {
    pub min: Option<f64>,
    pub min_inclusive: bool,
    pub max: Option<f64>,
    pub max_inclusive: bool,
}

impl Range {
    pub const ANY: Range = Range {
        min: None,
        min_inclusive: true,
        max: None,
        max_inclusive: true,
    };
    pub const POSITIVE: Range = Range {
        min: Some(0.0),
        min_inclusive: false,
        max: None,
        max_inclusive: true,
    };
    /// (0, 10000]: a segment's lumped units (`resources::MAX_UNITS_PER_SEGMENT`).
    pub const UNITS_PER_SEGMENT: Range = Range {
        min: Some(0.0),
        min_inclusive: false,
        max: Some(crate::resources::MAX_UNITS_PER_SEGMENT as f64),
        max_inclusive: true,
    };
    pub const NON_NEGATIVE: Range = Range {
        min: Some(0.0),
        min_inclusive: true,
        max: None,
        max_inclusive: true,
    };
    /// [1e-12, 1e-2]: the integrator's relative tolerance. Below 1e-12 (a
    /// few thousand times the double precision's rounding) CVODE cannot
    /// meet it and fails ("rtol = 1e-300" passed `check` once); above 1 %
    /// the answers are not worth reporting (the validation runs at 1e-6).
    pub const RELATIVE_TOLERANCE: Range = Range {
        min: Some(1e-12),
        min_inclusive: true,
        max: Some(1e-2),
        max_inclusive: true,
    };
    /// [1e-15 m, inf): the absolute tolerance on displacements; smaller
    /// (`atol = 1e-30 m` passed `check` once) and the solver runs out of
    /// steps at the first output.
    pub const ABSOLUTE_TOLERANCE: Range = Range {
        min: Some(1e-15),
        min_inclusive: true,
        max: None,
        max_inclusive: true,
    };
    /// (0, 1]: efficiencies.
    pub const FRACTION: Range = Range {
        min: Some(0.0),
        min_inclusive: false,
        max: Some(1.0),
        max_inclusive: true,
    };
    /// [0, 1): a speed droop.
    pub const OPEN_FRACTION_FROM_ZERO: Range = Range {
        min: Some(0.0),
        min_inclusive: true,
        max: Some(1.0),
        max_inclusive: false,
    };
    /// (0, 1): slips.
    pub const OPEN_FRACTION: Range = Range {
        min: Some(0.0),
        min_inclusive: false,
        max: Some(1.0),
        max_inclusive: false,
    };

    pub fn contains(&self, v: f64) -> bool {
        let above = match self.min {
            None => true,
            Some(m) if self.min_inclusive => v >= m,
            Some(m) => v > m,
        };
        let below = match self.max {
            None => true,
            Some(m) if self.max_inclusive => v <= m,
            Some(m) => v < m,
        };
        above && below
    }
}

/// Which `per` qualifiers a field takes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum PerRule {
    None,
    Required(&'static [&'static str]),
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FieldSpec {
    pub name: &'static str,
    pub ty: FieldType,
    pub default: Default,
    pub range: Range,
    pub per: PerRule,
    /// Fields of the same block this one means nothing without: writing
    /// this field without them is `conv::schema::missing_field` (a `lift`
    /// without the segment's `length` has no slope).
    pub needs: &'static [&'static str],
    /// Where the value is plausible for a belt conveyor (SI); outside it
    /// is allowed but warned about (`conv::range::implausible`), since it
    /// is more likely a unit slip than a design.
    pub plausible: Option<Range>,
    pub doc: &'static str,
}

/// What a block's labels mean.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum LabelRule {
    /// `belt { }`: no label.
    None,
    /// `drive head { }`, `segment carry { }`: a name others refer to.
    Name,
    /// `scenario "id" { }`: a string.
    Text,
    /// `gear 1 { }`: a whole number.
    Number,
    /// `motor induction { }`: a type chosen from the specs sharing this kind.
    Type,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BlockSpec {
    pub kind: &'static str,
    /// For `LabelRule::Type`: which type this spec is.
    pub type_name: Option<&'static str>,
    pub label: LabelRule,
    pub fields: &'static [FieldSpec],
    pub children: &'static [&'static BlockSpec],
    /// May appear more than once among its siblings.
    pub repeated: bool,
    pub required: bool,
    /// Holds expectations (`expect`) rather than fields.
    pub assertions: bool,
    pub doc: &'static str,
}

impl BlockSpec {
    pub fn field(&self, name: &str) -> Option<&'static FieldSpec> {
        self.fields.iter().find(|f| f.name == name)
    }

    /// The specs of child blocks of this kind (several when typed).
    pub fn children_of_kind(&self, kind: &str) -> Vec<&'static BlockSpec> {
        self.children
            .iter()
            .copied()
            .filter(|c| c.kind == kind)
            .collect()
    }
}

const fn field(
    name: &'static str,
    ty: FieldType,
    default: Default,
    range: Range,
    doc: &'static str,
) -> FieldSpec {
    FieldSpec {
        name,
        ty,
        default,
        range,
        per: PerRule::None,
        needs: &[],
        plausible: None,
        doc,
    }
}

/// `f`, meaningful only together with the fields `needs` of its block.
const fn needing(mut f: FieldSpec, needs: &'static [&'static str]) -> FieldSpec {
    f.needs = needs;
    f
}

/// `f`, warned about outside `[min, max]` (SI).
const fn plausible(mut f: FieldSpec, min: f64, max: f64) -> FieldSpec {
    f.plausible = Some(Range {
        min: Some(min),
        min_inclusive: true,
        max: Some(max),
        max_inclusive: true,
    });
    f
}

const fn q(units: &'static [&'static str]) -> FieldType {
    FieldType::Quantity(units)
}

const fn block(
    kind: &'static str,
    type_name: Option<&'static str>,
    label: LabelRule,
    fields: &'static [FieldSpec],
    children: &'static [&'static BlockSpec],
    doc: &'static str,
) -> BlockSpec {
    BlockSpec {
        kind,
        type_name,
        label,
        fields,
        children,
        repeated: false,
        required: false,
        assertions: false,
        doc,
    }
}

const fn required(mut b: BlockSpec) -> BlockSpec {
    b.required = true;
    b
}

const fn repeated(mut b: BlockSpec) -> BlockSpec {
    b.repeated = true;
    b
}

use self::Default::{Optional, Required, Value};

pub static SCENARIO: BlockSpec = required(block(
    "scenario",
    None,
    LabelRule::Text,
    &[
        field(
            "title",
            FieldType::Text,
            Optional,
            Range::ANY,
            "A one-line title for reports.",
        ),
        field(
            "description",
            FieldType::Text,
            Optional,
            Range::ANY,
            "Free text for reports.",
        ),
    ],
    &[],
    "Names the scenario; its label is the scenario's identifier.",
));

pub static MOTOR_INDUCTION: BlockSpec = required(block(
    "motor",
    Some("induction"),
    LabelRule::Type,
    &[
        field(
            "synchronous_speed",
            q(&["rpm"]),
            Required,
            Range::POSITIVE,
            "n_1, the synchronous speed.",
        ),
        field(
            "rated_speed",
            q(&["rpm"]),
            Required,
            Range::POSITIVE,
            "Speed at rated load; sets each gear's designed belt speed.",
        ),
        field(
            "breakdown_torque",
            q(&["N*m"]),
            Required,
            Range::POSITIVE,
            "T_max of the Kloss curve (eq. 25).",
        ),
        field(
            "critical_slip",
            q(&["1"]),
            Required,
            Range::OPEN_FRACTION,
            "s_m, the slip at breakdown torque.",
        ),
        field(
            "rotor_inertia",
            q(&["kg*m^2"]),
            Value(0.0, "0 kg*m^2"),
            Range::NON_NEGATIVE,
            "Rotor inertia; the paper's model has none.",
        ),
        field(
            "rated_power",
            q(&["W"]),
            Optional,
            Range::POSITIVE,
            "Nameplate power; checked against the Kloss curve's torque at the rated speed (conv::design::motor_nameplate).",
        ),
    ],
    &[],
    "A three-phase induction motor on the Kloss curve (eq. 25), started before the clutch engages.",
));

pub static MOTOR_VFD: BlockSpec = required(block(
    "motor",
    Some("vfd"),
    LabelRule::Type,
    &[
        field("rated_speed", q(&["rpm"]), Required, Range::POSITIVE, "Motor speed at which the belt runs at the start curve's target speed."),
        field("max_torque", q(&["N*m"]), Required, Range::POSITIVE, "Torque limit of the inverter and motor."),
        field("rotor_inertia", q(&["kg*m^2"]), Value(0.0, "0 kg*m^2"), Range::NON_NEGATIVE, "Rotor inertia."),
        field("speed_gain", q(&["N*m*s/rad"]), Optional, Range::POSITIVE, "Proportional gain K_p of the PI speed loop; default: full torque at 10 % speed error."),
        field("integral_time", q(&["s"]), Value(1.0, "1 s"), Range::POSITIVE, "Integral time T_i of the PI speed loop (integral gain K_p / T_i); it removes the proportional loop's droop under load."),
        field("droop", q(&["1"]), Value(0.0, "0"), Range::OPEN_FRACTION_FROM_ZERO, "Speed droop for load sharing between drives with their own speed loops: the speed reference is lowered by droop x rated speed x (torque / max_torque). 0 (the default) is none."),
    ],
    &[],
    "A speed-controlled motor (variable-frequency drive) whose speed follows the start curve within its torque limit.",
));

pub static CLUTCH_TORQUE: BlockSpec = block(
    "clutch",
    Some("torque_controlled"),
    LabelRule::Type,
    &[field("capacity", q(&["N*m"]), Required, Range::POSITIVE, "Largest torque the clutch can transmit.")],
    &[],
    "An ideal clutch that transmits the torque the TCU asks for (eq. 23), up to its capacity, while it slips.",
);

pub static CLUTCH_DRY: BlockSpec = block(
    "clutch",
    Some("dry"),
    LabelRule::Type,
    &[
        field(
            "facing_friction",
            q(&["1"]),
            Required,
            Range::POSITIVE,
            "mu of the clutch facings in eq. 7.",
        ),
        field(
            "k1",
            q(&["N"]),
            Required,
            Range::NON_NEGATIVE,
            "K1 of eq. 7: torque = mu (K1 d + K2 d^2 + K3 d^3), d = x - x0.",
        ),
        field(
            "k2",
            q(&["N/m"]),
            Value(0.0, "0 N/m"),
            Range::ANY,
            "K2 of eq. 7.",
        ),
        field(
            "k3",
            q(&["N/m^2"]),
            Value(0.0, "0 N/m^2"),
            Range::ANY,
            "K3 of eq. 7.",
        ),
        field(
            "touch_point",
            q(&["mm"]),
            Required,
            Range::NON_NEGATIVE,
            "x0, the actuator travel where torque begins.",
        ),
        field(
            "max_travel",
            q(&["mm"]),
            Required,
            Range::POSITIVE,
            "Full actuator travel (clutch fully engaged).",
        ),
        field(
            "actuator_time",
            q(&["ms"]),
            Value(0.05, "50 ms"),
            Range::POSITIVE,
            "Time constant of the clutch actuator.",
        ),
    ],
    &[],
    "A dry friction clutch whose torque follows actuator travel (eq. 7).",
);

pub static SHIFT: BlockSpec = block(
    "shift",
    None,
    LabelRule::None,
    &[
        field(
            "release",
            q(&["s"]),
            Value(0.1, "100 ms"),
            Range::NON_NEGATIVE,
            "Clutch torque falls to zero.",
        ),
        field(
            "open",
            q(&["s"]),
            Value(0.1, "100 ms"),
            Range::NON_NEGATIVE,
            "Clutch open, no torque.",
        ),
        field(
            "neutral",
            q(&["s"]),
            Value(0.1, "100 ms"),
            Range::NON_NEGATIVE,
            "Gear to neutral.",
        ),
        field(
            "select",
            q(&["s"]),
            Value(0.1, "100 ms"),
            Range::NON_NEGATIVE,
            "Select the next gate.",
        ),
        field(
            "engage_gear",
            q(&["s"]),
            Value(0.2, "200 ms"),
            Range::NON_NEGATIVE,
            "Into the higher gear; over this phase the synchroniser brings the input shaft to the new gear's speed (docs/model.md, section 4).",
        ),
        field(
            "close_gap",
            q(&["s"]),
            Value(0.1, "100 ms"),
            Range::NON_NEGATIVE,
            "Clutch closes the bearing gap, no torque.",
        ),
        field(
            "touch",
            q(&["s"]),
            Value(0.2, "200 ms"),
            Range::NON_NEGATIVE,
            "Torque rises to the half-engagement point.",
        ),
    ],
    &[],
    "The upshift sequence (Li & Li 2022, section 4.1); defaults are the paper's.",
);

pub static GEARBOX_AMT: BlockSpec = block(
    "gearbox",
    Some("amt"),
    LabelRule::Type,
    &[
        field(
            "input_inertia",
            q(&["kg*m^2"]),
            Required,
            Range::NON_NEGATIVE,
            "J_i, the input shaft.",
        ),
        field(
            "output_inertia",
            q(&["kg*m^2"]),
            Required,
            Range::NON_NEGATIVE,
            "J_t, the gearbox at its output shaft.",
        ),
        field(
            "input_damping",
            q(&["N*m*s/rad"]),
            Value(0.0, "0 N*m*s/rad"),
            Range::NON_NEGATIVE,
            "C_i, viscous drag of the input shaft.",
        ),
        field(
            "output_damping",
            q(&["N*m*s/rad"]),
            Value(0.0, "0 N*m*s/rad"),
            Range::NON_NEGATIVE,
            "C_o, viscous drag of the output shaft.",
        ),
        field(
            "efficiency",
            q(&["%"]),
            Value(1.0, "100 %"),
            Range::FRACTION,
            "eta_g.",
        ),
        field(
            "gears",
            FieldType::List("1"),
            Required,
            Range::POSITIVE,
            "i_g of each gear, gear 1 first, strictly decreasing.",
        ),
    ],
    &[&SHIFT],
    "An automated mechanical transmission: gear table and shift timing (eq. 6, 8).",
);

pub static REDUCER: BlockSpec = required(block(
    "reducer",
    None,
    LabelRule::None,
    &[
        field("ratio", q(&["1"]), Required, Range::POSITIVE, "i_r."),
        field(
            "inertia",
            q(&["kg*m^2"]),
            Value(0.0, "0 kg*m^2"),
            Range::NON_NEGATIVE,
            "J_r at the reducer's output shaft.",
        ),
        field(
            "efficiency",
            q(&["%"]),
            Value(1.0, "100 %"),
            Range::FRACTION,
            "eta_r.",
        ),
    ],
    &[],
    "The reducer between gearbox (or motor) and drive pulley.",
));

pub static DRIVE_PULLEY: BlockSpec = required(block(
    "pulley",
    None,
    LabelRule::None,
    &[
        plausible(
            field("radius", q(&["m"]), Required, Range::POSITIVE, "r_d."),
            0.05,
            2.5,
        ),
        field(
            "wrap",
            q(&["deg"]),
            Value(std::f64::consts::PI, "180 deg"),
            Range::POSITIVE,
            "alpha, the wrap angle.",
        ),
        field(
            "friction",
            q(&["1"]),
            Required,
            Range::POSITIVE,
            "mu between belt and pulley lagging (Euler-Eytelwein, eq. 13).",
        ),
        field(
            "inertia",
            q(&["kg*m^2"]),
            Value(0.0, "0 kg*m^2"),
            Range::NON_NEGATIVE,
            "Pulley inertia about its shaft.",
        ),
        field(
            "creep_speed",
            q(&["m/s"]),
            Value(1e-3, "1 mm/s"),
            Range::POSITIVE,
            "v_c, the belt's creep speed on the lagging: the regularised Coulomb law passes tanh(1) = 76 % of the Euler-Eytelwein capacity at this slip speed.",
        ),
    ],
    &[],
    "The drive pulley.",
));

const FLYWHEEL_INERTIA: FieldSpec = field(
    "inertia",
    q(&["kg*m^2"]),
    Required,
    Range::POSITIVE,
    "The flywheel's moment of inertia about its shaft.",
);

pub static FLYWHEEL_MOTOR: BlockSpec = repeated(block(
    "flywheel",
    Some("motor"),
    LabelRule::Type,
    &[FLYWHEEL_INERTIA],
    &[],
    "A flywheel on the motor shaft: its inertia adds to the rotor's (J_m), turning with the motor at motor speed.",
));

pub static FLYWHEEL_REDUCER_INPUT: BlockSpec = repeated(block(
    "flywheel",
    Some("reducer_input"),
    LabelRule::Type,
    &[FLYWHEEL_INERTIA],
    &[],
    "A flywheel on the reducer's input shaft (the gearbox output; without a gearbox, the shaft into the reducer): its inertia adds to J_t, behind the clutch.",
));

pub static HOLDBACK: BlockSpec = block(
    "holdback",
    None,
    LabelRule::None,
    &[field(
        "capacity",
        q(&["N*m"]),
        Optional,
        Range::POSITIVE,
        "The torque the holdback is rated to hold at the pulley shaft; when given, a verdict judges the torque it held against it.",
    )],
    &[],
    "A holdback (backstop) on the drive pulley's shaft: it lets the pulley turn forward and locks it as soon as it would turn back, holding the torque the belt's weight puts on it; it lets go when the belt pulls forward again.",
);

pub static DRIVE: BlockSpec = required(repeated(block(
    "drive",
    None,
    LabelRule::Name,
    &[field(
        "at",
        FieldType::Location,
        Optional,
        Range::ANY,
        "The pulley this drive turns: `head` (the loop's start, the default) or a loop pulley by name.",
    ),
    field(
        "start_delay",
        q(&["s"]),
        Value(0.0, "0 s"),
        Range::NON_NEGATIVE,
        "How long after the start (t = 0) this drive is switched on; before, its motor gives no torque. Only for a drive other than the programme drive, whose start is t = 0.",
    ),
    field(
        "follows",
        FieldType::DriveName,
        Optional,
        Range::ANY,
        "VFD master-follower load sharing: the name of the master drive (the programme drive). This drive's VFD then has no speed loop of its own: its motor-torque command is `torque_ratio` times the master's.",
    ),
    needing(
        field(
            "torque_ratio",
            q(&["1"]),
            Value(1.0, "1"),
            Range::POSITIVE,
            "The follower's motor-torque command per unit of its master's: 0.5 makes a 2:1 share between two like drives.",
        ),
        &["follows"],
    )],
    &[
        &MOTOR_INDUCTION,
        &MOTOR_VFD,
        &CLUTCH_TORQUE,
        &CLUTCH_DRY,
        &GEARBOX_AMT,
        &REDUCER,
        &DRIVE_PULLEY,
        &FLYWHEEL_MOTOR,
        &FLYWHEEL_REDUCER_INPUT,
        &HOLDBACK,
    ],
    "A drive chain in power-flow order: motor, clutch, gearbox, reducer, pulley.",
)));

pub static SEGMENT: BlockSpec = repeated(block(
    "segment",
    None,
    LabelRule::Name,
    &[
        field(
            "mass",
            q(&["kg", "kg/m"]),
            Optional,
            Range::NON_NEGATIVE,
            "Belt that travels (and is lifted): total, or per metre with `length`. Required unless the belt has a `class` and `width` (then q_B = mass per area x width over `length`); not both.",
        ),
        field(
            "load",
            q(&["kg", "kg/m"]),
            Value(0.0, "0 kg"),
            Range::NON_NEGATIVE,
            "Bulk load carried: total, or per metre with `length`; or give `capacity` instead.",
        ),
        needing(
            field(
                "capacity",
                q(&["t/h"]),
                Optional,
                Range::NON_NEGATIVE,
                "Conveyed mass flow Q; the load per metre is q_G = Q / v with the belt's `speed` (not with `load`).",
            ),
            &["length"],
        ),
        field(
            "idler_mass",
            q(&["kg", "kg/m"]),
            Value(0.0, "0 kg"),
            Range::NON_NEGATIVE,
            "Rotating mass of the idler rolls reduced to the belt (J / r^2 per roll); turns with the belt but is not lifted: total, or per metre with `length`; or give an `idlers` block instead.",
        ),
        field(
            "units",
            FieldType::Count,
            Required,
            Range::UNITS_PER_SEGMENT,
            "How many lumped units this segment is cut into.",
        ),
        field(
            "length",
            q(&["m"]),
            Optional,
            Range::POSITIVE,
            "Segment length; needed by per-metre values and by `lift`.",
        ),
        needing(
            field(
                "lift",
                q(&["m"]),
                Value(0.0, "0 m"),
                Range::ANY,
                "Height gained from the segment's listed start to its end; its slope is lift over `length`.",
            ),
            &["length"],
        ),
        needing(
            field(
                "incline",
                q(&["deg"]),
                Optional,
                Range {
                    min: Some(-std::f64::consts::FRAC_PI_2),
                    min_inclusive: false,
                    max: Some(std::f64::consts::FRAC_PI_2),
                    max_inclusive: false,
                },
                "Slope delta from the segment's listed start to its end, instead of `lift`: lift = length sin(delta).",
            ),
            &["length"],
        ),
        field(
            "resistance",
            q(&["N"]),
            Optional,
            Range::NON_NEGATIVE,
            "This segment's running resistance; default: its DIN 22101 main resistance with a `din22101` block, else a share of the belt's by moving mass.",
        ),
        field(
            "special_resistance",
            q(&["N"]),
            Value(0.0, "0 N"),
            Range::NON_NEGATIVE,
            "Special resistances on this segment (skirt boards, belt cleaners and scrapers; DIN 22101 F_S), added to its running resistance.",
        ),
        field(
            "concave_radius",
            q(&["m"]),
            Optional,
            Range::POSITIVE,
            "Radius of the concave vertical curve the segment runs through (centre of curvature above the belt); standard verdict: the belt's peak tension there stays below R m' g cos delta, where it would lift off its idlers.",
        ),
    ],
    &[&IDLERS],
    "A run of belt (carrying or return strand), in layout order from the head.",
));

pub static IDLERS: BlockSpec = block(
    "idlers",
    None,
    LabelRule::None,
    &[
        field(
            "rotating_mass",
            q(&["kg"]),
            Required,
            Range::NON_NEGATIVE,
            "Rotating mass of the rolls of one idler set (all rolls of the set).",
        ),
        plausible(
            field(
                "pitch",
                q(&["m"]),
                Required,
                Range::POSITIVE,
                "Distance between idler sets along the strand.",
            ),
            0.3,
            10.0,
        ),
    ],
    &[],
    "The strand's idler sets: rotating mass per set over the pitch gives the segment's `idler_mass` per metre (not with `idler_mass`).",
);

pub static LOOP_PULLEY: BlockSpec = repeated(block(
    "pulley",
    None,
    LabelRule::Name,
    &[field(
        "mass",
        q(&["kg"]),
        Value(0.0, "0 kg"),
        Range::NON_NEGATIVE,
        "Equivalent translating mass of the pulley.",
    )],
    &[],
    "A pulley in the loop (tail, bend, snub).",
));

const STIFFNESS: FieldSpec = FieldSpec {
    name: "stiffness",
    ty: FieldType::Quantity(&["N/m"]),
    default: Optional,
    range: Range::POSITIVE,
    per: PerRule::Required(&["loop", "unit", "metre"]),
    needs: &[],
    plausible: None,
    doc: "Belt spring rate, with its meaning: `per loop` (whole loop), `per unit` (each element), `per metre` (EA over 1 m). Required unless the belt has a `class` (then EA = modulus x width per metre); not both.",
};

const DAMPING: FieldSpec = FieldSpec {
    name: "damping",
    ty: FieldType::Quantity(&["N*s/m"]),
    default: Optional,
    range: Range::NON_NEGATIVE,
    per: PerRule::Required(&["loop", "unit", "metre"]),
    needs: &[],
    plausible: None,
    doc: "Belt damping, with its meaning as for `stiffness`. Required unless the belt has a `class` (then EA tau per metre); not both.",
};

const BELT_CLASS_FIELDS: &[FieldSpec] = &[
    field(
        "strength",
        q(&["N/mm"]),
        Required,
        Range::POSITIVE,
        "Rated (minimum) breaking strength per width k_N (ST 2000 and EP 2000 are 2000 N/mm); times the belt's `width` it is the rated strength.",
    ),
    field(
        "mass_per_area",
        q(&["kg/m^2"]),
        Required,
        Range::POSITIVE,
        "Belt mass per square metre; times `width` it is q_B.",
    ),
    field(
        "modulus",
        q(&["N/mm"]),
        Required,
        Range::POSITIVE,
        "Elastic modulus per width (EA / B); times `width` it is EA.",
    ),
    field(
        "relaxation_time",
        q(&["ms"]),
        Optional,
        Range::NON_NEGATIVE,
        "Kelvin-Voigt relaxation time tau = c / k of the belt: damping per metre EA tau. This or `damping_ratio`, not both.",
    ),
    field(
        "damping_ratio",
        q(&["%"]),
        Optional,
        Range::NON_NEGATIVE,
        "Damping ratio zeta of the belt's lowest mode with the drive pulley's rim held; the belt gets tau = 2 zeta / omega_1. This or `relaxation_time`, not both.",
    ),
];

pub static BELT_CLASS_STEEL_CORD: BlockSpec = block(
    "class",
    Some("steel_cord"),
    LabelRule::Type,
    BELT_CLASS_FIELDS,
    &[],
    "A steel-cord belt class (DIN 22131 / ISO 15236); needs the belt's `width`.",
);

pub static BELT_CLASS_FABRIC: BlockSpec = block(
    "class",
    Some("fabric"),
    LabelRule::Type,
    BELT_CLASS_FIELDS,
    &[],
    "A fabric (EP) belt class (DIN 22102 / ISO 14890); needs the belt's `width`.",
);

pub static DIN22101: BlockSpec = block(
    "din22101",
    None,
    LabelRule::None,
    &[
        plausible(
            field(
                "friction_factor",
                q(&["1"]),
                Required,
                Range::POSITIVE,
                "f, the artificial friction factor of the main resistance F_H = f L g (q_R + (q_B + q_G) cos delta) per segment.",
            ),
            0.008,
            0.05,
        ),
        field(
            "coefficient",
            q(&["1"]),
            Optional,
            Range {
                min: Some(1.0),
                min_inclusive: true,
                max: None,
                max_inclusive: true,
            },
            "C, main plus secondary over main resistance; default 1 (no secondary resistance). Not with `secondary_resistance`.",
        ),
        field(
            "secondary_resistance",
            q(&["N"]),
            Optional,
            Range::NON_NEGATIVE,
            "F_N written out (feeding, pulley bearings and bending); not with `coefficient`.",
        ),
    ],
    &[],
    "Running resistance per DIN 22101 / ISO 5048: each segment without its own `resistance` gets its main resistance, the secondary resistance is shared in proportion to it.",
);

pub static BELT: BlockSpec = required(block(
    "belt",
    None,
    LabelRule::None,
    &[
        STIFFNESS,
        DAMPING,
        field(
            "resistance",
            q(&["N"]),
            Optional,
            Range::NON_NEGATIVE,
            "F_f, total running resistance, shared by moving mass (not with a `din22101` block).",
        ),
        field(
            "resistance_smoothing",
            q(&["m/s"]),
            Value(0.01, "0.01 m/s"),
            Range::POSITIVE,
            "v_s of the Coulomb smoothing F tanh(v / v_s).",
        ),
        field(
            "slack_smoothing",
            q(&["N"]),
            Optional,
            Range::POSITIVE,
            "T_delta, the tension width over which the tension-only element law is smoothed at slack; default 1 % of the take-up's strand tension at rest.",
        ),
        needing(
            field(
                "breakaway_factor",
                q(&["1"]),
                Optional,
                Range {
                    min: Some(1.0),
                    min_inclusive: true,
                    max: None,
                    max_inclusive: true,
                },
                "Starting (breakaway) over running resistance at the first motion; it falls to 1 as the speed passes `breakaway_speed` (docs/model.md).",
            ),
            &["breakaway_speed"],
        ),
        needing(
            field(
                "breakaway_speed",
                q(&["m/s"]),
                Optional,
                Range::POSITIVE,
                "Speed scale over which the starting resistance falls to the running one: factor 1 + (b - 1) exp(-|v| / v_b).",
            ),
            &["breakaway_factor"],
        ),
        plausible(
            field(
                "width",
                q(&["mm"]),
                Optional,
                Range::POSITIVE,
                "Belt width B; with a `class` it gives the belt's mass per metre, EA and rated strength.",
            ),
            0.3,
            3.2,
        ),
        field(
            "speed",
            q(&["m/s"]),
            Optional,
            Range::POSITIVE,
            "Design belt speed v at which a segment's `capacity` is conveyed (q_G = Q / v).",
        ),
    ],
    &[&SEGMENT, &LOOP_PULLEY, &BELT_CLASS_STEEL_CORD, &BELT_CLASS_FABRIC, &DIN22101],
    "The belt loop: segments and pulleys in layout order from the head pulley.",
));

/// A gravity or winch take-up's carriage travel (the same end stops).
const TAKE_UP_TRAVEL: FieldSpec = field(
    "travel",
    q(&["m"]),
    Value(f64::INFINITY, "unlimited"),
    Range::POSITIVE,
    "Carriage travel available either way; at its ends the carriage meets its stops.",
);

pub static TAKE_UP_GRAVITY: BlockSpec = required(block(
    "take_up",
    Some("gravity"),
    LabelRule::Type,
    &[
        field(
            "force",
            q(&["N"]),
            Required,
            Range::POSITIVE,
            "F_t, the counterweight force on the take-up pulley (two strands).",
        ),
        field(
            "mass",
            q(&["kg"]),
            Required,
            Range::POSITIVE,
            "Carriage, pulley and counterweight mass.",
        ),
        TAKE_UP_TRAVEL,
        field(
            "at",
            FieldType::Location,
            Required,
            Range::ANY,
            "Where in the loop: `return.end` is next to the head on the return strand.",
        ),
    ],
    &[],
    "A gravity take-up.",
));

pub static TAKE_UP_FIXED: BlockSpec = required(block(
    "take_up",
    Some("fixed"),
    LabelRule::Type,
    &[
        field(
            "pretension",
            q(&["N"]),
            Required,
            Range::POSITIVE,
            "Strand tension at the take-up at rest.",
        ),
        field(
            "at",
            FieldType::Location,
            Required,
            Range::ANY,
            "Where in the loop.",
        ),
    ],
    &[],
    "A fixed (screw) take-up.",
));

pub static TAKE_UP_WINCH: BlockSpec = required(block(
    "take_up",
    Some("winch"),
    LabelRule::Type,
    &[
        field(
            "set_tension",
            q(&["N"]),
            Required,
            Range::POSITIVE,
            "T_set, the strand tension the winch holds at the take-up (each of its two strands).",
        ),
        field(
            "bandwidth",
            q(&["rad/s"]),
            Required,
            Range::POSITIVE,
            "omega_b, the closed tension loop's bandwidth: a tension error decays as exp(-omega_b t) while the carriage moves freely (docs/model.md, \"Winch take-up\").",
        ),
        TAKE_UP_TRAVEL,
        field(
            "speed_limit",
            q(&["m/s"]),
            Required,
            Range::POSITIVE,
            "v_max, the largest carriage speed the winch gives (either way).",
        ),
        field(
            "at",
            FieldType::Location,
            Required,
            Range::ANY,
            "Where in the loop: `return.end` is next to the head on the return strand.",
        ),
    ],
    &[],
    "A tension-controlled winch take-up.",
));

pub static GEAR_STEP: BlockSpec = repeated(block(
    "gear",
    None,
    LabelRule::Number,
    &[
        field("ramp", q(&["s"]), Required, Range::ANY, "T_k, the trapezoid's duration (eq. 5)."),
        field("hold", q(&["s"]), Value(0.0, "0 s"), Range::ANY, "Run time at constant speed after the ramp."),
        field("a_max", q(&["m/s^2"]), Optional, Range::POSITIVE, "Plateau acceleration; default: from the gear's speed step. Checked against it when given."),
    ],
    &[],
    "One gear's trapezoid.",
));

pub static START_SEGMENTED: BlockSpec = required(block(
    "start",
    Some("segmented"),
    LabelRule::Type,
    &[field(
        "feedback_gain",
        q(&["1"]),
        Value(1.0, "1"),
        Range::NON_NEGATIVE,
        "TCU feedback on output-shaft acceleration error, relative to the feed-forward inertia.",
    )],
    &[&GEAR_STEP],
    "The segmented curve (eq. 5): one trapezoid per gear through the AMT.",
));

const TARGET: FieldSpec = field(
    "target",
    q(&["m/s"]),
    Required,
    Range::POSITIVE,
    "v_b, the belt speed reached.",
);
const TIME: FieldSpec = field(
    "time",
    q(&["s"]),
    Required,
    Range::ANY,
    "T, the start time.",
);

pub static START_SINE: BlockSpec = required(block(
    "start",
    Some("sine"),
    LabelRule::Type,
    &[TARGET, TIME],
    &[],
    "Harrison's sine curve (eq. 1).",
));
pub static START_TRIANGULAR: BlockSpec = required(block(
    "start",
    Some("triangular"),
    LabelRule::Type,
    &[TARGET, TIME],
    &[],
    "Nordell's triangular curve (eq. 2).",
));
pub static START_PARABOLIC: BlockSpec = required(block(
    "start",
    Some("parabolic"),
    LabelRule::Type,
    &[TARGET, TIME],
    &[],
    "Bardos' parabolic curve (eq. 4).",
));
pub static START_TRAPEZOID: BlockSpec = required(block(
    "start",
    Some("trapezoid"),
    LabelRule::Type,
    &[
        TARGET,
        TIME,
        field(
            "n",
            FieldType::Count,
            Value(4.0, "4"),
            Range::ANY,
            "N of eq. 3: the ramps take T/N each (N >= 4).",
        ),
    ],
    &[],
    "Song's trapezoidal curve (eq. 3).",
));

pub static STOP_COAST: BlockSpec = block(
    "stop",
    Some("coast"),
    LabelRule::Type,
    &[field(
        "at",
        q(&["s"]),
        Optional,
        Range::ANY,
        "When the power goes off, from the run's start (t = 0); `end_of_start` may be used. After t = 0: after the start, or during it (a power failure on a ramp or in a shift cuts the start there). Exactly one of `at` and a `when` block.",
    )],
    &[&WHEN],
    "A coast stop (after the start, or during it: a power failure): at `at` (or when its `when` condition holds) every drive's motor torque falls to zero and the belt runs down against its resistance; the run ends when the belt is at rest, or at `simulate.until`.",
);

pub static STOP_BRAKE: BlockSpec = block(
    "stop",
    Some("brake"),
    LabelRule::Type,
    &[
        field(
            "at",
            q(&["s"]),
            Optional,
            Range::ANY,
            "When the power goes off, from the run's start (t = 0); `end_of_start` may be used. After t = 0: after the start, or during it (a power failure on a ramp or in a shift cuts the start there). Exactly one of `at` and a `when` block.",
        ),
        field(
            "on",
            FieldType::Shaft,
            Optional,
            Range::ANY,
            "The programme drive's shaft the brake acts on: `motor`, `reducer_input` (the gearbox's output) or `pulley`; `pulley` when not written. `motor` only for a drive without a clutch.",
        ),
        field(
            "torque",
            q(&["N*m"]),
            Required,
            Range::POSITIVE,
            "The brake's full (sliding and holding) torque at the shaft it is on.",
        ),
        field(
            "delay",
            q(&["s"]),
            Value(0.0, "0 s"),
            Range::NON_NEGATIVE,
            "From the power-off to the brake's first torque (the belt coasts meanwhile).",
        ),
        field(
            "ramp",
            q(&["s"]),
            Value(0.0, "0 s"),
            Range::NON_NEGATIVE,
            "The brake torque rises linearly from zero to full over this time; 0 s: at once.",
        ),
    ],
    &[&WHEN],
    "A braked stop after the start (an emergency stop): at `at` (or when its `when` condition holds) every drive's motor torque falls to zero, and after `delay` a brake on a shaft of the programme drive (`on`) applies its torque, rising over `ramp`. It is a Coulomb brake: sliding, it passes its torque against the rotation, and once the shaft has stopped it holds it at rest as long as the torque holding needs is within its torque, slipping again beyond. The brake heat is a loss of the energy balance. The run ends when the belt is at rest, or at `simulate.until`.",
);

/// The condition of an event (`stop coast { when { front.speed >= 4 m/s } }`):
/// one comparison, written like an expectation without an aggregate.
pub static WHEN: BlockSpec = BlockSpec {
    kind: "when",
    type_name: None,
    label: LabelRule::None,
    fields: &[],
    children: &[],
    repeated: false,
    required: false,
    assertions: true,
    doc: "The event's condition instead of its time `at`: one comparison of a signal's present value with a limit, `front.speed >= 4 m/s` (PROBE.speed|position|tension, DRIVE.belt_speed|output_speed; `>=`, `>`, `<=` or `<`). The event happens the first time the signal crosses the limit in the written direction.",
};

pub static STOP_RAMP: BlockSpec = block(
    "stop",
    Some("ramp"),
    LabelRule::Type,
    &[
        field(
            "at",
            q(&["s"]),
            Optional,
            Range::ANY,
            "When the ramp begins, from the run's start (t = 0); `end_of_start` may be used. After t = 0: after the start, or during it (the ramp then starts from the reference the drive had there). Exactly one of `at` and a `when` block.",
        ),
        field(
            "curve",
            FieldType::Curve,
            Required,
            Range::ANY,
            "The ramp's shape, one of the start curves read backwards: `sine` (eq. 1), `triangular` (eq. 2), `trapezoid` (eq. 3, with `n`) or `parabolic` (eq. 4).",
        ),
        field(
            "time",
            q(&["s"]),
            Required,
            Range::ANY,
            "T, the ramp's duration: the speed reference reaches zero at `at + time`.",
        ),
        field(
            "n",
            FieldType::Count,
            Optional,
            Range::ANY,
            "N of eq. 3 for `curve = trapezoid`: its flanks take T/N each (N >= 4); 4 when not written. Only with `curve = trapezoid`.",
        ),
    ],
    &[&WHEN],
    "A speed-controlled stop (a ramp stop): the power stays on, and from `at` the speed reference of every drive with a speed loop (a VFD) falls from its value at the stop to zero along `curve` over `time`; each such drive follows it with its speed loop within its torque limit (motoring and generating), a follower follows its master's torque as in the start, and a drive that cannot follow a speed reference (an induction motor on its curve, a drive with a clutch) is refused (`conv::model::unsupported`). After the ramp the reference stays zero. The run ends when the belt is at rest, or at `simulate.until`.",
);

/// A drive trip: one drive of several loses its torque with a time constant
/// while the others go on (docs/language.md, "`trip`").
pub static TRIP: BlockSpec = repeated(block(
    "trip",
    None,
    LabelRule::None,
    &[
        field(
            "drive",
            FieldType::DriveName,
            Required,
            Range::ANY,
            "The drive that trips: the name of one drive of several (a trip of the only drive is a stop: `stop coast`).",
        ),
        field(
            "at",
            q(&["s"]),
            Optional,
            Range::NON_NEGATIVE,
            "When the drive trips, from the run's start (t = 0); `end_of_start` may be used. Before `simulate.until`, and before a `stop`. Exactly one of `at` and a `when` block.",
        ),
        field(
            "time_constant",
            q(&["s"]),
            Required,
            Range::NON_NEGATIVE,
            "tau: from `at` the drive's motor torque is multiplied by exp(-(t - at) / tau); 0 s: it falls to zero at once.",
        ),
    ],
    &[&WHEN],
    "A drive trip: from `at` (or from when its `when` condition holds) one drive's motor torque falls with a time constant (its followers' with it), while the other drives go on under the programme; the belt runs on with them.",
));

pub static SIMULATE: BlockSpec = required(block(
    "simulate",
    None,
    LabelRule::None,
    &[
        field(
            "until",
            q(&["s"]),
            Required,
            Range::POSITIVE,
            "End time; `end_of_start` is the end of the last hold (or of the curve).",
        ),
        field(
            "output_every",
            q(&["s"]),
            Value(0.01, "10 ms"),
            Range::POSITIVE,
            "Output interval of the trace.",
        ),
        field(
            "rtol",
            q(&["1"]),
            Value(1e-6, "1e-6"),
            Range::RELATIVE_TOLERANCE,
            "Relative tolerance of the integrator.",
        ),
        field(
            "atol",
            q(&["m"]),
            Value(1e-6, "1e-6 m"),
            Range::ABSOLUTE_TOLERANCE,
            "Absolute tolerance on belt displacements; other states are scaled from it.",
        ),
        field(
            "max_step",
            q(&["s"]),
            Value(0.05, "50 ms"),
            Range::POSITIVE,
            "Largest integrator step.",
        ),
    ],
    &[],
    "Solver and output settings.",
));

pub static LIMITS: BlockSpec = block(
    "limits",
    None,
    LabelRule::None,
    &[
        field(
            "max_acceleration",
            q(&["m/s^2"]),
            Value(0.3, "0.3 m/s^2"),
            Range::POSITIVE,
            "Largest allowed belt acceleration, and deceleration in a `stop ramp`.",
        ),
        field(
            "min_slip_margin",
            q(&["1"]),
            Value(1.0, "1"),
            Range::POSITIVE,
            "Least drive-pulley slip margin F_2 (e^(mu alpha) - 1) / (F_1 - F_2).",
        ),
        field(
            "min_ramp_periods",
            q(&["1"]),
            Value(3.0, "3"),
            Range::POSITIVE,
            "A ramp should span at least this many fundamental belt periods.",
        ),
        field(
            "max_drag_fraction",
            q(&["1"]),
            Value(0.2, "0.2"),
            Range::POSITIVE,
            "Largest plausible drive-train drag at rated speed, as a fraction of rated torque.",
        ),
        field(
            "max_carry_slack_time",
            q(&["s"]),
            Value(0.0, "0 s"),
            Range::NON_NEGATIVE,
            "Longest time any carry-strand element may be slack during the start (built-in verdict); 0 s: the carry strand stays taut.",
        ),
        field(
            "max_take_up_stop_force",
            q(&["N"]),
            Value(0.0, "0 N"),
            Range::NON_NEGATIVE,
            "Largest force allowed on a gravity take-up's end stops (built-in verdict of a take-up with a `travel`); 0 N: the carriage is not held at a stop.",
        ),
        field(
            "min_safety_factor",
            q(&["1"]),
            Optional,
            Range { min: Some(1.0), min_inclusive: false, ..Range::POSITIVE },
            "Least belt safety factor (rated strength over peak tension) after the start; default by belt class: 6.7 steel-cord, 8.0 fabric (DIN 22101 as a secondary source quotes it; docs/model.md, section 10).",
        ),
        field(
            "min_safety_factor_start",
            q(&["1"]),
            Optional,
            Range { min: Some(1.0), min_inclusive: false, ..Range::POSITIVE },
            "Least belt safety factor during the start (momentary); default by belt class: 4.8 steel-cord, 5.4 fabric (not verified against DIN 22101: docs/model.md, section 10).",
        ),
        field(
            "max_sag_ratio",
            q(&["1"]),
            Value(0.01, "1 %"),
            Range::OPEN_FRACTION,
            "Largest sag between idler sets over their pitch, h/a, after the start.",
        ),
        field(
            "max_sag_ratio_start",
            q(&["1"]),
            Value(0.02, "2 %"),
            Range::OPEN_FRACTION,
            "Largest sag ratio h/a during the start.",
        ),
    ],
    &[],
    "Design limits for the checks and verdicts.",
);

pub static LOAD_CASE: BlockSpec = repeated(block(
    "load_case",
    None,
    LabelRule::Name,
    &[field(
        "loaded",
        FieldType::Segments,
        Optional,
        Range::ANY,
        "The segments that carry their load as written, `[carry]`; every other segment runs empty, `[]` is the empty belt. Without `loaded` every segment carries its load as written (the fully loaded case).",
    )],
    &[&EXPECT],
    "A load case: the file simulated with only the `loaded` segments carrying their load, as a run of its own; an `expect` inside applies to this case only, one at the top level to every case.",
));

pub static EXPECT: BlockSpec = BlockSpec {
    kind: "expect",
    type_name: None,
    label: LabelRule::None,
    fields: &[],
    children: &[],
    repeated: true,
    required: false,
    assertions: true,
    doc: "Expectations on the simulated run: `max_abs(front.acceleration) <= 0.3 m/s^2`.",
};

/// The blocks allowed at the top level of a scenario file.
pub static TOP_LEVEL: &[&BlockSpec] = &[
    &SCENARIO,
    &DRIVE,
    &BELT,
    &TAKE_UP_GRAVITY,
    &TAKE_UP_FIXED,
    &TAKE_UP_WINCH,
    &START_SEGMENTED,
    &START_SINE,
    &START_TRIANGULAR,
    &START_TRAPEZOID,
    &START_PARABOLIC,
    &STOP_COAST,
    &STOP_BRAKE,
    &STOP_RAMP,
    &TRIP,
    &SIMULATE,
    &LIMITS,
    &EXPECT,
    &LOAD_CASE,
];

/// Specs among `candidates` with this kind.
pub fn of_kind(candidates: &[&'static BlockSpec], kind: &str) -> Vec<&'static BlockSpec> {
    candidates
        .iter()
        .copied()
        .filter(|c| c.kind == kind)
        .collect()
}

/// Every spec reachable from the top level, for documentation and tooling.
pub fn all_specs() -> Vec<&'static BlockSpec> {
    fn walk(spec: &'static BlockSpec, out: &mut Vec<&'static BlockSpec>) {
        if !out.iter().any(|s| std::ptr::eq(*s, spec)) {
            out.push(spec);
            for child in spec.children {
                walk(child, out);
            }
        }
    }
    let mut out = Vec::new();
    for spec in TOP_LEVEL {
        walk(spec, &mut out);
    }
    out
}

/// Aggregates allowed on the left of an expectation.
pub const AGGREGATES: &[&str] = &["max", "min", "max_abs", "final"];
/// Quantities of a probe (and of `belt`, over the whole loop, and of a
/// segment, over the whole strand).
pub const PROBE_QUANTITIES: &[(&str, &str)] = &[
    ("speed", "m/s"),
    ("acceleration", "m/s^2"),
    ("jerk", "m/s^3"),
    ("tension", "N"),
    ("position", "m"),
];
/// The probe quantities an event's condition (`when { ... }`) can watch:
/// functions of the solver's state, whose crossing of a limit is a root the
/// solver locates (an acceleration or jerk is not one).
pub const CONDITION_PROBE_QUANTITIES: &[&str] = &["speed", "position", "tension"];
/// The drive quantities an event's condition can watch (states of the
/// drive's chain).
pub const CONDITION_DRIVE_QUANTITIES: &[&str] = &["belt_speed", "output_speed"];
/// Quantities of the take-up (`take_up.q`; a gravity or winch take-up only).
pub const TAKE_UP_QUANTITIES: &[(&str, &str)] = &[("position", "m"), ("stop_force", "N")];
/// The values of the standard verdicts an expectation compares without an
/// aggregate (`safety_factor.start >= 5.4`): each is already one number of
/// the run, the one the standard verdict judges (docs/reports.md, "Standard
/// verdicts"). `(owner, name, unit, meaning)`; the `sag` owner's name is
/// any segment of the belt (`SEGMENT` here).
pub const STANDARD_VALUES: &[(&str, &str, &str, &str)] = &[
    (
        "safety_factor",
        "start",
        "1",
        "least belt safety factor (rated strength / peak tension of any element) up to end_of_start",
    ),
    (
        "safety_factor",
        "steady",
        "1",
        "least belt safety factor after end_of_start",
    ),
    (
        "sag",
        "SEGMENT",
        "1",
        "largest sag ratio h/a = m' g a / (8 T) of the segment between its idler sets, at its least tension",
    ),
    (
        "take_up",
        "travel",
        "m",
        "largest travel of the gravity take-up's carriage either way",
    ),
    (
        "motor",
        "rms_torque",
        "N*m",
        "rms torque of the head drive's motor from 0 to end_of_start",
    ),
    (
        "stop",
        "at",
        "s",
        "when the stop began, from the run's start: its `at`, or for a stop on a `when` condition the time the run found it to hold (NaN, failing every comparison, when the condition never held)",
    ),
    (
        "stop",
        "time",
        "s",
        "stopping time: from the stop to the belt at rest (a run with a `stop`; NaN, failing every comparison, while the belt is not at rest)",
    ),
    (
        "stop",
        "distance",
        "m",
        "the belt's mean travel from the stop to rest (or to the end of the run)",
    ),
    (
        "stop",
        "reverse_distance",
        "m",
        "how far the belt on a drive pulley ran back after the stop, below the furthest position it reached there",
    ),
    (
        "stop",
        "brake_heat",
        "J",
        "a `stop brake`'s brake heat from the stop to the end of the run (its sliding torque times its shaft's speed, integrated)",
    ),
    (
        "stop",
        "ramp_error",
        "m/s",
        "a `stop ramp`'s largest deviation of the belt's speed on the programme drive's pulley from the ramp (the speed reference as a belt speed), from the stop to rest or to the end of the run",
    ),
];
/// The owners of [`STANDARD_VALUES`], in order, once each.
pub const STANDARD_OWNERS: &[&str] = &["safety_factor", "sag", "take_up", "motor", "stop"];
/// Quantities of a drive.
pub const DRIVE_QUANTITIES: &[(&str, &str)] = &[
    ("slip_margin", "1"),
    ("tight_tension", "N"),
    ("loose_tension", "N"),
    ("motor_speed", "rpm"),
    ("motor_torque", "N*m"),
    ("clutch_torque", "N*m"),
    ("clutch_heat", "J"),
    ("output_speed", "rpm"),
    ("output_acceleration", "rad/s^2"),
    ("output_jerk", "rad/s^3"),
    ("belt_speed", "m/s"),
    ("pulley_slip_speed", "m/s"),
    ("pulley_slip_distance", "m"),
    ("pulley_slip_heat", "J"),
];
