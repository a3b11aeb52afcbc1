//! Vorticity from a snapshot: omega = dv/dx - du/dy by a renormalised SPH gradient,
//! grad f_a = A_a^-1 sum_b V_b (f_b - f_a) grad_a W_ab with A_a = sum_b V_b grad_a W_ab (x) (r_b - r_a)
//! (Randles & Libersky 1996), which is exact for linear fields even where the kernel support is
//! truncated (free surfaces, the edge of the domain), so a rigid rotation shows omega = 2 Omega.

use rayon::prelude::*;

use super::interpolate::Interpolator;
use crate::sph::Snapshot;

/// Vorticity (1/s) of every particle of `s` (0 for walls, and where the neighbours do not span
/// two dimensions), from the fluid and buffer particles within 2h. V_b = 1 / rho_b: the
/// renormalisation cancels any common factor of the volumes (the mass, here unknown).
pub fn vorticity(s: &Snapshot, h: f64) -> Vec<f64> {
    let mut out = vec![0.0; s.len()];
    let ip = Interpolator::new(s, h);
    let (bins, kernel) = (ip.bins(), ip.kernel());
    if bins.is_empty() {
        return out;
    }
    let support = kernel.support();
    let (u, v, rho) = ip.velocity_density();
    let vol: Vec<f64> = rho.iter().map(|r| 1.0 / r).collect();
    let w: Vec<f64> = (0..bins.len())
        .into_par_iter()
        .with_min_len(1024)
        .map(|a| {
            // a_ij = sum V F r_i r_j (r = r_a - r_b, grad_a W = r F, r_b - r_a = -r): A = -a.
            let (mut axx, mut axy, mut ayy) = (0.0, 0.0, 0.0);
            let (mut gux, mut guy, mut gvx, mut gvy) = (0.0, 0.0, 0.0, 0.0);
            let (xa, ya) = bins.position(a);
            bins.near(xa, ya, support, |b, rx, ry, r2| {
                if r2 == 0.0 {
                    return;
                }
                let f = vol[b] * kernel.grad_factor(r2.sqrt());
                axx -= f * rx * rx;
                axy -= f * rx * ry;
                ayy -= f * ry * ry;
                let (du, dv) = (u[b] - u[a], v[b] - v[a]);
                gux += f * du * rx;
                guy += f * du * ry;
                gvx += f * dv * rx;
                gvy += f * dv * ry;
            });
            let det = axx * ayy - axy * axy;
            if det.is_nan() || det.abs() <= 1e-12 * (axx * ayy).abs().max(f64::MIN_POSITIVE) {
                return 0.0;
            }
            // grad f = A^-1 g, A = [[axx, axy], [axy, ayy]].
            let dv_dx = (ayy * gvx - axy * gvy) / det;
            let du_dy = (axx * guy - axy * gux) / det;
            dv_dx - du_dy
        })
        .collect();
    for (k, &i) in bins.index().iter().enumerate() {
        out[i] = w[k];
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sph::Kind;

    fn lattice(n: usize, dx: f64, vel: impl Fn(f64, f64) -> (f64, f64)) -> Snapshot {
        let mut s = Snapshot::default();
        for j in 0..n {
            for i in 0..n {
                let (x, y) = (i as f64 * dx, j as f64 * dx);
                let (u, v) = vel(x, y);
                s.id.push(s.id.len() as u64);
                s.kind.push(if i == 0 { Kind::Wall } else { Kind::Fluid });
                s.x.push(x);
                s.y.push(y);
                s.u.push(u);
                s.v.push(v);
                s.p.push(0.0);
                s.rho.push(1000.0 + (i + j) as f64 % 3.0);
                s.tracer.push(0.0);
            }
        }
        s
    }

    /// A rigid rotation u = -Omega y, v = Omega x has omega = 2 Omega everywhere, at the
    /// edges and corners too; walls get 0.
    #[test]
    fn rigid_rotation() {
        let s = lattice(30, 0.01, |x, y| (-3.0 * y, 3.0 * x));
        let w = vorticity(&s, 0.0133);
        for (i, (w, k)) in w.iter().zip(&s.kind).enumerate() {
            let want = if *k == Kind::Wall { 0.0 } else { 6.0 };
            assert!((w - want).abs() < 1e-9, "particle {i}: {w} vs {want}");
        }
    }

    /// A shear flow u = G y has omega = -G; a uniform flow none.
    #[test]
    fn shear_and_uniform() {
        let s = lattice(20, 0.01, |_, y| (2.0 * y, 0.0));
        assert!(
            vorticity(&s, 0.0133)
                .iter()
                .zip(&s.kind)
                .all(|(w, k)| *k == Kind::Wall || (w + 2.0).abs() < 1e-9)
        );
        let s = lattice(20, 0.01, |_, _| (1.0, 0.5));
        assert!(vorticity(&s, 0.0133).iter().all(|w| w.abs() < 1e-9));
    }
}
