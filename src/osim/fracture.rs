//! `export-osim`, the model: the source `.osim` with the femur split at the fracture plane, for
//! playback of a reduction in OpenSim.
//!
//! # What is written
//!
//! The source text is kept byte for byte except for these edits (a text splice on the positions
//! roxmltree gives, so comments, formatting and every element this module does not touch stay
//! as they were):
//!
//! * **A new body** `DISTAL` (`femur_distal_r` for `femur_r`; `FEMUR_distal` for a name without a
//!   side suffix), inserted after the femur in the `BodySet`. Its frame coincides with the
//!   femur's when the six fracture coordinates are 0, so every element moved to it keeps its
//!   numbers.
//! * **A fracture joint** `fracture_r` (a `CustomJoint`, inserted after the hip), parent the femur,
//!   child `DISTAL`. Both joint frames are at the fracture site `S` (the point of the hip-knee line
//!   in the plane) with the axes of reductio's B and A (`X = +y_femur`, `Y = +z_femur`,
//!   `Z = +x_femur`, orientation `(0, pi/2, pi/2)` as OpenSim's body-fixed x-y-z sequence). The
//!   spatial transform is
//!
//!   ```text
//!     rotation1 = fracture_rz about Z,  rotation2 = fracture_ry about Y,  rotation3 = fracture_rx about X
//!     translation1..3 = fracture_tx, fracture_ty, fracture_tz along X, Y, Z of the parent frame
//!     X_FM = (t, Rz(rz) Ry(ry) Rx(rx))
//!   ```
//!
//!   OpenSim applies the rotations about the successively rotated axes, so `R = Rz Ry Rx`:
//!   reductio's fixed-axis X-Y-Z angles ([`crate::mechanics::pose`]), and the six coordinates
//!   (m and rad in the model; m and deg in the `.mot`) are exactly a reductio pose of A in B
//!   (`x_B = t + R x_A`).
//! * **The distal elements moved to `DISTAL`**, the same rule as `import-osim`'s: every path
//!   point (`PathPoint`, `ConditionalPathPoint`, `MovingPathPoint`, of any path in the file) and
//!   every `Marker` on the femur with `y < plane` (a moving point evaluated at the import
//!   posture: every coordinate 0, the knee at the model's locked angle), and every wrap object of
//!   the femur whose centre (`translation`) has `y < plane`, its element copied verbatim.
//! * **The femur's child joints below the plane re-parented to `DISTAL`**: every joint whose
//!   parent is the femur and whose child frame is at `y < plane` in the import posture (the knee;
//!   the patellofemoral joint where there is one), so the tibia, patella and foot move with the
//!   distal fragment.
//! * **Mass.** The femur's mass `m`, centre of mass `c` and inertia `I_c` (about `c`) are split
//!   between the fragments by the fraction `f` of the hip-knee length above the plane, keeping
//!   the whole bone's mass, centre of mass and inertia at the reduced pose exactly:
//!
//!   ```text
//!     m_p = f m,  m_d = (1 - f) m
//!     c_p = H + (f/2) (K - H) + d,  c_d = H + ((1 + f)/2) (K - H) + d,  d = c - (H + K)/2
//!     P   = m f (1 - f) L^2 / 4 (E - u u^T)      (both COMs' parallel-axis terms about c)
//!     I_p = f (I_c - P),  I_d = (1 - f) (I_c - P)
//!   ```
//!
//!   with `H`, `K` the hip and knee centres, `L = |K - H|`, `u = (K - H) / L`: the fragments of a
//!   uniform rod along the hip-knee line, shifted together by the source's COM offset `d`, so
//!   `m_p c_p + m_d c_d = m c` and `I_p + I_d + P = I_c`. `I_c - P` must be a physical inertia
//!   (positive principal moments obeying the triangle inequality); a femur too slender for the
//!   split is refused.
//!
//! Everything else attached to the femur (its display meshes, contact geometry, offset frames of
//! other components) stays on the proximal fragment. A model that is already fractured, or that
//! already has an element with one of the new names, is refused.

