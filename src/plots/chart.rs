//! Generic multi-panel overlay line charts, written as SVG and PNG.

use std::ffi::OsString;
use std::fs;
use std::ops::Range;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

use plotters::coord::ranged1d::{AsRangedCoord, Ranged, ValueFormatter};
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::element::{ComposedElement, DashedPathElement};
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::fonts::{self, FAMILY};
use super::PlotError;

/// Scale of one axis.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Scale {
    /// Linear axis, ticks with a uniform number of decimals.
    #[default]
    Linear,
    /// Base-10 logarithmic axis, extended to whole decades and labelled `10ⁿ`.
    Log,
}

/// Where point markers are drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Markers {
    /// Lines only.
    None,
    /// A marker on every data point (sparse data, e.g. work-precision diagrams).
    #[default]
    All,
    /// About this many markers per series, spread evenly along x and staggered between
    /// series (dense time series).
    Spaced(usize),
}

/// One named curve: `y[i]` against `x[i]`.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Series {
    /// Legend entry. Series with the same name share one style and one legend entry across all
    /// panels of a chart; an empty name gets a style but no legend entry.
    pub name: String,
    /// Abscissae.
    pub x: Vec<f64>,
    /// Ordinates, same length as `x`.
    pub y: Vec<f64>,
    /// Optional shaded band `(lower, upper)` around the curve, same length as `x`, drawn in the
    /// series' colour under every line (e.g. the 5-95 % band of a Monte Carlo study).
    pub band: Option<(Vec<f64>, Vec<f64>)>,
}

impl Series {
    /// A series from its name and data.
    pub fn new(name: impl Into<String>, x: Vec<f64>, y: Vec<f64>) -> Self {
        Self {
            name: name.into(),
            x,
            y,
            band: None,
        }
    }
}

/// One set of axes with its overlaid series.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Panel {
    /// Caption above the axes (may be empty).
    pub title: String,
    /// x-axis description, with unit.
    pub x_label: String,
    /// y-axis description, with unit.
    pub y_label: String,
    /// x-axis scale.
    pub x_scale: Scale,
    /// y-axis scale.
    pub y_scale: Scale,
    /// The curves.
    pub series: Vec<Series>,
}

impl Panel {
    /// A panel with linear axes.
    pub fn new(
        title: impl Into<String>,
        x_label: impl Into<String>,
        y_label: impl Into<String>,
        series: Vec<Series>,
    ) -> Self {
        Self {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            series,
            ..Self::default()
        }
    }
}

/// A figure: a title, a grid of panels and one shared legend below them.
#[derive(Debug, Clone, PartialEq)]
pub struct ChartSpec {
    /// Figure title (may be empty).
    pub title: String,
    /// Panels, laid out row by row.
    pub panels: Vec<Panel>,
    /// Panels per row; 0 puts all panels in one row.
    pub columns: usize,
    /// Image width in pixels (the SVG uses the same user units).
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
    /// Marker placement.
    pub markers: Markers,
}

impl Default for ChartSpec {
    /// Untitled, no panels, one row, 1600 x 700 px, markers on every point.
    fn default() -> Self {
        Self {
            title: String::new(),
            panels: Vec::new(),
            columns: 0,
            width: 1600,
            height: 700,
            markers: Markers::All,
        }
    }
}

