//! The delta-SPH right-hand side, as small pure functions of one pair
//! or one particle, and the two neighbour passes that apply them over all particles.
//!
//! Pass 1 (`gradients_and_walls`): for fluid particles the renormalised density gradient
//! `<grad rho>^L_a`; for wall particles the dummy-particle extrapolation (walls.rs).
//! Pass 2 (`rates`): Drho/Dt (continuity + density diffusion) and Dv/Dt (pressure + viscosity
//! + body force) of every fluid particle.
//!
//! Notation: r_ab = r_a - r_b, grad_a W_ab = r_ab F(r) (kernel.rs), V_b = m_b / rho_b.

use rayon::prelude::*;

use super::model::{FULL_SUPPORT_EIGENVALUE, INTERIOR_EIGENVALUE, Model, Viscosity, is_fluid_like};
use super::neighbours::CellGrid;
use super::particles::Particles;
use super::snapshot::Kind;
use super::walls;
use crate::scene::DensityDiffusion;

/// The pressure pair term p_a + p_b, or p_b - p_a where p_a < 0 and the tensile-instability
/// switch is on (Marrone et al. 2011): repulsive pairs stay repulsive in tension.
#[inline(always)]
pub fn pressure_pair(pa: f64, pb: f64, tensile_switch: bool) -> f64 {
    if tensile_switch && pa < 0.0 { pb - pa } else { pa + pb }
}

/// psi_ab of the density diffusion: `2 (rho_b - rho_a) - (<grad rho>_a + <grad rho>_b) . r_ba`,
/// with r_ba = -r_ab; the Molteni form drops the gradient correction.
#[inline(always)]
pub fn psi(rho_a: f64, rho_b: f64, grad_a: [f64; 2], grad_b: [f64; 2], rab: [f64; 2]) -> f64 {
    2.0 * (rho_b - rho_a) + (grad_a[0] + grad_b[0]) * rab[0] + (grad_a[1] + grad_b[1]) * rab[1]
}

/// Solves M g = s for the symmetric 2x2 renormalisation matrix M = sum_b r_ba (x) grad_a W V_b
/// (M -> I for full support). Falls back to g = s where M is ill-conditioned (free surface,
/// few neighbours): det M below 1/4 or far from the identity.
#[inline(always)]
pub fn renormalise(m: [f64; 3], s: [f64; 2]) -> [f64; 2] {
    let det = m[0] * m[2] - m[1] * m[1];
    if det.abs() < 0.25 || !det.is_finite() {
        return s;
    }
    let inv = 1.0 / det;
    [inv * (m[2] * s[0] - m[1] * s[1]), inv * (m[0] * s[1] - m[1] * s[0])]
}

/// Particle volumes V = m / rho. A wall particle keeps its lattice volume m / rho0 = dx^2:
/// its extrapolated density (denser under a deep tank) would take part of the wall's share
/// out of the pressure sum, and the water column would sink.
pub fn volumes(m: &Model, parts: &Particles, vol: &mut Vec<f64>) {
    vol.resize(parts.len(), 0.0);
    (vol, &parts.mass, &parts.rho, &parts.kind)
        .into_par_iter()
        .with_min_len(4096)
        .for_each(|(v, &mass, &rho, &k)| *v = volume(m, mass, rho, k));
}

/// One particle's volume (see [`volumes`]).
#[inline(always)]
pub fn volume(m: &Model, mass: f64, rho: f64, kind: Kind) -> f64 {
    if kind == Kind::Wall { mass / m.rho0 } else { mass / rho }
}

/// Smallest eigenvalue of the symmetric 2x2 matrix [m0 m1; m1 m2].
#[inline(always)]
pub fn min_eigenvalue(m: [f64; 3]) -> f64 {
    let mean = 0.5 * (m[0] + m[2]);
    let d = (0.25 * (m[0] - m[2]) * (m[0] - m[2]) + m[1] * m[1]).sqrt();
    mean - d
}

