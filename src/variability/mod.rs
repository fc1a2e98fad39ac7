//! Patient variability: declared parameter uncertainty, Monte Carlo populations with quantile
//! bands along the path, sharding and exact merging for clusters.
//!
//! - [`study`]: the study file (which experiment, which parameters vary, how, which limits):
//!   muscle constants and load points, fixation, moving body, robot joints, law parameters.
//! - [`distribution`]: normal, log-normal and uniform laws, truncation, Gaussian copulas, and
//!   the seeded per-sample ChaCha8 streams.
//! - [`engine`]: the lean per-patient inverse dynamics along the path.
//! - [`sketch`]: exact mergeable histograms for the bands.
//! - [`montecarlo`]: `reductio montecarlo` (over all cores, in shards) and `reductio merge`.
//! - [`saltelli`], [`sobol`]: Sobol first-order and total indices by Saltelli sampling with
//!   bootstrap intervals, and `reductio sobol`.
//! - [`finalize`], [`figures`]: `summary.json`, `bands.csv`, Figures 4-7 with bands.

pub mod distribution;
pub mod engine;
pub mod figures;
pub mod finalize;
pub mod montecarlo;
pub mod saltelli;
pub mod sketch;
pub mod sobol;
pub mod study;
