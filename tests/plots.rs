//! Integration tests of the plotting module: paper figures from a synthetic `timeseries.csv`,
//! input errors, and the generic log-log line chart.
//!
//! Set `REDUCTIO_PLOT_PREVIEW=<dir>` to keep a copy of the figures written.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::fs;
use std::path::{Path, PathBuf};

use reductio::plots::{
    line_chart, plot_columns, write_paper_figures, ChartSpec, ColumnPlot, FigureOptions, Markers,
    Panel, PlotError, Scale, Series,
};
use reductio::schema::{ReadError, Schema};

const MUSCLES: [&str; 3] = ["bifemsh_r", "glmax1_r", "vasint_r"];

/// A fresh, empty directory unique to this test.
fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("reductio-plots-{}-{name}", std::process::id()));
    let _ = fs::remove_dir_all(&dir);
    fs::create_dir_all(&dir).expect("create scratch dir");
    dir
}

fn preview(files: &[PathBuf]) {
    if let Some(dir) = std::env::var_os("REDUCTIO_PLOT_PREVIEW") {
        fs::create_dir_all(&dir).expect("create preview dir");
        for f in files {
            let name = f.file_name().expect("file name");
            fs::copy(f, Path::new(&dir).join(name)).expect("copy preview");
        }
    }
}

/// Synthetic results: actions (kind, length) in order, `samples` rows each, 6 legs, 3 muscles,
/// and an extra column the reader must ignore. Returns the CSV text.
fn synthetic_csv(actions: &[(&str, f64)], samples: usize) -> String {
    synthetic_csv_with_legs(actions, samples, 6)
}

/// As [`synthetic_csv`], with `legs` actuators.
fn synthetic_csv_with_legs(actions: &[(&str, f64)], samples: usize, legs: usize) -> String {
    let schema = Schema::new(legs, MUSCLES.iter().map(|m| m.to_string()).collect());
    let mut header = schema.header();
    header.push("solver_steps".into());
    let mut csv = header.join(",") + "\n";
    let mut t0 = 0.0;
    for (a, &(kind, length)) in actions.iter().enumerate() {
        for i in 0..samples {
            let f = i as f64 / (samples - 1) as f64;
            let p = f * length;
            let t = t0 + f * 10.0;
            let (mm, deg) = if kind == "translate" {
                (format!("{p}"), String::new())
            } else {
                (String::new(), format!("{p}"))
            };
            let _ = write!(csv, "{t},{},{kind},{mm},{deg},{p},0,0,0,0,0", a + 1);
            for l in 1..=legs {
                let _ = write!(csv, ",{}", 300.0 + l as f64 * 3.0 + 0.1 * p);
            }
            for l in 1..=legs {
                let l = l as f64;
                let force = (l - 3.5) * 60.0
                    + (40.0 + 15.0 * l) * f * (1.0 + 0.3 * (a as f64))
                    + 25.0 * (6.0 * f + l).sin();
                let _ = write!(csv, ",{force}");
            }
            // The Jacobian condition number.
            let _ = write!(csv, ",{}", 10.0 + p);
            for (m, _) in MUSCLES.iter().enumerate() {
                let m = m as f64;
                let force = 20.0 + 50.0 * m + (150.0 + 120.0 * m) * f * f + 10.0 * (a as f64);
                let _ = write!(csv, ",{},{},{force}", 250.0 + p, 80.0 + 0.5 * p);
            }
            let _ = writeln!(csv, ",{}", i * 3);
        }
        t0 += 10.0;
    }
    csv
}

fn four_actions() -> String {
    synthetic_csv(
        &[
            ("translate", 20.0),
            ("rotate", 10.0),
            ("translate", 15.0),
            ("rotate", 8.0),
        ],
        120,
    )
}

fn options() -> FigureOptions {
    FigureOptions {
        action_labels: vec![
            "Stretch along -X".into(),
            String::new(),
            "Shift along +Y".into(),
        ],
        muscle_names: BTreeMap::from([(
            "bifemsh_r".to_string(),
            "Biceps femoris, short head".to_string(),
        )]),
        title_prefix: String::new(),
    }
}

fn png_size(path: &Path) -> (u32, u32) {
    let img =
        image::open(path).unwrap_or_else(|e| panic!("{} does not decode: {e}", path.display()));
    (img.width(), img.height())
}

