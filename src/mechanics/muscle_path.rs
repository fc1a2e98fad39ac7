//! Muscle paths across the fracture and the screw-theory muscle wrench (Li et al. 2015,
//! Eqs. 10-14), straight or wrapping over a cylinder ([`super::wrap`]).
//!
//! A path is the ordered list of its points, each fixed to the proximal fragment (given in B) or
//! the distal one (given in A), plus a constant `L_fixed`, plus at most one wrap cylinder on
//! either fragment. At a pose `(c, R)` the distal points are `c + R d` in B; each segment is a
//! straight line or, for the segment the cylinder takes (see [`super::wrap`] for which), the
//! geodesic P → T₁ → helix → T₂ → Q. The path is then a chain of straight *pieces* between
//! points: path points and the tangent points.
//!
//! ```text
//!   L_mt = L_fixed + Σ_segments ℓ_s                                musculotendon length (m)
//!   dL_mt/dt = j · u,   u = [v; ω],   j = Σ_segments ∂ℓ_s/∂u
//!   straight X₁ (on B) → X₂ (on A):  ∂ℓ/∂u = [ e ; (X₂ - c) × e ]   e = (X₂ - X₁)/|X₂ - X₁|
//!   straight X₁ (on A) → X₂ (on B):  ∂ℓ/∂u = -[ e ; (X₁ - c) × e ]
//!   wrapped segment: ∂ℓ/∂u = Σ ±[g; (X - c) × g], g = W ∇ₓℓ over its ends X not on the
//!                    cylinder's fragment, ∇ₓℓ by forward-mode AD (see [`super::wrap`])
//!   wrench on A about A's origin = -f j                             (tension f >= 0)
//! ```
//!
//! Segments within one fragment (with the cylinder, if it takes them, on that fragment too) do
//! not contribute. For a straight path with one spanning segment
//! `p → c + R d` this is the paper's `e = s/|s|`, `dL/dt = e · (v + ω × R d)`, wrench
//! `-f [e; (R d) × e]`. For a cylinder on A the spanning piece ends at the tangent point `T₁`,
//! which moves over A with the pose: the load point of Eqs. 10-14 is pose-dependent.
//!
//! Departures from the paper, deliberate:
//! - Eq. 12 writes the moment part about B's origin (`S_0i = p_i × d_i / |d_i - p_i|`); here all
//!   moments are about A's origin, like the leg wrenches of Eq. 9, so the two add in one equation.
//!   The two differ by the moment transport `c × F`, which is zero only when A's origin is at B's.
//! - The load points are the ends of the pieces that span the fracture, not the muscle's origin
//!   and insertion; with the OpenSim path this reproduces OpenSim's path length.

use super::pose::{Pose, Twist};
use super::wrap::{Fragment, SegmentWrap, WrapCylinder, WrapKind};
use crate::scalar::Scalar;
use nalgebra::{Matrix3, Vector3, Vector6};

/// A path point: its fragment and its location in that fragment's frame (B or A, m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PathPoint {
    /// The fragment carrying it.
    pub fragment: Fragment,
    /// Location in B (proximal) or A (distal), m.
    pub location: Vector3<f64>,
}

/// Why a path cannot be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PathError {
    /// Fewer than two points.
    #[error("a muscle path needs at least two points")]
    TooFewPoints,
    /// The wrap range does not lie within the path.
    #[error("wrap range {first}..{last} (1-based points) is outside the path of {points} points")]
    RangeOutsidePath {
        /// First point (1-based).
        first: usize,
        /// Last point (1-based).
        last: usize,
        /// Number of points.
        points: usize,
    },
    /// A non-positive or non-finite radius or length.
    #[error("wrap cylinder {name}: {what} must be finite and > 0, got {value}")]
    BadDimension {
        /// Cylinder name.
        name: String,
        /// `radius` or `length`.
        what: &'static str,
        /// The value (m).
        value: f64,
    },
}

