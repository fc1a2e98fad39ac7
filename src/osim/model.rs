//! Reading the parts of an OpenSim 4 `.osim` document that the importer needs: joints (with
//! their parent/child offset frames), coordinates used by functions, and muscle paths.
//!
//! Offsets follow OpenSim 4: a joint's `socket_parent_frame` / `socket_child_frame` names either
//! a `PhysicalOffsetFrame` in the joint's `frames` list (translation in metres in the parent
//! frame, orientation as a body-fixed x-y-z rotation sequence in radians) or a body directly
//! (`/bodyset/femur_r`, identity offset). Joint types other than `CustomJoint`, `WeldJoint` and
//! `PinJoint` are recorded and only rejected if a muscle point needs to be transformed through
//! them.

use nalgebra::{Isometry3, Rotation3, Translation3, Unit, UnitQuaternion, Vector3};
use roxmltree::Node;

use super::spline::{Function, Spline};
use super::OsimError;

/// Pose of a joint frame in the body it is attached to.
#[derive(Debug, Clone)]
pub(crate) struct Frame {
    pub body: String,
    pub offset: Isometry3<f64>,
}

/// One `TransformAxis` of a `CustomJoint`'s `SpatialTransform`.
#[derive(Debug, Clone)]
pub(crate) struct TransformAxis {
    pub coordinate: Option<String>,
    pub axis: Unit<Vector3<f64>>,
    pub function: Function,
}

#[derive(Debug, Clone)]
pub(crate) enum JointKind {
    /// rotation1..3 then translation1..3.
    Custom(Box<[TransformAxis; 6]>),
    Weld,
    /// Rotation about the z axis of the joint frames by the coordinate.
    Pin {
        coordinate: String,
    },
    /// Any other joint type (its element name).
    Unsupported(String),
}

#[derive(Debug, Clone)]
pub(crate) struct Joint {
    pub name: String,
    pub parent: Frame,
    pub child: Frame,
    pub kind: JointKind,
}

impl Joint {
    /// Pose of the child body in the parent body for the coordinate values `q`:
    /// `X_PF * X_FM(q) * X_CM^-1` (OpenSim: rotations applied in order about the successively
    /// rotated axes, translations along axes of the parent joint frame F).
    pub fn child_in_parent(&self, q: &dyn Fn(&str) -> f64) -> Result<Isometry3<f64>, OsimError> {
        let x_fm = match &self.kind {
            JointKind::Weld => Isometry3::identity(),
            JointKind::Pin { coordinate } => Isometry3::from_parts(
                Translation3::identity(),
                UnitQuaternion::from_axis_angle(&Vector3::z_axis(), q(coordinate)),
            ),
            JointKind::Custom(axes) => {
                let value =
                    |a: &TransformAxis| a.function.eval(a.coordinate.as_deref().map_or(0.0, q));
                let mut rotation = UnitQuaternion::identity();
                for a in &axes[..3] {
                    rotation *= UnitQuaternion::from_axis_angle(&a.axis, value(a));
                }
                let translation: Vector3<f64> = axes[3..]
                    .iter()
                    .map(|a| a.axis.into_inner() * value(a))
                    .sum();
                Isometry3::from_parts(translation.into(), rotation)
            }
            JointKind::Unsupported(kind) => {
                return Err(OsimError::Unsupported {
                    what: "joint type",
                    kind: kind.clone(),
                    context: format!("joint {}", self.name),
                })
            }
        };
        Ok(self.parent.offset * x_fm * self.child.offset.inverse())
    }
}

/// Kinds of muscle path point (OpenSim `PathPoint`, `ConditionalPathPoint`, `MovingPathPoint`).
#[derive(Debug, Clone)]
pub(crate) enum PointKind {
    Fixed(Vector3<f64>),
    /// Active only while `range[0] <= q <= range[1]` (inclusive, as OpenSim).
    Conditional {
        location: Vector3<f64>,
        coordinate: String,
        range: [f64; 2],
    },
    /// x, y, z location (m) as functions of one coordinate each.
    Moving(Box<[(String, Function); 3]>),
}

#[derive(Debug, Clone)]
pub(crate) struct PathPoint {
    pub name: String,
    pub body: String,
    pub kind: PointKind,
}

