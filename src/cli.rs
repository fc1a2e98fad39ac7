//! Command implementations shared by the binary and the tests.

use crate::config::experiment::{Analysis, Experiment};
use crate::error::Error;
use crate::progress::progress_bar;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// What `reductio run` did.
#[derive(Debug)]
pub struct RunReport {
    /// Human-readable report (peaks, checkpoints, checks, files).
    pub text: String,
    /// Whether the run reached the end of the path and every declared check passed.
    pub all_checks_passed: bool,
    /// The process exit code: 0, 1 (a check failed), 3 (a numerical failure: the outputs up
    /// to it are written) or 5 (stopped on a declared `stop_on` limit).
    pub exit_code: i32,
    /// The failure, in words, if the run failed (exit code 3).
    pub failure: Option<String>,
    /// Files written.
    pub files: Vec<PathBuf>,
}

/// Load, run and write the outputs of an experiment (`reductio run`), with a progress bar on
/// stderr (samples done of the total, percent and estimated time left; for a forward run the
/// samples the solver has passed, then a note while its error estimate solves again). A run that fails part-way still writes its
/// outputs up to the failure ([`Experiment::run_until_stop`]); the report carries exit code 3.
pub fn run_experiment(path: &Path, out: Option<&Path>) -> Result<RunReport, Error> {
    let exp = Experiment::load(path)?;
    let out_dir = out
        .map(Path::to_path_buf)
        .unwrap_or_else(|| PathBuf::from("out").join(&exp.name));
    let results = match exp.analysis {
        Analysis::Inverse => {
            let bar = progress_bar(0, "inverse dynamics");
            let r = exp.run_until_stop(|done, total| {
                bar.set_length(total as u64);
                bar.set_position(done as u64);
            });
            bar.finish_and_clear();
            r?
        }
        Analysis::Forward => {
            let bar = progress_bar(0, "forward dynamics (DAE solve), samples");
            let r = exp.run_until_stop(|done, total| {
                if bar.length() == Some(0) {
                    // Redrawn while the solver works on one long step, once the total is known.
                    bar.set_length(total as u64);
                    bar.enable_steady_tick(std::time::Duration::from_millis(200));
                }
                bar.set_position(done as u64);
                if done == total {
                    bar.set_message("forward dynamics solved; checks and error estimate");
                }
            });
            bar.finish_and_clear();
            r?
        }
    };
    let files = results.write(&out_dir)?;
    let mut text = results.text();
    for f in &files {
        let _ = writeln!(text, "  wrote {}", f.display());
    }
    let stop = results.stop();
    Ok(RunReport {
        text,
        all_checks_passed: results.all_checks_passed(),
        exit_code: results.exit_code(),
        failure: stop.failed.then(|| stop.message.clone()),
        files,
    })
}
