//! Publication figures from saved results.
//!
//! Plots only ever read saved output (`timeseries.csv`); they never rerun a simulation.
//!
//! * [`write_paper_figures`] reproduces Figures 4-7 of Li et al. (2015): rod (leg) forces and
//!   muscle forces against the progress of each translation / rotation action.
//! * [`plot_columns`] draws any columns of a saved table against one another (`reductio plot`).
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
mod columns;
mod fonts;
mod paper;
mod setup;
mod timeseries;

use std::path::PathBuf;

pub use bars::{bar_chart, BarChartSpec, BarGroup, BarPanel};
pub use chart::{chart_files, line_chart, ChartSpec, Markers, Panel, Scale, Series};
pub use columns::{plot_columns, ColumnPlot};
pub use paper::{skipped_figures, write_paper_figures, FigureOptions};
pub use setup::{write_setup_figure, SetupMuscle, SetupScene};

/// Everything that can go wrong while reading results or writing figures.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// A saved table could not be read (missing file or column, bad cell).
    #[error(transparent)]
    Read(#[from] crate::schema::ReadError),
    /// An I/O error writing a figure (or creating its folder).
    #[error("I/O error on {}: {source}", path.display())]
    Io {
        /// The file or directory involved.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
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
