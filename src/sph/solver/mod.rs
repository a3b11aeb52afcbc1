//! One simulation: the particles, the neighbour grid and the scratch buffers of the scheme,
//! stepped by [`Solver::step`]: neighbours -> sums -> integrate -> stability checks.
//!
//! build.rs constructs it, step.rs steps it, nozzle.rs holds the jet's controls and
//! schedule, checks.rs the stability checks.

mod build;
mod checks;
mod dual;
mod external;
mod nozzle;
mod step;

use rayon::prelude::*;

use super::integrator::State;
use super::model::Model;
use super::neighbours::CellGrid;
use super::open_boundary;
use super::particles::{Particles, PermuteScratch};
use super::snapshot::{Kind, Snapshot};
use crate::scene::{Block, Integrator, Side};

pub use checks::{Instability, MAX_DENSITY_ERROR, MIN_FLUID_SHARE};
pub use external::{ExternalSetup, ExternalState, ExternalStep};

/// Totals over the fluid, for series.csv and the summary.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Copy, PartialEq, Default)]
pub struct Totals {
    pub n_fluid: usize,
    pub mass: f64,
    pub kinetic_energy: f64,
    pub max_speed: f64,
    pub max_abs_density_error: f64,
}

/// Counters of the work done, for throughput figures.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Copy, PartialEq, Default)]
pub struct Work {
    /// Fluid particles times right-hand-side evaluations (a Verlet step is one: one momentum
    /// and one continuity sum; so is each acoustic sub-step of dual-criteria stepping).
    pub particle_updates: u64,
    pub rhs_evaluations: u64,
    /// Seconds spent by stage: the neighbour search (sort and lists), pass 1 (density
    /// gradients and the walls' extrapolation), pass 2 (momentum and continuity sums),
    /// particle shifting, the integrator's updates, the open boundaries (buffers, exchange,
    /// lanes, background balance) and the checks (stability, walls' hold, counts).
    pub time_neighbours: f64,
    pub time_pass1: f64,
    pub time_pass2: f64,
    pub time_shifting: f64,
    pub time_integrate: f64,
    pub time_boundaries: f64,
    pub time_checks: f64,
}

impl Work {
    /// Seconds in all stages.
    pub fn total_time(&self) -> f64 {
        self.time_neighbours
            + self.time_pass1
            + self.time_pass2
            + self.time_shifting
            + self.time_integrate
            + self.time_boundaries
            + self.time_checks
    }

    /// The work done since `earlier`.
    pub fn since(&self, earlier: &Work) -> Work {
        Work {
            particle_updates: self.particle_updates - earlier.particle_updates,
            rhs_evaluations: self.rhs_evaluations - earlier.rhs_evaluations,
            time_neighbours: self.time_neighbours - earlier.time_neighbours,
            time_pass1: self.time_pass1 - earlier.time_pass1,
            time_pass2: self.time_pass2 - earlier.time_pass2,
            time_shifting: self.time_shifting - earlier.time_shifting,
            time_integrate: self.time_integrate - earlier.time_integrate,
            time_boundaries: self.time_boundaries - earlier.time_boundaries,
            time_checks: self.time_checks - earlier.time_checks,
        }
    }
}

/// Where a jet issues from its nozzle.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Copy, PartialEq)]
pub struct JetExit {
    /// Centre of the exit (m).
    pub centre: [f64; 2],
    /// Unit vector along the jet's axis, into the domain.
    pub direction: [f64; 2],
    /// Slot width b (m).
    pub width: f64,
}

