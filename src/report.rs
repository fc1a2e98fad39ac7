//! `reductio report EXPERIMENT --out paper`: the reproduction report `README.md`.
//!
//! Runs the experiment once, with its own analysis (its outputs go to `<out>/run/`), then writes
//! `<out>/README.md`: the model and its assumptions, the departures from the paper, the
//! experiment's declared targets against reproduced values, the declared checks, the measured
//! literature loads against the model, a table of exact local sensitivities (elasticities of the
//! checkpoint peaks with respect to parameter groups, [`crate::sensitivity`], with a
//! central-difference column), and Figures 4-7 (copied from the run directory by
//! [`collect_figures`] when the run has written them there).
//!
//! The literature comparison is taken at the experiment's last declared checkpoint (the end of
//! the stretch in `experiments/paper-table1.yaml`); the sensitivities at every checkpoint, by
//! inverse dynamics there ([`runner::run_checkpoints`]), or for a forward experiment by the
//! forward sensitivity equations through the DAE solve ([`sensitivity::forward::table`]).

use crate::config::experiment::{Check, Experiment};
use crate::config::model::Model;
use crate::error::Error;
use crate::output::{ensure_dir, write_atomic};
use crate::runner::{self, SampleSeries};
use crate::sensitivity;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Gosling, Westphal et al. (J Orthop Res, doi 10.1002/jor.20045): largest intraoperative axial
/// (distraction) force on the distal femoral fragment (N).
pub const GOSLING_AXIAL_N: f64 = 396.0;
/// Same study: largest resultant force (N).
pub const GOSLING_RESULTANT_N: f64 = 411.0;
/// Graham et al. 2008 (doi 10.1002/jor.20611): 893 N of hip traction at 60 mm, a secant
/// stiffness of about 15 N/mm.
pub const GRAHAM_STIFFNESS_N_PER_MM: f64 = 15.0;

/// The figures the plotting module writes into a run directory.
pub const FIGURES: [&str; 5] = ["fig4", "fig5", "fig6", "fig7", "setup"];

/// What `reductio report` wrote.
#[derive(Debug)]
pub struct ReportOutcome {
    /// Files written (README.md first).
    pub files: Vec<PathBuf>,
    /// Figures that were not found in the run directory.
    pub missing_figures: Vec<String>,
}

/// Copy `fig4..fig7` (`.png` and `.svg`) from a run's output directory `run_dir` into `out_dir`.
/// Returns the copied files and the figure names of which neither format was found.
///
/// This is the integration point with the plotting module: once `reductio run` writes the figures
/// into its output directory, the report picks them up here.
pub fn collect_figures(
    run_dir: &Path,
    out_dir: &Path,
) -> Result<(Vec<PathBuf>, Vec<String>), Error> {
    let mut copied = Vec::new();
    let mut missing = Vec::new();
    for fig in FIGURES {
        let mut found = false;
        for ext in ["png", "svg"] {
            let from = run_dir.join(format!("{fig}.{ext}"));
            if from.is_file() {
                let to = out_dir.join(format!("{fig}.{ext}"));
                let bytes = std::fs::read(&from).map_err(|e| Error::output(&from, e))?;
                write_atomic(&to, &bytes)?;
                copied.push(to);
                found = true;
            }
        }
        if !found {
            missing.push(fig.to_string());
        }
    }
    Ok((copied, missing))
}

/// One-at-a-time perturbations: name, what is scaled, and the function that scales it.
type Perturb = fn(&mut Experiment, f64);

