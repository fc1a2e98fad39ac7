//! `thelen2003-passive`: the passive fibre force-length curve of Thelen 2003 with pennation and
//! a rigid tendon (Thelen DG, J Biomech Eng 125:70-77, 2003; the curve as in OpenSim's
//! `Thelen2003Muscle`). Written once as a [`GenericLaw`]: every partial derivative comes from
//! dual numbers ([`ByDuals`]), none is written by hand.
//!
//! ```text
//!   L_m = sqrt((L_mt - L_ts)² + h²),  h = L0 sin α0,  cos α = (L_mt - L_ts)/L_m   (as zajac-passive)
//!   l̃ = L_m / L0
//!   f̃_PE(l̃) = (exp(k_PE (l̃ - 1)/ε0) - 1) / (exp(k_PE) - 1)     l̃ > 1,   0 otherwise
//!   f_mt = F0 f̃_PE(l̃) cos α                                      while taut, else 0
//!   E = F0 L0 ∫₁^l̃ f̃_PE = F0 L0 (ε0/k_PE) (exp(u) - 1 - u) / (exp(k_PE) - 1),  u = k_PE (l̃ - 1)/ε0
//!   D = 0
//! ```
//!
//! | symbol | meaning | unit |
//! |---|---|---|
//! | `k_PE` | exponential shape factor, [`SHAPE_FACTOR`] (OpenSim `KshapePassive`) | 1 |
//! | `ε0` | passive fibre strain at `F0`, [`FIBRE_STRAIN`] (OpenSim `FmaxMuscleStrain`) | 1 |
//! | `L_mt`, `L_ts`, `L0`, `α0`, `F0` | as in [`super::zajac`] | m, m, m, rad, N |
//!
//! `f̃_PE(1 + ε0) = 1`: the fibre alone carries `F0` at strain `ε0`. Departure from the printed
//! formula, as in OpenSim: it is negative for `l̃ < 1` (down to `-1/(exp(k_PE) - 1)`, -1.9% of
//! `F0` at the default `k_PE = 4`), and a passive fibre cannot push, so it is zero there. The
//! tension is continuous at `l̃ = 1`, its slope is not (0 below, `k_PE / (ε0 (exp(k_PE) - 1))`
//! `F0/L0` above, 0.124 at the defaults). The tendon is rigid and the pennation model is the
//! constant-thickness one of the other rigid-tendon laws (Eq. 1); no states. `E` is
//! `∫ f_mt dL_mt` from slack (`dL_m = cos α dL_mt`).

use super::generic::{ByDuals, Constants, GenericLaw, Input, LawScalar, Tension};
use super::registry::LawEntry;
use super::zajac::{rigid_tendon_fibre_in, RigidTendonFibre};
use super::{MuscleInput, MuscleParameters, ParameterInfo, PerParameter};

/// Exponential shape factor `k_PE`: key `passive_shape_factor`, dimensionless, default 4
/// (OpenSim; Thelen 2003 used 5), bounds [1, 10].
pub const SHAPE_FACTOR: ParameterInfo = ParameterInfo {
    key: "passive_shape_factor",
    unit: "1",
    default: 4.0,
    min: 1.0,
    min_inclusive: true,
    max: 10.0,
};

/// Passive fibre strain at `F0`, `ε0`: key `fibre_strain_at_f0`, dimensionless, default 0.6
/// (Thelen 2003, young adults; 0.5 for older adults), bounds [0.1, 1].
pub const FIBRE_STRAIN: ParameterInfo = ParameterInfo {
    key: "fibre_strain_at_f0",
    unit: "1",
    default: 0.6,
    min: 0.1,
    min_inclusive: true,
    max: 1.0,
};

/// The registry entry of `thelen2003-passive` (its partials by dual numbers: no `by_duals`).
pub const LAW: LawEntry = LawEntry {
    name: "thelen2003-passive",
    description: "Thelen 2003 passive fibre force-length with pennation, rigid tendon",
    parameters: &[SHAPE_FACTOR, FIBRE_STRAIN],
    takes_excitation: false,
    elastic_tendon: false,
    build: |v, params| {
        Box::new(ByDuals(Thelen2003Passive {
            params,
            law: Thelen2003PassiveParameters {
                passive_shape_factor: v[0],
                fibre_strain_at_f0: v[1],
            },
        }))
    },
    by_duals: None,
};

