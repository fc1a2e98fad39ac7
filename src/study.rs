//! The study layer: the library's entry point. Load an experiment, run it (inverse or forward
//! dynamics, as it declares), and write its outputs:
//!
//! ```no_run
//! use reductio::prelude::*;
//!
//! let results = Experiment::load("experiments/paper-table1.yaml")?.run()?;
//! println!("{}", results.text());
//! results.write("out/paper-table1")?;
//! # Ok::<(), reductio::Error>(())
//! ```
//!
//! [`RunResults`] holds the samples, the per-action summary and the checks; it writes
//! `timeseries.csv`, `summary.json`, `resolved.json` and (unless the experiment turns them off)
//! Figures 4-7, drawn from the written CSV. The command line (`reductio run`), the report and
//! the examples call this and nothing below it.

use crate::config::experiment::{self, Analysis, Experiment};
use crate::error::Error;
use crate::output::summary::{self, Summary};
use crate::output::{self, timeseries, write_atomic};
use crate::runner::{self, CheckOutcome, RunStop, SampleSeries};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

impl Experiment {
    /// Read an experiment file and the robot and model files it names; check and resolve all
    /// three (SI units).
    ///
    /// ```
    /// let exp = reductio::Experiment::load("experiments/stretch-inverse.yaml")?;
    /// assert_eq!(exp.name, "stretch-inverse");
    /// # Ok::<(), reductio::Error>(())
    /// ```
    ///
    /// # Errors
    /// [`Error::Input`], naming the file, the field and the line.
    pub fn load(path: impl AsRef<Path>) -> Result<Experiment, Error> {
        Ok(experiment::load_experiment(path.as_ref())?)
    }

    /// Run the experiment's analysis (inverse or forward dynamics), summarise it and evaluate
    /// its checks.
    ///
    /// ```
    /// use reductio::prelude::*;
    ///
    /// let results = Experiment::load("experiments/stretch-inverse.yaml")?.run()?;
    /// assert_eq!(results.summary.samples, results.series.samples.len());
    /// assert!(results.all_checks_passed());
    /// # Ok::<(), reductio::Error>(())
    /// ```
    ///
    /// # Errors
    /// [`Error::Usage`] for an analysis the model cannot run (differential muscle states under
    /// inverse analysis), [`Error::Numerical`] for a failure along the path.
    pub fn run(&self) -> Result<RunResults, Error> {
        self.run_with_progress(|_, _| {})
    }

    /// [`Experiment::run`], calling `progress` with (done, total) samples: along the path of an
    /// inverse run, and as the solver of a forward run passes them (its error estimate, a
    /// second solve, reports nothing).
    ///
    /// # Errors
    /// As [`Experiment::run`].
    pub fn run_with_progress(
        &self,
        progress: impl FnMut(usize, usize),
    ) -> Result<RunResults, Error> {
        let series = match self.analysis {
            Analysis::Inverse => runner::run_inverse(self, progress)?,
            Analysis::Forward => {
                runner::run_forward_until_stop_with_progress(self, progress)?.into_result()?
            }
        };
        RunResults::new(self, series)
    }

    /// [`Experiment::run_with_progress`], but a numerical failure along the path (a leg out of
    /// stroke, a singular pose, a solver failure) does not discard what was computed: the
    /// results hold the samples up to it, and [`RunResults::stop`] says why, when and (forward)
    /// with which solver statistics the run ended. A crossing of a limit listed in `stop_on`
    /// ends the run the same way, not as a failure. `reductio run` runs this, writes the
    /// outputs and exits with [`RunResults::exit_code`].
    ///
    /// ```
    /// use reductio::prelude::*;
    ///
    /// let results = Experiment::load("experiments/stretch-inverse.yaml")?.run_until_stop(|_, _| {})?;
    /// assert!(results.series.completed() && !results.stop().failed);
    /// assert_eq!(results.exit_code(), 0);
    /// # Ok::<(), reductio::Error>(())
    /// ```
    ///
    /// # Errors
    /// Only what stops the run before its first sample: [`Error::Usage`] as in
    /// [`Experiment::run`], no equilibrium or inverse dynamics at t = 0 (forward), invalid
    /// solver options.
    pub fn run_until_stop(&self, progress: impl FnMut(usize, usize)) -> Result<RunResults, Error> {
        let series = match self.analysis {
            Analysis::Inverse => runner::run_inverse_until_stop(self, progress)?,
            Analysis::Forward => runner::run_forward_until_stop_with_progress(self, progress)?,
        };
        RunResults::new(self, series)
    }
}

