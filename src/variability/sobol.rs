//! `reductio sobol`: global sensitivity of the checkpoint and per-action peaks of a study, by
//! Saltelli sampling (see [`super::saltelli`] for the estimators).
//!
//! **Factors.** Sobol indices need independent factors. A factor is a group of the study's
//! scalar draws: with `--by parameter` (the default) every scalar of one declared parameter (all
//! muscles' `L_ts` of a per-muscle parameter are one factor), with `--by scalar` each scalar
//! (one muscle's `L_ts`). Scalars coupled by a correlated group (a Gaussian copula) are always
//! in the same factor, merged if need be (the factor's label joins its members' with `+`): the
//! copula instances are independent of one another, so the indices stay well defined.
//!
//! **Design.** Row `j` of `A` and `B` comes from stream `j` of the study's ChaCha8 generator:
//! its first `k` uniforms (one per scalar, in stream order) are `A`'s row, the next `k` are
//! `B`'s. Each of the `d + 2` rows `A`, `B`, `A_B^(i)` goes through the copulas and the
//! marginals' inverse CDFs as a Monte Carlo draw does ([`Study::values_from_uniforms`]), then
//! through the same per-patient inverse dynamics ([`super::engine::evaluate`]). Results are
//! the same on any machine and thread count.
//!
//! **Outputs** (per checkpoint and per action: the peak |leg force| and the peak muscle force,
//! named as the `samples.csv` columns of `reductio montecarlo`): `sobol.csv` (one row per
//! output and factor), `sobol.json` (the same with the design, means, variances and failures),
//! `sobol.svg/png` (bars of `S_i` and `S_Ti` with their 95 % intervals, one panel per output)
//! and `sensitivity.md` (the ranking, compared with Graham et al. 2008).
//!
//! A design row whose `d + 2` patients do not all run to the end of the path is left out
//! whole (estimators need every member of a row); the count and the first reason are in
//! `sobol.json`, and the command warns.

use crate::error::Error;
use crate::plots::{bar_chart, BarChartSpec, BarGroup, BarPanel};
use rayon::prelude::*;
use serde::Serialize;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};

use super::distribution::Stream;
use super::engine::{evaluate, Outcome, PathTable, Workspace};
use super::montecarlo::{Finished, OutputTarget};
use super::saltelli::{sobol_indices, Indices};
use super::study::{load_study, Study, Target};

/// Default number of bootstrap resamples.
pub const DEFAULT_BOOTSTRAP: usize = 500;

/// How scalars are grouped into factors.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum Grouping {
    /// One factor per declared parameter.
    #[default]
    Parameter,
    /// One factor per scalar draw.
    Scalar,
}

impl std::str::FromStr for Grouping {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "parameter" => Ok(Self::Parameter),
            "scalar" => Ok(Self::Scalar),
            _ => Err(format!("expected `parameter` or `scalar`, got '{s}'")),
        }
    }
}

/// A factor: independent of every other factor.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Factor {
    /// Label (a parameter name, a scalar label, or members joined with `+`).
    pub label: String,
    /// Scalars (indices into [`Study::scalars`]).
    pub scalars: Vec<usize>,
    /// What its scalars change: catalogue name and `factor` or `offset`, once each.
    pub changes: Vec<String>,
    /// Whether every scalar is a rest length (`L_ts` or `L0`), Graham et al. 2008's finding.
    pub rest_length: bool,
}