/// Geometry of one muscle's path across the fracture.
#[derive(Debug, Clone, PartialEq)]
pub struct MusclePath {
    points: Vec<PathPoint>,
    wrap: Option<WrapCylinder>,
    fixed_length: f64,
    /// Per segment: the constant length of a segment that never changes (both ends and, where it
    /// may wrap it, the cylinder on one fragment), else `None`.
    constant: Vec<Option<f64>>,
    /// Per segment: the wrap of a segment that the cylinder's fragment carries entirely (fixed in
    /// that fragment's frame), computed once.
    static_wrap: Vec<Option<SegmentWrap>>,
    /// Sum of the constant segments plus `fixed_length` (m).
    constant_length: f64,
}

/// Kinematics of one muscle path at a pose and twist.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MusclePathState<T: Scalar = f64> {
    /// Musculotendon length `L_mt` (m).
    pub length: T,
    /// Lengthening speed `dL_mt/dt` (m/s).
    pub speed: T,
    /// Unit vector of the first piece that spans the fracture, pointing from B's side to A's, in B.
    pub direction: Vector3<T>,
    /// That piece's load point on A relative to A's origin, in B (m): `R d` for a distal path
    /// point, `T₁ - c` for a tangent point on a cylinder on A.
    pub arm: Vector3<T>,
    /// `j` with `dL_mt/dt = j · [v; ω]` (1, m).
    pub length_jacobian: Vector6<T>,
    /// Whether the cylinder wraps the path at this pose.
    pub wrapped: bool,
}

impl<T: Scalar> MusclePathState<T> {
    /// Wrench on A about A's origin per newton of tension: `-j` (Eq. 14 column, moved to A's
    /// origin, summed over the spanning pieces). Its dot product with `u` is `-dL_mt/dt`.
    pub fn unit_wrench(&self) -> Vector6<T> {
        -self.length_jacobian
    }
}

/// A point of the path in B at a pose, with its fragment and arm from A's origin.
#[derive(Clone, Copy)]
struct Placed<T: Scalar> {
    at: Vector3<T>,
    fragment: Fragment,
}

impl MusclePath {
    /// A straight path: proximal point `p` (in B) to distal point `d` (in A), plus a constant
    /// length `fixed_length` (m) for the parts within one fragment.
    pub fn straight(proximal: Vector3<f64>, distal: Vector3<f64>, fixed_length: f64) -> Self {
        let points = vec![
            PathPoint {
                fragment: Fragment::Proximal,
                location: proximal,
            },
            PathPoint {
                fragment: Fragment::Distal,
                location: distal,
            },
        ];
        Self::new(points, None, fixed_length).unwrap_or_else(|_| unreachable!("two points"))
    }

    /// A path through `points` with an optional wrap cylinder and a constant extra length (m).
    pub fn new(
        points: Vec<PathPoint>,
        wrap: Option<WrapCylinder>,
        fixed_length: f64,
    ) -> Result<Self, PathError> {
        if points.len() < 2 {
            return Err(PathError::TooFewPoints);
        }
        let wrap = wrap.filter(|w| w.active);
        if let Some(w) = &wrap {
            let (first, last) = w.range;
            if first >= last || last >= points.len() {
                return Err(PathError::RangeOutsidePath {
                    first: first + 1,
                    last: last + 1,
                    points: points.len(),
                });
            }
            for (what, value) in [("radius", w.radius), ("length", w.length)] {
                if !(value.is_finite() && value > 0.0) {
                    return Err(PathError::BadDimension {
                        name: w.name.clone(),
                        what,
                        value,
                    });
                }
            }
        }
        let segments = points.len() - 1;
        let mut constant = vec![None; segments];
        let mut static_wrap = vec![None; segments];
        for j in 0..segments {
            let (a, b) = (&points[j], &points[j + 1]);
            if a.fragment != b.fragment {
                continue;
            }
            let straight = (b.location - a.location).norm();
            match &wrap {
                Some(w) if w.range.0 <= j && j < w.range.1 => {
                    if w.fragment == a.fragment {
                        static_wrap[j] =
                            w.wrap_segment(&w.centre, &w.axes, &a.location, &b.location);
                        // The segment's length depends on whether the cylinder takes it, which
                        // can depend on the pose through the other segments: not constant.
                    }
                }
                _ => constant[j] = Some(straight),
            }
        }
        let constant_length = fixed_length + constant.iter().flatten().sum::<f64>();
        Ok(MusclePath {
            points,
            wrap,
            fixed_length,
            constant,
            static_wrap,
            constant_length,
        })
    }

