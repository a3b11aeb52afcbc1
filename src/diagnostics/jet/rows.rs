//! The jet's sections at its stations at one instant: the rows of `jet.csv`.

use serde::Serialize;

use super::{Interpolator, Section, ambient_speed, momentum_flux_particles, section_in_current, stations};
use crate::scene::Scene;
use crate::sph::{JetExit, Snapshot, Solver};

/// One cross-section of the jet at one instant.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct JetRow {
    /// Simulated time (s).
    pub t: f64,
    /// The section at distance `section.s` from the nozzle's exit along its axis.
    pub section: Section,
    /// Kinematic momentum flux, integral of u_s (u_s - Ua) across the jet (m^3/s^2).
    pub momentum_flux: f64,
    /// The nozzle's set-points then.
    pub jet_velocity: f64,
    pub jet_position: f64,
}

/// The jet's sections at its stations (one b apart) in `snap`, the solver's current state:
/// probe lines reaching 10 b to each side, sampled every dx / 4, in the scene's ambient current.
pub fn rows(scene: &Scene, solver: &Solver, snap: &Snapshot, exit: &JetExit) -> Vec<JetRow> {
    let ip = Interpolator::new(snap, solver.h());
    let dx = scene.resolution.dx;
    let ambient = ambient_speed(scene);
    let reach = 10.0 * exit.width;
    stations(scene, exit)
        .into_iter()
        .filter_map(|s| {
            let sec = section_in_current(&ip, exit.centre, exit.direction, s, reach, 0.25 * dx, ambient)?;
            let flux = momentum_flux_particles(snap, dx, exit.centre, exit.direction, s, reach, ambient);
            Some(JetRow {
                t: solver.time(),
                section: sec,
                momentum_flux: flux.unwrap_or(f64::NAN),
                jet_velocity: solver.jet_velocity().unwrap_or(f64::NAN),
                jet_position: solver.jet_position().unwrap_or(f64::NAN),
            })
        })
        .collect()
}
