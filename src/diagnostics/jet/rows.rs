//! The jet's sections at its stations at one instant: the rows of `jet.csv`.

use serde::Serialize;

use super::{
    Interpolator, Section, ambient_speed, bickley_volume_flux, momentum_flux_particles, section_in_current,
    stations,
};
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
    /// Bickley's volume flux for this section's momentum flux, (36 J nu s)^(1/3), s from the
    /// exit, nu the scheme's viscosity ([`bickley_volume_flux`]; m^2/s): what a laminar jet
    /// carrying J would have drawn in by here.
    pub bickley_volume_flux: f64,
    /// The entrainment velocity, dQ/ds / 2 (the inflow on each side, m/s), Q the sections'
    /// volume flux, differenced between the neighbouring stations (one-sided at the ends).
    pub entrainment_velocity: f64,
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
    let nu = solver.model().viscosity.nu();
    let mut rows: Vec<JetRow> = stations(scene, exit)
        .into_iter()
        .filter_map(|s| {
            let sec = section_in_current(&ip, exit.centre, exit.direction, s, reach, 0.25 * dx, ambient)?;
            let flux = momentum_flux_particles(snap, dx, exit.centre, exit.direction, s, reach, ambient);
            let momentum_flux = flux.unwrap_or(f64::NAN);
            Some(JetRow {
                t: solver.time(),
                section: sec,
                momentum_flux,
                bickley_volume_flux: bickley_volume_flux(momentum_flux, nu, s),
                entrainment_velocity: f64::NAN,
                jet_velocity: solver.jet_velocity().unwrap_or(f64::NAN),
                jet_position: solver.jet_position().unwrap_or(f64::NAN),
            })
        })
        .collect();
    let speeds = entrainment_velocities(
        &rows.iter().map(|r| (r.section.s, r.section.volume_flux)).collect::<Vec<_>>(),
    );
    for (r, ve) in rows.iter_mut().zip(speeds) {
        r.entrainment_velocity = ve;
    }
    rows
}

/// Half the derivative of Q along the axis at each of the points (s, Q) in order: central
/// differences inside, one-sided at the ends (NaN for a single point).
pub fn entrainment_velocities(q: &[(f64, f64)]) -> Vec<f64> {
    let n = q.len();
    (0..n)
        .map(|k| {
            let (a, b) = (k.saturating_sub(1), (k + 1).min(n.saturating_sub(1)));
            if a == b { f64::NAN } else { 0.5 * (q[b].1 - q[a].1) / (q[b].0 - q[a].0) }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Bickley's Q = 3.302 (K nu s)^(1/3) sampled every b: the differences give
    /// dQ/ds / 2 = 0.550 (K nu)^(1/3) s^(-2/3) within 1 % inside (central, second order) and
    /// within 15 % at the ends (one-sided, first order); one point gives none.
    #[test]
    fn entrainment_velocity_of_bickleys_jet() {
        let (k, nu, b) = (2e-4, 1e-4, 0.01);
        let q: Vec<(f64, f64)> =
            (5..=30).map(|i| (i as f64 * b, bickley_volume_flux(k, nu, i as f64 * b))).collect();
        let exact = |s: f64| 0.5 * (36.0 * k * nu).cbrt() / 3.0 * s.powf(-2.0 / 3.0);
        let v = entrainment_velocities(&q);
        for (i, (&(s, _), ve)) in q.iter().zip(&v).enumerate() {
            let tol = if i == 0 || i == q.len() - 1 { 0.15 } else { 0.01 };
            assert!((ve / exact(s) - 1.0).abs() < tol, "at {s}: {ve} vs {}", exact(s));
        }
        assert!(entrainment_velocities(&q[..1])[0].is_nan());
        assert!((bickley_volume_flux(k, nu, 1.0) / (k * nu).cbrt() - 3.3019).abs() < 1e-4);
    }
}