/// What a run computed: the samples, the summary (per action, per checkpoint, the checks, the
/// robot limits) and the experiment that produced them (for the outputs' column names and
/// `resolved.json`).
#[derive(Debug, Clone)]
pub struct RunResults {
    /// The experiment that was run.
    pub experiment: Experiment,
    /// The samples in time order.
    pub series: SampleSeries,
    /// The contents of `summary.json`.
    pub summary: Summary,
}

impl RunResults {
    /// Summarise `series`, a run of `exp`, and evaluate the experiment's checks (only for a
    /// run that reached the end of the path: the checks need the whole path).
    ///
    /// # Errors
    /// [`Error::Output`] if the forward report cannot be serialised.
    pub fn new(exp: &Experiment, series: SampleSeries) -> Result<Self, Error> {
        let actions = runner::summarize_actions(exp, &series);
        let checks = if series.completed() && series.has_all_checkpoints() {
            runner::evaluate_checks(exp, &series, &actions)
        } else {
            Vec::new()
        };
        let mut summary = summary::summarize(exp, &series, actions, checks);
        if let Some(f) = &series.forward {
            summary.forward =
                Some(serde_json::to_value(f).map_err(|e| Error::output("summary.json", e))?);
        }
        Ok(Self {
            experiment: exp.clone(),
            series,
            summary,
        })
    }

    /// The declared checks, evaluated.
    pub fn checks(&self) -> &[CheckOutcome] {
        &self.summary.checks
    }

    /// Whether the run reached the end of the path and every declared check passed
    /// (`reductio run` exits 1 when it completed and a check failed).
    pub fn all_checks_passed(&self) -> bool {
        self.summary.all_checks_passed
    }

    /// How the run ended (`summary.json`'s `stop`).
    pub fn stop(&self) -> &RunStop {
        &self.series.stop
    }

    /// The exit code of `reductio run` for these results: 3 if the run failed part-way, 5 if it
    /// stopped on a limit listed in `stop_on`, else 0 (every check passed) or 1.
    pub fn exit_code(&self) -> i32 {
        self.series.stop.exit_code(self.all_checks_passed())
    }

    /// Write `timeseries.csv`, `summary.json`, `resolved.json` and, when the experiment asks
    /// for them, Figures 4-7 (from the written CSV) into `dir` (created if missing). Every file
    /// is rendered before the first is written, and each is written atomically. A run that
    /// stopped early writes its samples up to the stop and a `summary.json` whose `stop` says
    /// why, and no figures.
    ///
    /// ```
    /// use reductio::prelude::*;
    ///
    /// let dir = tempfile::tempdir()?;
    /// let files = Experiment::load("experiments/stretch-inverse.yaml")?.run()?.write(dir.path())?;
    /// assert!(files.iter().any(|f| f.ends_with("summary.json")));
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    ///
    /// # Errors
    /// [`Error::Output`] when a file cannot be written, [`Error::Plot`] when a figure fails.
    /// Refuses (before writing anything) when one of the files it may write is an input of the
    /// experiment (see [`output::refuse_overwrite`]).
    pub fn write(&self, dir: impl AsRef<Path>) -> Result<Vec<PathBuf>, Error> {
        let dir = dir.as_ref();
        let exp = &self.experiment;
        let outputs: Vec<PathBuf> = RUN_OUTPUTS.iter().map(|f| dir.join(f)).collect();
        output::refuse_overwrite(&outputs, &exp.input_files())?;
        let csv = timeseries::render(exp, &self.series)?;
        let summary_json = self
            .summary
            .to_json(exp.robot.joint_kind())
            .map_err(|e| Error::output("summary.json", e))?;
        let resolved_json = serde_json::to_vec_pretty(&summary::resolved(exp))
            .map_err(|e| Error::output("resolved.json", e))?;
        output::ensure_dir(dir)?;
        let mut files = Vec::new();
        for (name, bytes) in [
            ("timeseries.csv", &csv),
            ("summary.json", &summary_json),
            ("resolved.json", &resolved_json),
        ] {
            let p = dir.join(name);
            write_atomic(&p, bytes)?;
            files.push(p);
        }
        // Figures show whole actions: only for a run that reached the end of the path.
        if exp.figures && self.series.completed() {
            files.extend(crate::plots::write_paper_figures(
                &dir.join("timeseries.csv"),
                dir,
                &figure_options(exp),
            )?);
            files.extend(crate::plots::write_setup_figure(
                &setup_scene(exp, &self.series),
                &dir.join("setup"),
            )?);
        }
        Ok(files)
    }

