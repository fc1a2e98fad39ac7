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
//! Between switches `ℓ` is a smooth closed-form function of the pose: its lengthening speed is
//! `dℓ/dt = j · u`, `j_k = ∂ℓ/∂u_k`. `ℓ` depends on the pose only through the segment's ends in
//! the cylinder's frame, so `j` is the gradient `[∂ℓ/∂p, ∂ℓ/∂q]` of the cylinder-frame
//! construction, carried to the twist by the relative velocity field
//! (`δx = ±Wᵀ(δv + δω × (X - c))`; see `MusclePath`'s `wrap_with_rates`), and the wrench on A
//! is `-f j` (virtual work: its power on `u` is `-f dℓ/dt`).
//!
//! The gradient is not replaced by the tangent-point formula `∂ℓ/∂p = (p - T₁)/|p - T₁|`: that
//! formula is the envelope theorem for a length that is stationary in the tangent points (the
//! geodesic), and OpenSim's construction is not (the tangent points are slid along the axis onto
//! a plane, not chosen to minimise the length), so it would miss the terms through `∂T₁/∂p`. The
//! tension acts on A through the first point where the path touches A (`T₁` for a cylinder on
//! A), a point that moves over A with the pose.
//!
//! # The gradient, by hand (reverse pass)
//!
//! [`WrapCylinder::wrap_local_with_gradient`] evaluates the construction once, keeping its
//! intermediates, then propagates adjoints `x̄ = ∂ℓ/∂x` back through it, with every decision
//! (wrap or not, which tangent points, which apex, which slides, the long way round) as taken
//! forward. One backward sweep gives both ends' gradients, in plain arithmetic. Two derivatives
//! recur: a unit vector `ŷ = v/|v|` passes `v̄ = (ȳ - ŷ(ŷ·ȳ))/|v|`, and a cross product
//! `c = a × b` passes `ā = b × c̄`, `b̄ = c̄ × a`. With `ℓ̄ = 1`, from the last step to the first:
//!
//! ```text
//!  R1  ℓ = |p - T₁| + h + |T₂ - q|:    p̄ = ê₁, T̄₁ = -ê₁, T̄₂ = ê₂, q̄ = -ê₂
//!      (ê₁ = unit(p - T₁), ê₂ = unit(T₂ - q), the straight parts' directions)
//!  R2  h = √(a² + ρ²), a = r θ (r (2π - θ) the long way), ρ = T₂,z - T₁,z:
//!      ā = a/h, ρ̄ = ρ/h, T̄₂,z += ρ̄, T̄₁,z -= ρ̄, θ̄ = ±r ā
//!  R3  the arc on the helix: θ is the angle between the tangent points' radii u = T₁,xy and
//!      v = T₂,xy on the circle. Turning a radius turns θ: with σ = sign(u × v),
//!      ∂θ/∂u = σ (u_y, -u_x)/|u|²,  ∂θ/∂v = σ (-v_y, v_x)/|v|²
//!      (no 1/sin θ: better conditioned than differentiating acos(û·v̂) near θ = 0, π;
//!      nothing when cos θ was clamped, as forward)
//!  R4  the slides onto the plane (normal n, d = -n·p): T = T⁰ + s ẑ, s = -(d + n·T⁰)/n_z:
//!      s̄ = T̄_z, N̄ = -s̄/n_z; T̄⁰ = T̄ + N̄ n, n̄ += N̄ T⁰, n̄_z -= s̄ s/n_z, d̄ += N̄;
//!      then p̄ -= d̄ n, n̄ -= d̄ p
//!  R5  n = unit(e₁ × e₂), e₁ = unit(p - apex), e₂ = unit(q - apex): into p̄, q̄ and apex̄
//!  R6  apex = a ± r vert, a = (0, 0, m_z), vert = unit(ẑ × nₐ), nₐ = unit(l₁ × l₂),
//!      l₁ = unit(p - a), l₂ = unit(q - a): into p̄, q̄ and m̄_z
//!  R7  m_z = p_z + (q_z - p_z) t, t = d_p/(d_p + d_q) (d = |x_xy|): into p̄_z, q̄_z and
//!      d̄_p = t̄ d_q/(d_p + d_q)², d̄_q = -t̄ d_p/(d_p + d_q)²
//!  R8  the tangent points on the circle seen from p (cylinder frame, 2D, at p's height):
//!      T⁰ = (r²/d) p̂ + σ (r/d)√(d² - r²) p̂⊥, p̂ = p_xy/d, p̂⊥ = ẑ × p̂ (σ = ±1 the side),
//!      ∂T⁰_xy/∂p_xy = -(r²/d²) p̂p̂ᵀ + (r²/d²) p̂⊥p̂⊥ᵀ + σ r⁴/(d³ across) p̂⊥p̂ᵀ
//!                     - σ (across/d) p̂p̂⊥ᵀ,   across = (r/d)√(d² - r²),
//!      so p̄_xy += (∂T⁰_xy/∂p_xy)ᵀ T̄⁰_xy + d̄_p p̂, p̄_z += T̄⁰_z (the same at q)
//! ```
//!
//! (R8 blows up as `1/across` when an end nears the surface, where the tangent point runs round
//! the circle: that is the geometry, not round-off.)
//!
//! The pass is generic over the scalar ([`WrapNum`]). In `f64` it is the inverse dynamics'
//! speed and wrench. In the DAE the scalar is a dual number, and the same pass, evaluated in it,
//! differentiates the gradient again (forward over reverse), so the Jacobian stays exact. The
//! forward-mode path, the construction evaluated in [`Grad3`] (or, for dual numbers, in the
//! vector hyper-dual numbers of [`crate::scalar::Scalar::Lift`]), is kept as the reference the
//! tests check the pass against: `reverse_pass_gradient_matches_grad3_and_finite_differences`
//! and `dual_gradient_is_the_second_derivative`.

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

