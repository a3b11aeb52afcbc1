//! Acoustic damping by a partial projection on a coarse grid.
//!
//! A weakly compressible fluid carries acoustic modes that a real liquid would hold at
//! kilohertz: in a tank 0.2 m deep at c0 = 14.6 m/s its bed-to-surface modes ring at 18 and
//! 55 Hz, with wavelengths of 30-100 h, where the local dissipations (density diffusion,
//! artificial viscosity, both ~ h c0 k^2) barely reach. Their velocity is irrotational and
//! compressive; the flow's is (nearly) solenoidal. So the velocity's gradient part is found on
//! a grid of cells [`CELLS_PER_DX`] dx wide and damped at the rate gamma:
//! ```text
//! laplacian phi = div u   (cells holding fluid),   Dv_a/Dt += -gamma grad phi (r_a),
//! ```
//! with grad phi . n = 0 on walls and phi = 0 at the free surface and open sides. div u is the
//! SPH divergence sum_b (v_b - v_a) . grad_a W V_b (the continuity sum's velocity part, walls
//! static) averaged over each cell. An acoustic mode's velocity is grad phi, and it decays at
//! gamma / 2 in amplitude whatever its wavelength; the jet's own divergence (its pressure
//! changes over c0^2, compact) gives a correction of order gamma b div u, 0.4 % of its
//! accelerations U0^2 / b at gamma = 100 / s (docs/physics.md, section 13).

use rayon::prelude::*;

use super::model::Model;
use super::neighbours::CellGrid;
use super::particles::Particles;
use super::snapshot::Kind;
use crate::scene::Side;

/// The coarse grid's cell width in particle spacings: about 16 particles a cell, so that the
/// cell means hold no particle noise, and still 10 cells over a 0.2 m deep tank at dx = 5 mm.
pub const CELLS_PER_DX: f64 = 4.0;

/// A cell is fluid where its fluid particles' volume fills at least this share of it.
const FLUID_SHARE: f64 = 0.5;

/// How the potential meets a face: walls pass no correction across (Neumann), the free
/// surface and open sides hold phi = 0 (Dirichlet).
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Copy, PartialEq)]
enum Face {
    Neumann,
    Dirichlet,
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Cell {
    Fluid,
    /// Holds walls or an inflow buffer and little fluid: the solid's side of the surface.
    Solid,
    /// Little fluid, no solid: air above the free surface.
    Air,
}

/// The damping's grid over the domain box and its faces' conditions.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, PartialEq)]
pub struct AcousticDamping {
    /// gamma (1/s).
    rate: f64,
    origin: [f64; 2],
    cell: [f64; 2],
    n: [usize; 2],
    /// [left, right, bottom, top].
    faces: [Face; 4],
}

/// [`AcousticDamping::stencil`]: the fluid cells, and each one's diagonal and links
/// (neighbour's unknown, weight; u32::MAX for none).
struct Stencil {
    cells: Vec<usize>,
    diag: Vec<f64>,
    link: Vec<[(u32, f64); 4]>,
}

impl Stencil {
    fn apply(&self, x: &[f64], out: &mut [f64]) {
        for (k, o) in out.iter_mut().enumerate() {
            let mut s = self.diag[k] * x[k];
            for &(j, w) in &self.link[k] {
                if j != u32::MAX {
                    s -= w * x[j as usize];
                }
            }
            *o = s;
        }
    }
}

impl AcousticDamping {
    /// The damping at `rate` over the domain box [x0, x1] x [y0, y1] with its sides; None where
    /// the rate is 0 (off). Periodic sides are refused by the scene's validation.
    pub fn new(rate: f64, domain: ([f64; 2], [f64; 2]), sides: [Side; 4], dx: f64) -> Option<Self> {
        if rate <= 0.0 {
            return None;
        }
        let (x, y) = domain;
        let width = CELLS_PER_DX * dx;
        let n = [
            ((x[1] - x[0]) / width).round().max(1.0) as usize,
            ((y[1] - y[0]) / width).round().max(1.0) as usize,
        ];
        let face = |s: Side| if s.is_wall() { Face::Neumann } else { Face::Dirichlet };
        Some(AcousticDamping {
            rate,
            origin: [x[0], y[0]],
            cell: [(x[1] - x[0]) / n[0] as f64, (y[1] - y[0]) / n[1] as f64],
            n,
            faces: sides.map(face),
        })
    }