/// The volume error e_a of particle a from its Shepard sum over a full lattice's,
/// `gamma = (V_a W(0) + sum_b V_b W_ab) / S_lattice` (V = m / rho, walls included):
/// ```text
/// e_a = gamma - 1        where lambda_min(M_a) >= FULL_SUPPORT_EIGENVALUE,
/// e_a = max(gamma - 1, 0) elsewhere,
/// ```
/// zero while the particles' spacing and their densities agree, positive where they crowd
/// closer than their densities say (a truncated support reads as a deficit that is none, so
/// there only crowding counts). The volume relaxation adds `rho_a <e>_a / tau` to Drho_a/Dt,
/// `<e>_a` e's Shepard average around a, which keeps the smooth drift and not the particle noise.
#[inline(always)]
pub fn volume_error(gamma: f64, lambda_min: f64) -> f64 {
    let e = gamma - 1.0;
    if lambda_min >= FULL_SUPPORT_EIGENVALUE { e } else { e.max(0.0) }
}

/// Pass 1's sums for a fluid particle a: the Shepard sum V_a W(0) + sum_b V_b W_ab, the
/// renormalisation matrix M = sum_b r_ba (x) grad_a W V_b and s = sum_b (rho_b - rho_a)
/// grad_a W V_b.
pub(super) struct GradientSums {
    shepard: f64,
    mm: [f64; 3],
    s: [f64; 2],
}

impl GradientSums {
    #[inline(always)]
    pub(super) fn new(m: &Model, vol_a: f64) -> Self {
        GradientSums { shepard: m.kernel.w(0.0) * vol_a, mm: [0.0; 3], s: [0.0; 2] }
    }

    /// One neighbour: W_ab, F_ab V_b, V_b, rho_b - rho_a and r_ab.
    #[inline(always)]
    pub(super) fn add(&mut self, w: f64, fvol: f64, vol_b: f64, drho: f64, rx: f64, ry: f64) {
        self.shepard += w * vol_b;
        // r_ba (x) r_ab F V_b = -r_ab (x) r_ab F V_b
        self.mm[0] -= rx * rx * fvol;
        self.mm[1] -= rx * ry * fvol;
        self.mm[2] -= ry * ry * fvol;
        let d = drho * fvol;
        self.s[0] += d * rx;
        self.s[1] += d * ry;
    }

    /// [d rho/dx, d rho/dy, lambda_min(M), e] (see [`gradients_and_walls`]).
    #[inline(always)]
    pub(super) fn finish(&self, m: &Model) -> [f64; 4] {
        let g =
            if m.diffusion == DensityDiffusion::Antuono { renormalise(self.mm, self.s) } else { [0.0; 2] };
        let lambda = min_eigenvalue(self.mm);
        [g[0], g[1], lambda, volume_error(self.shepard / m.lattice_shepard, lambda)]
    }
}

/// Neighbour b as the momentum sum sees it: position, velocity (a wall's ghost velocity),
/// density, pressure with the background, whether it is fluid-like and whether a wall is
/// no-slip.
#[derive(Clone, Copy)]
struct Neighbour {
    x: f64,
    y: f64,
    u: f64,
    v: f64,
    rho: f64,
    p: f64,
    fluid: bool,
    no_slip: bool,
}

impl Neighbour {
    /// Particle b with the state `[p, rho, u, v]` (its own, or a wall's extrapolated one) and
    /// the background pressure `pbg` added to p.
    #[inline(always)]
    fn new(parts: &Particles, b: usize, [p, rho, u, v]: [f64; 4], pbg: f64) -> Self {
        Neighbour {
            x: parts.x[b],
            y: parts.y[b],
            u,
            v,
            rho,
            p: p + pbg,
            fluid: is_fluid_like(parts.kind[b]),
            no_slip: parts.no_slip[b],
        }
    }
}

/// Whether the tensile switch of an interior particle applies in its pair with a neighbour of
/// kind `kb`: not with outflow particles in a tank (pressure strips under a free surface,
/// `tensile_at_outflow` false), whose particles their lanes move, where p_b - p_a stretched
/// fluid in tension further; elsewhere it does (without it an outlet draws fluid in tension in).
#[inline(always)]
pub(super) fn switch_applies(m: &Model, kb: Kind) -> bool {
    kb != Kind::Outflow || m.tensile_at_outflow
}