fn perturbations() -> Vec<(&'static str, &'static str, Perturb)> {
    fn muscles(e: &mut Experiment, f: impl Fn(&mut crate::config::model::ResolvedMuscle)) {
        e.model.muscles.iter_mut().for_each(f);
    }
    vec![
        ("F0", "every muscle's max isometric force", |e, s| {
            muscles(e, |m| m.parameters.max_isometric_force_n *= s)
        }),
        ("L0", "every muscle's optimal fibre length", |e, s| {
            muscles(e, |m| m.parameters.optimal_fibre_length_m *= s)
        }),
        ("L_ts", "every muscle's tendon slack length", |e, s| {
            muscles(e, |m| m.parameters.tendon_slack_length_m *= s)
        }),
        ("pennation", "every muscle's pennation angle α0", |e, s| {
            muscles(e, |m| m.parameters.pennation_angle_rad *= s)
        }),
        (
            "load points",
            "the transverse (Y, Z) coordinates of every load point, i.e. the moment arms about the bone axis",
            |e, s| {
                muscles(e, |m| {
                    m.map_points(|p| {
                        p[1] *= s;
                        p[2] *= s;
                    })
                })
            },
        ),
        (
            "robot radii",
            "the radial (Y, Z) coordinates of every base and platform joint",
            |e, s| {
                // A Stewart platform's joints (a serial arm has no radii: unchanged).
                if let crate::mechanics::actuator::Actuation::Stewart(p) = &mut e.robot.actuation {
                    let g = &mut p.geometry;
                    for j in g.base.iter_mut().chain(g.platform.iter_mut()) {
                        j.y *= s;
                        j.z *= s;
                    }
                }
            },
        ),
    ]
}

/// The direction of a group of [`perturbations`] at scale 1: the derivative of the constants
/// with respect to the scale `s` (each scaled constant's own value).
fn group_direction(exp: &Experiment, group: &str) -> sensitivity::Direction {
    let mut dir = sensitivity::Direction::zero(exp);
    let transverse = |p: [f64; 3]| nalgebra::Vector3::new(0.0, p[1], p[2]);
    for (m, d) in exp.model.muscles.iter().zip(&mut dir.muscles) {
        let c = &m.parameters;
        match group {
            "F0" => d.constants[0] = c.max_isometric_force_n,
            "L0" => d.constants[1] = c.optimal_fibre_length_m,
            "L_ts" => d.constants[2] = c.tendon_slack_length_m,
            "pennation" => d.constants[3] = c.pennation_angle_rad,
            "load points" => {
                d.proximal = transverse(m.proximal_in_b_m);
                d.distal = transverse(m.distal_in_a_m);
            }
            _ => {}
        }
    }
    if let (true, Some(p)) = (group == "robot radii", exp.robot.stewart()) {
        let g = &p.geometry;
        for i in 0..6 {
            dir.base[i] = nalgebra::Vector3::new(0.0, g.base[i].y, g.base[i].z);
            dir.platform[i] = nalgebra::Vector3::new(0.0, g.platform[i].y, g.platform[i].z);
        }
    }
    dir
}

fn rel(a: f64, b: f64) -> f64 {
    if b != 0.0 {
        (a - b) / b
    } else {
        0.0
    }
}

fn pct(x: f64) -> String {
    format!("{:+.1}%", 100.0 * x)
}

fn short(name: &str) -> &str {
    name.trim_end_matches("_r")
}

