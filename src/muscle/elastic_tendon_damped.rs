//! `elastic-tendon-damped`: elastic Thelen 2003 tendon in series with Zajac's passive fibre and a
//! parallel fibre damper, in the style of Millard 2012's damped equilibrium model (Millard M,
//! Uchida T, Seth A, Delp SL, J Biomech Eng 135:021005, 2013). The fibre state is differential;
//! with a stiff tendon and a small damping this is a stiff ODE.
//!
//! ```text
//!   state w = L_m cos α  (m; differential), geometry and F_f as in `elastic-tendon`
//!   f_t(L_mt - w) = F_f(w) + c dw/dt,      c = β F0 / (v_max L0)   [N s/m]
//!   dw/dt = g = (f_t(L_mt - w) - F_f(w)) / c
//!   f_mt = f_t(L_t),    E = as in `elastic-tendon`,    D = c (dw/dt)² >= 0
//! ```
//!
//! | symbol | meaning | unit |
//! |---|---|---|
//! | `β` | fibre damping, [`DAMPING`] (Millard 2012: 0.1) | 1 |
//! | `v_max` | maximum contraction velocity, [`MAX_VELOCITY`] | `L0`/s |
//! | `ε0` | tendon strain at `F0`, [`super::elastic_tendon::TENDON_STRAIN`] | 1 |
//!
//! Departure from Millard 2012 (damper `β F0 v_m/(L0 v_max)` along the fibre, projected with
//! `cos α`): here the damper acts on the projection `w`, `f_t = F_f + c dw/dt`. Millard's form,
//! solved for `v_m`, divides by `cos² α` and is singular as `α → 90°`; this one is smooth for all
//! `w`, and the two agree to the factor `cos² α` (0.85 at 23°). The relaxed patient has
//! `f_ce = 0`. Initial state: the static equilibrium (`dw/dt = 0`), the `elastic-tendon`
//! equilibrium, found by bracketing.

use super::curves::Thelen2003TendonCurve;
use super::elastic_tendon::{SeriesFibre, FIBRE_STATE, TENDON_STRAIN};
use super::generic::{ByDuals, Constants, Input, LawScalar, Tension};
use super::registry::LawEntry;
use super::{
    ConstantPartials, LawError, LawPartials, MuscleInput, MuscleLaw, MuscleOutput,
    MuscleParameters, ParameterInfo, PerParameter, StateInfo, StateJacobian, StateKind,
};

/// Fibre damping `β`: key `fibre_damping`, dimensionless, default 0.1 (Millard 2012), bounds
/// (0, 10].
pub const DAMPING: ParameterInfo = ParameterInfo {
    key: "fibre_damping",
    unit: "1",
    default: 0.1,
    min: 0.0,
    min_inclusive: false,
    max: 10.0,
};

/// Maximum contraction velocity `v_max`: key `max_contraction_velocity_l0_per_s`, `L0`/s,
/// default 10, bounds (0, 100].
pub const MAX_VELOCITY: ParameterInfo = ParameterInfo {
    key: "max_contraction_velocity_l0_per_s",
    unit: "L0/s",
    default: 10.0,
    min: 0.0,
    min_inclusive: false,
    max: 100.0,
};

/// The registry entry of `elastic-tendon-damped`.
pub const LAW: LawEntry = LawEntry {
    name: "elastic-tendon-damped",
    description: "damped fibre equilibrium after Millard 2012, differential fibre state",
    parameters: &[TENDON_STRAIN, DAMPING, MAX_VELOCITY],
    takes_excitation: false,
    elastic_tendon: true,
    build: |v, params| Box::new(ElasticTendonDamped::from_values(v, params)),
    by_duals: Some(|v, params| Box::new(ByDuals(ElasticTendonDamped::from_values(v, params)))),
};

const DIFFERENTIAL_FIBRE: StateInfo = StateInfo {
    kind: StateKind::Differential,
    ..FIBRE_STATE
};

/// Parameters of [`ElasticTendonDamped`].
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct ElasticTendonDampedParameters {
    /// Tendon strain at `F0`, `ε0` (dimensionless); default 0.04, bounds (0, 0.2]
    /// ([`TENDON_STRAIN`]).
    pub tendon_strain_at_f0: f64,
    /// Fibre damping `β` (dimensionless); default 0.1, bounds (0, 10] ([`DAMPING`]).
    pub fibre_damping: f64,
    /// Maximum contraction velocity `v_max` (`L0`/s); default 10, bounds (0, 100]
    /// ([`MAX_VELOCITY`]).
    pub max_contraction_velocity_l0_per_s: f64,
}

impl Default for ElasticTendonDampedParameters {
    fn default() -> Self {
        Self {
            tendon_strain_at_f0: TENDON_STRAIN.default,
            fibre_damping: DAMPING.default,
            max_contraction_velocity_l0_per_s: MAX_VELOCITY.default,
        }
    }
}

/// Elastic tendon with a damped fibre: `dw/dt = (f_t - F_f)/c`.
#[derive(Debug, Clone, PartialEq)]
pub struct ElasticTendonDamped {
    /// Geometry and curves.
    pub series: SeriesFibre,
    /// Damping coefficient `c = β F0 / (v_max L0)` (N s/m).
    pub damping_n_s_per_m: f64,
    /// The law parameters `c` is made of.
    pub law: ElasticTendonDampedParameters,
}

impl ElasticTendonDamped {
    /// The law for a muscle's constants (`L_ts > 0`) and parameters.
    pub fn new(params: MuscleParameters, law: ElasticTendonDampedParameters) -> Self {
        let damping_n_s_per_m = law.fibre_damping * params.max_isometric_force_n
            / (law.max_contraction_velocity_l0_per_s * params.optimal_fibre_length_m);
        Self {
            series: SeriesFibre {
                params,
                tendon: Thelen2003TendonCurve {
                    strain_at_f0: law.tendon_strain_at_f0,
                },
            },
            damping_n_s_per_m,
            law,
        }
    }