/// P_ab of the momentum sum: [`pressure_pair`] between fluid particles (the tensile switch
/// `switch_b`); against a wall, which pushes but never pulls (a fluid particle in tension
/// would be drawn through it), at least the impact pressure rho0 c0 u_n of a particle moving
/// into it (u_n its speed towards the wall: the Riemann pressure against its mirror state), a
/// floor for where the fluid's suction leaves the extrapolated wall pressure nil (only a floor:
/// added, it damps all normal motion).
#[inline(always)]
fn pressure_term(m: &Model, pa: f64, ua: f64, va: f64, b: &Neighbour, switch_b: bool) -> f64 {
    if b.fluid {
        pressure_pair(pa, b.p, switch_b)
    } else {
        let [nx, ny] = walls::normal(m.walls, b.x, b.y);
        wall_pressure_pair(m, pa, b.p, -(ua * nx + va * ny))
    }
}

/// P_ab against a wall of pressure `pw` for a fluid particle at pressure `pa` moving towards
/// it at `towards` (see [`pressure_term`]).
#[inline(always)]
pub(super) fn wall_pressure_pair(m: &Model, pa: f64, pw: f64, towards: f64) -> f64 {
    (pa.max(0.0) + pw).max(m.rho0 * m.c0 * towards)
}

/// pi_ab = (v_b - v_a) . r_ba / (r^2 + eta^2) of the artificial viscosity, from v_b - v_a.
#[inline(always)]
fn artificial_pi(du: f64, dv: f64, rx: f64, ry: f64, r2: f64, eta2: f64) -> f64 {
    -(du * rx + dv * ry) / (r2 + eta2)
}

/// Adds pi_ab grad_a W V_b of the viscous term to `fv` (fluid neighbours and no-slip walls).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn add_viscous(
    m: &Model,
    eta2: f64,
    ua: f64,
    va: f64,
    rho_a: f64,
    b: &Neighbour,
    rx: f64,
    ry: f64,
    r2: f64,
    fvol: f64,
    fv: &mut [f64; 2],
) {
    if b.fluid || b.no_slip {
        match m.viscosity {
            Viscosity::Artificial { .. } => {
                let pi = artificial_pi(b.u - ua, b.v - va, rx, ry, r2, eta2);
                fv[0] += pi * rx * fvol;
                fv[1] += pi * ry * fvol;
            }
            Viscosity::Laminar { .. } => {
                // (rho_a + rho_b) (r_ab . grad_a W) / r^2 v_ab V_b = (rho_a + rho_b) F v_ab V_b
                let c = (rho_a + b.rho) * fvol;
                fv[0] += c * (ua - b.u);
                fv[1] += c * (va - b.v);
            }
        }
    }
}

/// Du/Dt from the momentum sums: -fp / rho_a + visc fv + g.
#[inline(always)]
pub(super) fn acceleration(m: &Model, rho_a: f64, fp: [f64; 2], fv: [f64; 2]) -> [f64; 2] {
    let inv_rho = 1.0 / rho_a;
    let visc = match m.viscosity {
        Viscosity::Artificial { alpha_h_c0 } => alpha_h_c0 * m.rho0 * inv_rho,
        Viscosity::Laminar { nu } => nu * inv_rho,
    };
    [-fp[0] * inv_rho + visc * fv[0] + m.gravity[0], -fp[1] * inv_rho + visc * fv[1] + m.gravity[1]]
}

/// Pass 1: fills `aux` for every particle: fluid -> [d rho/dx, d rho/dy, lambda_min(M), e]
/// (the density gradient renormalised where the scheme needs it, zero otherwise; lambda_min
/// tells free-surface particles from interior ones; e the [`volume_error`]); wall -> [p, rho,
/// u, v] extrapolated from the fluid.
pub fn gradients_and_walls(
    m: &Model,
    parts: &Particles,
    vol: &[f64],
    grid: &CellGrid,
    aux: &mut Vec<[f64; 4]>,
) {
    let n = parts.len();
    aux.resize(n, [0.0; 4]);
    let support = m.kernel.support();
    let (x, y) = (&parts.x[..], &parts.y[..]);
    aux.par_iter_mut().enumerate().with_min_len(512).for_each(|(a, out)| {
        *out = match parts.kind[a] {
            Kind::Wall => walls::extrapolate(m, parts, vol, grid, a),
            _ => {
                let mut g = GradientSums::new(m, vol[a]);
                // Walls count: their extrapolated densities continue the fluid's hydrostatic
                // gradient, so the renormalised gradient stays exact next to a wall.
                grid.for_each_neighbour(a, x, y, support, |b, rx, ry, r2| {
                    let (w, f) = m.kernel.w_and_grad(r2.sqrt());
                    g.add(w, f * vol[b], vol[b], parts.rho[b] - parts.rho[a], rx, ry);
                });
                g.finish(m)
            }
        };
    });
}

