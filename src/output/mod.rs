//! Output files of a run, written from saved results only.
//!
//! - `timeseries.csv`: one row per sample (see [`timeseries`] for the columns).
//! - `summary.json`: per action peaks, checkpoint values, checks, robot limits.
//! - `resolved.json`: the resolved model and experiment in SI units.
//!
//! Files are written to a temporary name and renamed, so a failure leaves no half-written file.

pub mod summary;
pub mod timeseries;

use crate::error::Error;
use std::path::{Path, PathBuf};

/// Write `contents` to `path` atomically: into a hidden temporary file beside it, then renamed
/// over it, so the file appears whole or not at all. On every failure the temporary file is
/// removed and the error names `path` (never the temporary name).
pub fn write_atomic(path: &Path, contents: &[u8]) -> Result<(), Error> {
    use std::io::Write as _;
    let tmp = temp_sibling(path);
    let written = std::fs::File::create(&tmp).and_then(|mut f| {
        f.write_all(contents)?;
        f.flush()
    });
    if let Err(e) = written.and_then(|()| std::fs::rename(&tmp, path)) {
        // Best-effort clean-up; the write error is what gets reported.
        let _ = std::fs::remove_file(&tmp);
        return Err(Error::output(path, e));
    }
    Ok(())
}

/// A hidden name beside `path` for its temporary copy (`.NAME.PID.tmp`).
fn temp_sibling(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    path.with_file_name(format!(".{name}.{}.tmp", std::process::id()))
}

/// Refuse (exit 2) when any of `outputs` is one of `inputs` (compared through symlinks, `..` and
/// hard links): a command never writes over a file it reads.
pub fn refuse_overwrite(outputs: &[PathBuf], inputs: &[&Path]) -> Result<(), Error> {
    for out in outputs {
        if let Some(input) = inputs.iter().find(|i| crate::files::same_file(out, i)) {
            return Err(Error::Input(crate::error::InputError {
                file: out.to_path_buf(),
                field: String::new(),
                location: None,
                message: format!(
                    "this output is the input file {}; refusing to write over an input (choose \
                     another output path)",
                    crate::files::display_path(input)
                ),
            }));
        }
    }
    Ok(())
}

/// Create the output directory (and parents).
pub fn ensure_dir(dir: &Path) -> Result<PathBuf, Error> {
    std::fs::create_dir_all(dir).map_err(|e| Error::output(dir, e))?;
    Ok(dir.to_path_buf())
}