impl PathPoint {
    /// Location in its body frame (m) at `q`, active or not.
    pub fn location(&self, q: &dyn Fn(&str) -> f64) -> Vector3<f64> {
        match &self.kind {
            PointKind::Fixed(p) | PointKind::Conditional { location: p, .. } => *p,
            PointKind::Moving(f) => Vector3::new(
                f[0].1.eval(q(&f[0].0)),
                f[1].1.eval(q(&f[1].0)),
                f[2].1.eval(q(&f[2].0)),
            ),
        }
    }

    /// Location in its body frame (m) if the point is active at `q`.
    pub fn active_location(&self, q: &dyn Fn(&str) -> f64) -> Option<Vector3<f64>> {
        match &self.kind {
            PointKind::Fixed(p) => Some(*p),
            PointKind::Conditional {
                location,
                coordinate,
                range,
            } => {
                let v = q(coordinate);
                (range[0] <= v && v <= range[1]).then_some(*location)
            }
            PointKind::Moving(_) => Some(self.location(q)),
        }
    }
}

/// A muscle: parameters in SI units and its path.
#[derive(Debug, Clone)]
pub(crate) struct Muscle {
    pub name: String,
    /// Element name, e.g. `Thelen2003Muscle`.
    pub kind: String,
    pub max_isometric_force: f64,
    pub optimal_fiber_length: f64,
    pub tendon_slack_length: f64,
    pub pennation_angle_at_optimal: f64,
    pub points: Vec<PathPoint>,
    /// Line of the muscle element in the file.
    pub line: u32,
    /// The path's `PathWrapSet`, in order.
    pub wraps: Vec<PathWrap>,
}

/// One `PathWrap` of a muscle's `PathWrapSet`.
#[derive(Debug, Clone)]
pub(crate) struct PathWrap {
    /// Name of the wrap object.
    pub object: String,
    /// OpenSim `range`: 1-based `PathPointSet` indices, `< 1` meaning the first / last point.
    pub range: [i64; 2],
}

/// A wrap object of a body's `WrapObjectSet`.
#[derive(Debug, Clone)]
pub(crate) struct WrapObject {
    pub name: String,
    /// The body carrying it.
    pub body: String,
    /// Element name: `WrapCylinder`, `WrapSphere`, `WrapEllipsoid`, `WrapTorus`, ...
    pub kind: String,
    /// `translation` in the body frame (m).
    pub translation: Vector3<f64>,
    /// `xyz_body_rotation` (rad, body-fixed X-Y-Z).
    pub xyz_body_rotation: Vector3<f64>,
    /// `radius` and `length` (m) of a `WrapCylinder`, as written (checked by the importer).
    pub radius: Option<f64>,
    pub length: Option<f64>,
    /// `quadrant` (default `all`).
    pub quadrant: String,
    /// `active` (default true).
    pub active: bool,
}

impl WrapObject {
    /// Rotation of the wrap frame in its body frame (body-fixed X-Y-Z, as OpenSim).
    pub fn rotation(&self) -> UnitQuaternion<f64> {
        xyz_body_fixed(self.xyz_body_rotation)
    }
}

/// The parsed model.
#[derive(Debug, Clone)]
pub(crate) struct Model {
    pub name: String,
    pub credits: Option<String>,
    pub joints: Vec<Joint>,
    pub muscles: Vec<Muscle>,
    /// `<range>` of each joint coordinate (rad or m) and the line of its `<Coordinate>`.
    pub coordinate_ranges: Vec<(String, [f64; 2], u32)>,
    /// Every body's wrap objects.
    pub wrap_objects: Vec<WrapObject>,
}

pub(crate) fn elements<'a, 'i>(n: Node<'a, 'i>) -> impl Iterator<Item = Node<'a, 'i>> {
    n.children().filter(|c| c.is_element())
}

pub(crate) fn child<'a, 'i>(n: Node<'a, 'i>, tag: &str) -> Option<Node<'a, 'i>> {
    elements(n).find(|c| c.has_tag_name(tag))
}

fn missing(element: &str, context: &str) -> OsimError {
    OsimError::MissingElement {
        element: element.into(),
        context: context.into(),
    }
}

fn req_child<'a, 'i>(n: Node<'a, 'i>, tag: &str, context: &str) -> Result<Node<'a, 'i>, OsimError> {
    child(n, tag).ok_or_else(|| missing(tag, context))
}