/// The walls' extrapolated [p, rho, u, v] ([`walls::extrapolate`]) into `out` (other
/// particles' entries are zero): the wall half of pass 1, for [`gradients_and_momentum`].
pub fn walls_extrapolated(
    m: &Model,
    parts: &Particles,
    vol: &[f64],
    grid: &CellGrid,
    out: &mut Vec<[f64; 4]>,
) {
    out.resize(parts.len(), [0.0; 4]);
    out.par_iter_mut().enumerate().with_min_len(512).for_each(|(a, o)| {
        *o = if parts.kind[a] == Kind::Wall { walls::extrapolate(m, parts, vol, grid, a) } else { [0.0; 4] };
    });
}

/// Pass 1 of the fluid and the buffers (`aux`, as [`gradients_and_walls`]) and the momentum sum
/// of the fluid (`rates[a][0..2]`, zero for other particles, as [`momentum`]) in one neighbour
/// pass, for the Verlet step, whose momentum sum is taken at pass 1's state. `walls` holds the
/// walls' extrapolated state ([`walls_extrapolated`]), which the momentum sum uses, while
/// `parts` still holds their previous one, which the density gradient uses, as when the passes
/// run apart; each sum is theirs to the bit. The tensile switch, which needs lambda_min of
/// pass 1, is summed both ways and chosen at the end. Wall entries of `aux` are left as found.
pub fn gradients_and_momentum(
    m: &Model,
    parts: &Particles,
    vol: &[f64],
    grid: &CellGrid,
    walls: &[[f64; 4]],
    aux: &mut Vec<[f64; 4]>,
    rates: &mut Vec<[f64; 3]>,
) {
    let n = parts.len();
    aux.resize(n, [0.0; 4]);
    rates.resize(n, [0.0; 3]);
    let support = m.kernel.support();
    let eta2 = m.eta2();
    let pbg = m.p_background;
    let (x, y) = (&parts.x[..], &parts.y[..]);
    aux.par_iter_mut().zip(rates.par_iter_mut()).enumerate().with_min_len(512).for_each(|(a, (g_out, r))| {
        let kind_a = parts.kind[a];
        if kind_a == Kind::Wall {
            *r = [0.0; 3];
            return;
        }
        let fluid_a = kind_a == Kind::Fluid;
        let (ua, va, rho_a, pa) = (parts.u[a], parts.v[a], parts.rho[a], parts.p[a] + pbg);
        let mut g = GradientSums::new(m, vol[a]);
        let (mut fp, mut fp_switched, mut fv) = ([0.0; 2], [0.0; 2], [0.0; 2]);
        grid.for_each_neighbour(a, x, y, support, |b, rx, ry, r2| {
            let (w, f) = m.kernel.w_and_grad(r2.sqrt());
            let fvol = f * vol[b];
            g.add(w, fvol, vol[b], parts.rho[b] - rho_a, rx, ry);
            if !fluid_a {
                return;
            }
            let kb = parts.kind[b];
            let state =
                if is_fluid_like(kb) { [parts.p[b], parts.rho[b], parts.u[b], parts.v[b]] } else { walls[b] };
            let nb = Neighbour::new(parts, b, state, pbg);
            let pab = pressure_term(m, pa, ua, va, &nb, false);
            fp[0] += pab * rx * fvol;
            fp[1] += pab * ry * fvol;
            if m.tensile_switch {
                let pab = if switch_applies(m, kb) { pressure_term(m, pa, ua, va, &nb, true) } else { pab };
                fp_switched[0] += pab * rx * fvol;
                fp_switched[1] += pab * ry * fvol;
            }
            add_viscous(m, eta2, ua, va, rho_a, &nb, rx, ry, r2, fvol, &mut fv);
        });
        *g_out = g.finish(m);
        if fluid_a {
            let tensile = m.tensile_switch && g_out[2] >= INTERIOR_EIGENVALUE;
            let [du, dv] = acceleration(m, rho_a, if tensile { fp_switched } else { fp }, fv);
            (r[0], r[1]) = (du, dv);
        } else {
            *r = [0.0; 3];
        }
    });
}

