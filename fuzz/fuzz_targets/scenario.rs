//! Structure-aware: `arbitrary` builds a mostly valid scenario - a drive of
//! one of each motor kind, an optional clutch and gearbox, a belt of 1 to 4
//! segments, a take-up, a start programme, probes and expectations - whose
//! values are usually plausible and sometimes at the edges (zero, negative,
//! huge, tiny, wrong unit, an expression). Random bytes rarely get past the
//! parser; these reach the checker, the lowering and the design checks
//! (modal analysis, slip and torque checks) on scenarios that almost work.

#![no_main]

use arbitrary::Arbitrary;
use libfuzzer_sys::fuzz_target;
use std::fmt::Write;

/// A value near a typical magnitude, or an edge case.
#[derive(Arbitrary, Debug, Clone, Copy)]
enum Value {
    /// typical * (1 + k/64), k in -64..=63: mostly plausible.
    Near(i8),
    Zero,
    Negative(u8),
    /// typical * 10^(e), e up to 300.
    Huge(u16),
    Tiny(u16),
    /// A quantity of the wrong dimension.
    WrongUnit,
    /// `typical / 2 + typical / 2`: an expression instead of a literal.
    Expression,
}

impl Value {
    fn show(self, typical: f64, unit: &str) -> String {
        let with_unit = |x: f64| {
            if unit.is_empty() {
                format!("{x:e}")
            } else {
                format!("{x:e} {unit}")
            }
        };
        match self {
            Value::Near(k) => with_unit(typical * (1.0 + f64::from(k) / 64.0)),
            Value::Zero => with_unit(0.0),
            Value::Negative(k) => with_unit(-typical * (1.0 + f64::from(k))),
            Value::Huge(e) => format!("{typical}e{} {unit}", e % 310),
            Value::Tiny(e) => format!("{typical}e-{} {unit}", e % 330),
            Value::WrongUnit => "3 kg*m/s".to_string(),
            Value::Expression => format!("({} + {}) / 2", with_unit(typical), with_unit(typical)),
        }
    }
}

#[derive(Arbitrary, Debug)]
enum Motor {
    Induction {
        synchronous: Value,
        rated: Value,
        breakdown: Value,
        slip: Value,
        inertia: Option<Value>,
    },
    Vfd {
        rated: Value,
        max_torque: Value,
        gain: Option<Value>,
    },
    Library,
}

#[derive(Arbitrary, Debug)]
enum Clutch {
    TorqueControlled(Value),
    Dry {
        friction: Value,
        k1: Value,
        touch: Value,
        travel: Value,
    },
}

#[derive(Arbitrary, Debug)]
struct Gearbox {
    input_inertia: Value,
    output_inertia: Value,
    damping: Option<Value>,
    gears: Vec<Value>,
    shift: Option<Value>,
    library: bool,
}

#[derive(Arbitrary, Debug)]
struct Segment {
    mass: Value,
    load: Option<Value>,
    units: u8,
    length: Option<Value>,
    lift: Option<Value>,
}

#[derive(Arbitrary, Debug)]
enum Qualifier {
    Loop,
    Unit,
    Metre,
}

impl Qualifier {
    fn text(&self) -> &'static str {
        match self {
            Qualifier::Loop => "per loop",
            Qualifier::Unit => "per unit",
            Qualifier::Metre => "per metre",
        }
    }
}

#[derive(Arbitrary, Debug)]
enum TakeUp {
    Gravity { force: Value, mass: Value, at_end: bool },
    Fixed { pretension: Value },
    None,
}

#[derive(Arbitrary, Debug)]
enum Start {
    Segmented { gears: Vec<(Value, Option<Value>)> },
    Curve { kind: u8, target: Value, time: Value },
    Library,
}

#[derive(Arbitrary, Debug)]
struct Spec {
    motor: Motor,
    clutch: Option<Clutch>,
    gearbox: Option<Gearbox>,
    ratio: Value,
    radius: Value,
    friction: Value,
    wrap: Option<Value>,
    segments: Vec<Segment>,
    tail_mass: Value,
    stiffness: (Value, Qualifier),
    damping: (Value, Qualifier),
    resistance: Option<Value>,
    take_up: TakeUp,
    start: Start,
    until_after: Value,
    output_every: Option<Value>,
    probes: Vec<(u8, u8)>,
    expect_speed: Option<Value>,
}

