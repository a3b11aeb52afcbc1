//! One simulation: the particles, the neighbour grid and the scratch buffers of the scheme,
//! stepped by [`Solver::step`]: neighbours -> sums -> integrate -> stability checks.

use rayon::prelude::*;

use super::equations::{self, Model, Viscosity};
use super::integrator::{self, State};
use super::kernel::Kernel;
use super::neighbours::{Axis, CellGrid};
use super::open_boundary;
use super::particles::{ParticleInit, Particles, PermuteScratch};
use super::setup;
use super::snapshot::{Kind, Snapshot};
use crate::scene::{Integrator, Scene, Side};

/// Largest |rho - rho0| / rho0 a weakly compressible run tolerates before it is declared
/// unstable: ten times the 1 % the sound-speed rule aims at.
pub const MAX_DENSITY_ERROR: f64 = 0.1;

/// Smallest share of its starting fluid particles a run with open sides may keep before it is
/// declared unstable: a free jet at zero background pressure (tensile switch on) drained from
/// 20,000 fluid particles to 1,220 over 30 s through its open sides, every particle's density
/// in bounds, and ran on to the end as if nothing had happened.
pub const MIN_FLUID_SHARE: f64 = 0.5;

/// Steps the neighbour skin is sized for where lists are kept over steps. `jetsph bench` at
/// 100k particles (h/dx = 1.33): 4.17e6 particle-updates/s sized for 1 step, 4.55e6 for 2,
/// 5.00e6 for 3, 4.95e6 for 4, 4.44e6 for 6 (longer lists cost more than the searches saved).
const SKIN_STEPS: f64 = 3.0;

/// Why a run was stopped.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("unstable at t = {t:.6} s (step {step}): {what}")]
pub struct Instability {
    pub t: f64,
    pub step: u64,
    pub what: String,
}

/// Totals over the fluid, for series.csv and the summary.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Totals {
    pub n_fluid: usize,
    pub mass: f64,
    pub kinetic_energy: f64,
    pub max_speed: f64,
    pub max_abs_density_error: f64,
}

/// Counters of the work done, for throughput figures.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Work {
    /// Fluid particles times right-hand-side evaluations.
    pub particle_updates: u64,
    pub rhs_evaluations: u64,
    /// Seconds spent binning particles, in the two neighbour passes, and in the updates.
    pub time_neighbours: f64,
    pub time_sums: f64,
    pub time_integrate: f64,
}

/// Where a jet issues from its nozzle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JetExit {
    /// Centre of the exit (m).
    pub centre: [f64; 2],
    /// Unit vector along the jet's axis, into the domain.
    pub direction: [f64; 2],
    /// Slot width b (m).
    pub width: f64,
}

/// A running simulation.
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
    aux: Vec<[f64; 4]>,
    vol: Vec<f64>,
    rates: Vec<[f64; 3]>,
    s0: Vec<State>,
    acc: Vec<State>,
    scratch: PermuteScratch,
    shift: Vec<[f64; 2]>,
    shifting: bool,
    /// K of the shifting displacement (see [`equations::shifting`]).
    shifting_strength: f64,
    dx: f64,
    /// Fluid particles at the start (the drain check's reference).
    n_fluid0: usize,
    /// Time integral of the fluid's volume over the start's (m^2 s), the integral part of a
    /// tank's volume hold ([`open_boundary::hold_discharge`]).
    excess_integral: f64,
    zones: Vec<open_boundary::Zone>,
    open_sides: Vec<open_boundary::Side>,
    imposed: open_boundary::ImposedPressure,
    /// The scene as built (the jet's geometry and the sound-speed rule's inputs).
    scene: Scene,
    /// The schedule's next change to apply.
    next_change: usize,
    /// What the solver changed on its own (the sound speed following the jet), for the user.
    notes: Vec<String>,
}

impl Solver {
    /// Builds the particles of a validated scene.
    pub fn new(scene: &Scene) -> Self {
        let res = &scene.resolution;
        let h = res.h_over_dx * res.dx;
        let c0 = setup::sound_speed(scene);
        let model = Self::model_for(scene, c0, scene.jet.as_ref().map(|j| j.velocity));
        let kernel = model.kernel;
        let parts = setup::build_particles(scene, c0);
        let d = &scene.domain;
        let layers = setup::wall_layers(scene) as f64 * res.dx;
        let axis = |min: f64, max: f64, lo: Side, hi: Side| {
            let periodic = lo == Side::Periodic;
            let ext = |s: Side| match s {
                Side::NoSlip | Side::FreeSlip => layers,
                Side::None => 2.0 * h,
                Side::Open => layers + 2.0 * h,
                Side::Periodic => 0.0,
            };
            Axis::new(min - ext(lo), max + ext(hi), kernel.support(), periodic)
        };
        let grid =
            CellGrid::new(axis(d.x[0], d.x[1], d.left, d.right), axis(d.y[0], d.y[1], d.bottom, d.top));
        let integrator = scene.time.integrator;
        let n_fluid0 = parts.kind.iter().filter(|&&k| k == Kind::Fluid).count();
        Solver {
            parts,
            model,
            grid,
            integrator,
            cfl: scene.time.cfl.unwrap_or_else(|| integrator.default_cfl()),
            domain: (d.x, d.y),
            sides: [d.left, d.right, d.bottom, d.top],
            t: 0.0,
            step: 0,
            dt: 0.0,
            skin: 0.2 * h,
            skin_used: 0.2 * h,
            built_at: Vec::new(),
            moved: 0.0,
            last_reach: 0.0,
            mass_in: 0.0,
            mass_out: 0.0,
            mass_jet: 0.0,
            created: 0,
            deleted: 0,
            wall_contacts: 0,
            work: Work::default(),
            aux: Vec::new(),
            vol: Vec::new(),
            rates: Vec::new(),
            s0: Vec::new(),
            acc: Vec::new(),
            scratch: PermuteScratch::default(),
            shift: Vec::new(),
            shifting: scene.physics.shifting,
            shifting_strength: scene.physics.shifting_strength,
            dx: res.dx,
            n_fluid0,
            excess_integral: 0.0,
            zones: open_boundary::zones(scene, layers),
            open_sides: open_boundary::open_sides(scene),
            imposed: setup::imposed_pressure(scene, c0),
            scene: scene.clone(),
            next_change: 0,
            notes: Vec::new(),
        }
    }

