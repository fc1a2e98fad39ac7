//! Typed errors and the command-line exit codes they map to.
//!
//! Every error a user can cause names what they must fix: the file, the field (as a path such as
//! `muscles[2].max_isometric_force_n`), and the line and column in the YAML file where known.
//!
//! One error type, [`Error`], and one mapping to exit codes ([`Error::exit_code`]):
//!
//! | code | meaning | variants |
//! |---|---|---|
//! | 0 ([`EXIT_OK`]) | success | - |
//! | 1 ([`EXIT_CHECK_FAILED`]) | the run finished, a declared check (or calibration target) failed | (not an error) |
//! | 2 ([`EXIT_INVALID_INPUT`]) | invalid input or usage | [`Error::Input`], [`Error::Usage`] |
//! | 3 ([`EXIT_NUMERICAL`]) | numerical failure | [`Error::Numerical`] |
//! | 4 ([`EXIT_IO`]) | reading or writing a file failed | [`Error::Output`], [`Error::Plot`] |
//! | 5 ([`EXIT_STOPPED_ON_LIMIT`]) | the run stopped at a limit listed in the experiment's `stop_on` | (not an error) |
//!
//! A run that fails part-way (exit 3) or stops on a `stop_on` limit (exit 5) still writes its
//! outputs up to that time, and `summary.json`'s `stop` says why
//! ([`crate::study::Experiment::run_until_stop`]). Exit 5 is kept apart from 1 and 3 on purpose:
//! the run neither finished (so no check was evaluated, unlike 1) nor failed (the limit was
//! met exactly where the user asked the run to end, unlike 3), and a script that drives a
//! planner needs to tell "stopped where I asked" from both.

use std::path::PathBuf;
use thiserror::Error;

/// Exit code: success.
pub const EXIT_OK: i32 = 0;
/// Exit code: the run finished, but a declared check failed.
pub const EXIT_CHECK_FAILED: i32 = 1;
/// Exit code: invalid input or usage.
pub const EXIT_INVALID_INPUT: i32 = 2;
/// Exit code: numerical failure (singular Jacobian, leg out of stroke, solver failure).
pub const EXIT_NUMERICAL: i32 = 3;
/// Exit code: an output could not be written (or a saved result read back).
pub const EXIT_IO: i32 = 4;
/// Exit code: the run stopped, as the experiment asked, at the first crossing of a safety limit
/// listed in its `stop_on` (see [`crate::safety`]); the outputs up to the crossing are written.
/// Not an error: [`crate::study::RunResults::exit_code`] returns it.
pub const EXIT_STOPPED_ON_LIMIT: i32 = 5;

/// A place in an input file.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SourceLocation {
    /// 1-based line.
    pub line: u64,
    /// 1-based column.
    pub column: u64,
}

/// Invalid input: a file that cannot be read, parsed or that holds an invalid value.
#[derive(Debug, Error)]
#[error("{file}{loc}: {field}{sep}{message}", file = .file.display(),
        loc = .location.as_ref().map(|l| format!(":{}:{}", l.line, l.column)).unwrap_or_default(),
        sep = if .field.is_empty() { "" } else { ": " })]
pub struct InputError {
    /// The file the error is in.
    pub file: PathBuf,
    /// The field, as a path (`robot.moving_body.mass_kg`); empty when the whole file is at fault.
    pub field: String,
    /// Where in the file, when known.
    pub location: Option<SourceLocation>,
    /// What is wrong and what was expected.
    pub message: String,
}

