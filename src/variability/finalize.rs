//! The derived outputs of a complete Monte Carlo run, computed from its raw files only
//! (`samples.csv`, `bands.bin`), so an unsharded run and a merge of shards write the same bytes.

use crate::error::Error;
use serde::Serialize;
use std::collections::HashMap;
use std::path::Path;

use super::montecarlo::{nominal, Row};
use super::sketch::Bands;
use super::study::Study;

/// The band percentiles written to `bands.csv` and drawn in the figures.
pub const PERCENTILES: [u64; 3] = [5, 50, 95];

/// `summary.json`.
#[derive(Debug, Serialize)]
pub struct Summary {
    /// Study name.
    pub study: String,
    /// Experiment name.
    pub experiment: String,
    /// Seed.
    pub seed: u64,
    /// Samples drawn.
    pub samples: u64,
    /// Samples that ran to the end of the path.
    pub succeeded: u64,
    /// Samples that failed numerically (see `failures`).
    pub failed: u64,
    /// The declared parameters and their distributions.
    pub parameters: Vec<super::study::Parameter>,
    /// Scalar draws (labels, in stream order).
    pub scalars: Vec<String>,
    /// How the bands were computed, and their error bound.
    pub band_estimator: &'static str,
    /// How percentiles of the peaks were computed.
    pub percentile_definition: &'static str,
    /// Per limit: how often it was crossed.
    pub limits: Vec<LimitSummary>,
    /// Per check: how often it passed.
    pub checks: Vec<CheckSummary>,
    /// Every numeric column of `samples.csv` (peaks, growth rates).
    pub outputs: Vec<OutputSummary>,
    /// The failed samples.
    pub failures: Vec<Failure>,
}

/// One limit.
#[derive(Debug, Serialize)]
pub struct LimitSummary {
    /// Name.
    pub name: String,
    /// Crossed by the nominal patient.
    pub nominal_crossed: bool,
    /// Succeeded samples that crossed it at some time.
    pub crossed: u64,
    /// `crossed / succeeded`.
    pub probability: f64,
    /// Wilson 95 % interval of the probability.
    pub probability_95: [f64; 2],
    /// Samples for which it was the first limit crossed.
    pub first_crossed: u64,
}

/// One check.
#[derive(Debug, Serialize)]
pub struct CheckSummary {
    /// Name.
    pub name: String,
    /// Passed for the nominal patient.
    pub nominal_passed: bool,
    /// Succeeded samples where it passed.
    pub passed: u64,
    /// `passed / succeeded`.
    pub pass_rate: f64,
}

/// Statistics of one output column.
#[derive(Debug, Serialize)]
pub struct OutputSummary {
    /// Column of `samples.csv`.
    pub column: String,
    /// Nominal patient.
    pub nominal: f64,
    /// Mean.
    pub mean: f64,
    /// Smallest.
    pub min: f64,
    /// 5 %.
    pub p5: f64,
    /// Median.
    pub p50: f64,
    /// 95 %.
    pub p95: f64,
    /// Largest.
    pub max: f64,
}

/// A failed sample.
#[derive(Debug, Serialize)]
pub struct Failure {
    /// Sample index.
    pub sample: u64,
    /// Why.
    pub reason: String,
}

const BAND_ESTIMATOR: &str = "exact mergeable log-linear histograms per output time and force \
(sign, binary exponent and the top 7 mantissa bits: 128 buckets per octave); a percentile is \
the midpoint of the bucket holding the nearest-rank order statistic, within 2^-8 = 0.39 % of it \
(absolute 2^-20 N below 2^-20 N)";
const PERCENTILE_DEFINITION: &str = "nearest rank: the p-th percentile of n values is the \
ceil(p n / 100)-th smallest (exact, from samples.csv)";

/// Wilson score interval (95 %) for `k` successes in `n` trials.
fn wilson(k: u64, n: u64) -> [f64; 2] {
    if n == 0 {
        return [0.0, 1.0];
    }
    let z = 1.959963984540054f64;
    let (k, n) = (k as f64, n as f64);
    let p = k / n;
    let d = 1.0 + z * z / n;
    let c = (p + z * z / (2.0 * n)) / d;
    let h = z * (p * (1.0 - p) / n + z * z / (4.0 * n * n)).sqrt() / d;
    [(c - h).max(0.0), (c + h).min(1.0)]
}