    /// The law for the registry's checked values (`[ε0, β, v_max]`).
    fn from_values(v: &[f64], params: MuscleParameters) -> Self {
        Self::new(
            params,
            ElasticTendonDampedParameters {
                tendon_strain_at_f0: v[0],
                fibre_damping: v[1],
                max_contraction_velocity_l0_per_s: v[2],
            },
        )
    }

    /// `dw/dt` (m/s) at `(L_mt, w)`.
    fn fibre_speed(&self, length: f64, w: f64) -> f64 {
        let s = self.series.at(length, w);
        (s.tendon_force - s.fibre_force) / self.damping_n_s_per_m
    }
}

impl MuscleLaw for ElasticTendonDamped {
    fn kind(&self) -> &'static str {
        "elastic-tendon-damped"
    }

    fn states(&self) -> &[StateInfo] {
        &[DIFFERENTIAL_FIBRE]
    }

    fn evaluate(&self, input: &MuscleInput, states: &[f64]) -> MuscleOutput {
        self.series.output(input.length, states[0])
    }

    /// `g = dw/dt = (f_t(L_mt - w) - F_f(w)) / c` (m/s).
    fn state_residuals(&self, input: &MuscleInput, states: &[f64], out: &mut [f64]) {
        out[0] = self.fibre_speed(input.length, states[0]);
    }

    fn state_jacobian(&self, input: &MuscleInput, states: &[f64]) -> StateJacobian {
        let s = self.series.at(input.length, states[0]);
        let c = self.damping_n_s_per_m;
        let mut j = StateJacobian::zeros(1);
        j.d_length[0] = s.tendon_stiffness / c;
        j.d_states[0][0] = -(s.tendon_stiffness + s.fibre_stiffness) / c;
        j
    }

    /// By dual numbers through this law's [`GenericLaw`](super::generic::GenericLaw) formulas
    /// (the damping `c = β F0 / (v_max L0)` depends on `F0` and `L0`).
    fn constant_partials(&self, input: &MuscleInput, states: &[f64]) -> Option<ConstantPartials> {
        Some(super::generic::constant_partials_by_duals(
            self, input, states,
        ))
    }

    /// By dual numbers through this law's [`GenericLaw`](super::generic::GenericLaw) formulas
    /// (`θ = [ε0, β, v_max]`; `β` and `v_max` enter `g` through `c` only).
    fn law_partials(&self, input: &MuscleInput, states: &[f64]) -> Option<LawPartials> {
        Some(super::generic::law_partials_by_duals(self, input, states))
    }

    fn initial_states(&self, input: &MuscleInput) -> Result<Vec<f64>, LawError> {
        Ok(vec![self.series.equilibrium(self.kind(), input)?])
    }

    fn elastic_energy(&self, input: &MuscleInput, states: &[f64]) -> f64 {
        self.series.energy(input.length, states[0])
    }

    /// `D = c (dw/dt)²` (W).
    fn dissipated_power(&self, input: &MuscleInput, states: &[f64]) -> f64 {
        let v = self.fibre_speed(input.length, states[0]);
        self.damping_n_s_per_m * v * v
    }
}

/// The formulas of [`ElasticTendonDamped`] once, for [`ByDuals`] (the reference of its
/// hand-written partials, and of its constant partials).
impl super::generic::GenericLaw for ElasticTendonDamped {
    fn kind(&self) -> &'static str {
        LAW.name
    }

    fn parameters(&self) -> &MuscleParameters {
        &self.series.params
    }

    fn states(&self) -> &[StateInfo] {
        &[DIFFERENTIAL_FIBRE]
    }

    /// `θ = [ε0, β, v_max]`.
    fn law_parameters(&self) -> PerParameter {
        smallvec::smallvec![
            self.law.tendon_strain_at_f0,
            self.law.fibre_damping,
            self.law.max_contraction_velocity_l0_per_s
        ]
    }

    /// `f_mt = f_t(L_mt - w)`.
    fn tension<D: LawScalar>(
        &self,
        c: &Constants<D>,
        theta: &[D],
        input: &Input<D>,
        states: &[D],
    ) -> Tension<D> {
        let (tendon, _, lm) = self
            .series
            .forces_generic(c, theta[0], input.length, states[0]);
        Tension {
            tension: tendon,
            fibre_length: lm,
        }
    }

    /// `g = (f_t(L_mt - w) - F_f(w)) / c`, `c = β F0 / (v_max L0)` (m/s).
    fn state_residuals<D: LawScalar>(
        &self,
        c: &Constants<D>,
        theta: &[D],
        input: &Input<D>,
        states: &[D],
        out: &mut [D],
    ) {
        let (tendon, fibre, _) = self
            .series
            .forces_generic(c, theta[0], input.length, states[0]);
        let damping = c.max_isometric_force_n * theta[1] / (c.optimal_fibre_length_m * theta[2]);
        out[0] = (tendon - fibre) / damping;
    }

    fn initial_states(&self, input: &MuscleInput) -> Result<Vec<f64>, LawError> {
        MuscleLaw::initial_states(self, input)
    }

    fn elastic_energy(&self, input: &MuscleInput, states: &[f64]) -> f64 {
        MuscleLaw::elastic_energy(self, input, states)
    }

    fn dissipated_power(&self, input: &MuscleInput, states: &[f64]) -> f64 {
        MuscleLaw::dissipated_power(self, input, states)
    }
}
