//! `zajac-passive`: Zajac's passive muscle force with pennation and a rigid tendon
//! (Li et al. 2015, Eqs. 1-2, after Zajac 1989).
//!
//! ```text
//!   L_m = sqrt((L_mt - L_ts)² + (L0 sin α0)²)        fibre length, constant-thickness pennation
//!   cos α = (L_mt - L_ts) / L_m                        (α = asin(L0 sin α0 / L_m), Eq. 1)
//!   f_mt = 1.3 F0 atan(0.1 (L_m/L0 - 0.22)^10) cos α   (Eq. 2)
//!   E = F0 L0 ∫ f̃_pe dl̃  from max(0.22, sin α0) to L_m/L0,     D = 0
//! ```
//!
//! | symbol | meaning | unit |
//! |---|---|---|
//! | `L_mt` | musculotendon length | m |
//! | `L_ts` | tendon slack length (rigid tendon: tendon length is always `L_ts`) | m |
//! | `L0`, `α0`, `F0` | optimal fibre length, pennation at `L0`, max isometric force | m, rad, N |
//!
//! Departure from the paper: Eq. 2 as printed rises again for `L_m/L0 < 0.22` (even power). The
//! force is clamped to zero there, and when `L_mt <= L_ts` (a slack musculotendon cannot push).
//! The curve is continuous (and C¹) at both clamps. The law is purely elastic: no speed term, no
//! states. Parameters: none beyond [`MuscleParameters`].

use super::curves::{Curve, ZajacPassiveCurve, ZAJAC_CLAMP};
use super::generic::{ByDuals, Constants, Input, LawScalar, Tension};
use super::registry::LawEntry;
use super::{
    seeded_constants, ConstantPartials, LawPartials, MuscleInput, MuscleLaw, MuscleOutput,
    MuscleParameters, PerState,
};
use crate::scalar::Scalar;
use num_dual::Dual64;

/// Normalised fibre length below which Eq. 2 is clamped to zero.
pub const CLAMP_NORMALISED_LENGTH: f64 = ZAJAC_CLAMP;

/// The registry entry of `zajac-passive` (no parameters).
pub const LAW: LawEntry = LawEntry {
    name: "zajac-passive",
    description: "Zajac's passive force with pennation, rigid tendon (Li et al. 2015, Eq. 2)",
    parameters: &[],
    takes_excitation: false,
    elastic_tendon: false,
    build: |_, params| Box::new(ZajacPassive::new(params)),
    by_duals: Some(|_, params| Box::new(ByDuals(ZajacPassive::new(params)))),
};

/// Fibre kinematics of a rigid tendon with constant-thickness pennation at one `L_mt`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RigidTendonFibre {
    /// Fibre length `L_m` (m); `L0 sin α0` when slack.
    pub length: f64,
    /// `cos α` (dimensionless); 0 when slack.
    pub cos_pennation: f64,
    /// `dL_m/dL_mt = cos α` (dimensionless).
    pub d_length: f64,
    /// `d(cos α)/dL_mt = h²/L_m³` (1/m).
    pub d_cos_pennation: f64,
    /// Whether the musculotendon is taut (`L_mt > L_ts`).
    pub taut: bool,
}

impl RigidTendonFibre {
    /// The fibre of `params` at musculotendon length `length` (m).
    pub fn new(params: &MuscleParameters, length: f64) -> Self {
        Self::with_thickness(params, params.thickness(), length)
    }

    /// [`new`](Self::new) with the thickness `h = L0 sin α0` (m) given (computed once per
    /// muscle by [`ZajacPassive::new`]); with `h = params.thickness()` the same result bit for
    /// bit.
    #[inline]
    pub fn with_thickness(params: &MuscleParameters, thickness: f64, length: f64) -> Self {
        let h = thickness;
        let w = length - params.tendon_slack_length_m;
        if w <= 0.0 {
            return Self {
                length: h,
                cos_pennation: 0.0,
                d_length: 0.0,
                d_cos_pennation: 0.0,
                taut: false,
            };
        }
        let lm = (w * w + h * h).sqrt();
        let cos_a = w / lm;
        Self {
            length: lm,
            cos_pennation: cos_a,
            d_length: cos_a,
            d_cos_pennation: h * h / (lm * lm * lm),
            taut: true,
        }
    }
}