fn write_csv(dir: &Path, text: &str) -> PathBuf {
    let csv = dir.join("timeseries.csv");
    fs::write(&csv, text).expect("write csv");
    csv
}

#[test]
fn paper_figures_are_written_as_svg_and_png() {
    let dir = scratch("paper");
    let csv = write_csv(&dir, &four_actions());
    let out = dir.join("figures");
    let written = write_paper_figures(&csv, &out, &options()).expect("figures");
    preview(&written);

    let names: Vec<String> = written
        .iter()
        .map(|p| p.file_name().expect("name").to_string_lossy().into_owned())
        .collect();
    let expected: Vec<String> = (4..=7)
        .flat_map(|n| [format!("fig{n}.svg"), format!("fig{n}.png")])
        .collect();
    assert_eq!(names, expected);
    // Nothing else (no temporary files) in the output directory.
    assert_eq!(fs::read_dir(&out).expect("list").count(), 8);

    for path in written
        .iter()
        .filter(|p| p.extension().is_some_and(|e| e == "png"))
    {
        assert_eq!(png_size(path), (1600, 700), "{}", path.display());
    }
    let svg = |n: u32| fs::read_to_string(out.join(format!("fig{n}.svg"))).expect("read svg");
    let (fig4, fig5, fig6, fig7) = (svg(4), svg(5), svg(6), svg(7));
    for text in [
        "Rod 1",
        "Rod 6",
        "Rod force (N)",
        "(a) Stretch along -X",
        "(b) Shift along +Y",
        "Translation (mm)",
    ] {
        assert!(fig4.contains(text), "fig4 lacks {text:?}");
    }
    assert!(!fig4.contains("Action 1"), "panels are titled by label");
    for text in [
        "Rod 3",
        "(a) Action 2: rotation",
        "(b) Action 4: rotation",
        "Rotation (deg)",
    ] {
        assert!(fig5.contains(text), "fig5 lacks {text:?}");
    }
    for text in [
        "Biceps femoris, short head",
        "glmax1_r",
        "vasint_r",
        "Muscle force (N)",
    ] {
        assert!(fig6.contains(text), "fig6 lacks {text:?}");
        assert!(fig7.contains(text), "fig7 lacks {text:?}");
    }
    assert!(!fig6.contains("Rod 1") && !fig4.contains("vasint_r"));
    assert!(fig4.starts_with("<svg") && fig4.trim_end().ends_with("</svg>"));
    fs::remove_dir_all(&dir).expect("clean up");
}

#[test]
fn figures_of_an_absent_action_kind_are_skipped() {
    let dir = scratch("translations-only");
    let csv = write_csv(&dir, &synthetic_csv(&[("translate", 5.0)], 30));
    let written = write_paper_figures(&csv, &dir, &FigureOptions::default()).expect("figures");
    let names: Vec<_> = written
        .iter()
        .map(|p| p.file_name().expect("name").to_string_lossy().into_owned())
        .collect();
    assert_eq!(names, ["fig4.svg", "fig4.png", "fig6.svg", "fig6.png"]);
    let fig4 = fs::read_to_string(dir.join("fig4.svg")).expect("read");
    assert!(fig4.contains("(a) Action 1: translation"));
    fs::remove_dir_all(&dir).expect("clean up");
}

#[test]
fn missing_column_is_named() {
    let dir = scratch("missing-column");
    let text = four_actions().replacen("leg3_force_n", "leg3_force_kn", 1);
    let csv = write_csv(&dir, &text);
    let err = write_paper_figures(&csv, &dir.join("out"), &FigureOptions::default())
        .expect_err("must fail");
    assert!(
        matches!(&err, PlotError::Read(ReadError::MissingColumn { column, .. }) if column == "leg3_force_n"),
        "{err:?}"
    );
    assert!(err.to_string().contains("leg3_force_n"));
    assert!(!dir.join("out").exists(), "nothing written on failure");
    fs::remove_dir_all(&dir).expect("clean up");
}