/// A wrap in the cylinder frame: first and second tangent points, length, kind.
pub(crate) type LocalWrap<U> = (Vector3<U>, Vector3<U>, U, WrapKind);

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

/// `v/|v|` with `|v|` (or `v` itself when `|v| = 0`), kept for the reverse pass.
#[derive(Debug, Clone, Copy)]
struct Unit<U: WrapNum> {
    dir: Vector3<U>,
    norm: U,
    scaled: bool,
}

fn unit<U: WrapNum>(v: Vector3<U>) -> Unit<U> {
    let norm = norm(&v);
    let scaled = norm.real() > 0.0;
    Unit {
        dir: if scaled { v / norm } else { v },
        norm,
        scaled,
    }
}

impl<U: WrapNum> Unit<U> {
    /// The adjoint of `v` from the adjoint `bar` of `ŷ = v/|v|`: `(bar - ŷ (ŷ · bar)) / |v|`
    /// (`∂ŷ/∂v = (I - ŷŷᵀ)/|v|`, symmetric).
    fn back(&self, bar: &Vector3<U>) -> Vector3<U> {
        if self.scaled {
            (bar - self.dir * dot(&self.dir, bar)) / self.norm
        } else {
            *bar
        }
    }
}

/// The circle seen from one end `x` (2D, at `x`'s height): `d = |x_xy|`, `x̂ = x_xy/d`,
/// `along = r²/d`, `across = √(r² - along²)`, and the two tangent points
/// `along x̂ ± across (ẑ × x̂)` (`+` first).
#[derive(Debug, Clone, Copy)]
struct Tangents<U: WrapNum> {
    d: U,
    v: [U; 2],
    along: U,
    across: U,
    candidates: [Vector3<U>; 2],
}

fn tangents<U: WrapNum>(x: &Vector3<U>, r: f64) -> Tangents<U> {
    let d = (x.x * x.x + x.y * x.y).root();
    let (vx, vy) = (x.x / d, x.y / d);
    let along = U::of(r * r) / d;
    let across = (U::of(r * r) - along * along).root();
    let (px, py) = (vx * along, vy * along);
    // ẑ × x̂ = (-x̂_y, x̂_x, 0)
    let a = Vector3::new(px - vy * across, py + vx * across, x.z);
    let b = Vector3::new(px + vy * across, py - vx * across, x.z);
    Tangents {
        d,
        v: [vx, vy],
        along,
        across,
        candidates: [a, b],
    }
}

