//! Issue 3, section 6, first target: the paper example's whole process -
//! read and check the file, simulate, write trace.csv and summary.json - in at
//! most 50 ms. The stages are also measured one by one so that a miss can be
//! attributed. Results are in docs/performance.md.

mod common;

use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;

fn checked_paper() -> conv_sema::scenario::Scenario {
    let report =
        convc::check_path(&common::paper_example()).expect("the paper example is readable");
    assert_eq!(report.errors(), 0, "the paper example must check cleanly");
    report.scenario.expect("a checked scenario")
}

fn bench_pipeline(c: &mut Criterion) {
    let path = common::paper_example();
    let out = tempfile::tempdir().expect("a temporary directory");
    let mut group = c.benchmark_group("paper example");
    group.sample_size(20);
    group.bench_function("whole process (check + simulate + write)", |b| {
        b.iter(|| {
            let report = convc::check_path(black_box(&path)).expect("readable");
            let scenario = report.scenario.as_ref().expect("checked");
            let result = conv_sim::simulate(scenario, &mut |_| {}).expect("the run succeeds");
            conv_sim::write_outputs(&result, scenario, out.path()).expect("written");
            black_box(result.stats.steps)
        })
    });
    group.bench_function("check only", |b| {
        b.iter(|| {
            black_box(
                convc::check_path(black_box(&path))
                    .expect("readable")
                    .diagnostics
                    .len(),
            )
        })
    });
    let scenario = checked_paper();
    group.bench_function("simulate only", |b| {
        b.iter(|| {
            black_box(
                conv_sim::simulate(black_box(&scenario), &mut |_| {})
                    .expect("ok")
                    .stats
                    .steps,
            )
        })
    });
    let result = conv_sim::simulate(&scenario, &mut |_| {}).expect("ok");
    group.bench_function("write outputs only", |b| {
        b.iter(|| {
            conv_sim::write_outputs(black_box(&result), &scenario, out.path()).expect("written")
        })
    });
    group.finish();
}

criterion_group!(benches, bench_pipeline);
criterion_main!(benches);
