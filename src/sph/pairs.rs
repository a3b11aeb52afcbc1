//! The particle configuration of one advection step of dual-criteria time stepping (Zhang,
//! Rezavand & Hu, J. Comput. Phys. 2020): each particle's neighbours within 2h at the step's
//! start, with what the acoustic sub-steps need of each pair, frozen over the step:
//! ```text
//! r_ab,  W_ab,  F_ab (grad_a W_ab = r_ab F_ab),  c_ab = (<grad rho>_a + <grad rho>_b) . r_ab F_ab,
//! ```
//! c_ab the density gradients' part of the diffusion's psi_ab F_ab (fluid-like b only).
//! Per particle: the volume relaxation's rate `volume_rate <e>_a` and whether the tensile
//! switch applies (lambda_min of pass 1). The advection step keeps every particle's
//! displacement within a quarter of h, so the frozen kernel stays within a few per cent of the
//! moving one, while pressure, density and velocity advance at the acoustic limit.
//!
//! Fluid particles hold all their neighbours; wall particles their fluid-like ones (the
//! weights of their pressure's extrapolation); buffer particles none.

use rayon::prelude::*;

use super::equations::{GradientSums, switch_applies};
use super::model::{INTERIOR_EIGENVALUE, Model, Viscosity, is_fluid_like};
use super::neighbours::CellGrid;
use super::particles::Particles;
use super::snapshot::Kind;
use super::walls;
use crate::scene::DensityDiffusion;

/// One pair (a, b) as seen from a, in single precision: a kernel's values need no more, and
/// the sums over them are taken in f64. 24 bytes.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
#[repr(C)]
pub struct Pair {
    /// b's index, with b's flags ([`FLUID_LIKE`], [`VISCOUS`], [`SWITCHED`]) in its top
    /// bits ([`Pair::index`], [`Pair::has`]).
    pub b: u32,
    /// r_ab (m).
    pub rx: f32,
    pub ry: f32,
    /// F_ab.
    pub f: f32,
    /// c_ab (zero where b is a wall).
    pub c: f32,
    /// Fluid a: F_ab / (r^2 + eta^2) of the artificial viscosity where b enters the viscous
    /// sum, else zero. Wall a: W_ab, the weight of its extrapolation.
    pub k: f32,
}

impl Pair {
    /// b's index.
    #[inline(always)]
    pub fn index(&self) -> usize {
        (self.b & INDEX_MASK) as usize
    }

    /// Whether b has the flag `flag`.
    #[inline(always)]
    pub fn has(&self, flag: u8) -> bool {
        self.b & ((flag as u32) << FLAG_SHIFT) != 0
    }
}

/// Where the flags sit in [`Pair::b`], and the index bits below them (the solver's particle
/// counts stay below 2^29).
const FLAG_SHIFT: u32 = 29;
const INDEX_MASK: u32 = (1 << FLAG_SHIFT) - 1;

/// Particles a block of the store serves (one parallel task of its build).
const BLOCK: usize = 256;

/// The pairs of `BLOCK` consecutive particles: particle a0 + i's are
/// `pairs[start[i]..start[i + 1]]`. Blocks are filled apart, so the build needs no count.
#[derive(Debug, Clone, Default)]
struct Block {
    start: Vec<u32>,
    pairs: Vec<Pair>,
}

/// The frozen configuration (see the module's notes).
#[derive(Debug, Clone, Default)]
pub struct Pairs {
    blocks: Vec<Block>,
    /// volume_rate <e>_a, the volume relaxation's Drho/Dt over rho_a (fluid only).
    pub relax: Vec<f64>,
    /// Whether the tensile switch acts on fluid particle a.
    pub tensile: Vec<bool>,
    /// What a particle is as a neighbour ([`FLUID_LIKE`], [`VISCOUS`], [`SWITCHED`]).
    flags: Vec<u8>,
    /// A wall particle's unit normal into the fluid ([`walls::normal`]; zero for others).
    pub normal: Vec<[f64; 2]>,
}

/// Flag: the neighbour carries fluid (not a wall).
pub const FLUID_LIKE: u8 = 1;
/// Flag: the neighbour enters the viscous sum (fluid-like, or a no-slip wall).
pub const VISCOUS: u8 = 2;
/// Flag: the tensile switch acts in pairs with the neighbour ([`switch_applies`]).
pub const SWITCHED: u8 = 4;

impl Pairs {
    /// Particle a's pairs.
    #[inline(always)]
    pub fn of(&self, a: usize) -> &[Pair] {
        let (blk, i) = (&self.blocks[a / BLOCK], a % BLOCK);
        &blk.pairs[blk.start[i] as usize..blk.start[i + 1] as usize]
    }