/// Pass 2: `rates[a] = [du/dt, dv/dt, drho/dt]` for every fluid particle (zero for others).
/// `aux` is pass 1's output. `MOM` and `CONT` select the momentum and continuity sums (the
/// Verlet scheme takes them at different states); a sum left out keeps its slot of `rates`.
#[inline(always)]
fn rates_impl<const MOM: bool, const CONT: bool>(
    m: &Model,
    parts: &Particles,
    vol: &[f64],
    grid: &CellGrid,
    aux: &[[f64; 4]],
    rates: &mut Vec<[f64; 3]>,
) {
    let n = parts.len();
    rates.resize(n, [0.0; 3]);
    let support = m.kernel.support();
    let eta2 = m.eta2();
    let (x, y) = (&parts.x[..], &parts.y[..]);
    let with_gradient = m.diffusion == DensityDiffusion::Antuono;
    let with_diffusion = m.diffusion != DensityDiffusion::None;
    let with_relaxation = m.volume_rate > 0.0;
    rates.par_iter_mut().enumerate().with_min_len(512).for_each(|(a, out)| {
        if parts.kind[a] != Kind::Fluid {
            *out = [0.0; 3];
            return;
        }
        let pbg = m.p_background;
        let (ua, va, rho_a, pa) = (parts.u[a], parts.v[a], parts.rho[a], parts.p[a] + pbg);
        let grad_a = if with_gradient { [aux[a][0], aux[a][1]] } else { [0.0; 2] };
        // The tensile switch acts inside the fluid only: at a free surface the truncated
        // kernel makes p_b - p_a pull surface particles in tension apart.
        let tensile = m.tensile_switch && aux[a][2] >= INTERIOR_EIGENVALUE;
        let mut div = 0.0; // sum_b (v_b - v_a) . grad_a W V_b
        let mut diff = 0.0; // sum_b psi_ab (r_ba . grad_a W) / r^2 V_b = -sum psi F V_b
        let mut fp = [0.0; 2]; // sum_b P_ab grad_a W V_b
        let mut fv = [0.0; 2]; // sum_b pi_ab grad_a W V_b
        // The volume error's Shepard average over the fluid, sum_b e_b W_ab V_b / sum_b W_ab V_b
        // (not summed where the relaxation is off, as in coflow-jet).
        let w0 = m.kernel.w(0.0) * vol[a];
        let (mut e_sum, mut w_sum) = (aux[a][3] * w0, w0);
        grid.for_each_neighbour(a, x, y, support, |b, rx, ry, r2| {
            let kb = parts.kind[b];
            let (w, f) = m.kernel.w_and_grad(r2.sqrt());
            let vol = vol[b];
            let fvol = f * vol;
            let (ub, vb) = (parts.u[b], parts.v[b]);
            let fluid_b = is_fluid_like(kb);
            if CONT && fluid_b && with_relaxation {
                e_sum += aux[b][3] * w * vol;
                w_sum += w * vol;
            }
            if CONT {
                // Continuity: walls are static, so their velocity there is zero.
                let (cu, cv) = if fluid_b { (ub - ua, vb - va) } else { (-ua, -va) };
                div += (cu * rx + cv * ry) * fvol;
            }
            // Density diffusion between fluid particles only: walls neither gain nor lose
            // mass, and a fluid-wall flux would feed back into the near-wall rows.
            if CONT && fluid_b && with_diffusion {
                let grad_b = if with_gradient { [aux[b][0], aux[b][1]] } else { [0.0; 2] };
                diff -= psi(rho_a, parts.rho[b], grad_a, grad_b, [rx, ry]) * fvol;
            }
            if !MOM {
                return;
            }
            let switch_b = tensile && switch_applies(m, kb);
            let nb = Neighbour::new(parts, b, [parts.p[b], parts.rho[b], ub, vb], pbg);
            let pab = pressure_term(m, pa, ua, va, &nb, switch_b);
            fp[0] += pab * rx * fvol;
            fp[1] += pab * ry * fvol;
            add_viscous(m, eta2, ua, va, rho_a, &nb, rx, ry, r2, fvol, &mut fv);
        });
        if MOM {
            [out[0], out[1]] = acceleration(m, rho_a, fp, fv);
        }
        if CONT {
            out[2] = -rho_a * div
                + m.diffusion_coef * diff
                + if with_relaxation { m.volume_rate * rho_a * e_sum / w_sum } else { 0.0 };
        }
    });
}