    /// The scheme's constants for a scene at sound speed c0 (the artificial viscosity and
    /// the density diffusion scale with h c0) and jet velocity U (the background pressure, a
    /// fraction of the jet's dynamic pressure, scales with (U / U_scene)^2).
    fn model_for(scene: &Scene, c0: f64, jet_velocity: Option<f64>) -> Model {
        let pb_scale = match (&scene.jet, jet_velocity) {
            (Some(j), Some(u)) => (u / j.velocity).powi(2),
            _ => 1.0,
        };
        let res = &scene.resolution;
        let h = res.h_over_dx * res.dx;
        let viscosity = match scene.fluid.nu {
            Some(nu) => Viscosity::Laminar { nu },
            None => Viscosity::Artificial { alpha_h_c0: scene.fluid.alpha * h * c0 },
        };
        let kernel = Kernel::new(h);
        Model {
            kernel,
            rho0: scene.fluid.rho0,
            c0,
            viscosity,
            diffusion_coef: scene.physics.delta * h * c0,
            diffusion: scene.physics.density_diffusion,
            tensile_switch: scene.physics.tensile_switch,
            // Not in a tank: pressure strips under a free surface (see `rates`).
            tensile_at_outflow: !scene.physics.free_surface || scene.pressure.is_empty(),
            gravity: scene.fluid.gravity,
            walls: {
                // Only wall sides mirror: a bed running on under an open side's buffer is a
                // bed there, not a corner.
                let d = &scene.domain;
                let line = |v: f64, s: Side, away: f64| if s.is_wall() { v } else { away };
                [
                    line(d.x[0], d.left, f64::NEG_INFINITY),
                    line(d.x[1], d.right, f64::INFINITY),
                    line(d.y[0], d.bottom, f64::NEG_INFINITY),
                    line(d.y[1], d.top, f64::INFINITY),
                ]
            },
            p_background: scene.physics.background_pressure * pb_scale,
            volume_rate: match scene.physics.volume_relaxation {
                0.0 => 0.0,
                tau => c0 / (tau * h),
            },
            lattice_shepard: kernel.lattice_shepard(res.dx),
        }
    }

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

    /// Sorts the particles by cell (for a range of 2h + skin) so neighbours are close in memory
    /// and the grid serves every stage of the step.
    fn sort_by_cell(&mut self) {
        let t0 = std::time::Instant::now();
        if self.keeps_lists() {
            self.wrap_positions();
        }
        self.skin_used = self.skin;
        self.grid.set_range(self.model.kernel.support() + self.skin);
        let order = self.grid.sort(&self.parts.x, &self.parts.y);
        self.parts.permute(order, &mut self.scratch);
        self.grid.build_lists(&self.parts.x, &self.parts.y);
        let p = &self.parts;
        self.built_at.clear();
        self.built_at.extend(p.x.iter().zip(&p.y).map(|(&x, &y)| [x, y]));
        self.moved = 0.0;
        self.work.time_neighbours += t0.elapsed().as_secs_f64();
    }

    /// Whether the neighbour lists may be kept from one step to the next: only where no
    /// open boundary creates, deletes or re-kinds particles between steps. There positions
    /// are wrapped into a periodic box only at a rebuild (the lists' image shifts assume
    /// positions continuous since it), and snapshots wrap their copies.
    fn keeps_lists(&self) -> bool {
        self.zones.is_empty() && self.open_sides.is_empty()
    }

    /// Sorts and rebuilds the lists unless they still hold every pair within 2h: each
    /// particle has moved less than half the skin since the build, with room for the coming
    /// step (taken as long as the last; the step is cut to fit if it is longer). Keeping them
    /// saves the neighbour search, a quarter of a step, on most steps of a validation scene.
    fn refresh_neighbours(&mut self) {
        if self.keeps_lists() && self.built_at.len() == self.parts.len() && self.step > 0 {
            let t0 = std::time::Instant::now();
            let (ax, ay, b) = (self.grid.ax, self.grid.ay, &self.built_at);
            let p = &self.parts;
            let d2 = (0..p.len())
                .into_par_iter()
                .with_min_len(4096)
                .map(|i| {
                    let (dx, dy) = (ax.delta(p.x[i] - b[i][0]), ay.delta(p.y[i] - b[i][1]));
                    dx * dx + dy * dy
                })
                .reduce(|| 0.0, f64::max);
            self.moved = d2.sqrt();
            self.work.time_neighbours += t0.elapsed().as_secs_f64();
            if self.moved + 1.5 * self.last_reach <= 0.5 * self.skin_used {
                return;
            }
        }
        self.sort_by_cell();
    }

