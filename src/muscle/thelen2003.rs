//! `thelen2003-active`: an active Hill muscle with first-order activation dynamics and a rigid
//! tendon (Thelen DG, J Biomech Eng 125:70-77, 2003; force-velocity of De Groote F et al., Ann
//! Biomed Eng 44:2922-2936, 2016), for incompletely relaxed patients.
//!
//! ```text
//!   L_m, cos α  from the rigid tendon as in `zajac-passive`;  l̃ = L_m/L0
//!   v_m = dL_m/dt = cos α dL_mt/dt,     ṽ = v_m / (v_max L0)
//!   f_mt = max(0, F0 (a f̃_L(l̃) f̃_V(ṽ) + f̃_pe(l̃)) cos α)   while taut, else 0
//!   da/dt = g = (e - a) / τ(a, e)
//!   τ = τ_act (0.5 + 1.5 a)     if e > a      (Thelen 2003, Eqs. 1-2)
//!     = τ_deact / (0.5 + 1.5 a) otherwise
//!   E = E_zajac(L_mt),     D = (f_mt - f_zajac) dL_mt/dt   (contractile element)
//! ```
//!
//! | symbol | meaning | unit |
//! |---|---|---|
//! | `a` | activation, state, in [0, 1] | 1 |
//! | `e` | excitation (from the model: constant or time series) | 1 |
//! | `τ_act`, `τ_deact` | [`ACTIVATION_TIME`], [`DEACTIVATION_TIME`] | s |
//! | `v_max` | [`MAX_VELOCITY`] | `L0`/s |
//! | `f̃_L` | [`Thelen2003ActiveForceLength`], `γ = 0.45` | 1 |
//! | `f̃_V` | [`DeGroote2016ForceVelocity`] | 1 |
//! | `f̃_pe` | [`ZajacPassiveCurve`] (Eq. 2) | 1 |
//!
//! Choices: the passive curve is Zajac's, so with `a = 0` this law is `zajac-passive` exactly.
//! The tendon is rigid (no fibre state; the fibre velocity follows from `dL_mt/dt`), and the
//! force-velocity curve is De Groote's explicit fit (Thelen's is defined through its inverse).
//! `D` is the power absorbed by the contractile element: negative while the active muscle
//! shortens (it does work). `g` is continuous but only piecewise smooth at `e = a` (Thelen's
//! switch of time constant); its Jacobian there is the `e <= a` branch's. Initial state: the
//! steady state `a = e`.

use super::curves::{
    Curve, DeGroote2016ForceVelocity, Thelen2003ActiveForceLength, ZajacPassiveCurve,
};
use super::generic::{ByDuals, Constants, Input, LawScalar, Tension};
use super::registry::LawEntry;
use super::zajac::{rigid_tendon_fibre_in, ZajacPassive};
use super::{
    check_input, ConstantPartials, LawError, LawPartials, MuscleInput, MuscleLaw, MuscleOutput,
    MuscleParameters, ParameterInfo, PerParameter, StateInfo, StateJacobian, StateKind,
};

/// Activation time constant `τ_act`: key `activation_time_constant_s`, s, default 0.010
/// (Thelen 2003), bounds (0, 1].
pub const ACTIVATION_TIME: ParameterInfo = ParameterInfo {
    key: "activation_time_constant_s",
    unit: "s",
    default: 0.010,
    min: 0.0,
    min_inclusive: false,
    max: 1.0,
};

/// Deactivation time constant `τ_deact`: key `deactivation_time_constant_s`, s, default 0.040
/// (Thelen 2003), bounds (0, 1].
pub const DEACTIVATION_TIME: ParameterInfo = ParameterInfo {
    key: "deactivation_time_constant_s",
    unit: "s",
    default: 0.040,
    min: 0.0,
    min_inclusive: false,
    max: 1.0,
};

/// Maximum contraction velocity `v_max`: key `max_contraction_velocity_l0_per_s`, `L0`/s,
/// default 10 (Thelen 2003), bounds (0, 100].
pub const MAX_VELOCITY: ParameterInfo = ParameterInfo {
    key: "max_contraction_velocity_l0_per_s",
    unit: "L0/s",
    default: 10.0,
    min: 0.0,
    min_inclusive: false,
    max: 100.0,
};

/// The registry entry of `thelen2003-active` (its excitation is written before the parameters).
pub const LAW: LawEntry = LawEntry {
    name: "thelen2003-active",
    description: "active Hill law with activation dynamics (Thelen 2003, De Groote 2016)",
    parameters: &[ACTIVATION_TIME, DEACTIVATION_TIME, MAX_VELOCITY],
    takes_excitation: true,
    elastic_tendon: false,
    build: |v, params| Box::new(Thelen2003Active::from_values(v, params)),
    by_duals: Some(|v, params| Box::new(ByDuals(Thelen2003Active::from_values(v, params)))),
};

