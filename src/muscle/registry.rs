//! The muscle-law registry: every law the model files can name, in one list ([`LAWS`]).
//!
//! A law is one file in this folder. Besides its [`MuscleLaw`] implementation it declares one
//! [`LawEntry`]: its YAML name, a one-line description, its parameters (each a
//! [`ParameterInfo`] with key, unit, default and bounds), whether it needs an elastic tendon
//! (`tendon_slack_length_mm > 0`) or takes an excitation, and a constructor from the checked
//! parameter values. A law written once as a [`super::generic::GenericLaw`] gets every partial
//! derivative from dual numbers ([`super::generic::ByDuals`]); a law that hand-writes them also
//! names its dual-number form ([`LawEntry::by_duals`]), and a test holds the two to round-off.
//! `elastic-tendon-damped` and `thelen2003-active` hand-write the partials by length, speed and
//! state, and take their constant partials from their dual-number form
//! ([`super::generic::constant_partials_by_duals`]). Every law takes its partials with respect
//! to its own parameters (the keys below, [`super::MuscleLaw::law_partials`]) from its
//! dual-number form ([`super::generic::law_partials_by_duals`]); a hand-written law's `f64`
//! values do not go through it.
//! The model loader ([`crate::config::model`]) reads, checks, writes back and builds every law
//! through its entry alone, so adding a law is its file plus one line in [`LAWS`] (and `pub mod`
//! in [`crate::muscle`]).
//!
//! | YAML | law | parameters (unit, default, bounds) | partials |
//! |---|---|---|---|
//! | `zajac-passive` | [`super::zajac::ZajacPassive`] | none | hand-written, checked against dual numbers |
//! | `kelvin-voigt` | [`super::kelvin_voigt::ZajacKelvinVoigt`] | `damping_n_s_per_m` (N s/m, 100, [0, 1e5]) | hand-written, checked against dual numbers |
//! | `elastic-tendon` | [`super::elastic_tendon::ElasticTendon`] | `tendon_strain_at_f0` (1, 0.04, (0, 0.2]) | hand-written, checked against dual numbers |
//! | `elastic-tendon-damped` | [`super::elastic_tendon_damped::ElasticTendonDamped`] | `tendon_strain_at_f0`; `fibre_damping` (1, 0.1, (0, 10]); `max_contraction_velocity_l0_per_s` (L0/s, 10, (0, 100]) | hand-written, checked against dual numbers |
//! | `thelen2003-active` | [`super::thelen2003::Thelen2003Active`] | `excitation` (1, 0, [0, 1]: a number or a list of `[t_s, e]` points, piecewise linear); `activation_time_constant_s` (s, 0.010, (0, 1]); `deactivation_time_constant_s` (s, 0.040, (0, 1]); `max_contraction_velocity_l0_per_s` (L0/s, 10, (0, 100]) | hand-written, checked against dual numbers |
//! | `thelen2003-passive` | [`super::thelen2003_passive::Thelen2003Passive`] | `passive_shape_factor` (1, 4, [1, 10]); `fibre_strain_at_f0` (1, 0.6, [0.1, 1]) | dual numbers |
//!
//! The table is documentation; [`LAWS`] is the truth (a test checks that the two agree).

use super::{MuscleLaw, MuscleParameters, ParameterInfo};

/// A law's constructor: the muscle's constants and the checked parameter values (one per
/// [`LawEntry::parameters`] entry, in their unit) to the law.
pub type LawConstructor = fn(&[f64], MuscleParameters) -> Box<dyn MuscleLaw>;

/// One registered law.
#[derive(Debug)]
pub struct LawEntry {
    /// YAML name (`zajac-passive`), also [`MuscleLaw::kind`] of the laws it builds.
    pub name: &'static str,
    /// One line: what the law is, and its source.
    pub description: &'static str,
    /// The parameters, in the order [`build`](Self::build) takes their values (and
    /// `resolved.json` and written model files list them).
    pub parameters: &'static [ParameterInfo],
    /// Whether the law takes an `excitation` (a number in [0, 1] or `[t_s, e]` points); it is
    /// written before the parameters.
    pub takes_excitation: bool,
    /// Whether the law has an elastic tendon, and so needs `tendon_slack_length_mm > 0`.
    pub elastic_tendon: bool,
    /// The law for a muscle's constants and checked parameter values (one per
    /// [`parameters`](Self::parameters) entry, in their unit).
    pub build: LawConstructor,
    /// When [`build`](Self::build)'s law hand-writes its partial derivatives: the same law with
    /// every partial by dual numbers ([`super::generic::ByDuals`] of its
    /// [`super::generic::GenericLaw`] form), the reference a test holds the hand-written ones to.
    /// `None` when `build` already gives the [`super::generic::ByDuals`] form.
    pub by_duals: Option<LawConstructor>,
}

/// Every law, one line each.
pub const LAWS: &[&LawEntry] = &[
    &super::zajac::LAW,
    &super::kelvin_voigt::LAW,
    &super::elastic_tendon::LAW,
    &super::elastic_tendon_damped::LAW,
    &super::thelen2003::LAW,
    &super::thelen2003_passive::LAW,
];

/// The law named `name`, if registered.
pub fn find(name: &str) -> Option<&'static LawEntry> {
    LAWS.iter().copied().find(|l| l.name == name)
}

/// The registered names, in registry order, for messages.
pub fn names() -> Vec<&'static str> {
    LAWS.iter().map(|l| l.name).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_entry_builds_the_law_it_names_with_its_defaults() {
        let params = MuscleParameters {
            max_isometric_force_n: 500.0,
            optimal_fibre_length_m: 0.1,
            tendon_slack_length_m: 0.2,
            pennation_angle_rad: 0.1,
        };
        for entry in LAWS {
            let defaults: Vec<f64> = entry.parameters.iter().map(|p| p.default).collect();
            assert!(entry.parameters.iter().all(|p| p.admits(p.default)));
            assert_eq!((entry.build)(&defaults, params).kind(), entry.name);
            assert_eq!(find(entry.name).map(|e| e.name), Some(entry.name));
        }
        let mut names = names();
        names.dedup();
        assert_eq!(names.len(), LAWS.len(), "names are unique");
    }

    #[test]
    fn the_documented_table_lists_every_law_and_parameter() {
        let docs = include_str!("registry.rs");
        for entry in LAWS {
            let row = docs
                .lines()
                .find(|l| l.starts_with(&format!("//! | `{}` |", entry.name)))
                .unwrap_or_else(|| panic!("no table row for {}", entry.name));
            for p in entry.parameters {
                assert!(
                    row.contains(p.key),
                    "{}: {} undocumented",
                    entry.name,
                    p.key
                );
            }
            let partials = if entry.by_duals.is_some() {
                "| hand-written, checked against dual numbers |"
            } else {
                "| dual numbers |"
            };
            assert!(row.ends_with(partials), "{}: partials column", entry.name);
        }
    }
}