/// [`RigidTendonFibre`]'s length and `cos α` in any [`LawScalar`] (the constants too), for the
/// generic laws: `Some((L_m, cos α))` while taut (`L_mt > L_ts`, decided on the real part),
/// `None` when slack (then `L_m = h`).
///
/// ```text
///   w = L_mt - L_ts,  h = L0 sin α0,  L_m = sqrt(w² + h²),  cos α = w / L_m     (Eq. 1)
/// ```
pub fn rigid_tendon_fibre_in<D: LawScalar>(c: &Constants<D>, length: D) -> Option<(D, D)> {
    let w = length - c.tendon_slack_length_m;
    if w.re() <= 0.0 {
        return None;
    }
    let h = c.thickness();
    let lm = (w * w + h * h).sqrt();
    Some((lm, w / lm))
}

/// Eq. 2 in any [`LawScalar`]: `F0 f̃_pe(L_m/L0) cos α` while taut, else 0, with the fibre.
pub fn zajac_tension_in<D: LawScalar>(c: &Constants<D>, length: D) -> Tension<D> {
    match rigid_tendon_fibre_in(c, length) {
        Some((lm, cos_a)) => Tension {
            tension: c.max_isometric_force_n
                * ZajacPassiveCurve.value_in(lm / c.optimal_fibre_length_m)
                * cos_a,
            fibre_length: lm,
        },
        None => Tension {
            tension: D::zero(),
            fibre_length: c.thickness(),
        },
    }
}

/// Passive elastic energy (J) of a rigid-tendon Zajac muscle with fibre length `lm` (m), zero at
/// slack: `F0 L0 ∫ f̃_pe` from `max(0.22, sin α0)` to `L_m/L0`.
pub fn passive_energy(params: &MuscleParameters, lm: f64) -> f64 {
    let l0 = params.optimal_fibre_length_m;
    let curve = ZajacPassiveCurve;
    let floor = curve.integral((params.thickness() / l0).max(ZAJAC_CLAMP));
    params.max_isometric_force_n * l0 * (curve.integral(lm / l0) - floor).max(0.0)
}

/// Eq. 2 with the constants `c = [F0, L0, L_ts, α0]` and the length in any [`Scalar`] (dual
/// numbers give exact derivatives with respect to the constants): the tension (N) and `cos α`,
///
/// ```text
///   w = L_mt - L_ts,  h = L0 sin α0,  L_m = sqrt(w² + h²),  cos α = w / L_m
///   f_mt = F0 f̃_pe(L_m / L0) cos α,    0 when w <= 0 (slack)
/// ```
///
/// The branches (slack, the clamp of [`ZajacPassiveCurve`]) are taken on the real parts, and
/// the curve enters through its value and exact derivative ([`Scalar::chain`]); the value equals
/// [`ZajacPassive::tension_and_slope`]'s (tested).
pub fn tension_in<S: Scalar>(c: &[S; 4], length: S) -> (S, S) {
    let [f0, l0, lts, a0] = *c;
    let w = length - lts;
    if w.re() <= 0.0 {
        return (S::zero(), S::zero());
    }
    let h = l0 * a0.sin();
    let lm = (w * w + h * h).sqrt();
    let cos_a = w / lm;
    let x = lm / l0;
    let curve = ZajacPassiveCurve;
    let shape = S::chain(curve.value(x.re()), &[(curve.derivative(x.re()), x)]);
    (f0 * shape * cos_a, cos_a)
}

/// `∂f_mt/∂[F0, L0, L_ts, α0]` of [`tension_in`] at `length` (m), by one dual evaluation per
/// constant.
pub fn tension_constant_partials(params: &MuscleParameters, length: f64) -> [f64; 4] {
    std::array::from_fn(|j| {
        tension_in(&seeded_constants(params, j), Dual64::from_re(length))
            .0
            .eps
    })
}

/// Eq. 2's tension (N) at musculotendon length `length` (m) with the thickness
/// `h = L0 sin α0` (m) given, for a caller that evaluates one muscle at many lengths (the
/// Monte Carlo engine computes `h` once per patient): the operations of
/// [`RigidTendonFibre::new`] and [`ZajacPassive::tension_and_slope`]'s tension, so with
/// `h = params.thickness()` it is [`MuscleLaw::tension`] of [`ZajacPassive`] bit for bit.
#[inline]
pub fn tension_with_thickness(params: &MuscleParameters, thickness: f64, length: f64) -> f64 {
    let w = length - params.tendon_slack_length_m;
    if w <= 0.0 {
        return 0.0;
    }
    let lm = (w * w + thickness * thickness).sqrt();
    let cos_a = w / lm;
    let shape = ZajacPassiveCurve.value(lm / params.optimal_fibre_length_m);
    params.max_isometric_force_n * shape * cos_a
}

