//! `reductio calibrate`: fit declared muscle-parameter and robot (fixing-support offset) factors
//! to declared force targets.
//!
//! Each evaluation applies the factors to the base model (see
//! [`crate::config::calibration::apply_parameters`]), solves inverse dynamics at the experiment's
//! checkpoints (the targets are checkpoint values, so the rest of the path is not needed: two
//! samples instead of ~2000) and returns one residual `(measured - target) / target` per target.
//! The fit minimises the sum of squared residuals.
//!
//! ## Why Nelder-Mead (argmin 0.11), with a sine transform for the bounds
//!
//! - The targets are *peaks*: the largest of six leg forces and the largest of n muscle forces.
//!   When the carrier changes (another leg or muscle becomes the largest) the residual has a kink,
//!   and where a muscle is slack its derivative is exactly zero. A gradient or Gauss-Newton
//!   method would need finite-difference derivatives across those kinks; a simplex method needs
//!   only values and is robust to them.
//! - There are few parameters (1 to a handful) and an evaluation costs two inverse-dynamics
//!   samples, so Nelder-Mead's extra evaluations cost nothing that matters.
//! - argmin is maintained, pure Rust and already a dependency; its Nelder-Mead has no bounds, so
//!   each factor `p` in `[min, max]` is optimised as an unbounded `z` with
//!   `p = min + (max - min) (1 + sin z) / 2` (the transform MINUIT uses). Every point the simplex
//!   visits maps into the bounds, so bounds hold exactly, and a bound can still be reached
//!   (`sin z = ±1`).
//!
//! The fit is *reached* when every |residual| is at most the declared tolerance; the simplex stops
//! earlier than that only by its iteration cap, or when its cost spread falls below 1e-20.

use crate::config::calibration::{apply_parameters, apply_robot_parameters, Parameter};
use crate::config::experiment::{Check, Experiment};
use crate::config::model::{CalibrationRecord, FittedParameter, Model, TargetResidual};
use crate::config::robot::Robot;
use crate::error::{Error, NumericalError};
use crate::output::{self, write_atomic};
use crate::runner;
use argmin::core::{CostFunction, Executor, State};
use argmin::solver::neldermead::NelderMead;
use serde::Serialize;
use std::cell::{Cell, RefCell};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Simplex edge in the transformed coordinate `z` (rad): about a quarter of the bounded range
/// near the middle.
const INITIAL_STEP: f64 = 0.5;

/// What one fit needs.
#[derive(Debug, Clone, Copy)]
pub struct FitProblem<'a> {
    /// The experiment: robot, path, checkpoints and checks (its own model is not used).
    pub experiment: &'a Experiment,
    /// The model the factors apply to.
    pub base_model: &'a Model,
    /// The robot the robot factors apply to (`None`: the experiment's robot, no robot factor).
    pub base_robot: Option<&'a Robot>,
    /// The fitted factors.
    pub parameters: &'a [Parameter],
    /// Indices of the target checks in `experiment.checks` (value checks only).
    pub targets: &'a [usize],
    /// Largest acceptable |residual|.
    pub tolerance: f64,
    /// Iteration cap.
    pub max_iterations: u64,
}

/// The outcome of a fit (`calibration.json`).
#[derive(Debug, Clone, Serialize)]
pub struct FitReport {
    /// Experiment name.
    pub experiment: String,
    /// Base model name.
    pub base_model: String,
    /// The optimizer.
    pub optimizer: &'static str,
    /// Fitted parameters.
    pub parameters: Vec<FittedParameter>,
    /// Residuals at the fitted values.
    pub residuals: Vec<TargetResidual>,
    /// Largest |residual|.
    pub max_abs_residual: f64,
    /// The declared tolerance.
    pub tolerance: f64,
    /// Whether `max_abs_residual <= tolerance`.
    pub reached: bool,
    /// Nelder-Mead iterations.
    pub iterations: u64,
    /// Model evaluations (each: inverse dynamics at the checkpoints).
    pub evaluations: usize,
    /// Why the optimizer stopped.
    pub termination: String,
}

impl FitReport {
    /// The fitted values, in parameter order.
    pub fn values(&self) -> Vec<f64> {
        self.parameters.iter().map(|p| p.value).collect()
    }

