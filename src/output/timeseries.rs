//! `timeseries.csv`: one row per sample; every column name carries its unit.
//!
//! Columns: `time_s, action, action_kind, progress_mm, progress_deg, x_mm, y_mm, z_mm, rx_deg,
//! ry_deg, rz_deg, leg1_length_mm .. leg6_length_mm, leg1_force_n .. leg6_force_n,
//! jacobian_condition`, then per muscle `NAME_mt_length_mm, NAME_fibre_length_mm, NAME_force_n`.
//! `progress_mm` is empty during rotations and `progress_deg` during translations. Angles are
//! fixed-axis X-Y-Z (see [`crate::mechanics::pose`]). Leg forces are positive when the leg pushes
//! the platform away from the base. Action boundaries appear twice (end of k, start of k+1).

use crate::config::experiment::Experiment;
use crate::error::Error;
use crate::path::Motion;
use crate::runner::SampleSeries;

/// Column names, in order.
pub fn header(exp: &Experiment) -> Vec<String> {
    let mut h: Vec<String> = [
        "time_s",
        "action",
        "action_kind",
        "progress_mm",
        "progress_deg",
        "x_mm",
        "y_mm",
        "z_mm",
        "rx_deg",
        "ry_deg",
        "rz_deg",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    h.extend((1..=6).map(|i| format!("leg{i}_length_mm")));
    h.extend((1..=6).map(|i| format!("leg{i}_force_n")));
    h.push("jacobian_condition".into());
    for m in &exp.model.muscles {
        h.push(format!("{}_mt_length_mm", m.name));
        h.push(format!("{}_fibre_length_mm", m.name));
        h.push(format!("{}_force_n", m.name));
    }
    h
}

/// The whole CSV as bytes.
pub fn render(exp: &Experiment, results: &SampleSeries) -> Result<Vec<u8>, Error> {
    let mut w = csv::Writer::from_writer(Vec::new());
    let err = |e: csv::Error| Error::output("timeseries.csv", e);
    w.write_record(header(exp)).map_err(err)?;
    for s in &results.samples {
        let mut row: Vec<String> = Vec::with_capacity(32);
        row.push(format!("{:.6}", s.time));
        row.push((s.action + 1).to_string());
        match exp.path.actions[s.action].motion {
            Motion::Translate(_) => {
                row.push("translate".into());
                row.push(format!("{:.6}", s.progress * 1e3));
                row.push(String::new());
            }
            Motion::Rotate(_) => {
                row.push("rotate".into());
                row.push(String::new());
                row.push(format!("{:.6}", s.progress.to_degrees()));
            }
            Motion::Move { .. } => {
                // Progress of a combined move is a fraction (see resolved.json), not mm or deg.
                row.push("move".into());
                row.push(String::new());
                row.push(String::new());
            }
        }
        for v in s.pose.position.iter() {
            row.push(format!("{:.6}", v * 1e3));
        }
        for a in s.pose.fixed_xyz_angles() {
            row.push(format!("{:.6}", a.to_degrees()));
        }
        row.extend(s.leg_lengths.iter().map(|l| format!("{:.6}", l * 1e3)));
        row.extend(s.leg_forces.iter().map(|f| format!("{f:.6}")));
        row.push(format!("{:.6}", s.jacobian_condition));
        for k in 0..s.muscle_forces.len() {
            row.push(format!("{:.6}", s.muscle_lengths[k] * 1e3));
            row.push(format!("{:.6}", s.fibre_lengths[k] * 1e3));
            row.push(format!("{:.6}", s.muscle_forces[k]));
        }
        w.write_record(&row).map_err(err)?;
    }
    w.into_inner()
        .map_err(|e| Error::output("timeseries.csv", e.to_string()))
}
