//! The scalar type of the mechanics: `f64` for values, a forward-mode dual number for exact
//! Jacobians of the forward-dynamics DAE (automatic differentiation, no finite differences).
//!
//! Muscle laws are plain `f64` code that return their own partial derivatives; [`Scalar::chain`]
//! lifts such a result into the dual numbers by the chain rule, so derivatives stay exact.
//!
//! A wrapped muscle path needs derivatives more: its lengthening speed comes from the gradient
//! of OpenSim's wrapped length with respect to a segment end (three coordinates), and the DAE
//! Jacobian differentiates that speed again. The mechanics take that gradient from a
//! hand-written reverse pass (`crate::mechanics::wrap`), evaluated in the scalar itself.
//! [`Scalar::Lift`] is the forward-mode reference the tests check it against: it adds three
//! independent derivative directions `ε₂ = (ε₂₀, ε₂₁, ε₂₂)`, carried together in one pass: `f64`
//! lifts to [`Grad3`] (whose value is the `f64` result bit for bit), a dual number to a vector
//! hyper-dual number (`ε₁` the DAE direction, `ε₂` the gradient's).

use crate::mechanics::wrap::{Grad3, WrapNum};
use nalgebra::{Const, RealField, Vector1, Vector3, U1};
use num_dual::{Derivative, Dual64, HyperDualSVec64};

/// A real number type the geometry can be evaluated in (decisions are taken on [`Number::value_f64`]).
pub trait Number: RealField + Copy {
    /// The real part.
    fn value_f64(self) -> f64;
    /// A constant.
    fn lit(x: f64) -> Self;
}

impl Number for f64 {
    fn value_f64(self) -> f64 {
        self
    }
    fn lit(x: f64) -> Self {
        x
    }
}

impl Number for Dual64 {
    fn value_f64(self) -> f64 {
        self.re
    }
    fn lit(x: f64) -> Self {
        Dual64::from_re(x)
    }
}

impl Number for HyperDualSVec64<1, 3> {
    fn value_f64(self) -> f64 {
        self.re
    }
    fn lit(x: f64) -> Self {
        HyperDualSVec64::from_re(x)
    }
}

/// A real scalar the mechanics can be evaluated in.
pub trait Scalar: Number {
    /// `Self` with three more derivative directions (a gradient in R³).
    type Lift: WrapNum;
    /// The real part.
    fn re(self) -> f64;
    /// A constant.
    fn cst(x: f64) -> Self;
    /// `value + Σ d_i · ε(x_i)`: a function value with its partials `d_i` with respect to the
    /// arguments `x_i` (chain rule).
    fn chain(value: f64, partials: &[(f64, Self)]) -> Self;
    /// `x` lifted with `∂x_i/∂ε₂ₖ = δ_ik` (a seeded point), its own derivatives kept.
    fn lift(x: &Vector3<Self>) -> Vector3<Self::Lift>;
    /// `x` lifted as a constant (`∂/∂ε₂ = 0`), its own derivatives kept.
    fn lift_cst(x: Self) -> Self::Lift;
    /// The `ε₂` gradient of a lifted number, each component carrying its own derivatives.
    fn gradient(y: &Self::Lift) -> Vector3<Self>;
    /// The value of a lifted number, with its own derivatives.
    fn unlift(y: &Self::Lift) -> Self;
}

impl Scalar for f64 {
    type Lift = Grad3;
    fn re(self) -> f64 {
        self
    }
    fn cst(x: f64) -> Self {
        x
    }
    fn chain(value: f64, _partials: &[(f64, Self)]) -> Self {
        value
    }
    fn lift(x: &Vector3<Self>) -> Vector3<Grad3> {
        Vector3::from_fn(|i, _| Grad3::seeded(x[i], i))
    }
    fn lift_cst(x: Self) -> Grad3 {
        Grad3::of(x)
    }
    fn gradient(y: &Grad3) -> Vector3<Self> {
        Vector3::from(y.eps)
    }
    fn unlift(y: &Grad3) -> Self {
        y.re
    }
}

impl Scalar for Dual64 {
    type Lift = HyperDualSVec64<1, 3>;
    fn re(self) -> f64 {
        self.re
    }
    fn cst(x: f64) -> Self {
        Dual64::from_re(x)
    }
    fn chain(value: f64, partials: &[(f64, Self)]) -> Self {
        let eps = partials.iter().map(|(d, x)| d * x.eps).sum::<f64>();
        Dual64::new(value, eps)
    }
    fn lift(x: &Vector3<Self>) -> Vector3<HyperDualSVec64<1, 3>> {
        Vector3::from_fn(|i, _| Self::lift_cst(x[i]).derivative2(i))
    }
    fn lift_cst(x: Self) -> HyperDualSVec64<1, 3> {
        HyperDualSVec64::new(
            x.re,
            Derivative::some(Vector1::new(x.eps)),
            Derivative::none(),
            Derivative::none(),
        )
    }
    fn gradient(y: &HyperDualSVec64<1, 3>) -> Vector3<Self> {
        let eps2 = y.eps2.unwrap_generic(U1, Const::<3>);
        let eps1eps2 = y.eps1eps2.unwrap_generic(Const::<1>, Const::<3>);
        Vector3::from_fn(|k, _| Dual64::new(eps2[k], eps1eps2[k]))
    }
    fn unlift(y: &HyperDualSVec64<1, 3>) -> Self {
        Dual64::new(y.re, y.eps1.unwrap_generic(Const::<1>, U1)[0])
    }
}
