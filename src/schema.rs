//! The columns of `timeseries.csv`, named in this one place: the run's CSV writer
//! ([`crate::output::timeseries`]), the figure reader ([`crate::plots`]), the leg-force table
//! ([`crate::input::leg_forces`]), `reductio plot` and the OpenSim export read and write them
//! through [`Schema`] and [`Table`].
//!
//! One row per output sample, in this column order (every name carries its unit):
//!
//! | column | unit | what |
//! |---|---|---|
//! | `time_s` | s | time |
//! | `action` | - | 1-based action index |
//! | `action_kind` | - | `translate`, `rotate` or `move` |
//! | `progress_mm` | mm | progress of a translation (empty otherwise) |
//! | `progress_deg` | deg | progress of a rotation (empty otherwise) |
//! | `x_mm`, `y_mm`, `z_mm` | mm | position of A's origin in B |
//! | `rx_deg`, `ry_deg`, `rz_deg` | deg | fixed-axis X-Y-Z angles of A in B ([`crate::mechanics::pose`]) |
//! | `leg1_length_mm` .. `legN_length_mm` | mm | actuator (leg) lengths, N from the robot |
//! | `leg1_force_n` .. `legN_force_n` | N | actuator forces, positive pushing the platform away from the base |
//! | `jacobian_condition` | - | 2-norm condition number of the robot's Jacobian (Eq. 9 for legs) |
//!
//! A serial arm's actuators are joints ([`ActuatorColumns::Joints`]): in place of the leg
//! columns, `joint1_angle_deg` .. `jointN_angle_deg` (deg, the DH joint values `q`) and
//! `joint1_torque_n_m` .. `jointN_torque_n_m` (N m, positive about the joint axis), and the
//! condition number is that of the arm's geometric Jacobian.
//! | `NAME_mt_length_mm` | mm | musculotendon length of muscle `NAME` |
//! | `NAME_fibre_length_mm` | mm | its fibre length |
//! | `NAME_force_n` | N | its tension |
//!
//! The three muscle columns repeat per muscle, in the model's order. A combined `move` has
//! neither progress column (its progress is a fraction, see `resolved.json`). Action
//! boundaries appear twice (end of k, start of k+1).
//!
//! Numbers are written in Rust's shortest round-trip form ([`number`]): parsing a cell gives
//! back exactly the `f64` the run computed, so a table read back (a `leg-forces` drive, an
//! export) sees the run's own values.
//!
//! A reader discovers the layout from the header ([`Schema::from_header`]): the actuators are
//! `leg1`, `leg2`, ... as long as a length or force column of that leg is present (or, with
//! no leg, `joint1`, `joint2`, ... while an angle or torque column is), and the
//! muscles are the names `NAME` with all three muscle columns. Other columns are kept (and
//! plottable) but have no role.

use std::collections::HashMap;
use std::fs::File;
use std::io::ErrorKind;
use std::path::{Path, PathBuf};

use crate::error::{InputError, SourceLocation};

/// Time (s).
pub const TIME: &str = "time_s";
/// 1-based action index.
pub const ACTION: &str = "action";
/// Kind of the action ([`ActionKind`]).
pub const ACTION_KIND: &str = "action_kind";
/// Progress of a translation (mm).
pub const PROGRESS_MM: &str = "progress_mm";
/// Progress of a rotation (deg).
pub const PROGRESS_DEG: &str = "progress_deg";
/// Position of A's origin in B (mm), x, y, z.
pub const POSITION_MM: [&str; 3] = ["x_mm", "y_mm", "z_mm"];
/// Fixed-axis X-Y-Z angles of A in B (deg).
pub const ROTATION_DEG: [&str; 3] = ["rx_deg", "ry_deg", "rz_deg"];
/// Condition number of the leg Jacobian.
pub const JACOBIAN_CONDITION: &str = "jacobian_condition";

/// The values of the [`ACTION_KIND`] column.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ActionKind {
    /// Straight-line translation; progress in `progress_mm`.
    Translate,
    /// Rotation about the pivot; progress in `progress_deg`.
    Rotate,
    /// Combined translation and rotation; no progress column.
    Move,
}