    /// The provenance block written into the calibrated model.
    pub fn record(
        &self,
        command: String,
        experiment_file: &str,
        base_file: &str,
    ) -> CalibrationRecord {
        CalibrationRecord {
            command,
            experiment: format!("{} ({experiment_file})", self.experiment),
            base_model: format!("{} ({base_file})", self.base_model),
            parameters: self.parameters.clone(),
            residuals: self.residuals.clone(),
            reached: self.reached,
            tolerance: self.tolerance,
        }
    }

    /// A short text report.
    pub fn text(&self) -> String {
        use std::fmt::Write as _;
        let mut t = String::new();
        let _ = writeln!(
            t,
            "calibration of {} on {}: {} ({} iterations, {} evaluations, {})",
            self.base_model,
            self.experiment,
            if self.reached {
                "tolerance reached"
            } else {
                "tolerance NOT reached"
            },
            self.iterations,
            self.evaluations,
            self.termination
        );
        for p in &self.parameters {
            let _ = writeln!(
                t,
                "  parameter {} ({}, muscles: {}) = {:.5} in [{}, {}]",
                p.name, p.kind, p.muscles, p.value, p.min, p.max
            );
        }
        for r in &self.residuals {
            let _ = writeln!(
                t,
                "  target {}: {:.1} N vs {:.1} N, residual {:+.4}",
                r.check, r.measured_n, r.target_n, r.residual
            );
        }
        let _ = writeln!(
            t,
            "  max |residual| {:.2e} (tolerance {})",
            self.max_abs_residual, self.tolerance
        );
        t
    }
}

/// `[min, max]` from the unbounded coordinate.
fn to_bounded(p: &Parameter, z: f64) -> f64 {
    (p.min + (p.max - p.min) * 0.5 * (1.0 + z.sin())).clamp(p.min, p.max)
}

/// The unbounded coordinate of a value in `[min, max]`.
fn to_unbounded(p: &Parameter, v: f64) -> f64 {
    (2.0 * (v - p.min) / (p.max - p.min) - 1.0)
        .clamp(-1.0, 1.0)
        .asin()
}

/// Residuals (and measured values, N) of the targets with the factors `values` applied.
pub fn residuals(
    problem: &FitProblem,
    values: &[f64],
) -> Result<Vec<TargetResidual>, NumericalError> {
    let mut exp = problem.experiment.clone();
    exp.model = apply_parameters(problem.base_model, problem.parameters, values);
    if let Some(robot) = problem.base_robot {
        exp.robot = apply_robot_parameters(robot, problem.parameters, values);
    }
    let results = runner::run_checkpoints(&exp)?;
    Ok(problem
        .targets
        .iter()
        .filter_map(|&k| {
            let check = &exp.checks[k];
            let (measured, _) = runner::measure_value_check(&exp, &results, check)?;
            let (name, target) = match check {
                Check::PeakLegForce { name, target_n, .. }
                | Check::PeakMuscleForce { name, target_n, .. } => (name.clone(), *target_n),
                Check::DominantMuscle { .. }
                | Check::GrowthOrder { .. }
                | Check::InverseConsistency { .. }
                | Check::MaxTrackingError { .. } => return None,
            };
            Some(TargetResidual {
                check: name,
                target_n: target,
                measured_n: measured,
                residual: if target != 0.0 {
                    (measured - target) / target
                } else {
                    measured
                },
            })
        })
        .collect())
}

struct Cost<'a> {
    problem: &'a FitProblem<'a>,
    evaluations: &'a Cell<usize>,
    failure: &'a RefCell<Option<NumericalError>>,
}

impl CostFunction for Cost<'_> {
    type Param = Vec<f64>;
    type Output = f64;

    fn cost(&self, z: &Self::Param) -> Result<f64, argmin::core::Error> {
        self.evaluations.set(self.evaluations.get() + 1);
        let values: Vec<f64> = self
            .problem
            .parameters
            .iter()
            .zip(z)
            .map(|(p, &z)| to_bounded(p, z))
            .collect();
        match residuals(self.problem, &values) {
            Ok(r) => Ok(r.iter().map(|r| r.residual * r.residual).sum()),
            Err(e) => {
                let text = e.to_string();
                *self.failure.borrow_mut() = Some(e);
                Err(argmin::core::Error::msg(text))
            }
        }
    }
}