/// The factors of `study` under `grouping`, in stream order of their first scalar.
pub fn factors(study: &Study, grouping: Grouping) -> Vec<Factor> {
    let k = study.scalars.len();
    // Union-find over scalars: a group per parameter or per scalar, then per copula.
    let mut parent: Vec<usize> = (0..k).collect();
    fn root(p: &mut [usize], mut i: usize) -> usize {
        while p[i] != i {
            p[i] = p[p[i]];
            i = p[i];
        }
        i
    }
    let join = |p: &mut Vec<usize>, a: usize, b: usize| {
        let (ra, rb) = (root(p, a), root(p, b));
        if ra != rb {
            p[ra.max(rb)] = ra.min(rb);
        }
    };
    if grouping == Grouping::Parameter {
        for a in 0..k {
            for b in a + 1..k {
                if study.scalars[a].parameter == study.scalars[b].parameter {
                    join(&mut parent, a, b);
                }
            }
        }
    }
    for c in &study.copulas {
        for w in c.members.windows(2) {
            join(&mut parent, w[0], w[1]);
        }
    }
    let mut groups: Vec<(usize, Vec<usize>)> = Vec::new();
    for s in 0..k {
        let r = root(&mut parent, s);
        match groups.iter_mut().find(|(g, _)| *g == r) {
            Some((_, m)) => m.push(s),
            None => groups.push((r, vec![s])),
        }
    }
    groups
        .into_iter()
        .map(|(_, scalars)| {
            let mut names: Vec<String> = Vec::new();
            let mut changes: Vec<String> = Vec::new();
            for &s in &scalars {
                let sc = &study.scalars[s];
                let p = &study.parameters[sc.parameter];
                let mode = match p.mode {
                    super::study::Mode::Factor => "factor",
                    super::study::Mode::Offset => "offset",
                };
                let change = format!("{} {mode}", p.target.catalogue_name());
                if !changes.contains(&change) {
                    changes.push(change);
                }
                let name = match grouping {
                    Grouping::Parameter => study.parameters[sc.parameter].name.clone(),
                    Grouping::Scalar => sc.label.clone(),
                };
                if !names.contains(&name) {
                    names.push(name);
                }
            }
            let rest_length = scalars.iter().all(|&s| {
                matches!(
                    study.parameters[study.scalars[s].parameter].target,
                    Target::TendonSlackLength | Target::OptimalFibreLength
                )
            });
            Factor {
                label: names.join("+"),
                scalars,
                changes,
                rest_length,
            }
        })
        .collect()
}

/// Names of the outputs, in order (the `samples.csv` columns of `reductio montecarlo`).
pub fn output_names(study: &Study) -> Vec<String> {
    let exp = &study.experiment;
    let mut names = Vec::new();
    for cp in &exp.checkpoints {
        names.push(format!("{}_peak_leg_force_n", cp.name));
        names.push(format!("{}_peak_muscle_force_n", cp.name));
    }
    for k in 1..=exp.path.actions.len() {
        names.push(format!("action{k}_peak_leg_force_n"));
        names.push(format!("action{k}_peak_muscle_force_n"));
    }
    names
}

fn outputs_of(o: &Outcome) -> Vec<f64> {
    let mut v = Vec::new();
    for (l, m) in o.checkpoint_leg.iter().zip(&o.checkpoint_muscle) {
        v.push(l.0);
        v.push(m.0);
    }
    for (l, m) in o.action_leg.iter().zip(&o.action_muscle) {
        v.push(l.0);
        v.push(m.0);
    }
    v
}

/// Row `j` of `A` and of `B`: the first and the next `k` uniforms of stream `j`.
pub fn design_row(seed: u64, j: u64, k: usize) -> (Vec<f64>, Vec<f64>) {
    let mut s = Stream::new(seed, j);
    let a = (0..k).map(|_| s.uniform()).collect();
    let b = (0..k).map(|_| s.uniform()).collect();
    (a, b)
}

/// The outputs of every member of design row `j` (`A`, `B`, then `A_B^(i)` per factor), or why
/// one of them failed.
fn evaluate_row(
    study: &Study,
    table: &PathTable,
    factors: &[Factor],
    j: u64,
    ws: &mut Workspace,
) -> Result<Vec<Vec<f64>>, String> {
    let (a, b) = design_row(study.seed, j, study.scalars.len());
    let mut members = vec![a.clone(), b.clone()];
    for f in factors {
        let mut ab = a.clone();
        for &s in &f.scalars {
            ab[s] = b[s];
        }
        members.push(ab);
    }
    members
        .into_iter()
        .map(|u| {
            let values = study.values_from_uniforms(u);
            let patient = study.patient(&values)?;
            evaluate(study, table, &patient, ws, false).map(|o| outputs_of(&o))
        })
        .collect()
}

/// One output's indices, as written.
#[derive(Debug, Clone, Serialize)]
pub struct OutputIndices {
    /// Output name.
    pub output: String,
    /// The nominal patient's value.
    pub nominal: f64,
    /// Mean, variance and per-factor indices.
    #[serde(flatten)]
    pub indices: Indices,
}