impl ActionKind {
    /// The cell text.
    pub fn as_str(self) -> &'static str {
        match self {
            ActionKind::Translate => "translate",
            ActionKind::Rotate => "rotate",
            ActionKind::Move => "move",
        }
    }

    /// The kind a cell names, if any.
    pub fn parse(text: &str) -> Option<Self> {
        [ActionKind::Translate, ActionKind::Rotate, ActionKind::Move]
            .into_iter()
            .find(|k| k.as_str() == text)
    }

    /// The progress column of this kind, if it has one.
    pub fn progress_column(self) -> Option<&'static str> {
        match self {
            ActionKind::Translate => Some(PROGRESS_MM),
            ActionKind::Rotate => Some(PROGRESS_DEG),
            ActionKind::Move => None,
        }
    }
}

/// Prefix of actuator `i` (0-based): `leg1` for `i = 0`.
fn actuator(i: usize) -> String {
    format!("leg{}", i + 1)
}

/// Length column of actuator `i` (0-based): `leg{i+1}_length_mm`.
pub fn leg_length(i: usize) -> String {
    format!("{}{LEG_LENGTH}", actuator(i))
}

/// Force column of actuator `i` (0-based): `leg{i+1}_force_n`.
pub fn leg_force(i: usize) -> String {
    format!("{}{LEG_FORCE}", actuator(i))
}

/// Angle column of joint `i` (0-based): `joint{i+1}_angle_deg`.
pub fn joint_angle(i: usize) -> String {
    format!("joint{}{JOINT_ANGLE}", i + 1)
}

/// Torque column of joint `i` (0-based): `joint{i+1}_torque_n_m`.
pub fn joint_torque(i: usize) -> String {
    format!("joint{}{JOINT_TORQUE}", i + 1)
}

/// Musculotendon length column of muscle `name`.
pub fn muscle_length(name: &str) -> String {
    format!("{name}{MUSCLE_LENGTH}")
}

/// Fibre length column of muscle `name`.
pub fn fibre_length(name: &str) -> String {
    format!("{name}{FIBRE_LENGTH}")
}

/// Tension column of muscle `name`.
pub fn muscle_force(name: &str) -> String {
    format!("{name}{MUSCLE_FORCE}")
}

const LEG_LENGTH: &str = "_length_mm";
const LEG_FORCE: &str = "_force_n";
const JOINT_ANGLE: &str = "_angle_deg";
const JOINT_TORQUE: &str = "_torque_n_m";
const MUSCLE_LENGTH: &str = "_mt_length_mm";
const FIBRE_LENGTH: &str = "_fibre_length_mm";
const MUSCLE_FORCE: &str = "_force_n";

/// A number as written into a cell: Rust's shortest representation that parses back to the same
/// `f64` (`{}`), so no digit is lost and none is invented.
pub fn number(v: f64) -> String {
    v.to_string()
}

/// What the actuator columns hold.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ActuatorColumns {
    /// Stewart legs: `legK_length_mm`, `legK_force_n`.
    Legs,
    /// Serial-arm joints: `jointK_angle_deg`, `jointK_torque_n_m`.
    Joints,
}

/// The layout of one `timeseries.csv`: how many actuators, of which kind, which muscles.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Schema {
    /// Number of actuators: from the robot when writing, from the header when reading.
    pub actuators: usize,
    /// Legs or joints.
    pub kind: ActuatorColumns,
    /// Muscle names, in column order.
    pub muscles: Vec<String>,
}

impl Schema {
    /// The layout of a run with `actuators` legs and these muscles.
    pub fn new(actuators: usize, muscles: Vec<String>) -> Self {
        Schema {
            actuators,
            kind: ActuatorColumns::Legs,
            muscles,
        }
    }

    /// The layout of a run with `actuators` serial-arm joints and these muscles.
    pub fn joints(actuators: usize, muscles: Vec<String>) -> Self {
        Schema {
            actuators,
            kind: ActuatorColumns::Joints,
            muscles,
        }
    }