/// Write the report for the experiment at `path` into `out_dir`, with the experiments at
/// `variants` side by side (each run into `<out>/run-<name>/`, its set-up figure copied as
/// `setup-<name>.png`).
pub fn write_report(
    path: &Path,
    out_dir: &Path,
    variants: &[PathBuf],
) -> Result<ReportOutcome, Error> {
    let exp = Experiment::load(path)?;
    let mut outputs = vec![out_dir.join("README.md")];
    for fig in FIGURES {
        for ext in ["png", "svg"] {
            outputs.push(out_dir.join(format!("{fig}.{ext}")));
        }
    }
    crate::output::refuse_overwrite(&outputs, &exp.input_files())?;
    let run_dir = out_dir.join("run");
    let run = exp.run()?;
    let run_files = run.write(&run_dir)?;
    let results = &run.series;
    let actions = &run.summary.actions;
    let checks = &run.summary.checks;
    ensure_dir(out_dir)?;
    let (figures, missing_figures) = collect_figures(&run_dir, out_dir)?;

    let key_checkpoint = exp.checkpoints.len().checked_sub(1);
    let mut md = String::new();
    let mut cmd = format!(
        "cargo run --release -- report {} --out {}",
        path.display(),
        out_dir.display()
    );
    for v in variants {
        let _ = write!(cmd, " --variant {}", v.display());
    }
    let _ = writeln!(
        md,
        "# Reproduction of Li et al. 2015 (robot-assisted femoral shaft fracture reduction)\n\n\
         GENERATED by `{cmd}` from `{}`; do not edit by hand.\n\
         Reference: Li C, Wang T, Hu L, Zhang L, Zhao Y, Du H, Wang L, Tang P. Robot-musculoskeletal\n\
         dynamic biomechanical model in robot-assisted diaphyseal fracture reduction. Bio-Medical\n\
         Materials and Engineering 2015, S365-S374, doi 10.3233/BME-151324.\n\n\
         Run outputs (timeseries.csv, summary.json, resolved.json, setup and Figs. 4-7) are in `run/`.\n\
         Notes on this reproduction and its conclusions: [reproduction-notes.md](reproduction-notes.md).\n\
         The first attempt's muscle-set study (gait2392, coaxial ring) is in\n\
         [muscle-set-study.md](muscle-set-study.md), regenerated by\n\
         `cargo run --release --example muscle_set_study -- experiments/paper-table1-gait2392.yaml models/femur-lower-middle-12.yaml paper`.\n",
        path.display()
    );
    write_model_section(&mut md, &exp);
    write_departures(&mut md, &exp);
    write_comparison(&mut md, &exp, results, actions, checks);
    let mut variant_files = Vec::new();
    if let Some(cp) = key_checkpoint {
        write_literature(&mut md, &exp, results, cp);
        write_variants(
            &mut md,
            out_dir,
            &exp,
            checks,
            results,
            cp,
            variants,
            &mut variant_files,
        )?;
    }
    write_feasibility(&mut md, out_dir);
    if !missing_figures.iter().any(|m| m == "setup") {
        let _ = writeln!(
            md,
            "\n## Set-up\n\n`{}` at the start pose and the checkpoints (three orthographic views):\n\n![setup](setup.png)",
            exp.robot.name
        );
    }
    if !exp.checkpoints.is_empty() {
        write_sensitivity(&mut md, &exp)?;
    }
    let _ = writeln!(md, "\n## Figures 4-7\n");
    let paper_says = [
        ("fig4", "Fig. 4 (rod forces, translations): stretch raises the rod forces fastest, to about 200 N at 10 mm and 600 N at 20 mm; translation normal to the axis changes them slowly."),
        ("fig5", "Fig. 5 (rod forces, rotations): rotation normal to the axis in between; rotation about the axis slowest."),
        ("fig6", "Fig. 6 (muscle forces, translations): biceps femoris short head largest at stretch (about 80 N at 10 mm, 230 N at 20 mm); long head largest during translation."),
        ("fig7", "Fig. 7 (muscle forces, rotations): biceps femoris long head largest during the rotations."),
    ];
    for (fig, text) in paper_says {
        if missing_figures.iter().any(|m| m == fig) {
            let _ = writeln!(
                md,
                "- {text}\n  Reproduction: `{fig}.png` not yet produced (the run wrote no {fig}); see the\n  per-action table above."
            );
        } else {
            let _ = writeln!(md, "- {text}\n\n  ![{fig}]({fig}.png)\n");
        }
    }

    let readme = out_dir.join("README.md");
    write_atomic(&readme, md.as_bytes())?;
    let mut files = vec![readme];
    files.extend(figures);
    files.extend(run_files);
    files.extend(variant_files);
    Ok(ReportOutcome {
        files,
        missing_figures,
    })
}

