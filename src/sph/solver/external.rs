//! Stepping by another backend (the GPU's, `crate::gpu`): the same dual-criteria scheme on the
//! same state, this solver keeping the books, so that outputs, checks and saved states read
//! it as after steps of its own. Two ways:
//!
//! - **Resident** (scenes without open boundaries): the backend takes the state at the start
//!   of an advance, asks for each advection step's size ([`Solver::plan_external_step`]), runs
//!   the step on its own copy, books it ([`Solver::book_external_step`]) and writes the state
//!   back ([`Solver::take_external_state`]) at the advance's end.
//! - **Round trip** (open boundaries, [`Solver::external_round_trip`]): each advection step
//!   starts here ([`Solver::begin_external_step`]: the solver's own step start and the
//!   background balance), its pass 1 and acoustic sub-steps run on the backend, and it ends
//!   here ([`Solver::end_external_step`]: the open boundaries, which create and delete
//!   particles, stay the solver's).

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

impl ExternalState {
    /// Puts the particles back into the order `origin` names (the solver's at the upload).
    pub fn into_origin_order(&mut self) {
        let mut inv = vec![0u32; self.origin.len()];
        for (j, &o) in self.origin.iter().enumerate() {
            inv[o as usize] = j as u32;
        }
        for f in [
            &mut self.x,
            &mut self.y,
            &mut self.u,
            &mut self.v,
            &mut self.rho,
            &mut self.drho,
            &mut self.x0,
            &mut self.y0,
        ] {
            *f = inv.iter().map(|&j| f[j as usize]).collect();
        }
        self.origin = (0..inv.len() as u32).collect();
    }
}

impl Solver {
    /// Why another backend cannot step this solver, in one line naming the scene field; None
    /// where it can: dual-criteria stepping, and the acoustic damping (whose grid solve is the
    /// solver's, at each step's start) only where the state comes back every step.
    pub fn external_unsupported(&self) -> Option<String> {
        if self.integrator != Integrator::Dual {
            return Some(format!(
                "scene '{}': the GPU backend steps time.integrator = \"dual\" only (this scene has \"{}\"; \
                 add --set time.integrator=dual)",
                self.name,
                format!("{:?}", self.integrator).to_lowercase()
            ));
        }
        if self.damping.is_some() && !self.external_round_trip() {
            return Some(format!(
                "scene '{}': the GPU backend takes physics.acoustic_damping only in scenes with open boundaries \
                 (set it to 0 here)",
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
        self.write_external(s);
        self.built_at.clear();
        self.built_at.extend(s.x0.iter().zip(&s.y0).map(|(&x, &y)| [x, y]));
        let checked = self.check(None);
        // The solver's own cells, for what reads them before its next sort.
        self.sort_by_cell();
        checked
    }

    /// The evolving fields of `s`, whose particles are this solver's in its order: the
    /// fluid's state, the walls' last extrapolated one (buffers are the open boundaries').
    fn write_external(&mut self, s: &ExternalState) {
        let (rho0, c0) = (self.model.rho0, self.model.c0);
        let p = &mut self.parts;
        for i in 0..p.len() {
            match p.kind[i] {
                Kind::Fluid => {
                    (p.x[i], p.y[i], p.u[i], p.v[i], p.rho[i], p.drho[i]) =
                        (s.x[i], s.y[i], s.u[i], s.v[i], s.rho[i], s.drho[i]);
                }
                Kind::Wall => (p.u[i], p.v[i], p.rho[i]) = (s.u[i], s.v[i], s.rho[i]),
                Kind::Inflow | Kind::Outflow => continue,
            }
            p.p[i] = crate::sph::model::pressure(p.rho[i], rho0, c0);
        }
    }

    /// Whether a backend must hand the state back every advection step: where open
    /// boundaries create, delete and re-kind particles between steps, which this solver does.
    pub fn external_round_trip(&self) -> bool {
        !self.keeps_lists()
    }

    /// An advection step's start where the state goes back and forth each step: the solver's
    /// own step start (schedule, marks, sound speed, lanes, its sort, the step's size), and the
    /// background balance and the acoustic damping [du/dt, dv/dt, 0] that the sub-steps add to
    /// the fluid's momentum rates (zero where the scene has neither).
    pub fn begin_external_step(&mut self, t_max: f64) -> (ExternalStep, &[[f64; 3]]) {
        let (dt, v_max, a_max) = self.begin_step(t_max);
        let substeps = self.acoustic_substeps(dt, v_max, a_max);
        crate::sph::equations::volumes(&self.model, &self.parts, &mut self.vol);
        self.rates.clear();
        self.rates.resize(self.parts.len(), [0.0; 3]);
        self.balance_background();
        self.damp_acoustics(false);
        (ExternalStep { dt, substeps, skin: self.skin_used, v_max, a_max }, &self.rates)
    }

    /// Its end: the backend's state `s` in this solver's order, `contacts` fluid particles it
    /// put back on a wall line and the last sub-step's largest |a|; then the solver's own step
    /// end (the hold, the clock, the check, the open boundaries).
    pub fn end_external_step(
        &mut self,
        step: &ExternalStep,
        s: &ExternalState,
        contacts: u64,
        a_max_last: f64,
    ) -> Result<(), super::Instability> {
        self.write_external(s);
        self.wall_contacts += contacts;
        self.a_max_last = a_max_last;
        let n_fluid = self.parts.kind.iter().filter(|&&k| k == Kind::Fluid).count();
        self.work.rhs_evaluations += step.substeps as u64;
        self.work.particle_updates += (step.substeps * n_fluid) as u64;
        self.end_step(step.dt, step.v_max, step.a_max)
    }
}
