//! Command implementations shared by the binary and the tests.

use crate::config::experiment::{load_experiment, Analysis};
use crate::error::Error;
use crate::output::{self, summary, timeseries, write_atomic};
use crate::runner;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// What `reductio run` did.
#[derive(Debug)]
pub struct RunReport {
    /// Human-readable report (peaks, checkpoints, checks, files).
    pub text: String,
    /// Whether every declared check passed (false if the run stopped before the end).
    pub all_checks_passed: bool,
    /// The process exit code: 0, 1 (a check failed), 3 (a numerical failure: the outputs up
    /// to it are written) or 5 (stopped on a declared `stop_on` limit).
    pub exit_code: i32,
    /// The failure, in words, if the run failed (exit code 3).
    pub failure: Option<String>,
    /// Files written.
    pub files: Vec<PathBuf>,
}

/// A progress bar on stderr (hidden when stderr is not a terminal).
pub fn progress_bar(total: usize, what: &str) -> indicatif::ProgressBar {
    let bar = indicatif::ProgressBar::new(total as u64);
    if let Ok(style) =
        indicatif::ProgressStyle::with_template("{msg} [{bar:40}] {pos}/{len} ({eta})")
    {
        bar.set_style(style.progress_chars("=> "));
    }
    bar.set_message(what.to_string());
    bar
}

/// Load, run and write the outputs of an experiment (`reductio run`).
pub fn run_experiment(path: &Path, out: Option<&Path>) -> Result<RunReport, Error> {
    let exp = load_experiment(path)?;
    let out_dir = out
        .map(Path::to_path_buf)
        .unwrap_or_else(|| PathBuf::from("out").join(&exp.name));
    let results = match exp.analysis {
        Analysis::Inverse => {
            let bar = progress_bar(0, "inverse dynamics");
            let r = runner::run_inverse_until_stop(&exp, |done, total| {
                bar.set_length(total as u64);
                bar.set_position(done as u64);
            })?;
            bar.finish_and_clear();
            r
        }
        Analysis::Forward => {
            let spinner = indicatif::ProgressBar::new_spinner();
            spinner.set_message("forward dynamics (DAE solve)");
            spinner.enable_steady_tick(std::time::Duration::from_millis(200));
            let r = runner::run_forward_until_stop(&exp);
            spinner.finish_and_clear();
            r?
        }
    };
    let actions = runner::summarize_actions(&exp, &results);
    // Checks need the whole path: a run that stopped early evaluates none.
    let completed = results.stop.reason == runner::StopKind::Completed;
    let checks = if completed && results.has_all_checkpoints() {
        runner::evaluate_checks(&exp, &results, &actions)
    } else {
        Vec::new()
    };
    let mut summary = summary::summarize(&exp, &results, actions, checks);
    if let Some(f) = &results.forward {
        summary.forward =
            Some(serde_json::to_value(f).map_err(|e| Error::output("summary.json", e))?);
    }

    // Render everything before writing anything.
    let csv = timeseries::render(&exp, &results)?;
    let summary_json =
        serde_json::to_vec_pretty(&summary).map_err(|e| Error::output("summary.json", e))?;
    let resolved_json = serde_json::to_vec_pretty(&summary::resolved(&exp))
        .map_err(|e| Error::output("resolved.json", e))?;

    output::ensure_dir(&out_dir)?;
    let mut files = Vec::new();
    for (name, bytes) in [
        ("timeseries.csv", &csv),
        ("summary.json", &summary_json),
        ("resolved.json", &resolved_json),
    ] {
        let p = out_dir.join(name);
        write_atomic(&p, bytes)?;
        files.push(p);
    }
    let mut text = String::new();
    let _ = writeln!(text, "{}: {} samples", exp.name, summary.samples);
    if !completed {
        let _ = writeln!(
            text,
            "  STOPPED at t = {:.9} s ({}): {}; outputs end there, checks not evaluated",
            results.stop.time_s,
            serde_json::to_value(results.stop.reason)
                .ok()
                .and_then(|v| v.as_str().map(str::to_owned))
                .unwrap_or_default(),
            results.stop.message
        );
    }
    for e in &results.events {
        let leg = e.leg.map(|l| format!(" leg {l}")).unwrap_or_default();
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
            "  action {} ({}, {:.1} {}): peak leg force {:.1} N (leg {}), peak muscle force {:.1} N ({})",
            a.action, a.label, a.amount, a.unit, a.peak_leg_force_n, a.peak_leg, a.peak_muscle_force_n, a.peak_muscle
        );
    }
    for c in &summary.checkpoints {
        let _ = writeln!(
            text,
            "  at {} (action {}, {:.1} {}): peak leg force {:.1} N (leg {}), peak muscle force {:.1} N ({})",
            c.name, c.action, c.progress, c.unit, c.peak_leg_force_n, c.peak_leg, c.peak_muscle_force_n, c.peak_muscle
        );
    }
    let l = &summary.limits;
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
    for c in &summary.checks {
        let _ = writeln!(
            text,
            "  check {}: {}: expected {}; got {}",
            if c.passed { "PASS" } else { "FAIL" },
            c.name,
            c.expected,
            c.measured
        );
    }
    if let Some(f) = &results.forward {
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
    }
    // Figures show whole actions: only for a run that reached the end of the path.
    if exp.figures && completed {
        let opts = crate::plots::FigureOptions {
            action_labels: exp.path.actions.iter().map(|a| a.label.clone()).collect(),
            muscle_names: exp
                .model
                .muscles
                .iter()
                .filter_map(|m| m.full_name.clone().map(|f| (m.name.clone(), f)))
                .collect(),
            title_prefix: String::new(),
        };
        let written =
            crate::plots::write_paper_figures(&out_dir.join("timeseries.csv"), &out_dir, &opts)
                .map_err(|e| Error::output(&out_dir, e))?;
        files.extend(written);
    }
    for f in &files {
        let _ = writeln!(text, "  wrote {}", f.display());
    }
    Ok(RunReport {
        text,
        all_checks_passed: summary.all_checks_passed,
        exit_code: results.stop.exit_code(summary.all_checks_passed),
        failure: results.stop.failed.then(|| results.stop.message.clone()),
        files,
    })
}

/// What `reductio calibrate` did.
#[derive(Debug)]
pub struct CalibrateReport {
    /// The fit.
    pub fit: crate::calibration::FitReport,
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
    let problem = crate::calibration::FitProblem {
        experiment: &exp,
        base_model: &cal.base_model,
        parameters: &cal.parameters,
        targets: &cal.targets,
        tolerance: cal.tolerance,
        max_iterations: cal.max_iterations,
    };
    let fit = crate::calibration::fit(&problem)?;

    let mut model = crate::config::calibration::apply_parameters(
        &cal.base_model,
        &cal.parameters,
        &fit.values(),
    );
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
    output::ensure_dir(&out_dir)?;
    if let Some(dir) = cal.writes.parent() {
        output::ensure_dir(dir)?;
    }
    write_atomic(&cal.writes, yaml.as_bytes())?;
    let json_path = out_dir.join("calibration.json");
    write_atomic(&json_path, &json)?;
    let mut text = fit.text();
    let files = vec![cal.writes.clone(), json_path];
    for f in &files {
        let _ = writeln!(text, "  wrote {}", f.display());
    }
    Ok(CalibrateReport { fit, text, files })
}
