//! Laws written once, generic over the scalar: their partial derivatives by forward-mode dual
//! numbers ([`ByDuals`]), no derivative written by hand.
//!
//! A law author implements [`GenericLaw`]: the tension and the state residuals as formulas in
//! any [`LawScalar`] (`f64` for values, [`Dual64`] for derivatives), with the muscle's constants
//! `c = [F0, L0, L_ts, α0]` ([`Constants`]), the law's own parameters `θ` (its registry keys, in
//! their order, [`GenericLaw::law_parameters`]), the length and the speed in that scalar too.
//! [`ByDuals`] turns it into a [`MuscleLaw`]: the values by one `f64` evaluation, and every
//! partial by one dual evaluation per direction, seeded `x + ε` on that argument alone,
//!
//! ```text
//!   f(x + ε δx) = f(x) + ε ∂f/∂x δx          (exact: ε² = 0)
//!   evaluate:           ∂f_mt/∂L_mt, ∂f_mt/∂(dL_mt/dt), ∂f_mt/∂x_j       2 + n evaluations
//!   state_jacobian:     ∂g_i/∂L_mt, ∂g_i/∂(dL_mt/dt), ∂g_i/∂x_j           2 + n evaluations
//!   constant_partials:  ∂f_mt/∂c_j, ∂g_i/∂c_j                             4 evaluations
//!   law_partials:       ∂f_mt/∂θ_j, ∂g_i/∂θ_j                             m evaluations
//! ```
//!
//! with `n` the law's state count and `m` its parameter count. A branch in a formula (slack, a clamp) is taken on the real
//! part, so its derivatives are those of the branch taken (one-sided at the switch itself).
//!
//! A law that hand-writes its exact partials (every law shipped before `thelen2003-passive`,
//! for speed) implements [`MuscleLaw`] itself and [`GenericLaw`] as well; its registry entry
//! names the [`ByDuals`] form ([`super::registry::LawEntry::by_duals`]), and a test holds the
//! hand-written partials to the dual ones to round-off. Such a law takes its partials with
//! respect to `θ` from its generic form ([`law_partials_by_duals`]); its own `f64` path is
//! untouched by them.

use super::{
    check_input, ConstantPartials, LawError, LawPartials, MuscleInput, MuscleLaw, MuscleOutput,
    MuscleParameters, PerParameter, PerState, StateInfo, StateJacobian,
};
use num_dual::{Dual64, DualNum};
use std::fmt::Debug;

/// A scalar a generic law is evaluated in: `f64` or a dual number (its real part by
/// [`num_dual::DualStruct::re`]).
pub trait LawScalar: DualNum<Primitive = f64> + Copy {}

impl<D: DualNum<Primitive = f64> + Copy> LawScalar for D {}

/// The muscle's constants in a [`LawScalar`] (seeded to differentiate by them; units as in
/// [`MuscleParameters`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Constants<D> {
    /// Maximum isometric force `F0` (N).
    pub max_isometric_force_n: D,
    /// Optimal fibre length `L0` (m).
    pub optimal_fibre_length_m: D,
    /// Tendon slack length `L_ts` (m).
    pub tendon_slack_length_m: D,
    /// Pennation angle at optimal fibre length `α0` (rad).
    pub pennation_angle_rad: D,
}

impl<D: LawScalar> Constants<D> {
    /// `p`'s constants, with derivative part zero.
    pub fn from_parameters(p: &MuscleParameters) -> Self {
        Self {
            max_isometric_force_n: D::from(p.max_isometric_force_n),
            optimal_fibre_length_m: D::from(p.optimal_fibre_length_m),
            tendon_slack_length_m: D::from(p.tendon_slack_length_m),
            pennation_angle_rad: D::from(p.pennation_angle_rad),
        }
    }

    /// Constant fibre "thickness" `h = L0 sin α0` (m).
    pub fn thickness(&self) -> D {
        self.optimal_fibre_length_m * self.pennation_angle_rad.sin()
    }
}