    /// The index (row-major) of the cell holding (x, y), or None outside the box.
    fn cell_of(&self, x: f64, y: f64) -> Option<usize> {
        let i = ((x - self.origin[0]) / self.cell[0]).floor();
        let j = ((y - self.origin[1]) / self.cell[1]).floor();
        if i < 0.0 || j < 0.0 || i >= self.n[0] as f64 || j >= self.n[1] as f64 {
            return None;
        }
        Some(j as usize * self.n[0] + i as usize)
    }

    /// Adds -gamma grad phi to the momentum rates of the fluid particles, from their volumes
    /// `vol` and velocity divergences `div` ([`divergence`], or the frozen pairs'
    /// [`crate::sph::acoustic::divergence`]). Serial over cells, so runs stay bit-identical on
    /// any number of threads.
    pub fn add(&self, parts: &Particles, vol: &[f64], div: &[f64], rates: &mut [[f64; 3]]) {
        let cells = self.n[0] * self.n[1];
        let (mut vsum, mut dsum, mut solid) = (vec![0.0; cells], vec![0.0; cells], vec![false; cells]);
        for i in 0..parts.len() {
            let Some(c) = self.cell_of(parts.x[i], parts.y[i]) else { continue };
            match parts.kind[i] {
                Kind::Fluid => {
                    vsum[c] += vol[i];
                    dsum[c] += vol[i] * div[i];
                }
                Kind::Wall | Kind::Inflow => solid[c] = true,
                Kind::Outflow => {}
            }
        }
        let area = self.cell[0] * self.cell[1];
        let kind: Vec<Cell> = (0..cells)
            .map(|c| match (vsum[c] >= FLUID_SHARE * area, solid[c]) {
                (true, _) => Cell::Fluid,
                (false, true) => Cell::Solid,
                (false, false) => Cell::Air,
            })
            .collect();
        // -laplacian phi = -div u, the cell mean of the divergence.
        let rhs: Vec<f64> =
            (0..cells).map(|c| if kind[c] == Cell::Fluid { -dsum[c] / vsum[c] } else { 0.0 }).collect();
        let phi = self.solve(&kind, &rhs);
        let g = &self.gradients(&kind, &phi);
        let rate = self.rate;
        (rates, &parts.kind, &parts.x, &parts.y).into_par_iter().with_min_len(4096).for_each(
            |(r, &k, &x, &y)| {
                if k == Kind::Fluid {
                    let [gx, gy] = self.interpolate(g, x, y);
                    r[0] -= rate * gx;
                    r[1] -= rate * gy;
                }
            },
        );
    }

    /// The neighbours of cell c across its four faces [left, right, bottom, top]: Some(cell)
    /// inside the box, None at the box's side (whose face condition is `faces`).
    fn neighbours(&self, c: usize) -> [Option<usize>; 4] {
        let (i, j, nx, ny) = (c % self.n[0], c / self.n[0], self.n[0], self.n[1]);
        [
            (i > 0).then(|| c - 1),
            (i + 1 < nx).then(|| c + 1),
            (j > 0).then(|| c - nx),
            (j + 1 < ny).then(|| c + nx),
        ]
    }

    /// Weights 1 / cell^2 of the faces [left, right, bottom, top].
    fn weights(&self) -> [f64; 4] {
        let (wx, wy) = (1.0 / (self.cell[0] * self.cell[0]), 1.0 / (self.cell[1] * self.cell[1]));
        [wx, wx, wy, wy]
    }

    /// The operator A phi = -laplacian phi on the fluid cells: (A phi)_c = sum over faces of
    /// w (phi_c - phi_n), w = 1 / cell^2, with a fluid neighbour's phi, 0 at an air cell's
    /// centre, 0 on an open side of the box (half a cell away: twice the weight), and nothing
    /// across a solid cell's or a wall's face.
    fn stencil(&self, kind: &[Cell]) -> Stencil {
        let w = self.weights();
        let cells: Vec<usize> = (0..kind.len()).filter(|&c| kind[c] == Cell::Fluid).collect();
        let mut index = vec![u32::MAX; kind.len()];
        for (k, &c) in cells.iter().enumerate() {
            index[c] = k as u32;
        }
        let (mut diag, mut link) = (vec![0.0; cells.len()], vec![[(u32::MAX, 0.0); 4]; cells.len()]);
        for (k, &c) in cells.iter().enumerate() {
            for (f, nb) in self.neighbours(c).into_iter().enumerate() {
                match nb.map(|n| (n, kind[n])) {
                    Some((n, Cell::Fluid)) => {
                        diag[k] += w[f];
                        link[k][f] = (index[n], w[f]);
                    }
                    Some((_, Cell::Air)) => diag[k] += w[f],
                    None if self.faces[f] == Face::Dirichlet => diag[k] += 2.0 * w[f],
                    _ => {}
                }
            }
        }
        Stencil { cells, diag, link }
    }

