//! Muscle paths that wrap over a finite cylinder (OpenSim's `WrapCylinder`), generic over the
//! scalar so that dual numbers carry exact derivatives through the wrap.
//!
//! # The cylinder
//!
//! A cylinder is fixed to one fragment (B or A). Its frame has origin `o` (the centre) and axes
//! `x̂, ŷ, ẑ` (the columns of `W`, given in the fragment's frame); the surface is the set of
//! points at distance `r` from the `ẑ` axis, and it spans `z ∈ [-h/2, h/2]` (`h` its length).
//! This is OpenSim's `WrapCylinder`: `translation` is `o`, `xyz_body_rotation` gives `W`
//! (body-fixed X-Y-Z angles), `radius` is `r`, `length` is `h`.
//!
//! # One segment over the cylinder (OpenSim 4's construction)
//!
//! Points `P`, `Q` of a path segment in the cylinder's frame, `p = Wᵀ(P - o)`, `q = Wᵀ(Q - o)`.
//! The wrapped path is P → T₁ → helix → T₂ → Q, of length
//!
//! ```text
//!   ℓ = |p - T₁| + √((r θ)² + (T₂,z - T₁,z)²) + |T₂ - q|,    θ = ∠(T₁,xy, T₂,xy)
//! ```
//!
//! with the tangent points of OpenSim's `WrapCylinder::wrapLine` (a closed-form construction,
//! reproduced step by step so that the lengths are OpenSim's):
//!
//! ```text
//!   d_p = |p_xy|,  T₁⁰ = (r²/d_p) p̂_xy ± (r √(1 - r²/d_p²)) ẑ × p̂_xy  at height p_z  (2D tangents)
//!   (same for q); the pair whose directions from the axis are closest (the shorter way round)
//!   m = p + (q - p) d_p/(d_p + d_q),  a = axis point at m_z,  n = (p - a) × (q - a) normalised
//!   apex = a + r (ẑ × n) on m's side;  plane Π through p, q, apex
//!   T₁ = T₁⁰ slid along ẑ onto Π (if that does not pass q's height), same for T₂
//! ```
//!
//! OpenSim 4.6, computing a path without a visualizer, uses these tangent points as they are
//! (no tangency iteration): they are not the exact geodesic's, and the length exceeds the
//! shortest path over the cylinder by up to 0.8 mm for the adductor magnus cylinders of the
//! Rajagopal 2016 model (a geodesic, tested first, missed OpenSim by that much). With the
//! construction above reductio reproduces OpenSim 4.6's lengths of that model to 5e-7 mm at 55
//! poses (`tests/wrap_rajagopal.rs`).
//!
//! When the path wraps (OpenSim's rules, `WrapCylinder::wrapLine`):
//! * never if `P` or `Q` is within `r` of the (infinite) axis (OpenSim's `insideRadius`);
//! * quadrant `all`: only if the straight segment crosses the infinite cylinder (closest approach
//!   of the line to the axis `< r` at a parameter strictly inside the segment, a *mandatory* wrap);
//!   a segment that misses stays straight;
//! * a quadrant `±x` / `±y` (the path may only lie on that side): a mandatory wrap as above if one
//!   end is on the allowed side; a *potential* wrap if the ends are on opposite sides and the
//!   segment's closest approach is not on the allowed side, or if neither end is on it; the
//!   tangent points are then chosen on the allowed side, the longer way round if need be;
//! * never if both tangent points lie beyond the ends (`|z| > h/2`, the finite cylinder): OpenSim's
//!   own test, which makes the length jump where a tangent point leaves the end (the documented
//!   0.55 mm jump of addmagDist_r near rz = -15.5 deg).
//!
//! Among the segments in a wrap's range, the first with a mandatory wrap is wrapped; otherwise the
//! potential wrap that adds the least length; all others stay straight
//! (`GeometryPath::applyWrapObjects`).
//!
//! # Speed, wrench and exact derivatives
//!
//! Between switches `ℓ` is a smooth closed-form function of the pose, evaluated generically
//! ([`Number`]): its lengthening speed is `dℓ/dt = j · u`, `j_k = ∂ℓ/∂u_k`. `ℓ` depends on the
//! pose only through the segment's ends in the cylinder's frame, so `j` is the gradient of the
//! cylinder-frame construction with respect to the end(s) on the other fragment (forward-mode
//! automatic differentiation along the three axes of each, all three in one pass of a vector
//! dual number), carried to the twist by the relative velocity field
//! (`δx = ±Wᵀ(δv + δω × (X - c))`; see `MusclePath`'s `wrapped_rates`), and the
//! wrench on A is `-f j` (virtual work: its power on `u` is `-f dℓ/dt`). In the DAE the scalar is
//! itself a dual number, so that gradient is taken in vector hyper-dual numbers
//! ([`crate::scalar::Scalar::Lift`]): the Jacobian stays exact.
//!
//! The gradient is not replaced by the tangent-point formula `∂ℓ/∂p = (p - T₁)/|p - T₁|`: that
//! formula is the envelope theorem for a length that is stationary in the tangent points (the
//! geodesic), and OpenSim's construction is not (the tangent points are slid along the axis onto
//! a plane, not chosen to minimise the length), so it would miss the terms through `∂T₁/∂p`. The tension acts on A through the
//! first point where the path touches A (`T₁` for a cylinder on A), a point that moves over A with
//! the pose.

