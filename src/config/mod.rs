//! Input files (YAML): robot, musculoskeletal model, experiment.
//!
//! Raw file structs mirror the YAML exactly (unknown keys are rejected); `resolve` functions turn
//! them into the typed SI structs the rest of the program uses, checking every value. Units at
//! the edge: keys ending in `_mm`, `_deg`, `_n`, `_kg`, `_s` say their unit and are converted to
//! SI here. Every error names the file, the field and the line.
//!
//! - [`robot`]: the Stewart platform and its moving body.
//! - [`model`]: the musculoskeletal model (muscles, load points, laws).
//! - [`experiment`]: what to run: robot + model, path, sampling, checkpoints and checks.
//! - [`calibration`]: the experiment's `calibration:` section (fitted parameters and targets).

pub mod calibration;
pub mod experiment;
pub mod model;
pub mod robot;
pub mod serial;
pub mod wrap;
pub mod yaml_errors;

use crate::error::{InputError, SourceLocation};
use serde::de::DeserializeOwned;
use serde_saphyr::{Location, Spanned};
use std::path::Path;

/// Read and parse a YAML file into `T`, strictly: unknown keys, duplicate keys, non-boolean
/// `yes`/`no`, and non-finite numbers (`.nan`, `.inf`) are errors with a line and column.
pub fn read_yaml<T: DeserializeOwned>(path: &Path) -> Result<T, InputError> {
    let err = |message: String| InputError {
        file: path.to_path_buf(),
        field: String::new(),
        location: None,
        message,
    };
    let bytes = crate::files::read_input(path, crate::files::MAX_INPUT_BYTES).map_err(err)?;
    let text = String::from_utf8(bytes).map_err(|e| {
        err(format!(
            "is not UTF-8 text (invalid byte at offset {})",
            e.utf8_error().valid_up_to()
        ))
    })?;
    parse_yaml(path, &text)
}

/// Parse YAML `text` (from `path`, for messages) into `T`; see [`read_yaml`].
pub fn parse_yaml<T: DeserializeOwned>(path: &Path, text: &str) -> Result<T, InputError> {
    let options = serde_saphyr::options! {
        strict_booleans: true,
        non_finite_float_policy: serde_saphyr::NonFiniteFloatPolicy::Reject,
        duplicate_keys: serde_saphyr::DuplicateKeyPolicy::Error,
    };
    serde_saphyr::from_str_with_options(text, options).map_err(|e| {
        let location = e.location().and_then(to_location);
        // The first line of the rendered message is the reason; the rest is a source snippet
        // that repeats the location.
        let message = e.to_string();
        let first = message
            .lines()
            .find(|l| !l.trim().is_empty())
            .unwrap_or("invalid YAML")
            .trim()
            .trim_start_matches("error: ");
        // Drop a leading "line N column M: " that repeats the location.
        let message = match (first.strip_prefix("line "), first.find(": ")) {
            (Some(_), Some(i)) if first[..i].contains("column") => first[i + 2..].to_string(),
            _ => first.to_string(),
        };
        let node = location.as_ref().and_then(|l| {
            yaml_errors::field_at(
                text,
                usize::try_from(l.line).ok()?,
                usize::try_from(l.column).ok()?,
            )
        });
        let reworded = yaml_errors::reword(&message, node.as_ref());
        let field = node
            .map(|n| {
                if yaml_errors::is_two_alternatives(&message) {
                    n.parent_path().to_string()
                } else {
                    n.path
                }
            })
            .filter(|p| !p.is_empty())
            .or_else(|| location.as_ref().and_then(|l| key_before(text, l)))
            .unwrap_or_default();
        InputError {
            file: path.to_path_buf(),
            field,
            location,
            message: reworded,
        }
    })
}

