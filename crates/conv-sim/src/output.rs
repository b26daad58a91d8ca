//! `trace.csv` and `summary.json`, each written to a temporary file in the
//! target directory and renamed into place, so that a reader never sees a
//! half-written file and an interrupted run leaves the previous files intact.

use std::fs;
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};

use conv_sema::scenario::Scenario;

use crate::SimResult;

pub fn write_outputs(
    result: &SimResult,
    _scenario: &Scenario,
    dir: &Path,
) -> io::Result<Vec<PathBuf>> {
    fs::create_dir_all(dir)?;
    let trace = dir.join("trace.csv");
    write_atomically(&trace, |w| write_csv(result, w))?;
    let summary = dir.join("summary.json");
    write_atomically(&summary, |w| {
        serde_json::to_writer_pretty(&mut *w, &result.summary).map_err(io::Error::other)?;
        writeln!(w)
    })?;
    Ok(vec![trace, summary])
}

fn write_atomically(
    path: &Path,
    write: impl FnOnce(&mut dyn Write) -> io::Result<()>,
) -> io::Result<()> {
    let name = path
        .file_name()
        .and_then(|n| n.to_str())
        .unwrap_or("output");
    let temp = path.with_file_name(format!(".{name}.{}.tmp", std::process::id()));
    let result = (|| {
        let file = fs::File::create(&temp)?;
        let mut w = BufWriter::new(file);
        write(&mut w)?;
        // Flush and close before the rename, so a write error is reported.
        drop(w.into_inner().map_err(|e| e.into_error())?);
        // No fsync: the rename is what makes the file appear whole to a
        // reader; surviving a power cut is not this tool's promise, and the
        // sync cost up to 10 ms per file.
        fs::rename(&temp, path)
    })();
    if result.is_err() {
        // Do not leave the temporary file behind; the original error is the
        // one worth reporting.
        let _ = fs::remove_file(&temp);
    }
    result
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