/// Fit the factors (see the module docs).
pub fn fit(problem: &FitProblem) -> Result<FitReport, Error> {
    let n = problem.parameters.len();
    let z0: Vec<f64> = problem
        .parameters
        .iter()
        .map(|p| to_unbounded(p, p.initial))
        .collect();
    let mut simplex = vec![z0.clone()];
    for i in 0..n {
        let mut z = z0.clone();
        // Step towards the middle of the range, so a start at a bound still spans it.
        z[i] += if z0[i] > 0.0 {
            -INITIAL_STEP
        } else {
            INITIAL_STEP
        };
        simplex.push(z);
    }
    let solver = NelderMead::new(simplex)
        .with_sd_tolerance(1e-20)
        .map_err(|e| optimizer_error(&e))?;
    let evaluations = Cell::new(0);
    let failure = RefCell::new(None);
    let cost = Cost {
        problem,
        evaluations: &evaluations,
        failure: &failure,
    };
    // Stop once every residual is 100 times inside the tolerance.
    let target_cost = n.max(problem.targets.len()) as f64 * (0.01 * problem.tolerance).powi(2);
    let outcome = Executor::new(cost, solver)
        .configure(|state| {
            state
                .max_iters(problem.max_iterations)
                .target_cost(target_cost)
        })
        .run();
    if let Some(e) = failure.borrow_mut().take() {
        return Err(e.into());
    }
    let outcome = outcome.map_err(|e| optimizer_error(&e))?;
    let state = outcome.state();
    let z_best = state.get_best_param().cloned().unwrap_or(z0);
    let values: Vec<f64> = problem
        .parameters
        .iter()
        .zip(&z_best)
        .map(|(p, &z)| round_significant(to_bounded(p, z), FITTED_DIGITS).clamp(p.min, p.max))
        .collect();
    // Reported (and written to the calibrated model) at REPORTED_DIGITS: the last bits of a
    // force depend on the platform's libm, the first twelve digits do not.
    let residuals: Vec<TargetResidual> = residuals(problem, &values)?
        .into_iter()
        .map(|r| TargetResidual {
            measured_n: round_significant(r.measured_n, REPORTED_DIGITS),
            residual: round_significant(r.residual, REPORTED_DIGITS),
            ..r
        })
        .collect();
    let max_abs_residual = residuals
        .iter()
        .map(|r| r.residual.abs())
        .fold(0.0, f64::max);
    Ok(FitReport {
        experiment: problem.experiment.name.clone(),
        base_model: problem.base_model.name.clone(),
        optimizer: "Nelder-Mead (argmin 0.11), bounds by p = min + (max - min)(1 + sin z)/2",
        parameters: problem
            .parameters
            .iter()
            .zip(&values)
            .map(|(p, &value)| FittedParameter {
                name: p.name.clone(),
                kind: p.kind.name().to_string(),
                muscles: p.scope(),
                value,
                min: p.min,
                max: p.max,
            })
            .collect(),
        max_abs_residual,
        tolerance: problem.tolerance,
        reached: max_abs_residual <= problem.tolerance,
        residuals,
        iterations: state.get_iter(),
        evaluations: evaluations.get(),
        termination: state.get_termination_status().to_string(),
    })
}

/// Significant digits of a fitted value. The fit stops when every residual is 100 times inside
/// its tolerance; rounding the optimum to 7 digits moves a residual by far less than that, and
/// makes the calibrated model the same bytes on every machine (the optimizer's last digits
/// follow the platform's floating-point library).
const FITTED_DIGITS: usize = 7;

/// Significant digits of the reported residuals and measured values.
const REPORTED_DIGITS: usize = 12;

/// `x` rounded to `digits` significant decimal digits (printed as the shortest round-trip
/// decimal, that is at most `digits` digits).
fn round_significant(x: f64, digits: usize) -> f64 {
    // Through the decimal text, so the result is the f64 nearest the rounded decimal.
    format!("{:.*e}", digits.saturating_sub(1), x)
        .parse()
        .unwrap_or(x)
}

fn optimizer_error(e: &dyn std::fmt::Display) -> Error {
    Error::Numerical(NumericalError::Optimizer(e.to_string()))
}

/// What `reductio calibrate` did.
#[derive(Debug)]
pub struct CalibrateReport {
    /// The fit.
    pub fit: FitReport,
    /// Human-readable report.
    pub text: String,
    /// Files written: the calibrated model, then `calibration.json`.
    pub files: Vec<PathBuf>,
}

