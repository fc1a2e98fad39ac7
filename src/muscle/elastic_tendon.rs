//! `elastic-tendon`: an elastic Thelen 2003 tendon in series with Zajac's passive fibre, the fibre
//! in quasi-static equilibrium (an algebraic state, index 1). The series geometry
//! ([`SeriesFibre`]) is shared with [`super::elastic_tendon_damped`].
//!
//! ```text
//!   state w = L_m cos α  (fibre length projected on the line of action, m; algebraic)
//!   L_m  = sqrt(w² + h²),  h = L0 sin α0,   cos α = w / L_m      (constant thickness, Eq. 1)
//!   L_t  = L_mt - w,       ε = (L_t - L_ts) / L_ts
//!   f_t(L_t)  = F0 f̃_t(ε)                                       (Thelen 2003 tendon)
//!   F_f(w)    = F0 [f̃_pe(L_m/L0) cos α + η min(w - w_c, 0)/L0]  (Zajac fibre, Eq. 2)
//!   0 = g     = f_t(L_mt - w) - F_f(w)                           (f_t = (f_ce + f_pe) cos α)
//!   f_mt = f_t(L_t),      E = F0 L_ts ∫₀^ε f̃_t + ∫ F_f dw,      D = 0
//! ```
//!
//! | symbol | meaning | unit |
//! |---|---|---|
//! | `ε0` | tendon strain at `F0`, [`TENDON_STRAIN`] (stiffness ∝ 1/ε0) | 1 |
//! | `η` | slack regularisation, [`SLACK_STIFFNESS`] | `F0`/`L0` |
//! | `w_c` | `w` at the Zajac clamp, `sqrt(max((0.22 L0)² - h², 0))` | m |
//!
//! Choices and departures (Thelen DG, J Biomech Eng 125:70-77, 2003; Millard M, Uchida T, Seth
//! A, Delp SL, J Biomech Eng 135:021005, 2013 ("Millard 2012")):
//! - The relaxed patient has `f_ce = 0`; active force is [`super::thelen2003`]'s (rigid tendon).
//! - The fibre curve is Zajac's (as in `zajac-passive`), so as `ε0 → 0` this law converges to
//!   `zajac-passive` at the same `L_mt` (tested).
//! - The state is the fibre's projection `w` rather than `L_m`: `L_m(w)` and `cos α(w)` are
//!   smooth for every real `w`, with no singularity as `α → 90°` (`L_m → h`).
//! - When the whole musculotendon is slack both curves vanish on an interval of `w`, and the
//!   equilibrium would not be unique (`∂g/∂w = 0`). A fibre regularisation `η min(w - w_c, 0)`
//!   (compressive, acting only below the clamp where Zajac's force is zero) picks `w = w_c`. A
//!   taut equilibrium has `F_f = f_t > 0`, hence `w > w_c`, where the term is zero: it never
//!   changes a tension.
//! - Requires `L_ts > 0` (checked when the model is loaded).

use super::curves::{Curve, Thelen2003TendonCurve, ZajacPassiveCurve, ZAJAC_CLAMP};
use super::equilibrium::find_root;
use super::generic::{ByDuals, Constants, Input, LawScalar, Tension};
use super::registry::LawEntry;
use super::zajac::passive_energy;
use super::{
    check_input, seeded_constants, ConstantPartials, LawError, LawPartials, MuscleInput, MuscleLaw,
    MuscleOutput, MuscleParameters, ParameterInfo, PerParameter, StateInfo, StateJacobian,
    StateKind,
};
use crate::scalar::Scalar;
use num_dual::Dual64;

/// Tendon strain at `F0`, `ε0`: key `tendon_strain_at_f0`, dimensionless, default 0.04,
/// bounds (0, 0.2]. Thelen 2003 used 0.033-0.04, Millard 2012 0.049.
pub const TENDON_STRAIN: ParameterInfo = ParameterInfo {
    key: "tendon_strain_at_f0",
    unit: "1",
    default: 0.04,
    min: 0.0,
    min_inclusive: false,
    max: 0.2,
};

/// Slack regularisation stiffness `η` (in `F0` per `L0`), a fixed constant; see the module docs.
pub const SLACK_STIFFNESS: f64 = 1e-3;

/// The registry entry of `elastic-tendon`.
pub const LAW: LawEntry = LawEntry {
    name: "elastic-tendon",
    description: "Thelen 2003 tendon in series with the fibre, algebraic fibre equilibrium",
    parameters: &[TENDON_STRAIN],
    takes_excitation: false,
    elastic_tendon: true,
    build: |v, params| Box::new(ElasticTendon::from_values(v, params)),
    by_duals: Some(|v, params| Box::new(ByDuals(ElasticTendon::from_values(v, params)))),
};