fn write_model_section(md: &mut String, exp: &Experiment) {
    let m: &Model = &exp.model;
    let _ = writeln!(
        md,
        "\n## Model and assumptions\n\n\
         - Experiment `{}`: {}\n\
         - Musculoskeletal model `{}` ({} muscles), from `{}`. Source: {}\n\
         - Frames: {}\n\
         - Muscle law: Zajac's passive force with pennation and a rigid tendon (Eq. 2), clamped to 0\n  \
           below 0.22 L0 and when slack; patient fully relaxed (no active force), as in the paper.\n\
         - Load points: the ends of each OpenSim path segment that spans the fracture plane; the rest\n  \
           of the path lies within one fragment and enters as a constant length, so L_mt equals\n  \
           OpenSim's path length at the neutral pose.",
        exp.name,
        exp.description.trim(),
        m.name,
        m.muscles.len(),
        exp.model_file.display(),
        m.source.trim(),
        m.frames.trim()
    );
    let _ = writeln!(
        md,
        "\n| muscle | F0 (N) | L0 (mm) | L_ts (mm) | α0 (deg) | L_mt at reduction (mm) |\n|---|---|---|---|---|---|"
    );
    let mech = runner::mechanism(exp);
    let identity = crate::mechanics::pose::Pose::identity();
    let still = crate::mechanics::pose::Twist::zero();
    let loads = mech.muscle_inputs(0.0, &identity, &still).ok();
    for (k, mu) in m.muscles.iter().enumerate() {
        let p = &mu.parameters;
        let lmt = loads
            .as_ref()
            .map(|l| format!("{:.1}", l[k].0.length * 1e3))
            .unwrap_or_else(|| "-".into());
        let _ = writeln!(
            md,
            "| {} ({}) | {:.0} | {:.1} | {:.1} | {:.1} | {lmt} |",
            mu.name,
            mu.full_name.as_deref().unwrap_or(""),
            p.max_isometric_force_n,
            p.optimal_fibre_length_m * 1e3,
            p.tendon_slack_length_m * 1e3,
            p.pennation_angle_rad.to_degrees(),
        );
    }
    match &m.calibration {
        Some(c) => {
            let _ = writeln!(
                md,
                "\nCalibration ({}; base model {}; {}):\n",
                c.command,
                c.base_model,
                if c.reached {
                    "tolerance reached"
                } else {
                    "tolerance NOT reached"
                }
            );
            for p in &c.parameters {
                let _ = writeln!(
                    md,
                    "- {} ({}, muscles: {}) = **{:.4}**, bounds [{}, {}]",
                    p.name, p.kind, p.muscles, p.value, p.min, p.max
                );
            }
            for r in &c.residuals {
                let _ = writeln!(
                    md,
                    "- target '{}': {:.1} N against {:.1} N, residual {:+.2e}",
                    r.check, r.measured_n, r.target_n, r.residual
                );
            }
        }
        None => {
            let _ = writeln!(md, "\nThe model is not calibrated (Delp's values).");
        }
    }
    let r = &exp.robot;
    let Some(p) = r.stewart() else {
        let _ = writeln!(
            md,
            "\nRobot `{}` ({}): a 6-axis serial arm (standard DH; links, base and tool in \
             resolved.json), moving mass {:.1} kg ({}); its efforts are joint torques (N m).",
            r.name,
            exp.robot_file.display(),
            r.body.mass,
            r.body_parts
        );
        return;
    };
    let _ = writeln!(
        md,
        "\nRobot `{}` ({}): a 6-6 Stewart platform, stroke {:.0}-{:.0} mm, {:.0} N per leg, moving \
         mass {:.1} kg ({}), centre of mass ({:.0}, {:.0}, {:.0}) mm in A. Joints (mm):\n",
        r.name,
        exp.robot_file.display(),
        p.stroke_m[0] * 1e3,
        p.stroke_m[1] * 1e3,
        p.max_force_n,
        r.body.mass,
        r.body_parts,
        r.body.com.x * 1e3,
        r.body.com.y * 1e3,
        r.body.com.z * 1e3
    );
    let _ = writeln!(
        md,
        "| leg | base joint in B | platform joint in A |\n|---|---|---|"
    );
    for i in 0..6 {
        let b = p.geometry.base[i] * 1e3;
        let a = p.geometry.platform[i] * 1e3;
        let _ = writeln!(
            md,
            "| {} | ({:.1}, {:.1}, {:.1}) | ({:.1}, {:.1}, {:.1}) |",
            i + 1,
            b.x,
            b.y,
            b.z,
            a.x,
            a.y,
            a.z
        );
    }
}