    /// The coordinate column of actuator `i` (0-based): leg length (mm) or joint angle (deg).
    pub fn coordinate(&self, i: usize) -> String {
        match self.kind {
            ActuatorColumns::Legs => leg_length(i),
            ActuatorColumns::Joints => joint_angle(i),
        }
    }

    /// The effort column of actuator `i` (0-based): leg force (N) or joint torque (N m).
    pub fn effort(&self, i: usize) -> String {
        match self.kind {
            ActuatorColumns::Legs => leg_force(i),
            ActuatorColumns::Joints => joint_torque(i),
        }
    }

    /// The column names, in order.
    pub fn header(&self) -> Vec<String> {
        let mut h: Vec<String> = [TIME, ACTION, ACTION_KIND, PROGRESS_MM, PROGRESS_DEG]
            .into_iter()
            .chain(POSITION_MM)
            .chain(ROTATION_DEG)
            .map(String::from)
            .collect();
        h.extend((0..self.actuators).map(|i| self.coordinate(i)));
        h.extend((0..self.actuators).map(|i| self.effort(i)));
        h.push(JACOBIAN_CONDITION.into());
        for m in &self.muscles {
            h.push(muscle_length(m));
            h.push(fibre_length(m));
            h.push(muscle_force(m));
        }
        h
    }

    /// The layout a header declares: actuators `leg1`, `leg2`, ... while a length or force
    /// column of that leg is present; muscles are the names with all three muscle columns, in
    /// the order of their force columns. Columns are not required here: a reader asks
    /// [`Table::column`] for the ones it needs, and gets an error naming a missing one.
    pub fn from_header<S: AsRef<str>>(header: &[S]) -> Self {
        let names: std::collections::HashSet<&str> = header.iter().map(AsRef::as_ref).collect();
        let count = |coordinate: fn(usize) -> String, effort: fn(usize) -> String| {
            (0..)
                .take_while(|&i| {
                    names.contains(coordinate(i).as_str()) || names.contains(effort(i).as_str())
                })
                .count()
        };
        let (kind, actuators) = match count(leg_length, leg_force) {
            0 => match count(joint_angle, joint_torque) {
                0 => (ActuatorColumns::Legs, 0),
                n => (ActuatorColumns::Joints, n),
            },
            n => (ActuatorColumns::Legs, n),
        };
        let legs: std::collections::HashSet<String> = (0..actuators).map(leg_force).collect();
        let mut muscles: Vec<String> = Vec::new();
        for name in header.iter().map(AsRef::as_ref) {
            let Some(m) = name.strip_suffix(MUSCLE_FORCE) else {
                continue;
            };
            let is_muscle = !m.is_empty()
                && !legs.contains(name)
                && names.contains(muscle_length(m).as_str())
                && names.contains(fibre_length(m).as_str())
                && !muscles.iter().any(|k| k == m);
            if is_muscle {
                muscles.push(m.to_string());
            }
        }
        Schema {
            actuators,
            kind,
            muscles,
        }
    }
}

/// What can go wrong reading a `timeseries.csv` (or any table in its format).
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ReadError {
    /// The file does not exist.
    #[error("input file not found: {}", path.display())]
    MissingFile {
        /// The path looked for.
        path: PathBuf,
    },
    /// The file exists but cannot be read.
    #[error("cannot read {}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// The CSV structure is broken (a row with the wrong number of fields, bad UTF-8).
    #[error("{}: CSV error{}: {source}", path.display(), line.map(|l| format!(" at line {l}")).unwrap_or_default())]
    Csv {
        /// The file.
        path: PathBuf,
        /// 1-based line (the header is line 1), when known.
        line: Option<u64>,
        /// The CSV error.
        source: csv::Error,
    },
    /// A column the reader needs is not in the header.
    #[error("{}: no column `{column}`; the columns are: {}", path.display(), available.join(", "))]
    MissingColumn {
        /// The file.
        path: PathBuf,
        /// The column asked for.
        column: String,
        /// The header, in order.
        available: Vec<String>,
    },
    /// A cell does not hold the kind of value its column holds.
    #[error("{}: line {line}, column `{column}`: expected {expected}, found {value:?}", path.display())]
    BadValue {
        /// The file.
        path: PathBuf,
        /// 1-based line (the header is line 1).
        line: u64,
        /// Column name.
        column: String,
        /// The cell's text.
        value: String,
        /// What the cell should hold.
        expected: &'static str,
    },
    /// A numeric cell is NaN or infinite.
    #[error("{}: line {line}, column `{column}`: non-finite value {value:?}", path.display())]
    NonFinite {
        /// The file.
        path: PathBuf,
        /// 1-based line (the header is line 1).
        line: u64,
        /// Column name.
        column: String,
        /// The cell's text.
        value: String,
    },
}