impl Constants<Dual64> {
    /// `p`'s constants with `ε` on constant `j` of `[F0, L0, L_ts, α0]`
    /// (the order of [`super::CONSTANTS`]).
    pub fn seeded(p: &MuscleParameters, j: usize) -> Self {
        let mut c = Self::from_parameters(p);
        let seed = [
            &mut c.max_isometric_force_n,
            &mut c.optimal_fibre_length_m,
            &mut c.tendon_slack_length_m,
            &mut c.pennation_angle_rad,
        ];
        if let Some(x) = seed.into_iter().nth(j) {
            x.eps = 1.0;
        }
        c
    }
}

/// What a generic law sees: length and speed in its scalar, the excitation as a value (not a
/// differentiation variable).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Input<D> {
    /// Musculotendon length `L_mt` (m).
    pub length: D,
    /// Lengthening speed `dL_mt/dt` (m/s).
    pub speed: D,
    /// Neural excitation `e` (dimensionless), in [0, 1].
    pub excitation: f64,
}

impl<D: LawScalar> Input<D> {
    /// `input` with derivative parts zero.
    pub fn from_input(input: &MuscleInput) -> Self {
        Self {
            length: D::from(input.length),
            speed: D::from(input.speed),
            excitation: input.excitation,
        }
    }
}

/// A generic law's tension and fibre length.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tension<D> {
    /// Tension along the tendon `f_mt` (N), >= 0.
    pub tension: D,
    /// Fibre length `L_m` (m).
    pub fibre_length: D,
}

/// A muscle law as formulas in any [`LawScalar`]; [`ByDuals`] makes it a [`MuscleLaw`] with
/// every partial derivative by dual numbers. See [`MuscleLaw`] for the meaning of each method
/// (the same names; slices of states have length `self.states().len()`).
pub trait GenericLaw: Debug + Send + Sync {
    /// The law's YAML name.
    fn kind(&self) -> &'static str;

    /// The muscle's constants (differentiated by in [`MuscleLaw::constant_partials`]).
    fn parameters(&self) -> &MuscleParameters;

    /// The law's own parameters `θ` (differentiated by in [`MuscleLaw::law_partials`]): one
    /// value per [`super::registry::LawEntry::parameters`] entry, in that order and unit (none
    /// by default). [`tension`](Self::tension) and [`state_residuals`](Self::state_residuals)
    /// read `θ` from their `theta` argument only, never from `self`.
    fn law_parameters(&self) -> PerParameter {
        PerParameter::new()
    }

    /// The law's states, in order (none by default).
    fn states(&self) -> &[StateInfo] {
        &[]
    }

    /// Tension `f_mt` (N) and fibre length `L_m` (m), with the law parameters `theta` (as
    /// [`law_parameters`](Self::law_parameters)).
    fn tension<D: LawScalar>(
        &self,
        c: &Constants<D>,
        theta: &[D],
        input: &Input<D>,
        states: &[D],
    ) -> Tension<D>;

    /// State residuals `g` into `out`, with the law parameters `theta` (none by default).
    fn state_residuals<D: LawScalar>(
        &self,
        _c: &Constants<D>,
        _theta: &[D],
        _input: &Input<D>,
        _states: &[D],
        _out: &mut [D],
    ) {
    }

    /// Consistent initial states (see [`MuscleLaw::initial_states`]); none by default.
    fn initial_states(&self, input: &MuscleInput) -> Result<Vec<f64>, LawError> {
        check_input(self.kind(), input)?;
        Ok(Vec::new())
    }

    /// Stored elastic energy `E` (J), zero at slack.
    fn elastic_energy(&self, input: &MuscleInput, states: &[f64]) -> f64;

    /// Power absorbed by the non-conservative elements `D` (W); zero by default.
    fn dissipated_power(&self, _input: &MuscleInput, _states: &[f64]) -> f64 {
        0.0
    }
}

/// A [`GenericLaw`] as a [`MuscleLaw`], its partials by forward-mode dual numbers (see the
/// module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct ByDuals<L>(pub L);

/// Which argument one dual evaluation differentiates by.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Seed {
    Length,
    Speed,
    State(usize),
}

