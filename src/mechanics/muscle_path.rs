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
//!                    cylinder's fragment, ∇ₓℓ by a hand-written reverse pass (see [`super::wrap`])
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
use smallvec::SmallVec;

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

/// A point of the path in B at a pose, with its fragment.
#[derive(Clone, Copy)]
struct Placed<T: Scalar> {
    at: Vector3<T>,
    fragment: Fragment,
}

/// The segment the cylinder takes at a pose: its wrapped length (m), its rates `∂ℓ/∂u`, and the
/// tangent points `T₁`, `T₂` in B where a straight piece joins the cylinder from the other
/// fragment (`None` where the segment's end is on the cylinder's fragment: that piece lies
/// within one fragment, has no rates and locates no load point).
struct Taken<T: Scalar> {
    segment: usize,
    length: T,
    rates: Vector6<T>,
    first: Option<Vector3<T>>,
    second: Option<Vector3<T>>,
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
        if self.wrap.is_none() {
            self.evaluate_unwrapped(pose, rotation, twist)
        } else {
            self.evaluate_general(pose, rotation, twist)
        }
    }

    /// [`evaluate_rotated`](Self::evaluate_rotated) for any path, with or without a wrap
    /// cylinder.
    fn evaluate_general<T: Scalar>(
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
        // Every point placed in B once, for the choice of the wrapped segment and for the sum
        // (on the stack up to eight points).
        let mut placed: SmallVec<[Placed<T>; 8]> = SmallVec::new();
        for p in &self.points {
            placed.push(Placed {
                at: place(p.fragment, &p.location),
                fragment: p.fragment,
            });
        }
        // Which segment the cylinder takes, how, and its rates ∂ℓ/∂u.
        let mut taken: Option<Taken<T>> = None;
        if let Some(w) = &self.wrap {
            let centre = place(w.fragment, &w.centre);
            let axes: Matrix3<T> = match w.fragment {
                Fragment::Proximal => w.axes.map(T::cst),
                Fragment::Distal => rotation * w.axes.map(T::cst),
            };
            let mut best = f64::INFINITY;
            for j in w.range.0..w.range.1 {
                let (a, b) = (&placed[j], &placed[j + 1]);
                let candidate = if a.fragment == b.fragment && a.fragment == w.fragment {
                    // Fixed in the cylinder's fragment: no rates, and no piece that spans the
                    // fracture, so no tangent point is placed.
                    self.static_wrap[j].map(|s| {
                        let taken = Taken {
                            segment: j,
                            length: T::cst(s.length),
                            rates: Vector6::zeros(),
                            first: None,
                            second: None,
                        };
                        (s.kind, taken)
                    })
                } else {
                    Self::wrap_with_rates(w, pose, &centre, &axes, j, a, b)
                };
                let Some((kind, candidate)) = candidate else {
                    continue;
                };
                match kind {
                    WrapKind::Mandatory => {
                        taken = Some(candidate);
                        break;
                    }
                    WrapKind::Potential => {
                        let change = candidate.length.re() - (b.at - a.at).norm().re();
                        if change < best {
                            best = change;
                            taken = Some(candidate);
                        }
                    }
                }
            }
        }
        let mut length = T::cst(self.constant_length);
        let mut jacobian = Vector6::zeros();
        let mut first_span: Option<(Vector3<T>, Vector3<T>)> = None;
        // A straight piece X₁ → X₂ on two fragments: its ∂ℓ/∂u and its length `|X₂ - X₁|`
        // (`None` within one fragment: no rates), and the first spanning one for the report.
        let mut straight = |x1: &Vector3<T>, f1: Fragment, x2: &Vector3<T>, f2: Fragment| {
            if f1 == f2 {
                return Some((Vector6::zeros(), None));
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
            Some((Vector6::new(e.x, e.y, e.z, m.x, m.y, m.z), Some(n)))
        };
        for (j, pair) in placed.windows(2).enumerate() {
            let (a, b) = (&pair[0], &pair[1]);
            match (&taken, &self.wrap) {
                (Some(t), Some(w)) if t.segment == j => {
                    // The straight parts locate the load point; the rates come from the whole
                    // wrapped segment.
                    if let Some(first) = &t.first {
                        straight(&a.at, a.fragment, first, w.fragment)?;
                    }
                    if let Some(second) = &t.second {
                        straight(second, w.fragment, &b.at, b.fragment)?;
                    }
                    length += t.length;
                    jacobian += t.rates;
                }
                _ => {
                    let (rates, piece) = straight(&a.at, a.fragment, &b.at, b.fragment)?;
                    jacobian += rates;
                    if self.constant[j].is_none() {
                        length += piece.unwrap_or_else(|| (b.at - a.at).norm());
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
            wrapped: taken.is_some(),
        })
    }

    /// [`evaluate_rotated`](Self::evaluate_rotated) of a path without a wrap cylinder, the same
    /// operations bit for bit: the segments within one fragment are in `constant_length`, and
    /// each spanning piece `X₁ → X₂` adds `|X₂ - X₁|` and `[e; (X - c) × e]`.
    fn evaluate_unwrapped<T: Scalar>(
        &self,
        pose: &Pose<T>,
        rotation: &Matrix3<T>,
        twist: &Twist<T>,
    ) -> Option<MusclePathState<T>> {
        let place = |p: &PathPoint| -> Vector3<T> {
            let x = p.location.map(T::cst);
            match p.fragment {
                Fragment::Proximal => x,
                Fragment::Distal => pose.position + rotation * x,
            }
        };
        let mut length = T::cst(self.constant_length);
        let mut jacobian = Vector6::zeros();
        let mut first_span: Option<(Vector3<T>, Vector3<T>)> = None;
        for pair in self.points.windows(2) {
            let (a, b) = (&pair[0], &pair[1]);
            if a.fragment == b.fragment {
                continue;
            }
            let (x1, x2) = (place(a), place(b));
            let d = x2 - x1;
            let n = d.norm();
            if n.re().is_nan() || n.re() <= 1e-12 {
                return None;
            }
            // Oriented from B's side to A's, with its load point on A.
            let (e, on_a) = match b.fragment {
                Fragment::Distal => (d / n, x2),
                Fragment::Proximal => (-d / n, x1),
            };
            let arm = on_a - pose.position;
            let m = arm.cross(&e);
            first_span.get_or_insert((e, arm));
            jacobian += Vector6::new(e.x, e.y, e.z, m.x, m.y, m.z);
            length += n;
        }
        let (direction, arm) = first_span?;
        let speed = jacobian.dot(&twist.as_vector());
        Some(MusclePathState {
            length,
            speed,
            direction,
            arm,
            length_jacobian: jacobian,
            wrapped: false,
        })
    }

    /// The wrap of segment `a → b` over `w` (at `centre`, `axes` in B), one end at least not on
    /// the cylinder's fragment, with its rates `∂ℓ/∂u_k`, k = 0..5; `None` if it stays straight.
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
    /// `δp = -Wᵀ(δv + δω × (P - c))`). `∇ₚℓ` and `∇_qℓ` come together from one evaluation of
    /// the cylinder-frame construction and its hand-written reverse pass
    /// ([`WrapCylinder::wrap_local_with_gradient`], derived in [`super::wrap`]), in `T` itself:
    /// plain `f64` for values, and for the DAE's dual numbers the same pass differentiates the
    /// gradient again (forward over reverse), so the Jacobian stays exact. The wrap itself is the
    /// `f64` construction's bit for bit. The frame change stays outside the construction.
    fn wrap_with_rates<T: Scalar>(
        w: &WrapCylinder,
        pose: &Pose<T>,
        centre: &Vector3<T>,
        axes: &Matrix3<T>,
        segment: usize,
        a: &Placed<T>,
        b: &Placed<T>,
    ) -> Option<(WrapKind, Taken<T>)> {
        let local = |x: &Vector3<T>| axes.tr_mul(&(x - centre));
        let ((first, second, length, kind), gradient) =
            w.wrap_local_with_gradient(&local(&a.at), &local(&b.at))?;
        let mut rates = Vector6::zeros();
        for (end, gradient) in [(a, gradient[0]), (b, gradient[1])] {
            let s = match (end.fragment, w.fragment) {
                (Fragment::Distal, Fragment::Proximal) => 1.0,
                (Fragment::Proximal, Fragment::Distal) => -1.0,
                _ => continue,
            };
            let g = axes * gradient * T::cst(s);
            let m = (end.at - pose.position).cross(&g);
            rates += Vector6::new(g.x, g.y, g.z, m.x, m.y, m.z);
        }
        // A tangent point in B where a piece leaves the cylinder's fragment, and only there.
        let off = |end: &Placed<T>, x: &Vector3<T>| {
            (end.fragment != w.fragment).then(|| centre + axes * x)
        };
        let taken = Taken {
            segment,
            length,
            rates,
            first: off(a, &first),
            second: off(b, &second),
        };
        Some((kind, taken))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Quaternion, UnitQuaternion};
    use num_dual::Dual64;

    use crate::mechanics::test_rng::Rng;

    fn rajagopal() -> Vec<MusclePath> {
        let file = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("models/femur-lower-middle-rajagopal.yaml");
        let model = crate::config::model::load_model(&file).unwrap_or_else(|e| panic!("{e}"));
        model.muscles.iter().map(|m| m.path()).collect()
    }

    /// The rates of a wrapped segment by forward mode, independently of the reverse pass: one
    /// scalar dual pass of the cylinder-frame construction per coordinate of each moving end
    /// (three for the usual segment).
    fn rates_by_scalar_passes(
        w: &WrapCylinder,
        pose: &Pose,
        centre: &Vector3<f64>,
        axes: &Matrix3<f64>,
        a: &Placed<f64>,
        b: &Placed<f64>,
    ) -> Option<Vector6<f64>> {
        let local = |x: &Vector3<f64>| axes.tr_mul(&(x - centre));
        let ends = [(a, local(&a.at)), (b, local(&b.at))];
        let mut rates = Vector6::zeros();
        for moving in 0..2 {
            let (end, _) = &ends[moving];
            let s = match (end.fragment, w.fragment) {
                (Fragment::Distal, Fragment::Proximal) => 1.0,
                (Fragment::Proximal, Fragment::Distal) => -1.0,
                _ => continue,
            };
            let mut gradient = Vector3::zeros();
            for k in 0..3 {
                let lift = |e: usize| {
                    let x = &ends[e].1;
                    Vector3::from_fn(|i, _| {
                        Dual64::new(x[i], if e == moving && i == k { 1.0 } else { 0.0 })
                    })
                };
                let (_, _, length, _) = w.wrap_local(&lift(0), &lift(1))?;
                gradient[k] = length.eps;
            }
            let g = axes * gradient * s;
            let m = (end.at - pose.position).cross(&g);
            rates += Vector6::new(g.x, g.y, g.z, m.x, m.y, m.z);
        }
        Some(rates)
    }

    /// `dL/dε` of the whole path at the pose moved along `u` (`c + ε v`, `q + ε ½ ω q`, exact to
    /// first order since `ε² = 0`), and `L` in the same dual evaluation.
    fn length_along(path: &MusclePath, pose: &Pose, u: &Twist) -> (f64, f64) {
        let d = |x: f64, dx: f64| Dual64::new(x, dx);
        let q = pose.rotation.into_inner();
        let dq = Quaternion::from_imag(u.angular * 0.5) * q;
        let moved = Pose {
            position: Vector3::from_fn(|i, _| d(pose.position[i], u.linear[i])),
            rotation: UnitQuaternion::new_unchecked(Quaternion::new(
                d(q.w, dq.w),
                d(q.i, dq.i),
                d(q.j, dq.j),
                d(q.k, dq.k),
            )),
        };
        let s = path.evaluate(&moved, &Twist::zero()).expect("regular pose");
        (s.length.re, s.length.eps)
    }

    /// The path evaluation without a cylinder gives the general one's result bit for bit (value
    /// and dual parts), for every straight muscle of the shipped models at random poses.
    #[test]
    fn unwrapped_paths_match_the_general_evaluation_bit_for_bit() {
        let models = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("models");
        let mut paths = Vec::new();
        for name in [
            "femur-lower-middle-rajagopal-identified.yaml",
            "femur-lower-middle-12.yaml",
            "femur-lower-middle-rajagopal.yaml",
        ] {
            let model = crate::config::model::load_model(&models.join(name))
                .unwrap_or_else(|e| panic!("{e}"));
            paths.extend(model.muscles.iter().map(|m| m.path()));
        }
        paths.retain(|p| p.wrap.is_none());
        assert!(paths.len() >= 20, "{} straight paths", paths.len());
        // A path crossing the fracture twice, with a segment within each fragment.
        let point = |fragment, x: f64| PathPoint {
            fragment,
            location: Vector3::new(x, 0.01 * x, -0.02),
        };
        paths.push(
            MusclePath::new(
                vec![
                    point(Fragment::Proximal, 0.2),
                    point(Fragment::Proximal, 0.1),
                    point(Fragment::Distal, -0.1),
                    point(Fragment::Proximal, 0.05),
                ],
                None,
                0.01,
            )
            .expect("four points"),
        );
        let mut rng = Rng(14);
        for _ in 0..200 {
            let pose = Pose {
                position: rng.vector(0.03),
                rotation: UnitQuaternion::from_scaled_axis(rng.vector(0.3)),
            };
            let twist = Twist {
                linear: rng.vector(0.05),
                angular: rng.vector(0.5),
            };
            let rotation = pose.rotation.to_rotation_matrix().into_inner();
            // Dual parts along the first twist component: the derivative path too.
            let dual = |x: &Vector3<f64>, dx: &Vector3<f64>| {
                Vector3::from_fn(|i, _| Dual64::new(x[i], dx[i]))
            };
            let dpose = Pose {
                position: dual(&pose.position, &twist.linear),
                rotation: {
                    let q = pose.rotation.into_inner().coords.map(Dual64::from_re);
                    UnitQuaternion::new_unchecked(Quaternion::from_vector(q))
                },
            };
            let drotation = dpose.rotation.to_rotation_matrix().into_inner();
            let dtwist = Twist {
                linear: dual(&twist.linear, &twist.angular),
                angular: twist.angular.map(Dual64::from_re),
            };
            for path in &paths {
                assert_eq!(
                    path.evaluate_unwrapped(&pose, &rotation, &twist),
                    path.evaluate_general(&pose, &rotation, &twist)
                );
                assert_eq!(
                    path.evaluate_unwrapped(&dpose, &drotation, &dtwist),
                    path.evaluate_general(&dpose, &drotation, &dtwist)
                );
            }
        }
    }

    /// The reverse-pass rates give the scalar-dual passes' numbers, the wrap is the f64
    /// construction's bit for bit, and the speed and wrench are the exact derivatives of the
    /// wrapped length along the twist, at random poses of the 13 Rajagopal muscles (10 over
    /// cylinders).
    #[test]
    fn fast_rates_match_the_scalar_dual_passes_and_the_length_derivative() {
        let paths = rajagopal();
        let mut rng = Rng(2026);
        let (mut segments, mut wrapped) = (0, 0);
        let (mut worst_rates, mut worst_speed, mut worst_wrench) = (0.0f64, 0.0f64, 0.0f64);
        for _ in 0..300 {
            let pose = Pose {
                position: rng.vector(0.03),
                rotation: UnitQuaternion::from_scaled_axis(rng.vector(0.3)),
            };
            let twist = Twist {
                linear: rng.vector(0.05),
                angular: rng.vector(0.5),
            };
            let rotation = pose.rotation.to_rotation_matrix().into_inner();
            for path in &paths {
                let s = path.evaluate(&pose, &twist).expect("regular pose");
                wrapped += usize::from(s.wrapped);
                // Every segment the cylinder may take, wrapped or not at this pose.
                if let Some(w) = &path.wrap {
                    let (centre, axes) = match w.fragment {
                        Fragment::Proximal => (w.centre, w.axes),
                        Fragment::Distal => {
                            (pose.position + rotation * w.centre, rotation * w.axes)
                        }
                    };
                    let place = |j: usize| {
                        let p = &path.points[j];
                        Placed {
                            at: match p.fragment {
                                Fragment::Proximal => p.location,
                                Fragment::Distal => pose.position + rotation * p.location,
                            },
                            fragment: p.fragment,
                        }
                    };
                    for j in w.range.0..w.range.1 {
                        let (a, b) = (place(j), place(j + 1));
                        if a.fragment == w.fragment && b.fragment == w.fragment {
                            continue;
                        }
                        let old = rates_by_scalar_passes(w, &pose, &centre, &axes, &a, &b);
                        let value = w.wrap_segment(&centre, &axes, &a.at, &b.at);
                        let new = MusclePath::wrap_with_rates(w, &pose, &centre, &axes, j, &a, &b);
                        assert_eq!(old.is_some(), new.is_some());
                        assert_eq!(value.is_some(), new.is_some());
                        if let (Some(old), Some(value), Some((kind, taken))) = (old, value, new) {
                            segments += 1;
                            // The wrap itself: the f64 construction's, bit for bit, with the
                            // tangent points where a piece leaves the cylinder's fragment.
                            assert_eq!((kind, taken.length), (value.kind, value.length));
                            let off =
                                |end: &Placed<f64>, x| (end.fragment != w.fragment).then_some(x);
                            assert_eq!(taken.first, off(&a, value.first));
                            assert_eq!(taken.second, off(&b, value.second));
                            let new = taken.rates;
                            // The rates: the scalar passes' to round-off (a forward and a
                            // reverse derivative of the same construction).
                            worst_rates = worst_rates.max((old - new).norm() / old.norm());
                        }
                    }
                }
                // Speed: the derivative of the length along the twist.
                let (length, rate) = length_along(path, &pose, &twist);
                let scale = s.length_jacobian.norm() * twist.as_vector().norm();
                assert!((length - s.length).abs() <= 1e-13 * s.length);
                worst_speed = worst_speed.max((rate - s.speed).abs() / scale);
                // Wrench: -∂L/∂u_k along each twist direction.
                for k in 0..6 {
                    let mut e = Vector6::zeros();
                    e[k] = 1.0;
                    let u = Twist {
                        linear: e.fixed_rows::<3>(0).into(),
                        angular: e.fixed_rows::<3>(3).into(),
                    };
                    let (_, jk) = length_along(path, &pose, &u);
                    let wk = s.unit_wrench()[k];
                    worst_wrench = worst_wrench.max((jk + wk).abs() / s.length_jacobian.norm());
                }
            }
        }
        println!(
            "{segments} segments, {wrapped} wrapped; largest relative differences: rates \
             {worst_rates:e}, speed {worst_speed:e}, wrench {worst_wrench:e}"
        );
        assert!(segments > 1000 && wrapped > 1000);
        assert!(worst_rates <= 5e-11 && worst_speed <= 5e-11 && worst_wrench <= 5e-11);
    }
}
