//! `kelvin-voigt`: Zajac's passive law (Li et al. 2015, Eq. 2) with a linear damper in parallel
//! with the fibre (a Kelvin-Voigt element), rigid tendon.
//!
//! ```text
//!   v_m   = dL_m/dt = cos α · dL_mt/dt              (rigid tendon, constant thickness)
//!   f_mt  = max(0, f_zajac(L_mt) + c v_m cos α)     while taut (L_mt > L_ts), else 0
//!         = max(0, f_zajac + c cos²α dL_mt/dt)
//!   E     = E_zajac(L_mt),     D = (f_mt - f_zajac) dL_mt/dt >= 0
//! ```
//!
//! | symbol | meaning | unit |
//! |---|---|---|
//! | `c` | fibre damping coefficient, [`DAMPING`] | N s/m |
//! | `f_zajac`, `E_zajac` | [`super::zajac`] tension and energy | N, J |
//!
//! The damper acts only while the musculotendon is taut and the total is clamped at zero, so a
//! fast-shortening muscle never pushes (while clamped the damper absorbs `f_zajac |dL_mt/dt|`,
//! still >= 0). The Kelvin-Voigt element is the classic viscoelastic solid (Fung 1993,
//! *Biomechanics*, ch. 7); the passive spring is Zajac's (Zajac 1989). No states.

use super::generic::{ByDuals, Constants, Input, LawScalar, Tension};
use super::registry::LawEntry;
use super::zajac::{tension_in, zajac_tension_in, ZajacPassive};
use super::{
    seeded_constants, ConstantPartials, LawPartials, MuscleInput, MuscleLaw, MuscleOutput,
    MuscleParameters, ParameterInfo, PerParameter, PerState,
};
use num_dual::Dual64;

/// The damping coefficient `c`: key `damping_n_s_per_m`, N s/m, default 100, bounds [0, 1e5].
pub const DAMPING: ParameterInfo = ParameterInfo {
    key: "damping_n_s_per_m",
    unit: "N s/m",
    default: 100.0,
    min: 0.0,
    min_inclusive: true,
    max: 1e5,
};

/// The registry entry of `kelvin-voigt`.
pub const LAW: LawEntry = LawEntry {
    name: "kelvin-voigt",
    description: "zajac-passive with a linear damper parallel to the fibre",
    parameters: &[DAMPING],
    takes_excitation: false,
    elastic_tendon: false,
    build: |v, params| Box::new(ZajacKelvinVoigt::from_values(v, params)),
    by_duals: Some(|v, params| Box::new(ByDuals(ZajacKelvinVoigt::from_values(v, params)))),
};

/// Parameters of [`ZajacKelvinVoigt`].
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct KelvinVoigtParameters {
    /// Fibre damping coefficient `c` (N s/m); default 100, bounds [0, 1e5] ([`DAMPING`]).
    pub damping_n_s_per_m: f64,
}

impl Default for KelvinVoigtParameters {
    fn default() -> Self {
        Self {
            damping_n_s_per_m: DAMPING.default,
        }
    }
}

/// Zajac's passive spring with a parallel fibre damper.
#[derive(Debug, Clone, PartialEq)]
pub struct ZajacKelvinVoigt {
    /// The elastic part.
    pub spring: ZajacPassive,
    /// The damper.
    pub law: KelvinVoigtParameters,
}

impl ZajacKelvinVoigt {
    /// The law for a muscle's constants and damper parameters.
    pub fn new(params: MuscleParameters, law: KelvinVoigtParameters) -> Self {
        Self {
            spring: ZajacPassive::new(params),
            law,
        }
    }

    /// The law for the registry's checked values (`[c]`).
    fn from_values(v: &[f64], params: MuscleParameters) -> Self {
        Self::new(
            params,
            KelvinVoigtParameters {
                damping_n_s_per_m: v[0],
            },
        )
    }
}

