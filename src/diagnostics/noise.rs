//! Measures of the two classic SPH failures, on a snapshot: pressure noise (weakly compressible
//! SPH without density diffusion) and particle clumping (the tensile instability).

use super::interpolate::{Binned, Interpolator};
use crate::sph::{Kind, Snapshot};

/// Pressure noise: the RMS of `p_a - <p>_a` over fluid particles with full kernel support in
/// the fluid, divided by `scale`, where `<p>_a = sum_b p_b W_ab / sum_b W_ab` is the
/// Shepard-smoothed pressure over the fluid (a included). Full support: sum_b W_ab dx^2 >= 0.95
/// (1 on the lattice), which leaves out the free surface and the walls' neighbourhood, where
/// the truncated kernel (or the walls' extrapolated pressure) would bias `<p>` for any field,
/// noisy or not. The smoothing reproduces a linear field (a hydrostatic one) exactly on a
/// symmetric neighbourhood, so what remains is the particle-scale noise.
pub fn pressure_noise(s: &Snapshot, h: f64, dx: f64, scale: f64) -> f64 {
    let ip = Interpolator::over(s, h, |i| s.kind[i] == Kind::Fluid);
    let (mut sum, mut n) = (0.0, 0usize);
    for a in (0..s.len()).filter(|&i| s.kind[i] == Kind::Fluid) {
        let (sw, smooth) = ip.pressure(s.x[a], s.y[a]);
        if sw * dx * dx >= 0.95 {
            sum += (s.p[a] - smooth).powi(2);
            n += 1;
        }
    }
    if n == 0 { f64::NAN } else { (sum / n as f64).sqrt() / scale }
}

/// Clumping statistics of a set of fluid particles, distances in units of dx.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Clumping {
    /// Particles measured.
    pub n: usize,
    /// The smallest nearest-neighbour distance over them / dx (1 on the initial lattice).
    pub min: f64,
    /// Fraction of them whose nearest neighbour is closer than dx / 2.
    pub below_half: f64,
}

/// Nearest-neighbour distances of the fluid particles selected by `pick`, to any other fluid
/// particle, in units of dx (searched within 1.5 dx; a particle with none that close counts
/// 1.5). Clumping, the tensile instability's signature, pairs particles well inside dx.
pub fn clumping(
    s: &Snapshot,
    dx: f64,
    period: [Option<[f64; 2]>; 2],
    pick: impl Fn(usize) -> bool,
) -> Clumping {
    let reach = 1.5 * dx;
    let bins = Binned::new(s, |i| s.kind[i] == Kind::Fluid, 2.0 * reach, period);
    let (mut n, mut min, mut below) = (0usize, f64::INFINITY, 0usize);
    for a in (0..s.len()).filter(|&i| s.kind[i] == Kind::Fluid && pick(i)) {
        let mut nearest = reach;
        bins.near(s.x[a], s.y[a], reach, |k, _, _, r2| {
            if bins.index()[k] != a {
                nearest = nearest.min(r2.sqrt());
            }
        });
        n += 1;
        min = min.min(nearest / dx);
        below += usize::from(nearest < 0.5 * dx);
    }
    Clumping { n, min, below_half: below as f64 / n.max(1) as f64 }
}

/// Pressure unsteadiness in fixed cells over a run: each snapshot's mean fluid pressure in
/// each square cell of a region, and at the end the RMS over the cells of each cell mean's
/// standard deviation in time,
/// ```text
/// sigma = sqrt( (1/N) sum_c (1/K) sum_k (P_ck - <P_c>)^2 ),  <P_c> = (1/K) sum_k P_ck,
/// ```
/// over the N cells that held fluid in all K snapshots. Away from a jet this is the tank's
/// acoustic (and sloshing) noise: the cells average out the particle-scale noise that
/// [`pressure_noise`] measures, and the time mean takes out the hydrostatic and the mean flow's
/// pressure.
#[derive(Debug, Clone)]
pub struct CellNoise {
    x: [f64; 2],
    y: [f64; 2],
    size: f64,
    cols: usize,
    rows: usize,
    sum: Vec<f64>,
    sum2: Vec<f64>,
    seen: Vec<usize>,
    samples: usize,
}

impl CellNoise {
    /// Cells of side `size` tiling [x0, x1] x [y0, y1] (the last column and row dropped where
    /// the side is not a multiple of `size`).
    pub fn new(x: [f64; 2], y: [f64; 2], size: f64) -> Self {
        let cols = ((x[1] - x[0]) / size + 1e-9).floor().max(0.0) as usize;
        let rows = ((y[1] - y[0]) / size + 1e-9).floor().max(0.0) as usize;
        let n = cols * rows;
        CellNoise {
            x,
            y,
            size,
            cols,
            rows,
            sum: vec![0.0; n],
            sum2: vec![0.0; n],
            seen: vec![0; n],
            samples: 0,
        }
    }

    /// Adds one snapshot: each cell's mean fluid pressure.
    pub fn add(&mut self, s: &Snapshot) {
        let n = self.cols * self.rows;
        let (mut p, mut k) = (vec![0.0; n], vec![0usize; n]);
        for i in (0..s.len()).filter(|&i| s.kind[i] == Kind::Fluid) {
            let (cx, cy) = ((s.x[i] - self.x[0]) / self.size, (s.y[i] - self.y[0]) / self.size);
            if cx < 0.0 || cy < 0.0 || cx >= self.cols as f64 || cy >= self.rows as f64 {
                continue;
            }
            let c = cy as usize * self.cols + cx as usize;
            p[c] += s.p[i];
            k[c] += 1;
        }
        for c in (0..n).filter(|&c| k[c] > 0) {
            let m = p[c] / k[c] as f64;
            self.sum[c] += m;
            self.sum2[c] += m * m;
            self.seen[c] += 1;
        }
        self.samples += 1;
    }

    /// sigma (Pa) and the number of cells it is over; NaN where no cell held fluid throughout.
    pub fn rms(&self) -> (f64, usize) {
        let k = self.samples as f64;
        let (mut v, mut n) = (0.0, 0usize);
        for c in (0..self.seen.len()).filter(|&c| self.seen[c] == self.samples && self.samples > 1) {
            let mean = self.sum[c] / k;
            v += (self.sum2[c] / k - mean * mean).max(0.0);
            n += 1;
        }
        if n == 0 { (f64::NAN, 0) } else { ((v / n as f64).sqrt(), n) }
    }
}
