//! Muscle laws: musculotendon length, speed, the law's own states and an excitation in; tension,
//! state residuals, energies and exact partial derivatives out (from dual numbers unless the law
//! writes them by hand, see [`generic`]), with respect to the law's inputs and states, the
//! muscle's constants ([`ConstantPartials`]) and the law's own parameters ([`LawPartials`]). No
//! geometry here.
//!
//! A law sees only the musculotendon length `L_mt` (m), its lengthening speed `dL_mt/dt` (m/s),
//! an excitation `e` in [0, 1] (dimensionless; the model code evaluates excitation time series,
//! see [`excitation`]) and its own states `x` (any number: per-state values are kept in a
//! [`PerState`], inline up to [`INLINE_STATES`]). It is time-independent.
//! The mechanics layer turns the tension into a wrench. Laws are chosen per muscle in the model
//! YAML (`law: zajac-passive`, `law: {kelvin-voigt: {damping_n_s_per_m: 100}}`).
//!
//! The states obey a semi-explicit system with a constant diagonal mass,
//!
//! ```text
//!   m_j dx_j/dt = g_j(L_mt, dL_mt/dt, x, e),    m_j = 1 (differential) or 0 (algebraic)
//!   f_mt        = f(L_mt, dL_mt/dt, x, e) >= 0
//!   dE/dt       = f_mt dL_mt/dt - D              along any solution (energy balance)
//! ```
//!
//! with `E` the stored elastic energy (J) and `D` the power absorbed by the non-conservative
//! elements (W): >= 0 for every passive law; for the active law it is the power absorbed by the
//! contractile element, negative when that element does work on the skeleton.
//!
//! - [`registry`]: every law by its YAML name, with its parameters and constructor.
//! - [`curves`]: normalised force curves with value, derivative and integral.
//! - [`zajac`]: `zajac-passive`, Zajac's passive force with pennation, rigid tendon (Eqs. 1-2).
//! - [`kelvin_voigt`]: `kelvin-voigt`, `zajac-passive` with a parallel fibre damper.
//! - [`elastic_tendon`]: `elastic-tendon`, Thelen 2003 tendon in series, algebraic fibre state.
//! - [`elastic_tendon_damped`]: `elastic-tendon-damped`, Millard 2012 damped equilibrium style.
//! - [`thelen2003`]: `thelen2003-active`, active Hill law with activation dynamics.
//! - [`thelen2003_passive`]: `thelen2003-passive`, Thelen 2003's passive fibre, rigid tendon,
//!   written once generic over the scalar.
//! - [`generic`]: laws written once over any scalar, their partials by dual numbers.
//! - [`excitation`]: constant or piecewise-linear excitation.
//! - [`equilibrium`]: the bracketing root finder behind [`MuscleLaw::initial_states`].

pub mod curves;
pub mod elastic_tendon;
pub mod elastic_tendon_damped;
pub mod equilibrium;
pub mod excitation;
pub mod generic;
pub mod kelvin_voigt;
pub mod registry;
pub mod thelen2003;
pub mod thelen2003_passive;
pub mod zajac;

use std::fmt::Debug;

/// States whose per-state values a [`PerState`] holds without allocating (every law shipped
/// has at most this many; a law with more works unchanged, its partials on the heap).
pub const INLINE_STATES: usize = 2;

/// One value per law state (`∂f_mt/∂x_j`, a row of `∂g/∂x`): inline up to [`INLINE_STATES`].
pub type PerState = smallvec::SmallVec<[f64; INLINE_STATES]>;

/// The Hill-model constants of one muscle (Li et al. 2015, Eq. 1; Delp 1990 values).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct MuscleParameters {
    /// Maximum isometric force `F0` (N), > 0.
    pub max_isometric_force_n: f64,
    /// Optimal fibre length `L0` (m), > 0.
    pub optimal_fibre_length_m: f64,
    /// Tendon slack length `L_ts` (m), >= 0.
    pub tendon_slack_length_m: f64,
    /// Pennation angle at optimal fibre length `α0` (rad), in [0, π/2).
    pub pennation_angle_rad: f64,
}