    /// Conjugate gradients on A phi = rhs (rhs and phi over all cells, phi 0 off the fluid)
    /// from phi = 0, to a residual of 1e-6 of the right-hand side's: A is symmetric positive
    /// definite on every fluid region that touches air or an open side (a closed region's
    /// singular part is left by the iteration's cap).
    fn solve(&self, kind: &[Cell], rhs: &[f64]) -> Vec<f64> {
        let a = self.stencil(kind);
        let n = a.cells.len();
        let dot = |x: &[f64], y: &[f64]| x.iter().zip(y).map(|(p, q)| p * q).sum::<f64>();
        let mut x = vec![0.0; n];
        let mut r: Vec<f64> = a.cells.iter().map(|&c| rhs[c]).collect();
        let mut p = r.clone();
        let mut ap = vec![0.0; n];
        let mut rr = dot(&r, &r);
        let stop = 1e-12 * rr;
        for _ in 0..4 * n {
            if rr <= stop {
                break;
            }
            a.apply(&p, &mut ap);
            let pap = dot(&p, &ap);
            if pap <= 0.0 {
                break;
            }
            let alpha = rr / pap;
            for k in 0..n {
                x[k] += alpha * p[k];
                r[k] -= alpha * ap[k];
            }
            let rr_new = dot(&r, &r);
            let beta = rr_new / rr;
            for k in 0..n {
                p[k] = r[k] + beta * p[k];
            }
            rr = rr_new;
        }
        let mut phi = vec![0.0; kind.len()];
        for (k, &c) in a.cells.iter().enumerate() {
            phi[c] = x[k];
        }
        phi
    }

    /// Central differences of phi at the fluid cells' centres, with the faces' conditions (an
    /// air cell's phi is 0, an open side's face value 0, a wall's or solid's face passes no
    /// gradient); zero elsewhere.
    fn gradients(&self, kind: &[Cell], phi: &[f64]) -> Vec<[f64; 2]> {
        let mut out = vec![[0.0; 2]; kind.len()];
        for c in (0..kind.len()).filter(|&c| kind[c] == Cell::Fluid) {
            let ghost = |f: usize, nb: Option<usize>| match nb {
                Some(n) => match kind[n] {
                    Cell::Fluid => phi[n],
                    Cell::Air => 0.0,
                    Cell::Solid => phi[c],
                },
                None if self.faces[f] == Face::Dirichlet => -phi[c],
                None => phi[c],
            };
            let nb = self.neighbours(c);
            let g: [f64; 4] = std::array::from_fn(|f| ghost(f, nb[f]));
            out[c] = [(g[1] - g[0]) / (2.0 * self.cell[0]), (g[3] - g[2]) / (2.0 * self.cell[1])];
        }
        out
    }

