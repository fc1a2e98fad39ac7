//! `reductio show FILE`: what a robot, model or experiment file holds, in plain aligned text.
//!
//! - a **model**: each muscle's law and constants, its musculotendon length `L_mt` at the
//!   reduced pose (A = B: a model file has no start pose of its own) and whether it is slack
//!   (zero tension: `L_mt <= L_ts`, or Eq. 2's clamp) or taut there, with the tension at rest;
//! - a **robot**: the joints, the leg lengths at the reduced pose and their stroke margins
//!   (`L - L_min`, `L_max - L`), and the Jacobian's condition number there;
//! - an **experiment**: its actions (with their times), checkpoints and checks, then its robot
//!   and its muscles as above, but at the experiment's own start pose.
//!
//! Every length is in mm, every angle in deg, every force in N. Lengths come from the same
//! mechanics the runs use ([`MusclePath::evaluate`](crate::mechanics::muscle_path::MusclePath),
//! [`StewartGeometry::leg_lengths`]), tensions from the muscle's own law at zero speed with its
//! consistent initial states.

use crate::config::experiment::{Check, Experiment};
use crate::config::model::{build_law, Model};
use crate::config::robot::Robot;
use crate::config::{self, num};
use crate::error::{Error, InputError};
use crate::mechanics::actuator::Actuation;
use crate::mechanics::pose::{Pose, Twist};
use crate::mechanics::serial::SerialArm;
use crate::mechanics::stewart::{condition_number, StewartGeometry};
use crate::muscle::MuscleInput;
use crate::path::Motion;
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::Path;

/// Which pose the lengths are given at.
#[derive(Debug, Clone, Copy, PartialEq)]
enum At<'a> {
    /// A = B.
    Reduced,
    /// An experiment's `start_pose`.
    ExperimentStart(&'a Pose),
}

impl At<'_> {
    fn pose(&self) -> Pose {
        match self {
            At::Reduced => Pose::identity(),
            At::ExperimentStart(p) => **p,
        }
    }

    fn words(&self) -> &'static str {
        match self {
            At::Reduced => "at the reduced pose (A = B; the file has no start pose of its own)",
            At::ExperimentStart(_) => "at the experiment's start pose (`start_pose`)",
        }
    }
}

/// The text `reductio show` prints for `path` (a robot, model or experiment file).
pub fn show(path: &Path) -> Result<String, Error> {
    let keys: BTreeMap<String, serde::de::IgnoredAny> = config::read_yaml(path)?;
    if keys.contains_key("actions") {
        let e = config::experiment::load_experiment(path)?;
        Ok(experiment_text(&e))
    } else if keys.contains_key("geometry") || keys.contains_key("serial") {
        let r = config::robot::load_robot(path)?;
        Ok(robot_text(&r, path, At::Reduced))
    } else if keys.contains_key("muscles") {
        let m = config::model::load_model(path)?;
        Ok(model_text(&m, path, At::Reduced))
    } else {
        Err(Error::Input(InputError {
            file: path.to_path_buf(),
            field: String::new(),
            location: None,
            message: "`show` takes a robot (with `geometry` or `serial`), a model (with `muscles`) or an \
                      experiment (with `actions`)"
                .into(),
        }))
    }
}

/// Columns padded to their widest cell: the first left-aligned, the rest right-aligned.
struct Table {
    rows: Vec<Vec<String>>,
}

impl Table {
    fn new(header: &[&str]) -> Self {
        Table {
            rows: vec![header.iter().map(|s| s.to_string()).collect()],
        }
    }

    fn row(&mut self, cells: Vec<String>) {
        self.rows.push(cells);
    }

    /// `left`: the columns aligned left (text); the others are aligned right (numbers).
    fn render(&self, out: &mut String, left: &[usize]) {
        let n = self.rows.iter().map(Vec::len).max().unwrap_or(0);
        let width: Vec<usize> = (0..n)
            .map(|j| {
                self.rows
                    .iter()
                    .filter_map(|r| r.get(j))
                    .map(|c| c.chars().count())
                    .max()
                    .unwrap_or(0)
            })
            .collect();
        for r in &self.rows {
            let mut line = String::from("  ");
            for (j, c) in r.iter().enumerate() {
                if j > 0 {
                    line.push_str("  ");
                }
                if left.contains(&j) {
                    let _ = write!(line, "{c:<w$}", w = width[j]);
                } else {
                    let _ = write!(line, "{c:>w$}", w = width[j]);
                }
            }
            out.push_str(line.trim_end());
            out.push('\n');
        }
    }
}