use crate::scalar::Number;
use nalgebra::{Matrix3, Vector3};
use std::ops::{Add, AddAssign, Div, DivAssign, Mul, MulAssign, Neg, Sub, SubAssign};

/// The rigid body a path point or wrap surface is fixed to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Fragment {
    /// Proximal fragment: frame B (robot base).
    Proximal,
    /// Distal fragment: frame A (moving platform).
    Distal,
}

/// The side of the cylinder the path is restricted to (OpenSim `quadrant`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Quadrant {
    /// Either side (`all`).
    All,
    /// `+x`, `-x`, `+y` or `-y`: `axis` 0 (x) or 1 (y) of the cylinder frame, `positive` the sign.
    Half {
        /// 0 for the cylinder's x axis, 1 for its y axis.
        axis: usize,
        /// Whether the allowed side is `+axis`.
        positive: bool,
    },
}

impl Quadrant {
    /// OpenSim's quadrant strings (`all`, `x`, `+x`, `-x`, `y`, `+y`, `-y`, any case). `z`
    /// quadrants are meaningless for a cylinder (its axis) and rejected, as is anything else.
    pub fn parse(s: &str) -> Result<Self, String> {
        let lower = s.trim().to_ascii_lowercase();
        let (positive, rest) = match lower.strip_prefix('-') {
            Some(rest) => (false, rest),
            None => (true, lower.strip_prefix('+').unwrap_or(&lower)),
        };
        match rest {
            "all" if lower == "all" => Ok(Quadrant::All),
            "x" => Ok(Quadrant::Half { axis: 0, positive }),
            "y" => Ok(Quadrant::Half { axis: 1, positive }),
            "z" => Err(format!(
                "quadrant {s:?} refers to the cylinder's own axis (z); use all, x, -x, y or -y"
            )),
            _ => Err(format!(
                "unknown quadrant {s:?}; OpenSim knows all, x, +x, -x, y, +y, -y"
            )),
        }
    }

    /// The OpenSim spelling.
    pub fn as_str(&self) -> &'static str {
        match self {
            Quadrant::All => "all",
            Quadrant::Half { axis: 0, positive } if *positive => "+x",
            Quadrant::Half { axis: 0, .. } => "-x",
            Quadrant::Half { positive, .. } if *positive => "+y",
            Quadrant::Half { .. } => "-y",
        }
    }
}