    /// Takes the configuration at the current positions, with pass 1 in the same neighbour
    /// walk: `aux` as [`super::equations::gradients_and_walls`] leaves it (fluid and buffers:
    /// [d rho/dx, d rho/dy, lambda_min, e], from the pairs' kernel values; walls: their
    /// extrapolated [p, rho, u, v]), to the bit. `vol` holds the volumes; no particle has moved
    /// more than `moved` since the grid's sort.
    pub fn build(
        &mut self,
        m: &Model,
        parts: &Particles,
        vol: &[f64],
        grid: &CellGrid,
        moved: f64,
        aux: &mut Vec<[f64; 4]>,
    ) {
        let n = parts.len();
        assert!(n <= INDEX_MASK as usize, "{n} particles: the pair store takes at most {INDEX_MASK}");
        let support = m.kernel.support();
        let (x, y) = (&parts.x[..], &parts.y[..]);
        self.flags.clear();
        self.flags.extend((0..n).map(|a| {
            let kind = parts.kind[a];
            let fluid = is_fluid_like(kind);
            (fluid as u8 * FLUID_LIKE)
                | ((fluid || parts.no_slip[a]) as u8 * VISCOUS)
                | (switch_applies(m, kind) as u8 * SWITCHED)
        }));
        self.normal.clear();
        self.normal.extend((0..n).map(|a| {
            if parts.kind[a] == Kind::Wall { walls::normal(m.walls, x[a], y[a]) } else { [0.0; 2] }
        }));
        // Walls hold their fluid-like neighbours, every other particle all of its own.
        let flags = &self.flags;
        let wall = |a: usize| parts.kind[a] == Kind::Wall;
        aux.resize(n, [0.0; 4]);
        self.blocks.resize_with(n.div_ceil(BLOCK), Block::default);
        self.blocks.par_iter_mut().zip(aux.par_chunks_mut(BLOCK)).enumerate().for_each(
            |(blk, (out, aux))| {
                let a0 = blk * BLOCK;
                out.start.clear();
                out.pairs.clear();
                out.start.push(0);
                for (i, g_out) in aux.iter_mut().enumerate() {
                    let a = a0 + i;
                    let tag = |b: usize| b as u32 | (flags[b] as u32) << FLAG_SHIFT;
                    if wall(a) {
                        // W_wf only, for the pressure's extrapolation.
                        grid.for_each_neighbour_moved(a, x, y, support, moved, |b, rx, ry, r2| {
                            if flags[b] & FLUID_LIKE != 0 {
                                let (rx, ry, w) = (rx as f32, ry as f32, m.kernel.w(r2.sqrt()) as f32);
                                out.pairs.push(Pair { b: tag(b), rx, ry, f: 0.0, c: 0.0, k: w });
                            }
                        });
                        *g_out = walls::extrapolate(m, parts, vol, grid, a);
                    } else {
                        let mut g = GradientSums::new(m, vol[a]);
                        let rho_a = parts.rho[a];
                        // Buffers take pass 1 only; the sub-steps sum over the fluid's pairs.
                        let keep = parts.kind[a] == Kind::Fluid;
                        grid.for_each_neighbour_moved(a, x, y, support, moved, |b, rx, ry, r2| {
                            let (w, f) = m.kernel.w_and_grad(r2.sqrt());
                            g.add(w, f * vol[b], vol[b], parts.rho[b] - rho_a, rx, ry);
                            if keep {
                                // k holds W_ab until `finish`.
                                let (rx, ry, w, f) = (rx as f32, ry as f32, w as f32, f as f32);
                                out.pairs.push(Pair { b: tag(b), rx, ry, f, c: 0.0, k: w });
                            }
                        });
                        *g_out = g.finish(m);
                    }
                    out.start.push(out.pairs.len() as u32);
                }
            },
        );
        self.finish(m, parts, vol, aux);
    }

    /// What needs pass 1 done everywhere: c_ab, k_ab, the volume relaxation's rate and the
    /// tensile switch of each fluid particle.
    fn finish(&mut self, m: &Model, parts: &Particles, vol: &[f64], aux: &[[f64; 4]]) {
        let n = parts.len();
        self.relax.resize(n, 0.0);
        self.tensile.resize(n, false);
        let with_gradient = m.diffusion == DensityDiffusion::Antuono;
        let with_relaxation = m.volume_rate > 0.0;
        let w0 = m.kernel.w(0.0);
        let eta2 = m.eta2();
        let artificial = matches!(m.viscosity, Viscosity::Artificial { .. });
        self.blocks
            .par_iter_mut()
            .zip(self.relax.par_chunks_mut(BLOCK))
            .zip(self.tensile.par_chunks_mut(BLOCK))
            .enumerate()
            .for_each(|(blk, ((out, relax), tensile))| {
                let a0 = blk * BLOCK;
                for (i, (relax, tensile)) in relax.iter_mut().zip(tensile.iter_mut()).enumerate() {
                    let a = a0 + i;
                    (*relax, *tensile) = (0.0, false);
                    let pairs = &mut out.pairs[out.start[i] as usize..out.start[i + 1] as usize];
                    if parts.kind[a] != Kind::Fluid {
                        continue;
                    }
                    let ga = [aux[a][0], aux[a][1]];
                    let (mut e_sum, mut w_sum) = (aux[a][3] * w0 * vol[a], w0 * vol[a]);
                    for pr in pairs {
                        let b = pr.index();
                        let (rx, ry, w, f) = (pr.rx as f64, pr.ry as f64, pr.k as f64, pr.f as f64);
                        pr.k = if artificial && pr.has(VISCOUS) {
                            (f / (rx * rx + ry * ry + eta2)) as f32
                        } else {
                            0.0
                        };
                        if !pr.has(FLUID_LIKE) {
                            continue;
                        }
                        if with_gradient {
                            pr.c = (((ga[0] + aux[b][0]) * rx + (ga[1] + aux[b][1]) * ry) * f) as f32;
                        }
                        e_sum += aux[b][3] * w * vol[b];
                        w_sum += w * vol[b];
                    }
                    *tensile = m.tensile_switch && aux[a][2] >= INTERIOR_EIGENVALUE;
                    if with_relaxation {
                        *relax = m.volume_rate * e_sum / w_sum;
                    }
                }
            });
    }
}
