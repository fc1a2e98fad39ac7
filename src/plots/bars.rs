//! Horizontal grouped bar charts with interval whiskers (Sobol indices: a tornado-style panel
//! per output, factors sorted from the top), written as SVG and PNG.

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::chart::{write_figure, DrawResult, Figure};
use super::fonts::{self, FAMILY};
use super::PlotError;

/// One set of bars drawn for every category (e.g. the total indices).
#[derive(Debug, Clone, PartialEq)]
pub struct BarGroup {
    /// Legend entry.
    pub name: String,
    /// One value per category.
    pub values: Vec<f64>,
    /// One `[low, high]` whisker per category.
    pub intervals: Vec<[f64; 2]>,
}

/// One panel: categories from top to bottom, each with one bar per group.
#[derive(Debug, Clone, PartialEq)]
pub struct BarPanel {
    /// Caption.
    pub title: String,
    /// Category labels, top first.
    pub labels: Vec<String>,
    /// The groups (same order in every panel: they share the legend).
    pub groups: Vec<BarGroup>,
}

/// A figure of bar panels.
#[derive(Debug, Clone, PartialEq)]
pub struct BarChartSpec {
    /// Figure title.
    pub title: String,
    /// Panels, row by row.
    pub panels: Vec<BarPanel>,
    /// Panels per row (>= 1).
    pub columns: usize,
    /// Description of the value axis.
    pub x_label: String,
}

const COLOURS: [RGBColor; 3] = [
    RGBColor(0x1f, 0x77, 0xb4),
    RGBColor(0xff, 0x7f, 0x0e),
    RGBColor(0x2c, 0xa0, 0x2c),
];

/// Draw `spec` into `out_stem.svg` and `out_stem.png` (written whole, via temporary files);
/// returns both paths, SVG first.
pub fn bar_chart(spec: &BarChartSpec, out_stem: &Path) -> Result<Vec<PathBuf>, PlotError> {
    if spec.panels.is_empty() || spec.columns == 0 {
        return Err(PlotError::InvalidChart("no panels or no columns".into()));
    }
    for p in &spec.panels {
        if p.groups.iter().any(|g| {
            g.values.len() != p.labels.len()
                || g.intervals.len() != p.labels.len()
                || g.values.iter().any(|v| !v.is_finite())
        }) {
            return Err(PlotError::InvalidChart(format!(
                "panel `{}`: every group needs one finite value and interval per label",
                p.title
            )));
        }
    }
    fonts::ensure_registered()?;
    let cols = spec.columns.min(spec.panels.len());
    let rows = spec.panels.len().div_ceil(cols);
    let categories = spec
        .panels
        .iter()
        .map(|p| p.labels.len())
        .max()
        .unwrap_or(1);
    let panel_h = 90 + categories as u32 * 14 * spec.panels[0].groups.len().max(1) as u32 + 40;
    let size = (520 * cols as u32, 60 + rows as u32 * panel_h + 40);
    write_figure(&BarFigure { spec, cols, rows }, size, out_stem)
}

/// A bar chart laid out in `cols` x `rows` panels.
struct BarFigure<'a> {
    spec: &'a BarChartSpec,
    cols: usize,
    rows: usize,
}

impl Figure for BarFigure<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult {
        draw(root, self.spec, self.cols, self.rows)
    }
}

fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    spec: &BarChartSpec,
    cols: usize,
    rows: usize,
) -> DrawResult {
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    root.fill(&WHITE).map_err(err)?;
    let (w, h) = root.dim_in_pixel();
    let title = TextStyle::from((FAMILY, 22, FontStyle::Bold).into_font())
        .pos(Pos::new(HPos::Center, VPos::Top));
    root.draw_text(&spec.title, &title, (w as i32 / 2, 14))
        .map_err(err)?;
    // Legend below the title.
    let legend = TextStyle::from((FAMILY, 16).into_font()).pos(Pos::new(HPos::Left, VPos::Center));
    let groups = &spec.panels[0].groups;
    let mut x = w as i32 / 2 - 120 * groups.len() as i32 / 2;
    for (g, group) in groups.iter().enumerate() {
        let c = COLOURS[g % COLOURS.len()];
        root.draw(&Rectangle::new([(x, 46), (x + 24, 58)], c.filled()))
            .map_err(err)?;
        root.draw_text(&group.name, &legend, (x + 30, 52))
            .map_err(err)?;
        x += 150;
    }
    let body = root.margin(70, 10, 10, 10);
    let _ = h;
    for (panel, area) in spec.panels.iter().zip(body.split_evenly((rows, cols))) {
        draw_panel(&area, panel, &spec.x_label)?;
    }
    Ok(())
}

fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    panel: &BarPanel,
    x_label: &str,
) -> DrawResult {
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    let (w, h) = area.dim_in_pixel();
    let (w, h) = (w as i32, h as i32);
    let caption = TextStyle::from((FAMILY, 16, FontStyle::Bold).into_font())
        .pos(Pos::new(HPos::Center, VPos::Top));
    area.draw_text(&panel.title, &caption, (w / 2, 4))
        .map_err(err)?;
    let label_font =
        TextStyle::from((FAMILY, 13).into_font()).pos(Pos::new(HPos::Right, VPos::Center));
    let tick_font =
        TextStyle::from((FAMILY, 12).into_font()).pos(Pos::new(HPos::Center, VPos::Top));
    let mut label_w = 0;
    for l in &panel.labels {
        let (lw, _) = area.estimate_text_size(l, &label_font).map_err(err)?;
        label_w = label_w.max(lw as i32);
    }
    let (left, right, top, bottom) = (label_w + 14, w - 16, 28, h - 44);
    // Value range: [min(0, lowest), max(1, highest)].
    let all = panel
        .groups
        .iter()
        .flat_map(|g| g.values.iter().chain(g.intervals.iter().flatten()))
        .copied()
        .filter(|v| v.is_finite());
    let (lo, hi) = all.fold((0.0f64, 1.0f64), |(a, b), v| (a.min(v), b.max(v)));
    let (lo, hi) = ((lo / 0.2).floor() * 0.2, (hi / 0.2).ceil() * 0.2);
    let px = |v: f64| left + ((v - lo) / (hi - lo) * f64::from(right - left)).round() as i32;
    // Axis, ticks and grid.
    let grid = RGBColor(0xdd, 0xdd, 0xdd);
    let steps = ((hi - lo) / 0.2).round() as i32;
    for t in 0..=steps {
        let v = lo + f64::from(t) * 0.2;
        let x = px(v);
        area.draw(&PathElement::new(vec![(x, top), (x, bottom)], grid))
            .map_err(err)?;
        area.draw_text(&format!("{v:.1}"), &tick_font, (x, bottom + 4))
            .map_err(err)?;
    }
    area.draw(&PathElement::new(
        vec![(px(0.0), top), (px(0.0), bottom)],
        BLACK,
    ))
    .map_err(err)?;
    area.draw(&PathElement::new(
        vec![(left, bottom), (right, bottom)],
        BLACK,
    ))
    .map_err(err)?;
    let axis_font =
        TextStyle::from((FAMILY, 13).into_font()).pos(Pos::new(HPos::Center, VPos::Top));
    area.draw_text(x_label, &axis_font, ((left + right) / 2, bottom + 22))
        .map_err(err)?;
    // Bars.
    let n = panel.labels.len().max(1) as i32;
    let slot = (bottom - top) / n;
    let g = panel.groups.len().max(1) as i32;
    let bar = ((slot - 6) / g).max(2);
    for (c, label) in panel.labels.iter().enumerate() {
        let y0 = top + c as i32 * slot + 3;
        area.draw_text(label, &label_font, (left - 8, y0 + slot / 2 - 3))
            .map_err(err)?;
        for (k, group) in panel.groups.iter().enumerate() {
            let colour = COLOURS[k % COLOURS.len()];
            let (ya, yb) = (y0 + k as i32 * bar, y0 + (k as i32 + 1) * bar - 1);
            let (x0, x1) = (px(0.0), px(group.values[c]));
            area.draw(&Rectangle::new(
                [(x0.min(x1), ya), (x0.max(x1), yb)],
                colour.mix(0.8).filled(),
            ))
            .map_err(err)?;
            let [a, b] = group.intervals[c];
            if a.is_finite() && b.is_finite() {
                let ym = (ya + yb) / 2;
                let style = BLACK.stroke_width(1);
                area.draw(&PathElement::new(vec![(px(a), ym), (px(b), ym)], style))
                    .map_err(err)?;
                for e in [a, b] {
                    area.draw(&PathElement::new(
                        vec![(px(e), ym - 3), (px(e), ym + 3)],
                        style,
                    ))
                    .map_err(err)?;
                }
            }
        }
    }
    Ok(())
}