    /// grad phi at (x, y): bilinear over the four nearest cell centres (clamped to the box's
    /// outermost centres).
    fn interpolate(&self, g: &[[f64; 2]], x: f64, y: f64) -> [f64; 2] {
        let coord = |v: f64, k: usize| {
            let s = ((v - self.origin[k]) / self.cell[k] - 0.5).clamp(0.0, (self.n[k] - 1) as f64);
            let i = (s.floor() as usize).min(self.n[k].saturating_sub(2));
            (i, s - i as f64)
        };
        let ((i, fx), (j, fy)) = (coord(x, 0), coord(y, 1));
        let nx = self.n[0];
        let at = |a: usize, b: usize| {
            let (a, b) = (a.min(nx - 1), b.min(self.n[1] - 1));
            g[b * nx + a]
        };
        let (g00, g10, g01, g11) = (at(i, j), at(i + 1, j), at(i, j + 1), at(i + 1, j + 1));
        std::array::from_fn(|k| {
            (1.0 - fy) * ((1.0 - fx) * g00[k] + fx * g10[k]) + fy * ((1.0 - fx) * g01[k] + fx * g11[k])
        })
    }
}

/// The SPH velocity divergence of every fluid particle, sum_b (v_b - v_a) . grad_a W V_b
/// (walls static; buffers move), into `out` (0 for others).
pub fn divergence(m: &Model, parts: &Particles, vol: &[f64], grid: &CellGrid, out: &mut Vec<f64>) {
    out.resize(parts.len(), 0.0);
    let support = m.kernel.support();
    let (x, y) = (&parts.x[..], &parts.y[..]);
    out.par_iter_mut().enumerate().with_min_len(512).for_each(|(a, o)| {
        if parts.kind[a] != Kind::Fluid {
            *o = 0.0;
            return;
        }
        let (ua, va) = (parts.u[a], parts.v[a]);
        let mut div = 0.0;
        grid.for_each_neighbour(a, x, y, support, |b, rx, ry, r2| {
            let (_, f) = m.kernel.w_and_grad(r2.sqrt());
            let (cu, cv) =
                if parts.kind[b] == Kind::Wall { (-ua, -va) } else { (parts.u[b] - ua, parts.v[b] - va) };
            div += (cu * rx + cv * ry) * f * vol[b];
        });
        *o = div;
    });
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tank() -> AcousticDamping {
        // A 1 m x 0.2 m box: walls left, right and below, open above; cells of 2 cm.
        AcousticDamping::new(
            1.0,
            ([0.0, 1.0], [0.0, 0.2]),
            [Side::NoSlip, Side::NoSlip, Side::NoSlip, Side::None],
            0.005,
        )
        .unwrap()
    }

    /// The solve meets A phi = rhs to its tolerance (1e-5 of the largest term), and for the bed-to-surface mode
    /// phi = cos(k y), k = pi / 2H (zero at the surface, no flux through the bed), the gradient
    /// comes out within 2 % of -k sin(k y) at mid-depth, with no horizontal part.
    #[test]
    fn the_solve_recovers_a_bed_to_surface_mode() {
        let d = tank();
        let (nx, ny) = (d.n[0], d.n[1]);
        assert_eq!((nx, ny), (50, 10));
        let kind = vec![Cell::Fluid; nx * ny];
        let h = 0.2;
        let k = std::f64::consts::PI / (2.0 * h);
        // rhs = -laplacian phi = k^2 cos(k y) at the centres (the exact mode; its discrete
        // counterpart differs by O((k dy)^2)).
        let rhs: Vec<f64> = (0..nx * ny)
            .map(|c| {
                let y = ((c / nx) as f64 + 0.5) * d.cell[1];
                k * k * (k * y).cos()
            })
            .collect();
        let phi = d.solve(&kind, &rhs);
        let a = d.stencil(&kind);
        let mut check = vec![0.0; nx * ny];
        a.apply(&phi, &mut check);
        let worst = check.iter().zip(&rhs).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        assert!(worst < 1e-5 * k * k, "residual {worst}");
        let g = d.gradients(&kind, &phi);
        let y = 0.1;
        let got = d.interpolate(&g, 0.5, y);
        let want = -k * (k * y).sin();
        assert!(got[0].abs() < 1e-9 * k, "no horizontal part: {}", got[0]);
        assert!((got[1] / want - 1.0).abs() < 0.02, "{} against {want}", got[1]);
    }

    /// The GPU's resident mode, which keeps the state on the device for many steps, would
    /// skip the damping's solve at each step's start: such a scene is refused, naming the
    /// field; with open boundaries (the state back every step) it is stepped.
    #[test]
    fn the_gpu_takes_the_damping_only_in_round_trips() {
        let set = ["physics.acoustic_damping=10".to_string(), "time.integrator=\"dual\"".to_string()];
        let sc = crate::scene::load("dam-break", &set).unwrap().scene;
        let s = crate::sph::Solver::new(&sc);
        let why = s.external_unsupported().expect("refused");
        assert!(why.contains("physics.acoustic_damping"), "{why}");
        let sc = crate::scene::load("tank-bottom-jet", &[]).unwrap().scene;
        assert!(sc.physics.acoustic_damping > 0.0);
        assert_eq!(crate::sph::Solver::new(&sc).external_unsupported(), None);
    }
}