    /// One evaluation of the right-hand side at the current state into `self.rates`.
    fn evaluate(&mut self) {
        let t1 = std::time::Instant::now();
        equations::volumes(&self.model, &self.parts, &mut self.vol);
        equations::gradients_and_walls(&self.model, &self.parts, &self.vol, &self.grid, &mut self.aux);
        let p = &mut self.parts;
        for (i, aux) in self.aux.iter().enumerate() {
            if p.kind[i] == Kind::Wall {
                [p.p[i], p.rho[i], p.u[i], p.v[i]] = *aux;
            }
        }
        equations::rates(&self.model, &self.parts, &self.vol, &self.grid, &self.aux, &mut self.rates);
        open_boundary::balance_background(
            &self.zones,
            &self.parts,
            &self.vol,
            &self.grid,
            self.model.kernel,
            self.model.p_background,
            self.dx,
            &mut self.rates,
        );
        let t2 = std::time::Instant::now();
        self.work.time_sums += (t2 - t1).as_secs_f64();
        self.work.rhs_evaluations += 1;
        self.work.particle_updates += self.parts.kind.iter().filter(|&&k| k == Kind::Fluid).count() as u64;
    }

    /// Replaces each fluid particle's state s by `f(i, s)` in place (pressure from the
    /// equation of state). Positions are wrapped into the period only at the end of a step
    /// (the neighbour lists' image shifts assume positions continuous since the last sort).
    fn update(parts: &mut Particles, rho0: f64, c0: f64, f: impl Fn(usize, &State) -> State + Sync) {
        let p = parts;
        (&mut p.x, &mut p.y, &mut p.u, &mut p.v, &mut p.rho, &mut p.p, &p.kind)
            .into_par_iter()
            .enumerate()
            .with_min_len(1024)
            .for_each(|(i, (x, y, u, v, rho, pr, k))| {
                if *k == Kind::Fluid {
                    let s = f(i, &[*x, *y, *u, *v, *rho]);
                    [*x, *y, *u, *v, *rho] = s;
                    *pr = equations::pressure(s[4], rho0, c0);
                }
            });
    }

    fn state_of(p: &Particles, i: usize) -> State {
        [p.x[i], p.y[i], p.u[i], p.v[i], p.rho[i]]
    }

    /// Largest |v| and |a| over the fluid (rates must be current). Squares are compared and
    /// one root taken at the end: libm's `hypot` per particle cost 3 % of a step.
    fn maxima(&self) -> (f64, f64) {
        let p = &self.parts;
        let (v2, a2) = (0..p.len())
            .into_par_iter()
            .with_min_len(4096)
            .filter(|&i| p.kind[i] != Kind::Wall)
            .map(|i| {
                let r = &self.rates[i];
                (p.u[i] * p.u[i] + p.v[i] * p.v[i], r[0] * r[0] + r[1] * r[1])
            })
            .reduce(|| (0.0, 0.0), |a, b| (a.0.max(b.0), a.1.max(b.1)));
        (v2.sqrt(), a2.sqrt())
    }