/// The fibre state of both elastic-tendon laws.
pub const FIBRE_STATE: StateInfo = StateInfo {
    name: "fibre_projection",
    unit: "m",
    kind: StateKind::Algebraic,
};

/// Parameters of [`ElasticTendon`].
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct ElasticTendonParameters {
    /// Tendon strain at `F0`, `ε0` (dimensionless); default 0.04, bounds (0, 0.2]
    /// ([`TENDON_STRAIN`]).
    pub tendon_strain_at_f0: f64,
}

impl Default for ElasticTendonParameters {
    fn default() -> Self {
        Self {
            tendon_strain_at_f0: TENDON_STRAIN.default,
        }
    }
}

/// Tendon and fibre forces of a series musculotendon at one `(L_mt, w)`, with derivatives.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SeriesPoint {
    /// Tendon force `f_t` (N).
    pub tendon_force: f64,
    /// `df_t/dL_t` (N/m).
    pub tendon_stiffness: f64,
    /// Fibre force along the line of action `F_f` (N).
    pub fibre_force: f64,
    /// `dF_f/dw` (N/m).
    pub fibre_stiffness: f64,
    /// Fibre length `L_m` (m).
    pub fibre_length: f64,
}

/// The series tendon-fibre geometry and forces shared by the elastic-tendon laws.
#[derive(Debug, Clone, PartialEq)]
pub struct SeriesFibre {
    /// The muscle's constants (`L_ts > 0`).
    pub params: MuscleParameters,
    /// The tendon curve.
    pub tendon: Thelen2003TendonCurve,
}

impl SeriesFibre {
    /// Fibre projection at the Zajac clamp, `w_c` (m).
    pub fn clamp_projection(&self) -> f64 {
        let lc = ZAJAC_CLAMP * self.params.optimal_fibre_length_m;
        let h = self.params.thickness();
        (lc * lc - h * h).max(0.0).sqrt()
    }

    /// The law output at `(L_mt, w)`: the tension is the tendon force, whose partials are the
    /// tendon stiffness (+ for L_mt, - for w).
    pub fn output(&self, length: f64, w: f64) -> MuscleOutput {
        let s = self.at(length, w);
        let d_states = smallvec::smallvec![-s.tendon_stiffness];
        MuscleOutput {
            tension: s.tendon_force,
            fibre_length: s.fibre_length,
            d_tension_d_length: s.tendon_stiffness,
            d_tension_d_speed: 0.0,
            d_tension_d_states: d_states,
        }
    }

    /// Forces and stiffnesses at musculotendon length `length` (m) and projection `w` (m).
    pub fn at(&self, length: f64, w: f64) -> SeriesPoint {
        let p = &self.params;
        let (f0, l0, lts) = (
            p.max_isometric_force_n,
            p.optimal_fibre_length_m,
            p.tendon_slack_length_m,
        );
        let h = p.thickness();
        let strain = (length - w - lts) / lts;
        let lm = (w * w + h * h).sqrt();
        let (cos_a, d_cos) = if lm > 0.0 {
            (w / lm, h * h / (lm * lm * lm))
        } else {
            (0.0, 0.0)
        };
        let curve = ZajacPassiveCurve;
        let x = lm / l0;
        let below = w - self.clamp_projection();
        let (reg, d_reg) = if below < 0.0 {
            (SLACK_STIFFNESS * below / l0, SLACK_STIFFNESS / l0)
        } else {
            (0.0, 0.0)
        };
        SeriesPoint {
            tendon_force: f0 * self.tendon.value(strain),
            tendon_stiffness: f0 * self.tendon.derivative(strain) / lts,
            fibre_force: f0 * (curve.value(x) * cos_a + reg),
            fibre_stiffness: f0
                * (curve.derivative(x) / l0 * cos_a * cos_a + curve.value(x) * d_cos + d_reg),
            fibre_length: lm,
        }
    }