/// A numerical failure along a run.
#[derive(Debug, Clone, Error)]
#[non_exhaustive]
pub enum NumericalError {
    /// The leg Jacobian (Eq. 9) is singular or too ill-conditioned to invert.
    #[error("singular robot pose at t = {time:.4} s: Jacobian condition number {condition:.3e} exceeds the limit {limit:.3e} (legs nearly coplanar or collinear)")]
    SingularJacobian {
        /// Time (s).
        time: f64,
        /// 2-norm condition number of J.
        condition: f64,
        /// The robot's limit.
        limit: f64,
    },
    /// A leg left its stroke.
    #[error("leg {leg} out of stroke at t = {time:.4} s: length {length_mm:.3} mm outside [{min_mm:.3}, {max_mm:.3}] mm")]
    LegOutOfStroke {
        /// Time (s).
        time: f64,
        /// 1-based leg number.
        leg: usize,
        /// Leg length (mm).
        length_mm: f64,
        /// Stroke minimum (mm).
        min_mm: f64,
        /// Stroke maximum (mm).
        max_mm: f64,
    },
    /// A serial arm's joint left its range.
    #[error("joint {joint} out of range at t = {time:.4} s: angle {angle_deg:.3} deg outside [{min_deg:.3}, {max_deg:.3}] deg")]
    JointOutOfRange {
        /// Time (s).
        time: f64,
        /// 1-based joint number.
        joint: usize,
        /// Joint angle (deg).
        angle_deg: f64,
        /// Range minimum (deg).
        min_deg: f64,
        /// Range maximum (deg).
        max_deg: f64,
    },
    /// A serial arm's Jacobian is too ill-conditioned (a wrist, elbow or shoulder singularity).
    #[error("singular arm configuration at t = {time:.4} s: Jacobian condition number {condition:.3e} exceeds the limit {limit:.3e} (wrist, elbow or shoulder singularity)")]
    SingularArm {
        /// Time (s).
        time: f64,
        /// 2-norm condition number of the arm's J.
        condition: f64,
        /// The robot's limit.
        limit: f64,
    },
    /// The robot cannot take the planned pose (a serial arm out of reach).
    #[error("pose unreachable at t = {time:.4} s: {reason}")]
    Unreachable {
        /// Time (s).
        time: f64,
        /// Why.
        reason: String,
    },
    /// A muscle's two attachment points coincide: its line of action is undefined.
    #[error("muscle '{muscle}' has zero length at t = {time:.4} s: its proximal and distal points coincide")]
    DegenerateMuscle {
        /// Time (s).
        time: f64,
        /// Muscle name.
        muscle: String,
    },
    /// A muscle law failed (input outside its domain, no fibre equilibrium).
    #[error("muscle '{muscle}' at t = {time:.4} s: {source}")]
    MuscleLaw {
        /// Time (s).
        time: f64,
        /// Muscle name.
        muscle: String,
        /// The law's error.
        source: crate::muscle::LawError,
    },
    /// A non-finite value appeared.
    #[error("non-finite {what} at t = {time:.4} s")]
    NonFinite {
        /// Time (s).
        time: f64,
        /// Which quantity.
        what: String,
    },
    /// The DAE solver failed (the error carries the time and the cause).
    #[error("solver failure: {0}")]
    Solver(#[from] crate::dae::SolverError),
    /// The calibration's optimiser failed.
    #[error("optimizer failure: {0}")]
    Optimizer(String),
    /// Anything else, with its time.
    #[error("{reason} at t = {time:.4} s")]
    Other {
        /// Time (s).
        time: f64,
        /// What happened.
        reason: String,
    },
}

/// Any error of the program.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum Error {
    /// Invalid input.
    #[error(transparent)]
    Input(#[from] InputError),
    /// A valid file used in a way the command or analysis does not support (a benchmark of an
    /// inverse experiment, zero repeats, a law with differential states under inverse analysis).
    #[error("{0}")]
    Usage(String),
    /// Numerical failure.
    #[error(transparent)]
    Numerical(#[from] NumericalError),
    /// Writing outputs failed.
    #[error("cannot write {path}: {source}", path = .path.display())]
    Output {
        /// The file or directory.
        path: PathBuf,
        /// Why (the I/O or serialisation error).
        source: Box<dyn std::error::Error + Send + Sync>,
    },
    /// A figure could not be drawn from saved results.
    #[error(transparent)]
    Plot(#[from] crate::plots::PlotError),
}

impl Error {
    /// The process exit code for this error.
    pub fn exit_code(&self) -> i32 {
        match self {
            Error::Input(_) | Error::Usage(_) => EXIT_INVALID_INPUT,
            Error::Numerical(_) => EXIT_NUMERICAL,
            Error::Output { .. } | Error::Plot(_) => EXIT_IO,
        }
    }

    /// Wrap an I/O or serialisation error on `path`.
    pub fn output(
        path: impl Into<PathBuf>,
        err: impl Into<Box<dyn std::error::Error + Send + Sync>>,
    ) -> Self {
        Error::Output {
            path: path.into(),
            source: err.into(),
        }
    }
}