    /// Advances by one adaptive step, never past `t_max`. On instability the state is left as
    /// it was found after the failing step and the reason returned.
    pub fn step(&mut self, t_max: f64) -> Result<(), Instability> {
        // Schedule changes apply at their time: the step before one ends on it.
        let t_max = match self.apply_schedule() {
            Some(t) if t < t_max => t,
            _ => t_max,
        };
        self.follow_sound_speed();
        self.finish_lane_ramps();
        self.refresh_neighbours();
        self.evaluate();
        let (v_max, a_max) = self.maxima();
        let h = self.model.kernel.h();
        let mut dt = integrator::time_step(
            self.cfl,
            self.model.viscosity.dt_factor(),
            h,
            self.model.c0,
            self.model.viscosity.nu(),
            v_max,
            a_max,
        );
        // Keep the step's displacement within a third of the neighbour skin (half is the
        // limit; the margin covers stage velocities above the step-start ones), and size the
        // next step's skin to what this one needed.
        // Shifting adds at most 0.05 dx to a particle's displacement.
        let shift = if self.shifting { 0.05 * self.dx } else { 0.0 };
        // Where lists are kept over steps, the skin is sized for about three of them.
        let reach = |dt: f64| dt * (v_max + a_max * dt) + shift;
        let steps = if self.keeps_lists() { SKIN_STEPS } else { 1.0 };
        self.skin = (3.3 * steps * reach(dt)).clamp(0.1 * h, 0.5 * h);
        // 1.5 reach within what is left of half the skin (the whole third of it after a build).
        let room = (0.5 * self.skin_used - self.moved) / 1.5;
        if reach(dt) > room {
            let c = room - shift;
            dt = dt.min(2.0 * c / (v_max + (v_max * v_max + 4.0 * a_max * c).sqrt()));
        }
        if self.t + dt > t_max {
            dt = (t_max - self.t).max(0.0);
        } else if self.t + 1.5 * dt > t_max {
            // Split what is left in two rather than leave a sliver of a step.
            dt = 0.5 * (t_max - self.t);
        }
        let t_int = std::time::Instant::now();
        let n = self.parts.len();
        let p = &self.parts;
        self.s0.clear();
        self.s0.extend((0..n).map(|i| Self::state_of(p, i)));
        let mut int_time = t_int.elapsed().as_secs_f64();
        match self.integrator {
            Integrator::Symplectic => {
                self.stage_and_store(|s0, k| integrator::symplectic_predict(s0, k, dt));
                self.evaluate();
                let t1 = std::time::Instant::now();
                self.stage_and_store(|s0, k| integrator::symplectic_correct(s0, k, dt));
                int_time += t1.elapsed().as_secs_f64();
            }
            Integrator::Rk4 => {
                self.acc.clear();
                self.acc.resize(n, [0.0; 5]);
                for i in 0..4 {
                    if i > 0 {
                        self.evaluate();
                    }
                    let t1 = std::time::Instant::now();
                    let w = integrator::RK4_WEIGHTS[i];
                    let (parts, rates, acc) = (&self.parts, &self.rates, &mut self.acc);
                    acc.par_iter_mut().enumerate().with_min_len(1024).for_each(|(j, a)| {
                        let k = integrator::derivative(&Self::state_of(parts, j), &rates[j]);
                        *a = integrator::axpy(a, w, &k);
                    });
                    if i < 3 {
                        let c = integrator::RK4_NODES[i + 1] * dt;
                        self.stage_and_store(|s0, k| integrator::axpy(s0, c, k));
                    } else {
                        let (s0, acc) = (&self.s0, &self.acc);
                        Self::update(&mut self.parts, self.model.rho0, self.model.c0, |i, _| {
                            integrator::axpy(&s0[i], dt, &acc[i])
                        });
                    }
                    int_time += t1.elapsed().as_secs_f64();
                }
            }
        }
        if self.shifting {
            let t1 = std::time::Instant::now();
            let (v_max, _) = self.maxima();
            let mut shift = std::mem::take(&mut self.shift);
            equations::volumes(&self.model, &self.parts, &mut self.vol);
            let k_cfl_ma = self.shifting_strength * dt * v_max / self.model.kernel.h();
            equations::shifting(
                &self.model,
                &self.parts,
                &self.vol,
                &self.grid,
                self.dx,
                k_cfl_ma,
                &mut shift,
            );
            let p = &mut self.parts;
            (&mut p.x, &mut p.y, &shift).into_par_iter().with_min_len(1024).for_each(|(x, y, d)| {
                *x += d[0];
                *y += d[1];
            });
            self.shift = shift;
            self.work.time_sums += t1.elapsed().as_secs_f64();
        }
        if !self.keeps_lists() {
            self.wrap_positions();
        }
        self.wall_contacts += self.hold_off_walls();
        self.last_reach = reach(dt);
        self.work.time_integrate += int_time;
        self.t += dt;
        self.dt = dt;
        self.step += 1;
        // The fluid count, for the drain check and the tank's volume; only open sides change it.
        let n_fluid = (!self.open_sides.is_empty())
            .then(|| self.parts.kind.par_iter().with_min_len(4096).filter(|&&k| k == Kind::Fluid).count());
        self.check(n_fluid)?;
        if !self.zones.is_empty() || !self.open_sides.is_empty() {
            let m = &self.model;
            let flows =
                open_boundary::entrainment_flows(&self.zones, self.t, self.scene.fluid.nu.unwrap_or(0.0));
            open_boundary::extrapolate_buffers(
                &mut self.parts,
                &self.zones,
                &self.grid,
                &m.kernel,
                m.gravity,
                m.rho0,
                m.c0,
                &flows,
            );
            let depth = setup::depth(&self.scene);
            // The fluid's volume over the start's, each particle holding its lattice volume dx^2
            // (by mass, the tank's heavier bed water coming in for lighter surface water going
            // out in the ends' two-layer exchange held the mass and let the count fall 0.5 %).
            let excess = n_fluid.map_or(0.0, |n| (n as f64 - self.n_fluid0 as f64) * self.dx * self.dx);
            self.excess_integral += excess * dt;
            open_boundary::hold_discharge(
                &mut self.parts,
                &self.zones,
                &self.imposed,
                depth,
                self.t,
                excess,
                self.excess_integral,
            );
            let ex = open_boundary::exchange(
                &mut self.parts,
                &self.zones,
                &self.open_sides,
                self.t,
                dt,
                self.dx,
                &self.imposed,
                &flows,
            );
            self.mass_in += ex.mass_in;
            self.mass_out += ex.mass_out;
            self.mass_jet += ex.mass_nozzle;
            self.created += ex.created;
            self.deleted += ex.deleted;
        }
        Ok(())
    }

    /// Wraps fluid positions into the period (periodic axes only).
    fn wrap_positions(&mut self) {
        let (ax, ay) = (self.grid.ax, self.grid.ay);
        if !(ax.periodic || ay.periodic) {
            return;
        }
        let p = &mut self.parts;
        (&mut p.x, &mut p.y).into_par_iter().with_min_len(4096).for_each(|(x, y)| {
            *x = ax.wrap(*x);
            *y = ay.wrap(*y);
        });
    }

