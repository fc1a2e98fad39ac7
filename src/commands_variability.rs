//! The study commands of the `reductio` binary: `montecarlo` and `merge` (Ctrl-C handling and
//! the progress bar live here; the work is in [`reductio::variability`]).

use clap::Subcommand;
use reductio::variability::montecarlo::{self, Finished, Shard};
use reductio::variability::sobol::{self, Grouping};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

/// Exit code of a run stopped by Ctrl-C (128 + SIGINT).
const EXIT_INTERRUPTED: i32 = 130;

#[derive(Subcommand)]
pub enum StudyCommand {
    /// Monte Carlo population of a study file: N virtual patients over all cores; writes
    /// samples.csv, summary.json (limit exceedance probabilities, check pass rates), bands.csv
    /// and Figures 4-7 with 5-95 % bands. With --shard i/n, only a deterministic slice of the
    /// samples (raw files, for `reductio merge`).
    ///
    /// Exit code 0: written; 2: invalid input; 3: the nominal run fails; 130: stopped by Ctrl-C
    /// (nothing written).
    Montecarlo {
        /// The study YAML file (its format and parameter catalogue: the README, "Patient
        /// variability"; examples in experiments/studies/).
        study: PathBuf,
        /// Number of virtual patients of the whole study.
        #[arg(long)]
        samples: u64,
        /// Output directory (created whole at the end; a previous study output is replaced).
        #[arg(long)]
        out: PathBuf,
        /// Run only shard i of n (0-based), samples [N i / n, N (i + 1) / n).
        #[arg(long)]
        shard: Option<Shard>,
    },
    /// Global sensitivity of a study: Sobol first-order and total indices (Saltelli sampling,
    /// Saltelli 2010 and Jansen estimators, bootstrap 95 % intervals) of the peak rod and muscle
    /// forces at each checkpoint and in each action; writes sobol.csv, sobol.json,
    /// sobol.svg/png and sensitivity.md. N (d + 2) patients for d factors.
    ///
    /// Exit code 0: written; 2: invalid input; 3: the nominal run or every row fails; 130:
    /// stopped by Ctrl-C (nothing written).
    Sobol {
        /// The study YAML file (its parameters must be independent, or correlated ones are
        /// grouped into one factor).
        study: PathBuf,
        /// N: base rows of Saltelli's A and B matrices.
        #[arg(long)]
        samples: u64,
        /// Output directory (created whole at the end; a previous output is replaced).
        #[arg(long)]
        out: PathBuf,
        /// Factors: one per declared `parameter` or one per `scalar` draw.
        #[arg(long, default_value = "parameter")]
        by: Grouping,
        /// Bootstrap resamples for the intervals.
        #[arg(long, default_value_t = sobol::DEFAULT_BOOTSTRAP)]
        bootstrap: usize,
    },
    /// Exact local sensitivities of a study's nominal experiment: the derivative of the peak rod
    /// and muscle force at every checkpoint and in every action with respect to every declared
    /// parameter (one per scalar draw), by dual numbers through inverse dynamics (an inverse
    /// experiment) or by the forward sensitivity equations through the DAE solve (a forward
    /// one), with its elasticity and a central-difference column; writes sensitivity.csv and
    /// sensitivity.md. A peak that ties (two entries within 1e-9) is flagged, with no
    /// derivative.
    ///
    /// Exit code 0: written; 2: invalid input, or a parameter without an exact derivative
    /// (named: a load point of a wrapped muscle or of a forward run, a law without exact
    /// partials; IDA for a forward run); 3: the nominal run fails.
    Sensitivity {
        /// The study YAML file (its experiment is inverse or forward; only the parameters are
        /// used, not their distributions).
        study: PathBuf,
        /// Output directory.
        #[arg(long)]
        out: PathBuf,
    },
    /// Merge the shard directories of one study into the result of the unsharded run.
    Merge {
        /// The shard directories (any order).
        #[arg(required = true)]
        dirs: Vec<PathBuf>,
        /// Output directory.
        #[arg(long)]
        out: PathBuf,
    },
}

/// A stop flag raised by SIGINT (Ctrl-C).
fn stop_flag() -> Arc<AtomicBool> {
    let flag = Arc::new(AtomicBool::new(false));
    let f = flag.clone();
    if let Err(e) = ctrlc::set_handler(move || f.store(true, Ordering::Relaxed)) {
        eprintln!("warning: Ctrl-C will not stop cleanly: {e}");
    }
    flag
}

