//! The scalar type of the mechanics: `f64` for values, a forward-mode dual number for exact
//! Jacobians of the forward-dynamics DAE (automatic differentiation, no finite differences).
//!
//! Muscle laws are plain `f64` code that return their own partial derivatives; [`Scalar::chain`]
//! lifts such a result into the dual numbers by the chain rule, so derivatives stay exact.
//!
//! A wrapped muscle path needs one derivative more: its lengthening speed is the derivative of
//! OpenSim's wrapped length along the twist, and the DAE Jacobian differentiates that speed
//! again. [`Scalar::Lift`] adds a second, independent derivative direction: `f64` lifts to a dual
//! number, a dual number to a hyper-dual number (`ε₁` the DAE direction, `ε₂` the twist's).

use nalgebra::RealField;
use num_dual::{Dual64, HyperDual64};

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

impl Number for HyperDual64 {
    fn value_f64(self) -> f64 {
        self.re
    }
    fn lit(x: f64) -> Self {
        HyperDual64::from_re(x)
    }
}

/// A real scalar the mechanics can be evaluated in.
pub trait Scalar: Number {
    /// `Self` with one more derivative direction.
    type Lift: Number;
    /// The real part.
    fn re(self) -> f64;
    /// A constant.
    fn cst(x: f64) -> Self;
    /// `value + Σ d_i · ε(x_i)`: a function value with its partials `d_i` with respect to the
    /// arguments `x_i` (chain rule).
    fn chain(value: f64, partials: &[(f64, Self)]) -> Self;
    /// `value + derivative · ε₂`, both carrying their own derivatives.
    fn lift(value: Self, derivative: Self) -> Self::Lift;
    /// The value and the `ε₂` derivative of a lifted number.
    fn unlift(y: Self::Lift) -> (Self, Self);
}

impl Scalar for f64 {
    type Lift = Dual64;
    fn re(self) -> f64 {
        self
    }
    fn cst(x: f64) -> Self {
        x
    }
    fn chain(value: f64, _partials: &[(f64, Self)]) -> Self {
        value
    }
    fn lift(value: Self, derivative: Self) -> Dual64 {
        Dual64::new(value, derivative)
    }
    fn unlift(y: Dual64) -> (Self, Self) {
        (y.re, y.eps)
    }
}

impl Scalar for Dual64 {
    type Lift = HyperDual64;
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
    fn lift(value: Self, derivative: Self) -> HyperDual64 {
        HyperDual64::new(value.re, value.eps, derivative.re, derivative.eps)
    }
    fn unlift(y: HyperDual64) -> (Self, Self) {
        (Dual64::new(y.re, y.eps1), Dual64::new(y.eps2, y.eps1eps2))
    }
}