impl<U: WrapNum> Tangents<U> {
    /// The adjoint of `x` from the adjoint `bar` of tangent point `pick` (`σ = +1` for the first,
    /// `-1` for the second) and `d_bar` of `d`: `x̄_xy = Jᵀ bar_xy + d_bar x̂`, `x̄_z = bar_z`, with
    /// the 2D Jacobian of `T = along x̂ + σ across x̂⊥` (`x̂⊥ = ẑ × x̂`)
    ///
    /// ```text
    ///   J = -(r²/d²) x̂x̂ᵀ + (r²/d²) x̂⊥x̂⊥ᵀ + σ r⁴/(d³ across) x̂⊥x̂ᵀ - σ (across/d) x̂x̂⊥ᵀ
    /// ```
    ///
    /// from `∂x̂ = x̂⊥x̂⊥ᵀ/d`, `∂x̂⊥ = -x̂x̂⊥ᵀ/d`, `∂along = -(r²/d²) x̂ᵀ`,
    /// `∂across = r⁴/(d³ across) x̂ᵀ` (`across² = r² - r⁴/d²`).
    fn back(&self, pick: usize, bar: &Vector3<U>, d_bar: U) -> Vector3<U> {
        let [vx, vy] = self.v;
        let (wx, wy) = (-vy, vx);
        let radial_bar = vx * bar.x + vy * bar.y;
        let tangential_bar = wx * bar.x + wy * bar.y;
        let k = self.along / self.d;
        let (swing, turn) = (
            self.along * self.along / (self.d * self.across),
            self.across / self.d,
        );
        let (swing, turn) = if pick == 0 {
            (swing, turn)
        } else {
            (-swing, -turn)
        };
        let radial = d_bar - k * radial_bar + swing * tangential_bar;
        let tangential = k * tangential_bar - turn * radial_bar;
        Vector3::new(
            vx * radial + wx * tangential,
            vy * radial + wy * tangential,
            bar.z,
        )
    }
}

