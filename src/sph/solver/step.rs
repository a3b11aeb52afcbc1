//! The step: neighbours -> sums -> integrate -> shifting -> walls -> checks -> open boundaries.

use rayon::prelude::*;

use super::{Instability, Solver};
use crate::scene::Integrator;
use crate::sph::equations;
use crate::sph::integrator::{self, State};
use crate::sph::model;
use crate::sph::open_boundary;
use crate::sph::particles::Particles;
use crate::sph::snapshot::Kind;

/// Steps the neighbour skin is sized for where lists are kept over steps: the fastest in
/// `jetsph bench` (longer lists cost more than the searches they save).
const SKIN_STEPS: f64 = 3.0;

/// The widest skin of dual-criteria time stepping, in h: wide enough for an advection step's
/// displacements (the grid's cells serve the open boundaries and shifting after the step's
/// motion; no lists are built under it).
const DUAL_SKIN: f64 = 1.0;

impl Solver {
    /// Sorts the particles by cell (for a range of 2h + skin) so neighbours are close in memory
    /// and the grid serves every stage of the step.
    pub(super) fn sort_by_cell(&mut self) {
        let t0 = std::time::Instant::now();
        if self.keeps_lists() {
            self.wrap_positions();
        }
        self.skin_used = self.skin;
        self.grid.set_range(self.model.kernel.support() + self.skin);
        let order = self.grid.sort(&self.parts.x, &self.parts.y);
        self.parts.permute(order, &mut self.scratch);
        // Dual-criteria stepping walks the neighbours once an advection step, into its pairs:
        // lists would cost what they save.
        if self.integrator != Integrator::Dual {
            self.grid.build_lists(&self.parts.x, &self.parts.y);
        }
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
    pub(super) fn keeps_lists(&self) -> bool {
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

    /// Pass 1 at the current state: volumes, density gradients, and the walls' extrapolated
    /// pressure, density and ghost velocity.
    fn pass1(&mut self) {
        let t1 = std::time::Instant::now();
        equations::volumes(&self.model, &self.parts, &mut self.vol);
        equations::gradients_and_walls(&self.model, &self.parts, &self.vol, &self.grid, &mut self.aux);
        self.walls_from_aux();
        self.work.time_pass1 += t1.elapsed().as_secs_f64();
    }

    /// The walls' extrapolated [p, rho, u, v] that pass 1 left in `aux` into their particles.
    pub(super) fn walls_from_aux(&mut self) {
        let p = &mut self.parts;
        for (i, aux) in self.aux.iter().enumerate() {
            if p.kind[i] == Kind::Wall {
                [p.p[i], p.rho[i], p.u[i], p.v[i]] = *aux;
            }
        }
    }

    /// The walls' extrapolated state (`wall_state`) into their particles and `aux`, as
    /// [`Self::pass1`] leaves them.
    fn take_wall_state(&mut self) {
        let p = &mut self.parts;
        for (i, w) in self.wall_state.iter().enumerate() {
            if p.kind[i] == Kind::Wall {
                self.aux[i] = *w;
                [p.p[i], p.rho[i], p.u[i], p.v[i]] = *w;
            }
        }
    }

    /// Removes the background pressure's mean pull beside pressure strips from the momentum
    /// rates ([`open_boundary::balance_background`]).
    pub(super) fn balance_background(&mut self) {
        let t1 = std::time::Instant::now();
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
        self.work.time_boundaries += t1.elapsed().as_secs_f64();
    }

    /// Adds the acoustic damping's -gamma grad phi to the fluid's momentum rates
    /// ([`crate::sph::damping`]), where the scene has it, the velocity divergence summed over
    /// the advection step's frozen pairs (`from_pairs`) or over the grid; booked with the sums.
    pub(super) fn damp_acoustics(&mut self, from_pairs: bool) {
        let Some(d) = &self.damping else { return };
        let t1 = std::time::Instant::now();
        let (p, vol, div) = (&self.parts, &self.vol, &mut self.divergence);
        if from_pairs {
            crate::sph::acoustic::divergence(p, vol, &self.pairs, div);
        } else {
            crate::sph::damping::divergence(&self.model, p, vol, &self.grid, div);
        }
        d.add(p, vol, div, &mut self.rates);
        self.work.time_pass2 += t1.elapsed().as_secs_f64();
    }

    /// Counts one right-hand-side evaluation over the fluid.
    fn count_evaluation(&mut self) {
        self.work.rhs_evaluations += 1;
        self.work.particle_updates += self.parts.kind.iter().filter(|&&k| k == Kind::Fluid).count() as u64;
    }

    /// One evaluation of the right-hand side at the current state into `self.rates`.
    fn evaluate(&mut self) {
        self.pass1();
        let t1 = std::time::Instant::now();
        equations::rates(&self.model, &self.parts, &self.vol, &self.grid, &self.aux, &mut self.rates);
        self.work.time_pass2 += t1.elapsed().as_secs_f64();
        self.balance_background();
        self.damp_acoustics(false);
        self.count_evaluation();
    }

    /// One Stormer-Verlet step with the density as a position-like variable:
    /// ```text
    /// r' = r^n + dt/2 v^n,  rho' = rho^n + dt/2 Drho^n,
    /// v^{n+1} = v^n + dt a(r', rho', v^n),
    /// r^{n+1} = r' + dt/2 v^{n+1},  rho^{n+1} = rho' + dt/2 Drho(r^{n+1}, rho', v^{n+1}),
    /// ```
    /// one pass 1 and one momentum sum at the half state, one continuity sum at the end, whose
    /// Drho serves the next step's first half-drift (`parts.drho`). Returns the seconds spent
    /// in the updates.
    fn verlet_step(&mut self, dt: f64) -> f64 {
        let (rho0, c0) = (self.model.rho0, self.model.c0);
        let t1 = std::time::Instant::now();
        let drho = std::mem::take(&mut self.parts.drho);
        Self::update(&mut self.parts, rho0, c0, |i, s| integrator::verlet_drift(s, drho[i], dt));
        self.parts.drho = drho;
        let mut int_time = t1.elapsed().as_secs_f64();
        // Pass 1 and the momentum sum at the half state, in one neighbour pass after the walls'.
        let t1 = std::time::Instant::now();
        let (m, p) = (&self.model, &self.parts);
        equations::volumes(m, p, &mut self.vol);
        equations::walls_extrapolated(m, p, &self.vol, &self.grid, &mut self.wall_state);
        self.work.time_pass1 += t1.elapsed().as_secs_f64();
        let t1 = std::time::Instant::now();
        let (w, aux) = (&self.wall_state, &mut self.aux);
        equations::gradients_and_momentum(m, p, &self.vol, &self.grid, w, aux, &mut self.rates);
        self.take_wall_state();
        self.work.time_pass2 += t1.elapsed().as_secs_f64();
        self.balance_background();
        self.damp_acoustics(false);
        let t1 = std::time::Instant::now();
        let rates = &self.rates;
        Self::update(&mut self.parts, rho0, c0, |i, s| {
            integrator::verlet_kick(s, [rates[i][0], rates[i][1]], dt)
        });
        int_time += t1.elapsed().as_secs_f64();
        // The volumes stay those of rho': the kick changes no density.
        let t1 = std::time::Instant::now();
        equations::continuity(&self.model, &self.parts, &self.vol, &self.grid, &self.aux, &mut self.rates);
        self.work.time_pass2 += t1.elapsed().as_secs_f64();
        self.count_evaluation();
        let t1 = std::time::Instant::now();
        let rates = &self.rates;
        Self::update(&mut self.parts, rho0, c0, |i, s| integrator::verlet_density(s, rates[i][2], dt));
        self.keep_verlet_rates();
        int_time + t1.elapsed().as_secs_f64()
    }

    /// Keeps what the next Verlet step starts from: each particle's Drho (`parts.drho`) and the
    /// largest |a| (for its step size).
    fn keep_verlet_rates(&mut self) {
        self.keep_drho();
        self.a_max_last = self.maxima().1;
    }

    /// `parts.drho` from the continuity sum in `rates`.
    fn keep_drho(&mut self) {
        let (p, r) = (&mut self.parts, &self.rates);
        p.drho.par_iter_mut().zip(r).with_min_len(4096).for_each(|(d, r)| *d = r[2]);
    }

    /// Before Verlet's first step: one full evaluation gives Drho^0 and the largest |a|.
    /// Particles created later (buffers, nozzle lanes) start with Drho = 0.
    pub(super) fn verlet_start(&mut self) {
        self.evaluate();
        self.keep_verlet_rates();
        self.verlet_ready = true;
    }

    /// Replaces each fluid particle's state s by `f(i, s)` in place (pressure from the
    /// equation of state). Positions are wrapped into the period only at the end of a step
    /// (the neighbour lists' image shifts assume positions continuous since the last sort).
    pub(super) fn update(
        parts: &mut Particles,
        rho0: f64,
        c0: f64,
        f: impl Fn(usize, &State) -> State + Sync,
    ) {
        let p = parts;
        (&mut p.x, &mut p.y, &mut p.u, &mut p.v, &mut p.rho, &mut p.p, &p.kind)
            .into_par_iter()
            .enumerate()
            .with_min_len(1024)
            .for_each(|(i, (x, y, u, v, rho, pr, k))| {
                if *k == Kind::Fluid {
                    let s = f(i, &[*x, *y, *u, *v, *rho]);
                    [*x, *y, *u, *v, *rho] = s;
                    *pr = model::pressure(s[4], rho0, c0);
                }
            });
    }

    fn state_of(p: &Particles, i: usize) -> State {
        [p.x[i], p.y[i], p.u[i], p.v[i], p.rho[i]]
    }

    /// Largest |v| and |a| over the fluid (rates must be current). Squares are compared and
    /// one root taken at the end (cheaper than a `hypot` per particle).
    pub(super) fn maxima(&self) -> (f64, f64) {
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

    /// Largest |v| over the fluid and the buffers.
    pub(super) fn v_max(&self) -> f64 {
        let p = &self.parts;
        (0..p.len())
            .into_par_iter()
            .with_min_len(4096)
            .filter(|&i| p.kind[i] != Kind::Wall)
            .map(|i| p.u[i] * p.u[i] + p.v[i] * p.v[i])
            .reduce(|| 0.0, f64::max)
            .sqrt()
    }

    /// Advances by one adaptive step, never past `t_max`. On instability the state is left as
    /// it was found after the failing step and the reason returned.
    pub fn step(&mut self, t_max: f64) -> Result<(), Instability> {
        let (dt, v_max, a_max) = self.begin_step(t_max);
        let verlet = self.integrator == Integrator::Verlet;
        let dual = self.integrator == Integrator::Dual;
        let t_int = std::time::Instant::now();
        let n = self.parts.len();
        if !verlet && !dual {
            let p = &self.parts;
            self.s0.clear();
            self.s0.extend((0..n).map(|i| Self::state_of(p, i)));
        }
        let mut int_time = t_int.elapsed().as_secs_f64();
        match self.integrator {
            Integrator::Verlet => int_time += self.verlet_step(dt),
            Integrator::Dual => {
                let n = self.acoustic_substeps(dt, v_max, a_max);
                int_time += self.dual_step(dt, n);
            }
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
            self.work.time_shifting += t1.elapsed().as_secs_f64();
        }
        self.work.time_integrate += int_time;
        self.end_step(dt, v_max, a_max)
    }

    /// A step's start: the schedule's changes and the marks due, the sound speed following the
    /// jet, the lane ramps finished, the neighbours refreshed; returns the step's dt (never
    /// past `t_max`, nor past a schedule change) and the largest |v| and |a| it starts from.
    pub(super) fn begin_step(&mut self, t_max: f64) -> (f64, f64, f64) {
        // Schedule changes apply at their time: the step before one ends on it.
        let t_max = match self.apply_schedule() {
            Some(t) if t < t_max => t,
            _ => t_max,
        };
        self.apply_marks();
        let t1 = std::time::Instant::now();
        self.follow_sound_speed();
        self.finish_lane_ramps();
        self.work.time_boundaries += t1.elapsed().as_secs_f64();
        self.refresh_neighbours();
        let (v_max, a_max) = if matches!(self.integrator, Integrator::Verlet | Integrator::Dual) {
            if !self.verlet_ready {
                self.verlet_start();
            }
            (self.v_max(), self.a_max_last)
        } else {
            self.evaluate();
            self.maxima()
        };
        (self.plan_step(v_max, a_max, t_max), v_max, a_max)
    }

    /// A step's end, once its integration (and shifting) moved the particles by dt: the walls'
    /// hold, the clock, the stability check, then the open boundaries.
    pub(super) fn end_step(&mut self, dt: f64, v_max: f64, a_max: f64) -> Result<(), Instability> {
        let t1 = std::time::Instant::now();
        if !self.keeps_lists() {
            self.wrap_positions();
        }
        self.wall_contacts += self.hold_off_walls();
        self.last_reach = self.reach(dt, v_max, a_max);
        self.t += dt;
        self.dt = dt;
        self.step += 1;
        // The fluid count, for the drain check and the tank's volume; only open sides change it.
        let n_fluid = (!self.open_sides.is_empty())
            .then(|| self.parts.kind.par_iter().with_min_len(4096).filter(|&&k| k == Kind::Fluid).count());
        let checked = self.check(n_fluid);
        self.work.time_checks += t1.elapsed().as_secs_f64();
        checked?;
        if !self.zones.is_empty() || !self.open_sides.is_empty() {
            let t1 = std::time::Instant::now();
            let m = &self.model;
            let flows = open_boundary::entrainment_flows(&self.zones, self.t, self.nu);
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
            // The fluid's volume over the start's, each particle holding its lattice volume dx^2
            // (by count, not mass: heavier bed water coming in for lighter surface water going
            // out keeps the mass while the volume falls).
            let excess = n_fluid.map_or(0.0, |n| (n as f64 - self.n_fluid0 as f64) * self.dx * self.dx);
            self.excess_integral += excess * dt;
            open_boundary::hold_discharge(
                &mut self.parts,
                &self.zones,
                &self.imposed,
                self.depth,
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
            self.work.time_boundaries += t1.elapsed().as_secs_f64();
        }
        Ok(())
    }

    /// The step's dt from the speeds and accelerations at its start, never past `t_max`, and
    /// the skin of the coming sort (`self.skin`): the advection step under dual-criteria
    /// stepping, else the acoustic, viscous and body-force limits; cut so that 1.5 times its
    /// displacement bound ([`Self::reach`]) stays within what is left of half the skin.
    pub(super) fn plan_step(&mut self, v_max: f64, a_max: f64, t_max: f64) -> f64 {
        let dual = self.integrator == Integrator::Dual;
        let h = self.model.kernel.h();
        let (k_visc, nu) = (self.model.viscosity.dt_factor(), self.model.viscosity.nu());
        let mut dt = if dual {
            let u_ref = self.model.c0 / self.rule.sound.mach_factor;
            integrator::advection_step(super::dual::ADVECTION_CFL, k_visc, h, nu, v_max.max(u_ref), a_max)
        } else {
            integrator::time_step(self.cfl, k_visc, h, self.model.c0, nu, v_max, a_max)
        };
        // Keep the step's displacement within a third of the neighbour skin (half is the
        // limit; the margin covers stage velocities above the step-start ones), and size the
        // next step's skin to what this one needed.
        let reach = |dt: f64| self.reach(dt, v_max, a_max);
        // Where lists are kept over steps, the skin is sized for about three of them.
        // An advection step takes its configuration once, so its lists serve it alone.
        let steps = if self.keeps_lists() && !dual { SKIN_STEPS } else { 1.0 };
        let widest = if dual { DUAL_SKIN } else { 0.5 };
        let skin = (3.3 * steps * reach(dt)).clamp(0.1 * h, widest * h);
        // 1.5 reach within what is left of half the skin (the whole third of it after a build).
        let room = (0.5 * self.skin_used - self.moved) / 1.5;
        if reach(dt) > room {
            let c = room - self.shift_bound();
            dt = dt.min(2.0 * c / (v_max + (v_max * v_max + 4.0 * a_max * c).sqrt()));
        }
        self.skin = skin;
        if self.t + dt > t_max {
            dt = (t_max - self.t).max(0.0);
        } else if self.t + 1.5 * dt > t_max {
            // Split what is left in two rather than leave a sliver of a step.
            dt = 0.5 * (t_max - self.t);
        }
        dt
    }

    /// The bound dt (max|v| + max|a| dt) + shifting's on a particle's displacement in a step.
    pub(super) fn reach(&self, dt: f64, v_max: f64, a_max: f64) -> f64 {
        dt * (v_max + a_max * dt) + self.shift_bound()
    }

    /// Shifting adds at most 0.05 dx to a particle's displacement in a step.
    fn shift_bound(&self) -> f64 {
        if self.shifting { 0.05 * self.dx } else { 0.0 }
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
    /// Returns how many were. Needed because the dummies' extrapolated pressure resists a
    /// particle only as far as its neighbours are denser, and one can pass between them.
    fn hold_off_walls(&mut self) -> u64 {
        let walls = self.model.walls;
        let p = &mut self.parts;
        (&mut p.x, &mut p.y, &mut p.u, &mut p.v, &p.kind)
            .into_par_iter()
            .with_min_len(4096)
            .map(|(x, y, u, v, k)| (*k == Kind::Fluid && hold_off(walls, x, y, u, v)) as u64)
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

    /// Advances to `t_end` (or until unstable).
    pub fn run_to(&mut self, t_end: f64) -> Result<(), Instability> {
        while self.t < t_end {
            self.step(t_end)?;
        }
        Ok(())
    }
}

/// [`Solver::hold_off_walls`] for one fluid particle inside the wall lines `walls` =
/// [x_min, x_max, y_min, y_max]: whether it was put back.
#[inline(always)]
pub(super) fn hold_off(walls: [f64; 4], x: &mut f64, y: &mut f64, u: &mut f64, v: &mut f64) -> bool {
    let [x0, x1, y0, y1] = walls;
    if *x >= x0 && *x <= x1 && *y >= y0 && *y <= y1 {
        return false;
    }
    let (cx, cy) = (x.clamp(x0, x1), y.clamp(y0, y1));
    if cx != *x {
        *u = if cx == x0 { u.max(0.0) } else { u.min(0.0) };
    }
    if cy != *y {
        *v = if cy == y0 { v.max(0.0) } else { v.min(0.0) };
    }
    (*x, *y) = (cx, cy);
    true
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

    /// Marks belong to particles: the fluid in a box is marked (walls in it are not), the same
    /// particles (by id) stay marked over steps that sort and reorder them, in the snapshot's
    /// `mark` column too, a second mark of the same box adds none, and clearing removes all.
    #[test]
    fn marks_follow_their_particles() {
        // A narrow tank with its jet: the particles are sorted anew every step.
        let set =
            ["domain.x=[-0.1,0.1]".to_string(), "fluid.blocks=[{x=[-0.1,0.1],y=[0.0,0.2]}]".to_string()];
        let sc = crate::scene::load("tank-bottom-jet", &set).unwrap().scene;
        let mut s = Solver::new(&sc);
        let n = s.mark_fluid_in([-1.0, -0.05], [-1.0, 0.1]);
        let ids = |s: &Solver| {
            let snap = s.snapshot();
            let mut v: Vec<u64> = (0..snap.len()).filter(|&i| snap.marked(i)).map(|i| snap.id[i]).collect();
            v.sort();
            v
        };
        let before = ids(&s);
        assert!(n > 0 && before.len() == n, "{n} marked, {} in the snapshot", before.len());
        let snap = s.snapshot();
        assert!(
            (0..snap.len()).all(|i| !snap.marked(i) || snap.kind[i] == Kind::Fluid),
            "walls are not marked"
        );
        s.run_to(0.01).unwrap();
        assert!(s.steps() > 5);
        assert_eq!(ids(&s), before);
        assert_eq!(s.mark_fluid_in([-1.0, -0.05], [-1.0, 0.1]), 0, "already marked");
        s.clear_marks();
        assert_eq!(s.marked(), 0);
        assert!(ids(&s).is_empty());
    }

    /// A still tank needs no contact over its first acoustic crossings; a particle driven at
    /// the bed at 1 m/s from 0.01 dx above it is held off it by the next step, and counted
    /// once. A Verlet step ends with it on the bed at rest; dual-criteria stepping holds it at
    /// its first sub-step, and the bed's pressure moves it off over the others.
    #[test]
    fn a_still_tank_needs_no_contact_and_one_driven_at_the_bed_gets_one() {
        for integrator in ["verlet", "dual"] {
            let set = [format!("time.integrator={integrator}")];
            let sc = crate::scene::load("hydrostatic", &set).unwrap().scene;
            let mut s = Solver::new(&sc);
            s.run_to(0.2).unwrap();
            assert_eq!(s.wall_contacts(), 0, "{integrator}");
            let i = (0..s.parts.len())
                .filter(|&i| s.parts.kind[i] == Kind::Fluid)
                .min_by(|&a, &b| s.parts.y[a].total_cmp(&s.parts.y[b]));
            let i = i.unwrap();
            let id = s.parts.id[i];
            // Moved this far, the step rebuilds its lists (and may reorder the particles).
            (s.parts.y[i], s.parts.v[i]) = (0.01 * s.dx, -1.0);
            s.step(f64::INFINITY).unwrap();
            assert_eq!(s.wall_contacts(), 1, "{integrator}");
            let i = s.parts.id.iter().position(|&j| j == id).unwrap();
            let (y, v) = (s.parts.y[i], s.parts.v[i]);
            if integrator == "verlet" {
                assert!(y == 0.0 && v == 0.0, "{y} {v}");
            } else {
                assert!((0.0..0.01 * s.dx).contains(&y) && v > 0.0, "{y} {v}");
            }
        }
    }
}
