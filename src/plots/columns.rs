//! Any columns of a saved table against one another (`reductio plot`): one panel, one series per
//! y column, read through [`crate::schema::Table`] so a column that is not there is named along
//! with the ones that are.

use std::path::{Path, PathBuf};

use super::chart::{line_chart, ChartSpec, Markers, Panel, Series};
use super::PlotError;
use crate::schema::{self, ReadError, Table};

/// What to plot from a table.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ColumnPlot {
    /// The x column.
    pub x: String,
    /// The y columns, one series each (at least one).
    pub y: Vec<String>,
    /// Only the rows of this 1-based action (all rows when `None`).
    pub action: Option<u32>,
    /// Figure title (the table's path when empty).
    pub title: String,
}

impl ColumnPlot {
    /// The chart of `table`: one series per y column over the rows (of the chosen action) where
    /// both the x and the y cell hold a number; an empty cell (the progress column of the other
    /// kind of action, a combined move's progress) leaves a gap in that series only.
    ///
    /// # Errors
    /// [`ReadError::MissingColumn`] naming the columns there are, [`ReadError::BadValue`] or
    /// [`ReadError::NonFinite`] for a cell that is not a finite number, and
    /// [`ReadError::BadValue`] on the `action` column when no row belongs to `action`.
    pub fn chart(&self, table: &Table) -> Result<ChartSpec, ReadError> {
        let x_col = table.column(&self.x)?;
        let y_cols = self
            .y
            .iter()
            .map(|y| table.column(y))
            .collect::<Result<Vec<_>, _>>()?;
        let rows: Vec<usize> = match self.action {
            None => (0..table.len()).collect(),
            Some(k) => {
                let col = table.column(schema::ACTION)?;
                let rows: Vec<usize> = (0..table.len())
                    .filter(|&r| table.text(r, col).parse::<u32>().ok() == Some(k))
                    .collect();
                if rows.is_empty() && !table.is_empty() {
                    return Err(table.bad(0, col, "a row of the action asked for with --action"));
                }
                rows
            }
        };
        let cell = |row: usize, col: usize| -> Result<Option<f64>, ReadError> {
            if table.text(row, col).is_empty() {
                Ok(None)
            } else {
                table.number(row, col).map(Some)
            }
        };
        let mut series = Vec::with_capacity(y_cols.len());
        for (name, &col) in self.y.iter().zip(&y_cols) {
            let (mut xs, mut ys) = (Vec::new(), Vec::new());
            for &row in &rows {
                if let (Some(x), Some(y)) = (cell(row, x_col)?, cell(row, col)?) {
                    xs.push(x);
                    ys.push(y);
                }
            }
            series.push(Series::new(name.clone(), xs, ys));
        }
        let title = if self.title.is_empty() {
            match self.action {
                Some(k) => format!("{}, action {k}", table.path().display()),
                None => table.path().display().to_string(),
            }
        } else {
            self.title.clone()
        };
        let y_label = match self.y.as_slice() {
            [one] => axis_label(one),
            many => match common_unit(many) {
                Some(unit) => format!("Value ({unit})"),
                None => "Value".to_string(),
            },
        };
        Ok(ChartSpec {
            title,
            panels: vec![Panel::new(
                String::new(),
                axis_label(&self.x),
                y_label,
                series,
            )],
            width: 1200,
            height: 800,
            markers: Markers::Spaced(8),
            ..ChartSpec::default()
        })
    }
}

/// Reads `table_csv` and writes the chart of `plot` as `out_stem.svg` and `out_stem.png`;
/// returns the two paths.
///
/// # Errors
/// [`PlotError::Read`] for the table and its columns, the drawing errors of [`line_chart`].
pub fn plot_columns(
    table_csv: &Path,
    plot: &ColumnPlot,
    out_stem: &Path,
) -> Result<Vec<PathBuf>, PlotError> {
    let table = Table::read(table_csv)?;
    line_chart(&plot.chart(&table)?, out_stem)
}

/// The unit a column name ends in (`leg1_force_n` -> `N`), by the naming rule of
/// [`crate::schema`].
fn unit_of(column: &str) -> Option<&'static str> {
    const UNITS: [(&str, &str); 6] = [
        ("_n_per_s", "N/s"),
        ("_n", "N"),
        ("_mm", "mm"),
        ("_deg", "deg"),
        ("_s", "s"),
        ("_m", "m"),
    ];
    UNITS
        .iter()
        .find(|(suffix, _)| column.ends_with(suffix))
        .map(|&(_, unit)| unit)
}

/// `leg1_force_n` -> `leg1_force_n (N)`; a column without a unit suffix as it is.
fn axis_label(column: &str) -> String {
    match unit_of(column) {
        Some(unit) => format!("{column} ({unit})"),
        None => column.to_string(),
    }
}

/// The unit all `columns` share, if they do.
fn common_unit(columns: &[String]) -> Option<&'static str> {
    let first = unit_of(columns.first()?)?;
    columns
        .iter()
        .all(|c| unit_of(c) == Some(first))
        .then_some(first)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn units_follow_the_column_suffix() {
        assert_eq!(unit_of("leg1_force_n"), Some("N"));
        assert_eq!(unit_of("x_mm"), Some("mm"));
        assert_eq!(unit_of("time_s"), Some("s"));
        assert_eq!(unit_of("jacobian_condition"), None);
        assert_eq!(
            common_unit(&["leg1_force_n".into(), "vas_force_n".into()]),
            Some("N")
        );
        assert_eq!(common_unit(&["leg1_force_n".into(), "x_mm".into()]), None);
    }
}