/// All text inside an element (comments excluded), trimmed.
pub(crate) fn text(n: Node) -> String {
    let s: String = n
        .children()
        .filter(|c| c.is_text())
        .filter_map(|c| c.text())
        .collect();
    s.trim().to_string()
}

/// 1-based line of an element's start tag, for messages.
pub(crate) fn line(n: Node) -> u32 {
    n.document().text_pos_at(n.range().start).row
}

pub(crate) fn name_attr(n: Node) -> String {
    n.attribute("name").unwrap_or("").to_string()
}

/// Last non-empty segment of a component path (`/jointset/knee_r/knee_angle_r` -> `knee_angle_r`).
pub(crate) fn last_segment(path: &str) -> &str {
    path.trim()
        .rsplit('/')
        .find(|s| !s.is_empty())
        .unwrap_or("")
}

pub(crate) fn numbers(n: Node, context: &str) -> Result<Vec<f64>, OsimError> {
    let tag = n.tag_name().name();
    text(n)
        .split_whitespace()
        .map(|w| match w.parse::<f64>() {
            Ok(v) if v.is_finite() => Ok(v),
            _ => Err(OsimError::InvalidValue {
                element: tag.into(),
                context: context.into(),
                reason: format!("{w:?} is not a finite number"),
            }),
        })
        .collect()
}

pub(crate) fn fixed_numbers<const N: usize>(
    n: Node,
    tag: &str,
    context: &str,
) -> Result<[f64; N], OsimError> {
    let node = req_child(n, tag, context)?;
    let v = numbers(node, context)?;
    v.as_slice()
        .try_into()
        .map_err(|_| OsimError::InvalidValue {
            element: tag.into(),
            context: context.into(),
            reason: format!("expected {N} numbers, found {}", v.len()),
        })
}

fn number(n: Node, tag: &str, context: &str) -> Result<f64, OsimError> {
    fixed_numbers::<1>(n, tag, context).map(|[v]| v)
}

pub(crate) fn vec3(n: Node, tag: &str, context: &str) -> Result<Vector3<f64>, OsimError> {
    fixed_numbers::<3>(n, tag, context).map(Vector3::from)
}

fn unit_axis(n: Node, context: &str) -> Result<Unit<Vector3<f64>>, OsimError> {
    let v = vec3(n, "axis", context)?;
    Unit::try_new(v, 1e-12).ok_or_else(|| OsimError::InvalidValue {
        element: "axis".into(),
        context: context.into(),
        reason: "zero axis".into(),
    })
}

/// Text of the first present child among `tags` (OpenSim 4 socket names, then older names).
fn socket(n: Node, tags: &[&str], context: &str) -> Result<String, OsimError> {
    tags.iter()
        .find_map(|t| child(n, t).map(text))
        .filter(|s| !s.is_empty())
        .ok_or_else(|| missing(tags[0], context))
}

/// Deepest nesting of `MultiplierFunction`s accepted (bounds the recursion on hostile input).
const MAX_FUNCTION_NESTING: usize = 16;

/// Parses a function element (`Constant`, `LinearFunction`, `SimmSpline`, ...).
fn function(n: Node, context: &str) -> Result<Function, OsimError> {
    nested_function(n, context, 0)
}

fn nested_function(n: Node, context: &str, depth: usize) -> Result<Function, OsimError> {
    let kind = n.tag_name().name();
    let ctx = format!("{kind} in {context}");
    let knots = || -> Result<(Vec<f64>, Vec<f64>), OsimError> {
        Ok((
            numbers(req_child(n, "x", &ctx)?, &ctx)?,
            numbers(req_child(n, "y", &ctx)?, &ctx)?,
        ))
    };
    match kind {
        "Constant" => Ok(Function::Constant(number(n, "value", &ctx)?)),
        "LinearFunction" => {
            let [slope, intercept] = fixed_numbers::<2>(n, "coefficients", &ctx)?;
            Ok(Function::Linear { slope, intercept })
        }
        "SimmSpline" => {
            let (x, y) = knots()?;
            Spline::simm(x, y)
                .map(Function::Spline)
                .map_err(|e| e.within(&ctx))
        }
        "NaturalCubicSpline" => {
            let (x, y) = knots()?;
            Spline::natural(x, y)
                .map(Function::Spline)
                .map_err(|e| e.within(&ctx))
        }
        "PiecewiseLinearFunction" => {
            let (x, y) = knots()?;
            Function::piecewise_linear(x, y).map_err(|e| e.within(&ctx))
        }
        "MultiplierFunction" if depth < MAX_FUNCTION_NESTING => Ok(Function::Multiplier {
            scale: number(n, "scale", &ctx)?,
            function: Box::new(nested_function(function_child(n, &ctx)?, &ctx, depth + 1)?),
        }),
        "MultiplierFunction" => Err(OsimError::InvalidValue {
            element: kind.into(),
            context: context.into(),
            reason: format!("nested deeper than {MAX_FUNCTION_NESTING}"),
        }),
        other => Err(OsimError::Unsupported {
            what: "function type",
            kind: other.into(),
            context: context.into(),
        }),
    }
}