use std::ops::Range;
use std::path::Path;

use nalgebra::{Matrix3, Vector3};
use roxmltree::Node;

use super::kinematics::Posture;
use super::model::{self, Model};
use super::OsimError;

/// Options of [`fracture_text`].
#[derive(Debug, Clone, PartialEq)]
pub struct FractureOptions {
    /// The femur body (default `femur_r`).
    pub femur_body: String,
    /// The plane as a fraction of the hip-knee length from the hip (as `import-osim` records it).
    pub level_fraction: f64,
    /// The knee angle of the import posture (rad; only moving path points depend on it).
    pub knee_angle_rad: f64,
}

/// The femur's mass properties split between the fragments (femur frame, SI units).
#[derive(Debug, Clone, PartialEq)]
pub struct MassSplit {
    /// Fraction `f` of the hip-knee length above the plane.
    pub fraction: f64,
    /// Masses (kg) of the proximal and distal fragments.
    pub mass_kg: [f64; 2],
    /// Centres of mass (m, femur frame; the distal body's frame is the femur's at the reduced
    /// pose).
    pub com_m: [Vector3<f64>; 2],
    /// Inertias about each COM, `[Ixx Iyy Izz Ixy Ixz Iyz]` (kg m^2), as OpenSim writes them.
    pub inertia_kg_m2: [[f64; 6]; 2],
}

/// The fractured model and what was done to make it.
#[derive(Debug, Clone, PartialEq)]
pub struct FracturedModel {
    /// The new .osim text.
    pub text: String,
    /// The femur (now the proximal fragment) and the new distal body.
    pub femur_body: String,
    pub distal_body: String,
    /// The fracture joint.
    pub joint: String,
    /// Its coordinates, in the order `tx, ty, tz, rx, ry, rz`.
    pub coordinates: [String; 6],
    /// The knee coordinate and its angle (rad) in the import posture.
    pub knee_coordinate: String,
    pub knee_angle_rad: f64,
    /// The plane (`y`, m) and the site (the joint frames' origin), in the femur frame.
    pub level_y_femur_m: f64,
    pub site_femur_m: Vector3<f64>,
    /// Names of the path points, markers and wrap objects moved to the distal body, and of the
    /// joints re-parented to it.
    pub moved_points: Vec<String>,
    pub moved_markers: Vec<String>,
    pub moved_wrap_objects: Vec<String>,
    pub reparented_joints: Vec<String>,
    /// The mass split.
    pub mass: MassSplit,
}

/// Body-fixed x-y-z angles (rad) of the joint frames in the femur: `Rx(0) Ry(pi/2) Rz(pi/2)` has
/// the columns `(0, 1, 0)`, `(0, 0, 1)`, `(1, 0, 0)`, the B axes in femur coordinates
/// ([`FractureFrame::rotation`] transposed).
pub const FRAME_ORIENTATION: [f64; 3] = [
    0.0,
    std::f64::consts::FRAC_PI_2,
    std::f64::consts::FRAC_PI_2,
];

/// A text replacement on the source: `range` (bytes) becomes `text`.
struct Edit {
    range: Range<usize>,
    text: String,
}

fn insert(at: usize, text: String) -> Edit {
    Edit {
        range: at..at,
        text,
    }
}

/// XML escape for attribute values and text.
fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            c => out.push(c),
        }
    }
    out
}

/// Shortest round-trip decimals, space-separated.
fn numbers(v: &[f64]) -> String {
    v.iter()
        .map(|x| format!("{x}"))
        .collect::<Vec<_>>()
        .join(" ")
}

/// The blanks before `n` on its line (empty when something else precedes it).
fn indent_of<'t>(text: &'t str, n: Node) -> &'t str {
    let start = n.range().start;
    let line_start = text[..start].rfind('\n').map_or(0, |i| i + 1);
    let before = &text[line_start..start];
    if before.chars().all(|c| c == ' ' || c == '\t') {
        before
    } else {
        ""
    }
}

