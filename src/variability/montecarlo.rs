//! `reductio montecarlo` and `reductio merge`: virtual patients over all cores, in shards, and
//! the exact merge of shards.
//!
//! A run (or a shard of one) writes its *raw* results, from which everything else is derived:
//!
//! - `study.json`: which study, seed, total sample count and the range `[first, end)` of
//!   samples this directory holds;
//! - `samples.csv`: one row per sample in index order: the drawn values, the peaks per action
//!   and at each checkpoint (with the leg or muscle carrying them), each check's pass, each
//!   limit's crossing, the first limit crossed and when; a sample that failed numerically has
//!   `status` = `failed: <reason>` and empty result columns;
//! - `bands.bin`: the exact mergeable histograms of every leg and muscle force at every output
//!   time (see [`super::sketch`]).
//!
//! A complete run then *finalizes* from those files only: `summary.json` (exceedance
//! probabilities with Wilson 95 % intervals, check pass rates, percentiles of every peak),
//! `bands.csv` (nominal, 5, 50 and 95 % of every force along the path) and Figures 4-7 with
//! shaded 5-95 % bands. `reductio merge` concatenates the shards' rows, adds their histograms
//! and runs the same finalization, so its output is byte for byte that of the unsharded run.
//!
//! Outputs are built in a temporary directory beside the target and renamed into place at the
//! end; an interrupted or failed run leaves nothing behind.

use crate::error::{Error, InputError};
use crate::runner;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};

use super::engine::{evaluate, Outcome, PathTable, Workspace};
use super::sketch::{Accumulator, Bands};
use super::study::{load_study, Study};

/// A deterministic slice `index/count` of the samples.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// 0-based shard.
    pub index: u64,
    /// Number of shards, >= 1.
    pub count: u64,
}

impl std::str::FromStr for Shard {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        let (i, n) = s
            .split_once('/')
            .ok_or_else(|| format!("expected i/n (e.g. 0/4), got '{s}'"))?;
        let index: u64 = i
            .trim()
            .parse()
            .map_err(|_| format!("bad shard index '{i}'"))?;
        let count: u64 = n
            .trim()
            .parse()
            .map_err(|_| format!("bad shard count '{n}'"))?;
        if count == 0 || index >= count {
            return Err(format!("expected 0 <= i < n, got {index}/{count}"));
        }
        Ok(Self { index, count })
    }
}

impl Shard {
    /// Samples `[total i / n, total (i + 1) / n)`.
    pub fn range(self, total: u64) -> (u64, u64) {
        let at = |i: u64| (u128::from(total) * u128::from(i) / u128::from(self.count)) as u64;
        (at(self.index), at(self.index + 1))
    }
}

/// One sample's row.
#[derive(Debug, Clone)]
pub struct Row {
    /// Global sample index.
    pub index: u64,
    /// The drawn scalar values.
    pub values: Vec<f64>,
    /// The outcome, or why the sample failed.
    pub result: Result<Outcome, String>,
}

/// `study.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StudyRecord {
    /// The study file (absolute).
    pub study_file: PathBuf,
    /// Study name.
    pub name: String,
    /// Seed.
    pub seed: u64,
    /// Samples of the whole run.
    pub total_samples: u64,
    /// First sample held here.
    pub first_sample: u64,
    /// One past the last sample held here.
    pub end_sample: u64,
    /// Scalar labels, in stream order.
    pub scalars: Vec<String>,
}

/// Samples a worker takes at a time from the shared counter: small enough to keep both cores
/// busy to the end on a loaded machine, large enough that the counter is not contended.
const BLOCK: u64 = 8;