#[test]
fn bad_number_names_line_and_column() {
    let dir = scratch("bad-number");
    let mut lines: Vec<String> = four_actions().lines().map(String::from).collect();
    // Data row 5 is line 6 of the file; column 19 (0-based) is leg2_force_n.
    let mut cells: Vec<String> = lines[5].split(',').map(String::from).collect();
    cells[18] = "12.5x".into();
    lines[5] = cells.join(",");
    let csv = write_csv(&dir, &(lines.join("\n") + "\n"));
    let err = write_paper_figures(&csv, &dir, &FigureOptions::default()).expect_err("must fail");
    match &err {
        PlotError::Read(ReadError::BadValue {
            line,
            column,
            value,
            path,
            ..
        }) => {
            assert_eq!(
                (*line, column.as_str(), value.as_str()),
                (6, "leg2_force_n", "12.5x")
            );
            assert_eq!(path, &csv);
        }
        other => panic!("unexpected error {other:?}"),
    }
    let msg = err.to_string();
    assert!(
        msg.contains("line 6") && msg.contains("leg2_force_n") && msg.contains("timeseries.csv")
    );
    fs::remove_dir_all(&dir).expect("clean up");
}

#[test]
fn non_finite_value_and_missing_file_are_reported() {
    let dir = scratch("non-finite");
    let mut lines: Vec<String> = four_actions().lines().map(String::from).collect();
    let mut cells: Vec<String> = lines[3].split(',').map(String::from).collect();
    cells[3] = "NaN".into(); // progress_mm of data row 3, line 4
    lines[3] = cells.join(",");
    let csv = write_csv(&dir, &(lines.join("\n") + "\n"));
    let err = write_paper_figures(&csv, &dir, &FigureOptions::default()).expect_err("must fail");
    assert!(
        matches!(&err, PlotError::Read(ReadError::NonFinite { line: 4, column, .. }) if column == "progress_mm"),
        "{err:?}"
    );

    let missing = dir.join("nope.csv");
    let err =
        write_paper_figures(&missing, &dir, &FigureOptions::default()).expect_err("must fail");
    assert!(
        matches!(&err, PlotError::Read(ReadError::MissingFile { path }) if *path == missing),
        "{err:?}"
    );
    fs::remove_dir_all(&dir).expect("clean up");
}

fn work_precision_panel(title: &str) -> Panel {
    let tols = [1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8];
    let series = [
        ("BDF", 0.02, 1.0),
        ("Radau IIA", 0.05, 0.9),
        ("IDA", 0.01, 1.1),
    ]
    .iter()
    .map(|&(name, t0, slope)| {
        let time: Vec<f64> = tols
            .iter()
            .map(|tol: &f64| t0 * (1e-3 / tol).powf(0.25 * slope))
            .collect();
        let err: Vec<f64> = tols.iter().map(|tol| 3.0 * tol).collect();
        Series::new(name, time, err)
    })
    .collect();
    Panel {
        x_scale: Scale::Log,
        y_scale: Scale::Log,
        ..Panel::new(title, "Wall time (s)", "Max. relative error", series)
    }
}

#[test]
fn log_log_line_chart() {
    let dir = scratch("log-log");
    let spec = ChartSpec {
        title: "Work-precision".into(),
        panels: vec![
            work_precision_panel("(a) Rod forces"),
            work_precision_panel("(b) Muscle forces"),
        ],
        markers: Markers::All,
        ..ChartSpec::default()
    };
    let stem = dir.join("nested").join("work-precision");
    let written = line_chart(&spec, &stem).expect("chart");
    preview(&written);
    assert_eq!(
        written,
        [
            dir.join("nested/work-precision.svg"),
            dir.join("nested/work-precision.png")
        ]
    );
    assert_eq!(png_size(&written[1]), (1600, 700));
    let svg = fs::read_to_string(&written[0]).expect("read");
    for text in [
        "Radau IIA",
        "Wall time (s)",
        "Max. relative error",
        "10⁻⁸",
        "10⁻¹",
    ] {
        assert!(svg.contains(text), "svg lacks {text:?}");
    }

    // Non-positive data on a log axis is refused before anything is written.
    let mut bad = spec.clone();
    bad.panels[0].series[0].y[2] = 0.0;
    let err = line_chart(&bad, &dir.join("bad")).expect_err("must fail");
    assert!(
        matches!(err, PlotError::InvalidChart(ref m) if m.contains("logarithmic")),
        "{err:?}"
    );
    let mut bad = spec.clone();
    bad.panels[1].series[2].x.pop();
    assert!(matches!(
        line_chart(&bad, &dir.join("bad")),
        Err(PlotError::InvalidChart(_))
    ));
    assert!(!dir.join("bad.svg").exists() && !dir.join("bad.png").exists());
    fs::remove_dir_all(&dir).expect("clean up");
}