/// `n`'s range widened to the blanks and the line break before it, so removing it leaves no
/// empty line.
fn line_range(text: &str, n: Node) -> Range<usize> {
    let r = n.range();
    let start = r.start - indent_of(text, n).len();
    let before = &text[..start];
    let start = if before.ends_with("\r\n") {
        start - 2
    } else if before.ends_with('\n') {
        start - 1
    } else {
        start
    };
    start..r.end
}

/// Replaces the text of element `n` (its one non-blank text child) by `new`.
fn replace_text(n: Node, new: String, context: &str) -> Result<Edit, OsimError> {
    let texts: Vec<Node> = n
        .children()
        .filter(|c| c.is_text() && !c.text().unwrap_or("").trim().is_empty())
        .collect();
    match texts.as_slice() {
        [t] => Ok(Edit {
            range: t.range(),
            text: new,
        }),
        _ => Err(OsimError::InvalidValue {
            element: n.tag_name().name().into(),
            context: format!("{context} (line {})", model::line(n)),
            reason: "expected one text value".into(),
        }),
    }
}

/// The socket element `n` (naming the femur), with its last path segment renamed `distal`.
fn resocket(n: Node, distal: &str, context: &str) -> Result<Edit, OsimError> {
    let old = model::text(n);
    let prefix = old.trim_end_matches('/');
    let prefix = &prefix[..prefix.len() - model::last_segment(&old).len()];
    replace_text(n, escape(&format!("{prefix}{distal}")), context)
}

/// The first present child among `tags`.
fn socket<'a, 'i>(n: Node<'a, 'i>, tags: &[&str]) -> Option<Node<'a, 'i>> {
    tags.iter().find_map(|t| model::child(n, t))
}

/// Follows a joint's parent-frame socket through its `PhysicalOffsetFrame`s to the socket that
/// names a body; that socket element if the body is `femur`.
fn parent_socket_on<'a, 'i>(joint: Node<'a, 'i>, femur: &str) -> Option<Node<'a, 'i>> {
    let frames: Vec<Node> = model::child(joint, "frames")
        .map(|f| {
            model::elements(f)
                .filter(|c| c.has_tag_name("PhysicalOffsetFrame"))
                .collect()
        })
        .unwrap_or_default();
    let mut s = socket(
        joint,
        &["socket_parent_frame", "socket_parent_frame_connectee_name"],
    )?;
    for _ in 0..=frames.len() {
        let name = model::text(s);
        let name = model::last_segment(&name);
        match frames.iter().find(|f| f.attribute("name") == Some(name)) {
            None => return (name == femur).then_some(s),
            Some(f) => s = socket(*f, &["socket_parent", "socket_parent_connectee_name"])?,
        }
    }
    None
}

/// Names of the new components: distal body, joint, coordinates `tx ty tz rx ry rz`.
fn new_names(femur: &str) -> (String, String, [String; 6]) {
    let (stem, side) = match femur.rsplit_once('_') {
        Some((stem, side)) if side == "r" || side == "l" => (stem, format!("_{side}")),
        _ => (femur, String::new()),
    };
    let coordinate = |c: &str| format!("fracture_{c}{side}");
    (
        format!("{stem}_distal{side}"),
        format!("fracture{side}"),
        ["tx", "ty", "tz", "rx", "ry", "rz"].map(coordinate),
    )
}

/// `[Ixx Iyy Izz Ixy Ixz Iyz]` as a symmetric matrix, and back.
fn inertia_matrix(v: &[f64; 6]) -> Matrix3<f64> {
    Matrix3::new(v[0], v[3], v[4], v[3], v[1], v[5], v[4], v[5], v[2])
}

fn inertia_vector(m: &Matrix3<f64>) -> [f64; 6] {
    [
        m[(0, 0)],
        m[(1, 1)],
        m[(2, 2)],
        m[(0, 1)],
        m[(0, 2)],
        m[(1, 2)],
    ]
}