/// The function held by `n`: a child element named `function` (OpenSim 4 `name="function"`),
/// or the element inside a `<function>` wrapper (older files).
fn function_child<'a, 'i>(n: Node<'a, 'i>, context: &str) -> Result<Node<'a, 'i>, OsimError> {
    if let Some(wrapper) = child(n, "function") {
        return elements(wrapper)
            .next()
            .ok_or_else(|| missing("function", context));
    }
    elements(n)
        .find(|c| c.attribute("name") == Some("function"))
        .ok_or_else(|| missing("function", context))
}

/// Body-fixed x-y-z rotation sequence (OpenSim `orientation`).
pub(crate) fn xyz_body_fixed(o: Vector3<f64>) -> UnitQuaternion<f64> {
    let r = Rotation3::from_axis_angle(&Vector3::x_axis(), o.x)
        * Rotation3::from_axis_angle(&Vector3::y_axis(), o.y)
        * Rotation3::from_axis_angle(&Vector3::z_axis(), o.z);
    UnitQuaternion::from_rotation_matrix(&r)
}

/// Resolves a joint's frame socket to a body and the frame's pose in it, following chains of
/// `PhysicalOffsetFrame`s in the joint's `frames` list.
fn resolve_frame(joint: Node, socket_path: &str, context: &str) -> Result<Frame, OsimError> {
    let offsets: Vec<Node> = child(joint, "frames")
        .map(|f| {
            elements(f)
                .filter(|c| c.has_tag_name("PhysicalOffsetFrame"))
                .collect()
        })
        .unwrap_or_default();
    let mut offset = Isometry3::identity();
    let mut name = last_segment(socket_path).to_string();
    // Each offset frame can be used once; a longer chain would be a cycle.
    for _ in 0..=offsets.len() {
        let Some(f) = offsets
            .iter()
            .find(|f| f.attribute("name") == Some(name.as_str()))
        else {
            return Ok(Frame { body: name, offset });
        };
        let fctx = format!("PhysicalOffsetFrame {name} of {context}");
        let t = vec3(*f, "translation", &fctx)?;
        let o = vec3(*f, "orientation", &fctx)?;
        offset = Isometry3::from_parts(t.into(), xyz_body_fixed(o)) * offset;
        name = last_segment(&socket(
            *f,
            &["socket_parent", "socket_parent_connectee_name"],
            &fctx,
        )?)
        .to_string();
    }
    Err(OsimError::InvalidValue {
        element: "frames".into(),
        context: context.into(),
        reason: "cyclic PhysicalOffsetFrame parents".into(),
    })
}