    /// The walls' no-penetration condition, u . n >= 0 on the wall line, held on the
    /// positions: a fluid particle that a step carried past a wall line is put back on it and
    /// loses its velocity into the wall (an inelastic contact; its tangential velocity is kept).
    /// Returns how many were. The dummy particles' pressure, extrapolated from the fluid, resists
    /// a particle only as far as its neighbours are denser: in `tank-bottom-jet` one that had
    /// just entered from an open end's strip went on through the bed at a steady 0.16 m/s
    /// (density 1005 kg/m^3, 900 Pa below hydrostatic, compressed by the bed and expanded by
    /// the strip's particles at rest behind it) and passed between two dummies of its first row.
    fn hold_off_walls(&mut self) -> u64 {
        let [x0, x1, y0, y1] = self.model.walls;
        let p = &mut self.parts;
        (&mut p.x, &mut p.y, &mut p.u, &mut p.v, &p.kind)
            .into_par_iter()
            .with_min_len(4096)
            .map(|(x, y, u, v, k)| {
                if *k != Kind::Fluid || (*x >= x0 && *x <= x1 && *y >= y0 && *y <= y1) {
                    return 0;
                }
                let (cx, cy) = (x.clamp(x0, x1), y.clamp(y0, y1));
                if cx != *x {
                    *u = if cx == x0 { u.max(0.0) } else { u.min(0.0) };
                }
                if cy != *y {
                    *v = if cy == y0 { v.max(0.0) } else { v.min(0.0) };
                }
                (*x, *y) = (cx, cy);
                1
            })
            .sum()
    }

    /// Moves every fluid particle to `f(s0, ds/dt)`, from its saved state and the current
    /// rates, in place (the step loop neither allocates nor copies states).
    fn stage_and_store(&mut self, f: impl Fn(&State, &State) -> State + Sync) {
        let (s0, rates) = (&self.s0, &self.rates);
        Self::update(&mut self.parts, self.model.rho0, self.model.c0, |i, cur| {
            f(&s0[i], &integrator::derivative(cur, &rates[i]))
        });
    }

    /// Takes the notes of what the solver changed on its own since the last call.
    pub fn take_notes(&mut self) -> Vec<String> {
        std::mem::take(&mut self.notes)
    }

    /// The scene the solver was built from (the jet fields hold the initial set-points).
    pub fn scene(&self) -> &Scene {
        &self.scene
    }

    /// The nozzle's zone (always zone 0), where the scene has one.
    fn nozzle(&self) -> Option<&open_boundary::Zone> {
        self.zones.first().filter(|z| z.nozzle)
    }

    /// The jet's mean exit velocity set-point (m/s), where the scene has a nozzle.
    pub fn jet_velocity(&self) -> Option<f64> {
        self.nozzle().map(|z| z.velocity)
    }

    /// The mean exit velocity the nozzle delivers now (m/s): the set-point once ramped or
    /// blended in.
    pub fn jet_exit_speed(&self) -> Option<f64> {
        self.nozzle().map(|z| z.mean_speed(self.t))
    }

    /// The slot's centre along its side (m), as snapped to the lattice (rounded to the
    /// nanometre for the record: [`crate::scene::nm`]).
    pub fn jet_position(&self) -> Option<f64> {
        self.nozzle().map(|z| crate::scene::nm(0.5 * (z.span[0] + z.span[1])))
    }

    /// Where the jet issues: the centre of the nozzle's exit, its direction (unit vector into
    /// the domain) and the slot width.
    pub fn jet_exit(&self) -> Option<JetExit> {
        self.nozzle().map(|z| {
            let c = 0.5 * (z.span[0] + z.span[1]);
            JetExit {
                centre: [z.origin[0] + c * z.tangent[0], z.origin[1] + c * z.tangent[1]],
                direction: z.normal,
                width: z.span[1] - z.span[0],
            }
        })
    }

    /// Sets the jet's mean exit velocity (m/s), blended in over
    /// [`open_boundary::SETPOINT_BLEND`]; the sound speed follows the seed's rule from the
    /// next step on. Returns the velocity set.
    pub fn set_jet_velocity(&mut self, velocity: f64) -> Result<f64, String> {
        if self.nozzle().is_none() {
            return Err(format!(
                "scene {}: has no nozzle ([jet]) whose velocity could be set",
                self.scene.name
            ));
        }
        if !(velocity.is_finite() && velocity > 0.0) {
            return Err(format!("jet velocity: must be > 0 m/s (got {velocity})"));
        }
        let t = self.t;
        self.zones[0].set_velocity(t, velocity, open_boundary::SETPOINT_BLEND);
        Ok(velocity)
    }

    /// Moves the nozzle so its slot is centred at `position` along its side (m), clamped to the
    /// allowed range and snapped to the lattice. The lanes the slot leaves close and those it
    /// reaches open over [`open_boundary::LANE_BLEND`]: in a wall, the wall opens in front at
    /// once (the new lanes' buffer starts at rest) and closes behind once the old lanes have
    /// stopped; an inset nozzle takes the place of the fluid where it arrives (booked as mass
    /// out) and leaves fluid at rest where it left (mass in). Returns the position applied.
    pub fn set_jet_position(&mut self, position: f64) -> Result<f64, String> {
        let Some(old) = self.nozzle().cloned() else {
            return Err(format!("scene {}: has no nozzle ([jet]) that could be moved", self.scene.name));
        };
        if !position.is_finite() {
            return Err(format!("jet position: must be finite (got {position})"));
        }
        let jet = self.scene.jet.clone().expect("a nozzle zone comes from the scene's jet");
        let [lo, hi] = self.scene.jet_position_range().expect("the scene has a jet");
        let (_, extent) = self.scene.side_of(jet.side);
        let dx = self.dx;
        let lanes = open_boundary::slot_lanes(jet.width, dx);
        let mut span = open_boundary::slot_span(extent[0], dx, lanes, position.clamp(lo, hi));
        // Snapping may push a slot at the end of its range a fraction of dx past it.
        if span[0] < lo - 0.5 * jet.width - 1e-9 {
            span = [span[0] + dx, span[1] + dx];
        } else if span[1] > hi + 0.5 * jet.width + 1e-9 {
            span = [span[0] - dx, span[1] - dx];
        }
        let applied = crate::scene::nm(0.5 * (span[0] + span[1]));
        if span == old.span {
            return Ok(applied);
        }
        let t = self.t;
        let old_lanes = self.lanes_of(old.span);
        let new_lanes = self.lanes_of(span);
        let mut z = old;
        // Lanes leaving the slot start closing, from the gain they have.
        for l in old_lanes.clone().filter(|l| !new_lanes.contains(l)) {
            let (sp, mid) = self.lane(l);
            let g0 = z.gain(t, mid);
            z.ramps.retain(|r| !r.contains(mid));
            z.ramps.push(open_boundary::LaneRamp { span: sp, t0: t, g0, g1: 0.0 });
        }
        // Lanes entering it: a closing one turns round, a shut one opens from rest.
        let mut shut = Vec::new();
        for l in new_lanes.clone().filter(|l| !old_lanes.contains(l)) {
            let (sp, mid) = self.lane(l);
            let ramp = |g0| open_boundary::LaneRamp { span: sp, t0: t, g0, g1: 1.0 };
            match z.ramps.iter().position(|r| r.contains(mid)) {
                Some(k) => z.ramps[k] = ramp(z.ramps[k].gain(t)),
                None => {
                    z.ramps.push(ramp(0.0));
                    shut.push(l);
                }
            }
        }
        z.span = span;
        self.zones[0] = z;
        self.open_lanes(&shut);
        Ok(applied)
    }