/// Run samples `[first, end)` of `study` over all cores. `progress` is called with the number of
/// samples finished so far; `None` when `stop` was raised (Ctrl-C).
///
/// One worker per thread, each with its own [`Workspace`] and band [`Accumulator`], takes blocks
/// of [`BLOCK`] samples from a shared counter until none are left; the rows are then put in
/// index order and the accumulators added. A sample's row depends only on its index, and the
/// histograms only on the multiset of keys, so the result is the same for any number of threads
/// and any interleaving.
pub fn simulate(
    study: &Study,
    table: &PathTable,
    first: u64,
    end: u64,
    stop: &AtomicBool,
    progress: &(dyn Fn(u64) + Sync),
) -> Option<(Vec<Row>, Bands)> {
    let channels = 6 + study.experiment.model.muscles.len();
    let n = end.saturating_sub(first);
    let workers = (rayon::current_num_threads() as u64).clamp(1, n.max(1));
    let next = AtomicU64::new(first);
    let done = AtomicU64::new(0);
    let parts: Vec<Option<(Vec<Row>, Accumulator)>> = (0..workers)
        .into_par_iter()
        .map(|_| {
            let mut ws = Workspace::default();
            let mut bands = Accumulator::new(table.len(), channels);
            let mut rows = Vec::new();
            loop {
                let a = next.fetch_add(BLOCK, Ordering::Relaxed);
                if a >= end {
                    break;
                }
                for index in a..a.saturating_add(BLOCK).min(end) {
                    if stop.load(Ordering::Relaxed) {
                        return None;
                    }
                    let values = study.draw(index);
                    let result = study
                        .patient(&values)
                        .and_then(|p| evaluate(study, table, &p, &mut ws, true));
                    if result.is_ok() {
                        bands.add_sample(&ws.keys);
                    }
                    rows.push(Row {
                        index,
                        values,
                        result,
                    });
                    progress(done.fetch_add(1, Ordering::Relaxed) + 1);
                }
            }
            Some((rows, bands))
        })
        .collect();
    let mut rows = Vec::with_capacity(n as usize);
    let mut bands: Option<Accumulator> = None;
    for p in parts {
        let (r, b) = p?;
        rows.extend(r);
        match &mut bands {
            None => bands = Some(b),
            Some(all) => all.absorb(b).ok()?,
        }
    }
    rows.sort_unstable_by_key(|r| r.index);
    let bands = bands.unwrap_or_else(|| Accumulator::new(table.len(), channels));
    Some((rows, bands.into_bands()))
}

/// The `samples.csv` header.
pub fn header(study: &Study) -> Vec<String> {
    let exp = &study.experiment;
    let mut h = vec!["sample".to_string(), "status".to_string()];
    h.extend(study.scalars.iter().map(|s| s.label.clone()));
    for k in 1..=exp.path.actions.len() {
        h.push(format!("action{k}_peak_leg_force_n"));
        h.push(format!("action{k}_peak_leg"));
        h.push(format!("action{k}_peak_muscle_force_n"));
        h.push(format!("action{k}_peak_muscle"));
        h.push(format!("action{k}_leg_force_growth_n_per_s"));
    }
    for cp in &exp.checkpoints {
        h.push(format!("{}_peak_leg_force_n", cp.name));
        h.push(format!("{}_peak_leg", cp.name));
        h.push(format!("{}_peak_muscle_force_n", cp.name));
        h.push(format!("{}_peak_muscle", cp.name));
    }
    h.extend((1..=exp.checks.len()).map(|k| format!("check{k}_passed")));
    h.extend((1..=study.limits.len()).map(|k| format!("limit{k}_crossed")));
    h.push("first_limit".into());
    h.push("first_limit_time_s".into());
    h
}