impl MuscleParameters {
    /// Constant fibre "thickness" `h = L0 sin α0` (m) of the constant-thickness pennation model.
    pub fn thickness(&self) -> f64 {
        self.optimal_fibre_length_m * self.pennation_angle_rad.sin()
    }
}

/// Whether a state has a time derivative in the system (`m_j = 1`) or not (`m_j = 0`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum StateKind {
    /// `dx/dt = g(...)`.
    Differential,
    /// `0 = g(...)`.
    Algebraic,
}

/// Description of one law state.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub struct StateInfo {
    /// Name (`fibre_projection`, `activation`).
    pub name: &'static str,
    /// SI unit (`m`, `1`).
    pub unit: &'static str,
    /// Differential or algebraic.
    pub kind: StateKind,
}

/// What a law sees at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MuscleInput {
    /// Musculotendon length `L_mt` (m).
    pub length: f64,
    /// Lengthening speed `dL_mt/dt` (m/s).
    pub speed: f64,
    /// Neural excitation `e` (dimensionless), in [0, 1]; ignored by passive laws.
    pub excitation: f64,
}

impl MuscleInput {
    /// A relaxed muscle (`e = 0`) at `length` (m) lengthening at `speed` (m/s).
    pub fn passive(length: f64, speed: f64) -> Self {
        Self {
            length,
            speed,
            excitation: 0.0,
        }
    }
}

/// What a law returns at one instant.
#[derive(Debug, Clone, PartialEq)]
pub struct MuscleOutput {
    /// Tension along the tendon `f_mt` (N), >= 0.
    pub tension: f64,
    /// Fibre length `L_m` (m).
    pub fibre_length: f64,
    /// `∂f_mt/∂L_mt` (N/m).
    pub d_tension_d_length: f64,
    /// `∂f_mt/∂(dL_mt/dt)` (N s/m).
    pub d_tension_d_speed: f64,
    /// `∂f_mt/∂x_j` (N per state unit), one entry per state (empty for a law without states).
    pub d_tension_d_states: PerState,
}

/// Exact partial derivatives of the state residuals `g` (row `i`: `g_i`), one row per state.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct StateJacobian {
    /// `∂g_i/∂L_mt`.
    pub d_length: PerState,
    /// `∂g_i/∂(dL_mt/dt)`.
    pub d_speed: PerState,
    /// `∂g_i/∂x_j`, `[i][j]`.
    pub d_states: smallvec::SmallVec<[PerState; INLINE_STATES]>,
}

impl StateJacobian {
    /// All partials zero, for a law with `n` states.
    pub fn zeros(n: usize) -> Self {
        StateJacobian {
            d_length: smallvec::smallvec![0.0; n],
            d_speed: smallvec::smallvec![0.0; n],
            d_states: smallvec::smallvec![smallvec::smallvec![0.0; n]; n],
        }
    }
}

/// Exact partial derivatives with respect to the muscle's constants `c = [F0, L0, L_ts, α0]`
/// (N, m, m, rad; the order of [`CONSTANTS`]) at fixed `L_mt`, `dL_mt/dt`, states and excitation.
///
/// With them and [`MuscleOutput`]'s partials with respect to length, speed and states, the
/// caller chains a parameter derivative exactly; for algebraic states `0 = g(L_mt, x, c)` through
/// the implicit-function theorem, `dx = -(∂g/∂x)⁻¹ (∂g/∂L_mt dL_mt + ∂g/∂(dL_mt/dt) d(dL_mt/dt)
/// + ∂g/∂c dc)`.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ConstantPartials {
    /// `∂f_mt/∂c_j` (N per unit of `c_j`).
    pub tension: [f64; 4],
    /// `∂g_i/∂c_j`, one row per state (empty for a law without states).
    pub residuals: smallvec::SmallVec<[[f64; 4]; INLINE_STATES]>,
}

