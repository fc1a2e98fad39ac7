//! YAML text of an [`ImportedModel`] in reductio's musculoskeletal-model schema.
//!
//! A small emitter rather than a serializer: the layout (flow sequences for points, fixed
//! decimals) is part of the file's readability, and every string is double-quoted and escaped,
//! so any muscle or file name round-trips. Lengths are written in mm with 4 decimals (0.1 um),
//! angles in degrees with 6 decimals, forces and the level fraction with the shortest exact
//! decimal.

use std::fmt::Write;

use nalgebra::Vector3;

use super::{ImportedModel, ImportedWrapping};
use crate::mechanics::wrap::Fragment;

/// A double-quoted YAML scalar.
fn quoted(s: &str) -> String {
    let mut out = String::with_capacity(s.len() + 2);
    out.push('"');
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            '\n' => out.push_str("\\n"),
            '\t' => out.push_str("\\t"),
            '\r' => out.push_str("\\r"),
            c if c.is_control() || matches!(c, '\u{2028}' | '\u{2029}' | '\u{feff}') => {
                // Control characters and YAML line breaks, escaped as \uXXXX.
                let _ = write!(out, "\\u{:04X}", u32::from(c));
            }
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

/// Fixed decimals, without a minus sign on a value that rounds to zero.
fn fixed(v: f64, decimals: usize) -> String {
    let s = format!("{v:.decimals$}");
    match s.strip_prefix('-') {
        Some(rest) if rest.chars().all(|c| c == '0' || c == '.') => rest.to_string(),
        _ => s,
    }
}

/// Shortest decimal that reads back as the same f64, always with a decimal point.
fn exact(v: f64) -> String {
    let s = format!("{v}");
    if s.contains('.') {
        s
    } else {
        format!("{s}.0")
    }
}

fn mm(v: f64) -> String {
    fixed(v * 1000.0, 4)
}

fn deg(rad: f64) -> String {
    fixed(rad.to_degrees(), 6)
}

fn point_mm(p: &Vector3<f64>) -> String {
    format!("[{}, {}, {}]", mm(p.x), mm(p.y), mm(p.z))
}

fn frame_of(f: Fragment) -> &'static str {
    match f {
        Fragment::Proximal => "B",
        Fragment::Distal => "A",
    }
}

/// A unit vector with 12 decimals.
fn unit(v: &Vector3<f64>) -> String {
    format!(
        "[{}, {}, {}]",
        fixed(v.x, 12),
        fixed(v.y, 12),
        fixed(v.z, 12)
    )
}

/// `path:` and `wrap:` of a wrapped muscle (schema of `config::wrap`).
fn write_wrapping(y: &mut String, model: &ImportedModel, w: &ImportedWrapping) {
    let _ = writeln!(y, "    path:");
    for (name, fragment, p) in &w.points {
        let _ = writeln!(
            y,
            "      - {{name: {}, frame: {}, mm: {}}}",
            quoted(name),
            frame_of(*fragment),
            point_mm(p)
        );
    }
    let _ = writeln!(y, "    fixed_path_length_mm: 0.0000");
    let c = &w.cylinder;
    let _ = writeln!(y, "    wrap:");
    let _ = writeln!(y, "      name: {}", quoted(&c.name));
    let _ = writeln!(y, "      type: cylinder");
    let _ = writeln!(y, "      frame: {}", frame_of(c.fragment));
    let _ = writeln!(y, "      centre_mm: {}", point_mm(&c.centre));
    let _ = writeln!(y, "      x_axis: {}", unit(&c.axes.column(0).into_owned()));
    let _ = writeln!(y, "      z_axis: {}", unit(&c.axes.column(2).into_owned()));
    let _ = writeln!(y, "      radius_mm: {}", mm(c.radius));
    let _ = writeln!(y, "      length_mm: {}", mm(c.length));
    let _ = writeln!(y, "      quadrant: {}", quoted(c.quadrant.as_str()));
    let _ = writeln!(y, "      active: {}", c.active);
    let _ = writeln!(y, "      range: [{}, {}]", c.range.0 + 1, c.range.1 + 1);
    let t = &w.translation_body_m;
    let r = &w.xyz_body_rotation_rad;
    let source = format!(
        "{} (file {}): WrapCylinder {} on body {}, translation [{}, {}, {}] m, \
         xyz_body_rotation [{}, {}, {}] rad, radius {} m, length {} m, quadrant {}, PathWrap \
         range {} {}; centre and axes moved to the fragment's frame",
        model.osim_model_name,
        model.file_name,
        c.name,
        w.body,
        exact(t.x),
        exact(t.y),
        exact(t.z),
        exact(r.x),
        exact(r.y),
        exact(r.z),
        exact(c.radius),
        exact(c.length),
        c.quadrant.as_str(),
        w.osim_range[0],
        w.osim_range[1],
    );
    let _ = writeln!(y, "      source: {}", quoted(&source));
}

