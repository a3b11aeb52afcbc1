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