/// Zajac's passive law with a rigid tendon.
#[derive(Debug, Clone, PartialEq)]
pub struct ZajacPassive {
    /// The muscle's constants.
    params: MuscleParameters,
    /// The fibre thickness `h = L0 sin α0` (m) of Eq. 1, which does not depend on the pose:
    /// computed once here rather than a `sin` per evaluation.
    thickness_m: f64,
}

impl ZajacPassive {
    /// The law of a muscle with constants `params`.
    pub fn new(params: MuscleParameters) -> Self {
        Self {
            params,
            thickness_m: params.thickness(),
        }
    }

    /// The muscle's constants.
    pub fn params(&self) -> &MuscleParameters {
        &self.params
    }

    /// Fibre length `L_m` (m) at musculotendon length `length` (m); `L0 sin α0` when slack.
    pub fn fibre_length(&self, length: f64) -> f64 {
        self.fibre(length).length
    }

    /// The fibre at musculotendon length `length` (m), with the thickness computed once.
    fn fibre(&self, length: f64) -> RigidTendonFibre {
        RigidTendonFibre::with_thickness(&self.params, self.thickness_m, length)
    }

    /// Tension (N), `∂f/∂L_mt` (N/m) and the fibre at `length` (m).
    pub fn tension_and_slope(&self, length: f64) -> (f64, f64, RigidTendonFibre) {
        let p = &self.params;
        let l0 = p.optimal_fibre_length_m;
        let fibre = self.fibre(length);
        if !fibre.taut {
            return (0.0, 0.0, fibre);
        }
        let curve = ZajacPassiveCurve;
        let x = fibre.length / l0;
        let shape = curve.value(x);
        let d_shape = curve.derivative(x);
        let f0 = p.max_isometric_force_n;
        let tension = f0 * shape * fibre.cos_pennation;
        let slope = f0
            * (d_shape / l0 * fibre.d_length * fibre.cos_pennation + shape * fibre.d_cos_pennation);
        (tension, slope, fibre)
    }
}

impl MuscleLaw for ZajacPassive {
    fn kind(&self) -> &'static str {
        "zajac-passive"
    }

    /// The tension of [`tension_and_slope`](ZajacPassive::tension_and_slope), with the same
    /// operations, without the slope.
    fn tension(&self, input: &MuscleInput, _states: &[f64]) -> f64 {
        tension_with_thickness(&self.params, self.thickness_m, input.length)
    }

    fn evaluate(&self, input: &MuscleInput, _states: &[f64]) -> MuscleOutput {
        let (tension, slope, fibre) = self.tension_and_slope(input.length);
        MuscleOutput {
            tension,
            fibre_length: fibre.length,
            d_tension_d_length: slope,
            d_tension_d_speed: 0.0,
            d_tension_d_states: PerState::new(),
        }
    }

    fn constant_partials(&self, input: &MuscleInput, _states: &[f64]) -> Option<ConstantPartials> {
        Some(ConstantPartials {
            tension: tension_constant_partials(&self.params, input.length),
            residuals: smallvec::SmallVec::new(),
        })
    }

    /// None to give: the law has no parameters of its own (empty partials).
    fn law_partials(&self, _input: &MuscleInput, _states: &[f64]) -> Option<LawPartials> {
        Some(LawPartials::default())
    }

    /// `F0 L0 ∫ f̃_pe dl̃` over the fibre's stretch past the clamp (equal to `∫ f_mt dL_mt` from
    /// slack, since `dL_m = cos α dL_mt`).
    fn elastic_energy(&self, input: &MuscleInput, _states: &[f64]) -> f64 {
        let fibre = self.fibre(input.length);
        if !fibre.taut {
            return 0.0;
        }
        passive_energy(&self.params, fibre.length)
    }
}

/// The formulas of [`ZajacPassive`] once, for [`ByDuals`] (the reference of its hand-written
/// partials).
impl super::generic::GenericLaw for ZajacPassive {
    fn kind(&self) -> &'static str {
        LAW.name
    }

    fn parameters(&self) -> &MuscleParameters {
        &self.params
    }

    fn tension<D: LawScalar>(
        &self,
        c: &Constants<D>,
        _: &[D],
        input: &Input<D>,
        _: &[D],
    ) -> Tension<D> {
        zajac_tension_in(c, input.length)
    }

    fn elastic_energy(&self, input: &MuscleInput, states: &[f64]) -> f64 {
        MuscleLaw::elastic_energy(self, input, states)
    }
}
