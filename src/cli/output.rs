//! Result files: JSON and CSV, written atomically.

use std::path::Path;

use serde::Serialize;
use squeal::atomic_file::write_atomic;

use super::Failure;

/// Writes `value` as pretty JSON to `path`.
pub fn write_json<T: Serialize>(path: &Path, value: &T) -> Result<(), Failure> {
    write_atomic(path, |w| {
        serde_json::to_writer_pretty(&mut *w, value).map_err(std::io::Error::other)?;
        w.write_all(b"\n")
    })
    .map_err(|e| Failure::io(anyhow::anyhow!("cannot write {}: {e}", path.display())))
}

/// Writes a CSV table: a header and rows of numbers (NaN written as empty).
pub fn write_csv(path: &Path, header: &[String], rows: &[Vec<f64>]) -> Result<(), Failure> {
    write_atomic(path, |w| {
        writeln!(w, "{}", header.join(","))?;
        for r in rows {
            let cells: Vec<String> = r
                .iter()
                .map(|x| {
                    if x.is_finite() {
                        format!("{x:e}")
                    } else {
                        String::new()
                    }
                })
                .collect();
            writeln!(w, "{}", cells.join(","))?;
        }
        Ok(())
    })
    .map_err(|e| Failure::io(anyhow::anyhow!("cannot write {}: {e}", path.display())))
}

/// Writes a command's JSON result to `--json FILE`, or else to `DIR/<name>`
/// with `--out DIR`; returns the path written, if any.
pub fn write_result<T: Serialize>(
    json: Option<&Path>,
    out: Option<&Path>,
    name: &str,
    value: &T,
) -> Result<Option<std::path::PathBuf>, Failure> {
    let path = json.map(Path::to_path_buf).or_else(|| out.map(|d| d.join(name)));
    if let Some(p) = &path {
        write_json(p, value)?;
    }
    Ok(path)
}