/// One segment's wrap in the cylinder frame with every intermediate the reverse pass needs
/// ([`WrapCylinder::wrap_local_with_gradient`]).
#[derive(Debug, Clone, Copy)]
struct Construction<U: WrapNum> {
    kind: WrapKind,
    p: Vector3<U>,
    q: Vector3<U>,
    at_p: Tangents<U>,
    at_q: Tangents<U>,
    /// The tangent point each end takes (0: `+`, 1: `-`).
    pick: [usize; 2],
    /// `t = d_p/(d_p + d_q)`.
    t: U,
    l1: Unit<U>,
    l2: Unit<U>,
    normal: Unit<U>,
    vert: Unit<U>,
    /// The apex is `a + apex_sign r vert`.
    apex_sign: f64,
    e1: Unit<U>,
    e2: Unit<U>,
    plane: Unit<U>,
    /// The axial slide `s` of each tangent point onto the plane, when it slides.
    slides: [Option<U>; 2],
    first: Vector3<U>,
    second: Vector3<U>,
    /// Whether `cos θ` was clamped to ±1 (then `θ` is constant).
    clamped: bool,
    long_wrap: bool,
    arc: U,
    rise: U,
    helix: U,
    length: U,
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
    ) -> Option<LocalWrap<U>> {
        let c = self.construct(pl, ql)?;
        Some((c.first, c.second, c.length, c.kind))
    }

    /// [`wrap_local`](Self::wrap_local) (the same operations, so the same numbers bit for bit)
    /// with the gradient of the length with respect to each end, `[∂ℓ/∂p, ∂ℓ/∂q]`, by the
    /// hand-written reverse pass of the module notes (one pass gives both).
    pub(crate) fn wrap_local_with_gradient<U: WrapNum>(
        &self,
        pl: &Vector3<U>,
        ql: &Vector3<U>,
    ) -> Option<(LocalWrap<U>, [Vector3<U>; 2])> {
        let c = self.construct(pl, ql)?;
        let gradient = c.gradient(self.radius);
        Some(((c.first, c.second, c.length, c.kind), gradient))
    }

    /// The forward construction (OpenSim's `wrapLine`), with its intermediates (inlined: the
    /// callers then build it in place instead of copying it).
    #[inline(always)]
    fn construct<U: WrapNum>(&self, pl: &Vector3<U>, ql: &Vector3<U>) -> Option<Construction<U>> {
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
        // computed (a segment that stays straight costs no further arithmetic).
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
        let (at_p, at_q) = (tangents(pl, r), tangents(ql, r));
        let ([r1a, r1b], [r2a, r2b]) = (at_p.candidates, at_q.candidates);
        let dir = |t: &Vector3<U>| {
            let (a, b) = (t.x.real(), t.y.real());
            let n = (a * a + b * b).sqrt();
            [a / n, b / n]
        };
        let dot2 = |u: [f64; 2], v: [f64; 2]| u[0] * v[0] + u[1] * v[1];
        let (a1, b1, a2, b2) = (dir(&r1a), dir(&r1b), dir(&r2a), dir(&r2b));
        let (pick, far_side, long_wrap) = match self.quadrant {
            Quadrant::All => {
                let (d1, d2, d3, d4) = (dot2(a1, a2), dot2(a1, b2), dot2(b1, a2), dot2(b1, b2));
                let pick = if d1 > d2 && d1 > d3 && d1 > d4 {
                    [0, 0]
                } else if d2 > d3 && d2 > d4 {
                    [0, 1]
                } else if d3 > d4 {
                    [1, 0]
                } else {
                    [1, 1]
                };
                (pick, false, false)
            }
            Quadrant::Half { axis, positive } => {
                let on = |x: f64| sign(x) == positive;
                let alpha = dot2(a1, b2).clamp(-1.0, 1.0).acos();
                let beta = dot2(b1, a2).clamp(-1.0, 1.0).acos();
                let c = |t: &Vector3<U>| on([t.x.real(), t.y.real()][axis]);
                let (ab, ba) = ([0, 1], [1, 0]);
                let (pick, far) = if c(&r1a) && c(&r1b) {
                    if c(&r2a) {
                        (ba, alpha <= beta)
                    } else {
                        (ab, alpha > beta)
                    }
                } else if c(&r1a) {
                    (ab, alpha > beta)
                } else if c(&r1b) || c(&r2a) {
                    (ba, alpha <= beta)
                } else if c(&r2b) {
                    (ab, alpha > beta)
                } else if alpha > beta {
                    (ab, true)
                } else {
                    (ba, true)
                };
                // A long wrap (more than half round): the tangent points' radial directions point
                // against the muscle's approach.
                let (r1, r2) = (at_p.candidates[pick[0]], at_q.candidates[pick[1]]);
                let sum_musc = (r1 - pl) + (r2 - ql);
                let sum_r = Vector3::new(r1.x + r2.x, r1.y + r2.y, U::of(0.0));
                let long = dot(&sum_r, &sum_musc).real() < 0.0;
                (pick, far, long)
            }
        };
        let (r1, r2) = (at_p.candidates[pick[0]], at_q.candidates[pick[1]]);
        // The apex: where the plane through p, q and the axis point nearest the muscle line
        // meets the cylinder, on the muscle's side (far side for a far-side wrap).
        let t = at_p.d / (at_p.d + at_q.d);
        let mpt = pl + (ql - pl) * t;
        let axispt = Vector3::new(U::of(0.0), U::of(0.0), mpt.z);
        let l1 = unit(pl - axispt);
        let l2 = unit(ql - axispt);
        let normal = unit(cross(&l1.dir, &l2.dir));
        let dn = Vector3::new(U::of(0.0), U::of(0.0), U::of(1.0));
        let vert = unit(cross(&dn, &normal.dir));
        let apex1 = axispt + vert.dir * U::of(r);
        let apex2 = axispt - vert.dir * U::of(r);
        let nearer1 = norm_squared(&(mpt - apex1)).real() < norm_squared(&(mpt - apex2)).real();
        let (apex, apex_sign) = if nearer1 != far_side {
            (apex1, 1.0)
        } else {
            (apex2, -1.0)
        };
        // Slide each tangent point along the axis onto the plane through p, q and the apex.
        let e1 = unit(pl - apex);
        let e2 = unit(ql - apex);
        let plane = unit(cross(&e1.dir, &e2.dir));
        let d = -dot(pl, &plane.dir);
        let slide = |x: &Vector3<U>, other_z: f64, own_z: f64| -> Option<U> {
            if plane.dir.z.real().abs() < 1e-300 {
                return None;
            }
            let s = -(d + dot(&plane.dir, x)) / plane.dir.z;
            // OpenSim intersects the segment x ± 10 m along the axis.
            if s.real().abs() > 10.0 {
                return None;
            }
            let z = x.z + s;
            ((z.real() - other_z).powi(2) < (own_z - other_z).powi(2)).then_some(s)
        };
        let slides = [slide(&r1, qr[2], pr[2]), slide(&r2, pr[2], qr[2])];
        let slid = |x: Vector3<U>, s: Option<U>| match s {
            Some(s) => Vector3::new(x.x, x.y, x.z + s),
            None => x,
        };
        let (first, second) = (slid(r1, slides[0]), slid(r2, slides[1]));
        let half = 0.5 * self.length;
        if first.z.real().abs() > half && second.z.real().abs() > half {
            return None;
        }
        // The spiral: angle between the tangent points' radii, and the axial distance.
        let (u, v) = (
            Vector3::new(first.x, first.y, U::of(0.0)),
            Vector3::new(second.x, second.y, U::of(0.0)),
        );
        let cos = dot(&u, &v) / (norm(&u) * norm(&v));
        let clamped = cos.real() > 1.0 || cos.real() < -1.0;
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
        let rise = second.z - first.z;
        let helix = (arc * arc + rise * rise).root();
        let length = norm(&(pl - first)) + helix + norm(&(second - ql));
        Some(Construction {
            kind,
            p: *pl,
            q: *ql,
            at_p,
            at_q,
            pick,
            t,
            l1,
            l2,
            normal,
            vert,
            apex_sign,
            e1,
            e2,
            plane,
            slides,
            first,
            second,
            clamped,
            long_wrap,
            arc,
            rise,
            helix,
            length,
        })
    }
}