    /// The terminal report of `reductio run`: peaks per action and checkpoint, robot limits,
    /// checks and (forward) solver statistics, one line each.
    pub fn text(&self) -> String {
        let summary = &self.summary;
        let mut text = String::new();
        let _ = writeln!(
            text,
            "{}: {} samples",
            self.experiment.name, summary.samples
        );
        let stop = &self.series.stop;
        if !self.series.completed() {
            let _ = writeln!(
                text,
                "  STOPPED at t = {:.9} s ({}): {}; outputs end there, checks not evaluated",
                stop.time_s,
                stop.reason.name(),
                stop.message
            );
        }
        let kind = self.experiment.robot.joint_kind();
        let (noun, effort, unit) = (kind.noun(), kind.effort(), kind.effort_unit());
        for e in &self.series.events {
            let leg = e
                .actuator()
                .map(|l| format!(" {noun} {l}"))
                .unwrap_or_default();
            let _ = writeln!(
                text,
                "  safety event: {}{leg} {} {} {} crossed at t = {:.9} s (value {:.6} {}){}",
                e.limit.name(),
                e.side,
                e.bound,
                e.unit,
                e.time_s,
                e.value,
                e.unit,
                if e.stopped_run { ", run stopped" } else { "" }
            );
        }
        for a in &summary.actions {
            let _ = writeln!(
                text,
                "  action {} ({}, {:.1} {}): peak {noun} {effort} {:.1} {unit} ({noun} {}), peak muscle force {:.1} N ({})",
                a.action, a.label, a.amount, a.unit, a.peak_leg_force_n, a.peak_leg, a.peak_muscle_force_n, a.peak_muscle
            );
        }
        for c in &summary.checkpoints {
            let _ = writeln!(
                text,
                "  at {} (action {}, {:.1} {}): peak {noun} {effort} {:.1} {unit} ({noun} {}), peak muscle force {:.1} N ({})",
                c.name, c.action, c.progress, c.unit, c.peak_leg_force_n, c.peak_leg, c.peak_muscle_force_n, c.peak_muscle
            );
        }
        match &summary.limits {
            crate::output::summary::LimitsReport::Legs(l) => {
                let _ = writeln!(
                    text,
                    "  limits: max leg force {:.1} N of {:.0} N{}; legs {:.1}-{:.1} mm in stroke {:.0}-{:.0} mm; max Jacobian condition {:.1}",
                    l.max_leg_force_n,
                    l.leg_force_limit_n,
                    if l.leg_force_limit_exceeded { " (EXCEEDED)" } else { "" },
                    l.leg_length_range_mm[0],
                    l.leg_length_range_mm[1],
                    l.stroke_mm[0],
                    l.stroke_mm[1],
                    l.max_jacobian_condition
                );
            }
            crate::output::summary::LimitsReport::Joints(j) => {
                let joints: Vec<String> = (0..j.peak_joint_torques_n_m.len())
                    .map(|i| {
                        let [lo, hi] = j.joint_angle_range_deg[i];
                        let [min, max] = j.joint_limits_deg[i];
                        let limit = j.joint_torque_limits_n_m[i].map_or_else(
                            || "(no limit declared)".to_string(),
                            |t| format!("of {t:.0} N m"),
                        );
                        // Rounded first, so that -0.04 prints as 0.0, not -0.0.
                        let tenth = |x: f64| (x * 10.0).round() / 10.0 + 0.0;
                        format!(
                            "joint {} from {:.1} to {:.1} deg in [{:.0}, {:.0}] deg, peak {:.1} N m {limit}",
                            i + 1,
                            tenth(lo),
                            tenth(hi),
                            min,
                            max,
                            j.peak_joint_torques_n_m[i]
                        )
                    })
                    .collect();
                let _ = writeln!(
                    text,
                    "  limits: max joint torque {:.1} N m{}; {}; max Jacobian condition {:.1}",
                    j.max_joint_torque_n_m,
                    if j.joint_torque_limit_exceeded {
                        " (EXCEEDED)"
                    } else {
                        ""
                    },
                    joints.join("; "),
                    j.max_jacobian_condition
                );
            }
        }
        // Which values were fitted: the targets named in the calibration record of the model
        // the experiment runs (written by `reductio calibrate`); every other check is predicted.
        let exp = &self.experiment;
        let fitted: Vec<&str> = exp
            .model
            .calibration
            .as_ref()
            .map(|rec| rec.residuals.iter().map(|r| r.check.as_str()).collect())
            .unwrap_or_default();
        if let Some(record) = &exp.model.calibration {
            // A robot parameter was written into the robot file of that calibration; it is in
            // effect only if this experiment runs that robot (the one carrying the same record).
            let robot_fitted_here = exp.robot.calibration.as_ref() == Some(record);
            let params = record
                .parameters
                .iter()
                .map(|p| {
                    let robot_kind = crate::config::calibration::ParameterKind::SupportOffsetFactor;
                    let note = if p.kind == robot_kind.name() && !robot_fitted_here {
                        format!(
                            " (not in effect: fitted into the robot of that calibration; this \
                             experiment's robot '{}' is another)",
                            exp.robot.name
                        )
                    } else {
                        String::new()
                    };
                    format!(
                        "{} ({}, {}) = {:.5}{note}",
                        p.name, p.kind, p.muscles, p.value
                    )
                })
                .collect::<Vec<_>>()
                .join(", ");
            let _ = writeln!(
                text,
                "  fitted ({} parameters, by `{}`): {params}",
                record.parameters.len(),
                record.command
            );
        }
        if let Some(s) = &exp.robot.fixing_support {
            let _ = writeln!(
                text,
                "  fixing support: offset ({:.1}, {:.1}, {:.1}) mm, |offset| {:.1} mm",
                s.offset_m[0] * 1e3,
                s.offset_m[1] * 1e3,
                s.offset_m[2] * 1e3,
                nalgebra::Vector3::from(s.offset_m).norm() * 1e3
            );
        }
        if exp.figures && !self.series.completed() {
            let _ = writeln!(
                text,
                "  figures: none (the run stopped before the path's end)"
            );
        } else if exp.figures {
            let kinds: Vec<_> = exp.path.actions.iter().map(|a| a.motion.kind()).collect();
            let skipped = crate::plots::skipped_figures(&kinds, !exp.model.muscles.is_empty());
            if !skipped.is_empty() {
                let _ = writeln!(text, "  figures skipped: {}", skipped.join(", "));
            }
        }
        for c in &summary.checks {
            let role = if fitted.contains(&c.name.as_str()) {
                "fitted"
            } else {
                "predicted"
            };
            let _ = writeln!(
                text,
                "  check {} [{role}]: {}: expected {}; got {}",
                if c.passed { "PASS" } else { "FAIL" },
                c.name,
                c.expected,
                c.measured
            );
        }
        if let Some(f) = &self.series.forward {
            let _ = writeln!(
                text,
                "  forward ({}, {}): {} steps, {} rhs, {} Jacobians, {} LU, {:.1} ms; tracking {:.4} mm / {:.4} deg / legs {:.4} mm; forward vs inverse leg forces {:.2e}{}",
                f.drive,
                f.method,
                f.stats.steps,
                f.stats.rhs_evals,
                f.stats.jacobian_evals,
                f.stats.lu_factorizations,
                f.stats.wall_time_s * 1e3,
                f.max_position_error_mm,
                f.max_orientation_error_deg,
                f.max_leg_length_error_mm,
                f.inverse_consistency_rel,
                match f.first_saturation_s {
                    Some(t) => format!("; servo SATURATED from t = {t:.3} s ({} samples)", f.saturated_samples),
                    None => String::new(),
                }
            );
            let d = &f.diagnostics;
            let _ = writeln!(
                text,
                "  accuracy over {} samples: leg length error {:.3e} mm (t = {:.3} s), position error {:.3e} mm (t = {:.3} s), forward vs inverse leg forces {:.3e} N (t = {:.3} s)",
                d.samples,
                d.leg_length_error_mm.max,
                d.leg_length_error_mm.at_s,
                d.position_error_mm.max,
                d.position_error_mm.at_s,
                d.leg_force_difference_n.max,
                d.leg_force_difference_n.at_s,
            );
            if let Some(e) = &f.error_estimate {
                match (
                    e.estimated_error_rel,
                    e.leg_force_error_rel,
                    e.muscle_force_error_rel,
                ) {
                    (Some(eps), Some(leg), Some(muscle)) => {
                        let _ = writeln!(
                            text,
                            "  error estimate (rerun at rtol {:.1e}): {eps:.3e} (leg forces {leg:.3e}, muscle forces {muscle:.3e}, pose {:.3e} mm)",
                            e.reference_rtol,
                            e.position_error_mm.map_or(f64::NAN, |p| p.max),
                        );
                    }
                    _ => {
                        let _ =
                            writeln!(text, "  error estimate {}: {}", e.status.name(), e.reason);
                    }
                }
                if let Some(w) = &e.warning {
                    let _ = writeln!(text, "  WARNING: {w}");
                }
            }
        }
        text
    }
}