fn row_fields(study: &Study, row: &Row) -> Vec<String> {
    let names = &study.experiment.model.muscles;
    let width = header(study).len();
    let mut r = vec![row.index.to_string()];
    match &row.result {
        Err(reason) => r.push(format!("failed: {reason}")),
        Ok(_) => r.push("ok".into()),
    }
    r.extend(row.values.iter().map(|v| v.to_string()));
    if let Ok(o) = &row.result {
        for a in 0..o.action_leg.len() {
            r.push(o.action_leg[a].0.to_string());
            r.push((o.action_leg[a].1 + 1).to_string());
            r.push(o.action_muscle[a].0.to_string());
            r.push(names[o.action_muscle[a].1].name.clone());
            r.push(o.action_leg_growth[a].to_string());
        }
        for c in 0..o.checkpoint_leg.len() {
            r.push(o.checkpoint_leg[c].0.to_string());
            r.push((o.checkpoint_leg[c].1 + 1).to_string());
            r.push(o.checkpoint_muscle[c].0.to_string());
            r.push(names[o.checkpoint_muscle[c].1].name.clone());
        }
        r.extend(o.checks.iter().map(|b| b.to_string()));
        r.extend(o.crossed.iter().map(|b| b.to_string()));
        match o.first_limit {
            Some((l, t)) => {
                r.push(study.limits[l].name.clone());
                r.push(t.to_string());
            }
            None => {
                r.push(String::new());
                r.push(String::new());
            }
        }
    }
    r.resize(width, String::new());
    r
}

/// The rows as CSV (header first).
pub fn render_rows(study: &Study, rows: &[Row]) -> Result<Vec<u8>, Error> {
    let mut w = csv::Writer::from_writer(Vec::new());
    let err = |e: csv::Error| Error::output("samples.csv", e);
    w.write_record(header(study)).map_err(err)?;
    for row in rows {
        w.write_record(row_fields(study, row)).map_err(err)?;
    }
    w.into_inner().map_err(|e| Error::output("samples.csv", e))
}

/// What a finished command reports.
#[derive(Debug, Clone)]
pub enum Finished {
    /// Outputs written to this directory.
    Written {
        /// The output directory.
        dir: PathBuf,
        /// Samples held.
        samples: u64,
        /// Of which failed.
        failed: u64,
    },
    /// Stopped by Ctrl-C; nothing written.
    Interrupted,
}

/// `reductio montecarlo STUDY --samples N [--shard i/n] --out DIR`.
pub fn run_montecarlo(
    study_file: &Path,
    samples: u64,
    shard: Option<Shard>,
    out: &Path,
    stop: &AtomicBool,
    progress: &(dyn Fn(u64, u64) + Sync),
) -> Result<Finished, Error> {
    if samples == 0 {
        return Err(usage("--samples", "expected at least one sample"));
    }
    let study = load_study(study_file)?;
    let target = OutputTarget::check(out, &study)?;
    let table = PathTable::new(&study);
    let (first, end) = shard.unwrap_or(Shard { index: 0, count: 1 }).range(samples);
    let total = end - first;
    let Some((rows, bands)) = simulate(&study, &table, first, end, stop, &|d| progress(d, total))
    else {
        return Ok(Finished::Interrupted);
    };
    let failed = rows.iter().filter(|r| r.result.is_err()).count() as u64;
    let tmp = target.begin()?;
    let record = StudyRecord {
        study_file: absolute(study_file),
        name: study.name.clone(),
        seed: study.seed,
        total_samples: samples,
        first_sample: first,
        end_sample: end,
        scalars: study.scalars.iter().map(|s| s.label.clone()).collect(),
    };
    write_raw(tmp.path(), &record, &render_rows(&study, &rows)?, &bands)?;
    if first == 0 && end == samples {
        super::finalize::finalize(tmp.path(), &study)?;
    }
    if stop.load(Ordering::Relaxed) {
        return Ok(Finished::Interrupted);
    }
    target.commit(tmp)?;
    Ok(Finished::Written {
        dir: out.to_path_buf(),
        samples: total,
        failed,
    })
}