/// A progress bar counting `unit`, with rate and ETA.
fn patient_bar(unit: &str) -> indicatif::ProgressBar {
    let bar = indicatif::ProgressBar::new(0);
    bar.set_style(
        indicatif::ProgressStyle::with_template(&format!(
            "{{elapsed_precise}} [{{bar:40}}] {{pos}}/{{len}} {unit}, {{per_sec}}, ETA {{eta}}"
        ))
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    bar
}

pub fn run(command: StudyCommand) -> i32 {
    let stop = stop_flag();
    let result = match command {
        StudyCommand::Montecarlo {
            study,
            samples,
            out,
            shard,
        } => {
            let bar = patient_bar("patients");
            let started = std::time::Instant::now();
            let r = montecarlo::run_montecarlo(&study, samples, shard, &out, &stop, &|_, total| {
                if bar.length() != Some(total) {
                    bar.set_length(total);
                }
                bar.inc(1);
            });
            bar.finish_and_clear();
            if let Ok(Finished::Written { samples, .. }) = &r {
                let s = started.elapsed().as_secs_f64();
                eprintln!(
                    "{samples} patients in {s:.2} s ({:.0} patients/s, {} threads)",
                    *samples as f64 / s,
                    rayon::current_num_threads()
                );
            }
            r
        }
        StudyCommand::Merge { dirs, out } => montecarlo::merge(&dirs, &out, &stop),
        StudyCommand::Sensitivity { study, out } => {
            let command = format!(
                "reductio sensitivity {} --out {}",
                study.display(),
                out.display()
            );
            return match reductio::sensitivity::run_study(&study, &out, &command) {
                Ok(w) => {
                    let ties = w.table.cells.iter().flatten().filter(|c| c.tie).count();
                    for f in &w.files {
                        println!("wrote {}", f.display());
                    }
                    println!(
                        "{} peaks x {} parameters; largest relative difference from the \
                         central differences: {:.1e}",
                        w.table.peaks.len(),
                        w.table.parameters.len(),
                        w.table
                            .cells
                            .iter()
                            .flatten()
                            .filter_map(|c| c.relative_difference())
                            .fold(0.0, f64::max)
                    );
                    if ties > 0 {
                        eprintln!(
                            "warning: {ties} derivatives not given: the peak ties with an entry \
                             of another derivative (TIE in sensitivity.md)"
                        );
                    }
                    reductio::error::EXIT_OK
                }
                Err(e) => {
                    eprintln!("error: {e}");
                    e.exit_code()
                }
            };
        }
        StudyCommand::Sobol {
            study,
            samples,
            out,
            by,
            bootstrap,
        } => {
            let bar = patient_bar("design rows");
            let by_word = match by {
                Grouping::Parameter => "parameter",
                Grouping::Scalar => "scalar",
            };
            let command = format!(
                "reductio sobol {} --samples {samples} --by {by_word} --bootstrap {bootstrap} --out {}",
                study.display(),
                out.display()
            );
            let r = sobol::run_sobol(
                &study,
                samples,
                bootstrap,
                by,
                &out,
                &command,
                &stop,
                &|_, total| {
                    if bar.length() != Some(total) {
                        bar.set_length(total);
                    }
                    bar.inc(1);
                },
            );
            bar.finish_and_clear();
            if let Ok(Finished::Written {
                dir,
                samples,
                failed,
            }) = &r
            {
                println!("wrote {} ({samples} patients)", dir.display());
                if *failed > 0 {
                    eprintln!(
                        "warning: {failed} design rows failed numerically and are left out \
                         (see sobol.json)"
                    );
                }
                return reductio::error::EXIT_OK;
            }
            r
        }
    };
    match result {
        Ok(Finished::Written {
            dir,
            samples,
            failed,
        }) => {
            println!("wrote {} ({samples} samples)", dir.display());
            print_summary(&dir);
            if failed > 0 {
                eprintln!(
                    "warning: {failed} of {samples} samples failed numerically (listed in \
                     summary.json and samples.csv); the statistics are over the others"
                );
            }
            reductio::error::EXIT_OK
        }
        Ok(Finished::Interrupted) => {
            eprintln!("interrupted: nothing written");
            EXIT_INTERRUPTED
        }
        Err(e) => {
            eprintln!("error: {e}");
            e.exit_code()
        }
    }
}

/// The limit probabilities of a finished study, if it has a summary.
fn print_summary(dir: &Path) {
    let Ok(text) = std::fs::read_to_string(dir.join("summary.json")) else {
        return;
    };
    let Ok(v) = serde_json::from_str::<serde_json::Value>(&text) else {
        return;
    };
    if let Some(limits) = v["limits"].as_array() {
        for l in limits {
            println!(
                "  P(crossing {}) = {} (95 % CI {} - {})",
                l["name"].as_str().unwrap_or(""),
                l["probability"],
                l["probability_95"][0],
                l["probability_95"][1]
            );
        }
    }
}