    /// The path points in order.
    pub fn points(&self) -> &[PathPoint] {
        &self.points
    }

    /// The (active) wrap cylinder.
    pub fn wrap(&self) -> Option<&WrapCylinder> {
        self.wrap.as_ref()
    }

    /// The constant extra length (m).
    pub fn fixed_length(&self) -> f64 {
        self.fixed_length
    }

    /// Length, speed and line of action at `pose` moving with `twist`.
    ///
    /// Returns `None` when a spanning piece has zero length (points coincide).
    pub fn evaluate<T: Scalar>(
        &self,
        pose: &Pose<T>,
        twist: &Twist<T>,
    ) -> Option<MusclePathState<T>> {
        let rotation = pose.rotation.to_rotation_matrix().into_inner();
        self.evaluate_rotated(pose, &rotation, twist)
    }

    /// [`evaluate`](Self::evaluate) with `pose`'s rotation matrix `R` (B from A) given, for a
    /// caller that evaluates many muscles at one pose (bit for bit the same result).
    pub fn evaluate_rotated<T: Scalar>(
        &self,
        pose: &Pose<T>,
        rotation: &Matrix3<T>,
        twist: &Twist<T>,
    ) -> Option<MusclePathState<T>> {
        let rotation = *rotation;
        let place = |fragment: Fragment, x: &Vector3<f64>| -> Vector3<T> {
            let x = x.map(T::cst);
            match fragment {
                Fragment::Proximal => x,
                Fragment::Distal => pose.position + rotation * x,
            }
        };
        // Point `j` in B, placed where it is needed (no list allocated per call).
        let placed = |j: usize| {
            let p = &self.points[j];
            Placed {
                at: place(p.fragment, &p.location),
                fragment: p.fragment,
            }
        };
        // Which segment the cylinder takes, and how.
        let mut chosen: Option<(usize, SegmentWrap<T>)> = None;
        let mut cylinder_pose = None;
        if let Some(w) = &self.wrap {
            let centre = place(w.fragment, &w.centre);
            let axes: Matrix3<T> = match w.fragment {
                Fragment::Proximal => w.axes.map(T::cst),
                Fragment::Distal => rotation * w.axes.map(T::cst),
            };
            let mut best = f64::INFINITY;
            for j in w.range.0..w.range.1 {
                let (a, b) = (&placed(j), &placed(j + 1));
                let result = if a.fragment == b.fragment && a.fragment == w.fragment {
                    self.static_wrap[j].map(|s| SegmentWrap {
                        kind: s.kind,
                        first: place(w.fragment, &s.first),
                        second: place(w.fragment, &s.second),
                        length: T::cst(s.length),
                    })
                } else {
                    w.wrap_segment(&centre, &axes, &a.at, &b.at)
                };
                let Some(s) = result else { continue };
                match s.kind {
                    WrapKind::Mandatory => {
                        chosen = Some((j, s));
                        break;
                    }
                    WrapKind::Potential => {
                        let change = s.length.re() - (b.at - a.at).norm().re();
                        if change < best {
                            best = change;
                            chosen = Some((j, s));
                        }
                    }
                }
            }
            cylinder_pose = Some((w, centre, axes));
        }
        let mut length = T::cst(self.constant_length);
        let mut jacobian = Vector6::zeros();
        let mut first_span: Option<(Vector3<T>, Vector3<T>)> = None;
        // A straight piece X₁ → X₂: its ∂ℓ/∂u, and the first spanning one for the report.
        let mut straight = |x1: &Vector3<T>, f1: Fragment, x2: &Vector3<T>, f2: Fragment| {
            if f1 == f2 {
                return Some(Vector6::zeros());
            }
            let d = x2 - x1;
            let n = d.norm();
            if n.re().is_nan() || n.re() <= 1e-12 {
                return None;
            }
            // Oriented from B's side to A's, with its load point on A.
            let (e, on_a) = match f2 {
                Fragment::Distal => (d / n, x2),
                Fragment::Proximal => (-d / n, x1),
            };
            let arm = on_a - pose.position;
            let m = arm.cross(&e);
            first_span.get_or_insert((e, arm));
            Some(Vector6::new(e.x, e.y, e.z, m.x, m.y, m.z))
        };
        for j in 0..self.points.len() - 1 {
            let (a, b) = (&placed(j), &placed(j + 1));
            match (&chosen, &cylinder_pose) {
                (Some((k, s)), Some((w, centre, axes))) if *k == j => {
                    // The straight parts locate the load point; the rates come from the whole
                    // wrapped segment.
                    straight(&a.at, a.fragment, &s.first, w.fragment)?;
                    straight(&s.second, w.fragment, &b.at, b.fragment)?;
                    length += s.length;
                    if !(a.fragment == w.fragment && b.fragment == w.fragment) {
                        jacobian += self.wrapped_rates(w, pose, centre, axes, a, b)?;
                    }
                }
                _ => {
                    jacobian += straight(&a.at, a.fragment, &b.at, b.fragment)?;
                    if self.constant[j].is_none() {
                        length += (b.at - a.at).norm();
                    }
                }
            }
        }
        let (direction, arm) = first_span?;
        let speed = jacobian.dot(&twist.as_vector());
        Some(MusclePathState {
            length,
            speed,
            direction,
            arm,
            length_jacobian: jacobian,
            wrapped: chosen.is_some(),
        })
    }

