//! jetsph: plane jets into water bodies with weakly compressible delta-SPH.
//!
//! Data flows one way: a [`scene::Scene`] (TOML) builds a [`sph::Solver`], whose
//! [`sph::Snapshot`]s feed the [`output`] writers and the diagnostics.

pub mod app;
pub mod backend;
pub mod bench;
pub mod diagnostics;
#[cfg(feature = "gpu")]
pub mod gpu;
#[cfg(feature = "gui")]
pub mod gui;
pub mod headless;
pub mod output;
pub mod render;
pub mod restart;
pub mod run;
pub mod scene;
pub mod sph;
pub mod sweep;