/// Draws `spec` and writes `out_stem.svg` and `out_stem.png`; returns the two paths (SVG first).
///
/// The parent directory is created if needed. Both files are rendered to temporary files and
/// renamed into place only when complete, so a failure leaves no partial figure behind.
///
/// ```no_run
/// use reductio::plots::{line_chart, ChartSpec, Panel, Scale, Series};
///
/// let panel = Panel {
///     x_scale: Scale::Log,
///     y_scale: Scale::Log,
///     ..Panel::new(
///         "Work-precision",
///         "Wall time (s)",
///         "Max. error",
///         vec![Series::new("BDF", vec![0.1, 0.3, 1.0], vec![1e-3, 1e-5, 1e-7])],
///     )
/// };
/// let spec = ChartSpec { panels: vec![panel], ..ChartSpec::default() };
/// let written = line_chart(&spec, std::path::Path::new("out/work-precision"))?;
/// # Ok::<(), reductio::plots::PlotError>(())
/// ```
pub fn line_chart(spec: &ChartSpec, out_stem: &Path) -> Result<Vec<PathBuf>, PlotError> {
    validate(spec)?;
    fonts::ensure_registered()?;
    let styles = assign_styles(spec);
    if let Some(parent) = out_stem.parent().filter(|p| !p.as_os_str().is_empty()) {
        fs::create_dir_all(parent).map_err(|source| PlotError::Io {
            path: parent.to_path_buf(),
            source,
        })?;
    }
    write_figure(
        &LineFigure {
            spec,
            styles: &styles,
        },
        (spec.width, spec.height),
        out_stem,
    )
}

/// A figure drawn the same way on every plotters backend.
pub(crate) trait Figure {
    /// Draws the whole figure on `root`.
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult;
}

/// A line chart with its series styles.
struct LineFigure<'a> {
    spec: &'a ChartSpec,
    styles: &'a [(String, Style)],
}

impl Figure for LineFigure<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult {
        draw_figure(root, self.spec, self.styles)
    }
}

/// Draws `figure` at `size` (pixels) into `out_stem.svg` and `out_stem.png`, both or neither:
/// each is drawn to a hidden temporary file first, and renamed only when both are drawn.
pub(crate) fn write_figure(
    figure: &impl Figure,
    size: (u32, u32),
    out_stem: &Path,
) -> Result<Vec<PathBuf>, PlotError> {
    let svg_path = with_suffix(out_stem, "svg");
    let png_path = with_suffix(out_stem, "png");
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
        figure
            .draw(&root)
            .and_then(|()| root.present().map_err(|e| e.to_string()))
            .map_err(|message| PlotError::Draw {
                path: svg_path.clone(),
                message,
            })?;
    }

    let png_tmp = temp_sibling(&png_path);
    let drawn = {
        let root = BitMapBackend::new(&png_tmp, size).into_drawing_area();
        figure
            .draw(&root)
            .and_then(|()| root.present().map_err(|e| e.to_string()))
    };
    if let Err(message) = drawn {
        remove_quietly(&png_tmp);
        return Err(PlotError::Draw {
            path: png_path,
            message,
        });
    }

    let svg_tmp = temp_sibling(&svg_path);
    let io_error = |path: &Path| {
        let path = path.to_path_buf();
        move |source| PlotError::Io { path, source }
    };
    let finished = fs::write(&svg_tmp, svg.as_bytes())
        .map_err(io_error(&svg_path))
        .and_then(|()| fs::rename(&svg_tmp, &svg_path).map_err(io_error(&svg_path)))
        .and_then(|()| fs::rename(&png_tmp, &png_path).map_err(io_error(&png_path)));
    if let Err(e) = finished {
        remove_quietly(&svg_tmp);
        remove_quietly(&png_tmp);
        return Err(e);
    }
    Ok(vec![svg_path, png_path])
}

pub(crate) fn remove_quietly(path: &Path) {
    // Best-effort clean-up of a temporary file; the original error is what gets reported.
    let _ = fs::remove_file(path);
}

/// The two files [`line_chart`] writes for `out_stem`: `out_stem.svg` and `out_stem.png`.
pub fn chart_files(out_stem: &Path) -> [PathBuf; 2] {
    [with_suffix(out_stem, "svg"), with_suffix(out_stem, "png")]
}

/// `stem` + "." + `ext`, keeping any dots already in the stem's file name.
pub(crate) fn with_suffix(stem: &Path, ext: &str) -> PathBuf {
    let mut name = OsString::from(stem.as_os_str());
    name.push(".");
    name.push(ext);
    PathBuf::from(name)
}