/// `sobol.json`.
#[derive(Debug, Clone, Serialize)]
pub struct SobolReport {
    /// Study name.
    pub study: String,
    /// Experiment name.
    pub experiment: String,
    /// Seed.
    pub seed: u64,
    /// `N`: rows of `A` and `B`.
    pub base_samples: u64,
    /// Patients evaluated, `N (d + 2)`.
    pub evaluations: u64,
    /// Rows left out because one of their patients failed.
    pub failed_rows: u64,
    /// The first failure's row and reason.
    pub first_failure: Option<(u64, String)>,
    /// Bootstrap resamples.
    pub bootstrap: usize,
    /// How scalars were grouped.
    pub grouping: Grouping,
    /// The declared parameters and their distributions.
    pub parameters: Vec<super::study::Parameter>,
    /// Scalar labels, in stream order.
    pub scalars: Vec<String>,
    /// The factors.
    pub factors: Vec<Factor>,
    /// Estimators, in words.
    pub estimators: &'static str,
    /// Per output.
    pub outputs: Vec<OutputIndices>,
}

const ESTIMATORS: &str = "Saltelli design (A, B: rows of stream j, first and next k uniforms; \
A_B^(i): A with factor i's columns from B); V = variance of f_A and f_B; first order S_i = \
mean(f_B (f_AB^(i) - f_A)) / V (Saltelli et al. 2010); total S_Ti = mean((f_A - f_AB^(i))^2) / \
(2 V) (Jansen 1999); 95 % intervals: 2.5 and 97.5 % nearest-rank percentiles of bootstrap \
resamples of the rows (resample r from stream 2^63 + r)";