fn joint(n: Node) -> Result<Joint, OsimError> {
    let name = name_attr(n);
    let context = format!("joint {name} (line {})", line(n));
    let kind_name = n.tag_name().name();
    let parent = resolve_frame(
        n,
        &socket(
            n,
            &["socket_parent_frame", "socket_parent_frame_connectee_name"],
            &context,
        )?,
        &context,
    )?;
    let child_frame = resolve_frame(
        n,
        &socket(
            n,
            &["socket_child_frame", "socket_child_frame_connectee_name"],
            &context,
        )?,
        &context,
    )?;
    let kind = match kind_name {
        "CustomJoint" => {
            let st = req_child(n, "SpatialTransform", &context)?;
            let mut axes = Vec::with_capacity(6);
            for axis_name in [
                "rotation1",
                "rotation2",
                "rotation3",
                "translation1",
                "translation2",
                "translation3",
            ] {
                let actx = format!("TransformAxis {axis_name} of {context}");
                let a = elements(st)
                    .find(|c| {
                        c.has_tag_name("TransformAxis") && c.attribute("name") == Some(axis_name)
                    })
                    .ok_or_else(|| missing(&format!("TransformAxis {axis_name}"), &context))?;
                let coordinate = child(a, "coordinates")
                    .map(text)
                    .and_then(|s| s.split_whitespace().next().map(str::to_string));
                axes.push(TransformAxis {
                    coordinate,
                    axis: unit_axis(a, &actx)?,
                    function: function(function_child(a, &actx)?, &actx)?,
                });
            }
            let axes: [TransformAxis; 6] = axes
                .try_into()
                .map_err(|_| missing("TransformAxis", &context))?;
            JointKind::Custom(Box::new(axes))
        }
        "WeldJoint" => JointKind::Weld,
        "PinJoint" => {
            let coordinate = child(n, "coordinates")
                .and_then(|c| elements(c).find(|e| e.has_tag_name("Coordinate")))
                .map(name_attr)
                .ok_or_else(|| missing("Coordinate", &context))?;
            JointKind::Pin { coordinate }
        }
        other => JointKind::Unsupported(other.into()),
    };
    Ok(Joint {
        name,
        parent,
        child: child_frame,
        kind,
    })
}

pub(crate) fn path_point(n: Node, muscle: &str) -> Result<PathPoint, OsimError> {
    let name = name_attr(n);
    let context = format!("path point {name} of muscle {muscle} (line {})", line(n));
    let body = last_segment(&socket(n, &["socket_parent_frame", "body"], &context)?).to_string();
    let kind = match n.tag_name().name() {
        "PathPoint" => PointKind::Fixed(vec3(n, "location", &context)?),
        "ConditionalPathPoint" => PointKind::Conditional {
            location: vec3(n, "location", &context)?,
            coordinate: last_segment(&socket(n, &["socket_coordinate", "coordinate"], &context)?)
                .to_string(),
            range: fixed_numbers::<2>(n, "range", &context)?,
        },
        "MovingPathPoint" => {
            let mut f = Vec::with_capacity(3);
            for c in ["x", "y", "z"] {
                let coordinate = socket(
                    n,
                    &[
                        &format!("socket_{c}_coordinate"),
                        &format!("{c}_coordinate"),
                    ],
                    &context,
                )?;
                let loc = req_child(n, &format!("{c}_location"), &context)?;
                let fnode = elements(loc)
                    .next()
                    .ok_or_else(|| missing(&format!("{c}_location function"), &context))?;
                f.push((
                    last_segment(&coordinate).to_string(),
                    function(fnode, &context)?,
                ));
            }
            let f: [(String, Function); 3] = f
                .try_into()
                .map_err(|_| missing("x/y/z_location", &context))?;
            PointKind::Moving(Box::new(f))
        }
        other => {
            return Err(OsimError::Unsupported {
                what: "path point type",
                kind: other.into(),
                context,
            })
        }
    };
    Ok(PathPoint { name, body, kind })
}

fn wrap_object(n: Node, body: &str) -> Result<WrapObject, OsimError> {
    let name = name_attr(n);
    let kind = n.tag_name().name().to_string();
    let context = format!("{kind} {name} on body {body}");
    let optional = |tag: &str| -> Result<Option<f64>, OsimError> {
        child(n, tag).map(|_| number(n, tag, &context)).transpose()
    };
    let (radius, length) = if kind == "WrapCylinder" {
        (optional("radius")?, optional("length")?)
    } else {
        (None, None)
    };
    Ok(WrapObject {
        translation: match child(n, "translation") {
            Some(_) => vec3(n, "translation", &context)?,
            None => Vector3::zeros(),
        },
        xyz_body_rotation: match child(n, "xyz_body_rotation") {
            Some(_) => vec3(n, "xyz_body_rotation", &context)?,
            None => Vector3::zeros(),
        },
        radius,
        length,
        quadrant: child(n, "quadrant")
            .map(text)
            .unwrap_or_else(|| "all".into()),
        active: child(n, "active").map(text).is_none_or(|t| t != "false"),
        body: body.to_string(),
        kind,
        name,
    })
}

