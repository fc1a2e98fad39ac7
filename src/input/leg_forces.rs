//! Leg forces given as a table of time, read from a CSV file with columns `time_s` and
//! `leg1_force_n` .. `leg6_force_n` (for example an inverse-dynamics `timeseries.csv`).
//! Interpolated by cubic Hermite splines with Catmull-Rom slopes, so the forces are C¹ between
//! repeated times (a linear interpolation would put a kink at every row, and a stiff solver
//! would have to stop at each); where a time appears twice (an action boundary) the later row
//! holds from that time on and the spline restarts there.

use crate::error::InputError;
use nalgebra::Vector6;
use std::path::Path;

/// A time table of the six leg forces.
#[derive(Debug, Clone, PartialEq)]
pub struct LegForceTable {
    /// Times (s), non-decreasing.
    pub times: Vec<f64>,
    /// Forces (N) at each time.
    pub forces: Vec<Vector6<f64>>,
}

impl LegForceTable {
    /// Read a CSV file; every error names the file, the row and the column.
    pub fn from_csv(path: &Path) -> Result<Self, InputError> {
        let err = |line: Option<u64>, field: &str, message: String| InputError {
            file: path.to_path_buf(),
            field: field.to_string(),
            location: line.map(|l| crate::error::SourceLocation { line: l, column: 1 }),
            message,
        };
        let mut reader = csv::Reader::from_path(path)
            .map_err(|e| err(None, "", format!("cannot read the file: {e}")))?;
        let headers = reader
            .headers()
            .map_err(|e| err(Some(1), "", e.to_string()))?
            .clone();
        let column = |name: &str| {
            headers
                .iter()
                .position(|h| h == name)
                .ok_or_else(|| err(Some(1), name, format!("missing column `{name}`")))
        };
        let time_col = column("time_s")?;
        let mut force_cols = [0usize; 6];
        for (i, c) in force_cols.iter_mut().enumerate() {
            *c = column(&format!("leg{}_force_n", i + 1))?;
        }
        let mut times = Vec::new();
        let mut forces = Vec::new();
        for (row, record) in reader.records().enumerate() {
            let line = row as u64 + 2;
            let record = record.map_err(|e| err(Some(line), "", e.to_string()))?;
            let number = |col: usize| -> Result<f64, InputError> {
                let text = record.get(col).unwrap_or("");
                match text.trim().parse::<f64>() {
                    Ok(v) if v.is_finite() => Ok(v),
                    _ => Err(err(
                        Some(line),
                        &headers[col],
                        format!("expected a finite number, got `{text}`"),
                    )),
                }
            };
            let t = number(time_col)?;
            if let Some(&last) = times.last() {
                if t < last {
                    return Err(err(
                        Some(line),
                        "time_s",
                        format!("time goes backwards ({t} < {last})"),
                    ));
                }
            }
            let mut f = Vector6::zeros();
            for (i, &c) in force_cols.iter().enumerate() {
                f[i] = number(c)?;
            }
            times.push(t);
            forces.push(f);
        }
        if times.len() < 2 {
            return Err(err(None, "", "expected at least two rows".into()));
        }
        Ok(LegForceTable { times, forces })
    }

    /// Forces at time `t` (s), held constant outside the table.
    pub fn forces_at(&self, t: f64) -> Vector6<f64> {
        let n = self.times.len();
        if t <= self.times[0] {
            return self.forces[0];
        }
        if t >= self.times[n - 1] {
            return self.forces[n - 1];
        }
        // The last row with time <= t (the later of duplicated times).
        let i = self.times.partition_point(|&x| x <= t) - 1;
        let (t0, t1) = (self.times[i], self.times[i + 1]);
        if t1 <= t0 {
            return self.forces[i + 1];
        }
        let h = t1 - t0;
        let a = (t - t0) / h;
        let (m0, m1) = (self.slope(i), self.slope(i + 1));
        let (a2, a3) = (a * a, a * a * a);
        self.forces[i] * (2.0 * a3 - 3.0 * a2 + 1.0)
            + m0 * ((a3 - 2.0 * a2 + a) * h)
            + self.forces[i + 1] * (-2.0 * a3 + 3.0 * a2)
            + m1 * ((a3 - a2) * h)
    }

    /// Catmull-Rom slope (N/s) at row `i`, one-sided at the ends of a run of distinct times.
    fn slope(&self, i: usize) -> Vector6<f64> {
        let n = self.times.len();
        let distinct = |a: usize, b: usize| self.times[b] > self.times[a];
        let prev = i > 0 && distinct(i - 1, i);
        let next = i + 1 < n && distinct(i, i + 1);
        let (a, b) = match (prev, next) {
            (true, true) => (i - 1, i + 1),
            (true, false) => (i - 1, i),
            (false, true) => (i, i + 1),
            (false, false) => return Vector6::zeros(),
        };
        (self.forces[b] - self.forces[a]) / (self.times[b] - self.times[a])
    }
}
