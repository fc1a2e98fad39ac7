//! Reduction-path planning (`reductio plan`): from a displaced fracture to the reduced pose with
//! the least force, without collision of the fragment ends, within the robot's limits.
//!
//! Li et al. 2015 end with "we will study the robot path planning of fracture reduction"; this
//! module is that planner, measured against the clinical sequence of their Table 1.
//!
//! - [`case`]: the fracture case YAML (displacement, fragment geometry, goal, constraints,
//!   objective weights), with located errors for a start in collision, an unreachable goal and
//!   contradictory limits.
//! - [`geometry`]: the fragment ends as convex truncated cylinders and their distance (GJK).
//! - [`evaluate`]: the planners' quasi-static evaluation of poses and paths.
//! - [`plan`]: waypoint paths and the experiment YAML that replays them.
//! - [`baseline`]: planner (a), the clinical sequence with the least stretch that clears.
//! - [`astar`]: planner (b), A* on a pose lattice with an admissible heuristic.
//! - [`optimize`]: planner (c), Nelder-Mead on the via poses of a path, started from (a).
//! - [`replay`]: every constraint re-checked on the replayed run, independently of the planners.
//! - [`benchmark`]: every planner on several cases, summarised against the clinical baseline.

pub mod astar;
pub mod baseline;
pub mod benchmark;
pub mod case;
pub mod evaluate;
pub mod geometry;
pub mod optimize;
pub mod plan;
pub mod replay;

use crate::config::experiment::Experiment;
use crate::error::{Error, InputError};
use crate::output::{ensure_dir, write_atomic};
use crate::plots::{line_chart, ChartSpec, Panel, Series};
use case::FractureCase;
use plan::{experiment_yaml, Plan, ReplayAnalysis};
use replay::{check_replay, ReplayReport};
use serde::Serialize;
use std::fmt::Write as _;
use std::path::{Component, Path, PathBuf};
use std::time::Instant;

/// The planners.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum PlannerKind {
    /// (a) The clinical baseline (Table 1 logic, least stretch that clears).
    Baseline,
    /// (b) A* on the pose lattice.
    Astar,
    /// (c) Nelder-Mead on the via poses, started from the baseline.
    Optimize,
}

impl PlannerKind {
    /// Every planner, in table order.
    pub const ALL: [PlannerKind; 3] = [
        PlannerKind::Baseline,
        PlannerKind::Astar,
        PlannerKind::Optimize,
    ];

    /// Its name in file names and tables.
    pub fn name(self) -> &'static str {
        match self {
            PlannerKind::Baseline => "baseline",
            PlannerKind::Astar => "astar",
            PlannerKind::Optimize => "optimize",
        }
    }
}

/// One planner's result on one case.
#[derive(Debug, Clone, Serialize)]
pub struct PlannerOutcome {
    /// Which planner.
    pub planner: PlannerKind,
    /// Wall time of the planning (s), replay excluded: printed, never written (the written
    /// files are reproducible byte for byte).
    #[serde(skip)]
    pub planning_time_s: f64,
    /// Why it found no path, if it did not.
    pub failure: Option<String>,
    /// The written inverse and forward experiments (in `plan.json` by file name: they are
    /// beside it).
    #[serde(serialize_with = "file_names")]
    pub experiments: Vec<PathBuf>,
    /// The planner's own measure of its objective.
    pub planner_objective: Option<f64>,
    /// The replay's measures and constraints.
    pub replay: Option<ReplayReport>,
    /// Per replay sample: path length (mm), peak muscle force (N), peak rod force (N),
    /// clearance (mm).
    #[serde(skip)]
    pub along_path: Vec<[f64; 4]>,
}

impl PlannerOutcome {
    /// The replay's measures as Markdown cells, each with its leading space and closing `|`:
    /// peak muscle (N), peak rod (N), least clearance (mm), path length (mm), duration (s);
    /// empty cells when there is no path.
    pub fn measure_cells(&self) -> String {
        match &self.replay {
            Some(r) => format!(
                " {:.1} | {:.1} | {:.3} | {:.1} | {:.1} |",
                r.peak_muscle_force_n,
                r.peak_rod_force_n,
                r.min_clearance_mm,
                r.path_length_mm,
                r.duration_s
            ),
            None => " | | | | |".to_string(),
        }
    }

    /// `yes`, `no: ` and the constraints the replay broke, or `no path: ` and why.
    pub fn outcome_cell(&self) -> String {
        match &self.replay {
            Some(r) if r.all_held => "yes".to_string(),
            Some(r) => {
                let failed: Vec<&str> = r
                    .constraints
                    .iter()
                    .filter(|c| !c.held)
                    .map(|c| c.name.as_str())
                    .collect();
                format!("no: {}", failed.join(", "))
            }
            None => format!("no path: {}", self.failure.as_deref().unwrap_or("")),
        }
    }
}

/// Serialise paths by their file names only, so `plan.json` is the same wherever it is
/// written.
fn file_names<S: serde::Serializer>(paths: &[PathBuf], s: S) -> Result<S::Ok, S::Error> {
    s.collect_seq(
        paths
            .iter()
            .map(|p| p.file_name().map(|n| n.to_string_lossy().into_owned())),
    )
}