/// `law`'s parameters `θ` as dual numbers, `ε` on parameter `seed` alone (none for `None`).
fn seeded_law_parameters<L: GenericLaw>(law: &L, seed: Option<usize>) -> Vec<Dual64> {
    law.law_parameters()
        .iter()
        .enumerate()
        .map(|(j, &v)| Dual64::new(v, if Some(j) == seed { 1.0 } else { 0.0 }))
        .collect()
}

impl<L: GenericLaw> ByDuals<L> {
    /// The constants, the law parameters, the input and the states as dual numbers, `ε` on
    /// `seed` alone.
    fn seeded(
        &self,
        input: &MuscleInput,
        states: &[f64],
        seed: Seed,
    ) -> (Constants<Dual64>, Vec<Dual64>, Input<Dual64>, Vec<Dual64>) {
        let mut i = Input::<Dual64>::from_input(input);
        let mut x: Vec<Dual64> = states.iter().map(|&v| Dual64::from_re(v)).collect();
        match seed {
            Seed::Length => i.length.eps = 1.0,
            Seed::Speed => i.speed.eps = 1.0,
            Seed::State(j) => x[j].eps = 1.0,
        }
        (
            Constants::from_parameters(self.0.parameters()),
            seeded_law_parameters(&self.0, None),
            i,
            x,
        )
    }

    /// The seeds of [`MuscleLaw::evaluate`] and [`MuscleLaw::state_jacobian`]: length, speed,
    /// then every state.
    fn seeds(&self) -> impl Iterator<Item = Seed> {
        [Seed::Length, Seed::Speed]
            .into_iter()
            .chain((0..self.0.states().len()).map(Seed::State))
    }
}

/// The `ε` parts of `law`'s residuals at `(c, θ, i, x)`.
fn residual_derivatives<L: GenericLaw>(
    law: &L,
    c: &Constants<Dual64>,
    theta: &[Dual64],
    i: &Input<Dual64>,
    x: &[Dual64],
) -> PerState {
    let mut g = vec![Dual64::from_re(0.0); x.len()];
    law.state_residuals(c, theta, i, x, &mut g);
    g.iter().map(|v| v.eps).collect()
}

/// `∂f_mt/∂c_j` and `∂g_i/∂c_j` of `law`, `c = [F0, L0, L_ts, α0]`, by one dual evaluation of
/// its tension and residuals per constant: [`MuscleLaw::constant_partials`] of [`ByDuals`],
/// and of a hand-written law that has no closed form of its own for them.
pub fn constant_partials_by_duals<L: GenericLaw>(
    law: &L,
    input: &MuscleInput,
    states: &[f64],
) -> ConstantPartials {
    let n = states.len();
    let i = Input::<Dual64>::from_input(input);
    let x: Vec<Dual64> = states.iter().map(|&v| Dual64::from_re(v)).collect();
    let theta = seeded_law_parameters(law, None);
    let mut partials = ConstantPartials {
        tension: [0.0; 4],
        residuals: smallvec::smallvec![[0.0; 4]; n],
    };
    for j in 0..4 {
        let c = Constants::seeded(law.parameters(), j);
        partials.tension[j] = law.tension(&c, &theta, &i, &x).tension.eps;
        for (row, d) in residual_derivatives(law, &c, &theta, &i, &x)
            .into_iter()
            .enumerate()
        {
            partials.residuals[row][j] = d;
        }
    }
    partials
}

/// `∂f_mt/∂θ_j` and `∂g_i/∂θ_j` of `law`, `θ` its own parameters
/// ([`GenericLaw::law_parameters`], registry order), by one dual evaluation of its tension and
/// residuals per parameter, `θ + ε e_j`: [`MuscleLaw::law_partials`] of [`ByDuals`] and of
/// every hand-written law.
pub fn law_partials_by_duals<L: GenericLaw>(
    law: &L,
    input: &MuscleInput,
    states: &[f64],
) -> LawPartials {
    let n = states.len();
    let m = law.law_parameters().len();
    let c = Constants::from_parameters(law.parameters());
    let i = Input::<Dual64>::from_input(input);
    let x: Vec<Dual64> = states.iter().map(|&v| Dual64::from_re(v)).collect();
    let mut partials = LawPartials {
        tension: smallvec::smallvec![0.0; m],
        residuals: smallvec::smallvec![smallvec::smallvec![0.0; m]; n],
    };
    for j in 0..m {
        let theta = seeded_law_parameters(law, Some(j));
        partials.tension[j] = law.tension(&c, &theta, &i, &x).tension.eps;
        for (row, d) in residual_derivatives(law, &c, &theta, &i, &x)
            .into_iter()
            .enumerate()
        {
            partials.residuals[row][j] = d;
        }
    }
    partials
}

