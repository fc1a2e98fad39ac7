//! reductio: robot-musculoskeletal dynamics of robot-assisted fracture reduction.
//!
//! A 6-DOF Stewart platform holds the distal fragment of a broken femur and moves it along a
//! planned path while the muscles that cross the fracture resist (Li et al. 2015, Bio-Medical
//! Materials and Engineering, doi 10.3233/BME-151324). Layers, dependencies pointing down:
//!
//! - [`error`]: typed errors and exit codes.
//! - [`muscle`]: muscle laws (length and speed in, tension out; no geometry).
//! - [`mechanics`]: poses, Stewart kinematics and Jacobian, muscle paths, Kane terms, inverse
//!   dynamics.
//! - [`dae`]: the generic DAE `M y' = f(t, y)` and its solver back-ends (diffsol, SUNDIALS IDA).
//! - [`path`]: planned reduction paths and velocity profiles.
//! - [`config`]: YAML input files (robot, model, experiment), units converted to SI on load.
//! - [`system`]: the assembled forward-dynamics DAE (Kane + legs + muscles, drive modes).
//! - [`runner`]: runs an experiment and evaluates its checks.
//! - [`output`]: CSV and JSON outputs, written from saved results.
//! - [`osim`]: OpenSim model import (`reductio import-osim`).
//! - [`plots`]: publication figures (Figures 4-7, line charts) from saved CSV files.
//! - [`calibration`]: fits declared muscle-parameter factors to declared targets.
//! - [`report`]: the reproduction report (`paper/README.md`).

pub mod bench;
pub mod calibration;
pub mod cli;
pub mod config;
pub mod dae;
pub mod error;
pub mod mechanics;
pub mod muscle;
pub mod osim;
pub mod output;
pub mod path;
pub mod plots;
pub mod quadrature;
pub mod report;
pub mod runner;
pub mod safety;
pub mod scalar;
pub mod system;
