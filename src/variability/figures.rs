//! Figures 4-7 of Li et al. (2015) with population bands: the nominal rod and muscle forces
//! against each action's progress, each with its 5-95 % band shaded, drawn from a saved
//! `bands.csv` only.

use crate::plots::{line_chart, ChartSpec, Markers, Panel, PlotError, Series};
use crate::schema::{self, ActionKind, ReadError, Table};
use std::path::{Path, PathBuf};

use super::study::Study;

/// One action's columns.
struct ActionData {
    index: usize,
    rotate: bool,
    progress: Vec<f64>,
    /// Per channel: nominal, p5, p95.
    channels: Vec<[Vec<f64>; 3]>,
}

fn read(path: &Path, channels: &[String]) -> Result<Vec<ActionData>, PlotError> {
    let table = Table::read(path)?;
    let (a_col, k_col, p_col) = (
        table.column(schema::ACTION)?,
        table.column(schema::ACTION_KIND)?,
        table.column("progress")?,
    );
    let cols: Vec<[usize; 3]> = channels
        .iter()
        .map(|c| {
            Ok([
                table.column(&format!("{c}_nominal"))?,
                table.column(&format!("{c}_p5"))?,
                table.column(&format!("{c}_p95"))?,
            ])
        })
        .collect::<Result<_, ReadError>>()?;
    let mut actions: Vec<ActionData> = Vec::new();
    for row in 0..table.len() {
        let index = table
            .text(row, a_col)
            .parse::<usize>()
            .map_err(|_| table.bad(row, a_col, "a positive integer action index"))?;
        if actions.last().is_none_or(|a| a.index != index) {
            actions.push(ActionData {
                index,
                rotate: ActionKind::parse(table.text(row, k_col)) == Some(ActionKind::Rotate),
                progress: Vec::new(),
                channels: vec![[Vec::new(), Vec::new(), Vec::new()]; channels.len()],
            });
        }
        let a = actions
            .last_mut()
            .ok_or_else(|| PlotError::InvalidChart("no rows".into()))?;
        a.progress.push(table.number(row, p_col)?);
        for (ch, c) in a.channels.iter_mut().zip(&cols) {
            for q in 0..3 {
                ch[q].push(table.number(row, c[q])?);
            }
        }
    }
    Ok(actions)
}

/// Write `fig4` .. `fig7` (`.svg`, `.png`) with bands into `out_dir`; returns the files.
pub fn write_band_figures(
    bands_csv: &Path,
    out_dir: &Path,
    study: &Study,
    samples: u64,
) -> Result<Vec<PathBuf>, PlotError> {
    let exp = &study.experiment;
    let channels = super::finalize::channel_names(study);
    let actions = read(bands_csv, &channels)?;
    let muscle_label = |k: usize| {
        let m = &exp.model.muscles[k];
        m.full_name.clone().unwrap_or_else(|| m.name.clone())
    };
    let figures = [
        (
            "fig4",
            "Rod forces during the translation actions",
            false,
            false,
        ),
        (
            "fig5",
            "Rod forces during the rotation actions",
            true,
            false,
        ),
        (
            "fig6",
            "Muscle forces during the translation actions",
            false,
            true,
        ),
        (
            "fig7",
            "Muscle forces during the rotation actions",
            true,
            true,
        ),
    ];
    let mut written = Vec::new();
    for (stem, title, rotate, muscles) in figures {
        let panels: Vec<Panel> = actions
            .iter()
            .filter(|a| a.rotate == rotate)
            .enumerate()
            .map(|(n, a)| {
                let unit = if a.rotate { "deg" } else { "mm" };
                let label = exp
                    .path
                    .actions
                    .get(a.index - 1)
                    .map(|x| x.label.trim().to_string())
                    .filter(|l| !l.is_empty())
                    .unwrap_or_else(|| format!("Action {}", a.index));
                let range = if muscles { 6..channels.len() } else { 0..6 };
                let series = range
                    .map(|c| {
                        let name = if muscles {
                            muscle_label(c - 6)
                        } else {
                            format!("Rod {}", c + 1)
                        };
                        let [nominal, lo, hi] = a.channels[c].clone();
                        Series {
                            band: Some((lo, hi)),
                            ..Series::new(name, a.progress.clone(), nominal)
                        }
                    })
                    .collect();
                let letter = char::from(b'a' + (n % 26) as u8);
                Panel::new(
                    format!("({letter}) Action {}", a.index),
                    format!("{label} ({unit})"),
                    if muscles {
                        "Muscle force (N)"
                    } else {
                        "Rod force (N)"
                    },
                    series,
                )
            })
            .collect();
        if panels.is_empty() || (muscles && channels.len() == 6) {
            continue;
        }
        let spec = ChartSpec {
            title: format!("{title}: nominal, shaded 5-95 % of {samples} patients"),
            width: 800 * panels.len().max(2) as u32,
            panels,
            markers: Markers::Spaced(8),
            ..ChartSpec::default()
        };
        written.extend(line_chart(&spec, &out_dir.join(stem))?);
    }
    Ok(written)
}