/// A running simulation. Serialised whole (less its scratch) as a saved state
/// (output::state): a restored solver steps on bit for bit as the one saved would have.
#[derive(serde::Serialize, serde::Deserialize)]
pub struct Solver {
    pub parts: Particles,
    model: Model,
    grid: CellGrid,
    integrator: Integrator,
    cfl: f64,
    domain: ([f64; 2], [f64; 2]),
    sides: [Side; 4],
    t: f64,
    step: u64,
    dt: f64,
    /// Width added to the kernel support in the cells of the coming step, and of this one.
    skin: f64,
    skin_used: f64,
    /// Positions when the lists were last built, and the largest displacement from them
    /// at the start of this step: lists are kept over steps while it stays within the skin.
    built_at: Vec<[f64; 2]>,
    moved: f64,
    /// Displacement bound of the last step (for deciding whether its successor fits).
    last_reach: f64,
    mass_in: f64,
    mass_out: f64,
    /// Mass in through the nozzle (part of mass_in), and particles created and deleted.
    mass_jet: f64,
    created: u64,
    deleted: u64,
    /// Fluid particles put back on a wall line (see [`Solver::hold_off_walls`]).
    wall_contacts: u64,
    work: Work,
    // Scratch, reused every step.
    #[serde(skip)]
    aux: Vec<[f64; 4]>,
    /// Verlet: the walls' extrapolated [p, rho, u, v] of the step.
    #[serde(skip)]
    wall_state: Vec<[f64; 4]>,
    #[serde(skip)]
    vol: Vec<f64>,
    #[serde(skip)]
    rates: Vec<[f64; 3]>,
    #[serde(skip)]
    s0: Vec<State>,
    #[serde(skip)]
    acc: Vec<State>,
    #[serde(skip)]
    scratch: PermuteScratch,
    #[serde(skip)]
    shift: Vec<[f64; 2]>,
    /// Dual-criteria stepping: the advection step's frozen pairs, its background balance and
    /// the walls' [p, rho] of a sub-step.
    #[serde(skip)]
    pairs: super::pairs::Pairs,
    #[serde(skip)]
    balance: Vec<[f64; 3]>,
    #[serde(skip)]
    wall_pressure: Vec<[f64; 2]>,
    #[serde(skip)]
    packed: Vec<crate::sph::acoustic::State>,
    shifting: bool,
    /// Verlet: whether `parts.drho` holds the last continuity sum, and that step's largest |a|.
    verlet_ready: bool,
    a_max_last: f64,
    /// K of the shifting displacement (see [`super::equations::shifting`]).
    shifting_strength: f64,
    /// The acoustic damping, where the scene has one (`physics.acoustic_damping`).
    #[serde(default)]
    damping: Option<super::damping::AcousticDamping>,
    /// The fluid's velocity divergences the damping projects.
    #[serde(skip)]
    divergence: Vec<f64>,
    dx: f64,
    /// Fluid particles at the start (the drain check's reference).
    n_fluid0: usize,
    /// Time integral of the fluid's volume over the start's (m^2 s), the integral part of a
    /// tank's volume hold ([`open_boundary::hold_discharge`]).
    excess_integral: f64,
    zones: Vec<open_boundary::Zone>,
    open_sides: Vec<open_boundary::Side>,
    imposed: open_boundary::ImposedPressure,
    /// What the scheme's constants are derived from (see [`build::ModelRule`]).
    rule: build::ModelRule,
    /// The nozzle's side, slot and schedule, where the scene has one.
    jet: Option<nozzle::JetSetup>,
    /// The scene's name, for messages.
    name: String,
    /// Depth H of the fluid (the tank's volume hold), the entrainment flow's viscosity (0
    /// without fluid.nu), the wall (and buffer) layers, and the fluid blocks at the start.
    depth: f64,
    nu: f64,
    wall_layers: usize,
    blocks: Vec<Block>,
    /// The schedule's next change to apply.
    next_change: usize,
    /// The scene's marks, and the next to apply.
    marks: Vec<crate::scene::MarkChange>,
    next_mark: usize,
    /// What the solver changed on its own (the sound speed following the jet), for the user.
    notes: Vec<String>,
}

impl Solver {
    pub fn time(&self) -> f64 {
        self.t
    }
    pub fn steps(&self) -> u64 {
        self.step
    }
    /// The last step's dt (0 before the first step).
    pub fn dt(&self) -> f64 {
        self.dt
    }
    pub fn c0(&self) -> f64 {
        self.model.c0
    }
    pub fn h(&self) -> f64 {
        self.model.kernel.h()
    }
    pub fn model(&self) -> &Model {
        &self.model
    }
    pub fn work(&self) -> Work {
        self.work
    }
    pub fn mass_in(&self) -> f64 {
        self.mass_in
    }
    pub fn mass_out(&self) -> f64 {
        self.mass_out
    }
    /// Mass that entered through the nozzle (kg/m), part of [`Self::mass_in`].
    pub fn mass_jet(&self) -> f64 {
        self.mass_jet
    }
    /// Particles created (buffers refilled, nozzle lanes opened) and deleted so far.
    pub fn created(&self) -> u64 {
        self.created
    }
    pub fn deleted(&self) -> u64 {
        self.deleted
    }
    /// Fluid particles put back on a wall line so far, counted once a step each.
    pub fn wall_contacts(&self) -> u64 {
        self.wall_contacts
    }

