//! Reading the columns of a saved `timeseries.csv` that the paper figures need (the columns are
//! those of [`crate::schema`]; the number of legs comes from the header).

use std::collections::BTreeMap;
use std::path::Path;

use crate::schema::{self, ActionKind, Table};

use super::PlotError;

/// The samples of one action.
#[derive(Debug, Clone)]
pub(crate) struct Action {
    /// 1-based action index.
    pub index: u32,
    pub kind: ActionKind,
    /// Progress of the action (mm or deg), one entry per sample.
    pub progress: Vec<f64>,
    /// Leg force (N) per leg, or joint torque (N m) per joint, per sample.
    pub leg_forces: Vec<Vec<f64>>,
    /// Muscle force (N) per muscle (in [`Timeseries::muscles`] order), per sample.
    pub muscle_forces: Vec<Vec<f64>>,
}

/// The saved time series, grouped by action.
#[derive(Debug, Clone)]
pub(crate) struct Timeseries {
    /// Muscle names in header order.
    pub muscles: Vec<String>,
    /// Whether the actuators are legs (forces, N) or serial-arm joints (torques, N m).
    pub actuators: schema::ActuatorColumns,
    /// Actions in increasing index order.
    pub actions: Vec<Action>,
}

/// Reads `path`: the translation and rotation actions, with their leg and muscle forces (the
/// rows of combined moves, which have no progress in mm or deg, are skipped). Muscles are the
/// names `NAME` for which all of `NAME_mt_length_mm`, `NAME_fibre_length_mm` and `NAME_force_n`
/// are present; other unknown columns are ignored.
pub(crate) fn read_timeseries(path: &Path) -> Result<Timeseries, PlotError> {
    let table = Table::read(path)?;
    let schema = table.schema().clone();
    let action_col = table.column(schema::ACTION)?;
    let kind_col = table.column(schema::ACTION_KIND)?;
    let mm_col = table.column(schema::PROGRESS_MM)?;
    let deg_col = table.column(schema::PROGRESS_DEG)?;
    let leg_cols = (0..schema.actuators.max(1))
        .map(|i| table.column(&schema.effort(i)))
        .collect::<Result<Vec<_>, _>>()?;
    let muscle_cols = schema
        .muscles
        .iter()
        .map(|m| table.column(&schema::muscle_force(m)))
        .collect::<Result<Vec<_>, _>>()?;

    let mut actions: BTreeMap<u32, Action> = BTreeMap::new();
    for row in 0..table.len() {
        let index = table
            .text(row, action_col)
            .parse::<u32>()
            .ok()
            .filter(|&a| a >= 1)
            .ok_or_else(|| table.bad(row, action_col, "a positive integer action index"))?;
        let kind = match ActionKind::parse(table.text(row, kind_col)) {
            Some(ActionKind::Translate) => ActionKind::Translate,
            Some(ActionKind::Rotate) => ActionKind::Rotate,
            Some(ActionKind::Move) => continue,
            None => {
                return Err(table
                    .bad(row, kind_col, "`translate`, `rotate` or `move`")
                    .into())
            }
        };
        let progress = table.number(
            row,
            match kind {
                ActionKind::Translate => mm_col,
                _ => deg_col,
            },
        )?;
        let action = actions.entry(index).or_insert_with(|| Action {
            index,
            kind,
            progress: Vec::new(),
            leg_forces: vec![Vec::new(); leg_cols.len()],
            muscle_forces: vec![Vec::new(); muscle_cols.len()],
        });
        if action.kind != kind {
            return Err(table
                .bad(
                    row,
                    kind_col,
                    "the same kind as the first row of this action",
                )
                .into());
        }
        action.progress.push(progress);
        for (forces, &col) in action.leg_forces.iter_mut().zip(&leg_cols) {
            forces.push(table.number(row, col)?);
        }
        for (forces, &col) in action.muscle_forces.iter_mut().zip(&muscle_cols) {
            forces.push(table.number(row, col)?);
        }
    }
    Ok(Timeseries {
        actuators: schema.kind,
        muscles: schema.muscles,
        actions: actions.into_values().collect(),
    })
}