/// The YAML key written just before a location on its line (`amount_mm` in
/// `{amount_mm: twenty}`), to name the field of a value the parser rejected.
fn key_before(text: &str, at: &SourceLocation) -> Option<String> {
    let line = text
        .lines()
        .nth(usize::try_from(at.line).ok()?.checked_sub(1)?)?;
    let col = usize::try_from(at.column).ok()?.saturating_sub(1);
    let before: String = line.chars().take(col).collect();
    let colon = before.trim_end().strip_suffix(':')?;
    let key: String = colon
        .chars()
        .rev()
        .take_while(|c| c.is_alphanumeric() || *c == '_' || *c == '-')
        .collect::<Vec<_>>()
        .into_iter()
        .rev()
        .collect();
    (!key.is_empty()).then_some(key)
}

fn to_location(l: Location) -> Option<SourceLocation> {
    (l.line() > 0).then(|| SourceLocation {
        line: l.line(),
        column: l.column(),
    })
}

/// Builds located errors and checks values for one file.
#[derive(Debug, Clone, Copy)]
pub struct Checker<'a> {
    /// The file being checked.
    pub file: &'a Path,
}

impl<'a> Checker<'a> {
    /// An error at a spanned value.
    pub fn error_at<T>(
        &self,
        field: &str,
        value: &Spanned<T>,
        message: impl Into<String>,
    ) -> InputError {
        InputError {
            file: self.file.to_path_buf(),
            field: field.to_string(),
            location: to_location(value.referenced),
            message: message.into(),
        }
    }

    /// An error with no location (a whole-file or cross-field problem).
    pub fn error(&self, field: &str, message: impl Into<String>) -> InputError {
        InputError {
            file: self.file.to_path_buf(),
            field: field.to_string(),
            location: None,
            message: message.into(),
        }
    }