impl MuscleLaw for ZajacKelvinVoigt {
    fn kind(&self) -> &'static str {
        "kelvin-voigt"
    }

    fn evaluate(&self, input: &MuscleInput, _states: &[f64]) -> MuscleOutput {
        let (spring, spring_slope, fibre) = self.spring.tension_and_slope(input.length);
        let c = self.law.damping_n_s_per_m;
        let cos_a = fibre.cos_pennation;
        let raw = spring + c * cos_a * cos_a * input.speed;
        let (tension, d_length, d_speed) = if fibre.taut && raw > 0.0 {
            (
                raw,
                spring_slope + 2.0 * c * cos_a * fibre.d_cos_pennation * input.speed,
                c * cos_a * cos_a,
            )
        } else {
            (0.0, 0.0, 0.0)
        };
        MuscleOutput {
            tension,
            fibre_length: fibre.length,
            d_tension_d_length: d_length,
            d_tension_d_speed: d_speed,
            d_tension_d_states: PerState::new(),
        }
    }

    /// `f_zajac + c cos²α dL_mt/dt` with the constants as dual numbers ([`tension_in`]); zero
    /// partials where the tension is clamped at zero.
    fn constant_partials(&self, input: &MuscleInput, _states: &[f64]) -> Option<ConstantPartials> {
        let c = self.law.damping_n_s_per_m;
        let tension = std::array::from_fn(|j| {
            let constants = seeded_constants(self.spring.params(), j);
            let (spring, cos_a) = tension_in(&constants, Dual64::from_re(input.length));
            let raw = spring + cos_a * cos_a * (c * input.speed);
            if cos_a.re > 0.0 && raw.re > 0.0 {
                raw.eps
            } else {
                0.0
            }
        });
        Some(ConstantPartials {
            tension,
            residuals: smallvec::SmallVec::new(),
        })
    }

    /// `∂f_mt/∂c = cos²α dL_mt/dt` (N per N s/m) by dual numbers through this law's
    /// [`GenericLaw`](super::generic::GenericLaw) formulas; zero where the tension is clamped.
    fn law_partials(&self, input: &MuscleInput, states: &[f64]) -> Option<LawPartials> {
        Some(super::generic::law_partials_by_duals(self, input, states))
    }

    fn elastic_energy(&self, input: &MuscleInput, states: &[f64]) -> f64 {
        self.spring.elastic_energy(input, states)
    }

    fn dissipated_power(&self, input: &MuscleInput, states: &[f64]) -> f64 {
        let spring = self.spring.tension_and_slope(input.length).0;
        (self.evaluate(input, states).tension - spring) * input.speed
    }
}

/// The formulas of [`ZajacKelvinVoigt`] once, for [`ByDuals`] (the reference of its
/// hand-written partials).
impl super::generic::GenericLaw for ZajacKelvinVoigt {
    fn kind(&self) -> &'static str {
        LAW.name
    }

    fn parameters(&self) -> &MuscleParameters {
        self.spring.params()
    }

    /// `θ = [c]`.
    fn law_parameters(&self) -> PerParameter {
        smallvec::smallvec![self.law.damping_n_s_per_m]
    }

    /// `max(0, f_zajac + c cos²α dL_mt/dt)` while taut, else 0.
    fn tension<D: LawScalar>(
        &self,
        c: &Constants<D>,
        theta: &[D],
        input: &Input<D>,
        _: &[D],
    ) -> Tension<D> {
        let spring = zajac_tension_in(c, input.length);
        let w = input.length - c.tendon_slack_length_m;
        if w.re() <= 0.0 {
            return spring;
        }
        let cos_a = w / spring.fibre_length;
        let raw = spring.tension + cos_a * cos_a * input.speed * theta[0];
        Tension {
            tension: if raw.re() > 0.0 { raw } else { D::zero() },
            fibre_length: spring.fibre_length,
        }
    }

    fn elastic_energy(&self, input: &MuscleInput, states: &[f64]) -> f64 {
        MuscleLaw::elastic_energy(self, input, states)
    }

    fn dissipated_power(&self, input: &MuscleInput, states: &[f64]) -> f64 {
        MuscleLaw::dissipated_power(self, input, states)
    }
}