    /// The lattice lanes of a slot `span` on the nozzle's side.
    fn lanes_of(&self, span: [f64; 2]) -> std::ops::Range<i64> {
        let e0 = self.scene.side_of(self.zones[0].edge).1[0];
        let first = ((span[0] - e0) / self.dx).round() as i64;
        first..first + ((span[1] - span[0]) / self.dx).round() as i64
    }

    /// Lane `l` of the nozzle's side: its span and centre.
    fn lane(&self, l: i64) -> ([f64; 2], f64) {
        let e0 = self.scene.side_of(self.zones[0].edge).1[0];
        let a = e0 + l as f64 * self.dx;
        ([a, a + self.dx], a + 0.5 * self.dx)
    }

    /// The lattice points of lane `l` of the nozzle's strip, from the exit line back.
    fn lane_points(&self, l: i64) -> Vec<(f64, f64)> {
        let z = &self.zones[0];
        let (_, tau) = self.lane(l);
        (0..setup::wall_layers(&self.scene))
            .map(|k| {
                let s = -(k as f64 + 0.5) * self.dx;
                (
                    z.origin[0] + s * z.normal[0] + tau * z.tangent[0],
                    z.origin[1] + s * z.normal[1] + tau * z.tangent[1],
                )
            })
            .collect()
    }

    /// Opens shut lanes of the nozzle: the wall (or, for an inset nozzle, the fluid) in their
    /// strip goes, and buffer particles fill them where no other zone's are.
    fn open_lanes(&mut self, lanes: &[i64]) {
        if lanes.is_empty() {
            return;
        }
        let z = self.zones[0].clone();
        let e0 = self.scene.side_of(z.edge).1[0];
        let dx = self.dx;
        let in_lanes = |x: f64, y: f64| {
            let (s, tau) = z.coords(x, y);
            (-z.depth..0.0).contains(&s) && lanes.contains(&(((tau - e0) / dx).floor() as i64))
        };
        let p = &self.parts;
        let mut keep = vec![true; p.len()];
        let mut filled = std::collections::HashSet::new();
        let mut mass_out = 0.0;
        for (i, k) in keep.iter_mut().enumerate() {
            if !in_lanes(p.x[i], p.y[i]) {
                continue;
            }
            match p.kind[i] {
                Kind::Wall => *k = false,
                Kind::Fluid => {
                    mass_out += p.mass[i];
                    *k = false;
                }
                Kind::Inflow => {
                    filled.insert(((z.coords(p.x[i], p.y[i]).1 - e0) / dx).floor() as i64);
                }
                Kind::Outflow => {}
            }
        }
        self.mass_out += mass_out;
        self.deleted += keep.iter().filter(|k| !**k).count() as u64;
        self.parts.retain(&keep);
        for &l in lanes.iter().filter(|l| !filled.contains(l)) {
            for (x, y) in self.lane_points(l) {
                self.parts.push(open_boundary::inflow_particle(&z, x, y, self.t, self.dx, &self.imposed));
                self.created += 1;
            }
        }
    }