/// A number for display: rounded to 12 significant digits (so `30.0000000000004` from a degree
/// round trip reads `30`), without a negative zero, then [`num`].
fn sig(x: f64) -> String {
    let rounded: f64 = format!("{x:.11e}").parse().unwrap_or(x);
    num(rounded + 0.0)
}

fn mm(x_m: f64) -> String {
    format!("{:.3}", x_m * 1e3)
}

fn vec_mm(v: &[f64; 3]) -> String {
    format!("[{}, {}, {}]", mm(v[0]), mm(v[1]), mm(v[2]))
}

fn vec_plain(v: &nalgebra::Vector3<f64>) -> String {
    format!("[{}, {}, {}]", sig(v.x), sig(v.y), sig(v.z))
}

/// A law's constants as `key value` pairs, from its resolved (SI) form.
fn law_constants(law: &crate::config::model::ResolvedLaw) -> (String, String) {
    let value = serde_json::to_value(law).unwrap_or(serde_json::Value::Null);
    match value {
        serde_json::Value::String(name) => (name, "-".into()),
        serde_json::Value::Object(map) => match map.into_iter().next() {
            Some((name, serde_json::Value::Object(params))) => {
                let text: Vec<String> = params
                    .iter()
                    .map(|(k, v)| match v.as_f64() {
                        Some(x) => format!("{k} {}", sig(x)),
                        None => format!("{k} {v}"),
                    })
                    .collect();
                (
                    name,
                    if text.is_empty() {
                        "-".into()
                    } else {
                        text.join(", ")
                    },
                )
            }
            Some((name, _)) => (name, "-".into()),
            None => ("?".into(), "-".into()),
        },
        _ => ("?".into(), "-".into()),
    }
}

fn model_text(m: &Model, path: &Path, at: At) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "model '{}' ({}): {} muscles",
        m.name,
        path.display(),
        m.muscles.len()
    );
    if m.calibration.is_some() {
        out.push_str("calibrated: see the file's `calibration:` record\n");
    }
    muscles_section(&mut out, m, at);
    out
}

fn muscles_section(out: &mut String, m: &Model, at: At) {
    let _ = writeln!(
        out,
        "\nmuscles: constants, and musculotendon length L_mt {} (at rest: speed 0, \
         excitation at t = 0)",
        at.words()
    );
    let mut t = Table::new(&[
        "muscle",
        "law",
        "F0 (N)",
        "L0 (mm)",
        "L_ts (mm)",
        "pennation (deg)",
        "fixed path (mm)",
        "L_mt (mm)",
        "L_mt - L_ts (mm)",
        "tension (N)",
        "state",
        "law constants (SI)",
    ]);
    let pose = at.pose();
    for muscle in &m.muscles {
        let p = &muscle.parameters;
        let (law_name, constants) = law_constants(&muscle.law);
        let length = muscle
            .path()
            .evaluate(&pose, &Twist::zero())
            .map(|s| s.length);
        let (l_text, margin, tension, state) = match length {
            None => (
                "-".into(),
                "-".into(),
                "-".into(),
                "degenerate (points coincide)".into(),
            ),
            Some(l) => {
                let law = build_law(&muscle.law, *p);
                let input = MuscleInput {
                    length: l,
                    speed: 0.0,
                    excitation: muscle.excitation.at(0.0),
                };
                let (tension, state) = match law.initial_states(&input) {
                    Ok(states) => {
                        let f = law.evaluate(&input, &states).tension;
                        (
                            format!("{f:.3}"),
                            if f > 0.0 { "taut" } else { "slack" }.to_string(),
                        )
                    }
                    Err(e) => ("-".into(), format!("no rest state: {e}")),
                };
                (mm(l), mm(l - p.tendon_slack_length_m), tension, state)
            }
        };
        let constants = match muscle.excitation.at(0.0) {
            e if e > 0.0 => format!("{constants}; excitation at t = 0: {}", sig(e)),
            _ => constants,
        };
        t.row(vec![
            muscle.name.clone(),
            law_name,
            sig(p.max_isometric_force_n),
            mm(p.optimal_fibre_length_m),
            mm(p.tendon_slack_length_m),
            format!("{:.3}", p.pennation_angle_rad.to_degrees()),
            mm(muscle.fixed_path_length_m),
            l_text,
            margin,
            tension,
            state,
            constants,
        ]);
    }
    t.render(out, &[0, 1, 10, 11]);
    let slack = m
        .muscles
        .iter()
        .filter(|mu| {
            mu.path()
                .evaluate(&pose, &Twist::zero())
                .is_some_and(|s| s.length <= mu.parameters.tendon_slack_length_m)
        })
        .count();
    let _ = writeln!(
        out,
        "{slack} of {} muscles have L_mt <= L_ts there (slack tendon: no passive force)",
        m.muscles.len()
    );
}

