//! One simulation: the particles, the neighbour grid and the scratch buffers of the scheme,
//! stepped by [`Solver::step`]: neighbours -> sums -> integrate -> stability checks.

use rayon::prelude::*;

use super::equations::{self, Model, Viscosity};
use super::integrator::{self, State};
use super::kernel::Kernel;
use super::neighbours::{Axis, CellGrid};
use super::open_boundary;
use super::particles::{Particles, PermuteScratch};
use super::setup;
use super::snapshot::{Kind, Snapshot};
use crate::scene::{Integrator, Scene, Side};

/// Largest |rho - rho0| / rho0 a weakly compressible run tolerates before it is declared
/// unstable: ten times the 1 % the sound-speed rule aims at.
pub const MAX_DENSITY_ERROR: f64 = 0.1;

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
    mass_in: f64,
    mass_out: f64,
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
    dx: f64,
    zones: Vec<open_boundary::Zone>,
    open_sides: Vec<open_boundary::Side>,
    imposed: open_boundary::ImposedPressure,
}

impl Solver {
    /// Builds the particles of a validated scene.
    pub fn new(scene: &Scene) -> Self {
        let res = &scene.resolution;
        let h = res.h_over_dx * res.dx;
        let kernel = Kernel::new(h);
        let c0 = setup::sound_speed(scene);
        let viscosity = match scene.fluid.nu {
            Some(nu) => Viscosity::Laminar { nu },
            None => Viscosity::Artificial { alpha_h_c0: scene.fluid.alpha * h * c0 },
        };
        let model = Model {
            kernel,
            rho0: scene.fluid.rho0,
            c0,
            viscosity,
            diffusion_coef: scene.physics.delta * h * c0,
            diffusion: scene.physics.density_diffusion,
            tensile_switch: scene.physics.tensile_switch,
            gravity: scene.fluid.gravity,
            walls: [scene.domain.x[0], scene.domain.x[1], scene.domain.y[0], scene.domain.y[1]],
            p_background: scene.physics.background_pressure,
        };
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
            mass_in: 0.0,
            mass_out: 0.0,
            work: Work::default(),
            aux: Vec::new(),
            vol: Vec::new(),
            rates: Vec::new(),
            s0: Vec::new(),
            acc: Vec::new(),
            scratch: PermuteScratch::default(),
            shift: Vec::new(),
            shifting: scene.physics.shifting,
            dx: res.dx,
            zones: open_boundary::zones(scene, layers),
            open_sides: open_boundary::open_sides(scene),
            imposed: setup::imposed_pressure(scene, c0),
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

    pub fn snapshot(&self) -> Snapshot {
        self.parts.snapshot(self.t, self.step)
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
        self.skin_used = self.skin;
        self.grid.set_range(self.model.kernel.support() + self.skin);
        let order = self.grid.sort(&self.parts.x, &self.parts.y);
        self.parts.permute(order, &mut self.scratch);
        self.grid.build_lists(&self.parts.x, &self.parts.y);
        self.work.time_neighbours += t0.elapsed().as_secs_f64();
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

    /// Largest |v| and |a| over the fluid (rates must be current).
    fn maxima(&self) -> (f64, f64) {
        let p = &self.parts;
        (0..p.len())
            .into_par_iter()
            .with_min_len(4096)
            .filter(|&i| p.kind[i] != Kind::Wall)
            .map(|i| {
                let r = &self.rates[i];
                (p.u[i].hypot(p.v[i]), r[0].hypot(r[1]))
            })
            .reduce(|| (0.0, 0.0), |a, b| (a.0.max(b.0), a.1.max(b.1)))
    }

    /// Advances by one adaptive step, never past `t_max`. On instability the state is left as
    /// it was found after the failing step and the reason returned.
    pub fn step(&mut self, t_max: f64) -> Result<(), Instability> {
        self.sort_by_cell();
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
        let reach = |dt: f64| dt * (v_max + a_max * dt) + shift;
        self.skin = (3.3 * reach(dt)).clamp(0.1 * h, 0.5 * h);
        if 3.0 * reach(dt) > self.skin_used {
            let c = self.skin_used / 3.0 - shift;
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
            let mach = v_max / self.model.c0;
            equations::shifting(&self.model, &self.parts, &self.vol, &self.grid, self.dx, mach, &mut shift);
            let p = &mut self.parts;
            (&mut p.x, &mut p.y, &shift).into_par_iter().with_min_len(1024).for_each(|(x, y, d)| {
                *x += d[0];
                *y += d[1];
            });
            self.shift = shift;
            self.work.time_sums += t1.elapsed().as_secs_f64();
        }
        self.wrap_positions();
        self.work.time_integrate += int_time;
        self.t += dt;
        self.dt = dt;
        self.step += 1;
        self.check()?;
        if !self.zones.is_empty() || !self.open_sides.is_empty() {
            let m = &self.model;
            open_boundary::extrapolate_buffers(
                &mut self.parts,
                &self.zones,
                &self.grid,
                &m.kernel,
                m.gravity,
                m.rho0,
                m.c0,
            );
            let ex = open_boundary::exchange(
                &mut self.parts,
                &self.zones,
                &self.open_sides,
                self.t,
                dt,
                self.dx,
                &self.imposed,
            );
            self.mass_in += ex.mass_in;
            self.mass_out += ex.mass_out;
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

    /// Moves every fluid particle to `f(s0, ds/dt)`, from its saved state and the current
    /// rates, in place (the step loop neither allocates nor copies states).
    fn stage_and_store(&mut self, f: impl Fn(&State, &State) -> State + Sync) {
        let (s0, rates) = (&self.s0, &self.rates);
        Self::update(&mut self.parts, self.model.rho0, self.model.c0, |i, cur| {
            f(&s0[i], &integrator::derivative(cur, &rates[i]))
        });
    }

    /// Advances to `t_end` (or until unstable).
    pub fn run_to(&mut self, t_end: f64) -> Result<(), Instability> {
        while self.t < t_end {
            self.step(t_end)?;
        }
        Ok(())
    }

    /// Stability checks on the fluid: finite values, density within bounds, inside the domain.
    /// Reports the first offending particle (lowest id) so the message is reproducible.
    fn check(&self) -> Result<(), Instability> {
        let p = &self.parts;
        let rho0 = self.model.rho0;
        let ((x0, x1), (y0, y1)) =
            ((self.domain.0[0], self.domain.0[1]), (self.domain.1[0], self.domain.1[1]));
        let [left, right, bottom, top] = self.sides;
        let (s0, skin) = (&self.s0, self.skin_used);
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
                let moved = self.grid.ax.delta(x - s0[i][0]).hypot(self.grid.ay.delta(y - s0[i][1]));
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
                    format!("{}: moved {moved:.3e} m in one step, beyond the neighbour skin", at())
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
        match bad {
            None => Ok(()),
            Some((_, what)) => Err(Instability { t: self.t, step: self.step, what }),
        }
    }
}