    /// Ends the nozzle's lane ramps that are done: a closed lane's buffer goes (unless another
    /// inflow claims it: a coflow's current), a wall closes it, or fluid at rest fills an inset
    /// nozzle's; fluid on the exit line is stepped half a spacing off the new wall.
    fn finish_lane_ramps(&mut self) {
        let t = self.t;
        let Some(z) = self.nozzle() else { return };
        if !z.ramps.iter().any(|r| r.done(t)) {
            return;
        }
        let closed: Vec<i64> = z
            .ramps
            .iter()
            .filter(|r| r.done(t) && r.g1 == 0.0)
            .map(|r| self.lanes_of(r.span).start)
            .collect();
        self.zones[0].ramps.retain(|r| !r.done(t));
        if closed.is_empty() {
            return;
        }
        let z = self.zones[0].clone();
        let jet = self.scene.jet.clone().expect("a nozzle comes from the scene's jet");
        let (side, _) = self.scene.side_of(jet.side);
        let wall_side = side.is_wall() && jet.inset == 0.0;
        let dx = self.dx;
        let e0 = self.scene.side_of(z.edge).1[0];
        let lane_of = |tau: f64| ((tau - e0) / dx).floor() as i64;
        let zones = &self.zones;
        let p = &mut self.parts;
        let keep: Vec<bool> = (0..p.len())
            .map(|i| {
                p.kind[i] != Kind::Inflow
                    || zones
                        .iter()
                        .any(|q| q.kind == open_boundary::ZoneKind::Inflow && q.near(p.x[i], p.y[i]))
            })
            .collect();
        self.deleted += keep.iter().filter(|k| !**k).count() as u64;
        p.retain(&keep);
        for &l in &closed {
            let points = self.lane_points(l);
            let rho0 = self.model.rho0;
            for (x, y) in points {
                let p = &mut self.parts;
                if wall_side {
                    p.push(ParticleInit::wall(x, y, rho0, dx, side == Side::NoSlip));
                    self.created += 1;
                } else if jet.inset > 0.0
                    && self
                        .scene
                        .fluid
                        .blocks
                        .iter()
                        .any(|b| x > b.x[0] && x < b.x[1] && y > b.y[0] && y < b.y[1])
                {
                    let (pr, rho) = self.imposed.at(y);
                    self.mass_in += rho * dx * dx;
                    p.push(ParticleInit::at_rest(x, y, pr, rho, dx, Kind::Fluid));
                    self.created += 1;
                }
            }
        }
        if wall_side {
            let p = &mut self.parts;
            for i in 0..p.len() {
                if p.kind[i] != Kind::Fluid {
                    continue;
                }
                let (s, tau) = z.coords(p.x[i], p.y[i]);
                if s < 0.5 * dx && closed.contains(&lane_of(tau)) {
                    p.x[i] += (0.5 * dx - s) * z.normal[0];
                    p.y[i] += (0.5 * dx - s) * z.normal[1];
                }
            }
        }
    }

    /// Applies the schedule's changes due by now, and returns the time of the next one.
    fn apply_schedule(&mut self) -> Option<f64> {
        while let Some(c) = self.scene.jet.as_ref().and_then(|j| j.schedule.get(self.next_change)).copied() {
            if c.t > self.t + 1e-12 {
                return Some(c.t);
            }
            if let Some(v) = c.velocity {
                let _ = self.set_jet_velocity(v);
            }
            if let Some(pos) = c.position {
                let _ = self.set_jet_position(pos);
            }
            self.next_change += 1;
        }
        None
    }

    /// Keeps the sound speed on the seed's rule for the jet's speed (the faster of a blend's
    /// two ends), re-deriving each particle's density from its pressure so the pressure field
    /// carries over unchanged.
    fn follow_sound_speed(&mut self) {
        let Some(z) = self.nozzle() else { return };
        let u = if self.t < z.t_from + z.blend { z.velocity.max(z.from) } else { z.velocity };
        let c0 = setup::sound_speed_at(&self.scene, Some(u));
        if c0 == self.model.c0 {
            return;
        }
        self.notes.push(format!(
            "t = {:.4} s: sound speed c0 = {c0:.4} m/s (was {:.4}) for the jet's {u} m/s, by the rule c0 = {} max|u|",
            self.t, self.model.c0, self.scene.physics.mach_factor
        ));
        self.model = Self::model_for(&self.scene, c0, Some(u));
        self.imposed.c0 = c0;
        let rho0 = self.model.rho0;
        let p = &mut self.parts;
        (&mut p.rho, &p.p).into_par_iter().with_min_len(4096).for_each(|(rho, pr)| {
            *rho = equations::density(*pr, rho0, c0);
        });
    }

    /// Advances to `t_end` (or until unstable).
    pub fn run_to(&mut self, t_end: f64) -> Result<(), Instability> {
        while self.t < t_end {
            self.step(t_end)?;
        }
        Ok(())
    }