/// A hidden temporary path next to `path` with the same extension (the PNG encoder picks the
/// format from the extension).
pub(crate) fn temp_sibling(path: &Path) -> PathBuf {
    static COUNTER: AtomicUsize = AtomicUsize::new(0);
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    let name = path
        .file_name()
        .map(|s| s.to_string_lossy())
        .unwrap_or_default();
    let ext = path
        .extension()
        .map(|s| s.to_string_lossy())
        .unwrap_or_default();
    path.with_file_name(format!(".{name}.tmp{}-{n}.{ext}", std::process::id()))
}

fn validate(spec: &ChartSpec) -> Result<(), PlotError> {
    let invalid = |msg: String| Err(PlotError::InvalidChart(msg));
    if spec.width == 0 || spec.height == 0 {
        return invalid(format!("image size {}x{}", spec.width, spec.height));
    }
    if spec.panels.is_empty() {
        return invalid("no panels".into());
    }
    for (p, panel) in spec.panels.iter().enumerate() {
        for s in &panel.series {
            let here = || format!("panel {} (`{}`), series `{}`", p + 1, panel.title, s.name);
            if s.x.len() != s.y.len() {
                return invalid(format!(
                    "{}: {} x values but {} y values",
                    here(),
                    s.x.len(),
                    s.y.len()
                ));
            }
            if let Some((lo, hi)) = &s.band {
                if lo.len() != s.x.len() || hi.len() != s.x.len() {
                    return invalid(format!("{}: band length differs from x", here()));
                }
                if lo.iter().chain(hi).any(|v| !v.is_finite()) {
                    return invalid(format!("{}: non-finite band value", here()));
                }
            }
            for (axis, values, scale) in [("x", &s.x, panel.x_scale), ("y", &s.y, panel.y_scale)] {
                for (i, &v) in values.iter().enumerate() {
                    if !v.is_finite() {
                        return invalid(format!("{}: non-finite {axis}[{i}] = {v}", here()));
                    }
                    if scale == Scale::Log && v <= 0.0 {
                        return invalid(format!(
                            "{}: {axis}[{i}] = {v} on a logarithmic axis",
                            here()
                        ));
                    }
                }
            }
        }
    }
    Ok(())
}

// ---------------------------------------------------------------------------------------------
// Styles: colour, dash pattern and marker per distinct series name.

/// Okabe-Ito colour-blind-safe palette (yellow left out: too faint on white).
const COLOURS: [RGBColor; 7] = [
    RGBColor(0, 0, 0),
    RGBColor(230, 159, 0),
    RGBColor(0, 114, 178),
    RGBColor(0, 158, 115),
    RGBColor(213, 94, 0),
    RGBColor(86, 180, 233),
    RGBColor(204, 121, 167),
];

/// Dash patterns as (dash, gap) in pixels; `None` is a solid line.
const DASHES: [Option<(u32, u32)>; 4] = [None, Some((18, 8)), Some((6, 6)), Some((2, 6))];

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Shape {
    Circle,
    Triangle,
    Square,
    Cross,
    OpenCircle,
    OpenTriangle,
    OpenSquare,
    Diamond,
}

const SHAPES: [Shape; 8] = [
    Shape::Circle,
    Shape::Triangle,
    Shape::Square,
    Shape::Cross,
    Shape::OpenCircle,
    Shape::OpenTriangle,
    Shape::OpenSquare,
    Shape::Diamond,
];

/// A pixel offset, as plotters' element composition uses.
type Px = (i32, i32);

const LINE_WIDTH: u32 = 3;
const MARKER_SIZE: i32 = 7;

#[derive(Debug, Clone, Copy)]
struct Style {
    colour: RGBColor,
    dash: Option<(u32, u32)>,
    shape: Shape,
    /// Offset in [0, 1) of spaced markers, so different series do not put markers on top of
    /// each other.
    phase: f64,
}

impl Style {
    fn nth(i: usize) -> Self {
        Self {
            colour: COLOURS[i % COLOURS.len()],
            dash: DASHES[i % DASHES.len()],
            shape: SHAPES[i % SHAPES.len()],
            phase: (0.5 + 0.618_034 * i as f64).fract(),
        }
    }
}