    /// `∂ℓ/∂u_k` of the wrapped segment `a → b` over `w` (at `centre`, `axes` in B), k = 0..5.
    ///
    /// The length depends on the pose only through the segment's ends in the cylinder's frame,
    /// `p = Wᵀ(P - o)` and `q = Wᵀ(Q - o)`. An end on the cylinder's fragment is fixed in that
    /// frame; an end `X` on the other fragment moves in it with
    ///
    /// ```text
    ///   δx = s Wᵀ (δv + δω × (X - c)),   s = +1 (X on A, cylinder on B), -1 (X on B, cylinder on A)
    ///   j  = Σ_moving X  s [ g_X ; (X - c) × g_X ],   g_X = W ∇ₓℓ   (the gradient in B)
    /// ```
    ///
    /// (for a cylinder on A, `δW = [δω]× W` and `δo = δv + δω × (o - c)` give
    /// `δp = -Wᵀ(δv + δω × (P - c))`). `∇ₓℓ` is taken by forward-mode AD along the three axes of
    /// `x`, one lifted evaluation of the cylinder-frame construction each: three for the usual
    /// segment with one end on each fragment, instead of one per twist direction, and the frame
    /// change stays outside the lifted arithmetic. Exact: the same decisions (real parts) and the
    /// chain rule in `T`.
    fn wrapped_rates<T: Scalar>(
        &self,
        w: &WrapCylinder,
        pose: &Pose<T>,
        centre: &Vector3<T>,
        axes: &Matrix3<T>,
        a: &Placed<T>,
        b: &Placed<T>,
    ) -> Option<Vector6<T>> {
        let local = |x: &Vector3<T>| axes.tr_mul(&(x - centre));
        let ends = [(a, local(&a.at)), (b, local(&b.at))];
        let mut rates = Vector6::zeros();
        for moving in 0..2 {
            let (end, _) = &ends[moving];
            let s = match (end.fragment, w.fragment) {
                (Fragment::Distal, Fragment::Proximal) => 1.0,
                (Fragment::Proximal, Fragment::Distal) => -1.0,
                _ => continue,
            };
            let mut gradient = Vector3::<T>::zeros();
            for k in 0..3 {
                let lift = |e: usize| {
                    let x = &ends[e].1;
                    Vector3::from_fn(|i, _| {
                        T::lift(x[i], T::cst(if e == moving && i == k { 1.0 } else { 0.0 }))
                    })
                };
                let (_, _, length, _) = w.wrap_local(&lift(0), &lift(1))?;
                gradient[k] = T::unlift(length).1;
            }
            let g = axes * gradient * T::cst(s);
            let m = (end.at - pose.position).cross(&g);
            rates += Vector6::new(g.x, g.y, g.z, m.x, m.y, m.z);
        }
        Some(rates)
    }
}