    /// Stability checks on the fluid: finite values, density within bounds, inside the domain,
    /// and with open sides at least [`MIN_FLUID_SHARE`] of the starting fluid particles left.
    /// Reports the first offending particle (lowest id) so the message is reproducible.
    /// `n_fluid`: the fluid particle count, given where the scene has open sides.
    fn check(&self, n_fluid: Option<usize>) -> Result<(), Instability> {
        let p = &self.parts;
        let rho0 = self.model.rho0;
        let ((x0, x1), (y0, y1)) =
            ((self.domain.0[0], self.domain.0[1]), (self.domain.1[0], self.domain.1[1]));
        let [left, right, bottom, top] = self.sides;
        let (b, skin) = (&self.built_at, self.skin_used);
        // Leaving through a periodic side re-enters; through an open one is the zones' business.
        let closed = |s: Side| !matches!(s, Side::Periodic | Side::Open);
        let bad = (0..p.len())
            .into_par_iter()
            .with_min_len(4096)
            .filter_map(|i| {
                if p.kind[i] != Kind::Fluid {
                    return None;
                }
                let (x, y) = (p.x[i], p.y[i]);
                let at = || format!("fluid particle {} at ({x:.4}, {y:.4}) m", p.id[i]);
                let (mx, my) = (self.grid.ax.delta(x - b[i][0]), self.grid.ay.delta(y - b[i][1]));
                let moved = (mx * mx + my * my).sqrt();
                let what = if ![x, y, p.u[i], p.v[i], p.rho[i]].iter().all(|v| v.is_finite()) {
                    format!("{}: non-finite state (u = {}, v = {}, rho = {})", at(), p.u[i], p.v[i], p.rho[i])
                } else if (p.rho[i] - rho0).abs() > MAX_DENSITY_ERROR * rho0 {
                    format!(
                        "{}: density {:.2} kg/m^3 is {:.1}% from rho0 (bound {:.0}%)",
                        at(),
                        p.rho[i],
                        100.0 * (p.rho[i] - rho0) / rho0,
                        100.0 * MAX_DENSITY_ERROR
                    )
                } else if moved > 0.5 * skin {
                    format!("{}: moved {moved:.3e} m since the neighbour lists were built, beyond half their skin", at())
                } else if let Some(side) = [
                    (x < x0 && closed(left), "left"),
                    (x > x1 && closed(right), "right"),
                    (y < y0 && closed(bottom), "bottom"),
                    (y > y1 && closed(top), "top"),
                ]
                .iter()
                .find(|c| c.0)
                .map(|c| c.1)
                {
                    format!("{} left the domain through its {side} side", at())
                } else {
                    return None;
                };
                Some((p.id[i], what))
            })
            .min_by_key(|b| b.0);
        if let Some((_, what)) = bad {
            return Err(Instability { t: self.t, step: self.step, what });
        }
        // Particles leave through open sides one by one, each legitimately: only their count
        // shows a box emptying.
        let Some(n) = n_fluid.filter(|_| self.n_fluid0 > 0) else {
            return Ok(());
        };
        if (n as f64) < MIN_FLUID_SHARE * self.n_fluid0 as f64 {
            let what = format!(
                "the fluid is draining out through the open sides: {n} fluid particles of the {} at the start \
                 (bound {:.0}%)",
                self.n_fluid0,
                100.0 * MIN_FLUID_SHARE
            );
            return Err(Instability { t: self.t, step: self.step, what });
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A fluid particle a step carried past a wall line is put back on it with its velocity
    /// into the wall taken off and its velocity along it kept; one inside is left alone. A
    /// side without a wall (the open air over a free surface) holds nothing back, and there a
    /// particle beyond the line has escaped, for the stability check to report.
    #[test]
    fn walls_hold_fluid_off_their_lines_and_open_air_does_not() {
        let sc = crate::scene::load("hydrostatic", &[]).unwrap().scene;
        let mut s = Solver::new(&sc);
        s.step(f64::INFINITY).unwrap();
        let fluid: Vec<usize> = (0..s.parts.len()).filter(|&i| s.parts.kind[i] == Kind::Fluid).collect();
        let (a, b, c) = (fluid[0], fluid[1], fluid[2]);
        let dx = sc.resolution.dx;
        let state = |s: &Solver, i: usize| [s.parts.x[i], s.parts.y[i], s.parts.u[i], s.parts.v[i]];
        let c0 = state(&s, c);
        // Into the bed, and sideways; into the left wall at its corner with the bed.
        (s.parts.y[a], s.parts.u[a], s.parts.v[a]) = (-0.1 * dx, 0.3, -0.2);
        (s.parts.x[b], s.parts.y[b], s.parts.u[b], s.parts.v[b]) = (-0.2 * dx, -0.1 * dx, -0.5, 0.1);
        assert_eq!(s.hold_off_walls(), 2);
        assert_eq!(s.wall_contacts(), 0, "counted by the step that calls it");
        assert_eq!(state(&s, a)[1..], [0.0, 0.3, 0.0]);
        assert_eq!(state(&s, b), [0.0, 0.0, 0.0, 0.1]);
        assert_eq!(state(&s, c), c0, "inside: untouched");
        assert_eq!(s.hold_off_walls(), 0, "on the line is inside");

        // Above the open air's line: not held, and reported as gone.
        let top = sc.domain.y[1] + 0.01 * dx;
        (s.parts.y[c], s.parts.v[c]) = (top, 1.0);
        s.built_at = (0..s.parts.len()).map(|i| [s.parts.x[i], s.parts.y[i]]).collect();
        assert_eq!(s.hold_off_walls(), 0);
        assert_eq!(s.parts.y[c], top);
        let e = s.check(None).unwrap_err();
        assert!(e.what.contains("left the domain through its top side"), "{}", e.what);
    }

    /// A still tank needs no contact over its first acoustic crossings; a particle driven at
    /// the bed at 1 m/s from 0.01 dx above it is held off it by the next step, and counted.
    #[test]
    fn a_still_tank_needs_no_contact_and_one_driven_at_the_bed_gets_one() {
        let sc = crate::scene::load("hydrostatic", &[]).unwrap().scene;
        let mut s = Solver::new(&sc);
        s.run_to(0.2).unwrap();
        assert_eq!(s.wall_contacts(), 0);
        let i = (0..s.parts.len())
            .filter(|&i| s.parts.kind[i] == Kind::Fluid)
            .min_by(|&a, &b| s.parts.y[a].total_cmp(&s.parts.y[b]));
        let i = i.unwrap();
        let id = s.parts.id[i];
        // Moved this far, the step rebuilds its lists (and may reorder the particles).
        (s.parts.y[i], s.parts.v[i]) = (0.01 * s.dx, -1.0);
        s.step(f64::INFINITY).unwrap();
        assert_eq!(s.wall_contacts(), 1);
        let i = s.parts.id.iter().position(|&j| j == id).unwrap();
        assert!(s.parts.y[i] == 0.0 && s.parts.v[i] == 0.0, "{} {}", s.parts.y[i], s.parts.v[i]);
    }
}