/// Nearest-rank percentile of sorted values.
pub fn percentile(sorted: &[f64], p: u64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let rank = ((p * sorted.len() as u64).div_ceil(100)).max(1) as usize;
    sorted[rank - 1]
}

fn bad(path: &Path, e: impl std::fmt::Display) -> Error {
    Error::output(path, e.to_string())
}

/// Write `summary.json`, `bands.csv` and the band figures into `dir`, from its raw files.
pub fn finalize(dir: &Path, study: &Study) -> Result<(), Error> {
    let exp = &study.experiment;
    let (nominal_outcome, nominal_run) = nominal(study)?;
    let nominal_row = Row {
        index: 0,
        values: study.nominal_values(),
        result: Ok(nominal_outcome),
    };
    let header = super::montecarlo::header(study);
    let nominal_bytes = super::montecarlo::render_rows(study, std::slice::from_ref(&nominal_row))?;
    let mut nominal_reader = csv::Reader::from_reader(nominal_bytes.as_slice());
    let nominal_fields: Vec<String> = nominal_reader
        .records()
        .next()
        .and_then(Result::ok)
        .map(|r| r.iter().map(str::to_string).collect())
        .unwrap_or_default();

    // samples.csv
    let samples_path = dir.join("samples.csv");
    let mut reader = csv::Reader::from_path(&samples_path).map_err(|e| bad(&samples_path, e))?;
    let col: HashMap<&str, usize> = header
        .iter()
        .enumerate()
        .map(|(i, h)| (h.as_str(), i))
        .collect();
    let numeric: Vec<usize> = header
        .iter()
        .enumerate()
        .skip(2 + study.scalars.len())
        .filter(|(_, h)| h.ends_with("_force_n") || h.ends_with("_n_per_s"))
        .map(|(i, _)| i)
        .collect();
    let check_cols: Vec<usize> = (1..=exp.checks.len())
        .map(|k| col[format!("check{k}_passed").as_str()])
        .collect();
    let limit_cols: Vec<usize> = (1..=study.limits.len())
        .map(|k| col[format!("limit{k}_crossed").as_str()])
        .collect();
    let first_col = col["first_limit"];
    let mut values: Vec<Vec<f64>> = vec![Vec::new(); numeric.len()];
    let mut passed = vec![0u64; check_cols.len()];
    let mut crossed = vec![0u64; limit_cols.len()];
    let mut first = vec![0u64; limit_cols.len()];
    let (mut samples, mut succeeded) = (0u64, 0u64);
    let mut failures = Vec::new();
    for rec in reader.records() {
        let rec = rec.map_err(|e| bad(&samples_path, e))?;
        samples += 1;
        let status = rec.get(1).unwrap_or("");
        if status != "ok" {
            failures.push(Failure {
                sample: rec.get(0).and_then(|s| s.parse().ok()).unwrap_or(0),
                reason: status.trim_start_matches("failed: ").to_string(),
            });
            continue;
        }
        succeeded += 1;
        for (v, &c) in values.iter_mut().zip(&numeric) {
            let x: f64 = rec
                .get(c)
                .and_then(|s| s.parse().ok())
                .ok_or_else(|| bad(&samples_path, format!("bad number in column {}", header[c])))?;
            v.push(x);
        }
        for (p, &c) in passed.iter_mut().zip(&check_cols) {
            *p += u64::from(rec.get(c) == Some("true"));
        }
        for (p, &c) in crossed.iter_mut().zip(&limit_cols) {
            *p += u64::from(rec.get(c) == Some("true"));
        }
        if let Some(name) = rec.get(first_col).filter(|s| !s.is_empty()) {
            if let Some(l) = study.limits.iter().position(|l| l.name == name) {
                first[l] += 1;
            }
        }
    }
    let rate = |k: u64| {
        if succeeded > 0 {
            k as f64 / succeeded as f64
        } else {
            f64::NAN
        }
    };
    let outputs = numeric
        .iter()
        .zip(values.iter_mut())
        .map(|(&c, v)| {
            v.sort_by(f64::total_cmp);
            let mean = v.iter().sum::<f64>() / v.len() as f64;
            OutputSummary {
                column: header[c].clone(),
                nominal: nominal_fields
                    .get(c)
                    .and_then(|s| s.parse().ok())
                    .unwrap_or(f64::NAN),
                mean,
                min: v.first().copied().unwrap_or(f64::NAN),
                p5: percentile(v, 5),
                p50: percentile(v, 50),
                p95: percentile(v, 95),
                max: v.last().copied().unwrap_or(f64::NAN),
            }
        })
        .collect();
    let nominal_flag = |c: usize| nominal_fields.get(c).map(String::as_str) == Some("true");
    let summary = Summary {
        study: study.name.clone(),
        experiment: exp.name.clone(),
        seed: study.seed,
        samples,
        succeeded,
        failed: samples - succeeded,
        parameters: study.parameters.clone(),
        scalars: study.scalars.iter().map(|s| s.label.clone()).collect(),
        band_estimator: BAND_ESTIMATOR,
        percentile_definition: PERCENTILE_DEFINITION,
        limits: study
            .limits
            .iter()
            .enumerate()
            .map(|(l, limit)| LimitSummary {
                name: limit.name.clone(),
                nominal_crossed: nominal_flag(limit_cols[l]),
                crossed: crossed[l],
                probability: rate(crossed[l]),
                probability_95: wilson(crossed[l], succeeded),
                first_crossed: first[l],
            })
            .collect(),
        checks: study
            .check_names()
            .iter()
            .enumerate()
            .map(|(k, name)| CheckSummary {
                name: name.to_string(),
                nominal_passed: nominal_flag(check_cols[k]),
                passed: passed[k],
                pass_rate: rate(passed[k]),
            })
            .collect(),
        outputs,
        failures,
    };
    let json = serde_json::to_string_pretty(&summary).map_err(|e| bad(dir, e))?;
    std::fs::write(dir.join("summary.json"), json + "\n")
        .map_err(|e| bad(&dir.join("summary.json"), e))?;

    // bands.csv
    let bands_path = dir.join("bands.bin");
    let file = std::fs::File::open(&bands_path).map_err(|e| bad(&bands_path, e))?;
    let bands = Bands::read(std::io::BufReader::new(file)).map_err(|e| bad(&bands_path, e))?;
    let channels = channel_names(study);
    if bands.times() != nominal_run.samples.len() || bands.channels() != channels.len() {
        return Err(bad(
            &bands_path,
            "band shape does not match the study's path",
        ));
    }
    let mut w = csv::Writer::from_writer(Vec::new());
    let mut head = vec![
        crate::schema::TIME.to_string(),
        crate::schema::ACTION.into(),
        crate::schema::ACTION_KIND.into(),
        "progress".into(),
        "progress_unit".into(),
    ];
    for c in &channels {
        head.push(format!("{c}_nominal"));
        for p in PERCENTILES {
            head.push(format!("{c}_p{p}"));
        }
    }
    w.write_record(&head).map_err(|e| bad(dir, e))?;
    for (t, s) in nominal_run.samples.iter().enumerate() {
        let (kind, unit, scale) = crate::runner::progress_unit(&exp.path.actions[s.action].motion);
        let mut row = vec![
            s.time.to_string(),
            (s.action + 1).to_string(),
            kind.to_string(),
            (s.progress * scale).to_string(),
            unit.to_string(),
        ];
        let nominal_values = s.leg_forces.iter().chain(&s.muscle_forces);
        for (c, &nv) in nominal_values.enumerate() {
            row.push(nv.to_string());
            for p in PERCENTILES {
                row.push(bands.percentile(t, c, p).to_string());
            }
        }
        w.write_record(&row).map_err(|e| bad(dir, e))?;
    }
    let bytes = w.into_inner().map_err(|e| bad(dir, e))?;
    std::fs::write(dir.join("bands.csv"), bytes).map_err(|e| bad(&dir.join("bands.csv"), e))?;

    if exp.figures {
        super::figures::write_band_figures(&dir.join("bands.csv"), dir, study, succeeded)
            .map_err(|e| bad(dir, e))?;
    }
    Ok(())
}

/// Band channel names: `leg1_force_n` .. `legN_force_n` (N the robot's actuators), then
/// `NAME_force_n` per muscle ([`crate::schema`]).
pub fn channel_names(study: &Study) -> Vec<String> {
    let exp = &study.experiment;
    let mut c: Vec<String> = (0..exp.robot.actuator_count())
        .map(crate::schema::leg_force)
        .collect();
    c.extend(
        exp.model
            .muscles
            .iter()
            .map(|m| crate::schema::muscle_force(&m.name)),
    );
    c
}