/// Distinct series names in order of first appearance, each with its style.
fn assign_styles(spec: &ChartSpec) -> Vec<(String, Style)> {
    let mut styles: Vec<(String, Style)> = Vec::new();
    for s in spec.panels.iter().flat_map(|p| &p.series) {
        if !styles.iter().any(|(name, _)| *name == s.name) {
            styles.push((s.name.clone(), Style::nth(styles.len())));
        }
    }
    styles
}

fn style_of(styles: &[(String, Style)], name: &str) -> Style {
    styles
        .iter()
        .find(|(n, _)| n == name)
        .map_or_else(|| Style::nth(0), |(_, s)| *s)
}

/// A marker centred on `at`: a filled polygon (white for open shapes) and its outline.
fn marker<C, DB: DrawingBackend>(
    at: C,
    style: &Style,
) -> ComposedElement<C, DB, Polygon<Px>, PathElement<Px>> {
    let s = f64::from(MARKER_SIZE);
    let polar = |n: usize, r: f64, start_deg: f64| -> Vec<(f64, f64)> {
        (0..n)
            .map(|k| {
                let a = (start_deg + 360.0 * k as f64 / n as f64).to_radians();
                (r * a.cos(), r * a.sin())
            })
            .collect()
    };
    let cross = || {
        let (w, l) = (2.0, s + 1.0);
        let plus = [
            (w, l),
            (w, w),
            (l, w),
            (l, -w),
            (w, -w),
            (w, -l),
            (-w, -l),
            (-w, -w),
            (-l, -w),
            (-l, w),
            (-w, w),
            (-w, l),
        ];
        let r = std::f64::consts::FRAC_1_SQRT_2;
        plus.iter()
            .map(|&(x, y)| (r * (x - y), r * (x + y)))
            .collect()
    };
    let square = || vec![(-s, -s), (s, -s), (s, s), (-s, s)];
    let (outline, open) = match style.shape {
        Shape::Circle => (polar(20, s, 0.0), false),
        Shape::OpenCircle => (polar(20, s, 0.0), true),
        Shape::Triangle => (polar(3, s + 2.0, -90.0), false),
        Shape::OpenTriangle => (polar(3, s + 2.0, -90.0), true),
        Shape::Square => (square(), false),
        Shape::OpenSquare => (square(), true),
        Shape::Diamond => (polar(4, s + 1.5, -90.0), false),
        Shape::Cross => (cross(), false),
    };
    let vertices: Vec<Px> = outline
        .iter()
        .map(|&(x, y)| (x.round() as i32, y.round() as i32))
        .collect();
    let mut closed = vertices.clone();
    closed.extend(vertices.first().copied());
    let (fill, stroke) = if open {
        (WHITE.filled(), style.colour.stroke_width(2))
    } else {
        (style.colour.filled(), style.colour.stroke_width(1))
    };
    EmptyElement::at(at) + Polygon::new(vertices, fill) + PathElement::new(closed, stroke)
}

