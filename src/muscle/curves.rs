//! Normalised muscle curves (OpenSim habit: value, derivative and integral, stated domain).
//!
//! Every curve maps a dimensionless argument to a force in units of `F0`. Outside the stated
//! domain each curve says how it is extended. [`Curve::integral`] is `∫ value` from the curve's
//! reference point [`Curve::integral_origin`] (where its energy is zero) to the argument.

use super::generic::LawScalar;
use crate::quadrature::integrate;

/// A normalised curve with its derivative and integral.
pub trait Curve {
    /// Where the published formula applies, `[lo, hi]` (`±∞` for unbounded).
    fn domain(&self) -> (f64, f64);
    /// Value (in `F0`) at `x`.
    fn value(&self, x: f64) -> f64;
    /// `d value / dx` at `x`.
    fn derivative(&self, x: f64) -> f64;
    /// The argument from which [`integral`](Self::integral) is measured.
    fn integral_origin(&self) -> f64;
    /// `∫_{origin}^{x} value(s) ds`.
    fn integral(&self, x: f64) -> f64;
    /// [`value`](Self::value)'s formula in any [`LawScalar`]: with a dual number its `ε` part is
    /// the derivative by automatic differentiation, independent of the hand-written
    /// [`derivative`](Self::derivative) (branches taken on the real part; tested equal).
    fn value_in<D: LawScalar>(&self, x: D) -> D
    where
        Self: Sized;
}

/// Zajac's passive fibre force (Li et al. 2015, Eq. 2, after Zajac 1989), normalised:
///
/// ```text
///   f̃_pe(l̃) = 1.3 atan(0.1 (l̃ - 0.22)^10)    for l̃ > 0.22,    0 otherwise
///   l̃ = L_m / L0
/// ```
///
/// Domain `[0.22, ∞)`; below it the printed formula rises again (even power) and is clamped to
/// zero (a departure from the paper; C¹, indeed C⁹, at the clamp). Integral origin 0.22;
/// computed by composite 8-point Gauss-Legendre (32 panels, relative error ~1e-13).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ZajacPassiveCurve;

/// Normalised fibre length at which [`ZajacPassiveCurve`] is clamped to zero.
pub const ZAJAC_CLAMP: f64 = 0.22;

impl Curve for ZajacPassiveCurve {
    fn domain(&self) -> (f64, f64) {
        (ZAJAC_CLAMP, f64::INFINITY)
    }
    fn value(&self, x: f64) -> f64 {
        let d = x - ZAJAC_CLAMP;
        if d <= 0.0 {
            return 0.0;
        }
        1.3 * (0.1 * d.powi(10)).atan()
    }
    fn derivative(&self, x: f64) -> f64 {
        let d = x - ZAJAC_CLAMP;
        if d <= 0.0 {
            return 0.0;
        }
        let d9 = d.powi(9);
        let d10 = d9 * d;
        1.3 * d9 / (1.0 + 0.01 * d10 * d10)
    }
    fn value_in<D: LawScalar>(&self, x: D) -> D {
        let d = x - ZAJAC_CLAMP;
        if d.re() <= 0.0 {
            return D::zero();
        }
        (d.powi(10) * 0.1).atan() * 1.3
    }
    fn integral_origin(&self) -> f64 {
        ZAJAC_CLAMP
    }
    fn integral(&self, x: f64) -> f64 {
        if x <= ZAJAC_CLAMP {
            return 0.0;
        }
        integrate(|s| self.value(s), ZAJAC_CLAMP, x, 32)
    }
}

/// Thelen 2003 tendon force-strain curve (Thelen DG, J Biomech Eng 125:70-77, 2003, Eq. 3;
/// constants as in OpenSim's `Thelen2003Muscle`), normalised:
///
/// ```text
///   f̃_t(ε) = 0                                              ε <= 0
///          = F_toe (exp(k_toe ε/ε_toe) - 1)/(exp(k_toe) - 1)   0 < ε <= ε_toe
///          = F_toe + k_lin (ε - ε_toe)                        ε > ε_toe
///   F_toe = 0.33,  k_toe = 3,  ε_toe = 0.609 ε0,  ε = (L_t - L_ts)/L_ts
/// ```
///
/// `ε0` is the strain at `F0` (Thelen 2003: 0.033 to 0.04; Millard 2012: 0.049). Departure:
/// Thelen rounds `k_lin` to `1.712/ε0`; here `k_lin` is the toe's end slope
/// `F_toe k_toe exp(k_toe) / (ε_toe (exp(k_toe) - 1)) = 1.7108/ε0`, so the curve is C¹ at
/// `ε_toe` (the rounding left a 0.07% kink); `f̃_t(ε0) = 0.9989`. Domain `[0, ∞)` (zero below: a
/// tendon cannot push; C⁰ at 0). Integral origin 0, closed form.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Thelen2003TendonCurve {
    /// Strain at `F0`, `ε0` (dimensionless), > 0.
    pub strain_at_f0: f64,
}