fn render(spec: &Spec) -> String {
    let mut s = String::new();
    s.push_str("use std::motors::li2022_300kw\nuse std::gearboxes::li2022_amt8\nuse std::curves::li2022_programme\n");
    s.push_str("scenario \"fuzz\" { title = \"generated\" }\n");
    s.push_str("drive head {\n");
    match &spec.motor {
        Motor::Induction {
            synchronous,
            rated,
            breakdown,
            slip,
            inertia,
        } => {
            let _ = writeln!(
                s,
                "  motor induction {{ synchronous_speed = {}  rated_speed = {}  breakdown_torque = {}  critical_slip = {}",
                synchronous.show(1500.0, "rpm"),
                rated.show(1485.0, "rpm"),
                breakdown.show(4456.0, "N*m"),
                slip.show(0.04, "")
            );
            if let Some(j) = inertia {
                let _ = writeln!(s, "    rotor_inertia = {}", j.show(4.0, "kg*m^2"));
            }
            s.push_str("  }\n");
        }
        Motor::Vfd {
            rated,
            max_torque,
            gain,
        } => {
            let _ = write!(
                s,
                "  motor vfd {{ rated_speed = {}  max_torque = {}",
                rated.show(1485.0, "rpm"),
                max_torque.show(2400.0, "N*m")
            );
            if let Some(g) = gain {
                let _ = write!(s, "  speed_gain = {}", g.show(3000.0, "N*m*s/rad"));
            }
            s.push_str(" }\n");
        }
        Motor::Library => s.push_str("  motor induction from li2022_300kw { }\n"),
    }
    match &spec.clutch {
        Some(Clutch::TorqueControlled(c)) => {
            let _ = writeln!(
                s,
                "  clutch torque_controlled {{ capacity = {} }}",
                c.show(4000.0, "N*m")
            );
        }
        Some(Clutch::Dry {
            friction,
            k1,
            touch,
            travel,
        }) => {
            let _ = writeln!(
                s,
                "  clutch dry {{ facing_friction = {}  k1 = {}  touch_point = {}  max_travel = {} }}",
                friction.show(0.3, ""),
                k1.show(20000.0, "N"),
                touch.show(2.0, "mm"),
                travel.show(10.0, "mm")
            );
        }
        None => {}
    }
    if let Some(g) = &spec.gearbox {
        if g.library {
            s.push_str("  gearbox amt from li2022_amt8 { }\n");
        } else {
            let gears: Vec<String> = g
                .gears
                .iter()
                .take(10)
                .enumerate()
                .map(|(i, v)| v.show(14.0 / (i as f64 + 1.0), ""))
                .collect();
            let _ = write!(
                s,
                "  gearbox amt {{ input_inertia = {}  output_inertia = {}  gears = [{}]",
                g.input_inertia.show(0.135, "kg*m^2"),
                g.output_inertia.show(10.0, "kg*m^2"),
                gears.join(", ")
            );
            if let Some(d) = g.damping {
                let _ = write!(s, "  input_damping = {}", d.show(0.03, "N*m*s/rad"));
            }
            if let Some(t) = g.shift {
                let _ = write!(s, "\n    shift {{ release = {} }}", t.show(0.1, "s"));
            }
            s.push_str(" }\n");
        }
    }
    let _ = writeln!(s, "  reducer {{ ratio = {} }}", spec.ratio.show(10.0, ""));
    let _ = write!(
        s,
        "  pulley {{ radius = {}  friction = {}",
        spec.radius.show(0.5, "m"),
        spec.friction.show(0.45, "")
    );
    if let Some(w) = spec.wrap {
        let _ = write!(s, "  wrap = {}", w.show(180.0, "deg"));
    }
    s.push_str(" }\n}\n");

    s.push_str("belt {\n");
    let segments: Vec<&Segment> = spec.segments.iter().take(4).collect();
    let count = segments.len().max(1);
    for i in 0..count {
        let _ = write!(s, "  segment s{i} {{ ");
        match segments.get(i) {
            Some(seg) => {
                let _ = write!(
                    s,
                    "mass = {}  units = {}",
                    seg.mass.show(50000.0, "kg"),
                    seg.units % 40
                );
                if let Some(l) = seg.load {
                    let _ = write!(s, "  load = {}", l.show(100000.0, "kg"));
                }
                if let Some(l) = seg.length {
                    let _ = write!(s, "  length = {}", l.show(500.0, "m"));
                }
                if let Some(l) = seg.lift {
                    let _ = write!(s, "  lift = {}", l.show(5.0, "m"));
                }
            }
            None => s.push_str("mass = 50000 kg  units = 5"),
        }
        s.push_str(" }\n");
        if i == 0 {
            let _ = writeln!(
                s,
                "  pulley tail {{ mass = {} }}",
                spec.tail_mass.show(2632.0, "kg")
            );
        }
    }
    let _ = writeln!(
        s,
        "  stiffness = {} {}",
        spec.stiffness.0.show(81250.0, "N/m"),
        spec.stiffness.1.text()
    );
    let _ = writeln!(
        s,
        "  damping = {} {}",
        spec.damping.0.show(11928.0, "N*s/m"),
        spec.damping.1.text()
    );
    if let Some(r) = spec.resistance {
        let _ = writeln!(s, "  resistance = {}", r.show(50819.0, "N"));
    }
    s.push_str("}\n");
    let last = format!("s{}", count - 1);
    match &spec.take_up {
        TakeUp::Gravity {
            force,
            mass,
            at_end,
        } => {
            let _ = writeln!(
                s,
                "take_up gravity {{ force = {}  mass = {}  at = {last}.{} }}",
                force.show(66540.0, "N"),
                mass.show(3000.0, "kg"),
                if *at_end { "end" } else { "start" }
            );
        }
        TakeUp::Fixed { pretension } => {
            let _ = writeln!(
                s,
                "take_up fixed {{ pretension = {}  at = {last}.end }}",
                pretension.show(30000.0, "N")
            );
        }
        TakeUp::None => {}
    }
    match &spec.start {
        Start::Segmented { gears } => {
            s.push_str("start segmented {\n");
            for (i, (ramp, hold)) in gears.iter().take(10).enumerate() {
                let _ = write!(s, "  gear {} {{ ramp = {}", i + 1, ramp.show(4.0, "s"));
                if let Some(h) = hold {
                    let _ = write!(s, "  hold = {}", h.show(5.0, "s"));
                }
                s.push_str(" }\n");
            }
            s.push_str("}\n");
        }
        Start::Curve { kind, target, time } => {
            let kind = ["sine", "triangular", "trapezoid", "parabolic"][usize::from(*kind) % 4];
            let _ = writeln!(
                s,
                "start {kind} {{ target = {}  time = {} }}",
                target.show(4.32, "m/s"),
                time.show(30.0, "s")
            );
        }
        Start::Library => s.push_str("start segmented from li2022_programme { }\n"),
    }
    let _ = write!(
        s,
        "simulate {{ until = end_of_start + {}",
        spec.until_after.show(5.0, "s")
    );
    if let Some(o) = spec.output_every {
        let _ = write!(s, "  output_every = {}", o.show(0.01, "s"));
    }
    s.push_str(" }\n");
    for (i, (segment, unit)) in spec.probes.iter().take(4).enumerate() {
        let _ = writeln!(
            s,
            "probe p{i} = s{}.unit[{}]",
            usize::from(*segment) % count,
            unit % 45
        );
    }
    if let Some(v) = spec.expect_speed {
        if !spec.probes.is_empty() {
            let _ = writeln!(
                s,
                "expect {{\n  final(p0.speed) == {} +- 1 %\n}}",
                v.show(4.32, "m/s")
            );
        }
    }
    s
}

struct NoFiles;

impl conv_sema::FileSystem for NoFiles {
    fn read(&self, _path: &std::path::Path) -> std::io::Result<String> {
        Err(std::io::ErrorKind::NotFound.into())
    }
}

fuzz_target!(|spec: Spec| {
    let text = render(&spec);
    let file = conv_syntax::SourceFile::new("fuzz.conv", None, text);
    let report = convc::check_source_with_fs(file, &NoFiles);
    let shown = convc::output::human(&report.diagnostics, &report.sources, false);
    std::hint::black_box(shown);
});