const ACTIVATION: StateInfo = StateInfo {
    name: "activation",
    unit: "1",
    kind: StateKind::Differential,
};

/// Parameters of [`Thelen2003Active`] (the excitation belongs to the muscle, not the law).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Thelen2003Parameters {
    /// `τ_act` (s); default 0.010, bounds (0, 1] ([`ACTIVATION_TIME`]).
    pub activation_time_constant_s: f64,
    /// `τ_deact` (s); default 0.040, bounds (0, 1] ([`DEACTIVATION_TIME`]).
    pub deactivation_time_constant_s: f64,
    /// `v_max` (`L0`/s); default 10, bounds (0, 100] ([`MAX_VELOCITY`]).
    pub max_contraction_velocity_l0_per_s: f64,
}

impl Default for Thelen2003Parameters {
    fn default() -> Self {
        Self {
            activation_time_constant_s: ACTIVATION_TIME.default,
            deactivation_time_constant_s: DEACTIVATION_TIME.default,
            max_contraction_velocity_l0_per_s: MAX_VELOCITY.default,
        }
    }
}

/// Active Hill muscle, rigid tendon, Thelen 2003 activation dynamics.
#[derive(Debug, Clone, PartialEq)]
pub struct Thelen2003Active {
    /// The passive part (Eq. 2) and the muscle's constants.
    pub passive: ZajacPassive,
    /// Law parameters.
    pub law: Thelen2003Parameters,
}

impl Thelen2003Active {
    /// The law for a muscle's constants and parameters.
    pub fn new(params: MuscleParameters, law: Thelen2003Parameters) -> Self {
        Self {
            passive: ZajacPassive::new(params),
            law,
        }
    }

    /// The law for the registry's checked values (`[τ_act, τ_deact, v_max]`).
    fn from_values(v: &[f64], params: MuscleParameters) -> Self {
        Self::new(
            params,
            Thelen2003Parameters {
                activation_time_constant_s: v[0],
                deactivation_time_constant_s: v[1],
                max_contraction_velocity_l0_per_s: v[2],
            },
        )
    }
}

impl MuscleLaw for Thelen2003Active {
    fn kind(&self) -> &'static str {
        "thelen2003-active"
    }

    fn states(&self) -> &[StateInfo] {
        &[ACTIVATION]
    }

    fn evaluate(&self, input: &MuscleInput, states: &[f64]) -> MuscleOutput {
        let p = self.passive.params();
        let (f0, l0) = (p.max_isometric_force_n, p.optimal_fibre_length_m);
        let (_, _, fibre) = self.passive.tension_and_slope(input.length);
        let a = states[0];
        let off = MuscleOutput {
            tension: 0.0,
            fibre_length: fibre.length,
            d_tension_d_length: 0.0,
            d_tension_d_speed: 0.0,
            d_tension_d_states: smallvec::smallvec![0.0],
        };
        if !fibre.taut {
            return off;
        }
        let vscale = self.law.max_contraction_velocity_l0_per_s * l0;
        let (fl, fv, fpe) = (
            Thelen2003ActiveForceLength::default(),
            DeGroote2016ForceVelocity,
            ZajacPassiveCurve,
        );
        let x = fibre.length / l0;
        let cos_a = fibre.cos_pennation;
        let v = cos_a * input.speed / vscale;
        let (l_val, l_der) = (fl.value(x), fl.derivative(x));
        let (v_val, v_der) = (fv.value(v), fv.derivative(v));
        let (p_val, p_der) = (fpe.value(x), fpe.derivative(x));
        let shape = a * l_val * v_val + p_val;
        let raw = f0 * shape * cos_a;
        if raw <= 0.0 {
            return off;
        }
        let dx = fibre.d_length / l0;
        let dv = fibre.d_cos_pennation * input.speed / vscale;
        let d_shape = a * l_der * dx * v_val + a * l_val * v_der * dv + p_der * dx;
        let d_states = smallvec::smallvec![f0 * l_val * v_val * cos_a];
        MuscleOutput {
            tension: raw,
            fibre_length: fibre.length,
            d_tension_d_length: f0 * (d_shape * cos_a + shape * fibre.d_cos_pennation),
            d_tension_d_speed: f0 * a * l_val * v_der * cos_a * cos_a / vscale,
            d_tension_d_states: d_states,
        }
    }

    /// `g = (e - a)/τ(a, e)` (1/s).
    fn state_residuals(&self, input: &MuscleInput, states: &[f64], out: &mut [f64]) {
        let (e, a) = (input.excitation, states[0]);
        let k = 0.5 + 1.5 * a;
        out[0] = if e > a {
            (e - a) / (self.law.activation_time_constant_s * k)
        } else {
            (e - a) * k / self.law.deactivation_time_constant_s
        };
    }

    fn state_jacobian(&self, input: &MuscleInput, states: &[f64]) -> StateJacobian {
        let (e, a) = (input.excitation, states[0]);
        let k = 0.5 + 1.5 * a;
        let mut j = StateJacobian::zeros(1);
        j.d_states[0][0] = if e > a {
            (-k - 1.5 * (e - a)) / (self.law.activation_time_constant_s * k * k)
        } else {
            (-k + 1.5 * (e - a)) / self.law.deactivation_time_constant_s
        };
        j
    }

    /// By dual numbers through this law's [`GenericLaw`](super::generic::GenericLaw) formulas.
    fn constant_partials(&self, input: &MuscleInput, states: &[f64]) -> Option<ConstantPartials> {
        Some(super::generic::constant_partials_by_duals(
            self, input, states,
        ))
    }

    /// By dual numbers through this law's [`GenericLaw`](super::generic::GenericLaw) formulas
    /// (`θ = [τ_act, τ_deact, v_max]`: the time constants enter `g`, `v_max` the tension).
    fn law_partials(&self, input: &MuscleInput, states: &[f64]) -> Option<LawPartials> {
        Some(super::generic::law_partials_by_duals(self, input, states))
    }

    /// The steady state `a = e` (exact; `g` vanishes only there).
    fn initial_states(&self, input: &MuscleInput) -> Result<Vec<f64>, LawError> {
        check_input(self.kind(), input)?;
        Ok(vec![input.excitation])
    }

    fn elastic_energy(&self, input: &MuscleInput, states: &[f64]) -> f64 {
        self.passive.elastic_energy(input, states)
    }

    fn dissipated_power(&self, input: &MuscleInput, states: &[f64]) -> f64 {
        let passive = self.passive.tension_and_slope(input.length).0;
        (self.evaluate(input, states).tension - passive) * input.speed
    }
}

