//! `timeseries.csv`: one row per sample, in the columns of [`crate::schema`] (every column name
//! carries its unit; numbers in shortest round-trip form, [`crate::schema::number`]).

use crate::config::experiment::Experiment;
use crate::error::Error;
use crate::path::Motion;
use crate::runner::SampleSeries;
use crate::schema::{number, Schema};

/// The layout of `exp`'s time series: the robot's actuators, the model's muscles.
pub fn schema_of(exp: &Experiment) -> Schema {
    Schema::new(
        exp.robot.actuator_count(),
        exp.model.muscles.iter().map(|m| m.name.clone()).collect(),
    )
}

/// Column names, in order.
pub fn header(exp: &Experiment) -> Vec<String> {
    schema_of(exp).header()
}

/// The whole CSV as bytes.
pub fn render(exp: &Experiment, results: &SampleSeries) -> Result<Vec<u8>, Error> {
    let schema = schema_of(exp);
    let mut w = csv::Writer::from_writer(Vec::new());
    let err = |e: csv::Error| Error::output("timeseries.csv", e);
    let header = schema.header();
    w.write_record(&header).map_err(err)?;
    let mut row: Vec<String> = Vec::with_capacity(header.len());
    for s in &results.samples {
        row.clear();
        row.push(number(s.time));
        row.push((s.action + 1).to_string());
        let motion = exp.path.actions[s.action].motion;
        let (mm, deg) = match motion {
            Motion::Translate(_) => (number(s.progress * 1e3), String::new()),
            Motion::Rotate(_) => (String::new(), number(s.progress.to_degrees())),
            // Progress of a combined move is a fraction (see resolved.json), not mm or deg.
            Motion::Move { .. } => (String::new(), String::new()),
        };
        let kind = motion.kind();
        row.extend([kind.as_str().to_string(), mm, deg]);
        row.extend(s.pose.position.iter().map(|v| number(v * 1e3)));
        row.extend(s.pose.fixed_xyz_angles().map(|a| number(a.to_degrees())));
        row.extend(s.leg_lengths.iter().map(|l| number(l * 1e3)));
        row.extend(s.leg_forces.iter().map(|&f| number(f)));
        row.push(number(s.jacobian_condition));
        for k in 0..s.muscle_forces.len() {
            row.push(number(s.muscle_lengths[k] * 1e3));
            row.push(number(s.fibre_lengths[k] * 1e3));
            row.push(number(s.muscle_forces[k]));
        }
        if row.len() != header.len() {
            return Err(Error::output(
                "timeseries.csv",
                format!(
                    "a sample has {} values for {} columns (robot with {} actuators)",
                    row.len(),
                    header.len(),
                    schema.actuators
                ),
            ));
        }
        w.write_record(&row).map_err(err)?;
    }
    w.into_inner()
        .map_err(|e| Error::output("timeseries.csv", e.to_string()))
}