    /// Marks the fluid particles inside the box x in [x0, x1], y in [y0, y1] (m), which keep
    /// the mark for their life (they are drawn in the mark's colour, and counted); returns how
    /// many were marked now.
    pub fn mark_fluid_in(&mut self, x: [f64; 2], y: [f64; 2]) -> usize {
        let (ax, ay) = (self.grid.ax, self.grid.ay);
        let p = &mut self.parts;
        let mut n = 0;
        for i in 0..p.len() {
            let (px, py) = (ax.wrap(p.x[i]), ay.wrap(p.y[i]));
            if p.kind[i] == Kind::Fluid && !p.mark[i] && px >= x[0] && px <= x[1] && py >= y[0] && py <= y[1]
            {
                p.mark[i] = true;
                n += 1;
            }
        }
        n
    }

    /// Removes every mark.
    pub fn clear_marks(&mut self) {
        self.parts.mark.iter_mut().for_each(|m| *m = false);
    }

    /// Applies the scene's marks due by now (at the start of a step, as the window applies
    /// its own between steps).
    pub(super) fn apply_marks(&mut self) {
        while let Some(m) = self.marks.get(self.next_mark).copied() {
            if m.t > self.t + 1e-12 {
                return;
            }
            match (m.x, m.y) {
                (Some(x), Some(y)) if !m.clear => {
                    self.mark_fluid_in(x, y);
                }
                _ => self.clear_marks(),
            }
            self.next_mark += 1;
        }
    }

    /// Marked fluid particles now.
    pub fn marked(&self) -> usize {
        let p = &self.parts;
        (0..p.len()).filter(|&i| p.mark[i] && p.kind[i] == Kind::Fluid).count()
    }

    pub fn snapshot(&self) -> Snapshot {
        let mut s = self.parts.snapshot(self.t, self.step);
        // Between list rebuilds positions run on past a periodic side (see `keeps_lists`).
        let (ax, ay) = (self.grid.ax, self.grid.ay);
        if ax.periodic || ay.periodic {
            s.x.iter_mut().for_each(|x| *x = ax.wrap(*x));
            s.y.iter_mut().for_each(|y| *y = ay.wrap(*y));
        }
        s
    }

    /// Fluid totals, summed in fixed chunks so the result is the same on any thread count.
    pub fn totals(&self) -> Totals {
        const CHUNK: usize = 4096;
        let p = &self.parts;
        let rho0 = self.model.rho0;
        let partial: Vec<Totals> = (0..p.len().div_ceil(CHUNK))
            .into_par_iter()
            .map(|c| {
                let mut t = Totals::default();
                for i in c * CHUNK..((c + 1) * CHUNK).min(p.len()) {
                    if p.kind[i] != Kind::Fluid {
                        continue;
                    }
                    let v2 = p.u[i] * p.u[i] + p.v[i] * p.v[i];
                    t.n_fluid += 1;
                    t.mass += p.mass[i];
                    t.kinetic_energy += 0.5 * p.mass[i] * v2;
                    t.max_speed = t.max_speed.max(v2.sqrt());
                    t.max_abs_density_error = t.max_abs_density_error.max((p.rho[i] - rho0).abs() / rho0);
                }
                t
            })
            .collect();
        partial.iter().fold(Totals::default(), |a, b| Totals {
            n_fluid: a.n_fluid + b.n_fluid,
            mass: a.mass + b.mass,
            kinetic_energy: a.kinetic_energy + b.kinetic_energy,
            max_speed: a.max_speed.max(b.max_speed),
            max_abs_density_error: a.max_abs_density_error.max(b.max_abs_density_error),
        })
    }

    /// The model, the particles and the neighbour grid, for tests of the passes.
    #[cfg(test)]
    pub(crate) fn parts_and_grid(&self) -> (&Model, &Particles, &CellGrid) {
        (&self.model, &self.parts, &self.grid)
    }

    /// Takes the notes of what the solver changed on its own since the last call.
    pub fn take_notes(&mut self) -> Vec<String> {
        std::mem::take(&mut self.notes)
    }
}