/// Indices of the points that get markers.
fn marker_indices(series: &Series, markers: Markers, phase: f64) -> Vec<usize> {
    let n = series.x.len();
    match markers {
        Markers::None => Vec::new(),
        Markers::All => (0..n).collect(),
        Markers::Spaced(count) => {
            let (lo, hi) = min_max(series.x.iter().copied()).unwrap_or((0.0, 0.0));
            let mut picked: Vec<usize> = Vec::with_capacity(count);
            for j in 0..count {
                let target = lo + (hi - lo) * (j as f64 + phase) / count as f64;
                let nearest = series
                    .x
                    .iter()
                    .enumerate()
                    .min_by(|a, b| (a.1 - target).abs().total_cmp(&(b.1 - target).abs()))
                    .map(|(i, _)| i);
                if let Some(i) = nearest.filter(|i| picked.last() != Some(i)) {
                    picked.push(i);
                }
            }
            picked
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Axis ranges and tick labels.

const X_LABELS: usize = 7;
const Y_LABELS: usize = 8;
/// Tick requests on a log axis: enough for plotters to add the unlabelled 2..9 minor ticks
/// over a decade or two.
const LOG_TICKS: usize = 20;

/// How many ticks to ask plotters for.
fn tick_count(scale: Scale, linear: usize) -> usize {
    match scale {
        Scale::Linear => linear,
        Scale::Log => LOG_TICKS,
    }
}

fn min_max(values: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    values.fold(None, |acc, v| match acc {
        None => Some((v, v)),
        Some((lo, hi)) => Some((lo.min(v), hi.max(v))),
    })
}

/// Axis range for `values`: padded by `pad` (fraction of the span) on a linear axis, widened to
/// whole decades on a log axis.
fn axis_range(values: impl Iterator<Item = f64>, scale: Scale, pad: f64) -> Range<f64> {
    match scale {
        Scale::Linear => {
            let (lo, hi) = min_max(values).unwrap_or((0.0, 1.0));
            let span = hi - lo;
            if span <= 1e-12 * (lo.abs() + hi.abs()) || span == 0.0 {
                let half = if lo == 0.0 { 1.0 } else { 0.1 * lo.abs() };
                (lo - half)..(hi + half)
            } else {
                (lo - pad * span)..(hi + pad * span)
            }
        }
        Scale::Log => {
            let (lo, hi) = min_max(values).unwrap_or((1.0, 10.0));
            let lo = 10f64.powf(lo.log10().floor());
            let mut hi = 10f64.powf(hi.log10().ceil());
            if hi <= lo {
                hi = lo * 10.0;
            }
            // A hair wider, so rounding cannot push the end decades' ticks out of range.
            (lo * (1.0 - 1e-6))..(hi * (1.0 + 1e-6))
        }
    }
}

/// How tick values are printed.
#[derive(Debug, Clone, Copy)]
enum TickFormat {
    /// Fixed number of decimals.
    Decimals(usize),
    /// Powers of ten as `10ⁿ`; other (minor) ticks unlabelled.
    Decades,
}

impl TickFormat {
    /// The smallest number of decimals that prints every linear tick of `range` exactly.
    fn for_axis(range: &Range<f64>, scale: Scale, labels: usize) -> Self {
        if scale == Scale::Log {
            return Self::Decades;
        }
        let ticks = RangedCoordf64::from(range.clone()).key_points(labels);
        let tol = 1e-9 * (range.end - range.start).abs();
        let decimals = (0..=9)
            .find(|&d| {
                let f = 10f64.powi(d as i32);
                ticks.iter().all(|t| ((t * f).round() / f - t).abs() <= tol)
            })
            .unwrap_or(9);
        Self::Decimals(decimals)
    }

    fn format(self, v: f64) -> String {
        match self {
            Self::Decimals(d) => {
                let half_ulp = 0.5 * 10f64.powi(-(d as i32));
                if v.abs() < half_ulp {
                    format!("{:.d$}", 0.0)
                } else {
                    // A typographic minus sign (U+2212) rather than a hyphen.
                    format!("{v:.d$}").replace('-', "\u{2212}")
                }
            }
            Self::Decades => {
                let e = v.log10();
                if (e - e.round()).abs() > 1e-9 {
                    return String::new();
                }
                let digits: String = format!("{}", e.round() as i64)
                    .chars()
                    .map(|c| match c {
                        '-' => '⁻',
                        '0' => '⁰',
                        '1' => '¹',
                        '2' => '²',
                        '3' => '³',
                        '4' => '⁴',
                        '5' => '⁵',
                        '6' => '⁶',
                        '7' => '⁷',
                        '8' => '⁸',
                        _ => '⁹',
                    })
                    .collect();
                format!("10{digits}")
            }
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Drawing.

const TITLE_PX: u32 = 34;
const CAPTION_PX: u32 = 28;
const AXIS_DESC_PX: u32 = 26;
const TICK_PX: u32 = 24;
const LEGEND_PX: u32 = 24;
const LEGEND_SAMPLE: i32 = 60;
const LEGEND_ROW: i32 = 38;

/// A drawing's outcome: the backend's error as text.
pub(crate) type DrawResult = Result<(), String>;

fn draw_figure<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    spec: &ChartSpec,
    styles: &[(String, Style)],
) -> DrawResult {
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    root.fill(&WHITE).map_err(err)?;
    let body = if spec.title.is_empty() {
        root.clone()
    } else {
        let font = TextStyle::from((FAMILY, TITLE_PX, FontStyle::Bold).into_font())
            .pos(Pos::new(HPos::Center, VPos::Top));
        let (_, text_h) = root.estimate_text_size(&spec.title, &font).map_err(err)?;
        let (w, _) = root.dim_in_pixel();
        root.draw_text(&spec.title, &font, (w as i32 / 2, 12))
            .map_err(err)?;
        root.split_vertically(text_h as i32 + 20).1
    };

    let legend: Vec<(&str, &Style)> = styles
        .iter()
        .filter(|(name, _)| !name.is_empty())
        .map(|(name, style)| (name.as_str(), style))
        .collect();
    let plots = if legend.is_empty() {
        body
    } else {
        let rows = layout_legend(&body, &legend)?;
        let (w, h) = body.dim_in_pixel();
        // A very long legend may take at most half of the figure.
        let height = (rows.len() as i32 * LEGEND_ROW + 12).min(h as i32 / 2);
        let (plots, legend_area) = body.split_vertically(h as i32 - height);
        draw_legend(&legend_area, &rows, w as i32)?;
        plots
    };

    let n = spec.panels.len();
    let cols = if spec.columns == 0 {
        n
    } else {
        spec.columns.min(n)
    };
    let rows = n.div_ceil(cols);
    for (panel, area) in spec.panels.iter().zip(plots.split_evenly((rows, cols))) {
        draw_panel(&area, panel, spec.markers, styles)?;
    }
    Ok(())
}

/// A legend entry placed `x` pixels from the left end of its row.
struct LegendItem<'a> {
    name: &'a str,
    style: &'a Style,
    x: i32,
}

/// Lays legend entries out as rows of `(row width, items)`, no wider than the area: a single
/// compact row if everything fits, otherwise a grid of equal, aligned columns.
fn layout_legend<'a, DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    entries: &[(&'a str, &'a Style)],
) -> Result<Vec<(i32, Vec<LegendItem<'a>>)>, String> {
    const GAP: i32 = 40;
    let font = TextStyle::from((FAMILY, LEGEND_PX).into_font());
    let max_width = area.dim_in_pixel().0 as i32 - 40;
    let mut widths = Vec::with_capacity(entries.len());
    for &(name, _) in entries {
        let (text_w, _) = area
            .estimate_text_size(name, &font)
            .map_err(|e| e.to_string())?;
        widths.push(LEGEND_SAMPLE + 12 + text_w as i32);
    }
    let one_row = widths.iter().sum::<i32>() + GAP * (widths.len() as i32 - 1);
    if one_row <= max_width {
        let mut x = 0;
        let items = entries
            .iter()
            .zip(&widths)
            .map(|(&(name, style), w)| {
                let item = LegendItem { name, style, x };
                x += w + GAP;
                item
            })
            .collect();
        return Ok(vec![(one_row, items)]);
    }
    let cell = widths.iter().copied().max().unwrap_or(0) + GAP;
    let cols = ((max_width + GAP) / cell).max(1) as usize;
    let grid_width = cols as i32 * cell - GAP;
    Ok(entries
        .chunks(cols)
        .map(|row| {
            let items = row
                .iter()
                .enumerate()
                .map(|(c, &(name, style))| LegendItem {
                    name,
                    style,
                    x: c as i32 * cell,
                })
                .collect();
            (grid_width, items)
        })
        .collect())
}

fn draw_legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    rows: &[(i32, Vec<LegendItem<'_>>)],
    width: i32,
) -> DrawResult {
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    let font = (FAMILY, LEGEND_PX)
        .into_font()
        .color(&BLACK)
        .pos(Pos::new(HPos::Left, VPos::Center));
    for (r, (row_width, items)) in rows.iter().enumerate() {
        let y = 6 + r as i32 * LEGEND_ROW + LEGEND_ROW / 2;
        let left = (width - row_width) / 2;
        for item in items {
            let x = left + item.x;
            let line = item.style.colour.stroke_width(LINE_WIDTH);
            let ends = vec![(x, y), (x + LEGEND_SAMPLE, y)];
            match item.style.dash {
                None => area.draw(&PathElement::new(ends, line)),
                Some((dash, gap)) => area.draw(&DashedPathElement::new(ends, dash, gap, line)),
            }
            .map_err(err)?;
            area.draw(&marker(((x + LEGEND_SAMPLE / 2), y), item.style))
                .map_err(err)?;
            area.draw_text(item.name, &font, (x + LEGEND_SAMPLE + 12, y))
                .map_err(err)?;
        }
    }
    Ok(())
}

fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    panel: &Panel,
    markers: Markers,
    styles: &[(String, Style)],
) -> DrawResult {
    let xs = panel.series.iter().flat_map(|s| s.x.iter().copied());
    let ys = panel.series.iter().flat_map(|s| {
        let band = s.band.iter().flat_map(|(lo, hi)| lo.iter().chain(hi));
        s.y.iter().chain(band).copied()
    });
    let x_range = axis_range(xs, panel.x_scale, 0.0);
    let y_range = axis_range(ys, panel.y_scale, 0.05);
    let x_fmt = TickFormat::for_axis(&x_range, panel.x_scale, X_LABELS);
    let y_fmt = TickFormat::for_axis(&y_range, panel.y_scale, Y_LABELS);
    let axes = Axes {
        x_fmt,
        y_fmt,
        x_ticks: tick_count(panel.x_scale, X_LABELS),
        y_ticks: tick_count(panel.y_scale, Y_LABELS),
        markers,
    };
    match (panel.x_scale, panel.y_scale) {
        (Scale::Linear, Scale::Linear) => axes.draw(area, panel, styles, x_range, y_range),
        (Scale::Linear, Scale::Log) => axes.draw(area, panel, styles, x_range, y_range.log_scale()),
        (Scale::Log, Scale::Linear) => axes.draw(area, panel, styles, x_range.log_scale(), y_range),
        (Scale::Log, Scale::Log) => axes.draw(
            area,
            panel,
            styles,
            x_range.log_scale(),
            y_range.log_scale(),
        ),
    }
}

/// Tick formats and marker placement of one panel.
struct Axes {
    x_fmt: TickFormat,
    y_fmt: TickFormat,
    x_ticks: usize,
    y_ticks: usize,
    markers: Markers,
}

impl Axes {
    fn draw<DB, X, Y>(
        &self,
        area: &DrawingArea<DB, Shift>,
        panel: &Panel,
        styles: &[(String, Style)],
        x_range: X,
        y_range: Y,
    ) -> DrawResult
    where
        DB: DrawingBackend,
        X: AsRangedCoord<Value = f64>,
        Y: AsRangedCoord<Value = f64>,
        X::CoordDescType: ValueFormatter<f64>,
        Y::CoordDescType: ValueFormatter<f64>,
    {
        let err = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
        let tick_font = TextStyle::from((FAMILY, TICK_PX).into_font());
        let x_coord: X::CoordDescType = x_range.into();
        let y_coord: Y::CoordDescType = y_range.into();

        // Room for the widest y tick label plus the rotated axis description.
        let mut widest = 0;
        for v in y_coord.key_points(self.y_ticks) {
            let (w, _) = area
                .estimate_text_size(&self.y_fmt.format(v), &tick_font)
                .map_err(err)?;
            widest = widest.max(w);
        }
        let mut builder = ChartBuilder::on(area);
        builder
            .margin(14)
            .margin_right(34)
            .x_label_area_size(TICK_PX + AXIS_DESC_PX + 24)
            .y_label_area_size(widest + AXIS_DESC_PX + 34);
        if !panel.title.is_empty() {
            builder.caption(&panel.title, (FAMILY, CAPTION_PX));
        }
        let mut chart = builder.build_cartesian_2d(x_coord, y_coord).map_err(err)?;

        let x_format = |v: &f64| self.x_fmt.format(*v);
        let y_format = |v: &f64| self.y_fmt.format(*v);
        chart
            .configure_mesh()
            .x_labels(self.x_ticks)
            .y_labels(self.y_ticks)
            .x_label_formatter(&x_format)
            .y_label_formatter(&y_format)
            .x_desc(&panel.x_label)
            .y_desc(&panel.y_label)
            .label_style(tick_font.clone())
            .axis_desc_style((FAMILY, AXIS_DESC_PX))
            .axis_style(BLACK.stroke_width(2))
            .bold_line_style(RGBColor(215, 215, 215).stroke_width(1))
            .light_line_style(TRANSPARENT)
            .draw()
            .map_err(err)?;

        for s in &panel.series {
            if let Some((lo, hi)) = &s.band {
                let style = style_of(styles, &s.name);
                let outline: Vec<(f64, f64)> =
                    s.x.iter()
                        .copied()
                        .zip(lo.iter().copied())
                        .chain(s.x.iter().copied().zip(hi.iter().copied()).rev())
                        .collect();
                chart
                    .draw_series(std::iter::once(Polygon::new(
                        outline,
                        style.colour.mix(0.18).filled(),
                    )))
                    .map_err(err)?;
            }
        }
        for s in &panel.series {
            let style = style_of(styles, &s.name);
            let line = style.colour.stroke_width(LINE_WIDTH);
            let points = s.x.iter().copied().zip(s.y.iter().copied());
            match style.dash {
                None => chart.draw_series(LineSeries::new(points, line)),
                Some((dash, gap)) => {
                    chart.draw_series(DashedLineSeries::new(points, dash, gap, line))
                }
            }
            .map_err(err)?;
        }
        for s in &panel.series {
            let style = style_of(styles, &s.name);
            let picked = marker_indices(s, self.markers, style.phase);
            chart
                .draw_series(picked.into_iter().map(|i| marker((s.x[i], s.y[i]), &style)))
                .map_err(err)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decimals_fit_the_ticks() {
        let f = TickFormat::for_axis(&(0.0..20.0), Scale::Linear, X_LABELS);
        assert_eq!(f.format(5.0), "5");
        // Ticks every 0.1: one decimal for all of them, no "-0.0".
        let f = TickFormat::for_axis(&(-0.13..0.42), Scale::Linear, Y_LABELS);
        assert_eq!(f.format(0.1), "0.1");
        assert_eq!(f.format(0.0), "0.0");
        assert_eq!(f.format(-0.1), "\u{2212}0.1");
        assert_eq!(f.format(-1e-17), "0.0");
    }

    #[test]
    fn decades_are_superscripted_and_minor_ticks_blank() {
        assert_eq!(TickFormat::Decades.format(1e-6), "10⁻⁶");
        assert_eq!(TickFormat::Decades.format(100.0), "10²");
        assert_eq!(TickFormat::Decades.format(300.0), "");
    }

    #[test]
    fn log_range_spans_whole_decades() {
        let r = axis_range([0.3, 0.5].into_iter(), Scale::Log, 0.0);
        assert!((r.start - 0.1).abs() < 1e-6 && (r.end - 1.0).abs() < 1e-5);
        let r = axis_range([1.0].into_iter(), Scale::Log, 0.0);
        assert!((r.start - 1.0).abs() < 1e-5 && (r.end - 10.0).abs() < 1e-4);
    }

    #[test]
    fn spaced_markers_are_distinct_and_in_range() {
        let x: Vec<f64> = (0..1000).map(|i| i as f64).collect();
        let s = Series::new("a", x.clone(), x);
        let idx = marker_indices(&s, Markers::Spaced(8), 0.5);
        assert_eq!(idx.len(), 8);
        assert!(idx.windows(2).all(|w| w[0] < w[1]) && idx[7] < 1000);
    }

    #[test]
    fn suffix_keeps_dots_in_stem() {
        assert_eq!(
            with_suffix(Path::new("out/wp.v2"), "svg"),
            PathBuf::from("out/wp.v2.svg")
        );
    }
}