/// `reductio merge DIR... --out OUT`: the shards' rows and histograms combined, finalized.
pub fn merge(dirs: &[PathBuf], out: &Path, stop: &AtomicBool) -> Result<Finished, Error> {
    if dirs.is_empty() {
        return Err(usage("DIR", "expected at least one shard directory"));
    }
    let mut parts = Vec::new();
    for d in dirs {
        let file = d.join("study.json");
        let text = std::fs::read_to_string(&file).map_err(|e| input(&file, e))?;
        let rec: StudyRecord = serde_json::from_str(&text).map_err(|e| input(&file, e))?;
        parts.push((rec, d.clone()));
    }
    parts.sort_by_key(|(r, _)| r.first_sample);
    let first = &parts[0].0;
    let mut at = 0;
    for (r, d) in &parts {
        let same = r.study_file == first.study_file
            && r.seed == first.seed
            && r.total_samples == first.total_samples
            && r.scalars == first.scalars;
        if !same {
            return Err(input(
                &d.join("study.json"),
                "this shard belongs to another study (file, seed, samples or parameters differ)",
            ));
        }
        if r.first_sample != at {
            return Err(input(
                &d.join("study.json"),
                format!(
                    "shards do not tile the samples: expected one starting at sample {at}, \
                     this one holds [{}, {})",
                    r.first_sample, r.end_sample
                ),
            ));
        }
        at = r.end_sample;
    }
    if at != first.total_samples {
        return Err(usage(
            "DIR",
            format!(
                "the shards hold samples [0, {at}) of {}: some are missing",
                first.total_samples
            ),
        ));
    }
    let study = load_study(&first.study_file)?;
    let target = OutputTarget::check(out, &study)?;
    let mut csv_text: Vec<u8> = Vec::new();
    let mut bands: Option<Bands> = None;
    let mut header_line: Option<Vec<u8>> = None;
    let mut failed = 0u64;
    for (_, d) in &parts {
        if stop.load(Ordering::Relaxed) {
            return Ok(Finished::Interrupted);
        }
        let f = d.join("samples.csv");
        let bytes = std::fs::read(&f).map_err(|e| input(&f, e))?;
        let split = bytes
            .iter()
            .position(|&b| b == b'\n')
            .map_or(bytes.len(), |i| i + 1);
        let (head, body) = bytes.split_at(split);
        match &header_line {
            None => {
                csv_text.extend_from_slice(head);
                header_line = Some(head.to_vec());
            }
            Some(h) if h.as_slice() == head => {}
            Some(_) => return Err(input(&f, "the columns differ from the first shard's")),
        }
        failed += body
            .split(|&b| b == b'\n')
            .filter(|l| {
                l.windows(9)
                    .any(|w| w == b",\"failed:" || w.starts_with(b",failed:"))
            })
            .count() as u64;
        csv_text.extend_from_slice(body);
        let bf = d.join("bands.bin");
        let file = std::fs::File::open(&bf).map_err(|e| input(&bf, e))?;
        let b = Bands::read(std::io::BufReader::new(file)).map_err(|e| input(&bf, e))?;
        match &mut bands {
            None => bands = Some(b),
            Some(all) => all.merge(&b).map_err(|e| input(&bf, e))?,
        }
    }
    let bands = bands.ok_or_else(|| usage("DIR", "no shards"))?;
    let tmp = target.begin()?;
    let record = StudyRecord {
        first_sample: 0,
        end_sample: first.total_samples,
        ..first.clone()
    };
    write_raw(tmp.path(), &record, &csv_text, &bands)?;
    super::finalize::finalize(tmp.path(), &study)?;
    if stop.load(Ordering::Relaxed) {
        return Ok(Finished::Interrupted);
    }
    target.commit(tmp)?;
    Ok(Finished::Written {
        dir: out.to_path_buf(),
        samples: first.total_samples,
        failed,
    })
}

fn write_raw(
    dir: &Path,
    record: &StudyRecord,
    rows_csv: &[u8],
    bands: &Bands,
) -> Result<(), Error> {
    let json = serde_json::to_string_pretty(record).map_err(|e| Error::output(dir, e))?;
    std::fs::write(dir.join("study.json"), json + "\n")
        .map_err(|e| Error::output(dir.join("study.json"), e))?;
    std::fs::write(dir.join("samples.csv"), rows_csv)
        .map_err(|e| Error::output(dir.join("samples.csv"), e))?;
    let path = dir.join("bands.bin");
    let file = std::fs::File::create(&path).map_err(|e| Error::output(&path, e))?;
    let mut w = std::io::BufWriter::new(file);
    bands.write(&mut w).map_err(|e| Error::output(&path, e))?;
    std::io::Write::flush(&mut w).map_err(|e| Error::output(&path, e))
}