impl Thelen2003TendonCurve {
    const F_TOE: f64 = 0.33;
    const K_TOE: f64 = 3.0;
    const TOE_FRACTION: f64 = 0.609;

    fn toe_strain(&self) -> f64 {
        Self::TOE_FRACTION * self.strain_at_f0
    }

    fn linear_slope(&self) -> f64 {
        let e = Self::K_TOE.exp();
        Self::F_TOE * Self::K_TOE * e / (self.toe_strain() * (e - 1.0))
    }

    /// `f̃_t(ε)` with the strain at `F0`, `ε0`, in the scalar too (a dual `ε0` gives
    /// `∂f̃_t/∂ε0`, the tendon-stiffness partial of the elastic-tendon laws): the formulas of
    /// [`Curve::value`], the same operations, the branches taken on the real parts.
    pub fn value_with_strain_in<D: LawScalar>(x: D, strain_at_f0: D) -> D {
        let et = strain_at_f0 * Self::TOE_FRACTION;
        if x.re() <= 0.0 {
            D::zero()
        } else if x.re() <= et.re() {
            (x * Self::K_TOE / et).exp_m1() * Self::F_TOE / Self::K_TOE.exp_m1()
        } else {
            let e = Self::K_TOE.exp();
            let slope = D::from(Self::F_TOE * Self::K_TOE * e) / (et * (e - 1.0));
            (x - et) * slope + Self::F_TOE
        }
    }
}

impl Curve for Thelen2003TendonCurve {
    fn domain(&self) -> (f64, f64) {
        (0.0, f64::INFINITY)
    }
    fn value(&self, x: f64) -> f64 {
        let et = self.toe_strain();
        if x <= 0.0 {
            0.0
        } else if x <= et {
            Self::F_TOE * (Self::K_TOE * x / et).exp_m1() / Self::K_TOE.exp_m1()
        } else {
            Self::F_TOE + self.linear_slope() * (x - et)
        }
    }
    fn derivative(&self, x: f64) -> f64 {
        let et = self.toe_strain();
        if x <= 0.0 {
            0.0
        } else if x <= et {
            Self::F_TOE * Self::K_TOE / et * (Self::K_TOE * x / et).exp() / Self::K_TOE.exp_m1()
        } else {
            self.linear_slope()
        }
    }
    fn value_in<D: LawScalar>(&self, x: D) -> D {
        Self::value_with_strain_in(x, D::from(self.strain_at_f0))
    }
    fn integral_origin(&self) -> f64 {
        0.0
    }
    fn integral(&self, x: f64) -> f64 {
        let et = self.toe_strain();
        let toe = |e: f64| {
            Self::F_TOE / Self::K_TOE.exp_m1()
                * (et / Self::K_TOE * (Self::K_TOE * e / et).exp_m1() - e)
        };
        if x <= 0.0 {
            0.0
        } else if x <= et {
            toe(x)
        } else {
            let d = x - et;
            toe(et) + Self::F_TOE * d + 0.5 * self.linear_slope() * d * d
        }
    }
}

/// Thelen 2003 active force-length curve (Gaussian, width `γ = 0.45`), shifted and rescaled so
/// it vanishes at `l̃ = 0` and `l̃ = 2`:
///
/// ```text
///   f̃_L(l̃) = (exp(-(l̃ - 1)²/γ) - exp(-1/γ)) / (1 - exp(-1/γ))    0 < l̃ < 2,   0 otherwise
/// ```
///
/// Departure from Thelen 2003 (pure Gaussian, 0.108 at `l̃ = 0`): the shift makes the active
/// force vanish as the fibre shortens to zero length, so a rigid-tendon muscle's tension does not
/// jump when it falls slack; C⁰ at 0 and 2, the peak (1 at `l̃ = 1`) unchanged. Domain `[0, 2]`.
/// Integral origin 0 (quadrature; the curve is not conservative, the integral is for checks).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Thelen2003ActiveForceLength {
    /// Gaussian width `γ` (dimensionless); Thelen 2003: 0.45.
    pub width: f64,
}