/// The muscle constants [`ConstantPartials`] differentiates by, in order, with their SI units.
pub const CONSTANTS: [(&str, &str); 4] = [
    ("max_isometric_force", "N"),
    ("optimal_fibre_length", "m"),
    ("tendon_slack_length", "m"),
    ("pennation_angle", "rad"),
];

/// The constants `[F0, L0, L_ts, α0]` of `p` as dual numbers, each seeded along direction `j`
/// (`ε` on constant `j` only): the input of a law's [`MuscleLaw::constant_partials`] by
/// forward-mode automatic differentiation, one evaluation per constant.
pub fn seeded_constants(p: &MuscleParameters, j: usize) -> [num_dual::Dual64; 4] {
    let c = [
        p.max_isometric_force_n,
        p.optimal_fibre_length_m,
        p.tendon_slack_length_m,
        p.pennation_angle_rad,
    ];
    std::array::from_fn(|i| num_dual::Dual64::new(c[i], if i == j { 1.0 } else { 0.0 }))
}

/// Law parameters whose per-parameter values a [`PerParameter`] holds without allocating (every
/// law shipped has at most this many).
pub const INLINE_PARAMETERS: usize = 3;

/// One value per law parameter `θ_j`, in the order of the law's registry entry
/// ([`registry::LawEntry::parameters`], the order of its YAML keys): inline up to
/// [`INLINE_PARAMETERS`].
pub type PerParameter = smallvec::SmallVec<[f64; INLINE_PARAMETERS]>;

/// Exact partial derivatives with respect to the law's own parameters `θ` (the registry's keys,
/// `damping_n_s_per_m`, `tendon_strain_at_f0`, ..., in the order of
/// [`registry::LawEntry::parameters`] and in their registry units) at fixed `L_mt`,
/// `dL_mt/dt`, states, excitation and constants `c`.
///
/// The counterpart of [`ConstantPartials`] for `θ`: the caller chains `δf = ... + ∂f/∂θ δθ` and,
/// for algebraic states, `dx = -(∂g/∂x)⁻¹ (... + ∂g/∂θ δθ)`.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct LawPartials {
    /// `∂f_mt/∂θ_j` (N per unit of `θ_j`), one entry per law parameter.
    pub tension: PerParameter,
    /// `∂g_i/∂θ_j`, `[i][j]`, one row per state (empty for a law without states).
    pub residuals: smallvec::SmallVec<[PerParameter; INLINE_STATES]>,
}

/// Why a law cannot provide initial states.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum LawError {
    /// The input is outside the law's domain (non-finite or negative length, excitation outside
    /// [0, 1]).
    #[error("law '{law}' at L_mt = {length_m} m: {reason}")]
    InvalidInput {
        /// The law's YAML name.
        law: &'static str,
        /// Musculotendon length (m).
        length_m: f64,
        /// What is wrong.
        reason: String,
    },
    /// No state makes the residuals vanish: the bracket search found no sign change.
    #[error("law '{law}': no fibre equilibrium at L_mt = {length_m} m: {reason}")]
    NoEquilibrium {
        /// The law's YAML name.
        law: &'static str,
        /// Musculotendon length (m).
        length_m: f64,
        /// What the search found.
        reason: String,
    },
}

/// A muscle law: tension from length, speed, excitation and the law's own states.
///
/// Required: [`kind`](Self::kind), [`evaluate`](Self::evaluate),
/// [`elastic_energy`](Self::elastic_energy). Laws with states also override
/// [`states`](Self::states), [`state_residuals`](Self::state_residuals),
/// [`state_jacobian`](Self::state_jacobian) and [`initial_states`](Self::initial_states); laws
/// with dissipation override [`dissipated_power`](Self::dissipated_power). Slices of states have
/// length `self.states().len()`.
pub trait MuscleLaw: Debug + Send + Sync {
    /// The law's YAML name (`zajac-passive`, ...).
    fn kind(&self) -> &'static str;

    /// The law's states, in order (none by default).
    fn states(&self) -> &[StateInfo] {
        &[]
    }

    /// Tension, fibre length and exact partial derivatives.
    fn evaluate(&self, input: &MuscleInput, states: &[f64]) -> MuscleOutput;