/// The formulas of [`Thelen2003Active`] once, for [`ByDuals`] (the reference of its
/// hand-written partials, and of its constant partials).
impl super::generic::GenericLaw for Thelen2003Active {
    fn kind(&self) -> &'static str {
        LAW.name
    }

    fn parameters(&self) -> &MuscleParameters {
        self.passive.params()
    }

    fn states(&self) -> &[StateInfo] {
        &[ACTIVATION]
    }

    /// `θ = [τ_act, τ_deact, v_max]`.
    fn law_parameters(&self) -> PerParameter {
        smallvec::smallvec![
            self.law.activation_time_constant_s,
            self.law.deactivation_time_constant_s,
            self.law.max_contraction_velocity_l0_per_s
        ]
    }

    /// `max(0, F0 (a f̃_L(l̃) f̃_V(ṽ) + f̃_pe(l̃)) cos α)` while taut, else 0.
    fn tension<D: LawScalar>(
        &self,
        c: &Constants<D>,
        theta: &[D],
        input: &Input<D>,
        states: &[D],
    ) -> Tension<D> {
        let Some((lm, cos_a)) = rigid_tendon_fibre_in(c, input.length) else {
            return Tension {
                tension: D::zero(),
                fibre_length: c.thickness(),
            };
        };
        let l0 = c.optimal_fibre_length_m;
        let vscale = l0 * theta[2];
        let x = lm / l0;
        let v = cos_a * input.speed / vscale;
        let shape = states[0]
            * Thelen2003ActiveForceLength::default().value_in(x)
            * DeGroote2016ForceVelocity.value_in(v)
            + ZajacPassiveCurve.value_in(x);
        let raw = c.max_isometric_force_n * shape * cos_a;
        Tension {
            tension: if raw.re() > 0.0 { raw } else { D::zero() },
            fibre_length: lm,
        }
    }

    /// `g = (e - a)/τ(a, e)` (1/s).
    fn state_residuals<D: LawScalar>(
        &self,
        _: &Constants<D>,
        theta: &[D],
        input: &Input<D>,
        states: &[D],
        out: &mut [D],
    ) {
        let a = states[0];
        let k = a * 1.5 + 0.5;
        let e_minus_a = -(a - input.excitation);
        out[0] = if input.excitation > a.re() {
            e_minus_a / (k * theta[0])
        } else {
            e_minus_a * k / theta[1]
        };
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