/// Whether a symmetric inertia is physical: principal moments `> 0` (or all 0) obeying the
/// triangle inequality, with a relative slack of 1e-12.
fn physical_inertia(m: &Matrix3<f64>) -> bool {
    let e = m.symmetric_eigen().eigenvalues;
    let scale = e.abs().max();
    if scale == 0.0 {
        return true;
    }
    let slack = 1e-12 * scale;
    let (a, b, c) = (e[0], e[1], e[2]);
    a > 0.0 && b > 0.0 && c > 0.0 && a + b >= c - slack && b + c >= a - slack && a + c >= b - slack
}

/// The split of the module documentation.
fn split_mass(
    m: f64,
    c: Vector3<f64>,
    inertia: &[f64; 6],
    hip: Vector3<f64>,
    knee: Vector3<f64>,
    f: f64,
) -> Option<MassSplit> {
    let axis = knee - hip;
    let l = axis.norm();
    let u = axis / l;
    let d = c - (hip + knee) / 2.0;
    let p = (Matrix3::identity() - u * u.transpose()) * (m * f * (1.0 - f) * l * l / 4.0);
    let rest = inertia_matrix(inertia) - p;
    if m > 0.0 && !physical_inertia(&rest) {
        return None;
    }
    Some(MassSplit {
        fraction: f,
        mass_kg: [f * m, (1.0 - f) * m],
        com_m: [
            hip + axis * (f / 2.0) + d,
            hip + axis * ((1.0 + f) / 2.0) + d,
        ],
        inertia_kg_m2: [
            inertia_vector(&(rest * f)),
            inertia_vector(&(rest * (1.0 - f))),
        ],
    })
}

fn vec3_of(n: Node, tag: &str, context: &str) -> Result<Vector3<f64>, OsimError> {
    model::vec3(n, tag, context)
}