impl<L: GenericLaw> MuscleLaw for ByDuals<L> {
    fn kind(&self) -> &'static str {
        self.0.kind()
    }

    fn states(&self) -> &[StateInfo] {
        self.0.states()
    }

    /// The values by one `f64` evaluation, the partials by `2 + n` dual ones.
    fn evaluate(&self, input: &MuscleInput, states: &[f64]) -> MuscleOutput {
        let value = self.0.tension(
            &Constants::from_parameters(self.0.parameters()),
            &self.0.law_parameters(),
            &Input::from_input(input),
            states,
        );
        let mut out = MuscleOutput {
            tension: value.tension,
            fibre_length: value.fibre_length,
            d_tension_d_length: 0.0,
            d_tension_d_speed: 0.0,
            d_tension_d_states: PerState::new(),
        };
        for seed in self.seeds() {
            let (c, theta, i, x) = self.seeded(input, states, seed);
            let d = self.0.tension(&c, &theta, &i, &x).tension.eps;
            match seed {
                Seed::Length => out.d_tension_d_length = d,
                Seed::Speed => out.d_tension_d_speed = d,
                Seed::State(_) => out.d_tension_d_states.push(d),
            }
        }
        out
    }

    fn tension(&self, input: &MuscleInput, states: &[f64]) -> f64 {
        self.0
            .tension(
                &Constants::from_parameters(self.0.parameters()),
                &self.0.law_parameters(),
                &Input::from_input(input),
                states,
            )
            .tension
    }

    fn state_residuals(&self, input: &MuscleInput, states: &[f64], out: &mut [f64]) {
        self.0.state_residuals(
            &Constants::from_parameters(self.0.parameters()),
            &self.0.law_parameters(),
            &Input::from_input(input),
            states,
            out,
        );
    }

    /// One dual evaluation of the residuals per column (length, speed, each state).
    fn state_jacobian(&self, input: &MuscleInput, states: &[f64]) -> StateJacobian {
        let n = states.len();
        let mut j = StateJacobian::zeros(n);
        for seed in self.seeds() {
            let (c, theta, i, x) = self.seeded(input, states, seed);
            let column = residual_derivatives(&self.0, &c, &theta, &i, &x);
            for (row, d) in column.into_iter().enumerate() {
                match seed {
                    Seed::Length => j.d_length[row] = d,
                    Seed::Speed => j.d_speed[row] = d,
                    Seed::State(k) => j.d_states[row][k] = d,
                }
            }
        }
        j
    }

    fn initial_states(&self, input: &MuscleInput) -> Result<Vec<f64>, LawError> {
        self.0.initial_states(input)
    }

    fn elastic_energy(&self, input: &MuscleInput, states: &[f64]) -> f64 {
        self.0.elastic_energy(input, states)
    }

    /// One dual evaluation of tension and residuals per constant `[F0, L0, L_ts, α0]`.
    fn constant_partials(&self, input: &MuscleInput, states: &[f64]) -> Option<ConstantPartials> {
        Some(constant_partials_by_duals(&self.0, input, states))
    }

    /// One dual evaluation of tension and residuals per law parameter.
    fn law_partials(&self, input: &MuscleInput, states: &[f64]) -> Option<LawPartials> {
        Some(law_partials_by_duals(&self.0, input, states))
    }

    fn dissipated_power(&self, input: &MuscleInput, states: &[f64]) -> f64 {
        self.0.dissipated_power(input, states)
    }
}
