//! The end-of-run summary written to `summary.json`.

use serde::Serialize;

/// What a run did and how fast, written once at its end as `summary.json`.
///
/// serde_json writes non-finite floats (NaN, ±inf, e.g. the mass of an unstable run) as
/// `null`, so the file stays valid JSON; readers should accept `null` for any float.
#[derive(Debug, Clone, Serialize)]
pub struct Summary {
    /// Case name (from the scene file).
    pub case: String,
    /// `"ok"`, `"unstable"` when the run stopped on a blow-up, or `"interrupted"` when Ctrl+C
    /// or SIGTERM stopped it.
    pub status: String,
    /// Human-readable detail (why it stopped, or empty).
    pub message: String,
    /// Simulated time reached (s).
    pub sim_time: f64,
    /// Steps taken.
    pub steps: u64,
    /// Wall-clock time of the time loop (s).
    pub wall_time_s: f64,
    /// Fluid particles at the end.
    pub particles_fluid_final: usize,
    /// Particle updates (particles x steps) per wall-clock second.
    pub particle_updates_per_s: f64,
    /// Simulated seconds per wall-clock second.
    pub sim_seconds_per_wall_second: f64,
    /// Fluid mass at the start (kg/m).
    pub mass_initial: f64,
    /// Fluid mass at the end (kg/m).
    pub mass_final: f64,
    /// Mass that entered through inflows (kg/m).
    pub mass_in: f64,
    /// Mass that left through outflows (kg/m).
    pub mass_out: f64,
    /// Mass not accounted for by the flows, as the solver defines it (typically
    /// |final - initial - in + out| / initial).
    pub mass_balance_error: f64,
    /// Fluid particles put back on a wall line over the run, once a step each (the walls'
    /// no-penetration condition); 0 where the dummy particles alone kept the fluid out.
    pub wall_contacts: u64,
    /// Worker threads used.
    pub threads: usize,
    /// Initial particle spacing (m).
    pub dx: f64,
    /// Smoothing length over particle spacing.
    pub h_over_dx: f64,
    /// Numerical speed of sound (m/s).
    pub c0: f64,
}