/// The fractured model of the .osim text `text` (see the module documentation). `path` names
/// the file in messages.
pub fn fracture_text(
    path: &Path,
    text: &str,
    opts: &FractureOptions,
) -> Result<FracturedModel, OsimError> {
    let femur = opts.femur_body.as_str();
    let doc = super::parse_document(path, text)?;
    let parsed = Model::from_document(&doc)?;
    let posture = Posture::new(&parsed, femur, opts.knee_angle_rad)?;
    if let Some((joint, _)) = &posture.fracture_joint {
        return Err(OsimError::InvalidOption(format!(
            "the model is already fractured (joint {joint} joins {femur} to a distal fragment)"
        )));
    }
    let f = opts.level_fraction;
    if !(f > 0.0 && f < 1.0) {
        return Err(OsimError::InvalidOption(format!(
            "fracture level fraction {} is not strictly between 0 and 1",
            crate::config::num(f)
        )));
    }
    let (hip, knee) = (posture.hip_centre, posture.knee_centre);
    let site = hip + (knee - hip) * f;
    let plane_y = site.y;
    let (distal, joint_name, coordinates) = new_names(femur);
    let root = doc.root_element();
    let taken = [distal.as_str(), joint_name.as_str()]
        .into_iter()
        .chain(coordinates.iter().map(String::as_str))
        .find(|n| {
            root.descendants()
                .any(|e| e.is_element() && e.attribute("name") == Some(*n))
        });
    if let Some(name) = taken {
        return Err(OsimError::InvalidOption(format!(
            "the model already has an element named {name}, a name the fracture needs (is it \
             already fractured?)"
        )));
    }
    let model_node = model::child(root, "Model").ok_or_else(|| OsimError::MissingElement {
        element: "Model".into(),
        context: "OpenSimDocument".into(),
    })?;
    let objects = |set: &str| {
        model::child(model_node, set)
            .and_then(|s| model::child(s, "objects"))
            .ok_or_else(|| OsimError::MissingElement {
                element: format!("{set}/objects"),
                context: format!("Model (line {})", model::line(model_node)),
            })
    };
    let femur_node = model::elements(objects("BodySet")?)
        .find(|b| b.has_tag_name("Body") && b.attribute("name") == Some(femur))
        .ok_or_else(|| OsimError::MissingElement {
            element: format!("Body {femur}"),
            context: "BodySet".into(),
        })?;
    let body_ctx = format!("Body {femur}");
    let joint_nodes: Vec<Node> = model::elements(objects("JointSet")?).collect();
    let hip_node = joint_nodes
        .iter()
        .zip(&parsed.joints)
        .find(|(_, j)| j.child.body == femur)
        .map(|(n, _)| *n)
        .ok_or_else(|| OsimError::MissingElement {
            element: format!("joint with child body {femur} (the hip)"),
            context: "JointSet".into(),
        })?;

    let mut edits: Vec<Edit> = Vec::new();

    // Mass split.
    let mass_node = model::child(femur_node, "mass");
    let com_node = model::child(femur_node, "mass_center");
    let inertia_node = model::child(femur_node, "inertia");
    let (Some(mass_node), Some(com_node), Some(inertia_node)) = (mass_node, com_node, inertia_node)
    else {
        return Err(OsimError::MissingElement {
            element: "mass, mass_center and inertia".into(),
            context: format!("{body_ctx} (line {})", model::line(femur_node)),
        });
    };
    let m = model::fixed_numbers::<1>(femur_node, "mass", &body_ctx)?[0];
    let c = vec3_of(femur_node, "mass_center", &body_ctx)?;
    let inertia = model::fixed_numbers::<6>(femur_node, "inertia", &body_ctx)?;
    if m < 0.0 {
        return Err(OsimError::InvalidValue {
            element: "mass".into(),
            context: format!("{body_ctx} (line {})", model::line(mass_node)),
            reason: format!("negative mass {m} kg"),
        });
    }
    let mass = split_mass(m, c, &inertia, hip, knee, f).ok_or_else(|| OsimError::InvalidValue {
        element: "inertia".into(),
        context: format!("{body_ctx} (line {})", model::line(inertia_node)),
        reason:
            "splitting the femur at the plane leaves a non-physical inertia (the parallel-axis \
                 terms of the two fragments exceed the femur's own inertia)"
                .into(),
    })?;
    edits.push(replace_text(
        mass_node,
        numbers(&[mass.mass_kg[0]]),
        &body_ctx,
    )?);
    edits.push(replace_text(
        com_node,
        numbers(mass.com_m[0].as_slice()),
        &body_ctx,
    )?);
    edits.push(replace_text(
        inertia_node,
        numbers(&mass.inertia_kg_m2[0]),
        &body_ctx,
    )?);

    // Wrap objects of the femur below the plane: removed here, copied into the new body.
    let mut moved_wrap_objects = Vec::new();
    let mut wrap_copies = Vec::new();
    if let Some(set) =
        model::child(femur_node, "WrapObjectSet").and_then(|w| model::child(w, "objects"))
    {
        for w in model::elements(set) {
            let name = w.attribute("name").unwrap_or("").to_string();
            let ctx = format!("{} {name} on body {femur}", w.tag_name().name());
            let centre = match model::child(w, "translation") {
                Some(_) => vec3_of(w, "translation", &ctx)?,
                None => Vector3::zeros(),
            };
            if centre.y < plane_y {
                edits.push(Edit {
                    range: line_range(text, w),
                    text: String::new(),
                });
                wrap_copies.push(format!("{}{}", indent_of(text, w), &text[w.range()]));
                moved_wrap_objects.push(name);
            }
        }
    }

    // Path points and markers on the femur below the plane.
    let knee_coordinate = posture.knee_coordinate().to_string();
    let q = |c: &str| posture.coordinate(c);
    let mut moved_points = Vec::new();
    let mut moved_markers = Vec::new();
    for n in model_node.descendants().filter(|n| n.is_element()) {
        let tag = n.tag_name().name();
        let is_point = matches!(
            tag,
            "PathPoint" | "ConditionalPathPoint" | "MovingPathPoint"
        );
        if !is_point && tag != "Marker" {
            continue;
        }
        let Some(s) = socket(
            n,
            &[
                "socket_parent_frame",
                "body",
                "socket_parent_frame_connectee_name",
            ],
        ) else {
            continue;
        };
        if model::last_segment(&model::text(s)) != femur {
            continue;
        }
        let name = n.attribute("name").unwrap_or("").to_string();
        let ctx = format!("{tag} {name}");
        let y = if is_point {
            model::path_point(n, &name)?.location(&q).y
        } else {
            vec3_of(n, "location", &ctx)?.y
        };
        if y < plane_y {
            edits.push(resocket(s, &distal, &ctx)?);
            if is_point {
                moved_points.push(name);
            } else {
                moved_markers.push(name);
            }
        }
    }

    // Joints whose parent frame is on the femur below the plane.
    let mut reparented_joints = Vec::new();
    for (n, j) in joint_nodes.iter().zip(&parsed.joints) {
        if j.parent.body != femur {
            continue;
        }
        // Where the joint is: its child frame's origin at the import posture (gait2392's knee
        // has its parent frame at the femur's origin and moves the tibia by its translations).
        let centre = match j.child_in_parent(&q) {
            Ok(x) => (x * j.child.offset).translation.vector,
            Err(_) => j.parent.offset.translation.vector,
        };
        if centre.y >= plane_y {
            continue;
        }
        let ctx = format!("joint {} parent frame", j.name);
        let s = parent_socket_on(*n, femur).ok_or_else(|| OsimError::InvalidValue {
            element: "socket_parent_frame".into(),
            context: format!("joint {} (line {})", j.name, model::line(*n)),
            reason: format!("cannot find the socket that attaches it to {femur}"),
        })?;
        edits.push(resocket(s, &distal, &ctx)?);
        reparented_joints.push(j.name.clone());
    }

    // The new body, after the femur.
    let body_indent = indent_of(text, femur_node);
    let unit = model::elements(femur_node)
        .next()
        .map(|c| indent_of(text, c))
        .and_then(|i| i.strip_prefix(body_indent))
        .filter(|u| !u.is_empty())
        .unwrap_or("\t");
    let i1 = format!("{body_indent}{unit}");
    let i2 = format!("{i1}{unit}");
    let [tx, ty, tz, rx, ry, rz] = &coordinates;
    let mut body = format!(
        "\n{body_indent}<Body name=\"{d}\">\n\
         {i1}<!--The distal fragment of {fe} (y < {plane} m in its frame), added by reductio \
         export-osim. Its frame is {fe}'s when the coordinates of joint {j} are 0. Mass, centre of \
         mass and inertia: {fe}'s split by the fraction {frac} of the hip-knee length above the \
         plane (see reductio's src/osim/fracture.rs).-->\n\
         {i1}<mass>{mass}</mass>\n\
         {i1}<mass_center>{com}</mass_center>\n\
         {i1}<inertia>{inertia}</inertia>\n\
         {i1}<WrapObjectSet name=\"wrapobjectset\">\n\
         {i2}<objects>",
        d = escape(&distal),
        fe = escape(femur),
        j = escape(&joint_name),
        plane = plane_y,
        frac = f,
        mass = numbers(&[mass.mass_kg[1]]),
        com = numbers(mass.com_m[1].as_slice()),
        inertia = numbers(&mass.inertia_kg_m2[1]),
    );
    for w in &wrap_copies {
        body.push('\n');
        body.push_str(w);
    }
    body.push_str(&format!(
        "\n{i2}</objects>\n{i2}<groups />\n{i1}</WrapObjectSet>\n{body_indent}</Body>"
    ));
    edits.push(insert(femur_node.range().end, body));

    // The fracture joint, after the hip.
    let ji = indent_of(text, hip_node);
    let j1 = format!("{ji}{unit}");
    let j2 = format!("{j1}{unit}");
    let j3 = format!("{j2}{unit}");
    let j4 = format!("{j3}{unit}");
    let parent_frame = format!("{femur}_fracture");
    let child_frame = format!("{distal}_fracture");
    let mut joint = format!(
        "\n{ji}<CustomJoint name=\"{j}\">\n\
         {j1}<!--The fracture, added by reductio export-osim: parent {fe}, child {d}, both frames \
         at the fracture site with reductio's B and A axes (X = +y, Y = +z, Z = +x of {fe}). The \
         coordinates are a reductio pose of A in B: translations {tx}, {ty}, {tz} (m) along X, Y, \
         Z, rotation R = Rz({rz}) Ry({ry}) Rx({rx}).-->\n\
         {j1}<socket_parent_frame>{pf}</socket_parent_frame>\n\
         {j1}<socket_child_frame>{cf}</socket_child_frame>\n\
         {j1}<coordinates>",
        j = escape(&joint_name),
        fe = escape(femur),
        d = escape(&distal),
        pf = escape(&parent_frame),
        cf = escape(&child_frame),
    );
    // Listed in the order the transform axes use them.
    let pi = std::f64::consts::PI;
    for (name, range) in [
        (rz, [-pi, pi]),
        (ry, [-pi, pi]),
        (rx, [-pi, pi]),
        (tx, [-0.2, 0.2]),
        (ty, [-0.2, 0.2]),
        (tz, [-0.2, 0.2]),
    ] {
        joint.push_str(&format!(
            "\n{j2}<Coordinate name=\"{n}\">\n\
             {j3}<default_value>0</default_value>\n\
             {j3}<default_speed_value>0</default_speed_value>\n\
             {j3}<range>{r}</range>\n\
             {j3}<clamped>false</clamped>\n\
             {j3}<locked>false</locked>\n\
             {j3}<prescribed_function />\n\
             {j3}<prescribed>false</prescribed>\n\
             {j2}</Coordinate>",
            n = escape(name),
            r = numbers(&range),
        ));
    }
    joint.push_str(&format!("\n{j1}</coordinates>\n{j1}<frames>"));
    for (frame, body_name) in [(&parent_frame, femur), (&child_frame, distal.as_str())] {
        joint.push_str(&format!(
            "\n{j2}<PhysicalOffsetFrame name=\"{fr}\">\n\
             {j3}<socket_parent>/bodyset/{b}</socket_parent>\n\
             {j3}<translation>{t}</translation>\n\
             {j3}<orientation>{o}</orientation>\n\
             {j2}</PhysicalOffsetFrame>",
            fr = escape(frame),
            b = escape(body_name),
            t = numbers(site.as_slice()),
            o = numbers(&FRAME_ORIENTATION),
        ));
    }
    joint.push_str(&format!("\n{j1}</frames>\n{j1}<SpatialTransform>"));
    for (axis_name, coordinate, axis) in [
        ("rotation1", rz, "0 0 1"),
        ("rotation2", ry, "0 1 0"),
        ("rotation3", rx, "1 0 0"),
        ("translation1", tx, "1 0 0"),
        ("translation2", ty, "0 1 0"),
        ("translation3", tz, "0 0 1"),
    ] {
        joint.push_str(&format!(
            "\n{j2}<TransformAxis name=\"{axis_name}\">\n\
             {j3}<coordinates>{c}</coordinates>\n\
             {j3}<axis>{axis}</axis>\n\
             {j3}<LinearFunction name=\"function\">\n\
             {j4}<coefficients>1 0</coefficients>\n\
             {j3}</LinearFunction>\n\
             {j2}</TransformAxis>",
            c = escape(coordinate),
        ));
    }
    joint.push_str(&format!("\n{j1}</SpatialTransform>\n{ji}</CustomJoint>"));
    edits.push(insert(hip_node.range().end, joint));

    let text = apply(path, text, edits)?;
    Ok(FracturedModel {
        text,
        femur_body: femur.to_string(),
        distal_body: distal,
        joint: joint_name,
        coordinates,
        knee_coordinate,
        knee_angle_rad: opts.knee_angle_rad,
        level_y_femur_m: plane_y,
        site_femur_m: site,
        moved_points,
        moved_markers,
        moved_wrap_objects,
        reparented_joints,
        mass,
    })
}

