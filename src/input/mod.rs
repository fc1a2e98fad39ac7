//! Data files an experiment reads besides its YAML files (below [`crate::config`], which
//! resolves the paths to them; above nothing but [`crate::error`]).
//!
//! - [`leg_forces`]: a leg-force time table read from CSV (the `leg-forces` drive).

pub mod leg_forces;

pub use leg_forces::LegForceTable;