    /// The tension `f_mt` (N) alone: bit for bit [`evaluate`](Self::evaluate)'s, for callers that
    /// need nothing else (the Monte Carlo patients). A law overrides it where skipping the
    /// partials saves time.
    fn tension(&self, input: &MuscleInput, states: &[f64]) -> f64 {
        self.evaluate(input, states).tension
    }

    /// State residuals `g` into `out` (`out.len() == self.states().len()`); see the module docs.
    fn state_residuals(&self, _input: &MuscleInput, _states: &[f64], _out: &mut [f64]) {}

    /// Exact partial derivatives of [`state_residuals`](Self::state_residuals).
    fn state_jacobian(&self, _input: &MuscleInput, _states: &[f64]) -> StateJacobian {
        StateJacobian::default()
    }

    /// Consistent initial states at the start pose: every algebraic residual zero, and the
    /// differential states at their static equilibrium (see each law), found by bracketing.
    fn initial_states(&self, input: &MuscleInput) -> Result<Vec<f64>, LawError> {
        check_input(self.kind(), input)?;
        Ok(Vec::new())
    }

    /// Stored elastic energy `E` (J), zero at slack.
    fn elastic_energy(&self, input: &MuscleInput, states: &[f64]) -> f64;

    /// Exact partials of the tension and state residuals with respect to the muscle's constants
    /// (see [`ConstantPartials`]); `None` for a law that does not provide them (callers refuse
    /// the derivative rather than approximate it).
    fn constant_partials(&self, _input: &MuscleInput, _states: &[f64]) -> Option<ConstantPartials> {
        None
    }

    /// Exact partials of the tension and state residuals with respect to the law's own
    /// parameters (see [`LawPartials`]); `None` for a law that does not provide them (callers
    /// refuse the derivative rather than approximate it). Every registered law gives them, by
    /// dual numbers through its [`generic::GenericLaw`] formulas
    /// ([`generic::law_partials_by_duals`]).
    fn law_partials(&self, _input: &MuscleInput, _states: &[f64]) -> Option<LawPartials> {
        None
    }

    /// Power absorbed by the non-conservative elements `D` (W); zero by default.
    fn dissipated_power(&self, _input: &MuscleInput, _states: &[f64]) -> f64 {
        0.0
    }
}

/// Check the parts of an input every law needs: finite length >= 0, finite speed, excitation in
/// [0, 1].
pub fn check_input(law: &'static str, input: &MuscleInput) -> Result<(), LawError> {
    let bad = |reason: &str| LawError::InvalidInput {
        law,
        length_m: input.length,
        reason: reason.to_string(),
    };
    if !input.length.is_finite() || input.length < 0.0 {
        return Err(bad("the musculotendon length must be finite and >= 0"));
    }
    if !input.speed.is_finite() {
        return Err(bad("the lengthening speed must be finite"));
    }
    if !(0.0..=1.0).contains(&input.excitation) {
        return Err(bad(&format!(
            "the excitation must be in [0, 1], got {}",
            input.excitation
        )));
    }
    Ok(())
}

/// One law parameter: YAML key, unit, default and bounds (`min < x` or `min <= x`, `x <= max`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ParameterInfo {
    /// YAML key, with its unit suffix where it has one.
    pub key: &'static str,
    /// SI unit (`1` for dimensionless).
    pub unit: &'static str,
    /// Value when the key is left out.
    pub default: f64,
    /// Lower bound.
    pub min: f64,
    /// Whether the lower bound itself is allowed.
    pub min_inclusive: bool,
    /// Upper bound (inclusive).
    pub max: f64,
}

impl ParameterInfo {
    /// Whether `value` is within the bounds.
    pub fn admits(&self, value: f64) -> bool {
        let above = if self.min_inclusive {
            value >= self.min
        } else {
            value > self.min
        };
        above && value <= self.max
    }

    /// The bounds as text, `(0, 1e5]`.
    pub fn bounds(&self) -> String {
        let open = if self.min_inclusive { '[' } else { '(' };
        format!("{open}{}, {}]", self.min, self.max)
    }
}
