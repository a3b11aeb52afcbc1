//! The SPH solver: pure physics, no files, threads or windows.

pub mod acoustic;
pub mod damping;
pub mod equations;
pub mod integrator;
pub mod kernel;
pub mod model;
pub mod neighbours;
pub mod open_boundary;
pub mod pairs;
pub mod particles;
pub mod setup;
pub mod snapshot;
pub mod solver;
pub mod walls;

pub use snapshot::{Kind, Snapshot};
pub use solver::{Instability, JetExit, Solver, Totals, Work};
