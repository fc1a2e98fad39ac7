//! Figures 4-7 of Li et al. (2015): rod and muscle forces during the path actions.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use super::chart::{line_chart, ChartSpec, Markers, Panel, Series};
use super::timeseries::{read_timeseries, Action, Timeseries};
use super::PlotError;
use crate::schema::ActionKind;

/// Labels and names for [`write_paper_figures`].
#[derive(Debug, Clone, Default, PartialEq)]
pub struct FigureOptions {
    /// Action labels by action index (`action_labels[0]` is action 1), e.g.
    /// `"Stretch along -X"`: the panel titles. Missing or empty entries fall back to
    /// `"Action k: translation"` / `"Action k: rotation"`.
    pub action_labels: Vec<String>,
    /// Display names of muscles by column name, e.g. `bifemsh_r` ->
    /// `"Biceps femoris, short head"`; unlisted muscles show their column name.
    pub muscle_names: BTreeMap<String, String>,
    /// Prepended to every figure title as `"{prefix}: {title}"` (nothing when empty).
    pub title_prefix: String,
}

/// Which figure: quantity (rods or muscles) x action kind.
struct Figure {
    file_stem: &'static str,
    title: &'static str,
    kind: ActionKind,
    muscles: bool,
}

const FIGURES: [Figure; 4] = [
    Figure {
        file_stem: "fig4",
        title: "Rod forces during the translation actions",
        kind: ActionKind::Translate,
        muscles: false,
    },
    Figure {
        file_stem: "fig5",
        title: "Rod forces during the rotation actions",
        kind: ActionKind::Rotate,
        muscles: false,
    },
    Figure {
        file_stem: "fig6",
        title: "Muscle forces during the translation actions",
        kind: ActionKind::Translate,
        muscles: true,
    },
    Figure {
        file_stem: "fig7",
        title: "Muscle forces during the rotation actions",
        kind: ActionKind::Rotate,
        muscles: true,
    },
];

/// Writes Li et al. (2015) Figures 4-7 from a saved `timeseries.csv` into `out_dir` (created if
/// needed) and returns the files written, in order `fig4.svg`, `fig4.png`, ... `fig7.png`.
///
/// * `fig4` / `fig5`: rod (leg) forces during the translation / rotation actions;
/// * `fig6` / `fig7`: muscle forces during the translation / rotation actions.
///
/// Each figure has one panel per action of its kind, side by side, titled with the action's
/// label, with that action's progress (mm or deg) on x and force (N) on y, and one legend entry
/// per rod (`Rod 1` .. `Rod N`) or muscle. A figure with no actions of its kind (or, for
/// `fig6`/`fig7`, no muscle columns) is skipped, not an error; so are combined moves, which have
/// no progress in mm or deg.
///
/// Required columns ([`crate::schema`]): `action`, `action_kind`, `progress_mm`, `progress_deg`
/// and `leg1_force_n` .. `legN_force_n`, the legs discovered from the header. Muscles are
/// discovered from the header: every `NAME` with `NAME_mt_length_mm`, `NAME_fibre_length_mm`
/// and `NAME_force_n` columns. Other columns are ignored.
pub fn write_paper_figures(
    timeseries_csv: &Path,
    out_dir: &Path,
    opts: &FigureOptions,
) -> Result<Vec<PathBuf>, PlotError> {
    let data = read_timeseries(timeseries_csv)?;
    let kinds: Vec<ActionKind> = data.actions.iter().map(|a| a.kind).collect();
    let mut written = Vec::new();
    for figure in &FIGURES {
        if skip_reason(figure, &kinds, !data.muscles.is_empty()).is_some() {
            continue;
        }
        let panels: Vec<Panel> = data
            .actions
            .iter()
            .filter(|a| a.kind == figure.kind)
            .enumerate()
            .map(|(n, action)| action_panel(n, action, &data, figure.muscles, opts))
            .collect();
        if panels.is_empty() {
            continue;
        }
        let title = if opts.title_prefix.is_empty() {
            figure.title.to_string()
        } else {
            format!("{}: {}", opts.title_prefix, figure.title)
        };
        let spec = ChartSpec {
            title,
            width: 800 * panels.len().max(2) as u32,
            panels,
            markers: Markers::Spaced(8),
            ..ChartSpec::default()
        };
        written.extend(line_chart(&spec, &out_dir.join(figure.file_stem))?);
    }
    Ok(written)
}

/// Why `figure` is not drawn for a run whose actions have `kinds`, if it is not.
fn skip_reason(figure: &Figure, kinds: &[ActionKind], has_muscles: bool) -> Option<&'static str> {
    if figure.muscles && !has_muscles {
        Some("the model has no muscles")
    } else if !kinds.contains(&figure.kind) {
        Some(match figure.kind {
            ActionKind::Translate => "no translation action",
            ActionKind::Rotate => "no rotation action",
            ActionKind::Move => "no combined move",
        })
    } else {
        None
    }
}

/// The figures [`write_paper_figures`] skips for a run whose actions have `kinds`, each as
/// `"fig5 (no rotation action)"`. Combined moves (`ActionKind::Move`) have no figure of their
/// own: a path made only of them gets none of Figures 4-7.
pub fn skipped_figures(kinds: &[ActionKind], has_muscles: bool) -> Vec<String> {
    FIGURES
        .iter()
        .filter_map(|f| {
            skip_reason(f, kinds, has_muscles).map(|r| format!("{} ({r})", f.file_stem))
        })
        .collect()
}

/// The `n`-th panel (0-based, gives the letter) of a figure: forces during `action`.
fn action_panel(
    n: usize,
    action: &Action,
    data: &Timeseries,
    muscles: bool,
    opts: &FigureOptions,
) -> Panel {
    let (kind_word, x_label) = match action.kind {
        ActionKind::Rotate => ("rotation", "Rotation (deg)"),
        _ => ("translation", "Translation (mm)"),
    };
    let label = opts
        .action_labels
        .get(action.index as usize - 1)
        .map(|l| l.trim())
        .filter(|l| !l.is_empty());
    let name = match label {
        Some(label) => label.to_string(),
        None => format!("Action {}: {kind_word}", action.index),
    };
    let letter = char::from(b'a' + (n % 26) as u8);
    let title = format!("({letter}) {name}");
    let series = |name: String, forces: &Vec<f64>| {
        Series::new(name, action.progress.clone(), forces.clone())
    };
    let (y_label, series) = if muscles {
        let series = data
            .muscles
            .iter()
            .zip(&action.muscle_forces)
            .map(|(muscle, forces)| {
                let name = opts.muscle_names.get(muscle).unwrap_or(muscle);
                series(name.clone(), forces)
            })
            .collect();
        ("Muscle force (N)", series)
    } else {
        let series = action
            .leg_forces
            .iter()
            .enumerate()
            .map(|(leg, forces)| series(format!("Rod {}", leg + 1), forces))
            .collect();
        ("Rod force (N)", series)
    };
    Panel::new(title, x_label.to_string(), y_label, series)
}
