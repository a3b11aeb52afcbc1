//! SPH interpolation of a snapshot at points and along lines, Shepard-normalised:
//! ```text
//! f(r) = sum_b f_b W(r - r_b) V_b / sum_b W(r - r_b) V_b
//! ```
//! over the particles kept, binned once on a cell grid. With equal volumes V_b cancels, the
//! sum is exact for a constant field and works where the kernel support is truncated.

use crate::sph::kernel::Kernel;
use crate::sph::neighbours::{Axis, CellGrid};
use crate::sph::{Kind, Snapshot};

/// The particles of a snapshot that `keep` selects, binned for neighbour queries within
/// `range` (minimum image on periodic axes, whose extents are then the given periods).
pub struct Binned {
    grid: CellGrid,
    /// Binned position k holds snapshot particle `index[k]`.
    index: Vec<usize>,
    x: Vec<f64>,
    y: Vec<f64>,
}

impl Binned {
    pub fn new(
        s: &Snapshot,
        keep: impl Fn(usize) -> bool,
        range: f64,
        period: [Option<[f64; 2]>; 2],
    ) -> Self {
        let keep: Vec<usize> = (0..s.len()).filter(|&i| keep(i)).collect();
        let axis = |c: &[f64], p: Option<[f64; 2]>| match p {
            Some([a, b]) => Axis::new(a, b, range, true),
            None => {
                let (lo, hi) = keep
                    .iter()
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &i| (l.min(c[i]), h.max(c[i])));
                Axis::new(lo - range, hi + range, range, false)
            }
        };
        let mut grid = CellGrid::new(axis(&s.x, period[0]), axis(&s.y, period[1]));
        grid.set_range(range);
        let (x, y): (Vec<f64>, Vec<f64>) = keep.iter().map(|&i| (s.x[i], s.y[i])).unzip();
        let order = grid.sort(&x, &y).to_vec();
        let index: Vec<usize> = order.iter().map(|&o| keep[o as usize]).collect();
        Binned {
            grid,
            x: index.iter().map(|&i| s.x[i]).collect(),
            y: index.iter().map(|&i| s.y[i]).collect(),
            index,
        }
    }

    /// Number of binned particles.
    pub fn len(&self) -> usize {
        self.index.len()
    }

    pub fn is_empty(&self) -> bool {
        self.index.is_empty()
    }

    /// Snapshot index of each binned particle, in binned order.
    pub fn index(&self) -> &[usize] {
        &self.index
    }

    /// A snapshot field in binned order.
    pub fn gather(&self, f: &[f64]) -> Vec<f64> {
        self.index.iter().map(|&i| f[i]).collect()
    }

    /// Position of binned particle k.
    pub fn position(&self, k: usize) -> (f64, f64) {
        (self.x[k], self.y[k])
    }

    /// Calls `f(k, rx, ry, r2)` for each binned particle k within `radius` of (px, py), with
    /// (rx, ry) = (px, py) - r_k.
    pub fn near(&self, px: f64, py: f64, radius: f64, f: impl FnMut(usize, f64, f64, f64)) {
        self.grid.for_each_near_point(px, py, &self.x, &self.y, radius, f);
    }
}

/// Interpolated values at a point: (u, v, tracer), or None where no particle is in reach.
pub type Sample = Option<(f64, f64, f64)>;

/// Interpolates a snapshot at arbitrary points.
pub struct Interpolator {
    kernel: Kernel,
    bins: Binned,
    /// The kept particles' fields, in binned order.
    u: Vec<f64>,
    v: Vec<f64>,
    p: Vec<f64>,
    rho: Vec<f64>,
    tracer: Vec<f64>,
}

impl Interpolator {
    /// Over the fluid and buffer particles of `s` (walls carry no flow) for a kernel of
    /// smoothing length `h`.
    pub fn new(s: &Snapshot, h: f64) -> Self {
        Self::over(s, h, |i| s.kind[i] != Kind::Wall)
    }