/// Parameters of [`Thelen2003Passive`].
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Thelen2003PassiveParameters {
    /// `k_PE` (dimensionless); default 4, bounds [1, 10] ([`SHAPE_FACTOR`]).
    pub passive_shape_factor: f64,
    /// `ε0` (dimensionless); default 0.6, bounds [0.1, 1] ([`FIBRE_STRAIN`]).
    pub fibre_strain_at_f0: f64,
}

impl Default for Thelen2003PassiveParameters {
    fn default() -> Self {
        Self {
            passive_shape_factor: SHAPE_FACTOR.default,
            fibre_strain_at_f0: FIBRE_STRAIN.default,
        }
    }
}

impl Thelen2003PassiveParameters {
    /// `f̃_PE(l̃)` (in `F0`) at normalised fibre length `x = l̃` in any [`LawScalar`]; zero for
    /// `l̃ <= 1` (decided on the real part).
    pub fn force<D: LawScalar>(&self, x: D) -> D {
        Self::force_with(
            D::from(self.passive_shape_factor),
            D::from(self.fibre_strain_at_f0),
            x,
        )
    }

    /// [`force`](Self::force) with `k_PE` and `ε0` in the scalar too (dual numbers give its
    /// partials with respect to them).
    pub fn force_with<D: LawScalar>(shape_factor: D, fibre_strain_at_f0: D, x: D) -> D {
        if x.re() <= 1.0 {
            return D::zero();
        }
        let k = shape_factor;
        ((x - 1.0) * (k / fibre_strain_at_f0)).exp_m1() / k.exp_m1()
    }

    /// `∫₁^x f̃_PE(s) ds` (closed form, zero for `x <= 1`).
    pub fn integral(&self, x: f64) -> f64 {
        if x <= 1.0 {
            return 0.0;
        }
        let (k, e0) = (self.passive_shape_factor, self.fibre_strain_at_f0);
        let u = k * (x - 1.0) / e0;
        e0 / k * (u.exp_m1() - u) / k.exp_m1()
    }
}

/// Thelen 2003's passive fibre with pennation and a rigid tendon.
#[derive(Debug, Clone, PartialEq)]
pub struct Thelen2003Passive {
    /// The muscle's constants.
    pub params: MuscleParameters,
    /// Law parameters.
    pub law: Thelen2003PassiveParameters,
}

impl GenericLaw for Thelen2003Passive {
    fn kind(&self) -> &'static str {
        LAW.name
    }

    fn parameters(&self) -> &MuscleParameters {
        &self.params
    }

    /// `θ = [k_PE, ε0]`.
    fn law_parameters(&self) -> PerParameter {
        smallvec::smallvec![self.law.passive_shape_factor, self.law.fibre_strain_at_f0]
    }

    /// `F0 f̃_PE(L_m/L0) cos α` while taut, else 0.
    fn tension<D: LawScalar>(
        &self,
        c: &Constants<D>,
        theta: &[D],
        input: &Input<D>,
        _: &[D],
    ) -> Tension<D> {
        match rigid_tendon_fibre_in(c, input.length) {
            Some((lm, cos_a)) => Tension {
                tension: c.max_isometric_force_n
                    * Thelen2003PassiveParameters::force_with(
                        theta[0],
                        theta[1],
                        lm / c.optimal_fibre_length_m,
                    )
                    * cos_a,
                fibre_length: lm,
            },
            None => Tension {
                tension: D::zero(),
                fibre_length: c.thickness(),
            },
        }
    }

    /// `F0 L0 ∫₁^l̃ f̃_PE` (J), zero while slack.
    fn elastic_energy(&self, input: &MuscleInput, _: &[f64]) -> f64 {
        let fibre = RigidTendonFibre::new(&self.params, input.length);
        if !fibre.taut {
            return 0.0;
        }
        let l0 = self.params.optimal_fibre_length_m;
        self.params.max_isometric_force_n * l0 * self.law.integral(fibre.length / l0)
    }
}