/// A whole plan: the case and every planner's outcome.
#[derive(Debug, Clone, Serialize)]
pub struct PlanReport {
    /// Case name.
    pub case: String,
    /// Displacement: shortening (mm), translation (mm), angulation (deg), rotation (deg).
    pub displacement: [f64; 4],
    /// The outcomes.
    pub planners: Vec<PlannerOutcome>,
}

impl PlanReport {
    /// Whether every planner found a path and every replay held every constraint.
    pub fn all_held(&self) -> bool {
        self.planners
            .iter()
            .all(|p| p.replay.as_ref().is_some_and(|r| r.all_held))
    }
}

/// `to` relative to the directory `from_dir` (both must exist), with `/` separators.
pub fn relative_path(from_dir: &Path, to: &Path) -> Result<String, Error> {
    let canon = |p: &Path| p.canonicalize().map_err(|e| Error::output(p, e));
    let (a, b) = (canon(from_dir)?, canon(to)?);
    let ac: Vec<Component> = a.components().collect();
    let bc: Vec<Component> = b.components().collect();
    let common = ac.iter().zip(&bc).take_while(|(x, y)| x == y).count();
    let mut parts: Vec<String> = vec!["..".to_string(); ac.len() - common];
    parts.extend(
        bc[common..]
            .iter()
            .map(|c| c.as_os_str().to_string_lossy().into_owned()),
    );
    Ok(parts.join("/"))
}

/// Run one planner on `case`; returns the plan (or why none) and the planning time (s), which
/// for the optimiser includes planning its initial path. `progress` gets A*'s expansions.
pub fn run_planner(
    case: &FractureCase,
    kind: PlannerKind,
    progress: impl FnMut(usize),
) -> (Result<Plan, String>, f64) {
    let t0 = Instant::now();
    let baseline = |sampled: f64| {
        baseline::plan_baseline_sampled(case, sampled)
            .map(|(p, _)| p)
            .ok_or_else(|| "no stretch up to 100 mm clears the fragment ends".to_string())
    };
    let result = match kind {
        PlannerKind::Baseline => baseline(case.constraints.clearance_m),
        PlannerKind::Astar => astar::plan_astar(case, progress),
        // Started from the baseline that holds the planning margin at its samples, or, when no
        // stretch does (side-by-side shafts keep their distance while they stretch), from the
        // one that holds the declared limit.
        PlannerKind::Optimize => baseline(case.planning_clearance())
            .or_else(|_| baseline(case.constraints.clearance_m))
            .and_then(|b| optimize::plan_optimized(case, &b).map(|(p, _)| p)),
    };
    (result, t0.elapsed().as_secs_f64())
}

/// Plan `case` with `planners`, write the experiments, replay each (inverse dynamics), check
/// every constraint on the replay, and write the comparison table and figures to `out`.
/// `progress` is called with (done, total) planners.
pub fn plan_case(
    case: &FractureCase,
    planners: &[PlannerKind],
    out: &Path,
    mut progress: impl FnMut(usize, usize, &str),
) -> Result<PlanReport, Error> {
    // Nothing is written before every output name is checked against the inputs.
    for kind in planners {
        for suffix in ["", "-forward"] {
            refuse_input(
                &out.join(format!("{}-{}{suffix}.yaml", case.name, kind.name())),
                &[&case.file, &case.robot_file, &case.model_file],
            )?;
        }
    }
    ensure_dir(out)?;
    let inputs = [&case.file, &case.robot_file, &case.model_file];
    let robot = relative_path(out, &case.robot_file)?;
    let model = relative_path(out, &case.model_file)?;
    let evaluator = evaluate::PoseEvaluator::new(case);
    let mut outcomes = Vec::new();
    for (n, &kind) in planners.iter().enumerate() {
        progress(n, planners.len(), kind.name());
        let (result, planning_time_s) = run_planner(case, kind, |e| {
            progress(n, planners.len(), &format!("astar, {e} nodes expanded"))
        });
        let mut outcome = PlannerOutcome {
            planner: kind,
            planning_time_s,
            failure: None,
            experiments: Vec::new(),
            planner_objective: None,
            replay: None,
            along_path: Vec::new(),
        };
        match result {
            Err(why) => outcome.failure = Some(why),
            Ok(plan) => {
                outcome.planner_objective = Some(evaluator.evaluate_path(&plan).objective);
                for analysis in [ReplayAnalysis::Inverse, ReplayAnalysis::Forward] {
                    let suffix = match analysis {
                        ReplayAnalysis::Inverse => "",
                        ReplayAnalysis::Forward => "-forward",
                    };
                    let file = out.join(format!("{}-{}{suffix}.yaml", case.name, kind.name()));
                    refuse_input(&file, &inputs)?;
                    let yaml = experiment_yaml(
                        &format!("{}-{}{suffix}", case.name, kind.name()),
                        &format!(
                            "{} path planned by `reductio plan` for case {}",
                            kind.name(),
                            case.name
                        ),
                        &robot,
                        &model,
                        case.gravity_m_s2,
                        &plan,
                        &case.constraints,
                        analysis,
                    );
                    write_atomic(&file, yaml.as_bytes())?;
                    outcome.experiments.push(file);
                }
                // The replay: the written file, loaded and run as `reductio run` does.
                let exp = Experiment::load(&outcome.experiments[0])?;
                let results = exp.run().map(|r| r.series);
                let report = check_replay(case, &exp, &results);
                if let Ok(r) = &results {
                    let rho = case.planner.rotation_length_m_per_rad;
                    let mut s = 0.0;
                    for (i, x) in r.samples.iter().enumerate() {
                        if i > 0 {
                            let p = &r.samples[i - 1].pose;
                            s += (x.pose.position - p.position).norm()
                                + rho * plan::rotation_between(p, &x.pose).norm();
                        }
                        outcome.along_path.push([
                            s * 1e3,
                            x.peak_muscle().0,
                            x.peak_leg().0,
                            case.geometry.clearance(&x.pose) * 1e3,
                        ]);
                    }
                }
                outcome.replay = Some(report);
            }
        }
        outcomes.push(outcome);
    }
    progress(planners.len(), planners.len(), "done");
    let report = PlanReport {
        case: case.name.clone(),
        displacement: case.displacement,
        planners: outcomes,
    };
    write_outputs(&report, out, &inputs)?;
    Ok(report)
}