fn robot_text(r: &Robot, path: &Path, at: At) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "robot '{}' ({}): {} {}s",
        r.name,
        path.display(),
        r.actuator_count(),
        r.joint_kind().noun()
    );
    robot_section(&mut out, r, at);
    out
}

fn robot_section(out: &mut String, r: &Robot, at: At) {
    let p = match &r.actuation {
        Actuation::Stewart(p) => p,
        Actuation::Serial(arm) => return arm_section(out, r, arm, at),
    };
    let (min, max) = (p.stroke_m[0], p.stroke_m[1]);
    let _ = writeln!(
        out,
        "stroke [{}, {}] mm, leg force limit {} N, Jacobian condition limit {}",
        mm(min),
        mm(max),
        sig(p.max_force_n),
        sig(r.max_jacobian_condition)
    );
    body_lines(out, r);
    let geometry: &StewartGeometry = &p.geometry;
    let pose = at.pose();
    let lengths = geometry.leg_lengths(&pose);
    let _ = writeln!(
        out,
        "\njoints (mm; base b_i in B, platform a_i in A{}) and leg lengths {}:",
        if r.fixing_support.is_some() {
            ", after the fixing support"
        } else {
            ""
        },
        at.words()
    );
    let mut t = Table::new(&[
        "leg",
        "base joint (mm)",
        "platform joint (mm)",
        "length (mm)",
        "above min (mm)",
        "below max (mm)",
        "in stroke",
    ]);
    for i in 0..6 {
        let l = lengths[i];
        let b = geometry.base[i];
        let a = geometry.platform[i];
        t.row(vec![
            format!("{}", i + 1),
            vec_mm(&[b.x, b.y, b.z]),
            vec_mm(&[a.x, a.y, a.z]),
            mm(l),
            mm(l - min),
            mm(max - l),
            if l >= min && l <= max { "yes" } else { "NO" }.into(),
        ]);
    }
    t.render(out, &[0, 6]);
    let (worst, margin) = (0..6)
        .map(|i| (i, (lengths[i] - min).min(max - lengths[i])))
        .fold((0, f64::INFINITY), |a, b| if b.1 < a.1 { b } else { a });
    let condition = condition_number(&geometry.kinematics(&pose).jacobian);
    let _ = writeln!(
        out,
        "smallest stroke margin {} mm (leg {}); Jacobian condition number {} (limit {})",
        mm(margin),
        worst + 1,
        format_args!("{condition:.2}"),
        sig(r.max_jacobian_condition)
    );
}

/// A serial arm: its DH links, base and tool, and the joint values, range margins and
/// Jacobian condition at the pose (closed-form inverse kinematics on the declared branch).
fn arm_section(out: &mut String, r: &Robot, arm: &SerialArm, at: At) {
    let c = &arm.configuration;
    let _ = writeln!(
        out,
        "standard DH, branch: shoulder {:?}, elbow {:?}, wrist {:?}; Jacobian condition limit {}",
        c.shoulder,
        c.elbow,
        c.wrist,
        sig(r.max_jacobian_condition)
    );
    body_lines(out, r);
    let place = |t: &nalgebra::Isometry3<f64>| {
        let (rx, ry, rz) = t.rotation.euler_angles();
        let p = t.translation.vector;
        format!(
            "{} mm, rotation [{}, {}, {}] deg",
            vec_mm(&[p.x, p.y, p.z]),
            sig(rx.to_degrees()),
            sig(ry.to_degrees()),
            sig(rz.to_degrees())
        )
    };
    let _ = writeln!(out, "base frame 0 in B: {}", place(&arm.base));
    let _ = writeln!(out, "A in the flange frame (tool): {}", place(&arm.tool));
    let pose = at.pose();
    let solved = arm.inverse(&pose);
    let _ = writeln!(out, "\nlinks and joint angles {}:", at.words());
    let mut t = Table::new(&[
        "joint",
        "a (mm)",
        "alpha (deg)",
        "d (mm)",
        "offset (deg)",
        "angle (deg)",
        "range (deg)",
        "margin (deg)",
        "torque limit (N m)",
    ]);
    for (i, l) in arm.links.iter().enumerate() {
        let [lo, hi] = arm.joint_range_rad[i];
        let (angle, margin) = match &solved {
            Ok(q) => (
                format!("{:.2}", q[i].to_degrees()),
                format!("{:.2}", (q[i] - lo).min(hi - q[i]).to_degrees()),
            ),
            Err(_) => ("-".into(), "-".into()),
        };
        t.row(vec![
            format!("{}", i + 1),
            mm(l.a_m),
            sig(l.alpha_rad.to_degrees()),
            mm(l.d_m),
            sig(l.theta_offset_rad.to_degrees()),
            angle,
            format!("[{}, {}]", sig(lo.to_degrees()), sig(hi.to_degrees())),
            margin,
            arm.max_torque_n_m[i].map_or_else(|| "not declared".into(), sig),
        ]);
    }
    t.render(out, &[0]);
    match &solved {
        Ok(q) => {
            let condition = condition_number(&arm.jacobian(q));
            let _ = writeln!(
                out,
                "Jacobian condition number {condition:.2} (limit {})",
                sig(r.max_jacobian_condition)
            );
        }
        Err(e) => {
            let _ = writeln!(out, "UNREACHABLE: {e}");
        }
    }
}