fn absolute(p: &Path) -> PathBuf {
    std::fs::canonicalize(p).unwrap_or_else(|_| p.to_path_buf())
}

fn usage(field: &str, message: impl Into<String>) -> Error {
    Error::Input(InputError {
        file: PathBuf::from("command line"),
        field: field.to_string(),
        location: None,
        message: message.into(),
    })
}

fn input(file: &Path, message: impl std::fmt::Display) -> Error {
    Error::Input(InputError {
        file: file.to_path_buf(),
        field: String::new(),
        location: None,
        message: message.to_string(),
    })
}

/// An output directory that is written whole or not at all.
pub struct OutputTarget {
    out: PathBuf,
    parent: PathBuf,
}

impl OutputTarget {
    /// Refuse an output directory that holds an input of the study, or that exists and is not a
    /// previous study output (a directory with `study.json` or `sobol.json`) or empty.
    pub fn check(out: &Path, study: &Study) -> Result<Self, Error> {
        let parent = match out.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
            _ => PathBuf::from("."),
        };
        std::fs::create_dir_all(&parent).map_err(|e| Error::output(&parent, e))?;
        let out_abs = absolute(&parent).join(out.file_name().unwrap_or_default());
        let exp = &study.experiment;
        for f in [&study.file, &exp.file, &exp.robot_file, &exp.model_file] {
            if absolute(f).starts_with(&out_abs) {
                return Err(usage(
                    "--out",
                    format!(
                        "{} would be written over an input ({})",
                        out.display(),
                        f.display()
                    ),
                ));
            }
        }
        if out.exists() {
            let empty = std::fs::read_dir(out)
                .map(|mut d| d.next().is_none())
                .unwrap_or(false);
            let previous = out.join("study.json").is_file() || out.join("sobol.json").is_file();
            if !out.is_dir() || (!empty && !previous) {
                return Err(usage(
                    "--out",
                    format!(
                        "{} exists and is not the output of a study: refusing to replace it",
                        out.display()
                    ),
                ));
            }
        }
        Ok(Self {
            out: out.to_path_buf(),
            parent,
        })
    }

    /// A fresh temporary directory beside the target (removed when dropped).
    pub fn begin(&self) -> Result<tempfile::TempDir, Error> {
        tempfile::Builder::new()
            .prefix(".reductio-partial-")
            .tempdir_in(&self.parent)
            .map_err(|e| Error::output(&self.parent, e))
    }

    /// Move the finished directory into place (replacing a previous study output).
    pub fn commit(self, tmp: tempfile::TempDir) -> Result<(), Error> {
        let old = if self.out.exists() {
            let old = tempfile::Builder::new()
                .prefix(".reductio-old-")
                .tempdir_in(&self.parent)
                .map_err(|e| Error::output(&self.parent, e))?;
            let dest = old.path().join("previous");
            std::fs::rename(&self.out, &dest).map_err(|e| Error::output(&self.out, e))?;
            Some(old)
        } else {
            None
        };
        let path = tmp.keep();
        std::fs::rename(&path, &self.out).map_err(|e| {
            let _ = std::fs::remove_dir_all(&path);
            Error::output(&self.out, e)
        })?;
        drop(old);
        Ok(())
    }
}

/// The nominal patient's outcome and the reference run (for bands and the zero-variance check).
pub fn nominal(study: &Study) -> Result<(Outcome, runner::SampleSeries), Error> {
    let table = PathTable::new(study);
    let patient = study
        .patient(&study.nominal_values())
        .map_err(|m| usage("parameters", m))?;
    let outcome =
        evaluate(study, &table, &patient, &mut Workspace::default(), false).map_err(|reason| {
            Error::Numerical(crate::error::NumericalError::Other { time: 0.0, reason })
        })?;
    let run = runner::run_inverse(&study.experiment, |_, _| {})?;
    Ok((outcome, run))
}