impl From<ReadError> for InputError {
    /// The file, the column as the field and the line, for a table a user gave as input.
    fn from(e: ReadError) -> Self {
        let at = |line: u64| Some(SourceLocation { line, column: 1 });
        let (file, field, location, message) = match e {
            ReadError::MissingFile { path } => (path, String::new(), None, "file not found".into()),
            ReadError::Io { path, source } => (
                path,
                String::new(),
                None,
                format!("cannot read the file: {source}"),
            ),
            ReadError::Csv { path, line, source } => {
                (path, String::new(), line.and_then(at), source.to_string())
            }
            ReadError::MissingColumn {
                path,
                column,
                available,
            } => {
                let message = format!("no such column; the columns are: {}", available.join(", "));
                (path, column, at(1), message)
            }
            ReadError::BadValue {
                path,
                line,
                column,
                value,
                expected,
            } => (
                path,
                column,
                at(line),
                format!("expected {expected}, found {value:?}"),
            ),
            ReadError::NonFinite {
                path,
                line,
                column,
                value,
            } => (
                path,
                column,
                at(line),
                format!("non-finite value {value:?}"),
            ),
        };
        InputError {
            file,
            field,
            location,
            message,
        }
    }
}

/// A whole table read into memory: its header, its [`Schema`] and its rows as text, with typed
/// access that names the file, line and column of a bad cell.
#[derive(Debug, Clone)]
pub struct Table {
    path: PathBuf,
    header: Vec<String>,
    index: HashMap<String, usize>,
    schema: Schema,
    rows: Vec<csv::StringRecord>,
}

impl Table {
    /// Reads `path` (cells trimmed of surrounding blanks).
    ///
    /// # Errors
    /// [`ReadError::MissingFile`], [`ReadError::Io`] or [`ReadError::Csv`].
    pub fn read(path: &Path) -> Result<Table, ReadError> {
        let file = File::open(path).map_err(|source| match source.kind() {
            ErrorKind::NotFound => ReadError::MissingFile {
                path: path.to_path_buf(),
            },
            _ => ReadError::Io {
                path: path.to_path_buf(),
                source,
            },
        })?;
        let csv_error = |source: csv::Error| ReadError::Csv {
            path: path.to_path_buf(),
            line: source.position().map(csv::Position::line),
            source,
        };
        let mut reader = csv::ReaderBuilder::new()
            .trim(csv::Trim::All)
            .from_reader(file);
        let header: Vec<String> = reader
            .headers()
            .map_err(csv_error)?
            .iter()
            .map(String::from)
            .collect();
        let mut index = HashMap::new();
        for (i, name) in header.iter().enumerate() {
            index.entry(name.clone()).or_insert(i);
        }
        let rows = reader
            .records()
            .collect::<Result<Vec<_>, _>>()
            .map_err(csv_error)?;
        let schema = Schema::from_header(&header);
        Ok(Table {
            path: path.to_path_buf(),
            header,
            index,
            schema,
            rows,
        })
    }

    /// The file read.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The column names, in file order.
    pub fn header(&self) -> &[String] {
        &self.header
    }

    /// The layout the header declares.
    pub fn schema(&self) -> &Schema {
        &self.schema
    }

    /// Number of data rows.
    pub fn len(&self) -> usize {
        self.rows.len()
    }

    /// True when the table has no data row.
    pub fn is_empty(&self) -> bool {
        self.rows.is_empty()
    }