/// Particle-shifting displacement of fluid particle a over one step dt (Sun et al. 2017):
/// ```text
/// dr_a = -K CFL Ma (2h)^2 sum_b [1 + R (W_ab / W(dx))^n] grad_a W_ab V_b,   CFL Ma = dt max|v| / h,
/// ```
/// R = 0.2, n = 4, K the scene's `physics.shifting_strength` (`k_cfl_ma` = K CFL Ma), limited to
/// 0.05 dx a step. Applied only where the kernel is fully supported (Shepard sum
/// sum_b V_b W_ab + V_a W(0) >= 0.95; a truncated kernel pulls surface particles outwards) and
/// out of reach of inflow and outflow buffers, whose lattice the zones impose; walls count as
/// neighbours, so no particle is shifted into a wall. CFL Ma from the step itself makes the
/// displacement a velocity times dt, the same whatever the step size.
pub fn shifting(
    m: &Model,
    parts: &Particles,
    vol: &[f64],
    grid: &CellGrid,
    dx: f64,
    k_cfl_ma: f64,
    out: &mut Vec<[f64; 2]>,
) {
    const R: f64 = 0.2;
    let n = parts.len();
    out.resize(n, [0.0; 2]);
    let support = m.kernel.support();
    let h = m.kernel.h();
    let inv_wdx = 1.0 / m.kernel.w(dx);
    let coef = -k_cfl_ma * 4.0 * h * h;
    let limit = 0.05 * dx;
    let (x, y) = (&parts.x[..], &parts.y[..]);
    out.par_iter_mut().enumerate().with_min_len(512).for_each(|(a, o)| {
        if parts.kind[a] != Kind::Fluid {
            *o = [0.0; 2];
            return;
        }
        let mut shep = m.kernel.w(0.0) * vol[a];
        let mut s = [0.0; 2];
        let mut near_buffer = false;
        grid.for_each_neighbour(a, x, y, support, |b, rx, ry, r2| {
            near_buffer |= matches!(parts.kind[b], Kind::Inflow | Kind::Outflow);
            let (w, f) = m.kernel.w_and_grad(r2.sqrt());
            let vol = vol[b];
            shep += w * vol;
            let q = w * inv_wdx;
            let c = (1.0 + R * q * q * q * q) * f * vol;
            s[0] += c * rx;
            s[1] += c * ry;
        });
        if shep < 0.95 || near_buffer {
            *o = [0.0; 2];
            return;
        }
        let d = [coef * s[0], coef * s[1]];
        let len = d[0].hypot(d[1]);
        *o = if len > limit { [d[0] * limit / len, d[1] * limit / len] } else { d };
    });
}

/// Pass 2, momentum only: `rates[a][0..2]` (see [`rates_impl`]).
pub fn momentum(
    m: &Model,
    parts: &Particles,
    vol: &[f64],
    grid: &CellGrid,
    aux: &[[f64; 4]],
    rates: &mut Vec<[f64; 3]>,
) {
    rates_impl::<true, false>(m, parts, vol, grid, aux, rates)
}

/// Pass 2, continuity only: `rates[a][2]` (see [`rates_impl`]).
pub fn continuity(
    m: &Model,
    parts: &Particles,
    vol: &[f64],
    grid: &CellGrid,
    aux: &[[f64; 4]],
    rates: &mut Vec<[f64; 3]>,
) {
    rates_impl::<false, true>(m, parts, vol, grid, aux, rates)
}

/// Pass 2 (see [`rates_impl`]).
pub fn rates(
    m: &Model,
    parts: &Particles,
    vol: &[f64],
    grid: &CellGrid,
    aux: &[[f64; 4]],
    rates: &mut Vec<[f64; 3]>,
) {
    rates_impl::<true, true>(m, parts, vol, grid, aux, rates)
}

