//! The sums of an acoustic sub-step of dual-criteria time stepping, over the frozen pairs of
//! the advection step ([`Pairs`]): the same terms as equations.rs, each pair's kernel values
//! taken from the store instead of the positions, every particle's state the current one.
//!
//! - [`walls`]: the walls' pressure p_w = [sum_f (p_f + rho_f g . r_wf) W_wf] / sum_f W_wf
//!   (their ghost velocities stay the advection step's);
//! - [`momentum`]: Dv/Dt = -sum_b P_ab grad_a W V_b / rho_a + viscous term + g, plus the
//!   background balance of the step;
//! - [`continuity`]: Drho/Dt = -rho_a sum_b v_ba . grad_a W V_b - delta h c0 sum_b psi_ab F V_b
//!   + rho_a volume_rate <e>_a, with psi_ab F_ab = 2 (rho_b - rho_a) F_ab + c_ab.

use rayon::prelude::*;

use super::equations::{acceleration, pressure_pair, wall_pressure_pair};
use super::model::{Model, Viscosity, density};
use super::pairs::{FLUID_LIKE, Pairs, SWITCHED, VISCOUS};
use super::particles::Particles;
use super::snapshot::Kind;
use super::walls;
use crate::scene::DensityDiffusion;

/// The walls' [p, rho] from the fluid's current pressures over the frozen weights, into
/// `out` (other particles' entries are left as found); a wall with no fluid in reach gets p = 0.
pub fn walls(m: &Model, parts: &Particles, pairs: &Pairs, out: &mut Vec<[f64; 2]>) {
    out.resize(parts.len(), [0.0; 2]);
    let g = m.gravity;
    out.par_iter_mut().enumerate().with_min_len(1024).for_each(|(w, o)| {
        if parts.kind[w] != Kind::Wall {
            return;
        }
        let (mut sp, mut sw) = (0.0, 0.0);
        for pr in pairs.of(w) {
            let f = pr.index();
            let wk = pr.k as f64;
            sp += (parts.p[f] + parts.rho[f] * (g[0] * pr.rx as f64 + g[1] * pr.ry as f64)) * wk;
            sw += wk;
        }
        let p = if sw > 0.0 { walls::pressure(m, sp, sw) } else { 0.0 };
        *o = [p, density(p, m.rho0, m.c0)];
    });
}

/// A neighbour's current state as the sums read it, packed in one cache line's share:
/// pressure with the background, velocity, volume, density.
#[derive(Debug, Clone, Copy, Default)]
#[repr(C)]
pub struct State {
    pub p: f64,
    pub u: f64,
    pub v: f64,
    pub vol: f64,
    pub rho: f64,
}

/// Every particle's [`State`] into `out`.
pub fn pack(m: &Model, parts: &Particles, vol: &[f64], out: &mut Vec<State>) {
    out.resize(parts.len(), State::default());
    let pbg = m.p_background;
    out.par_iter_mut().enumerate().with_min_len(4096).for_each(|(i, s)| {
        *s = State { p: parts.p[i] + pbg, u: parts.u[i], v: parts.v[i], vol: vol[i], rho: parts.rho[i] };
    });
}

/// `rates[a][0..2]` = Dv/Dt of every fluid particle (zero for others) plus `balance[a]`, the
/// background balance taken at the advection step's start; `state` from [`pack`].
pub fn momentum(
    m: &Model,
    parts: &Particles,
    state: &[State],
    pairs: &Pairs,
    balance: &[[f64; 3]],
    rates: &mut Vec<[f64; 3]>,
) {
    match m.viscosity {
        Viscosity::Artificial { .. } => momentum_impl::<false>(m, parts, state, pairs, balance, rates),
        Viscosity::Laminar { .. } => momentum_impl::<true>(m, parts, state, pairs, balance, rates),
    }
}

