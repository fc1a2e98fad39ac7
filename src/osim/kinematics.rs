//! The posture used for the import: every coordinate 0 except the knee coordinate, which is the
//! user's locked knee angle. Gives every body's pose in the femur frame and the fragment each
//! body belongs to.

use std::collections::{HashMap, VecDeque};

use nalgebra::{Isometry3, Point3, Vector3};

use super::model::{Joint, JointKind, Model};
use super::spline::Function;
use super::OsimError;

/// Side of the fracture a body (or a femur point) is on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Fragment {
    /// Pelvis side: the femur above the plane and every body reached through the hip.
    Proximal,
    /// Knee side: the femur below the plane and every body reached through the knee.
    Distal,
}

/// Edge of the joint tree from a body towards the femur.
#[derive(Debug, Clone, Copy)]
struct Edge {
    joint: usize,
    /// The next body towards the femur is the joint's parent.
    towards_parent: bool,
}

pub(crate) struct Posture<'m> {
    model: &'m Model,
    femur: String,
    knee_coordinate: String,
    knee_angle: f64,
    edges: HashMap<String, Edge>,
    sides: HashMap<String, Fragment>,
    /// Hip centre (origin of the hip joint's child frame) in the femur frame, m.
    pub hip_centre: Vector3<f64>,
    /// Knee centre (origin of the knee joint's child frame at knee angle 0) in the femur frame, m.
    pub knee_centre: Vector3<f64>,
    /// The fracture joint of an already fractured model: its name and the origin of its parent
    /// frame in the femur frame (m).
    pub fracture_joint: Option<(String, Vector3<f64>)>,
}

/// Whether `j` is a fracture joint of `femur` (see the module documentation).
pub(crate) fn is_fracture_joint(j: &Joint, femur: &str) -> bool {
    let JointKind::Custom(axes) = &j.kind else {
        return false;
    };
    if j.parent.body != femur || j.child.body == femur {
        return false;
    }
    let mut names: Vec<&str> = Vec::with_capacity(6);
    for a in axes.iter() {
        let identity = matches!(a.function, Function::Linear { slope, intercept }
            if slope == 1.0 && intercept == 0.0);
        match a.coordinate.as_deref() {
            Some(c) if identity && !c.is_empty() && !names.contains(&c) => names.push(c),
            _ => return false,
        }
    }
    true
}

impl<'m> Posture<'m> {
    /// Finds the hip (the joint whose child is `femur`) and the knee (the first joint whose parent
    /// is `femur` with a coordinate-driven rotation about z), and the joint tree around the femur.
    pub fn new(model: &'m Model, femur: &str, knee_angle: f64) -> Result<Self, OsimError> {
        let hip = model
            .joints
            .iter()
            .find(|j| j.child.body == femur)
            .ok_or_else(|| OsimError::MissingElement {
                element: format!("joint with child body {femur} (the hip)"),
                context: "JointSet".into(),
            })?;
        let fracture = model.joints.iter().find(|j| is_fracture_joint(j, femur));
        let distal = fracture.map(|j| j.child.body.as_str());
        let (knee, knee_coordinate) = model
            .joints
            .iter()
            .filter(|j| {
                (j.parent.body == femur && !is_fracture_joint(j, femur))
                    || Some(j.parent.body.as_str()) == distal
            })
            .find_map(|j| match &j.kind {
                JointKind::Pin { coordinate } => Some((j, coordinate.clone())),
                JointKind::Custom(axes) => axes[..3]
                    .iter()
                    .find(|a| (a.axis.into_inner() - Vector3::z()).norm() < 1e-9)
                    .and_then(|a| a.coordinate.clone())
                    .map(|c| (j, c)),
                _ => None,
            })
            .ok_or_else(|| OsimError::MissingElement {
                element: format!(
                    "joint with parent body {femur} and a coordinate rotating about z (the knee)"
                ),
                context: "JointSet".into(),
            })?;
        // Breadth-first search of the joint tree from the femur.
        let mut edges = HashMap::new();
        let mut sides = HashMap::new();
        let mut queue = VecDeque::from([femur.to_string()]);
        while let Some(body) = queue.pop_front() {
            for (index, j) in model.joints.iter().enumerate() {
                let (next, towards_parent) = if j.parent.body == body {
                    (&j.child.body, true)
                } else if j.child.body == body {
                    (&j.parent.body, false)
                } else {
                    continue;
                };
                if next == femur || edges.contains_key(next) {
                    continue;
                }
                let side = match sides.get(&body) {
                    Some(s) => *s,
                    // In a fractured model only the fracture joint leads to the distal fragment;
                    // any other child of the femur is fixed to the proximal one.
                    None if towards_parent
                        && (fracture.is_none() || is_fracture_joint(j, femur)) =>
                    {
                        Fragment::Distal
                    }
                    None => Fragment::Proximal,
                };
                edges.insert(
                    next.clone(),
                    Edge {
                        joint: index,
                        towards_parent,
                    },
                );
                sides.insert(next.clone(), side);
                queue.push_back(next.clone());
            }
        }
        let hip_centre = hip.child.offset.translation.vector;
        let zero = |_: &str| 0.0;
        let mut knee_frame = knee.child_in_parent(&zero)? * knee.child.offset;
        if let Some(j) = fracture.filter(|j| j.child.body == knee.parent.body) {
            knee_frame = j.child_in_parent(&zero)? * knee_frame;
        }
        Ok(Self {
            model,
            femur: femur.to_string(),
            knee_coordinate,
            knee_angle,
            edges,
            sides,
            hip_centre,
            knee_centre: knee_frame.translation.vector,
            fracture_joint: fracture.map(|j| (j.name.clone(), j.parent.offset.translation.vector)),
        })
    }

    /// Coordinate value in this posture (rad or m).
    pub fn coordinate(&self, name: &str) -> f64 {
        if name == self.knee_coordinate {
            self.knee_angle
        } else {
            0.0
        }
    }

    /// Name of the coordinate set to the knee angle.
    pub fn knee_coordinate(&self) -> &str {
        &self.knee_coordinate
    }

    /// Fragment of a body other than the femur (`None` for the femur or an unconnected body).
    pub fn fragment(&self, body: &str) -> Option<Fragment> {
        self.sides.get(body).copied()
    }

    /// Pose of `body` in the femur frame.
    pub fn body_in_femur(&self, body: &str, context: &str) -> Result<Isometry3<f64>, OsimError> {
        let q = |c: &str| self.coordinate(c);
        let mut pose = Isometry3::identity();
        let mut current = body.to_string();
        // Walk towards the femur, composing femur <- ... <- body from the body end.
        while current != self.femur {
            let edge = self
                .edges
                .get(&current)
                .ok_or_else(|| OsimError::UnknownBody {
                    body: current.clone(),
                    context: context.into(),
                })?;
            let joint = &self.model.joints[edge.joint];
            let x = joint.child_in_parent(&q)?;
            // `towards_parent` is true when the femur side is the joint's parent.
            let (step, next) = if edge.towards_parent {
                (x, &joint.parent.body)
            } else {
                (x.inverse(), &joint.child.body)
            };
            pose = step * pose;
            current = next.clone();
        }
        Ok(pose)
    }

    /// A point given in `body` expressed in the femur frame.
    pub fn point_in_femur(
        &self,
        body: &str,
        p: &Vector3<f64>,
        context: &str,
    ) -> Result<Vector3<f64>, OsimError> {
        Ok((self.body_in_femur(body, context)? * Point3::from(*p)).coords)
    }
}