fn body_lines(out: &mut String, r: &Robot) {
    let _ = writeln!(
        out,
        "moving body: mass {} kg, centre of mass {} mm in A{}",
        sig(r.body.mass),
        vec_mm(&[r.body.com.x, r.body.com.y, r.body.com.z]),
        if r.body_parts.is_empty() {
            String::new()
        } else {
            format!(" ({})", r.body_parts)
        }
    );
    if let Some(s) = &r.fixing_support {
        let _ = writeln!(
            out,
            "fixing support: robot frame S at {} mm in B, rotation [{}, {}, {}] deg",
            vec_mm(&s.offset_m),
            sig(s.rotation_rad[0].to_degrees()),
            sig(s.rotation_rad[1].to_degrees()),
            sig(s.rotation_rad[2].to_degrees())
        );
    }
}

fn experiment_text(e: &Experiment) -> String {
    let mut out = String::new();
    let path = &e.path;
    let _ = writeln!(
        out,
        "experiment '{}' ({}): {} analysis, {} actions over {:.3} s, sampled at {} Hz",
        e.name,
        e.file.display(),
        match e.analysis {
            crate::config::experiment::Analysis::Inverse => "inverse",
            crate::config::experiment::Analysis::Forward => "forward",
        },
        path.actions.len(),
        path.duration(),
        sig(e.sample_rate_hz)
    );
    let _ = writeln!(
        out,
        "robot '{}' ({}), model '{}' ({}, {} muscles)",
        e.robot.name,
        e.robot_file.display(),
        e.model.name,
        e.model_file.display(),
        e.model.muscles.len()
    );
    let start = &path.start;
    let angles = start.fixed_xyz_angles();
    let _ = writeln!(
        out,
        "start pose: translation {} mm, rotation [{}, {}, {}] deg (fixed X-Y-Z); pivot {} mm in A; \
         gravity {} m/s²",
        vec_mm(&[start.position.x, start.position.y, start.position.z]),
        sig(angles[0].to_degrees()),
        sig(angles[1].to_degrees()),
        sig(angles[2].to_degrees()),
        vec_mm(&[path.pivot.x, path.pivot.y, path.pivot.z]),
        format_args!(
            "[{}, {}, {}]",
            sig(e.gravity_m_s2[0]),
            sig(e.gravity_m_s2[1]),
            sig(e.gravity_m_s2[2])
        )
    );

    out.push_str("\nactions:\n");
    let mut t = Table::new(&[
        "#", "label", "motion", "axis", "amount", "speed", "profile", "from (s)", "to (s)",
    ]);
    for (k, a) in path.actions.iter().enumerate() {
        let (t0, t1) = path.action_interval(k);
        let (motion, axis, amount, speed) = match &a.motion {
            Motion::Translate(axis) => (
                "translate",
                vec_plain(axis),
                format!("{} mm", sig(a.amount * 1e3)),
                format!("{} mm/s", sig(a.speed * 1e3)),
            ),
            Motion::Rotate(axis) => (
                "rotate",
                vec_plain(axis),
                format!("{} deg", sig(a.amount.to_degrees())),
                format!("{} deg/s", sig(a.speed.to_degrees())),
            ),
            Motion::Move {
                translation,
                rotation,
            } => (
                "move",
                format!(
                    "by {} mm, {} deg",
                    vec_plain(&(translation * 1e3)),
                    vec_plain(&rotation.map(f64::to_degrees))
                ),
                "100 %".into(),
                format!("{} %/s", sig(a.speed * 100.0)),
            ),
        };
        let profile = match a.profile {
            crate::path::Profile::Constant => "constant".to_string(),
            crate::path::Profile::Trapezoidal { accel_time_s } => {
                format!("trapezoidal, {} s ramps", sig(accel_time_s))
            }
            crate::path::Profile::Quintic => "quintic".to_string(),
        };
        t.row(vec![
            format!("{}", k + 1),
            a.label.clone(),
            motion.into(),
            axis,
            amount,
            speed,
            profile,
            format!("{t0:.3}"),
            format!("{t1:.3}"),
        ]);
    }
    t.render(&mut out, &[1, 2, 3, 6]);

    if !e.checkpoints.is_empty() {
        out.push_str("\ncheckpoints:\n");
        let mut t = Table::new(&["name", "action", "progress", "time (s)"]);
        for cp in &e.checkpoints {
            let progress = match path.actions.get(cp.action).map(|a| &a.motion) {
                Some(Motion::Translate(_)) => format!("{} mm", sig(cp.progress * 1e3)),
                Some(Motion::Rotate(_)) => format!("{} deg", sig(cp.progress.to_degrees())),
                _ => format!("{} %", sig(cp.progress * 100.0)),
            };
            t.row(vec![
                cp.name.clone(),
                format!("{}", cp.action + 1),
                progress,
                format!("{:.3}", cp.time_s),
            ]);
        }
        t.render(&mut out, &[0]);
    }

    let _ = writeln!(out, "\nchecks ({}):", e.checks.len());
    if e.checks.is_empty() {
        out.push_str("  none\n");
    } else {
        let checkpoint = |i: usize| {
            e.checkpoints
                .get(i)
                .map(|c| c.name.clone())
                .unwrap_or_default()
        };
        let actions = |a: &[usize]| {
            a.iter()
                .map(|k| format!("{}", k + 1))
                .collect::<Vec<_>>()
                .join(", ")
        };
        let mut t = Table::new(&["#", "kind", "what", "name"]);
        for (i, c) in e.checks.iter().enumerate() {
            let (kind, what, name) = match c {
                Check::PeakLegForce {
                    name,
                    checkpoint: cp,
                    target_n,
                    rel_tol,
                } => (
                    "peak-leg-force",
                    format!(
                        "{} N ± {} % at {}",
                        sig(*target_n),
                        sig(rel_tol * 100.0),
                        checkpoint(*cp)
                    ),
                    name,
                ),
                Check::PeakMuscleForce {
                    name,
                    checkpoint: cp,
                    target_n,
                    rel_tol,
                    muscle,
                } => (
                    "peak-muscle-force",
                    format!(
                        "{} N ± {} % at {}{}",
                        sig(*target_n),
                        sig(rel_tol * 100.0),
                        checkpoint(*cp),
                        muscle
                            .as_ref()
                            .map(|m| format!(", carried by {m}"))
                            .unwrap_or_default()
                    ),
                    name,
                ),
                Check::DominantMuscle {
                    name,
                    actions: a,
                    muscle,
                } => (
                    "dominant-muscle",
                    format!("{muscle} over actions {}", actions(a)),
                    name,
                ),
                Check::GrowthOrder { name, order } => (
                    "growth-order",
                    order
                        .iter()
                        .map(|g| format!("[{}]", actions(g)))
                        .collect::<Vec<_>>()
                        .join(" > "),
                    name,
                ),
                Check::InverseConsistency { name, rel_tol } => (
                    "inverse-consistency",
                    format!("relative difference <= {}", sig(*rel_tol)),
                    name,
                ),
                Check::MaxTrackingError { name, max_m } => (
                    "max-tracking-error",
                    format!("<= {} mm", sig(max_m * 1e3)),
                    name,
                ),
            };
            t.row(vec![format!("{}", i + 1), kind.into(), what, name.clone()]);
        }
        t.render(&mut out, &[1, 2, 3]);
    }
    if !e.stop_on.is_empty() {
        let names: Vec<&str> = e.stop_on.iter().map(|k| k.name()).collect();
        let _ = writeln!(out, "stops at the first crossing of: {}", names.join(", "));
    }

    let at = At::ExperimentStart(&path.start);
    let _ = writeln!(out, "\nrobot '{}':", e.robot.name);
    robot_section(&mut out, &e.robot, at);
    muscles_section(&mut out, &e.model, at);
    out
}