fn write_departures(md: &mut String, exp: &Experiment) {
    let _ = writeln!(
        md,
        "\n## Departures from the paper\n\n\
         1. Muscle list: the paper names no muscles beyond the two biceps heads; this model uses the\n   \
            muscles listed above (see the muscle-set study of the first attempt for the alternatives).\n\
         2. Load points: the paper's ref. [25] is not available; the model's own path points are used\n   \
            (its source above), on straight lines as in the paper.\n\
         3. Robot: the paper describes a fixing support between bone and platform but gives no\n   \
            dimensions; `{}` is declared in its file. The ratio of rod force to muscle force depends\n   \
            on it (see the rod-ratio curve of the feasibility section).\n\
         4. Calibration: the paper uses Delp's values unchanged; here declared factors (above) are\n   \
            fitted. Only the targets listed there are fitted; everything else is a prediction.\n\
         5. Eq. 2 is clamped to zero below 0.22 L0 and when slack (as printed it rises again).\n\
         6. Speed profile: {} sample/s, trapezoidal speed with 0.5 s ramps instead of velocity steps;\n   \
            rotations pivot about the distal fragment's fracture end (A's origin).\n\
         7. Moments are taken about A's origin throughout (the paper mixes reference points).",
        exp.robot.name, exp.sample_rate_hz
    );
}

fn write_comparison(
    md: &mut String,
    exp: &Experiment,
    results: &SampleSeries,
    actions: &[runner::ActionSummary],
    checks: &[runner::CheckOutcome],
) {
    let _ = writeln!(
        md,
        "\n## Reported against reproduced\n\n\
         | quantity | paper | reproduced | relative error |\n|---|---|---|---|"
    );
    // The experiment's declared targets, checkpoint by checkpoint: rod, then muscle.
    for (i, cp) in exp.checkpoints.iter().enumerate() {
        let name = &cp.name;
        let s = &results.samples[results.checkpoint_samples[i]];
        let (fl, leg) = s.peak_leg();
        let (fm, k) = s.peak_muscle();
        for check in &exp.checks {
            if let Check::PeakLegForce {
                checkpoint,
                target_n: rod,
                ..
            } = check
            {
                if *checkpoint == i {
                    let _ = writeln!(
                        md,
                        "| peak rod force at {name} | about {rod:.0} N | {fl:.1} N (leg {}) | {} |",
                        leg + 1,
                        pct(rel(fl, *rod))
                    );
                }
            }
        }
        for check in &exp.checks {
            if let Check::PeakMuscleForce {
                checkpoint,
                target_n: muscle,
                muscle: carrier,
                ..
            } = check
            {
                if *checkpoint == i {
                    let carrier = carrier
                        .as_deref()
                        .map(|m| format!(" ({})", short(m)))
                        .unwrap_or_default();
                    let _ = writeln!(
                        md,
                        "| peak muscle force at {name} | about {muscle:.0} N{carrier} | {fm:.1} N ({}) | {} |",
                        short(&exp.model.muscles[k].name),
                        pct(rel(fm, *muscle))
                    );
                }
            }
        }
    }
    let growth = actions
        .iter()
        .map(|a| format!("{}: {:.1} N/s", a.action, a.leg_force_change_n_per_s))
        .collect::<Vec<_>>()
        .join("; ");
    let _ = writeln!(
        md,
        "| rate of change of the peak rod force per action (max - min over the action / duration) | 1 > 3 > 2 ~ 4 | {growth} | - |"
    );
    let dom = actions
        .iter()
        .map(|a| format!("{}: {}", a.action, short(&a.peak_muscle)))
        .collect::<Vec<_>>()
        .join("; ");
    let _ = writeln!(
        md,
        "| largest muscle per action | 1: short head; 2-4: long head | {dom} | - |"
    );
    let _ = writeln!(
        md,
        "\nPer action (change: max - min of the peak rod force over the action, per second; end - start: its signed growth):\n\n| action | peak rod force (N) | peak muscle force (N) | change (N/s) | end - start (N/s) |\n|---|---|---|---|---|"
    );
    for a in actions {
        let _ = writeln!(
            md,
            "| {} {} | {:.1} (leg {}) | {:.1} ({}) | {:.1} | {:.1} |",
            a.action,
            a.label,
            a.peak_leg_force_n,
            a.peak_leg,
            a.peak_muscle_force_n,
            short(&a.peak_muscle),
            a.leg_force_change_n_per_s,
            a.leg_force_growth_n_per_s
        );
    }
    let passed = checks.iter().filter(|c| c.passed).count();
    let _ = writeln!(
        md,
        "\nDeclared checks of the experiment: {passed} of {} pass.\n\n| check | expected | got | result |\n|---|---|---|---|",
        checks.len()
    );
    for c in checks {
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} |",
            c.name,
            c.expected,
            c.measured,
            if c.passed { "PASS" } else { "FAIL" }
        );
    }
}