#[cfg(test)]
mod tests {
    use super::super::kernel::Kernel;
    use super::super::model::density;
    use super::*;

    /// A still, wall-less model on a lattice of spacing dx: laminar viscosity, no density
    /// diffusion, no volume relaxation, the tensile switch on everywhere.
    fn lattice_model(kernel: Kernel, rho0: f64, c0: f64, dx: f64) -> Model {
        Model {
            kernel,
            rho0,
            c0,
            viscosity: Viscosity::Laminar { nu: 1e-3 },
            diffusion_coef: 0.0,
            diffusion: DensityDiffusion::None,
            tensile_switch: true,
            tensile_at_outflow: true,
            gravity: [0.0; 2],
            walls: [f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY],
            p_background: 0.0,
            volume_rate: 0.0,
            lattice_shepard: kernel.lattice_shepard(dx),
        }
    }

    /// A neighbour grid over [0, side]^2 with a margin, `parts` sorted into it.
    fn sorted_grid(parts: &mut Particles, kernel: Kernel, side: f64) -> CellGrid {
        use super::super::neighbours::Axis;
        use super::super::particles::PermuteScratch;
        let axis = || Axis::new(-1.0, side + 1.0, kernel.support(), false);
        let mut grid = CellGrid::new(axis(), axis());
        grid.set_range(kernel.support());
        let order = grid.sort(&parts.x, &parts.y).to_vec();
        parts.permute(&order, &mut PermuteScratch::default());
        grid.build_lists(&parts.x, &parts.y);
        grid
    }

    /// psi vanishes for a linear density field with its exact gradient: the renormalised
    /// diffusion leaves a hydrostatic gradient alone.
    #[test]
    fn psi_zero_on_linear_field() {
        let g = [0.3, -2.0];
        let (ra, rb) = ([0.1, 0.2], [0.13, 0.17]);
        let rho = |r: [f64; 2]| 1000.0 + g[0] * r[0] + g[1] * r[1];
        let rab = [ra[0] - rb[0], ra[1] - rb[1]];
        assert!(psi(rho(ra), rho(rb), g, g, rab).abs() < 1e-12);
        // The Molteni form does not.
        assert!(psi(rho(ra), rho(rb), [0.0; 2], [0.0; 2], rab).abs() > 1e-3);
    }

    #[test]
    fn renormalise_inverts_and_falls_back() {
        let m = [2.0, 0.5, 1.0];
        let g = renormalise(m, [1.0, 2.0]);
        assert!((m[0] * g[0] + m[1] * g[1] - 1.0).abs() < 1e-12);
        assert!((m[1] * g[0] + m[2] * g[1] - 2.0).abs() < 1e-12);
        assert_eq!(renormalise([0.1, 0.0, 0.1], [1.0, 2.0]), [1.0, 2.0]);
    }

    /// The volume error counts a deficit only where the support is full.
    #[test]
    fn volume_error_trusts_a_deficit_only_in_a_full_support() {
        assert!((volume_error(1.03, 0.98) - 0.03).abs() < 1e-12);
        assert!((volume_error(0.97, 0.98) + 0.03).abs() < 1e-12);
        assert_eq!(volume_error(0.9, 0.6), 0.0);
        assert!((volume_error(1.02, 0.6) - 0.02).abs() < 1e-12);
    }