/// [`momentum`] for the artificial (`LAMINAR` false) or the laminar viscous term.
fn momentum_impl<const LAMINAR: bool>(
    m: &Model,
    parts: &Particles,
    state: &[State],
    pairs: &Pairs,
    balance: &[[f64; 3]],
    rates: &mut Vec<[f64; 3]>,
) {
    rates.resize(parts.len(), [0.0; 3]);
    rates.par_iter_mut().enumerate().with_min_len(512).for_each(|(a, out)| {
        if parts.kind[a] != Kind::Fluid {
            [out[0], out[1]] = [0.0; 2];
            return;
        }
        let sa = state[a];
        let tensile = pairs.tensile[a];
        let (mut fp, mut fv) = ([0.0; 2], [0.0; 2]);
        for pr in pairs.of(a) {
            let b = pr.index();
            let (rx, ry) = (pr.rx as f64, pr.ry as f64);
            let sb = &state[b];
            let fvol = pr.f as f64 * sb.vol;
            let pab = if pr.has(FLUID_LIKE) {
                pressure_pair(sa.p, sb.p, tensile && pr.has(SWITCHED))
            } else {
                let [nx, ny] = pairs.normal[b];
                wall_pressure_pair(m, sa.p, sb.p, -(sa.u * nx + sa.v * ny))
            };
            fp[0] += pab * rx * fvol;
            fp[1] += pab * ry * fvol;
            if LAMINAR {
                if pr.has(VISCOUS) {
                    let c = (sa.rho + sb.rho) * fvol;
                    fv[0] += c * (sa.u - sb.u);
                    fv[1] += c * (sa.v - sb.v);
                }
            } else {
                // pi_ab F_ab V_b, pi_ab = (v_b - v_a) . r_ba / (r^2 + eta^2), from k = F / (r^2 + eta^2).
                let c = -((sb.u - sa.u) * rx + (sb.v - sa.v) * ry) * pr.k as f64 * sb.vol;
                fv[0] += c * rx;
                fv[1] += c * ry;
            }
        }
        let [du, dv] = acceleration(m, sa.rho, fp, fv);
        [out[0], out[1]] = [du + balance[a][0], dv + balance[a][1]];
    });
}

/// `rates[a][2]` = Drho/Dt of every fluid particle (zero for others); `state` from [`pack`].
pub fn continuity(m: &Model, parts: &Particles, state: &[State], pairs: &Pairs, rates: &mut Vec<[f64; 3]>) {
    if m.diffusion == DensityDiffusion::None {
        continuity_impl::<false>(m, parts, state, pairs, rates)
    } else {
        continuity_impl::<true>(m, parts, state, pairs, rates)
    }
}

/// [`continuity`] with or without (`DIFFUSION`) the density diffusion.
fn continuity_impl<const DIFFUSION: bool>(
    m: &Model,
    parts: &Particles,
    state: &[State],
    pairs: &Pairs,
    rates: &mut Vec<[f64; 3]>,
) {
    rates.resize(parts.len(), [0.0; 3]);
    rates.par_iter_mut().enumerate().with_min_len(512).for_each(|(a, out)| {
        if parts.kind[a] != Kind::Fluid {
            out[2] = 0.0;
            return;
        }
        let sa = state[a];
        let (mut div, mut diff) = (0.0, 0.0);
        for pr in pairs.of(a) {
            let sb = &state[pr.index()];
            let (rx, ry, f) = (pr.rx as f64, pr.ry as f64, pr.f as f64);
            // Walls are static: their velocity in the continuity sum is zero.
            if pr.has(FLUID_LIKE) {
                div += ((sb.u - sa.u) * rx + (sb.v - sa.v) * ry) * f * sb.vol;
                if DIFFUSION {
                    diff -= (2.0 * (sb.rho - sa.rho) * f + pr.c as f64) * sb.vol;
                }
            } else {
                div -= (sa.u * rx + sa.v * ry) * f * sb.vol;
            }
        }
        out[2] = -sa.rho * div + m.diffusion_coef * diff + sa.rho * pairs.relax[a];
    });
}