    /// Over the particles of `s` that `keep` selects.
    pub fn over(s: &Snapshot, h: f64, keep: impl Fn(usize) -> bool) -> Self {
        let kernel = Kernel::new(h);
        let bins = Binned::new(s, keep, kernel.support(), [None; 2]);
        Interpolator {
            kernel,
            u: bins.gather(&s.u),
            v: bins.gather(&s.v),
            p: bins.gather(&s.p),
            rho: bins.gather(&s.rho),
            tracer: bins.gather(&s.tracer),
            bins,
        }
    }

    pub fn kernel(&self) -> &Kernel {
        &self.kernel
    }

    pub fn bins(&self) -> &Binned {
        &self.bins
    }

    /// Velocity components and density of the kept particles, in binned order.
    pub(crate) fn velocity_density(&self) -> (&[f64], &[f64], &[f64]) {
        (&self.u, &self.v, &self.rho)
    }

    /// sum_b W and sum_b f_b W at (px, py) for each of `fields` (in binned order).
    fn sums<const N: usize>(&self, px: f64, py: f64, fields: [&[f64]; N]) -> (f64, [f64; N]) {
        let (mut sw, mut sf) = (0.0, [0.0; N]);
        self.bins.near(px, py, self.kernel.support(), |b, _, _, r2| {
            let w = self.kernel.w(r2.sqrt());
            sw += w;
            for (s, f) in sf.iter_mut().zip(fields) {
                *s += w * f[b];
            }
        });
        (sw, sf)
    }

    /// (u, v, tracer) at (px, py).
    pub fn at(&self, px: f64, py: f64) -> Sample {
        let (sw, [su, sv, sc]) = self.sums(px, py, [&self.u, &self.v, &self.tracer]);
        (sw > 0.0).then(|| (su / sw, sv / sw, sc / sw))
    }

    /// The kernel sum sum_b W at (px, py) and the Shepard-normalised velocity there
    /// (zero where the sum is).
    pub fn velocity(&self, px: f64, py: f64) -> (f64, f64, f64) {
        let (sw, [su, sv]) = self.sums(px, py, [&self.u, &self.v]);
        if sw > 0.0 { (sw, su / sw, sv / sw) } else { (0.0, 0.0, 0.0) }
    }

    /// The kernel sum sum_b W at (px, py) (1 / dx^2 with full support on a lattice of
    /// spacing dx) and the Shepard-smoothed pressure there.
    pub fn pressure(&self, px: f64, py: f64) -> (f64, f64) {
        let (sw, [sp]) = self.sums(px, py, [&self.p]);
        (sw, sp / sw)
    }

    /// Samples (n, u_s, C) on the line across a jet at distance `s` along its axis from
    /// `origin` in direction `dir` (unit vector): every `step` from n = -reach to reach, n
    /// across the axis, u_s the velocity along `dir`, C the tracer; None where no particle is
    /// in reach.
    pub fn line(&self, origin: [f64; 2], dir: [f64; 2], s: f64, reach: f64, step: f64) -> Vec<Sample> {
        let normal = [-dir[1], dir[0]];
        let n = (2.0 * reach / step).round() as usize + 1;
        (0..n)
            .map(|k| {
                let e = -reach + k as f64 * step;
                let (px, py) =
                    (origin[0] + s * dir[0] + e * normal[0], origin[1] + s * dir[1] + e * normal[1]);
                self.at(px, py).map(|(u, v, c)| (e, u * dir[0] + v * dir[1], c))
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A uniform flow is interpolated exactly; a point out of reach has no value.
    #[test]
    fn uniform_field_at_a_point() {
        let mut s = Snapshot::default();
        for j in 0..20 {
            for i in 0..20 {
                s.id.push(s.id.len() as u64);
                s.kind.push(Kind::Fluid);
                s.x.push(i as f64 * 0.01);
                s.y.push(j as f64 * 0.01);
                s.u.push(0.3);
                s.v.push(-0.1);
                s.p.push(0.0);
                s.rho.push(1000.0);
                s.tracer.push(0.5);
            }
        }
        let ip = Interpolator::new(&s, 0.0133);
        let (u, v, c) = ip.at(0.055, 0.1).unwrap();
        assert!((u - 0.3).abs() < 1e-12 && (v + 0.1).abs() < 1e-12 && (c - 0.5).abs() < 1e-12);
        assert!(ip.at(1.0, 1.0).is_none());
    }
}
