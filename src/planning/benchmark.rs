//! The planning benchmark (`reductio plan CASE CASE ...`): every planner on every case, written
//! as `planning.md` (the table per case and per planner, and the summary against the clinical
//! baseline) and a figure of each planner's peak muscle force relative to the baseline.
//!
//! The summary measures the planning issue's goal. For a planner `p` on case `c`,
//!
//! ```text
//!   reduction(p, c) = 1 - max f_m(p, c) / max f_m(baseline, c)
//! ```
//!
//! (peak muscle tension on the replayed path), reported as its mean and its worst (smallest)
//! value over the cases, with the number of cases where `p`'s least clearance is equal or
//! better than the baseline's (to the table's 0.001 mm).
//!
//! Everything written is a function of the inputs, so regenerating it gives the same bytes on
//! any machine. Planning times are wall times: they go to the terminal only
//! ([`timing_table`]).

use super::case::FractureCase;
use super::{plan_case, refuse_input, PlanReport, PlannerKind};
use crate::error::{Error, InputError};
use crate::output::{ensure_dir, write_atomic};
use crate::plots::{bar_chart, BarChartSpec, BarGroup, BarPanel};
use rayon::prelude::*;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Clearances closer than this (mm) count as equal: the table's last digit.
const CLEARANCE_EQUAL_MM: f64 = 5e-4;

/// One planner's results over the benchmark, against the clinical baseline.
#[derive(Debug, Clone, PartialEq)]
pub struct PlannerSummary {
    /// Which planner.
    pub planner: PlannerKind,
    /// Cases where both this planner and the baseline have a replayed path.
    pub compared: usize,
    /// Mean of `reduction(p, c)` over the compared cases (fraction; 0.64 = 64% lower).
    pub mean_reduction: f64,
    /// Smallest `reduction(p, c)` and its case.
    pub worst_reduction: (f64, String),
    /// Compared cases where the least clearance is equal or better than the baseline's.
    pub clearance_equal_or_better: usize,
    /// Cases whose replay held every constraint.
    pub all_held: usize,
    /// Cases in all.
    pub cases: usize,
}

/// Peak muscle force (N) and least clearance (mm) of `planner`'s replay on `report`'s case.
fn measures(report: &PlanReport, planner: PlannerKind) -> Option<(f64, f64)> {
    report
        .planners
        .iter()
        .find(|p| p.planner == planner)
        .and_then(|p| p.replay.as_ref())
        .map(|r| (r.peak_muscle_force_n, r.min_clearance_mm))
}

/// The planners that ran on every case, in table order.
fn planners_of(reports: &[PlanReport]) -> Vec<PlannerKind> {
    PlannerKind::ALL
        .into_iter()
        .filter(|k| {
            reports
                .iter()
                .all(|r| r.planners.iter().any(|p| p.planner == *k))
        })
        .collect()
}

/// Each planner's summary against the baseline (none when the baseline did not run).
pub fn summarize(reports: &[PlanReport]) -> Vec<PlannerSummary> {
    let planners = planners_of(reports);
    if !planners.contains(&PlannerKind::Baseline) {
        return Vec::new();
    }
    planners
        .into_iter()
        .filter(|k| *k != PlannerKind::Baseline)
        .map(|planner| {
            let mut s = PlannerSummary {
                planner,
                compared: 0,
                mean_reduction: f64::NAN,
                worst_reduction: (f64::NAN, String::new()),
                clearance_equal_or_better: 0,
                all_held: 0,
                cases: reports.len(),
            };
            let mut sum = 0.0;
            for r in reports {
                let held = r
                    .planners
                    .iter()
                    .find(|p| p.planner == planner)
                    .and_then(|p| p.replay.as_ref())
                    .is_some_and(|x| x.all_held);
                s.all_held += usize::from(held);
                let (Some((fb, cb)), Some((fp, cp))) =
                    (measures(r, PlannerKind::Baseline), measures(r, planner))
                else {
                    continue;
                };
                let reduction = 1.0 - fp / fb;
                s.compared += 1;
                sum += reduction;
                if s.worst_reduction.0.is_nan() || reduction < s.worst_reduction.0 {
                    s.worst_reduction = (reduction, r.case.clone());
                }
                s.clearance_equal_or_better += usize::from(cp >= cb - CLEARANCE_EQUAL_MM);
            }
            if s.compared > 0 {
                s.mean_reduction = sum / s.compared as f64;
            }
            s
        })
        .collect()
}