    /// Index of column `name` (the first one, if repeated).
    ///
    /// # Errors
    /// [`ReadError::MissingColumn`], listing the columns there are.
    pub fn column(&self, name: &str) -> Result<usize, ReadError> {
        self.index
            .get(name)
            .copied()
            .ok_or_else(|| ReadError::MissingColumn {
                path: self.path.clone(),
                column: name.to_string(),
                available: self.header.clone(),
            })
    }

    /// 1-based file line of data row `row`.
    pub fn line(&self, row: usize) -> u64 {
        self.rows[row]
            .position()
            .map_or(row as u64 + 2, csv::Position::line)
    }

    /// The text of a cell (empty past the end of a short row).
    pub fn text(&self, row: usize, col: usize) -> &str {
        self.rows[row].get(col).unwrap_or("")
    }

    /// The error for a cell that does not hold what its column should.
    pub fn bad(&self, row: usize, col: usize, expected: &'static str) -> ReadError {
        ReadError::BadValue {
            path: self.path.clone(),
            line: self.line(row),
            column: self.header.get(col).cloned().unwrap_or_default(),
            value: self.text(row, col).to_string(),
            expected,
        }
    }

    /// A finite number in a cell.
    ///
    /// # Errors
    /// [`ReadError::BadValue`] or [`ReadError::NonFinite`].
    pub fn number(&self, row: usize, col: usize) -> Result<f64, ReadError> {
        let text = self.text(row, col);
        let v: f64 = text.parse().map_err(|_| self.bad(row, col, "a number"))?;
        if v.is_finite() {
            Ok(v)
        } else {
            Err(ReadError::NonFinite {
                path: self.path.clone(),
                line: self.line(row),
                column: self.header.get(col).cloned().unwrap_or_default(),
                value: text.to_string(),
            })
        }
    }

    /// Every cell of column `name` as a finite number.
    ///
    /// # Errors
    /// [`ReadError::MissingColumn`], then the first bad cell.
    pub fn numbers(&self, name: &str) -> Result<Vec<f64>, ReadError> {
        let col = self.column(name)?;
        (0..self.len()).map(|row| self.number(row, col)).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_written_header_reads_back_as_the_same_schema() {
        let schema = Schema::new(6, vec!["a".into(), "b_c".into()]);
        let header = schema.header();
        assert_eq!(header.len(), 11 + 2 * 6 + 1 + 3 * 2);
        assert_eq!(header[11], "leg1_length_mm");
        assert_eq!(header[22], "leg6_force_n");
        assert_eq!(header[23], "jacobian_condition");
        assert_eq!(header[25], "a_fibre_length_mm");
        assert_eq!(Schema::from_header(&header), schema);
        // The count comes from the header, not a constant.
        let three = Schema::new(3, vec![]);
        assert_eq!(Schema::from_header(&three.header()), three);
        // A serial arm's joints: angle and torque columns, named with their units.
        let arm = Schema::joints(6, vec!["m".into()]);
        let header = arm.header();
        assert_eq!(header[11], "joint1_angle_deg");
        assert_eq!(header[22], "joint6_torque_n_m");
        assert_eq!(Schema::from_header(&header), arm);
    }

    #[test]
    fn numbers_round_trip_exactly() {
        for v in [
            0.1 + 0.2,
            -1.0 / 3.0,
            1e-300,
            6.02e23,
            -0.0,
            1234.5678901234567,
        ] {
            let back: f64 = number(v).parse().expect("parses");
            assert_eq!(back.to_bits(), v.to_bits(), "{v}");
        }
    }

    #[test]
    fn read_errors_become_input_errors_with_file_field_and_line() {
        let e = ReadError::BadValue {
            path: "t.csv".into(),
            line: 7,
            column: "leg2_force_n".into(),
            value: "x".into(),
            expected: "a number",
        };
        let input = InputError::from(e);
        assert_eq!(input.field, "leg2_force_n");
        assert_eq!(input.location.as_ref().map(|l| l.line), Some(7));
        assert_eq!(
            input.to_string(),
            "t.csv:7:1: leg2_force_n: expected a number, found \"x\""
        );
    }
}