    /// `name` is not blank and not among `taken` (the names listed before it); `what` names
    /// the kind of entry in the error ("muscle", "parameter").
    pub fn new_name<'n>(
        &self,
        field: &str,
        name: &Spanned<String>,
        what: &str,
        mut taken: impl Iterator<Item = &'n str>,
    ) -> Result<(), InputError> {
        if name.value.trim().is_empty() {
            return Err(self.error_at(field, name, "expected a non-empty name"));
        }
        if taken.any(|other| other == name.value) {
            return Err(self.error_at(
                field,
                name,
                format!("duplicate {what} name '{}'", name.value),
            ));
        }
        Ok(())
    }

    /// `value > 0`, returned times `scale` (unit conversion to SI).
    pub fn positive(
        &self,
        field: &str,
        value: &Spanned<f64>,
        scale: f64,
    ) -> Result<f64, InputError> {
        self.scaled_if(field, value, scale, value.value > 0.0, "> 0")
    }

    /// `value >= 0`, times `scale`.
    pub fn non_negative(
        &self,
        field: &str,
        value: &Spanned<f64>,
        scale: f64,
    ) -> Result<f64, InputError> {
        self.scaled_if(field, value, scale, value.value >= 0.0, ">= 0")
    }

    /// `value` times `scale` if `admitted`, else "expected a number `what`".
    fn scaled_if(
        &self,
        field: &str,
        value: &Spanned<f64>,
        scale: f64,
        admitted: bool,
        what: &str,
    ) -> Result<f64, InputError> {
        if admitted {
            Ok(value.value * scale)
        } else {
            Err(self.error_at(
                field,
                value,
                format!("expected a number {what}, got {}", num(value.value)),
            ))
        }
    }

    /// `lo <= value < hi`, times `scale`.
    pub fn in_range(
        &self,
        field: &str,
        value: &Spanned<f64>,
        lo: f64,
        hi: f64,
        scale: f64,
    ) -> Result<f64, InputError> {
        if value.value >= lo && value.value < hi {
            Ok(value.value * scale)
        } else {
            Err(self.error_at(
                field,
                value,
                format!(
                    "expected a number in [{}, {}), got {}",
                    num(lo),
                    num(hi),
                    num(value.value)
                ),
            ))
        }
    }

    /// A law parameter: the written value, checked against `info`'s bounds, or its default.
    pub fn parameter(
        &self,
        field: &str,
        value: &Option<Spanned<f64>>,
        info: &crate::muscle::ParameterInfo,
    ) -> Result<f64, InputError> {
        match value {
            None => Ok(info.default),
            Some(v) if info.admits(v.value) => Ok(v.value),
            Some(v) => Err(self.error_at(
                field,
                v,
                format!(
                    "expected a number in {} ({}), got {}",
                    info.bounds(),
                    info.unit,
                    num(v.value)
                ),
            )),
        }
    }

    /// `lo <= value <= hi` (a declared physical bound, in the file's `unit`), times `scale`.
    pub fn bounded(
        &self,
        field: &str,
        value: &Spanned<f64>,
        (lo, hi): (f64, f64),
        unit: &str,
        scale: f64,
    ) -> Result<f64, InputError> {
        if value.value >= lo && value.value <= hi {
            Ok(value.value * scale)
        } else {
            Err(self.error_at(
                field,
                value,
                format!(
                    "expected a number in [{}, {}]{}{unit}, got {}",
                    num(lo),
                    num(hi),
                    if unit.is_empty() { "" } else { " " },
                    num(value.value)
                ),
            ))
        }
    }

    /// A 3-vector times `scale`.
    pub fn vector(&self, value: &Spanned<[f64; 3]>, scale: f64) -> nalgebra::Vector3<f64> {
        nalgebra::Vector3::from(value.value) * scale
    }

    /// A 3-vector times `scale`, each component of magnitude at most `max_abs` (in `unit`).
    pub fn bounded_vector(
        &self,
        field: &str,
        value: &Spanned<[f64; 3]>,
        max_abs: f64,
        unit: &str,
        scale: f64,
    ) -> Result<nalgebra::Vector3<f64>, InputError> {
        match value.value.iter().position(|x| !at_most(x.abs(), max_abs)) {
            None => Ok(nalgebra::Vector3::from(value.value) * scale),
            Some(i) => Err(self.error_at(
                field,
                value,
                format!(
                    "expected components in [-{m}, {m}] {unit}, got {} at index {i}",
                    num(value.value[i]),
                    m = num(max_abs)
                ),
            )),
        }
    }

    /// A non-zero 3-vector, normalised.
    pub fn direction(
        &self,
        field: &str,
        value: &Spanned<[f64; 3]>,
    ) -> Result<nalgebra::Unit<nalgebra::Vector3<f64>>, InputError> {
        if value.value.iter().any(|x| !at_most(x.abs(), 1e6)) {
            return Err(self.error_at(
                field,
                value,
                "expected a direction with components in [-1e6, 1e6]",
            ));
        }
        let v = nalgebra::Vector3::from(value.value);
        if v.norm() > 1e-12 {
            Ok(nalgebra::Unit::new_normalize(v))
        } else {
            Err(self.error_at(field, value, "expected a non-zero direction vector"))
        }
    }
}

/// `x <= max`, false for NaN (so `!at_most(..)` refuses NaN too).
pub fn at_most(x: f64, max: f64) -> bool {
    x <= max
}

/// A number for messages: the shortest round-trip decimal, in exponent form when it is very
/// large or small (`1e308`, not 309 digits; `2.2250738585072014e-308`, not 300 zeros).
pub fn num(x: f64) -> String {
    if x == 0.0 || (1e-4..1e6).contains(&x.abs()) || !x.is_finite() {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

/// Resolve `relative` against the directory of `base_file` (`experiments/../models/m.yaml` is
/// folded to `models/m.yaml` where that names the same file).
pub fn relative_to(base_file: &Path, relative: &str) -> std::path::PathBuf {
    crate::files::normalize(
        &base_file
            .parent()
            .unwrap_or_else(|| Path::new("."))
            .join(relative),
    )
}

/// Check that the file a path field names is a readable regular file; the error says what it is
/// instead (missing, a directory, a FIFO, a device, a symlink loop).
pub fn check_named_file(
    c: &Checker,
    field: &str,
    value: &Spanned<String>,
    what: &str,
    file: &Path,
) -> Result<(), InputError> {
    crate::files::check_input_file(file).map_err(|why| {
        c.error_at(
            field,
            value,
            format!("{what} file {} {why}", file.display()),
        )
    })
}