/// Whether the figure is drawn: only when every planner has a replayed path on every case (a
/// missing bar would read as a 100% reduction).
fn figure_drawn(summaries: &[PlannerSummary]) -> bool {
    summaries.iter().all(|s| s.compared == s.cases)
}

/// The table of [`summarize`]'s rows against the clinical baseline (Markdown): in
/// `planning.md`, and printed by `reductio plan` for a benchmark.
pub fn summary_table(summaries: &[PlannerSummary]) -> String {
    let mut t = String::new();
    let _ = writeln!(
        t,
        "| planner | cases compared | mean reduction | worst reduction (case) | clearance equal or better | replay held every constraint |"
    );
    let _ = writeln!(t, "|---|---|---|---|---|---|");
    for s in summaries {
        let _ = writeln!(
            t,
            "| {} | {} | {:.0}% | {:.0}% ({}) | {} of {} | {} of {} |",
            s.planner.name(),
            s.compared,
            100.0 * s.mean_reduction,
            100.0 * s.worst_reduction.0,
            s.worst_reduction.1,
            s.clearance_equal_or_better,
            s.compared,
            s.all_held,
            s.cases
        );
    }
    t
}

/// `planning.md`: the summary, then one row per case and planner.
pub fn benchmark_markdown(reports: &[PlanReport], command: &str) -> String {
    let mut t = String::new();
    let _ = writeln!(t, "# Planning benchmark\n");
    let _ = writeln!(
        t,
        "Generated by `{command}` (see `experiments/planning/README.md` for the cases and \
         their sources). Every number is a prediction of the model on the replayed path \
         (inverse dynamics of the written experiment); nothing is fitted. Planning times are \
         wall times and are printed by the command, not written here.\n"
    );
    let summaries = summarize(reports);
    if !summaries.is_empty() {
        let _ = writeln!(t, "## Against the clinical baseline\n");
        let _ = writeln!(
            t,
            "Reduction of the peak muscle force: `1 - peak(planner) / peak(baseline)` per case.\n"
        );
        t.push_str(&summary_table(&summaries));
        let baseline_held = reports
            .iter()
            .filter(|r| {
                r.planners
                    .iter()
                    .find(|p| p.planner == PlannerKind::Baseline)
                    .and_then(|p| p.replay.as_ref())
                    .is_some_and(|x| x.all_held)
            })
            .count();
        let _ = writeln!(
            t,
            "\nThe clinical baseline's replay held every constraint in {baseline_held} of {} \
             cases.\n",
            reports.len()
        );
        if figure_drawn(&summaries) {
            let _ = writeln!(
                t,
                "![Peak muscle force relative to the baseline](peak-muscle-vs-baseline.png)\n"
            );
        } else {
            let _ = writeln!(
                t,
                "No figure: a planner found no path on some case (see the table below).\n"
            );
        }
    }
    let _ = writeln!(t, "## Per case\n");
    let _ = writeln!(
        t,
        "Displacement: shortening (mm) / translation (mm) / angulation (deg) / rotation (deg). \
         Each case's folder has its planned experiments, `plan.json` and the figures of force \
         and clearance along the paths.\n"
    );
    let _ = writeln!(
        t,
        "| case | displacement | planner | peak muscle (N) | peak rod (N) | min clearance (mm) | path length (mm) | duration (s) | all constraints held |"
    );
    let _ = writeln!(t, "|---|---|---|---|---|---|---|---|---|");
    for r in reports {
        let d = r.displacement;
        let disp = format!("{} / {} / {} / {}", d[0], d[1], d[2], d[3]);
        for p in &r.planners {
            let case = format!("[{0}]({0}/comparison.md)", r.case);
            let _ = writeln!(
                t,
                "| {case} | {disp} | {} |{} {} |",
                p.planner.name(),
                p.measure_cells(),
                p.outcome_cell()
            );
        }
    }
    t
}

