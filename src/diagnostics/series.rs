//! The run's global quantities at one instant: one row of the time series.

use serde::Serialize;

use crate::sph::Solver;

/// Global quantities at one instant (a line of `series.csv`).
#[derive(Debug, Clone, Serialize)]
pub struct SeriesRow {
    /// Simulated time (s).
    pub t: f64,
    /// Current time step (s).
    pub dt: f64,
    /// Steps taken so far.
    pub steps: u64,
    /// Number of fluid particles.
    pub n_fluid: usize,
    /// Kinetic energy of the fluid (J per metre of depth in 2D).
    pub kinetic_energy: f64,
    /// Mass that entered through inflows so far (kg/m).
    pub mass_in: f64,
    /// Mass that left through outflows so far (kg/m).
    pub mass_out: f64,
    /// max |rho - rho0| / rho0 over fluid particles (the weak-compressibility check).
    pub max_abs_density_error: f64,
    /// Total fluid mass now (kg/m).
    pub mass_total: f64,
    /// Numerical speed of sound (m/s).
    pub c0: f64,
    /// Largest fluid particle speed (m/s).
    pub max_speed: f64,
    /// Particles created so far (inlet buffers refilled, lanes opened).
    pub created: u64,
    /// Particles deleted so far (past outlets, lost through open sides, lanes closed).
    pub deleted: u64,
    /// Mass that entered through the nozzle so far (kg/m), part of `mass_in`.
    pub mass_jet: f64,
    /// The nozzle's velocity set-point (m/s) and slot centre (m); NaN without a nozzle.
    pub jet_velocity: f64,
    pub jet_position: f64,
    /// Fluid particles put back on a wall line so far, once a step each (the walls'
    /// no-penetration condition): 0 where the dummy particles alone held.
    pub wall_contacts: u64,
}

impl SeriesRow {
    /// The row of `solver`'s current state.
    pub fn of(solver: &Solver) -> Self {
        let tot = solver.totals();
        SeriesRow {
            t: solver.time(),
            dt: solver.dt(),
            steps: solver.steps(),
            n_fluid: tot.n_fluid,
            kinetic_energy: tot.kinetic_energy,
            mass_in: solver.mass_in(),
            mass_out: solver.mass_out(),
            max_abs_density_error: tot.max_abs_density_error,
            mass_total: tot.mass,
            c0: solver.c0(),
            max_speed: tot.max_speed,
            created: solver.created(),
            deleted: solver.deleted(),
            mass_jet: solver.mass_jet(),
            jet_velocity: solver.jet_velocity().unwrap_or(f64::NAN),
            jet_position: solver.jet_position().unwrap_or(f64::NAN),
            wall_contacts: solver.wall_contacts(),
        }
    }
}