#[test]
fn many_series_wrap_the_legend_on_a_panel_grid() {
    let dir = scratch("grid");
    let x: Vec<f64> = (0..=50).map(|i| f64::from(i) * 0.2).collect();
    let series: Vec<Series> = (0..14)
        .map(|k| {
            let k = f64::from(k);
            let y = x
                .iter()
                .map(|t| (k * 40.0) + 30.0 * (t * 0.5 + k).sin())
                .collect();
            Series::new(format!("Muscle with a long name {k}"), x.clone(), y)
        })
        .collect();
    let panel = |t: &str| Panel::new(t, "Time (s)", "Force (N)", series.clone());
    let spec = ChartSpec {
        title: "Fourteen series, three panels on two columns".into(),
        panels: vec![panel("(a)"), panel("(b)"), panel("(c)")],
        columns: 2,
        width: 1600,
        height: 1100,
        markers: Markers::Spaced(6),
    };
    let written = line_chart(&spec, &dir.join("grid")).expect("chart");
    preview(&written);
    assert_eq!(png_size(&written[1]), (1600, 1100));
    let svg = fs::read_to_string(&written[0]).expect("read");
    assert!(svg.contains("Muscle with a long name 13"));
    fs::remove_dir_all(&dir).expect("clean up");
}

#[test]
fn the_leg_count_comes_from_the_header() {
    let dir = scratch("three-legs");
    let csv = write_csv(&dir, &synthetic_csv_with_legs(&[("translate", 5.0)], 30, 3));
    write_paper_figures(&csv, &dir, &FigureOptions::default()).expect("figures");
    let fig4 = fs::read_to_string(dir.join("fig4.svg")).expect("read");
    assert!(fig4.contains("Rod 3") && !fig4.contains("Rod 4"));
    fs::remove_dir_all(&dir).expect("clean up");
}

#[test]
fn any_columns_plot_against_each_other() {
    let dir = scratch("columns");
    let csv = write_csv(&dir, &four_actions());
    let spec = ColumnPlot {
        x: "time_s".into(),
        y: vec!["leg1_force_n".into(), "vasint_r_force_n".into()],
        ..ColumnPlot::default()
    };
    let written = plot_columns(&csv, &spec, &dir.join("forces")).expect("plot");
    preview(&written);
    assert_eq!(written, [dir.join("forces.svg"), dir.join("forces.png")]);
    assert_eq!(png_size(&written[1]), (1200, 800));
    let svg = fs::read_to_string(&written[0]).expect("read");
    for text in [
        "leg1_force_n",
        "vasint_r_force_n",
        "time_s (s)",
        "Value (N)",
    ] {
        assert!(svg.contains(text), "lacks {text:?}");
    }

    // The progress of rotations is empty in progress_mm: those rows are gaps, not errors; one
    // action's rows only with `action`.
    let spec = ColumnPlot {
        x: "progress_mm".into(),
        y: vec!["leg2_force_n".into()],
        action: Some(3),
        ..ColumnPlot::default()
    };
    let chart = spec
        .chart(&reductio::schema::Table::read(&csv).expect("read"))
        .expect("chart");
    let series = &chart.panels[0].series[0];
    assert_eq!(series.x.len(), 120);
    assert_eq!(series.x[119], 15.0);

    let spec = ColumnPlot {
        x: "time_s".into(),
        y: vec!["leg7_force_n".into()],
        ..ColumnPlot::default()
    };
    let err = plot_columns(&csv, &spec, &dir.join("none")).expect_err("unknown column");
    let text = err.to_string();
    assert!(
        text.contains("no column `leg7_force_n`")
            && text.contains("leg6_force_n, jacobian_condition"),
        "{text}"
    );
    assert!(!dir.join("none.svg").exists());
    fs::remove_dir_all(&dir).expect("clean up");
}