/// The planning times (s) per case and planner, and their largest value per planner: for the
/// terminal only (wall times).
pub fn timing_table(reports: &[PlanReport]) -> String {
    let planners = planners_of(reports);
    let mut t = String::new();
    let _ = write!(t, "| planning time (s) |");
    for k in &planners {
        let _ = write!(t, " {} |", k.name());
    }
    let _ = write!(t, "\n|---|");
    for _ in &planners {
        let _ = write!(t, "---|");
    }
    t.push('\n');
    let mut worst = vec![0.0f64; planners.len()];
    for r in reports {
        let _ = write!(t, "| {} |", r.case);
        for (i, k) in planners.iter().enumerate() {
            let s = r
                .planners
                .iter()
                .find(|p| p.planner == *k)
                .map_or(f64::NAN, |p| p.planning_time_s);
            worst[i] = worst[i].max(s);
            let _ = write!(t, " {s:.2} |");
        }
        t.push('\n');
    }
    let _ = write!(t, "| largest |");
    for w in worst {
        let _ = write!(t, " {w:.2} |");
    }
    t.push('\n');
    t
}

/// Plan every case with `planners` into `out/<case name>/` (the cases in parallel, on rayon's
/// threads; each case's planners in turn), then write `planning.md` and the figure into `out`.
/// `planned` is called once per finished planner. Case names must differ: they name the
/// folders.
pub fn plan_benchmark(
    cases: &[FractureCase],
    planners: &[PlannerKind],
    out: &Path,
    command: &str,
    planned: impl Fn() + Sync,
) -> Result<Vec<PlanReport>, Error> {
    for (i, c) in cases.iter().enumerate() {
        if let Some(first) = cases[..i].iter().find(|o| o.name == c.name) {
            return Err(Error::Input(InputError {
                file: c.file.clone(),
                field: "name".into(),
                location: None,
                message: format!(
                    "case name `{}` is also the name of {}; the names give the output folders, \
                     so they must differ",
                    c.name,
                    first.file.display()
                ),
            }));
        }
    }
    let inputs: Vec<&PathBuf> = cases
        .iter()
        .flat_map(|c| [&c.file, &c.robot_file, &c.model_file])
        .collect();
    for name in [
        "planning.md",
        "peak-muscle-vs-baseline.svg",
        "peak-muscle-vs-baseline.png",
    ] {
        refuse_input(&out.join(name), &inputs)?;
    }
    ensure_dir(out)?;
    let reports = cases
        .par_iter()
        .map(|case| {
            let mut finished = 0;
            plan_case(case, planners, &out.join(&case.name), |done, _, _| {
                while finished < done {
                    finished += 1;
                    planned();
                }
            })
        })
        .collect::<Result<Vec<_>, Error>>()?;
    write_benchmark(&reports, out, command)?;
    Ok(reports)
}

