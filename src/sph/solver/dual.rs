//! Dual-criteria time stepping (Zhang, Rezavand & Hu, J. Comput. Phys. 2020): an advection
//! step, sized so that no particle moves more than [`ADVECTION_CFL`] h, takes the particle
//! configuration once (pass 1, the frozen pairs of [`Pairs`], the background balance and the
//! acoustic damping), and within it acoustic sub-steps, each a Stormer-Verlet step at the
//! acoustic limit, advance positions, velocities and densities with the sums of [`acoustic`]
//! over the frozen pairs.
//! The open boundaries, shifting and the stability checks act once an advection step.

use rayon::prelude::*;

use super::Solver;
use super::step::hold_off;
use crate::sph::acoustic;
use crate::sph::equations;
use crate::sph::integrator;
use crate::sph::model;
use crate::sph::snapshot::Kind;

/// The advection step's bound on a particle's displacement, in h (SPHinXsys' 0.25).
pub const ADVECTION_CFL: f64 = 0.25;

impl Solver {
    /// Sub-steps of an advection step `dt` whose speeds start at most `v_max` and whose
    /// accelerations were at most `a_max`: each within the acoustic limit
    /// cfl h / (c0 + v_max + a_max dt) and the body-force limit 0.25 sqrt(h / a_max).
    pub(super) fn acoustic_substeps(&self, dt: f64, v_max: f64, a_max: f64) -> usize {
        let h = self.model.kernel.h();
        let v = v_max + a_max * dt;
        let [acoustic, _, force] = integrator::step_limits(self.cfl, 1.0, h, self.model.c0, 0.0, v, a_max);
        ((dt / acoustic.min(force)).ceil() as usize).max(1)
    }

    /// One advection step of length `dt` in `n` equal acoustic sub-steps. Returns the seconds
    /// spent in the updates.
    pub(super) fn dual_step(&mut self, dt: f64, n: usize) -> f64 {
        let t1 = std::time::Instant::now();
        equations::volumes(&self.model, &self.parts, &mut self.vol);
        self.pairs.build(&self.model, &self.parts, &self.vol, &self.grid, self.moved, &mut self.aux);
        self.walls_from_aux();
        self.work.time_pass1 += t1.elapsed().as_secs_f64();
        // The background balance alone, kept for the sub-steps.
        self.rates.clear();
        self.rates.resize(self.parts.len(), [0.0; 3]);
        self.balance_background();
        self.damp_acoustics(true);
        self.balance.clone_from(&self.rates);
        // The first half-drift takes Drho from the last sub-step, as a Verlet step does.
        self.packed.resize(self.parts.len(), acoustic::State::default());
        let n_fluid = self.parts.kind.par_iter().with_min_len(4096).filter(|&&k| k == Kind::Fluid).count();
        let sub = dt / n as f64;
        let mut int_time = 0.0;
        for _ in 0..n {
            int_time += self.acoustic_substep(sub);
            self.work.rhs_evaluations += 1;
            self.work.particle_updates += n_fluid as u64;
        }
        self.a_max_last = self.maxima().1;
        int_time
    }

    /// One Stormer-Verlet sub-step of the frozen configuration (the scheme of
    /// `verlet_step`): half-drift, walls' pressure, momentum, kick and half-drift, continuity,
    /// the density's half-drift and the walls' hold, with each particle's updates of a stage
    /// in one pass. Returns the seconds spent in the updates.
    fn acoustic_substep(&mut self, dt: f64) -> f64 {
        let m = self.model;
        let (rho0, c0, pbg) = (m.rho0, m.c0, m.p_background);
        let t1 = std::time::Instant::now();
        {
            // Half-drift of the fluid's positions and densities; every volume and packed state.
            let p = &mut self.parts;
            let moving = (&mut p.x, &mut p.y, &mut p.rho, &mut p.p, &p.u, &p.v, &p.drho);
            (moving, &p.kind, &p.mass, &mut self.vol, &mut self.packed)
                .into_par_iter()
                .with_min_len(2048)
                .for_each(|((x, y, rho, pr, &u, &v, &drho), &k, &mass, vol, st)| {
                    if k == Kind::Fluid {
                        let s = integrator::verlet_drift(&[*x, *y, u, v, *rho], drho, dt);
                        (*x, *y, *rho) = (s[0], s[1], s[4]);
                        *pr = model::pressure(*rho, rho0, c0);
                    }
                    *vol = equations::volume(&m, mass, *rho, k);
                    *st = acoustic::State { p: *pr + pbg, u, v, vol: *vol, rho: *rho };
                });
        }
        let mut int_time = t1.elapsed().as_secs_f64();
        let t1 = std::time::Instant::now();
        acoustic::walls(&m, &self.parts, &self.pairs, &mut self.wall_pressure);
        let p = &mut self.parts;
        (&mut p.p, &mut p.rho, &p.kind, &self.wall_pressure, &mut self.packed)
            .into_par_iter()
            .with_min_len(2048)
            .for_each(|(pr, rho, &k, w, st)| {
                if k == Kind::Wall {
                    [*pr, *rho] = *w;
                    (st.p, st.rho) = (*pr + pbg, *rho);
                }
            });
        self.work.time_pass1 += t1.elapsed().as_secs_f64();
        let t1 = std::time::Instant::now();
        acoustic::momentum(&m, &self.parts, &self.packed, &self.pairs, &self.balance, &mut self.rates);
        self.work.time_pass2 += t1.elapsed().as_secs_f64();
        let t1 = std::time::Instant::now();
        {
            // Kick and the second half-drift of the positions; the packed velocities.
            let p = &mut self.parts;
            (&mut p.x, &mut p.y, &mut p.u, &mut p.v, &p.rho, &p.kind, &self.rates, &mut self.packed)
                .into_par_iter()
                .with_min_len(2048)
                .for_each(|(x, y, u, v, &rho, &k, r, st)| {
                    if k == Kind::Fluid {
                        let s = integrator::verlet_kick(&[*x, *y, *u, *v, rho], [r[0], r[1]], dt);
                        (*x, *y, *u, *v) = (s[0], s[1], s[2], s[3]);
                        (st.u, st.v) = (*u, *v);
                    }
                });
        }
        int_time += t1.elapsed().as_secs_f64();
        let t1 = std::time::Instant::now();
        acoustic::continuity(&m, &self.parts, &self.packed, &self.pairs, &mut self.rates);
        self.work.time_pass2 += t1.elapsed().as_secs_f64();
        let t1 = std::time::Instant::now();
        let walls = m.walls;
        let p = &mut self.parts;
        let contacts: u64 = (
            (&mut p.x, &mut p.y, &mut p.u, &mut p.v),
            &mut p.rho,
            &mut p.p,
            &mut p.drho,
            &p.kind,
            &self.rates,
        )
            .into_par_iter()
            .with_min_len(2048)
            .map(|((x, y, u, v), rho, pr, drho, &k, r)| {
                if k != Kind::Fluid {
                    return 0;
                }
                let s = integrator::verlet_density(&[*x, *y, *u, *v, *rho], r[2], dt);
                *rho = s[4];
                *pr = model::pressure(*rho, rho0, c0);
                *drho = r[2];
                hold_off(walls, x, y, u, v) as u64
            })
            .sum();
        self.wall_contacts += contacts;
        int_time + t1.elapsed().as_secs_f64()
    }
}
