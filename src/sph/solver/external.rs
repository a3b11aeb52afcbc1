//! Stepping by another backend (the GPU's, `crate::gpu`): the same dual-criteria scheme on the
//! same state, this solver keeping the books. The backend takes the state here at the start of
//! an advance, asks for each advection step's size ([`Solver::plan_external_step`]), runs the
//! step on its own copy, books it ([`Solver::book_external_step`]) and writes the state back
//! ([`ExternalState`]) at the advance's end, so that outputs, checks and saved states read
//! this solver as after a step of its own.

use super::Solver;
use crate::scene::{Integrator, Side};
use crate::sph::model::Model;
use crate::sph::neighbours::Axis;
use crate::sph::snapshot::Kind;

/// What a backend needs of the solver's setup, fixed over a run.
#[derive(Debug, Clone, Copy)]
pub struct ExternalSetup {
    pub model: Model,
    pub axes: [Axis; 2],
    /// The fluid box's sides [left, right, bottom, top] (for the check of escaped particles).
    pub sides: [Side; 4],
    pub domain: ([f64; 2], [f64; 2]),
    pub dx: f64,
    pub shifting: bool,
    /// K of the shifting displacement.
    pub shifting_strength: f64,
}

/// One advection step as planned: its length and its acoustic sub-steps, and the skin within
/// which the positions may move from the step's configuration (the check's bound is half).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ExternalStep {
    pub dt: f64,
    pub substeps: usize,
    pub skin: f64,
    pub v_max: f64,
    pub a_max: f64,
}

/// The particles' evolving state as a backend holds it, in its own order: `origin[i]` is the
/// index, in the solver's order at the advance's start, of the particle now in slot i (its id,
/// mass, kind, tracer and mark come from there).
#[derive(Debug, Clone, Default)]
pub struct ExternalState {
    pub origin: Vec<u32>,
    pub x: Vec<f64>,
    pub y: Vec<f64>,
    pub u: Vec<f64>,
    pub v: Vec<f64>,
    pub rho: Vec<f64>,
    pub drho: Vec<f64>,
    /// Positions at the last advection step's start (its configuration).
    pub x0: Vec<f64>,
    pub y0: Vec<f64>,
}

impl Solver {
    /// Why another backend cannot step this solver, in one line naming the scene field; None
    /// where it can: dual-criteria stepping of a scene without open boundaries.
    pub fn external_unsupported(&self) -> Option<String> {
        if self.integrator != Integrator::Dual {
            return Some(format!(
                "scene '{}': the GPU backend steps time.integrator = \"dual\" only (this scene has \"{}\"; \
                 add --set time.integrator=dual)",
                self.name,
                format!("{:?}", self.integrator).to_lowercase()
            ));
        }
        if !self.zones.is_empty() || !self.open_sides.is_empty() || self.jet.is_some() {
            return Some(format!(
                "scene '{}': the GPU backend does not yet run open boundaries (jet, inflow, outflow, pressure \
                 zones or open sides); use --backend cpu",
                self.name
            ));
        }
        if self.parts.next_id > u32::MAX as u64 {
            return Some(format!("scene '{}': more than 2^32 particle ids for the GPU backend", self.name));
        }
        None
    }

    /// The setup a backend builds its copy from.
    pub fn external_setup(&self) -> ExternalSetup {
        ExternalSetup {
            model: self.model,
            axes: [self.grid.ax, self.grid.ay],
            sides: self.sides,
            domain: self.domain,
            dx: self.dx,
            shifting: self.shifting,
            shifting_strength: self.shifting_strength,
        }
    }

    /// Readies the state for an advance: the first step's Drho and largest |a| from one full
    /// evaluation (as the solver's own first step takes them), the marks due applied. Returns
    /// the largest |v| and |a| the first advection step starts from.
    pub fn prepare_external(&mut self) -> (f64, f64) {
        self.apply_marks();
        if !self.verlet_ready {
            self.sort_by_cell();
            self.verlet_start();
        }
        (self.v_max(), self.a_max_last)
    }

    /// The next advection step from the largest |v| and |a| at its start, never past `t_max`:
    /// the solver's own rule, its configuration taken anew (as a sort does).
    pub fn plan_external_step(&mut self, v_max: f64, a_max: f64, t_max: f64) -> ExternalStep {
        self.skin_used = self.skin;
        self.moved = 0.0;
        let dt = self.plan_step(v_max, a_max, t_max);
        let substeps = self.acoustic_substeps(dt, v_max, a_max);
        ExternalStep { dt, substeps, skin: self.skin_used, v_max, a_max }
    }

    /// Books a step the backend took as planned: the clock, the counters (`contacts` fluid
    /// particles put back on a wall line), and the last sub-step's largest |a|.
    pub fn book_external_step(&mut self, s: &ExternalStep, contacts: u64, a_max_last: f64, n_fluid: usize) {
        self.last_reach = self.reach(s.dt, s.v_max, s.a_max);
        self.wall_contacts += contacts;
        self.a_max_last = a_max_last;
        self.t += s.dt;
        self.dt = s.dt;
        self.step += 1;
        self.work.rhs_evaluations += s.substeps as u64;
        self.work.particle_updates += (s.substeps * n_fluid) as u64;
    }

    /// Adds a backend's seconds by stage, in [`super::Work`]'s order: neighbour search, pass 1,
    /// pass 2, shifting, integration, open boundaries, checks.
    pub fn book_external_time(&mut self, stages: [f64; 7]) {
        let w = &mut self.work;
        for (t, s) in [
            &mut w.time_neighbours,
            &mut w.time_pass1,
            &mut w.time_pass2,
            &mut w.time_shifting,
            &mut w.time_integrate,
            &mut w.time_boundaries,
            &mut w.time_checks,
        ]
        .into_iter()
        .zip(stages)
        {
            *t += s;
        }
    }

    /// Takes the backend's state: particles in its order, the configuration its last step
    /// started from. Returns the stability check's verdict on it.
    pub fn take_external_state(&mut self, s: &ExternalState) -> Result<(), super::Instability> {
        self.parts.permute(&s.origin, &mut self.scratch);
        let p = &mut self.parts;
        for i in 0..p.len() {
            if p.kind[i] == Kind::Fluid {
                (p.x[i], p.y[i], p.u[i], p.v[i], p.rho[i], p.drho[i]) =
                    (s.x[i], s.y[i], s.u[i], s.v[i], s.rho[i], s.drho[i]);
            } else {
                // Walls keep their positions; their state is the last sub-step's.
                (p.u[i], p.v[i], p.rho[i]) = (s.u[i], s.v[i], s.rho[i]);
            }
            p.p[i] = crate::sph::model::pressure(p.rho[i], self.model.rho0, self.model.c0);
        }
        self.built_at.clear();
        self.built_at.extend(s.x0.iter().zip(&s.y0).map(|(&x, &y)| [x, y]));
        let checked = self.check(None);
        // The solver's own cells, for what reads them before its next sort.
        self.sort_by_cell();
        checked
    }
}