/// Refuse to write over an input file.
pub(crate) fn refuse_input(file: &Path, inputs: &[&PathBuf]) -> Result<(), Error> {
    let canon = |p: &Path| p.canonicalize().ok();
    if let Some(f) = canon(file) {
        if inputs.iter().any(|i| canon(i).as_ref() == Some(&f)) {
            return Err(Error::Input(InputError {
                file: file.to_path_buf(),
                field: String::new(),
                location: None,
                message: "refusing to write over an input file; choose another --out".into(),
            }));
        }
    }
    Ok(())
}

/// The comparison table (Markdown); with `with_times`, a column of planning times (wall times,
/// for the terminal: the written `comparison.md` has none, so it is reproducible).
pub fn comparison_table(report: &PlanReport, with_times: bool) -> String {
    let mut t = String::new();
    let time_head = if with_times {
        " planning time (s) |"
    } else {
        ""
    };
    let _ = writeln!(t, "| planner | peak muscle (N) | peak rod (N) | min clearance (mm) | path length (mm) | duration (s) |{time_head} all constraints held |");
    let _ = writeln!(
        t,
        "|---|---|---|---|---|---|{}---|",
        if with_times { "---|" } else { "" }
    );
    for p in &report.planners {
        let time = if with_times {
            format!(" {:.3} |", p.planning_time_s)
        } else {
            String::new()
        };
        let _ = writeln!(
            t,
            "| {} |{}{time} {} |",
            p.planner.name(),
            p.measure_cells(),
            p.outcome_cell()
        );
    }
    t
}

fn write_outputs(report: &PlanReport, out: &Path, inputs: &[&PathBuf]) -> Result<(), Error> {
    let md = out.join("comparison.md");
    refuse_input(&md, inputs)?;
    write_atomic(&md, comparison_table(report, false).as_bytes())?;
    let json = out.join("plan.json");
    refuse_input(&json, inputs)?;
    let text = serde_json::to_string_pretty(report).map_err(|e| Error::output(&json, e))?;
    write_atomic(&json, text.as_bytes())?;
    // Figures from the replays' samples.
    let series = |col: usize| -> Vec<Series> {
        report
            .planners
            .iter()
            .filter(|p| !p.along_path.is_empty())
            .map(|p| {
                Series::new(
                    p.planner.name(),
                    p.along_path.iter().map(|r| r[0]).collect(),
                    p.along_path.iter().map(|r| r[col]).collect(),
                )
            })
            .collect()
    };
    let forces = ChartSpec {
        title: format!(
            "{}: forces along the planned paths (replay, inverse dynamics)",
            report.case
        ),
        panels: vec![
            Panel::new(
                "Peak muscle force",
                "Path length (mm, rotations at ρ mm/rad)",
                "Force (N)",
                series(1),
            ),
            Panel::new(
                "Peak rod force",
                "Path length (mm, rotations at ρ mm/rad)",
                "Force (N)",
                series(2),
            ),
        ],
        markers: crate::plots::Markers::None,
        ..ChartSpec::default()
    };
    let clearance = ChartSpec {
        title: format!(
            "{}: fragment clearance along the planned paths",
            report.case
        ),
        panels: vec![Panel::new(
            "Clearance",
            "Path length (mm, rotations at ρ mm/rad)",
            "Clearance (mm)",
            series(3),
        )],
        markers: crate::plots::Markers::None,
        width: 1000,
        ..ChartSpec::default()
    };
    if !forces.panels[0].series.is_empty() {
        line_chart(&forces, &out.join("forces-along-path")).map_err(|e| Error::output(out, e))?;
        line_chart(&clearance, &out.join("clearance-along-path"))
            .map_err(|e| Error::output(out, e))?;
    }
    Ok(())
}