/// A finite wrap cylinder fixed to one fragment (OpenSim `WrapCylinder`).
#[derive(Debug, Clone, PartialEq)]
pub struct WrapCylinder {
    /// Name (as in the source model).
    pub name: String,
    /// The fragment carrying it.
    pub fragment: Fragment,
    /// Centre `o` in the fragment's frame (m).
    pub centre: Vector3<f64>,
    /// Axes of the cylinder frame in the fragment's frame (columns x̂, ŷ, ẑ; ẑ the axis).
    pub axes: Matrix3<f64>,
    /// Radius `r` (m), > 0.
    pub radius: f64,
    /// Length `h` along ẑ (m), > 0, centred on `o`.
    pub length: f64,
    /// Side restriction.
    pub quadrant: Quadrant,
    /// Inactive cylinders are ignored (the path stays straight).
    pub active: bool,
    /// First and last path point (0-based, inclusive) whose segments may wrap.
    pub range: (usize, usize),
}

/// How a segment meets the cylinder (OpenSim's `WrapAction`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum WrapKind {
    /// The straight segment crosses the cylinder: it must wrap.
    Mandatory,
    /// A wrap forced by the quadrant; chosen if it adds the least length.
    Potential,
}

/// One segment wrapped over a cylinder: tangent points and length, in the frame of the inputs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SegmentWrap<T: Number = f64> {
    /// Mandatory or potential.
    pub kind: WrapKind,
    /// First tangent point `T₁` (m).
    pub first: Vector3<T>,
    /// Second tangent point `T₂` (m).
    pub second: Vector3<T>,
    /// Length `|P - T₁| + helix + |T₂ - Q|` (m).
    pub length: T,
}

fn sign(x: f64) -> bool {
    // OpenSim's DSIGN: x >= 0 counts as positive.
    x >= 0.0
}

/// The arithmetic of the cylinder-frame construction: a real number type whose decisions are
/// taken on [`WrapNum::real`]. Every [`Number`] is one (`f64`, and the dual numbers of the DAE
/// Jacobian), and so is [`Grad3`], the value with its gradient in R³ that the speed needs.
pub trait WrapNum:
    nalgebra::Scalar
    + Copy
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + AddAssign
    + SubAssign
    + MulAssign
    + DivAssign
{
    /// The real part.
    fn real(self) -> f64;
    /// A constant.
    fn of(x: f64) -> Self;
    /// The square root.
    fn root(self) -> Self;
    /// The arc cosine.
    fn arccos(self) -> Self;
}

impl<U: Number> WrapNum for U {
    fn real(self) -> f64 {
        self.value_f64()
    }
    fn of(x: f64) -> Self {
        U::lit(x)
    }
    fn root(self) -> Self {
        self.sqrt()
    }
    fn arccos(self) -> Self {
        self.acos()
    }
}

/// A value `re` with its gradient `eps` along three directions (forward-mode automatic
/// differentiation, all three directions in one pass, no allocation, no branch).
///
/// The value is computed by exactly the `f64` operations (a quotient is `a / b`), so it is the
/// `f64` result bit for bit; each gradient component follows num-dual's `Dual64` rules
/// (`(a/b)' = (a' b - b' a) (1/b) (1/b)`, `√x' = x' √x (1/x) / 2`,
/// `acos x' = -x' √(1/(1 - x²))`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Grad3 {
    /// The value.
    pub re: f64,
    /// `∂/∂ε_k`, k = 0, 1, 2.
    pub eps: [f64; 3],
}

impl Grad3 {
    /// `x` seeded along direction `k` (`∂x/∂ε_k = 1`).
    pub fn seeded(x: f64, k: usize) -> Self {
        let mut eps = [0.0; 3];
        eps[k] = 1.0;
        Grad3 { re: x, eps }
    }

    fn chain(self, re: f64, slope: f64) -> Self {
        Grad3 {
            re,
            eps: self.eps.map(|e| e * slope),
        }
    }
}

impl Add for Grad3 {
    type Output = Self;
    fn add(self, o: Self) -> Self {
        Grad3 {
            re: self.re + o.re,
            eps: [0, 1, 2].map(|k| self.eps[k] + o.eps[k]),
        }
    }
}

impl Sub for Grad3 {
    type Output = Self;
    fn sub(self, o: Self) -> Self {
        Grad3 {
            re: self.re - o.re,
            eps: [0, 1, 2].map(|k| self.eps[k] - o.eps[k]),
        }
    }
}