/// Axial force (N), resultant (N) and secant axial stiffness (N/mm) of the muscles at `cp`.
fn literature_loads(
    exp: &Experiment,
    results: &SampleSeries,
    cp: usize,
) -> Option<(f64, f64, f64)> {
    let &i = results.checkpoint_samples.get(cp)?;
    let s = &results.samples[i];
    let force = s.muscle_wrench.fixed_rows::<3>(0);
    // Stretch moves the distal fragment along -X; the muscles resist along +X.
    let axial = force[0];
    let stretch_mm = exp.checkpoints[cp].progress * 1e3;
    let stiffness = if stretch_mm > 0.0 {
        axial / stretch_mm
    } else {
        0.0
    };
    Some((axial, force.norm(), stiffness))
}

fn write_literature(md: &mut String, exp: &Experiment, results: &SampleSeries, cp: usize) {
    let Some((axial, resultant, stiffness)) = literature_loads(exp, results, cp) else {
        return;
    };
    let stretch_mm = exp.checkpoints[cp].progress * 1e3;
    let _ = writeln!(
        md,
        "\n## Measured loads from the literature\n\n\
         Resultant muscle force on the distal fragment at {stretch_mm:.0} mm of stretch (sum of all\n\
         muscle forces, Eq. 13), against measurements and models of femoral shaft reduction:\n\n\
         | quantity | literature | model | ratio |\n|---|---|---|---|\n\
         | axial force | 396 N max. intraoperative (Gosling, Westphal et al., doi 10.1002/jor.20045) | {axial:.1} N | {:.2} |\n\
         | resultant force | 411 N max. intraoperative (same) | {resultant:.1} N | {:.2} |\n\
         | secant axial stiffness | about 15 N/mm (Graham et al. 2008: 893 N at 60 mm, doi 10.1002/jor.20611) | {stiffness:.1} N/mm | {:.2} |",
        axial / GOSLING_AXIAL_N,
        resultant / GOSLING_RESULTANT_N,
        stiffness / GRAHAM_STIFFNESS_N_PER_MM
    );
}

fn write_sensitivity(md: &mut String, exp: &Experiment) -> Result<(), Error> {
    let forward = exp.analysis == crate::config::experiment::Analysis::Forward;
    let (how, step) = if forward {
        (
            "exact, by diffsol's forward sensitivity equations through the DAE solve\n\
             (`src/sensitivity/forward.rs`; they carry the solver's error, of the order of its rtol),\n\
             against a central difference of two whole forward runs at 1/100 of the tolerances",
            sensitivity::forward::FORWARD_FACTOR_STEP,
        )
    } else {
        (
            "exact, by dual numbers through inverse dynamics and the\n\
             muscle laws (`src/sensitivity/`), against a central difference",
            sensitivity::FACTOR_STEP,
        )
    };
    let _ = writeln!(
        md,
        "\n## Local sensitivity (exact derivatives)\n\n\
         Elasticity `d ln peak / d ln s` of the peak rod and peak muscle force at each checkpoint\n\
         when one parameter group is scaled by `s` about the calibrated values (`s = 1`), and\n\
         `d peak / d s` (N per unit scale): {how} with `s = 1 ± {step:e}`. A\n\
         peak that ties with an entry of another derivative is marked TIE (not differentiable).\n\
         `reductio sensitivity STUDY.yaml --out DIR` gives the same for every parameter of a study.\n\n\
         | group | what is scaled | peak | d peak / d s (N) | elasticity | elasticity, central difference | relative difference |\n|---|---|---|---|---|---|---|"
    );
    let mut largest: Option<(String, String, f64)> = None;
    for (name, what, perturb) in perturbations() {
        let parameter = sensitivity::Parameter {
            label: name.into(),
            what: what.into(),
            unit: "1".into(),
            nominal: 1.0,
            factor: true,
            step,
            direction: group_direction(exp, name),
            perturbed: Box::new(move |h| {
                let mut e = exp.clone();
                perturb(&mut e, 1.0 + h);
                Ok(e)
            }),
        };
        let one = std::slice::from_ref(&parameter);
        let table = if forward {
            sensitivity::forward::table(exp, one, false)
        } else {
            sensitivity::table(exp, one, false)
        };
        let table = match table {
            Ok(t) => t,
            Err(Error::Usage(why)) => {
                let _ = writeln!(md, "| {name} | {what} | all | refused: {why} | - | - | - |");
                continue;
            }
            Err(e) => return Err(e),
        };
        for (q, peak) in table.peak_names.iter().enumerate() {
            let c = &table.cells[q][0];
            let e = table.elasticity(q, 0, c.derivative);
            let fd = table.elasticity(q, 0, c.central_difference);
            let f = |x: Option<f64>| x.map_or("-".into(), |v| format!("{v:.6}"));
            let exact = if c.tie {
                "TIE".into()
            } else {
                c.derivative.map_or("-".into(), |v| format!("{v:.1}"))
            };
            let _ = writeln!(
                md,
                "| {} | {} | {peak} ({}) | {exact} | {} | {} | {} |",
                if q == 0 { name } else { "" },
                if q == 0 { what } else { "" },
                table.carriers[q].0,
                f(e),
                f(fd),
                c.relative_difference()
                    .map_or("-".into(), |v| format!("{v:.0e}"))
            );
            if let (Some(v), true) = (e, table.peaks[q].force == sensitivity::Force::Rod) {
                if largest.as_ref().is_none_or(|l| v.abs() > l.2.abs()) {
                    largest = Some((name.to_string(), peak.clone(), v));
                }
            }
        }
    }
    if let Some((name, peak, v)) = largest {
        let _ = writeln!(
            md,
            "\nThe group with the largest elasticity of a rod peak: **{name}** ({v:+.2} for the {peak})."
        );
    }
    Ok(())
}