/// Write `planning.md` and the figure into `out` (each case's own outputs are in
/// `out/<case>/`); returns the written files.
pub fn write_benchmark(
    reports: &[PlanReport],
    out: &Path,
    command: &str,
) -> Result<Vec<PathBuf>, Error> {
    let md = out.join("planning.md");
    write_atomic(&md, benchmark_markdown(reports, command).as_bytes())?;
    let mut written = vec![md];
    let summaries = summarize(reports);
    if summaries.is_empty() || !figure_drawn(&summaries) {
        return Ok(written);
    }
    let groups = summaries
        .iter()
        .map(|s| {
            let values: Vec<f64> = reports
                .iter()
                .filter_map(|r| {
                    Some(measures(r, s.planner)?.0 / measures(r, PlannerKind::Baseline)?.0)
                })
                .collect();
            BarGroup {
                name: s.planner.name().to_string(),
                intervals: vec![[f64::NAN; 2]; values.len()],
                values,
            }
        })
        .collect();
    let spec = BarChartSpec {
        title: "Peak muscle force relative to baseline".into(),
        panels: vec![BarPanel {
            title: "Replayed paths, every case".into(),
            labels: reports.iter().map(|r| r.case.clone()).collect(),
            groups,
        }],
        columns: 1,
        x_label: "peak muscle force / the baseline's (1: no lower)".into(),
    };
    written.extend(
        bar_chart(&spec, &out.join("peak-muscle-vs-baseline"))
            .map_err(|e| Error::output(out, e))?,
    );
    Ok(written)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::planning::replay::ReplayReport;
    use crate::planning::PlannerOutcome;

    fn outcome(planner: PlannerKind, peak: Option<f64>, clearance: f64) -> PlannerOutcome {
        PlannerOutcome {
            planner,
            planning_time_s: 1.0,
            failure: peak.is_none().then(|| "no path".to_string()),
            experiments: Vec::new(),
            planner_objective: None,
            replay: peak.map(|p| ReplayReport {
                peak_muscle_force_n: p,
                peak_rod_force_n: 2.0 * p,
                min_clearance_mm: clearance,
                path_length_mm: 40.0,
                duration_s: 9.0,
                constraints: Vec::new(),
                run_error: None,
                all_held: true,
            }),
            along_path: Vec::new(),
        }
    }

    fn report(case: &str, base: f64, opt: Option<f64>, clearances: [f64; 2]) -> PlanReport {
        PlanReport {
            case: case.into(),
            displacement: [10.0, 10.0, 5.0, 10.0],
            planners: vec![
                outcome(PlannerKind::Baseline, Some(base), clearances[0]),
                outcome(PlannerKind::Optimize, opt, clearances[1]),
            ],
        }
    }

    #[test]
    fn reductions_against_the_baseline_by_hand() {
        // Reductions 1 - 50/100 = 0.5 and 1 - 150/200 = 0.25; the second case's clearance is
        // 0.0004 mm lower (equal to the table's digit), the third's 0.01 mm lower.
        let reports = [
            report("a", 100.0, Some(50.0), [1.0, 1.2]),
            report("b", 200.0, Some(150.0), [1.0, 0.9996]),
            report("c", 80.0, Some(60.0), [1.0, 0.99]),
        ];
        let s = summarize(&reports);
        assert_eq!(s.len(), 1);
        assert_eq!(s[0].planner, PlannerKind::Optimize);
        assert_eq!(s[0].compared, 3);
        assert!((s[0].mean_reduction - (0.5 + 0.25 + 0.25) / 3.0).abs() < 1e-15);
        assert_eq!(s[0].worst_reduction, (0.25, "b".to_string()));
        assert_eq!(s[0].clearance_equal_or_better, 2);
        assert!(figure_drawn(&s));
        let md = benchmark_markdown(&reports, "reductio plan a b c");
        assert!(
            md.contains("| optimize | 3 | 33% | 25% (b) | 2 of 3 | 3 of 3 |"),
            "{md}"
        );
        assert!(!timing_table(&reports).is_empty() && !md.contains("planning time"));
    }

    #[test]
    fn a_missing_path_is_not_compared_and_draws_no_figure() {
        let reports = [
            report("a", 100.0, Some(50.0), [1.0, 1.2]),
            report("b", 200.0, None, [1.0, 1.0]),
        ];
        let s = summarize(&reports);
        assert_eq!((s[0].compared, s[0].all_held), (1, 1));
        assert!(!figure_drawn(&s));
        let md = benchmark_markdown(&reports, "reductio plan a b");
        assert!(
            md.contains("no path: no path") && md.contains("No figure"),
            "{md}"
        );
    }
}