impl Mul for Grad3 {
    type Output = Self;
    // The product rule: the gradient of a product is a sum.
    #[allow(clippy::suspicious_arithmetic_impl)]
    fn mul(self, o: Self) -> Self {
        Grad3 {
            re: self.re * o.re,
            eps: [0, 1, 2].map(|k| self.eps[k] * o.re + o.eps[k] * self.re),
        }
    }
}

impl Div for Grad3 {
    type Output = Self;
    fn div(self, o: Self) -> Self {
        let inv = 1.0 / o.re;
        Grad3 {
            re: self.re / o.re,
            eps: [0, 1, 2].map(|k| (self.eps[k] * o.re - o.eps[k] * self.re) * inv * inv),
        }
    }
}

impl Neg for Grad3 {
    type Output = Self;
    fn neg(self) -> Self {
        Grad3 {
            re: -self.re,
            eps: self.eps.map(|e| -e),
        }
    }
}

impl AddAssign for Grad3 {
    fn add_assign(&mut self, o: Self) {
        *self = *self + o;
    }
}

impl SubAssign for Grad3 {
    fn sub_assign(&mut self, o: Self) {
        *self = *self - o;
    }
}

impl MulAssign for Grad3 {
    fn mul_assign(&mut self, o: Self) {
        *self = *self * o;
    }
}

impl DivAssign for Grad3 {
    fn div_assign(&mut self, o: Self) {
        *self = *self / o;
    }
}

impl WrapNum for Grad3 {
    fn real(self) -> f64 {
        self.re
    }
    fn of(x: f64) -> Self {
        Grad3 {
            re: x,
            eps: [0.0; 3],
        }
    }
    fn root(self) -> Self {
        let rec = 1.0 / self.re;
        let f0 = self.re.sqrt();
        self.chain(f0, f0 * rec * 0.5)
    }
    fn arccos(self) -> Self {
        let rec = 1.0 / (1.0 - self.re * self.re);
        self.chain(self.re.acos(), -rec.sqrt())
    }
}

/// `a · b`, summed in nalgebra's order (so `f64` results are `Vector3::dot`'s bit for bit).
fn dot<U: WrapNum>(a: &Vector3<U>, b: &Vector3<U>) -> U {
    a.x * b.x + a.y * b.y + a.z * b.z
}

/// `|a|²` (nalgebra's `norm_squared`).
fn norm_squared<U: WrapNum>(a: &Vector3<U>) -> U {
    dot(a, a)
}

/// `|a|` (nalgebra's `norm`).
fn norm<U: WrapNum>(a: &Vector3<U>) -> U {
    dot(a, a).root()
}

/// `a × b` (nalgebra's `cross`, the same operations).
fn cross<U: WrapNum>(a: &Vector3<U>, b: &Vector3<U>) -> Vector3<U> {
    Vector3::new(
        a.y * b.z - a.z * b.y,
        a.z * b.x - a.x * b.z,
        a.x * b.y - a.y * b.x,
    )
}

fn normalize<U: WrapNum>(v: Vector3<U>) -> Vector3<U> {
    let n = norm(&v);
    if n.real() > 0.0 {
        v / n
    } else {
        v
    }
}

/// The two 2D tangent points of the circle seen from `x`, at `x`'s height, and `x`'s distance
/// to the axis.
fn tangent_candidates<U: WrapNum>(x: &Vector3<U>, r: f64) -> (Vector3<U>, Vector3<U>, U) {
    let d = (x.x * x.x + x.y * x.y).root();
    let (vx, vy) = (x.x / d, x.y / d);
    let along = U::of(r * r) / d;
    let across = (U::of(r * r) - along * along).root();
    let (px, py) = (vx * along, vy * along);
    // uu = ẑ × v̂ = (-v_y, v_x, 0)
    let a = Vector3::new(px - vy * across, py + vx * across, x.z);
    let b = Vector3::new(px + vy * across, py - vx * across, x.z);
    (a, b, d)
}