/// Checks of the main experiment and its variants side by side, fitted parameters, literature
/// loads and set-up figures of each variant.
#[allow(clippy::too_many_arguments)]
fn write_variants(
    md: &mut String,
    out_dir: &Path,
    exp: &Experiment,
    checks: &[runner::CheckOutcome],
    results: &SampleSeries,
    cp20: usize,
    variants: &[PathBuf],
    files: &mut Vec<PathBuf>,
) -> Result<(), Error> {
    if variants.is_empty() {
        return Ok(());
    }
    /// One experiment's row of the side-by-side table.
    struct Row {
        name: String,
        muscles: String,
        robot_file: PathBuf,
        fitted: Vec<String>,
        params: String,
        checks: Vec<runner::CheckOutcome>,
        loads: Option<(f64, f64, f64)>,
        offset_mm: Option<f64>,
    }
    let row_of = |e: &Experiment, c: &[runner::CheckOutcome], loads| Row {
        name: e.name.clone(),
        muscles: format!("{} ({})", e.model.muscles.len(), e.model.name),
        robot_file: e.robot_file.clone(),
        fitted: e.model.calibration.as_ref().map_or(Vec::new(), |rec| {
            rec.residuals.iter().map(|r| r.check.clone()).collect()
        }),
        params: e.model.calibration.as_ref().map_or("0".into(), |rec| {
            format!(
                "{}: {}",
                rec.parameters.len(),
                rec.parameters
                    .iter()
                    .map(|p| format!("{} = {:.4}", p.name, p.value))
                    .collect::<Vec<_>>()
                    .join(", ")
            )
        }),
        checks: c.to_vec(),
        loads,
        offset_mm: e
            .robot
            .fixing_support
            .as_ref()
            .map(|s| nalgebra::Vector3::from(s.offset_m).norm() * 1e3),
    };
    let mut rows = vec![row_of(exp, checks, literature_loads(exp, results, cp20))];
    let mut setups = Vec::new();
    for v in variants {
        let ve = Experiment::load(v)?;
        let dir = out_dir.join(format!("run-{}", ve.name));
        let vrun = ve.run()?;
        files.extend(vrun.write(&dir)?);
        let cp = ve
            .checkpoints
            .iter()
            .position(|c| c.name == "stretch-20mm")
            .unwrap_or(cp20);
        let loads = literature_loads(&ve, &vrun.series, cp);
        let row = row_of(&ve, &vrun.summary.checks, loads);
        // One set-up figure per robot file (a variant on an already drawn robot adds nothing).
        let from = dir.join("setup.png");
        let drawn = rows
            .iter()
            .any(|r| crate::files::same_file(&r.robot_file, &ve.robot_file));
        if from.is_file() && !drawn {
            let to = out_dir.join(format!("setup-{}.png", ve.name));
            std::fs::copy(&from, &to).map_err(|e| Error::output(&to, e))?;
            files.push(to.clone());
            setups.push((ve.name.clone(), ve.robot.name.clone(), to));
        }
        rows.push(row);
    }
    let _ = writeln!(
        md,
        "\n## Variants side by side\n\n\
         Each row is one experiment (the first is this report's); each check column is one of\n\
         its declared checks, numbered below. [fitted] marks a calibration target of that\n\
         experiment; every other value is a prediction.\n"
    );
    let n_checks = rows[0].checks.len();
    let numbers: Vec<String> = (1..=n_checks).map(|i| format!("check {i}")).collect();
    let _ = writeln!(
        md,
        "| experiment | muscles | fitted parameters | support offset (mm) | {} | passed | axial force at 20 mm, N (x Gosling's 396 N) | secant axial stiffness, N/mm (x Graham's 15 N/mm) |\n|---|---|---|---|{}---|---|---|",
        numbers.join(" | "),
        "---|".repeat(n_checks)
    );
    for r in &rows {
        let cells: Vec<String> = (0..n_checks)
            .map(|i| match r.checks.get(i) {
                Some(o) => format!(
                    "{} {}{}",
                    if o.passed { "PASS" } else { "FAIL" },
                    o.measured,
                    if r.fitted.contains(&o.name) {
                        " [fitted]"
                    } else {
                        ""
                    }
                ),
                None => "-".into(),
            })
            .collect();
        let (axial, stiffness) = r.loads.as_ref().map_or(("-".into(), "-".into()), |l| {
            (
                format!("{:.1} ({:.2}x)", l.0, l.0 / GOSLING_AXIAL_N),
                format!("{:.1} ({:.2}x)", l.2, l.2 / GRAHAM_STIFFNESS_N_PER_MM),
            )
        });
        let _ = writeln!(
            md,
            "| `{}` | {} | {} | {} | {} | {} of {} | {axial} | {stiffness} |",
            r.name,
            r.muscles,
            r.params,
            r.offset_mm.map_or("-".into(), |o| format!("{o:.1}")),
            cells.join(" | "),
            r.checks.iter().filter(|o| o.passed).count(),
            r.checks.len()
        );
    }
    let same = rows.iter().all(|r| {
        r.checks.len() == n_checks
            && r.checks
                .iter()
                .zip(&rows[0].checks)
                .all(|(a, b)| a.name == b.name)
    });
    let _ = writeln!(
        md,
        "\nChecks of `{}` ({}):\n",
        exp.name,
        if same {
            "every variant declares the same ones"
        } else {
            "the variants declare their own; a cell is the variant's check of that number"
        }
    );
    for (i, c) in rows[0].checks.iter().enumerate() {
        let _ = writeln!(md, "{}. {}", i + 1, c.name);
    }
    for (name, robot, file) in setups {
        let _ = writeln!(
            md,
            "\nSet-up of `{name}` (robot `{robot}`):\n\n![setup-{name}]({})",
            file.file_name()
                .map(|f| f.to_string_lossy().into_owned())
                .unwrap_or_default()
        );
    }
    Ok(())
}

/// Link the feasibility map when `cargo run --release --example feasibility_map` has written it.
fn write_feasibility(md: &mut String, out_dir: &Path) {
    let png = out_dir.join("feasibility").join("feasibility.png");
    let _ = writeln!(
        md,
        "\n## Feasibility map\n\n\
         What the paper's short-head values (80 N at 10 mm, 230 N at 20 mm) imply for (F0, L0) under\n\
         Eq. 2 with a rigid tendon, and the rod-force ratio against the support offset; tables in\n\
         [feasibility/feasibility.md](feasibility/feasibility.md), regenerated by\n\
         `cargo run --release --example feasibility_map -- experiments/paper-table1.yaml paper/feasibility`.\n"
    );
    if png.is_file() {
        let _ = writeln!(md, "![feasibility](feasibility/feasibility.png)");
    } else {
        let _ = writeln!(md, "(not generated yet: run the command above)");
    }
}
