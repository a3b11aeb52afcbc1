//! Jet diagnostics: cross-sections by SPH interpolation on probe lines across the axis, the
//! momentum flux, power-law fits and the laminar similarity laws they are compared with.

mod axis;
mod fits;
mod flux;
mod measures;
mod rows;
mod section;
mod theory;

pub use super::interpolate::{Interpolator, Sample};
pub use axis::{ambient_speed, stations};
pub use fits::{PowerLaw, fit_power_laws};
pub use flux::{flow_force_particles, momentum_flux, momentum_flux_particles, nozzle_momentum_flux};
pub use measures::{JetMeasures, MEASURES, MeasureDef, PENETRATION_FRACTION, STATIONS_B, penetration};
pub use rows::{JetRow, rows};
pub use section::{MeanProfiles, Section, section, section_in_current, volume_flux};
pub use theory::{
    WALL_JET_MOMENTUM_DECAY, bickley, bickley_volume_flux, wall_jet_local_exponents, wall_jet_momentum_ratio,
};