/// Fit an experiment's `calibration:` section and write the calibrated model (at the section's
/// `writes` path) and `calibration.json` (in `out`, default `out/<experiment name>`).
pub fn calibrate_experiment(path: &Path, out: Option<&Path>) -> Result<CalibrateReport, Error> {
    let exp = crate::config::experiment::load_experiment_for_calibration(path)?;
    let cal = exp.calibration.clone().ok_or_else(|| {
        Error::Input(crate::error::InputError {
            file: path.to_path_buf(),
            field: "calibration".into(),
            location: None,
            message: "the experiment declares no calibration section".into(),
        })
    })?;
    let problem = FitProblem {
        experiment: &exp,
        base_model: &cal.base_model,
        base_robot: cal.robot.as_ref().map(|r| &r.base_robot),
        parameters: &cal.parameters,
        targets: &cal.targets,
        tolerance: cal.tolerance,
        max_iterations: cal.max_iterations,
    };
    let fit = fit(&problem)?;

    let mut model = apply_parameters(&cal.base_model, &cal.parameters, &fit.values());
    let display = |p: &Path| p.display().to_string();
    model.name = format!("{}-calibrated", cal.base_model.name);
    model.calibration = Some(fit.record(
        format!("reductio calibrate {}", display(path)),
        &display(path),
        &display(&cal.base_model_file),
    ));
    let mut header = format!(
        "GENERATED by `reductio calibrate {}`: do not edit; change the experiment's calibration\n\
         section or the base model and run the command again.\n\
         Base model: {}. Experiment: {}.\n",
        display(path),
        display(&cal.base_model_file),
        exp.name
    );
    for p in &fit.parameters {
        let _ = writeln!(
            header,
            "{} ({}, muscles: {}) = {:.5}, bounds [{}, {}]",
            p.name, p.kind, p.muscles, p.value, p.min, p.max
        );
    }
    for r in &fit.residuals {
        let _ = writeln!(header, "target '{}': residual {:+.5}", r.check, r.residual);
    }
    let yaml = model
        .to_yaml(&header)
        .map_err(|e| Error::output(&cal.writes, e))?;
    let json = serde_json::to_vec_pretty(&fit).map_err(|e| Error::output("calibration.json", e))?;

    let out_dir = out
        .map(Path::to_path_buf)
        .unwrap_or_else(|| PathBuf::from("out").join(&exp.name));
    let json_path = out_dir.join("calibration.json");
    output::refuse_overwrite(std::slice::from_ref(&json_path), &exp.input_files())?;
    output::ensure_dir(&out_dir)?;
    if let Some(dir) = cal.writes.parent() {
        output::ensure_dir(dir)?;
    }
    let robot_yaml = match &cal.robot {
        None => None,
        Some(rc) => {
            let mut robot = apply_robot_parameters(&rc.base_robot, &cal.parameters, &fit.values());
            robot.name = format!("{}-calibrated", rc.base_robot.name);
            robot.source = format!(
                "{} Fixing-support offset fitted by `reductio calibrate {}` (base robot {}).",
                rc.base_robot.source,
                display(path),
                display(&rc.base_robot_file)
            );
            let record = fit.record(
                format!("reductio calibrate {}", display(path)),
                &display(path),
                &display(&cal.base_model_file),
            );
            let robot_header = header.replace(
                &format!("Base model: {}.", display(&cal.base_model_file)),
                &format!(
                    "Base robot: {} (joints below in its robot frame S, unchanged; only \
                     fixing_support.offset_mm is fitted).",
                    display(&rc.base_robot_file)
                ),
            );
            let text = robot
                .to_yaml(
                    &robot_header,
                    &format!(
                        "{} with the fixing-support offset fitted by reductio calibrate",
                        rc.base_robot.name
                    ),
                    Some(&record),
                )
                .map_err(|e| Error::output(&rc.writes, e))?;
            Some((rc.writes.clone(), text))
        }
    };
    write_atomic(&cal.writes, yaml.as_bytes())?;
    let mut files = vec![cal.writes.clone()];
    if let Some((file, text)) = &robot_yaml {
        if let Some(dir) = file.parent() {
            output::ensure_dir(dir)?;
        }
        write_atomic(file, text.as_bytes())?;
        files.push(file.clone());
    }
    write_atomic(&json_path, &json)?;
    let mut text = fit.text();
    files.push(json_path);
    for f in &files {
        let _ = writeln!(text, "  wrote {}", f.display());
    }
    Ok(CalibrateReport { fit, text, files })
}
