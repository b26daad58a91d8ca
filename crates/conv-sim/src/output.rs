//! `trace.csv` and `summary.json`. A run directory is written as one unit
//! (see [`crate::run_dir`]): the files go into a temporary directory that
//! replaces the target only when everything is written.

use std::fs;
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};

use conv_sema::scenario::Scenario;

use crate::run_dir::{Fnv1a, StagedRun, DATA_FILES};
use crate::SimResult;

/// Writes a whole run directory at `dir` (trace, summary, manifest),
/// replacing an earlier run there as a unit. `convc simulate` uses
/// [`StagedRun`] directly, to claim the directory before simulating and to
/// add reports before the swap.
pub fn write_outputs(
    result: &SimResult,
    scenario: &Scenario,
    dir: &Path,
) -> io::Result<Vec<PathBuf>> {
    let staged = StagedRun::begin(dir).map_err(io::Error::other)?;
    write_data(result, staged.path())?;
    let target = staged.commit(&scenario.name, &scenario_hash(scenario))?;
    Ok(DATA_FILES.iter().map(|n| target.join(n)).collect())
}

/// Writes `trace.csv` and `summary.json` into a (temporary) directory.
pub fn write_data(result: &SimResult, dir: &Path) -> io::Result<()> {
    write_file(&dir.join("trace.csv"), |w| write_csv(result, w))?;
    write_file(&dir.join("summary.json"), |w| {
        serde_json::to_writer_pretty(&mut *w, &result.summary).map_err(io::Error::other)?;
        writeln!(w)
    })
}

/// The manifest's scenario hash: FNV-1a over the checked scenario as it is
/// simulated (every value in SI units; its `Debug` form lists every field in
/// declaration order, so equal scenarios hash equal within one convc
/// version, which the manifest records beside it).
pub fn scenario_hash(scenario: &Scenario) -> String {
    let mut hash = Fnv1a::default();
    hash.update(format!("{scenario:?}").as_bytes());
    hash.hex()
}

fn write_file(path: &Path, write: impl FnOnce(&mut dyn Write) -> io::Result<()>) -> io::Result<()> {
    let file = fs::File::create(path)?;
    let mut w = BufWriter::new(file);
    write(&mut w)?;
    // Flush and close here, so that a write error is reported. No fsync:
    // the directory rename is what makes the run appear whole to a reader;
    // surviving a power cut is not this tool's promise.
    drop(w.into_inner().map_err(|e| e.into_error())?);
    Ok(())
}

fn write_csv(result: &SimResult, w: &mut dyn Write) -> io::Result<()> {
    let trace = &result.trace;
    let columns = trace.columns();
    write!(w, "time[s],phase,gear")?;
    for c in &columns {
        write!(w, ",{}[{}]", c.name, c.unit)?;
    }
    writeln!(w)?;
    // Shortest round-trip formatting (ryu): exact values, and four times
    // faster than `{:.9e}`, which dominated the whole process's time.
    let mut number = ryu::Buffer::new();
    for (i, t) in trace.time.iter().enumerate() {
        write!(w, "{t:.6},{},{}", trace.phase[i].name(), trace.gear[i])?;
        for c in &columns {
            let v = c.values[i];
            if v.is_finite() {
                w.write_all(b",")?;
                w.write_all(number.format_finite(v).as_bytes())?;
            } else if v.is_nan() {
                write!(w, ",nan")?;
            } else if v > 0.0 {
                write!(w, ",inf")?;
            } else {
                write!(w, ",-inf")?;
            }
        }
        writeln!(w)?;
    }
    Ok(())
}
