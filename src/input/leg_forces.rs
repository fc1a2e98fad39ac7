//! Leg forces given as a table of time, read from a CSV file in the columns of
//! [`crate::schema`]: `time_s` and `leg1_force_n` .. `legN_force_n`, N the robot's actuator
//! count (for example an inverse-dynamics `timeseries.csv`; other columns are ignored).
//! Interpolated by cubic Hermite splines with Catmull-Rom slopes, so the forces are C¹ between
//! repeated times (a linear interpolation would put a kink at every row, and a stiff solver
//! would have to stop at each); where a time appears twice (an action boundary) the later row
//! holds from that time on and the spline restarts there.

use crate::error::{InputError, SourceLocation};
use crate::schema::{self, Table};
use std::path::Path;

/// A time table of the actuator (leg) forces.
#[derive(Debug, Clone, PartialEq)]
pub struct LegForceTable {
    /// Times (s), non-decreasing.
    pub times: Vec<f64>,
    /// Forces (N) at each time, one entry per actuator.
    pub forces: Vec<Vec<f64>>,
}

impl LegForceTable {
    /// Read a CSV file with a force column for each of `actuators` legs; every error names the
    /// file, the line and the column.
    pub fn from_csv(path: &Path, actuators: usize) -> Result<Self, InputError> {
        let err = |line: Option<u64>, field: &str, message: String| InputError {
            file: path.to_path_buf(),
            field: field.to_string(),
            location: line.map(|line| SourceLocation { line, column: 1 }),
            message,
        };
        let table = Table::read(path)?;
        let found = table.schema().actuators;
        if found != actuators {
            return Err(err(
                Some(1),
                "",
                format!(
                    "the table has columns for {found} legs (leg1 .. leg{found}), the robot has \
                     {actuators}"
                ),
            ));
        }
        let time_col = table.column(schema::TIME)?;
        let force_cols = (0..actuators)
            .map(|i| table.column(&schema::leg_force(i)))
            .collect::<Result<Vec<_>, _>>()?;
        let mut times = Vec::with_capacity(table.len());
        let mut forces = Vec::with_capacity(table.len());
        for row in 0..table.len() {
            let t = table.number(row, time_col)?;
            if let Some(&last) = times.last() {
                if t < last {
                    return Err(err(
                        Some(table.line(row)),
                        schema::TIME,
                        format!("time goes backwards ({t} < {last})"),
                    ));
                }
            }
            let f = force_cols
                .iter()
                .map(|&c| table.number(row, c))
                .collect::<Result<Vec<_>, _>>()?;
            times.push(t);
            forces.push(f);
        }
        if times.len() < 2 {
            return Err(err(None, "", "expected at least two rows".into()));
        }
        Ok(LegForceTable { times, forces })
    }

    /// Number of actuators.
    pub fn actuators(&self) -> usize {
        self.forces.first().map_or(0, Vec::len)
    }

    /// Forces (N) at time `t` (s) into `out` (one entry per actuator), held constant outside the
    /// table.
    pub fn forces_at(&self, t: f64, out: &mut [f64]) {
        let n = self.times.len();
        if t <= self.times[0] {
            out.copy_from_slice(&self.forces[0]);
            return;
        }
        if t >= self.times[n - 1] {
            out.copy_from_slice(&self.forces[n - 1]);
            return;
        }
        // The last row with time <= t (the later of duplicated times).
        let i = self.times.partition_point(|&x| x <= t) - 1;
        let (t0, t1) = (self.times[i], self.times[i + 1]);
        if t1 <= t0 {
            out.copy_from_slice(&self.forces[i + 1]);
            return;
        }
        let h = t1 - t0;
        let a = (t - t0) / h;
        let (s0, s1) = (self.slope_rows(i), self.slope_rows(i + 1));
        let (a2, a3) = (a * a, a * a * a);
        let (f0, f1) = (&self.forces[i], &self.forces[i + 1]);
        for (j, o) in out.iter_mut().enumerate() {
            let m0 = self.slope(s0, j);
            let m1 = self.slope(s1, j);
            *o = f0[j] * (2.0 * a3 - 3.0 * a2 + 1.0)
                + m0 * ((a3 - 2.0 * a2 + a) * h)
                + f1[j] * (-2.0 * a3 + 3.0 * a2)
                + m1 * ((a3 - a2) * h);
        }
    }

    /// The rows `(a, b)` of the Catmull-Rom slope at row `i`, one-sided at the ends of a run of
    /// distinct times; `None` for a row with no distinct neighbour (slope zero).
    fn slope_rows(&self, i: usize) -> Option<(usize, usize)> {
        let n = self.times.len();
        let distinct = |a: usize, b: usize| self.times[b] > self.times[a];
        let prev = i > 0 && distinct(i - 1, i);
        let next = i + 1 < n && distinct(i, i + 1);
        match (prev, next) {
            (true, true) => Some((i - 1, i + 1)),
            (true, false) => Some((i - 1, i)),
            (false, true) => Some((i, i + 1)),
            (false, false) => None,
        }
    }

    /// Slope (N/s) of actuator `j` between the rows `rows`.
    fn slope(&self, rows: Option<(usize, usize)>, j: usize) -> f64 {
        rows.map_or(0.0, |(a, b)| {
            (self.forces[b][j] - self.forces[a][j]) / (self.times[b] - self.times[a])
        })
    }
}