/// Evaluate the design over all cores. `None` when `stop` was raised.
pub fn compute(
    study: &Study,
    samples: u64,
    bootstrap: usize,
    grouping: Grouping,
    stop: &AtomicBool,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<Option<SobolReport>, Error> {
    let table = PathTable::new(study);
    let factors = factors(study, grouping);
    let names = output_names(study);
    let done = AtomicU64::new(0);
    let rows: Vec<Option<Result<Vec<Vec<f64>>, String>>> = (0..samples)
        .into_par_iter()
        .map_init(Workspace::default, |ws, j| {
            if stop.load(Ordering::Relaxed) {
                return None;
            }
            let r = evaluate_row(study, &table, &factors, j, ws);
            progress(done.fetch_add(1, Ordering::Relaxed) + 1);
            Some(r)
        })
        .collect();
    if stop.load(Ordering::Relaxed) || rows.iter().any(Option::is_none) {
        return Ok(None);
    }
    let d = factors.len();
    let n_out = names.len();
    // f[output][member][row]
    let mut f = vec![vec![Vec::with_capacity(samples as usize); d + 2]; n_out];
    let mut failed_rows = 0;
    let mut first_failure = None;
    for (j, r) in rows.into_iter().flatten().enumerate() {
        match r {
            Ok(members) => {
                for (m, outs) in members.iter().enumerate() {
                    for (o, &y) in outs.iter().enumerate() {
                        f[o][m].push(y);
                    }
                }
            }
            Err(reason) => {
                failed_rows += 1;
                first_failure.get_or_insert((j as u64, reason));
            }
        }
    }
    if failed_rows == samples {
        return Err(Error::Numerical(crate::error::NumericalError::Other {
            time: 0.0,
            reason: format!(
                "every design row failed; the first: {}",
                first_failure.map_or(String::new(), |f| f.1)
            ),
        }));
    }
    let (nominal, _) = super::montecarlo::nominal(study)?;
    let nominal = outputs_of(&nominal);
    let outputs = names
        .iter()
        .enumerate()
        .map(|(o, name)| {
            let fo = &f[o];
            OutputIndices {
                output: name.clone(),
                nominal: nominal[o],
                indices: sobol_indices(&fo[0], &fo[1], &fo[2..], bootstrap, study.seed),
            }
        })
        .collect();
    Ok(Some(SobolReport {
        study: study.name.clone(),
        experiment: study.experiment.name.clone(),
        seed: study.seed,
        base_samples: samples,
        evaluations: samples * (d as u64 + 2),
        failed_rows,
        first_failure,
        bootstrap,
        grouping,
        parameters: study.parameters.clone(),
        scalars: study.scalars.iter().map(|s| s.label.clone()).collect(),
        factors,
        estimators: ESTIMATORS,
        outputs,
    }))
}

/// `sobol.csv`.
fn render_csv(r: &SobolReport) -> Result<Vec<u8>, Error> {
    let err = |e: csv::Error| Error::output("sobol.csv", e);
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record([
        "output",
        "factor",
        "first_order",
        "first_order_lo95",
        "first_order_hi95",
        "total",
        "total_lo95",
        "total_hi95",
        "output_mean",
        "output_variance",
    ])
    .map_err(err)?;
    for o in &r.outputs {
        for (f, ix) in r.factors.iter().zip(&o.indices.factors) {
            w.write_record([
                o.output.clone(),
                f.label.clone(),
                ix.first_order.to_string(),
                ix.first_order_ci[0].to_string(),
                ix.first_order_ci[1].to_string(),
                ix.total.to_string(),
                ix.total_ci[0].to_string(),
                ix.total_ci[1].to_string(),
                o.indices.mean.to_string(),
                o.indices.variance.to_string(),
            ])
            .map_err(err)?;
        }
    }
    w.into_inner().map_err(|e| Error::output("sobol.csv", e))
}

/// Factor order by decreasing total index of output `o` (ties: declaration order).
fn ranking(r: &SobolReport, o: usize) -> Vec<usize> {
    let ix = &r.outputs[o].indices.factors;
    let mut order: Vec<usize> = (0..r.factors.len()).collect();
    order.sort_by(|&a, &b| ix[b].total.total_cmp(&ix[a].total).then(a.cmp(&b)));
    order
}

fn round3(x: f64) -> String {
    format!("{:.3}", x)
}

/// `sensitivity.md`: the ranking per output and the comparison with Graham et al. 2008.
fn render_markdown(r: &SobolReport, command: &str) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "# Global sensitivity of the peak forces: {}\n\nGENERATED by `{command}`; do not edit.\n",
        r.study
    );
    let _ = writeln!(
        s,
        "Sobol indices of the peak rod (leg) force and the peak muscle force at each checkpoint \
         and in each action of `{}`, over the parameter distributions of study `{}` \
         (seed {}), by Saltelli sampling: N = {} base rows, {} patients (inverse dynamics along \
         the whole path), {} bootstrap resamples for the 95 % intervals. First order `S1` \
         (Saltelli 2010): the share of the output's variance a factor explains alone; total \
         `ST` (Jansen): the share it takes part in, interactions included. Factors are grouped \
         by {}.\n",
        r.experiment,
        r.study,
        r.seed,
        r.base_samples,
        r.evaluations,
        r.bootstrap,
        match r.grouping {
            Grouping::Parameter => "declared parameter (a per-muscle parameter is one factor)",
            Grouping::Scalar => "scalar draw",
        }
    );
    if r.failed_rows > 0 {
        let _ = writeln!(
            s,
            "**{} of {} design rows failed numerically and are left out** (first: row {}).\n",
            r.failed_rows,
            r.base_samples,
            r.first_failure.as_ref().map_or(0, |f| f.0)
        );
    }
    let _ = writeln!(s, "![Sobol indices](sobol.png)\n");
    let _ = writeln!(
        s,
        "## Factors\n\n| factor | scalars | what |\n|---|---|---|"
    );
    for f in &r.factors {
        let _ = writeln!(
            s,
            "| {} | {} | {} |",
            f.label,
            f.scalars.len(),
            f.changes.join(", ")
        );
    }
    let _ = writeln!(s, "\n## Ranking by total index\n");
    let _ = writeln!(
        s,
        "| output | mean (N) | sd (N) | first | ST [95 %] | S1 [95 %] | second | ST [95 %] |\n\
         |---|---|---|---|---|---|---|---|"
    );
    let mut rest_first = 0;
    for (o, out) in r.outputs.iter().enumerate() {
        let order = ranking(r, o);
        let ix = &out.indices.factors;
        let (a, b) = (order[0], order.get(1).copied());
        if r.factors[a].rest_length {
            rest_first += 1;
        }
        let ci =
            |x: f64, c: [f64; 2]| format!("{} [{}, {}]", round3(x), round3(c[0]), round3(c[1]));
        let _ = writeln!(
            s,
            "| {} | {:.1} | {:.1} | {} | {} | {} | {} | {} |",
            out.output,
            out.indices.mean,
            out.indices.variance.sqrt(),
            r.factors[a].label,
            ci(ix[a].total, ix[a].total_ci),
            ci(ix[a].first_order, ix[a].first_order_ci),
            b.map_or("-".into(), |b| r.factors[b].label.clone()),
            b.map_or("-".into(), |b| ci(ix[b].total, ix[b].total_ci)),
        );
    }
    let _ = writeln!(
        s,
        "\nEvery index with its interval: `sobol.csv`, `sobol.json`.\n"
    );
    let _ = writeln!(s, "## Compared with Graham et al. 2008\n");
    let rest: Vec<&str> = r
        .factors
        .iter()
        .filter(|f| f.rest_length)
        .map(|f| f.label.as_str())
        .collect();
    let _ = writeln!(
        s,
        "Graham et al. (J Orthop Res 2008;26:1159-65) found in a Monte Carlo study of a \
         fractured femur that the deforming force is most sensitive to the muscles' rest \
         lengths. Here the rest-length factors are {}. A rest-length factor has the largest \
         total index for **{} of {} outputs**.",
        if rest.is_empty() {
            "none (the study varies no rest length)".to_string()
        } else {
            rest.iter()
                .map(|l| format!("`{l}`"))
                .collect::<Vec<_>>()
                .join(", ")
        },
        rest_first,
        r.outputs.len()
    );
    let _ = writeln!(
        s,
        "The ranking depends on the declared spreads (the study file's assumptions, not \
         measurements): a factor's index grows with its spread."
    );
    s
}