/// The velocity divergence of every fluid particle over the frozen pairs, the continuity
/// sum's velocity part sum_b (v_b - v_a) . grad_a W V_b (walls static), at the current
/// velocities and volumes `vol` (0 for others): what [`crate::sph::damping`] projects.
pub fn divergence(parts: &Particles, vol: &[f64], pairs: &Pairs, out: &mut Vec<f64>) {
    out.resize(parts.len(), 0.0);
    out.par_iter_mut().enumerate().with_min_len(512).for_each(|(a, o)| {
        if parts.kind[a] != Kind::Fluid {
            *o = 0.0;
            return;
        }
        let (ua, va) = (parts.u[a], parts.v[a]);
        let mut div = 0.0;
        for pr in pairs.of(a) {
            let b = pr.index();
            let (rx, ry, f) = (pr.rx as f64, pr.ry as f64, pr.f as f64);
            let (cu, cv) = if pr.has(FLUID_LIKE) { (parts.u[b] - ua, parts.v[b] - va) } else { (-ua, -va) };
            div += (cu * rx + cv * ry) * f * vol[b];
        }
        *o = div;
    });
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sph::equations;
    use crate::sph::solver::Solver;

    /// Taken at the configuration's own state, the frozen sums are the grid passes' sums (to
    /// the f32 rounding of the pairs' values): the momentum and continuity rates of a tank with
    /// walls, a free surface, a jet's inflow and open ends, and the walls' pressure.
    #[test]
    fn frozen_sums_at_the_build_state_are_the_passes_sums() {
        let set =
            ["domain.x=[-0.1,0.1]".to_string(), "fluid.blocks=[{x=[-0.1,0.1],y=[0.0,0.2]}]".to_string()];
        let sc = crate::scene::load("tank-bottom-jet", &set).unwrap().scene;
        let mut s = Solver::new(&sc);
        s.run_to(0.05).unwrap();
        let (m, parts, grid) = s.parts_and_grid();
        let (mut vol, mut aux, mut expect) = (Vec::new(), Vec::new(), Vec::new());
        equations::volumes(m, parts, &mut vol);
        equations::gradients_and_walls(m, parts, &vol, grid, &mut aux);
        let mut pairs = Pairs::default();
        let mut aux2 = Vec::new();
        // The particles have moved since the step's sort: the whole block of cells (1 m).
        pairs.build(m, parts, &vol, grid, 1.0, &mut aux2);
        assert_eq!(aux, aux2, "pass 1 in the build is pass 1");
        // The walls' extrapolated state into a copy, as the step does before its sums.
        let mut parts = parts.clone();
        for (i, a) in aux.iter().enumerate() {
            if parts.kind[i] == Kind::Wall {
                [parts.p[i], parts.rho[i], parts.u[i], parts.v[i]] = *a;
            }
        }
        equations::rates(m, &parts, &vol, grid, &aux, &mut expect);
        let (mut state, mut got, mut wall) = (Vec::new(), Vec::new(), Vec::new());
        pack(m, &parts, &vol, &mut state);
        let balance = vec![[0.0; 3]; parts.len()];
        momentum(m, &parts, &state, &pairs, &balance, &mut got);
        continuity(m, &parts, &state, &pairs, &mut got);
        walls(m, &parts, &pairs, &mut wall);
        let (mut worst_a, mut worst_d, mut worst_p, mut n) = (0.0f64, 0.0f64, 0.0f64, 0);
        for i in 0..parts.len() {
            match parts.kind[i] {
                Kind::Fluid => {
                    let (e, g) = (expect[i], got[i]);
                    worst_a = worst_a.max((e[0] - g[0]).hypot(e[1] - g[1]));
                    worst_d = worst_d.max((e[2] - g[2]).abs());
                    n += 1;
                }
                Kind::Wall => worst_p = worst_p.max((wall[i][0] - parts.p[i]).abs()),
                _ => {}
            }
        }
        assert!(n > 1000);
        // f32 pair values: 6e-8 relative on sums of terms of |grad p| / rho ~ 10 m/s^2 and of
        // rho |div v| ~ 1e3 kg/m^3/s. Measured: 3.0e-5 m/s^2, 4.0e-5 kg/m^3/s, 3.2e-6 Pa.
        assert!(worst_a < 1e-4, "|a| differs by {worst_a} m/s^2");
        assert!(worst_d < 2e-4, "Drho/Dt differs by {worst_d} kg/m^3/s");
        assert!(worst_p < 1e-5, "a wall's pressure differs by {worst_p} Pa");
    }
}