/// The set-up figure's scene: the robot, the muscles, and the poses of the first sample and of
/// every checkpoint.
fn setup_scene(exp: &Experiment, series: &SampleSeries) -> crate::plots::SetupScene {
    let mut poses = vec![(
        "start pose".to_string(),
        series.samples.first().map_or(exp.path.start, |s| s.pose),
    )];
    for (cp, &k) in exp.checkpoints.iter().zip(&series.checkpoint_samples) {
        if let Some(s) = series.samples.get(k) {
            poses.push((cp.name.clone(), s.pose));
        }
    }
    crate::plots::SetupScene {
        robot: exp.robot.name.clone(),
        geometry: match &exp.robot.actuation {
            crate::mechanics::actuator::Actuation::Stewart(p) => {
                crate::plots::SceneRobot::Legs(Box::new(p.geometry.clone()))
            }
            crate::mechanics::actuator::Actuation::Serial(arm) => {
                crate::plots::SceneRobot::Arm(Box::new(arm.clone()))
            }
        },
        has_support: exp.robot.fixing_support.is_some(),
        muscles: exp
            .model
            .muscles
            .iter()
            .map(|m| {
                let points = match &m.wrapped_path {
                    Some(w) => w
                        .points
                        .iter()
                        .map(|p| {
                            (
                                p.frame == crate::config::wrap::FrameSpec::A,
                                nalgebra::Vector3::from(p.location_m),
                            )
                        })
                        .collect(),
                    None => vec![
                        (false, nalgebra::Vector3::from(m.proximal_in_b_m)),
                        (true, nalgebra::Vector3::from(m.distal_in_a_m)),
                    ],
                };
                crate::plots::SetupMuscle {
                    name: m.name.clone(),
                    points,
                }
            })
            .collect(),
        poses,
    }
}

/// The paper figures' labels from the experiment: action labels and muscles' full names.
fn figure_options(exp: &Experiment) -> crate::plots::FigureOptions {
    crate::plots::FigureOptions {
        action_labels: exp.path.actions.iter().map(|a| a.label.clone()).collect(),
        muscle_names: exp
            .model
            .muscles
            .iter()
            .filter_map(|m| m.full_name.clone().map(|f| (m.name.clone(), f)))
            .collect(),
        title_prefix: String::new(),
    }
}

/// Every file [`RunResults::write`] may write in its folder.
pub const RUN_OUTPUTS: [&str; 11] = [
    "timeseries.csv",
    "summary.json",
    "resolved.json",
    "fig4.svg",
    "fig4.png",
    "fig5.svg",
    "fig5.png",
    "fig6.svg",
    "fig6.png",
    "fig7.svg",
    "fig7.png",
];