impl<U: WrapNum> Construction<U> {
    /// `[∂ℓ/∂p, ∂ℓ/∂q]`: the reverse pass of the construction (module notes, steps R1-R8), every
    /// decision as taken forward.
    fn gradient(&self, r: f64) -> [Vector3<U>; 2] {
        let zero = U::of(0.0);
        // R1: ℓ = |p - T₁| + helix + |T₂ - q|.
        let g1 = unit(self.p - self.first).dir;
        let g2 = unit(self.second - self.q).dir;
        let (mut p_bar, mut q_bar) = (g1, -g2);
        let (mut t1_bar, mut t2_bar) = (-g1, g2);
        // R2: helix = √(arc² + rise²), arc = r θ (r (2π - θ) the long way), rise = T₂z - T₁z.
        let (arc_bar, rise_bar) = (self.arc / self.helix, self.rise / self.helix);
        t1_bar.z -= rise_bar;
        t2_bar.z += rise_bar;
        if !self.clamped {
            // R3: θ = ∠(u, v) of the radii u = T₁,xy, v = T₂,xy: ∂θ/∂u = σ (u_y, -u_x)/|u|²,
            // ∂θ/∂v = σ (-v_y, v_x)/|v|², σ the sign of u × v.
            let theta_bar = arc_bar * U::of(r);
            let theta_bar = if self.long_wrap {
                -theta_bar
            } else {
                theta_bar
            };
            let (u, v) = (&self.first, &self.second);
            let turn = u.x * v.y - u.y * v.x;
            let s = if turn.real() >= 0.0 {
                theta_bar
            } else {
                -theta_bar
            };
            let (su, sv) = (s / (u.x * u.x + u.y * u.y), s / (v.x * v.x + v.y * v.y));
            t1_bar.x += su * u.y;
            t1_bar.y -= su * u.x;
            t2_bar.x -= sv * v.y;
            t2_bar.y += sv * v.x;
        }
        // R4: the slides T = T⁰ + s ẑ, s = -(d + n·T⁰)/n_z, d = -n·p (n the plane's normal).
        let mut plane_bar = Vector3::from_element(zero);
        let mut d_bar = zero;
        let n = self.plane.dir;
        let slid = [
            (self.slides[0], self.at_p.candidates[self.pick[0]]),
            (self.slides[1], self.at_q.candidates[self.pick[1]]),
        ];
        for ((slide, x0), bar) in slid.iter().zip([&mut t1_bar, &mut t2_bar]) {
            if let Some(s) = slide {
                let s_bar = bar.z;
                let num_bar = -s_bar / n.z;
                plane_bar.z -= s_bar * *s / n.z;
                d_bar += num_bar;
                plane_bar += *x0 * num_bar;
                *bar += n * num_bar;
            }
        }
        p_bar -= n * d_bar;
        plane_bar -= self.p * d_bar;
        // R5: n = unit(e₁ × e₂), e₁ = unit(p - apex), e₂ = unit(q - apex).
        let c_bar = self.plane.back(&plane_bar);
        let x1 = self.e1.back(&cross(&self.e2.dir, &c_bar));
        let x2 = self.e2.back(&cross(&c_bar, &self.e1.dir));
        p_bar += x1;
        q_bar += x2;
        let apex_bar = -(x1 + x2);
        // R6: apex = a ± r vert, a = (0, 0, m_z), vert = unit(ẑ × normal),
        // normal = unit(l₁ × l₂), l₁ = unit(p - a), l₂ = unit(q - a).
        let mut mz_bar = apex_bar.z;
        let k_bar = self.vert.back(&(apex_bar * U::of(self.apex_sign * r)));
        let normal_bar = Vector3::new(k_bar.y, -k_bar.x, zero);
        let c_bar = self.normal.back(&normal_bar);
        let y1 = self.l1.back(&cross(&self.l2.dir, &c_bar));
        let y2 = self.l2.back(&cross(&c_bar, &self.l1.dir));
        p_bar += y1;
        q_bar += y2;
        mz_bar -= y1.z + y2.z;
        // R7: m_z = p_z + (q_z - p_z) t, t = d_p/(d_p + d_q).
        p_bar.z += mz_bar * (U::of(1.0) - self.t);
        q_bar.z += mz_bar * self.t;
        let t_bar = mz_bar * (self.q.z - self.p.z);
        let sum = self.at_p.d + self.at_q.d;
        let t_bar = t_bar / (sum * sum);
        // R8: the tangent points T⁰ and the distances d through the circle's geometry.
        p_bar += self.at_p.back(self.pick[0], &t1_bar, t_bar * self.at_q.d);
        q_bar += self
            .at_q
            .back(self.pick[1], &t2_bar, -(t_bar * self.at_p.d));
        [p_bar, q_bar]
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

    use crate::mechanics::test_rng::Rng;

    impl Rng {
        /// A point at distance `rho` from the axis, height `z`, at a random angle.
        fn end(&mut self, rho: f64, z: f64) -> Vector3<f64> {
            let phi = self.range(-std::f64::consts::PI, std::f64::consts::PI);
            Vector3::new(rho * phi.cos(), rho * phi.sin(), z)
        }
    }

    /// What a segment's construction decided: kind, tangent points, apex side, slides, clamp,
    /// long wrap. Within one set of decisions the length is smooth.
    fn decisions(c: &Construction<f64>) -> (WrapKind, [usize; 2], f64, [bool; 2], bool, bool) {
        (
            c.kind,
            c.pick,
            c.apex_sign,
            c.slides.map(|s| s.is_some()),
            c.clamped,
            c.long_wrap,
        )
    }

    /// `[∂ℓ/∂p, ∂ℓ/∂q]` by the generic forward-mode path: the construction in `Grad3`, seeded
    /// at one end at a time.
    fn grad3_gradient(c: &WrapCylinder, p: &Vector3<f64>, q: &Vector3<f64>) -> [Vector3<f64>; 2] {
        let seeded = |x: &Vector3<f64>| Vector3::from_fn(|i, _| Grad3::seeded(x[i], i));
        let constant = |x: &Vector3<f64>| x.map(Grad3::of);
        let (_, _, lp, _) = c.wrap_local(&seeded(p), &constant(q)).expect("wraps");
        let (_, _, lq, _) = c.wrap_local(&constant(p), &seeded(q)).expect("wraps");
        [Vector3::from(lp.eps), Vector3::from(lq.eps)]
    }

    /// A random cylinder (radius 20-50 mm, length 80-240 mm, any quadrant) and a segment over it
    /// of one of four kinds: general; one end within 1e-8..1e-3 r of the cylinder surface
    /// (near-tangent); both ends near one end of the cylinder (the tangent points straddle it);
    /// and a far pass that may miss.
    fn draw(rng: &mut Rng, case: usize) -> (WrapCylinder, Vector3<f64>, Vector3<f64>) {
        let quadrant = match (rng.uniform() * 5.0) as usize {
            0 => Quadrant::All,
            k => Quadrant::Half {
                axis: (k - 1) / 2,
                positive: k % 2 == 0,
            },
        };
        let c = WrapCylinder {
            radius: rng.range(0.02, 0.05),
            length: rng.range(0.08, 0.24),
            ..cylinder(quadrant)
        };
        let (r, h) = (c.radius, c.length);
        match case {
            0 => {
                let (rp, rq) = (rng.range(1.02, 6.0) * r, rng.range(1.02, 6.0) * r);
                let (zp, zq) = (rng.range(-0.6, 0.6) * h, rng.range(-0.6, 0.6) * h);
                (c, rng.end(rp, zp), rng.end(rq, zq))
            }
            1 => {
                let rp = r * (1.0 + 10f64.powf(rng.range(-8.0, -3.0)));
                let rq = rng.range(1.5, 5.0) * r;
                let (zp, zq) = (rng.range(-0.4, 0.4) * h, rng.range(-0.4, 0.4) * h);
                (c, rng.end(rp, zp), rng.end(rq, zq))
            }
            2 => {
                let side = if rng.uniform() < 0.5 { 0.5 } else { -0.5 };
                let (rp, rq) = (rng.range(1.1, 4.0) * r, rng.range(1.1, 4.0) * r);
                let zp = side * h + rng.range(-1.5, 1.5) * r;
                let zq = side * h + rng.range(-1.5, 1.5) * r;
                (c, rng.end(rp, zp), rng.end(rq, zq))
            }
            _ => {
                let (rp, rq) = (rng.range(1.0, 12.0) * r, rng.range(1.0, 12.0) * r);
                let (zp, zq) = (rng.range(-1.0, 1.0) * h, rng.range(-1.0, 1.0) * h);
                (c, rng.end(rp, zp), rng.end(rq, zq))
            }
        }
    }

    /// The hand-written reverse pass gives the forward-mode (`Grad3`) gradient of the same
    /// construction (to 1e-12 relative where the segment is well conditioned, `κ = r/(across
    /// sin θ) <= 10`; to 1e-13 κ elsewhere, the reference's own round-off) and central finite
    /// differences of the `f64` length (to 1e-7), at random segments of every kind; its wrap is
    /// the plain construction's bit for bit.
    #[test]
    fn reverse_pass_gradient_matches_grad3_and_finite_differences() {
        let mut rng = Rng(11);
        let mut count = std::collections::BTreeMap::<&str, usize>::new();
        let (mut worst_grad3, mut worst_fd, mut fd_checks) = (0.0f64, 0.0f64, 0);
        for i in 0..8000 {
            let case = i % 4;
            let (c, p, q) = draw(&mut rng, case);
            let plain = c.wrap_local(&p, &q);
            let Some((wrap, [gp, gq])) = c.wrap_local_with_gradient(&p, &q) else {
                assert!(plain.is_none());
                *count.entry("straight").or_default() += 1;
                continue;
            };
            assert_eq!(plain, Some(wrap));
            let built = c.construct(&p, &q).expect("wraps");
            let name = ["general", "near-tangent", "end of cylinder", "far"][case];
            *count.entry(name).or_default() += 1;
            let half = 0.5 * c.length;
            if (built.first.z.abs() > half) != (built.second.z.abs() > half) {
                *count.entry("one tangent point beyond an end").or_default() += 1;
            }
            if built.kind == WrapKind::Potential {
                *count.entry("potential").or_default() += 1;
            }
            if built.long_wrap {
                *count.entry("long way round").or_default() += 1;
            }
            if built.slides.iter().any(|s| s.is_none()) {
                *count.entry("a tangent point not slid").or_default() += 1;
            }
            if c.quadrant != Quadrant::All {
                *count.entry("quadrant").or_default() += 1;
            }
            let [rp, rq] = grad3_gradient(&c, &p, &q);
            let scale = (gp.norm_squared() + gq.norm_squared()).sqrt();
            let error = ((gp - rp).norm_squared() + (gq - rq).norm_squared()).sqrt() / scale;
            let theta = built.arc / c.radius;
            let across = built.at_p.across.min(built.at_q.across) / c.radius;
            let kappa = 1.0 / (across * theta.sin().abs());
            // The reference's own round-off grows near the surface (through `across`) and near
            // θ = 0, π (through acos): allow 1e-13 κ where κ > 10, 1e-12 elsewhere.
            assert!(error <= 1e-13 * kappa.max(10.0), "{error:e}, κ {kappa:e}");
            if kappa <= 10.0 {
                worst_grad3 = worst_grad3.max(error);
                *count.entry("well conditioned").or_default() += 1;
            }
            // Central differences with one Richardson step, where the decisions stay the same
            // at every sample. The step shrinks with the ends' distance from the surface (the
            // tangent points' speed grows as it closes); nearer than 10 µm the differences
            // drown in round-off and only the Grad3 comparison holds.
            let d = decisions(&built);
            let clear = (p.xy().norm() - c.radius).min(q.xy().norm() - c.radius);
            let step = (1e-3 * clear).min(1e-4 * c.radius);
            if step < 1e-8 {
                continue;
            }
            for (k, analytic) in gp.iter().chain(gq.iter()).enumerate() {
                let length = |delta: f64| {
                    let (mut p, mut q) = (p, q);
                    if k < 3 {
                        p[k] += delta;
                    } else {
                        q[k - 3] += delta;
                    }
                    c.construct(&p, &q)
                        .filter(|moved| decisions(moved) == d)
                        .map(|moved| moved.length)
                };
                let samples = [step, -step, 0.5 * step, -0.5 * step].map(length);
                let [Some(a), Some(b), Some(e), Some(f)] = samples else {
                    continue;
                };
                let (coarse, fine) = ((a - b) / (2.0 * step), (e - f) / step);
                let fd = (4.0 * fine - coarse) / 3.0;
                worst_fd = worst_fd.max((fd - analytic).abs() / scale);
                fd_checks += 1;
            }
        }
        println!("{count:?}; largest relative differences: Grad3 {worst_grad3:e} (well conditioned), FD {worst_fd:e} ({fd_checks} partials)");
        for (name, least) in [
            ("straight", 500),
            ("general", 500),
            ("near-tangent", 500),
            ("end of cylinder", 300),
            ("far", 100),
            ("one tangent point beyond an end", 100),
            ("potential", 100),
            ("long way round", 20),
            ("a tangent point not slid", 100),
            ("quadrant", 500),
            ("well conditioned", 2000),
        ] {
            assert!(
                count.get(name).copied().unwrap_or(0) >= least,
                "{name}: {count:?}"
            );
        }
        assert!(worst_fd <= 1e-7, "{worst_fd:e}");
    }

    /// In dual numbers the same pass differentiates the gradient again (forward over reverse):
    /// its dual parts match the vector hyper-dual reference (the construction in
    /// `HyperDualSVec64`, `ε₁` along a random direction of both ends, `ε₂` the gradient) to
    /// 1e-12 κ² relative (κ of the previous test, at least 10: the second derivatives' round-off
    /// grows as its square) and central differences of the `f64` gradient along that direction;
    /// its real parts are the `f64` gradient.
    #[test]
    fn dual_gradient_is_the_second_derivative() {
        use crate::scalar::Scalar;
        use num_dual::Dual64;
        let mut rng = Rng(1111);
        let (mut segments, mut fd_checks) = (0, 0);
        let (mut worst_ref, mut worst_fd) = (0.0f64, 0.0f64);
        for i in 0..4000 {
            let (c, p, q) = draw(&mut rng, i % 3);
            let Some(built) = c.construct(&p, &q) else {
                continue;
            };
            let unit3 = |rng: &mut Rng| Vector3::from_fn(|_, _| rng.range(-1.0, 1.0));
            let (dp, dq) = (unit3(&mut rng), unit3(&mut rng));
            let dual = |x: &Vector3<f64>, dx: &Vector3<f64>| {
                Vector3::from_fn(|i, _| Dual64::new(x[i], dx[i]))
            };
            let (pd, qd) = (dual(&p, &dp), dual(&q, &dq));
            let (_, [gp, gq]) = c.wrap_local_with_gradient(&pd, &qd).expect("wraps");
            let hyper = |moving: usize| {
                let (_, _, l, _) = if moving == 0 {
                    c.wrap_local(&Dual64::lift(&pd), &qd.map(Dual64::lift_cst))
                } else {
                    c.wrap_local(&pd.map(Dual64::lift_cst), &Dual64::lift(&qd))
                }
                .expect("wraps");
                Dual64::gradient(&l)
            };
            let (rp, rq) = (hyper(0), hyper(1));
            let second = |g: &Vector3<Dual64>| g.map(|x| x.eps);
            let first = |g: &Vector3<Dual64>| g.map(|x| x.re);
            let pair =
                |a: Vector3<f64>, b: Vector3<f64>| (a.norm_squared() + b.norm_squared()).sqrt();
            let theta = built.arc / c.radius;
            let across = built.at_p.across.min(built.at_q.across) / c.radius;
            let kappa = (1.0 / (across * theta.sin().abs())).max(10.0);
            // The real parts: the f64 pass's gradient to round-off (Dual64 divides as a (1/b), so
            // `across` differs in its last bits, amplified by (r/across)²).
            let [fp, fq] = built.gradient(c.radius);
            let error = pair(first(&gp) - fp, first(&gq) - fq) / pair(fp, fq);
            assert!(error <= 1e-13 * kappa * kappa, "{error:e}, κ {kappa:e}");
            // The dual parts: the hyper-dual reference's.
            let scale = pair(second(&rp), second(&rq));
            let error = pair(second(&gp) - second(&rp), second(&gq) - second(&rq)) / scale;
            assert!(error <= 1e-12 * kappa * kappa, "{error:e}, κ {kappa:e}");
            worst_ref = worst_ref.max(error / (kappa * kappa));
            segments += 1;
            // Central differences of the f64 gradient along (dp, dq), with one Richardson step,
            // where the decisions stay the same (the step as in the previous test).
            let clear = (p.xy().norm() - c.radius).min(q.xy().norm() - c.radius);
            let step = (1e-3 * clear).min(1e-4 * c.radius);
            if step < 1e-8 {
                continue;
            }
            let gradient = |delta: f64| {
                c.construct(&(p + dp * delta), &(q + dq * delta))
                    .filter(|moved| decisions(moved) == decisions(&built))
                    .map(|moved| moved.gradient(c.radius))
            };
            let samples = [step, -step, 0.5 * step, -0.5 * step].map(gradient);
            let [Some(a), Some(b), Some(e), Some(f)] = samples else {
                continue;
            };
            let fd = [0, 1].map(|k| {
                let (coarse, fine) = ((a[k] - b[k]) / (2.0 * step), (e[k] - f[k]) / step);
                (fine * 4.0 - coarse) / 3.0
            });
            let error = pair(fd[0] - second(&gp), fd[1] - second(&gq)) / scale;
            worst_fd = worst_fd.max(error);
            fd_checks += 1;
        }
        println!(
            "{segments} segments ({fd_checks} with differences); largest relative differences \
             of the second derivatives: hyper-duals {worst_ref:e} κ², FD {worst_fd:e}"
        );
        assert!(
            segments >= 1500 && fd_checks >= 1000,
            "{segments}, {fd_checks}"
        );
        assert!(worst_fd <= 1e-6, "{worst_fd:e}");
    }
}