impl Default for Thelen2003ActiveForceLength {
    fn default() -> Self {
        Self { width: 0.45 }
    }
}

impl Curve for Thelen2003ActiveForceLength {
    fn domain(&self) -> (f64, f64) {
        (0.0, 2.0)
    }
    fn value(&self, x: f64) -> f64 {
        if x <= 0.0 || x >= 2.0 {
            return 0.0;
        }
        let floor = (-1.0 / self.width).exp();
        let d = x - 1.0;
        ((-d * d / self.width).exp() - floor) / (1.0 - floor)
    }
    fn derivative(&self, x: f64) -> f64 {
        if x <= 0.0 || x >= 2.0 {
            return 0.0;
        }
        let floor = (-1.0 / self.width).exp();
        let d = x - 1.0;
        -2.0 * d / self.width * (-d * d / self.width).exp() / (1.0 - floor)
    }
    fn value_in<D: LawScalar>(&self, x: D) -> D {
        if x.re() <= 0.0 || x.re() >= 2.0 {
            return D::zero();
        }
        let floor = (-1.0 / self.width).exp();
        let d = x - 1.0;
        ((-d * d / self.width).exp() - floor) / (1.0 - floor)
    }
    fn integral_origin(&self) -> f64 {
        0.0
    }
    fn integral(&self, x: f64) -> f64 {
        let x = x.clamp(0.0, 2.0);
        integrate(|s| self.value(s), 0.0, x, 16)
    }
}

/// De Groote 2016 force-velocity curve (De Groote F, Kinney AL, Rao AV, Fregly BJ, Ann Biomed
/// Eng 44:2922-2936, 2016, Eq. 8), explicit and smooth:
///
/// ```text
///   f̃_V(ṽ) = d1 ln(u + sqrt(u² + 1)) + d4 = d1 asinh(u) + d4,     u = d2 ṽ + d3
///   d1 = -0.318, d2 = -8.149, d3 = -0.374, d4 = 0.886;   ṽ = v_m / v_max (+ lengthening)
/// ```
///
/// `f̃_V(0) = 1.0023`, `f̃_V(-1) = 0.0121`, `f̃_V(1) = 1.789`, rising logarithmically for lengthening. Domain
/// `[-1, 1]` (fitted there); the formula is used unchanged outside (it turns negative for
/// `ṽ < -1.037`; the active law clamps the tension at zero). Thelen 2003's own curve is defined
/// through its inverse, hence this explicit fit. Integral origin 0, closed form.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct DeGroote2016ForceVelocity;

impl DeGroote2016ForceVelocity {
    // A fitted coefficient (De Groote 2016), not -1/π.
    #[allow(clippy::approx_constant)]
    const D1: f64 = -0.318;
    const D2: f64 = -8.149;
    const D3: f64 = -0.374;
    const D4: f64 = 0.886;

    fn antiderivative(x: f64) -> f64 {
        let u = Self::D2 * x + Self::D3;
        Self::D1 * (u * u.asinh() - (u * u + 1.0).sqrt()) / Self::D2 + Self::D4 * x
    }
}

impl Curve for DeGroote2016ForceVelocity {
    fn domain(&self) -> (f64, f64) {
        (-1.0, 1.0)
    }
    fn value(&self, x: f64) -> f64 {
        Self::D1 * (Self::D2 * x + Self::D3).asinh() + Self::D4
    }
    fn derivative(&self, x: f64) -> f64 {
        let u = Self::D2 * x + Self::D3;
        Self::D1 * Self::D2 / (u * u + 1.0).sqrt()
    }
    fn value_in<D: LawScalar>(&self, x: D) -> D {
        (x * Self::D2 + Self::D3).asinh() * Self::D1 + Self::D4
    }
    fn integral_origin(&self) -> f64 {
        0.0
    }
    fn integral(&self, x: f64) -> f64 {
        Self::antiderivative(x) - Self::antiderivative(0.0)
    }
}