/// Applies non-overlapping edits to `text`.
fn apply(path: &Path, text: &str, mut edits: Vec<Edit>) -> Result<String, OsimError> {
    edits.sort_by_key(|e| (e.range.start, e.range.end));
    let mut out =
        String::with_capacity(text.len() + edits.iter().map(|e| e.text.len()).sum::<usize>());
    let mut at = 0;
    for e in &edits {
        if e.range.start < at {
            return Err(OsimError::InvalidValue {
                element: "Model".into(),
                context: path.display().to_string(),
                reason: format!(
                    "two changes of the fracture overlap near line {} (nested path points or \
                     wrap objects?)",
                    text[..e.range.start].matches('\n').count() + 1
                ),
            });
        }
        out.push_str(&text[at..e.range.start]);
        out.push_str(&e.text);
        at = e.range.end;
    }
    out.push_str(&text[at..]);
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::osim::FractureFrame;

    #[test]
    fn frame_orientation_gives_the_b_axes() {
        let [a, b, c] = FRAME_ORIENTATION;
        let r = nalgebra::Rotation3::from_axis_angle(&Vector3::x_axis(), a)
            * nalgebra::Rotation3::from_axis_angle(&Vector3::y_axis(), b)
            * nalgebra::Rotation3::from_axis_angle(&Vector3::z_axis(), c);
        let expected = FractureFrame::rotation().transpose();
        assert!((r.matrix() - expected).abs().max() < 1e-15, "{r}");
    }

    #[test]
    fn mass_split_keeps_mass_com_and_inertia() {
        let (hip, knee) = (Vector3::zeros(), Vector3::new(-0.008, -0.408, -0.003));
        let (m, c) = (9.3014, Vector3::new(0.0, -0.17, 0.0));
        let inertia = [0.1339, 0.0351, 0.1412, 0.001, -0.002, 0.0005];
        let f = 0.6316;
        let s = split_mass(m, c, &inertia, hip, knee, f).unwrap();
        assert!((s.mass_kg[0] + s.mass_kg[1] - m).abs() < 1e-14);
        let com = (s.com_m[0] * s.mass_kg[0] + s.com_m[1] * s.mass_kg[1]) / m;
        assert!((com - c).norm() < 1e-15);
        // Parallel-axis theorem about c, computed independently.
        let about_c = |i: &[f64; 6], mass: f64, r: Vector3<f64>| {
            inertia_matrix(i) + (Matrix3::identity() * r.norm_squared() - r * r.transpose()) * mass
        };
        let total = about_c(&s.inertia_kg_m2[0], s.mass_kg[0], s.com_m[0] - c)
            + about_c(&s.inertia_kg_m2[1], s.mass_kg[1], s.com_m[1] - c);
        assert!((total - inertia_matrix(&inertia)).abs().max() < 1e-15);
        // A needle-thin femur cannot be split.
        assert!(split_mass(m, c, &[1e-4, 1e-6, 1e-4, 0.0, 0.0, 0.0], hip, knee, f).is_none());
    }

    #[test]
    fn names_follow_the_side_suffix() {
        let (d, j, c) = new_names("femur_r");
        assert_eq!((d.as_str(), j.as_str()), ("femur_distal_r", "fracture_r"));
        assert_eq!(c[0], "fracture_tx_r");
        let (d, j, c) = new_names("femur");
        assert_eq!(
            (d.as_str(), j.as_str(), c[5].as_str()),
            ("femur_distal", "fracture", "fracture_rz")
        );
    }
}
