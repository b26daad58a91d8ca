//! `convc check` speed on a large scenario (issue target: a 2,000-line file in
//! under 20 ms). Results go to docs/performance.md.

use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;

/// A long conveyor scenario of about `lines` lines: many segments and
/// constants, as a flight of conveyors or a long overland would have.
pub fn big_scenario(lines: usize) -> String {
    let mut s = String::from(
        "scenario \"big\" { title = \"generated\" }\n\
drive head {\n  motor induction { synchronous_speed = 1500 rpm  rated_speed = 1485 rpm  breakdown_torque = 4456.67 N*m  critical_slip = 0.0416 }\n\
  clutch torque_controlled { capacity = 4000 N*m }\n\
  gearbox amt { input_inertia = 0.135 kg*m^2  output_inertia = 10 kg*m^2  input_damping = 0.03 N*m*s/rad  output_damping = 0.03 N*m*s/rad\n    gears = [14.28, 10.62, 7.87, 5.87, 4.375, 3.26, 2.43, 1.8] }\n\
  reducer { ratio = 10  inertia = 31.5 kg*m^2 }\n  pulley { radius = 0.5 m  friction = 0.6 }\n}\n",
    );
    // Each segment costs one `let` line and eight belt lines; about 30 lines
    // follow the segments.
    let fixed = s.lines().count() + 30;
    let segments = lines.saturating_sub(fixed).div_ceil(9);
    for i in 0..segments {
        s.push_str(&format!("let seg_mass_{i} = 2 t + {i} kg\n"));
    }
    s.push_str("belt {\n");
    for i in 0..segments {
        s.push_str(&format!(
            "  // section {i}\n  segment s{i} {{\n    mass = seg_mass_{i}\n    load = 3 t\n    units = 2\n    length = 50 m\n    lift = 0.5 m\n  }}\n"
        ));
    }
    s.push_str("  pulley tail { mass = 2632 kg }\n  segment ret { mass = 57876 kg  units = 10 }\n");
    s.push_str("  stiffness = 2e7 N/m per loop\n  damping = 11928 N*s/m per loop\n  resistance = 50819 N\n}\n");
    s.push_str("take_up gravity { force = 66540 N  mass = 3000 kg  at = ret.end }\n");
    s.push_str("start segmented {\n");
    for g in 1..=8 {
        s.push_str(&format!("  gear {g} {{ ramp = 10 s  hold = 3 s }}\n"));
    }
    s.push_str("}\nsimulate { until = end_of_start + 5 s }\nprobe front = s0.unit[1]\n");
    s
}

fn bench_check(c: &mut Criterion) {
    let text = big_scenario(2000);
    assert!(
        text.lines().count() >= 1990,
        "{} lines",
        text.lines().count()
    );
    c.bench_function("check 2000-line scenario", |b| {
        b.iter(|| {
            let report = convc::check_source(conv_syntax::SourceFile::new(
                "big.conv",
                None,
                black_box(text.clone()),
            ));
            black_box(report.diagnostics.len())
        })
    });
}

criterion_group!(benches, bench_check);
criterion_main!(benches);