    /// A lattice of particles 2 % closer than their lattice volume dx^2 says (their densities
    /// still rho0): pass 1 reads the crowding as e = gamma - 1 (4.0 %: 1 / 0.98^2 - 1 = 4.1 %,
    /// less the kernel's lattice error), and pass 2 adds the relaxation rho0 <e> / tau to
    /// Drho/Dt at the lattice's centre (<e> = e there), where continuity and diffusion add
    /// nothing (the fluid is still and uniform).
    #[test]
    fn crowded_lattice_gains_density_at_its_volume_error() {
        use super::super::particles::ParticleInit;
        let (dx, rho0, c0, hdx, n) = (1.0, 1000.0, 10.0, 1.33, 15);
        let spacing = 0.98 * dx;
        let mut parts = Particles::default();
        for i in 0..n {
            for j in 0..n {
                let (x, y) = (i as f64 * spacing, j as f64 * spacing);
                parts.push(ParticleInit::at_rest(x, y, 0.0, rho0, dx, Kind::Fluid));
            }
        }
        let kernel = Kernel::new(hdx * dx);
        let tau = 0.5;
        let m = Model {
            diffusion_coef: 0.1 * hdx * dx * c0,
            diffusion: DensityDiffusion::Antuono,
            volume_rate: 1.0 / tau,
            ..lattice_model(kernel, rho0, c0, dx)
        };
        let grid = sorted_grid(&mut parts, kernel, n as f64 * spacing);
        let (mut vol, mut aux, mut out) = (Vec::new(), Vec::new(), Vec::new());
        volumes(&m, &parts, &mut vol);
        gradients_and_walls(&m, &parts, &vol, &grid, &mut aux);
        rates(&m, &parts, &vol, &grid, &aux, &mut out);
        let mid = 0.5 * (n - 1) as f64 * spacing;
        let c = (0..parts.len())
            .find(|&i| (parts.x[i] - mid).abs() < 1e-9 && (parts.y[i] - mid).abs() < 1e-9)
            .unwrap();
        let expect =
            kernel.lattice_shepard(spacing) / (spacing * spacing) * dx * dx / m.lattice_shepard - 1.0;
        assert!((aux[c][3] - expect).abs() < 1e-12, "e = {} (expected {expect})", aux[c][3]);
        assert!((expect - 0.040).abs() < 0.001, "{expect}");
        assert!((out[c][2] - rho0 * expect / tau).abs() < 1e-9 * rho0, "Drho/Dt {}", out[c][2]);
        // A corner particle's support is truncated: no deficit is read into it.
        let corner = (0..parts.len()).find(|&i| parts.x[i] == 0.0 && parts.y[i] == 0.0).unwrap();
        assert_eq!(aux[corner][3], 0.0);
    }

    /// Fluid in tension (p = -100 Pa) beside an outflow strip at +50 Pa: with the switch on
    /// in pairs with outflow particles the fluid particle next to the strip is pushed away from
    /// it (p_b - p_a = 150 Pa), without it drawn in (p_a + p_b = -50 Pa), its pairs with the
    /// uniform fluid adding nothing either way (p_b - p_a = 0).
    #[test]
    fn tensile_switch_at_outflow_pushes_off_or_draws_in() {
        use super::super::particles::ParticleInit;
        let (dx, rho0, c0, hdx, n) = (1.0, 1000.0, 10.0, 1.33, 15);
        let kernel = Kernel::new(hdx * dx);
        let mut parts = Particles::default();
        for i in 0..n {
            for j in 0..n {
                let (kind, p) = if i >= 10 { (Kind::Outflow, 50.0) } else { (Kind::Fluid, -100.0) };
                let (x, y) = (i as f64 * dx, j as f64 * dx);
                parts.push(ParticleInit::at_rest(x, y, p, density(p, rho0, c0), dx, kind));
            }
        }
        let grid = sorted_grid(&mut parts, kernel, n as f64 * dx);
        let a = (0..parts.len()).find(|&i| parts.x[i] == 9.0 && parts.y[i] == 7.0).unwrap();
        let ax = |at_outflow: bool| {
            let m = Model { tensile_at_outflow: at_outflow, ..lattice_model(kernel, rho0, c0, dx) };
            let (mut vol, mut aux, mut out) = (Vec::new(), Vec::new(), Vec::new());
            volumes(&m, &parts, &mut vol);
            gradients_and_walls(&m, &parts, &vol, &grid, &mut aux);
            assert!(aux[a][2] >= INTERIOR_EIGENVALUE, "an interior particle: {}", aux[a][2]);
            rates(&m, &parts, &vol, &grid, &aux, &mut out);
            out[a][0]
        };
        let (off, onto) = (ax(true), ax(false));
        assert!(off < 0.0 && onto > 0.0, "pushed off {off}, drawn in {onto} (m/s^2)");
        assert!((off / onto + 3.0).abs() < 1e-9, "the pairs' ratio 150 / -50: {}", off / onto);
    }

    #[test]
    fn tensile_switch() {
        assert_eq!(pressure_pair(-1.0, 3.0, true), 4.0);
        assert_eq!(pressure_pair(-1.0, 3.0, false), 2.0);
        assert_eq!(pressure_pair(1.0, 3.0, true), 4.0);
    }
}
