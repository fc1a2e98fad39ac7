//! reductio: robot-musculoskeletal dynamics of robot-assisted fracture reduction.
//!
//! A 6-DOF Stewart platform holds the distal fragment of a broken femur and moves it along a
//! planned path while the muscles that cross the fracture resist (Li et al. 2015, Bio-Medical
//! Materials and Engineering, doi 10.3233/BME-151324). Layers, dependencies pointing down:
//!
//! - [`error`]: typed errors and exit codes ([`Error`]).
//! - [`muscle`]: muscle laws (length and speed in, tension out; no geometry).
//! - [`mechanics`]: poses, Stewart kinematics and Jacobian, muscle paths, Kane terms, inverse
//!   dynamics.
//! - [`dae`]: the generic DAE `M y' = f(t, y)` and its solver back-ends (diffsol, SUNDIALS IDA).
//! - [`path`]: planned reduction paths and velocity profiles.
//! - [`schema`]: the columns of `timeseries.csv`, for its writer and its readers.
//! - [`input`]: data files besides the YAML (the leg-force table of the `leg-forces` drive).
//! - [`config`]: YAML input files (robot, model, experiment), units converted to SI on load.
//! - [`system`]: the assembled forward-dynamics DAE (Kane + legs + muscles, drive modes).
//! - [`forward`]: an experiment's forward problem, set up once, and its solution at the samples.
//! - [`runner`]: runs inverse or forward dynamics along an experiment's path, evaluates checks.
//! - [`safety`]: robot limits as margins, their first crossings during a run.
//! - [`accuracy`]: a forward run's accuracy diagnostics and its automatic error estimate.
//! - [`study`]: the entry point, `Experiment::load(path)?.run()?` and [`RunResults::write`].
//! - [`output`]: CSV and JSON outputs, written from saved results.
//! - [`osim`]: OpenSim model import (`reductio import-osim`).
//! - [`plots`]: publication figures (Figures 4-7, line charts) from saved CSV files.
//! - [`calibration`]: fits declared muscle-parameter factors to declared targets.
//! - [`report`]: the reproduction report (`paper/README.md`).
//! - [`bench`]: work-precision and cost-growth benchmarks (`reductio bench`).
//! - [`variability`]: patient variability: study files, Monte Carlo populations, shards, merge.
//! - [`planning`]: reduction-path planning (`reductio plan`): fracture cases, planners, replay checks.
//! - [`cli`]: the command line's `run` (progress display, terminal text); nothing calls it but
//!   the binary.
//!
//! ```no_run
//! use reductio::prelude::*;
//!
//! let results = Experiment::load("experiments/paper-table1.yaml")?.run()?;
//! for check in results.checks() {
//!     println!("{}: {}", check.name, if check.passed { "pass" } else { "FAIL" });
//! }
//! results.write("out/paper-table1")?;
//! # Ok::<(), reductio::Error>(())
//! ```

pub mod accuracy;
pub mod bench;
pub mod calibration;
pub mod cli;
pub mod config;
pub mod dae;
pub mod error;
pub mod feasibility;
pub mod files;
pub mod forward;
pub mod input;
pub mod mechanics;
pub mod muscle;
pub mod osim;
pub mod output;
pub mod path;
pub mod planning;
pub mod plots;
pub mod progress;
pub mod quadrature;
pub mod report;
pub mod runner;
pub mod safety;
pub mod scalar;
pub mod schema;
pub mod sensitivity;
pub mod show;
pub mod study;
pub mod system;
pub mod variability;

pub use config::experiment::Experiment;
pub use error::Error;
pub use study::RunResults;

/// The names a study needs: `use reductio::prelude::*;`.
pub mod prelude {
    pub use crate::config::experiment::{Analysis, Experiment};
    pub use crate::error::{Error, NumericalError};
    pub use crate::forward::{ForwardProblem, ForwardSolution};
    pub use crate::runner::{CheckOutcome, SampleRecord, SampleSeries};
    pub use crate::study::RunResults;
}