impl WrapCylinder {
    /// The wrap of segment `p -> q` over this cylinder placed at `centre` with axes `axes` (all in
    /// one frame, m), or `None` when the segment stays straight. Decisions are taken on the real
    /// parts; the returned geometry is smooth in the inputs.
    pub fn wrap_segment<U: Number>(
        &self,
        centre: &Vector3<U>,
        axes: &Matrix3<U>,
        p: &Vector3<U>,
        q: &Vector3<U>,
    ) -> Option<SegmentWrap<U>> {
        let pl = axes.tr_mul(&(p - centre));
        let ql = axes.tr_mul(&(q - centre));
        let (first, second, length, kind) = self.wrap_local(&pl, &ql)?;
        Some(SegmentWrap {
            kind,
            first: centre + axes * first,
            second: centre + axes * second,
            length,
        })
    }

    /// `WrapCylinder::wrapLine` in the cylinder frame (`pl`, `ql` the segment's ends there):
    /// tangent points, length, kind, or `None` when the segment stays straight.
    pub(crate) fn wrap_local<U: WrapNum>(
        &self,
        pl: &Vector3<U>,
        ql: &Vector3<U>,
    ) -> Option<(Vector3<U>, Vector3<U>, U, WrapKind)> {
        let r = self.radius;
        let r2 = r * r;
        let re = |v: &Vector3<U>| [v.x.real(), v.y.real(), v.z.real()];
        let (pr, qr) = (re(pl), re(ql));
        if pr[0] * pr[0] + pr[1] * pr[1] < r2 || qr[0] * qr[0] + qr[1] * qr[1] < r2 {
            return None;
        }
        // Closest approach of the straight segment to the axis (OpenSim's IntersectLines).
        let (dx, dy) = (qr[0] - pr[0], qr[1] - pr[1]);
        let dd = dx * dx + dy * dy;
        let (t12, near) = if dd > 1e-30 {
            let t = -(pr[0] * dx + pr[1] * dy) / dd;
            (t, [pr[0] + t * dx, pr[1] + t * dy])
        } else {
            (-1.0, [pr[0], pr[1]])
        };
        let crosses = near[0] * near[0] + near[1] * near[1] < r2 && t12 > 0.0 && t12 < 1.0;
        // Whether it wraps at all is decided on the real parts before any tangent point is
        // computed (a segment that stays straight costs no lifted arithmetic).
        let kind = match self.quadrant {
            Quadrant::All if crosses => WrapKind::Mandatory,
            Quadrant::All => return None,
            Quadrant::Half { axis, positive } => {
                let on = |x: f64| sign(x) == positive;
                if on(pr[axis]) || on(qr[axis]) {
                    if crosses {
                        WrapKind::Mandatory
                    } else if sign(pr[axis]) != sign(qr[axis]) && !on(near[axis]) {
                        WrapKind::Potential
                    } else {
                        return None;
                    }
                } else {
                    WrapKind::Potential
                }
            }
        };
        let (r1a, r1b, p_dist) = tangent_candidates(pl, r);
        let (r2a, r2b, q_dist) = tangent_candidates(ql, r);
        let dir = |t: &Vector3<U>| {
            let (a, b) = (t.x.real(), t.y.real());
            let n = (a * a + b * b).sqrt();
            [a / n, b / n]
        };
        let dot2 = |u: [f64; 2], v: [f64; 2]| u[0] * v[0] + u[1] * v[1];
        let (r1, r2, far_side, long_wrap) = match self.quadrant {
            Quadrant::All => {
                let (a1, b1, a2, b2) = (dir(&r1a), dir(&r1b), dir(&r2a), dir(&r2b));
                let (d1, d2, d3, d4) = (dot2(a1, a2), dot2(a1, b2), dot2(b1, a2), dot2(b1, b2));
                let (r1, r2) = if d1 > d2 && d1 > d3 && d1 > d4 {
                    (r1a, r2a)
                } else if d2 > d3 && d2 > d4 {
                    (r1a, r2b)
                } else if d3 > d4 {
                    (r1b, r2a)
                } else {
                    (r1b, r2b)
                };
                (r1, r2, false, false)
            }
            Quadrant::Half { axis, positive } => {
                let on = |x: f64| sign(x) == positive;
                let (a1, b1, a2, b2) = (dir(&r1a), dir(&r1b), dir(&r2a), dir(&r2b));
                let alpha = dot2(a1, b2).clamp(-1.0, 1.0).acos();
                let beta = dot2(b1, a2).clamp(-1.0, 1.0).acos();
                let c = |t: &Vector3<U>| on([t.x.real(), t.y.real()][axis]);
                let (r1, r2, far) = if c(&r1a) && c(&r1b) {
                    if c(&r2a) {
                        (r1b, r2a, alpha <= beta)
                    } else {
                        (r1a, r2b, alpha > beta)
                    }
                } else if c(&r1a) {
                    (r1a, r2b, alpha > beta)
                } else if c(&r1b) || c(&r2a) {
                    (r1b, r2a, alpha <= beta)
                } else if c(&r2b) {
                    (r1a, r2b, alpha > beta)
                } else if alpha > beta {
                    (r1a, r2b, true)
                } else {
                    (r1b, r2a, true)
                };
                // A long wrap (more than half round): the tangent points' radial directions point
                // against the muscle's approach.
                let sum_musc = (r1 - pl) + (r2 - ql);
                let sum_r = Vector3::new(r1.x + r2.x, r1.y + r2.y, U::of(0.0));
                let long = dot(&sum_r, &sum_musc).real() < 0.0;
                (r1, r2, far, long)
            }
        };
        // The apex: where the plane through p, q and the axis point nearest the muscle line
        // meets the cylinder, on the muscle's side (far side for a far-side wrap).
        let t = p_dist / (p_dist + q_dist);
        let mpt = pl + (ql - pl) * t;
        let axispt = Vector3::new(U::of(0.0), U::of(0.0), mpt.z);
        let l1 = normalize(pl - axispt);
        let l2 = normalize(ql - axispt);
        let n = normalize(cross(&l1, &l2));
        let dn = Vector3::new(U::of(0.0), U::of(0.0), U::of(1.0));
        let vert1 = normalize(cross(&dn, &n));
        let apex1 = axispt + vert1 * U::of(r);
        let apex2 = axispt - vert1 * U::of(r);
        let nearer1 = norm_squared(&(mpt - apex1)).real() < norm_squared(&(mpt - apex2)).real();
        let apex = if nearer1 != far_side { apex1 } else { apex2 };
        // Slide each tangent point along the axis onto the plane through p, q and the apex.
        let plane = normalize(cross(&normalize(pl - apex), &normalize(ql - apex)));
        let d = -dot(pl, &plane);
        let slide = |x: Vector3<U>, other_z: f64, own_z: f64| -> Vector3<U> {
            if plane.z.real().abs() < 1e-300 {
                return x;
            }
            let s = -(d + dot(&plane, &x)) / plane.z;
            // OpenSim intersects the segment x ± 10 m along the axis.
            if s.real().abs() > 10.0 {
                return x;
            }
            let z = x.z + s;
            if (z.real() - other_z).powi(2) < (own_z - other_z).powi(2) {
                Vector3::new(x.x, x.y, z)
            } else {
                x
            }
        };
        let r1 = slide(r1, qr[2], pr[2]);
        let r2 = slide(r2, pr[2], qr[2]);
        let half = 0.5 * self.length;
        if r1.z.real().abs() > half && r2.z.real().abs() > half {
            return None;
        }
        // The spiral: angle between the tangent points' radii, and the axial distance.
        let (u, v) = (
            Vector3::new(r1.x, r1.y, U::of(0.0)),
            Vector3::new(r2.x, r2.y, U::of(0.0)),
        );
        let cos = dot(&u, &v) / (norm(&u) * norm(&v));
        let cos = if cos.real() > 1.0 {
            U::of(1.0)
        } else if cos.real() < -1.0 {
            -U::of(1.0)
        } else {
            cos
        };
        let mut theta = cos.arccos();
        if long_wrap {
            theta = U::of(std::f64::consts::TAU) - theta;
        }
        let arc = theta * U::of(r);
        let rise = r2.z - r1.z;
        let helix = (arc * arc + rise * rise).root();
        let length = norm(&(pl - r1)) + helix + norm(&(r2 - ql));
        Some((r1, r2, length, kind))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cylinder(quadrant: Quadrant) -> WrapCylinder {
        WrapCylinder {
            name: "c".into(),
            fragment: Fragment::Distal,
            centre: Vector3::zeros(),
            axes: Matrix3::identity(),
            radius: 1.0,
            length: 10.0,
            quadrant,
            active: true,
            range: (0, 1),
        }
    }

    #[test]
    fn symmetric_wrap_is_tangents_plus_arc() {
        // P = (-2, -1, 0), Q = (2, -1, 0) over the unit circle: the shorter way is under the
        // cylinder (y < 0): tangent lengths √3 each... computed here from first principles.
        let c = cylinder(Quadrant::All);
        let (p, q) = (Vector3::new(-2.0, -0.5, 0.0), Vector3::new(2.0, -0.5, 0.0));
        let w = c
            .wrap_segment(&Vector3::zeros(), &Matrix3::identity(), &p, &q)
            .expect("crosses");
        let d: f64 = (4.0f64 + 0.25).sqrt();
        let l = (d * d - 1.0).sqrt();
        let a = (1.0 / d).acos();
        let phi = std::f64::consts::PI - 2.0 * (0.5f64 / 2.0).atan();
        let expected = 2.0 * l + (phi - 2.0 * a);
        assert!((w.length - expected).abs() < 1e-12);
        assert!(w.first.y < 0.0 && w.second.y < 0.0);
        assert!(((w.first - p).norm() - l).abs() < 1e-12);
        // With a rise the wrapped length is at least the shortest path (the hypotenuse of the
        // developed straight line) and close to it.
        let q3 = Vector3::new(2.0, -0.5, 3.0);
        let w3 = c
            .wrap_segment(&Vector3::zeros(), &Matrix3::identity(), &p, &q3)
            .expect("crosses");
        let geodesic = (expected * expected + 9.0).sqrt();
        assert!(w3.length >= geodesic - 1e-12 && w3.length < geodesic + 0.05 * geodesic);
        // Restricted to +y (both ends below), the path must go over the top.
        let up = cylinder(Quadrant::Half {
            axis: 1,
            positive: true,
        });
        let wu = up
            .wrap_segment(&Vector3::zeros(), &Matrix3::identity(), &p, &q)
            .expect("potential wrap over the top");
        assert_eq!(wu.kind, WrapKind::Potential);
        assert!(wu.first.y > 0.0 && wu.second.y > 0.0, "{wu:?}");
        assert!(wu.length > w.length);
    }

    #[test]
    fn misses_ends_and_inside_stay_straight() {
        let c = cylinder(Quadrant::All);
        let id = Matrix3::identity();
        let o = Vector3::zeros();
        // Passes at distance 1.5 > r.
        assert!(c
            .wrap_segment(
                &o,
                &id,
                &Vector3::new(-2.0, 1.5, 0.0),
                &Vector3::new(2.0, 1.5, 0.0)
            )
            .is_none());
        // Beyond the end of the finite cylinder (both tangent points at z = 7 > 5).
        assert!(c
            .wrap_segment(
                &o,
                &id,
                &Vector3::new(-2.0, 0.5, 7.0),
                &Vector3::new(2.0, 0.5, 7.0)
            )
            .is_none());
        // An end inside the radius.
        assert!(c
            .wrap_segment(
                &o,
                &id,
                &Vector3::new(-0.5, 0.0, 0.0),
                &Vector3::new(2.0, 0.5, 0.0)
            )
            .is_none());
    }

    #[test]
    fn quadrants_parse_as_opensim() {
        assert_eq!(Quadrant::parse("all"), Ok(Quadrant::All));
        assert_eq!(
            Quadrant::parse("Y"),
            Ok(Quadrant::Half {
                axis: 1,
                positive: true
            })
        );
        assert_eq!(
            Quadrant::parse("-x"),
            Ok(Quadrant::Half {
                axis: 0,
                positive: false
            })
        );
        assert!(Quadrant::parse("-all").is_err());
        assert!(Quadrant::parse("z").is_err());
        assert!(Quadrant::parse("north").is_err());
    }
}