fn list_or_none(names: &[String]) -> String {
    if names.is_empty() {
        "none".into()
    } else {
        names.join(", ")
    }
}

impl ImportedModel {
    /// The YAML file: a header comment recording `command_line`, then the model. The schema's
    /// keys only (the loader rejects unknown keys); the crossing muscles that were left out are
    /// listed in `description`.
    pub fn to_yaml(&self, command_line: &str) -> String {
        let femur = &self.femur_body;
        let o = &self.frame.origin_femur_m;
        let knee_deg = deg(self.knee_angle_rad);
        let level_pct = fixed(self.level_fraction * 100.0, 2);
        let level_y = mm(self.level_y_femur_m);
        let selected: Vec<String> = self.muscles.iter().map(|m| m.name.clone()).collect();
        let description = format!(
            "Muscles crossing a transverse fracture of {femur} at {level_pct} % of the hip-knee \
             length {length} mm from the hip (plane y_{femur} = {level_y} mm), knee locked at \
             {knee_deg} deg ({knee}), imported from {file} (OpenSim model {osim}). {n} muscles: \
             {selected}. Crossing but not selected: {excluded}. Load points are the ends of the \
             path segment that spans the fracture and fixed_path_length_mm is the length of the \
             other segments, so fixed + span = OpenSim's path length (the paper uses the \
             origin-insertion line instead).",
            length = mm(self.hip_knee_length_m()),
            knee = self.knee_coordinate,
            file = self.file_name,
            osim = self.osim_model_name,
            n = self.muscles.len(),
            selected = list_or_none(&selected),
            excluded = list_or_none(&self.crossing_not_selected),
        );
        let description = if self.muscles.iter().any(|m| m.wrapping.is_some()) {
            format!(
                "{description} Muscles with a wrap object carry their whole active path (`path`, \
                 points in B or A) and the WrapCylinder (`wrap`, in the frame of the fragment \
                 carrying it) instead, so their length is OpenSim's wrapped path length at every \
                 pose; their load point on A is the first point where the path touches A (a \
                 tangent point when it wraps)."
            )
        } else {
            description
        };
        let source = format!(
            "OpenSim model {}, file {}; credits and licence as stated in the file: {}",
            self.osim_model_name,
            self.file_name,
            self.credits
                .as_deref()
                .unwrap_or("(the file states no credits or licence)"),
        );
        let frames = format!(
            "B: robot base frame, fixed to the proximal fragment (pelvis side: {femur} above the \
             fracture plane and every body reached through the hip). A: moving-platform frame, \
             fixed to the distal fragment ({femur} below the plane and every body reached \
             through the knee: tibia/fibula, patellar insertions, foot). Both have their origin \
             at the fracture site on the hip-knee line, {femur} coordinates ({}, {}, {}) mm \
             (hip centre ({}, {}, {}) mm, knee centre at knee angle 0 ({}, {}, {}) mm), fracture \
             plane y_{femur} = {level_y} mm ({level_pct} % of the hip-knee length from the hip). \
             Axes: X = +y_{femur} (superior, the bone's axial direction: stretching = translating \
             the distal fragment along -X), Y = +z_{femur} (lateral for a right leg), Z = \
             +x_{femur} (anterior; up for a supine patient). A coincides with B at the \
             anatomically reduced pose, with every OpenSim coordinate 0 except {knee} = \
             {knee_deg} deg. proximal_mm are in B, distal_mm in A.",
            mm(o.x),
            mm(o.y),
            mm(o.z),
            mm(self.hip_centre_femur_m.x),
            mm(self.hip_centre_femur_m.y),
            mm(self.hip_centre_femur_m.z),
            mm(self.knee_centre_femur_m.x),
            mm(self.knee_centre_femur_m.y),
            mm(self.knee_centre_femur_m.z),
            knee = self.knee_coordinate,
        );
        let command: String = command_line
            .chars()
            .map(|c| if c.is_control() { ' ' } else { c })
            .collect();

        let mut y = String::new();
        // `writeln!` into a String cannot fail.
        let _ = writeln!(
            y,
            "# Generated by `{command}` on the .osim named below; do not edit by hand."
        );
        let _ = writeln!(y, "name: {}", quoted(&self.name));
        let _ = writeln!(y, "description: {}", quoted(&description));
        let _ = writeln!(y, "source: {}", quoted(&source));
        let _ = writeln!(y, "frames: {}", quoted(&frames));
        let _ = writeln!(
            y,
            "fracture: {{level_fraction: {}, level_y_femur_mm: {level_y}, knee_angle_deg: {knee_deg}}}",
            exact(self.level_fraction),
        );
        let _ = writeln!(y, "default_law: zajac-passive");
        if self.muscles.is_empty() {
            let _ = writeln!(y, "muscles: []");
        } else {
            let _ = writeln!(y, "muscles:");
        }
        for m in &self.muscles {
            let _ = writeln!(y, "  - name: {}", quoted(&m.name));
            if let Some(full) = m.full_name {
                let _ = writeln!(y, "    full_name: {}", quoted(full));
            }
            let _ = writeln!(
                y,
                "    max_isometric_force_n: {}",
                exact(m.max_isometric_force_n)
            );
            let _ = writeln!(
                y,
                "    optimal_fibre_length_mm: {}",
                mm(m.optimal_fibre_length_m)
            );
            let _ = writeln!(
                y,
                "    tendon_slack_length_mm: {}",
                mm(m.tendon_slack_length_m)
            );
            let _ = writeln!(y, "    pennation_angle_deg: {}", deg(m.pennation_angle_rad));
            if let Some(w) = &m.wrapping {
                write_wrapping(&mut y, self, w);
                let c = &w.cylinder;
                let source = format!(
                    "{} {} {} (file {}): the {} active path points (B: proximal fragment, A: \
                     distal) and the WrapCylinder {} on {}",
                    self.osim_model_name,
                    m.element,
                    m.name,
                    self.file_name,
                    w.points.len(),
                    c.name,
                    w.body,
                );
                let _ = writeln!(y, "    source: {}", quoted(&source));
                continue;
            }
            let _ = writeln!(y, "    proximal_mm: {}", point_mm(&m.proximal_b_m));
            let _ = writeln!(y, "    distal_mm: {}", point_mm(&m.distal_a_m));
            let _ = writeln!(y, "    fixed_path_length_mm: {}", mm(m.fixed_path_length_m));
            let source = format!(
                "{} {} {} (file {}): path points {} -> {} span the fracture; fixed_path_length = \
                 the other {} segment(s) of the {} active points",
                self.osim_model_name,
                m.element,
                m.name,
                self.file_name,
                m.span_points.0,
                m.span_points.1,
                m.active_points.saturating_sub(2),
                m.active_points,
            );
            let _ = writeln!(y, "    source: {}", quoted(&source));
        }
        y
    }
}
