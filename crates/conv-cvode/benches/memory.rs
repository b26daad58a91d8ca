//! Issue 3, section 6, fourth target: peak memory at 20,000 units under
//! 300 MB. This is a measurement, not a timing: a counting global allocator
//! records the peak of live heap bytes while one long conveyor (20,000 units,
//! `common::long_conveyor`) is checked, simulated and written. The whole
//! process, CVODE's C allocations included, is measured by running this
//! benchmark's executable under `/usr/bin/time -v` (maximum resident set).
//! The check is `convc check`'s, design checks included. The scenario text
//! is written next to the run.
//! Run with `cargo bench -p conv-cvode --bench memory`; set
//! `CONV_BENCH_UNITS` to a number of units per strand for another size.
//!
//! It lives in conv-cvode, not next to the other simulator benchmarks,
//! because a global allocator needs `unsafe` and conv-cvode is the one crate
//! that may contain it. The scenario generator is conv-sim's.

#[path = "../../conv-sim/benches/common/mod.rs"]
mod common;

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

/// Forwards to the system allocator and keeps the current and the peak
/// number of live bytes. Relaxed atomics suffice: the simulator is single
/// threaded and only the final peak is read.
struct Counting;

static LIVE: AtomicUsize = AtomicUsize::new(0);
static PEAK: AtomicUsize = AtomicUsize::new(0);
static LARGEST: AtomicUsize = AtomicUsize::new(0);

fn grew(bytes: usize) {
    LARGEST.fetch_max(bytes, Ordering::Relaxed);
    let now = LIVE.fetch_add(bytes, Ordering::Relaxed) + bytes;
    PEAK.fetch_max(now, Ordering::Relaxed);
}

// SAFETY: every method forwards its arguments unchanged to `System`, which
// fulfils the `GlobalAlloc` contract; the counters never touch the memory.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        // SAFETY: forwarded unchanged to the system allocator.
        let p = unsafe { System.alloc(layout) };
        if !p.is_null() {
            grew(layout.size());
        }
        p
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: forwarded unchanged to the system allocator.
        unsafe { System.dealloc(ptr, layout) };
        LIVE.fetch_sub(layout.size(), Ordering::Relaxed);
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        // SAFETY: forwarded unchanged to the system allocator.
        let p = unsafe { System.realloc(ptr, layout, new_size) };
        if !p.is_null() {
            LIVE.fetch_sub(layout.size(), Ordering::Relaxed);
            grew(new_size);
        }
        p
    }
}

#[global_allocator]
static ALLOCATOR: Counting = Counting;

fn main() {
    let per_strand: usize = std::env::var("CONV_BENCH_UNITS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(10_000);
    let dir = std::env::temp_dir().join(format!("convc-bench-long-{}", 2 * per_strand));
    std::fs::create_dir_all(&dir).expect("a scenario directory");
    let file = dir.join("long.conv");
    std::fs::write(&file, common::long_conveyor(per_strand)).expect("the scenario is written");

    let before = LIVE.load(Ordering::Relaxed);
    PEAK.store(before, Ordering::Relaxed);
    let report = convc::check_path(&file).expect("readable");
    assert_eq!(report.errors(), 0, "{:?}", report.diagnostics);
    let scenario = report.scenario.as_ref().expect("checked");
    let check_peak = PEAK.load(Ordering::Relaxed) - before;
    let check_largest = LARGEST.swap(0, Ordering::Relaxed);
    // The simulation's own peak is measured from what the check left live.
    let live = LIVE.load(Ordering::Relaxed);
    PEAK.store(live, Ordering::Relaxed);
    let result = conv_sim::simulate(scenario, &mut |_| {}).expect("the run succeeds");
    conv_sim::write_outputs(&result, scenario, &dir.join("run")).expect("written");
    let sim_peak = PEAK.load(Ordering::Relaxed) - before;
    let sim_largest = LARGEST.load(Ordering::Relaxed);
    println!(
        "check: peak live heap {:.1} MB (largest block {:.1} MB); simulate + write: peak live heap {:.1} MB (largest block {:.1} MB)",
        check_peak as f64 / 1e6,
        check_largest as f64 / 1e6,
        sim_peak as f64 / 1e6,
        sim_largest as f64 / 1e6
    );
    let peak = check_peak.max(sim_peak);
    println!(
        "{} units: {} states, {} steps, {} samples; peak live heap {:.1} MB; scenario {}",
        2 * per_strand,
        result.stats.states,
        result.stats.steps,
        result.trace.time.len(),
        peak as f64 / 1e6,
        file.display()
    );
}