    /// Tendon force `f_t` and fibre force `F_f` (N) at `(L_mt, w)` with the constants
    /// `c = [F0, L0, L_ts, α0]`, the length and `w` in any [`Scalar`] (dual numbers give exact
    /// derivatives with respect to the constants); the same formulas as [`at`](Self::at), the
    /// branches taken on the real parts, the curves through value and exact derivative (tested
    /// equal to [`at`](Self::at)).
    pub fn forces_in<S: Scalar>(&self, c: &[S; 4], length: S, w: S) -> (S, S) {
        let [f0, l0, lts, a0] = *c;
        let strain = (length - w - lts) / lts;
        let tendon = S::chain(
            self.tendon.value(strain.re()),
            &[(self.tendon.derivative(strain.re()), strain)],
        );
        let h = l0 * a0.sin();
        let lm = (w * w + h * h).sqrt();
        let cos_a = if lm.re() > 0.0 { w / lm } else { S::zero() };
        let curve = ZajacPassiveCurve;
        let x = lm / l0;
        let shape = S::chain(curve.value(x.re()), &[(curve.derivative(x.re()), x)]);
        let lc = l0 * S::cst(ZAJAC_CLAMP);
        let wc2 = lc * lc - h * h;
        let wc = if wc2.re() > 0.0 {
            wc2.sqrt()
        } else {
            S::zero()
        };
        let below = w - wc;
        let reg = if below.re() < 0.0 {
            below * S::cst(SLACK_STIFFNESS) / l0
        } else {
            S::zero()
        };
        (f0 * tendon, f0 * (shape * cos_a + reg))
    }

    /// Tendon force `f_t`, fibre force `F_f` (N) and fibre length `L_m` (m) at `(L_mt, w)` in any
    /// [`LawScalar`], the constants and the tendon strain at `F0`, `ε0`, too: the formulas of
    /// [`at`](Self::at) with the curves' [`Curve::value_in`] (no hand-written derivative), for
    /// [`ByDuals`] (`strain_at_f0` is `self.tendon.strain_at_f0` lifted, or seeded).
    pub fn forces_generic<D: LawScalar>(
        &self,
        c: &Constants<D>,
        strain_at_f0: D,
        length: D,
        w: D,
    ) -> (D, D, D) {
        let (f0, l0, lts) = (
            c.max_isometric_force_n,
            c.optimal_fibre_length_m,
            c.tendon_slack_length_m,
        );
        let tendon =
            Thelen2003TendonCurve::value_with_strain_in((length - w - lts) / lts, strain_at_f0);
        let h = c.thickness();
        let lm = (w * w + h * h).sqrt();
        let cos_a = if lm.re() > 0.0 { w / lm } else { D::zero() };
        let lc = l0 * ZAJAC_CLAMP;
        let wc2 = lc * lc - h * h;
        let wc = if wc2.re() > 0.0 {
            wc2.sqrt()
        } else {
            D::zero()
        };
        let below = w - wc;
        let reg = if below.re() < 0.0 {
            below * SLACK_STIFFNESS / l0
        } else {
            D::zero()
        };
        let fibre = f0 * (ZajacPassiveCurve.value_in(lm / l0) * cos_a + reg);
        (f0 * tendon, fibre, lm)
    }

    /// `∂f_t/∂c` and `∂g/∂c` (`g = f_t - F_f`) at `(length, w)`, by one dual evaluation per
    /// constant.
    pub fn constant_partials(&self, length: f64, w: f64) -> ConstantPartials {
        let mut tension = [0.0; 4];
        let mut residual = [0.0; 4];
        for j in 0..4 {
            let c = seeded_constants(&self.params, j);
            let (ft, ff) = self.forces_in(&c, Dual64::from_re(length), Dual64::from_re(w));
            tension[j] = ft.eps;
            residual[j] = ft.eps - ff.eps;
        }
        ConstantPartials {
            tension,
            residuals: smallvec::smallvec![residual],
        }
    }

    /// Stored energy (J) of tendon and fibre at `(length, w)`, zero at slack.
    pub fn energy(&self, length: f64, w: f64) -> f64 {
        let p = &self.params;
        let (f0, l0, lts) = (
            p.max_isometric_force_n,
            p.optimal_fibre_length_m,
            p.tendon_slack_length_m,
        );
        let strain = (length - w - lts) / lts;
        let h = p.thickness();
        let lm = (w * w + h * h).sqrt();
        let below = (w - self.clamp_projection()).min(0.0);
        f0 * lts * self.tendon.integral(strain)
            + passive_energy(p, lm)
            + 0.5 * f0 * SLACK_STIFFNESS * below * below / l0
    }

