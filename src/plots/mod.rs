//! Publication figures from saved results.
//!
//! Plots only ever read saved output (`timeseries.csv`); they never rerun a simulation.
//!
//! * [`write_paper_figures`] reproduces Figures 4-7 of Li et al. (2015): rod (leg) forces and
//!   muscle forces against the progress of each translation / rotation action.
//! * [`line_chart`] is the generic multi-panel overlay line chart the paper figures are built
//!   on; it also serves work-precision diagrams and cost-growth plots (log-log axes).
//! * [`bar_chart`] draws horizontal grouped bars with interval whiskers (Sobol indices).
//! * [`write_setup_figure`] draws the set-up (robot, fixing support, fragments, muscle paths) in
//!   three orthographic views at chosen poses.
//!
//! Every chart is written twice, as `stem.svg` and `stem.png`, with the same layout. Text uses
//! the embedded DejaVu Sans font (see `assets/fonts/LICENSE-DejaVu.txt`), so no system font
//! configuration is needed. Series get distinct colours, dash patterns and marker shapes, so
//! figures stay readable in greyscale print.

mod bars;
mod chart;
mod fonts;
mod paper;
mod setup;
mod timeseries;

use std::path::PathBuf;

pub use bars::{bar_chart, BarChartSpec, BarGroup, BarPanel};
pub use chart::{line_chart, ChartSpec, Markers, Panel, Scale, Series};
pub use paper::{write_paper_figures, FigureOptions};
pub use setup::{write_setup_figure, SetupMuscle, SetupScene};

/// Everything that can go wrong while reading results or writing figures.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// The input file does not exist.
    #[error("input file not found: {}", path.display())]
    MissingFile {
        /// The path that was looked for.
        path: PathBuf,
    },
    /// An I/O error other than a missing input (unreadable input, unwritable output).
    #[error("I/O error on {}: {source}", path.display())]
    Io {
        /// The file or directory involved.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
    /// The CSV structure is broken (e.g. a row with the wrong number of fields).
    #[error("{}: CSV error{}: {source}", path.display(), line.map(|l| format!(" at line {l}")).unwrap_or_default())]
    Csv {
        /// The CSV file.
        path: PathBuf,
        /// 1-based line in the file (the header is line 1), when known.
        line: Option<u64>,
        /// The underlying error.
        source: csv::Error,
    },
    /// A column the figures need is absent from the header.
    #[error("{}: missing required column `{column}`", path.display())]
    MissingColumn {
        /// The CSV file.
        path: PathBuf,
        /// Name of the missing column.
        column: String,
    },
    /// A cell could not be parsed as the kind of value its column holds.
    #[error("{}: line {line}, column `{column}`: expected {expected}, found {value:?}", path.display())]
    BadValue {
        /// The CSV file.
        path: PathBuf,
        /// 1-based line in the file (the header is line 1).
        line: u64,
        /// Column name.
        column: String,
        /// The offending cell text.
        value: String,
        /// What the cell should have held.
        expected: &'static str,
    },
    /// A numeric cell is NaN or infinite.
    #[error("{}: line {line}, column `{column}`: non-finite value {value:?}", path.display())]
    NonFinite {
        /// The CSV file.
        path: PathBuf,
        /// 1-based line in the file (the header is line 1).
        line: u64,
        /// Column name.
        column: String,
        /// The offending cell text.
        value: String,
    },
    /// A chart specification cannot be drawn (no panels, mismatched lengths, non-finite data,
    /// non-positive data on a log axis, zero image size).
    #[error("invalid chart: {0}")]
    InvalidChart(String),
    /// The embedded font could not be registered with the plotting library.
    #[error("the embedded DejaVu Sans font could not be registered")]
    Font,
    /// The plotting back-end failed while drawing or encoding a figure.
    #[error("drawing {} failed: {message}", path.display())]
    Draw {
        /// The figure being written.
        path: PathBuf,
        /// The back-end's error message.
        message: String,
    },
}