/// `sobol.svg` / `sobol.png`: per output, bars of `ST` and `S1` with their intervals, factors
/// sorted by `ST`.
fn write_figure(r: &SobolReport, dir: &Path) -> Result<Vec<PathBuf>, Error> {
    let panels = r
        .outputs
        .iter()
        .enumerate()
        .map(|(o, out)| {
            let order = ranking(r, o);
            let ix = &out.indices.factors;
            BarPanel {
                title: out.output.trim_end_matches("_n").replace('_', " "),
                labels: order.iter().map(|&i| r.factors[i].label.clone()).collect(),
                groups: vec![
                    BarGroup {
                        name: "total ST".into(),
                        values: order.iter().map(|&i| ix[i].total).collect(),
                        intervals: order.iter().map(|&i| ix[i].total_ci).collect(),
                    },
                    BarGroup {
                        name: "first order S1".into(),
                        values: order.iter().map(|&i| ix[i].first_order).collect(),
                        intervals: order.iter().map(|&i| ix[i].first_order_ci).collect(),
                    },
                ],
            }
        })
        .collect();
    let spec = BarChartSpec {
        title: format!(
            "Sobol indices of the peak forces, {} (N = {}, 95 % bootstrap intervals)",
            r.study, r.base_samples
        ),
        panels,
        columns: 4,
        x_label: "index".into(),
    };
    bar_chart(&spec, &dir.join("sobol")).map_err(|e| Error::output(dir.join("sobol.svg"), e))
}

/// `reductio sobol STUDY --samples N --out DIR`: compute and write everything (whole or not at
/// all). `command` is the command line written into `sensitivity.md`.
#[allow(clippy::too_many_arguments)]
pub fn run_sobol(
    study_file: &Path,
    samples: u64,
    bootstrap: usize,
    grouping: Grouping,
    out: &Path,
    command: &str,
    stop: &AtomicBool,
    progress: &(dyn Fn(u64, u64) + Sync),
) -> Result<Finished, Error> {
    if samples < 2 {
        return Err(usage("--samples", "expected at least 2 base samples"));
    }
    if bootstrap == 0 {
        return Err(usage("--bootstrap", "expected at least 1 resample"));
    }
    let study = load_study(study_file)?;
    let target = OutputTarget::check(out, &study)?;
    let Some(report) = compute(&study, samples, bootstrap, grouping, stop, &|d| {
        progress(d, samples)
    })?
    else {
        return Ok(Finished::Interrupted);
    };
    let tmp = target.begin()?;
    let dir = tmp.path();
    let json = serde_json::to_string_pretty(&report).map_err(|e| Error::output(dir, e))?;
    let write = |name: &str, bytes: &[u8]| {
        std::fs::write(dir.join(name), bytes).map_err(|e| Error::output(dir.join(name), e))
    };
    write("sobol.json", (json + "\n").as_bytes())?;
    write("sobol.csv", &render_csv(&report)?)?;
    write(
        "sensitivity.md",
        render_markdown(&report, command).as_bytes(),
    )?;
    write_figure(&report, dir)?;
    if stop.load(Ordering::Relaxed) {
        return Ok(Finished::Interrupted);
    }
    target.commit(tmp)?;
    Ok(Finished::Written {
        dir: out.to_path_buf(),
        samples: report.evaluations,
        failed: report.failed_rows,
    })
}

fn usage(field: &str, message: impl Into<String>) -> Error {
    Error::Input(crate::error::InputError {
        file: PathBuf::from("command line"),
        field: field.to_string(),
        location: None,
        message: message.into(),
    })
}