    /// The static equilibrium `f_t(L_mt - w) = F_f(w)` at `input`, by bracketing.
    pub fn equilibrium(&self, law: &'static str, input: &MuscleInput) -> Result<f64, LawError> {
        check_input(law, input)?;
        let l0 = self.params.optimal_fibre_length_m;
        // Rigid-tendon guess, never below the clamp projection (the slack equilibrium).
        let guess = (input.length - self.params.tendon_slack_length_m).max(self.clamp_projection());
        let g = |w: f64| {
            let s = self.at(input.length, w);
            s.tendon_force - s.fibre_force
        };
        find_root(g, guess, 1e-3 * l0, l0).map_err(|e| LawError::NoEquilibrium {
            law,
            length_m: input.length,
            reason: e.to_string(),
        })
    }
}

/// Elastic tendon, algebraic fibre equilibrium (index 1).
#[derive(Debug, Clone, PartialEq)]
pub struct ElasticTendon {
    /// Geometry and curves.
    pub series: SeriesFibre,
}

impl ElasticTendon {
    /// The law for a muscle's constants (`L_ts > 0`) and tendon parameters.
    pub fn new(params: MuscleParameters, law: ElasticTendonParameters) -> Self {
        Self {
            series: SeriesFibre {
                params,
                tendon: Thelen2003TendonCurve {
                    strain_at_f0: law.tendon_strain_at_f0,
                },
            },
        }
    }

    /// The law for the registry's checked values (`[ε0]`).
    fn from_values(v: &[f64], params: MuscleParameters) -> Self {
        Self::new(
            params,
            ElasticTendonParameters {
                tendon_strain_at_f0: v[0],
            },
        )
    }
}

impl MuscleLaw for ElasticTendon {
    fn kind(&self) -> &'static str {
        "elastic-tendon"
    }

    fn states(&self) -> &[StateInfo] {
        &[FIBRE_STATE]
    }

    fn evaluate(&self, input: &MuscleInput, states: &[f64]) -> MuscleOutput {
        self.series.output(input.length, states[0])
    }

    /// `g = f_t(L_mt - w) - F_f(w)` (N).
    fn state_residuals(&self, input: &MuscleInput, states: &[f64], out: &mut [f64]) {
        let s = self.series.at(input.length, states[0]);
        out[0] = s.tendon_force - s.fibre_force;
    }

    fn state_jacobian(&self, input: &MuscleInput, states: &[f64]) -> StateJacobian {
        let s = self.series.at(input.length, states[0]);
        let mut j = StateJacobian::zeros(1);
        j.d_length[0] = s.tendon_stiffness;
        j.d_states[0][0] = -s.tendon_stiffness - s.fibre_stiffness;
        j
    }

    /// The equilibrium `w` (exists for every finite `L_mt >= 0`: `g(0) >= 0 >= g(L_mt)` up to
    /// the regularisation; found by bracketing).
    fn initial_states(&self, input: &MuscleInput) -> Result<Vec<f64>, LawError> {
        Ok(vec![self.series.equilibrium(self.kind(), input)?])
    }

    fn constant_partials(&self, input: &MuscleInput, states: &[f64]) -> Option<ConstantPartials> {
        Some(self.series.constant_partials(input.length, states[0]))
    }

    /// `∂f_t/∂ε0` and `∂g/∂ε0` by dual numbers through this law's
    /// [`GenericLaw`](super::generic::GenericLaw) formulas.
    fn law_partials(&self, input: &MuscleInput, states: &[f64]) -> Option<LawPartials> {
        Some(super::generic::law_partials_by_duals(self, input, states))
    }

    fn elastic_energy(&self, input: &MuscleInput, states: &[f64]) -> f64 {
        self.series.energy(input.length, states[0])
    }
}

/// The formulas of [`ElasticTendon`] once, for [`ByDuals`] (the reference of its hand-written
/// partials).
impl super::generic::GenericLaw for ElasticTendon {
    fn kind(&self) -> &'static str {
        LAW.name
    }

    fn parameters(&self) -> &MuscleParameters {
        &self.series.params
    }

    fn states(&self) -> &[StateInfo] {
        &[FIBRE_STATE]
    }

    /// `θ = [ε0]`.
    fn law_parameters(&self) -> PerParameter {
        smallvec::smallvec![self.series.tendon.strain_at_f0]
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

    /// `g = f_t(L_mt - w) - F_f(w)` (N).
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
        out[0] = tendon - fibre;
    }

    fn initial_states(&self, input: &MuscleInput) -> Result<Vec<f64>, LawError> {
        MuscleLaw::initial_states(self, input)
    }

    fn elastic_energy(&self, input: &MuscleInput, states: &[f64]) -> f64 {
        MuscleLaw::elastic_energy(self, input, states)
    }
}