fn muscle(n: Node) -> Result<Muscle, OsimError> {
    let name = name_attr(n);
    let context = format!("muscle {name} (line {})", line(n));
    let path = req_child(n, "GeometryPath", &context)?;
    let set = req_child(
        req_child(path, "PathPointSet", &context)?,
        "objects",
        &context,
    )?;
    let points = elements(set)
        .map(|p| path_point(p, &name))
        .collect::<Result<Vec<_>, _>>()?;
    let wraps = match child(path, "PathWrapSet").and_then(|w| child(w, "objects")) {
        None => Vec::new(),
        Some(o) => elements(o)
            .map(|w| {
                let wctx = format!("PathWrap {} of muscle {name}", name_attr(w));
                let object = socket(w, &["wrap_object", "socket_wrap_object"], &wctx)?;
                let range = match child(w, "range") {
                    None => [-1, -1],
                    Some(r) => {
                        let v = numbers(r, &wctx)?;
                        match v.as_slice() {
                            [a, b] if a.fract() == 0.0 && b.fract() == 0.0 => {
                                [*a as i64, *b as i64]
                            }
                            _ => {
                                return Err(OsimError::InvalidValue {
                                    element: "range".into(),
                                    context: wctx,
                                    reason: format!("expected two integers, found {v:?}"),
                                })
                            }
                        }
                    }
                };
                Ok(PathWrap {
                    object: last_segment(&object).to_string(),
                    range,
                })
            })
            .collect::<Result<Vec<_>, OsimError>>()?,
    };
    Ok(Muscle {
        kind: n.tag_name().name().to_string(),
        max_isometric_force: number(n, "max_isometric_force", &context)?,
        optimal_fiber_length: number(n, "optimal_fiber_length", &context)?,
        tendon_slack_length: number(n, "tendon_slack_length", &context)?,
        pennation_angle_at_optimal: number(n, "pennation_angle_at_optimal", &context)?,
        points,
        wraps,
        name,
        line: line(n),
    })
}

impl Model {
    /// Reads the model from a parsed document.
    pub fn from_document(doc: &roxmltree::Document) -> Result<Self, OsimError> {
        let root = doc.root_element();
        if !root.has_tag_name("OpenSimDocument") {
            return Err(missing("OpenSimDocument", "document root"));
        }
        let model = req_child(
            root,
            "Model",
            &format!("OpenSimDocument (line {})", line(root)),
        )?;
        let name = name_attr(model);
        let credits = child(model, "credits").map(text).filter(|s| !s.is_empty());
        let model_ctx = format!("Model (line {})", line(model));
        let joint_set = req_child(model, "JointSet", &model_ctx)?;
        let joint_set = req_child(
            joint_set,
            "objects",
            &format!("JointSet (line {})", line(joint_set)),
        )?;
        let joints = elements(joint_set)
            .map(joint)
            .collect::<Result<Vec<_>, _>>()?;
        let force_set = req_child(model, "ForceSet", &model_ctx)?;
        let force_set = req_child(
            force_set,
            "objects",
            &format!("ForceSet (line {})", line(force_set)),
        )?;
        let muscles = elements(force_set)
            .filter(|f| f.tag_name().name().ends_with("Muscle"))
            .map(muscle)
            .collect::<Result<Vec<_>, _>>()?;
        let mut coordinate_ranges = Vec::new();
        for c in joint_set
            .descendants()
            .filter(|c| c.is_element() && c.has_tag_name("Coordinate"))
        {
            let ctx = format!("Coordinate {} (line {})", name_attr(c), line(c));
            if child(c, "range").is_some() {
                let range = fixed_numbers::<2>(c, "range", &ctx)?;
                coordinate_ranges.push((name_attr(c), range, line(c)));
            }
        }
        let mut wrap_objects = Vec::new();
        let bodies = child(model, "BodySet")
            .and_then(|b| child(b, "objects"))
            .map(|o| elements(o).collect::<Vec<_>>())
            .unwrap_or_default();
        // The ground's own WrapObjectSet sits directly under <Ground>.
        let grounds = child(model, "Ground").into_iter();
        for body in bodies.into_iter().chain(grounds) {
            let body_name = match name_attr(body) {
                n if n.is_empty() => "ground".to_string(),
                n => n,
            };
            let Some(set) = child(body, "WrapObjectSet").and_then(|w| child(w, "objects")) else {
                continue;
            };
            for w in elements(set) {
                wrap_objects.push(wrap_object(w, &body_name)?);
            }
        }
        Ok(Self {
            name,
            credits,
            joints,
            muscles,
            coordinate_ranges,
            wrap_objects,
        })
    }
}
