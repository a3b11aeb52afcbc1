//! Solid walls of fixed dummy particles (Adami, Hu & Adams 2012). Each wall particle w takes
//! its state from the fluid around it, the pressure corrected for the body force so a wall
//! under water carries the hydrostatic load:
//!
//! ```text
//! p_w   = [ sum_f p_f W_wf + g . sum_f rho_f r_wf W_wf ] / sum_f W_wf
//! rho_w = rho0 + p_w / c0^2
//! v_w   = 2 v_wall - v~(r_w*)                            (no-slip ghost velocity)
//! ```
//!
//! v~(r_w*) is the fluid velocity at w's mirror image across the wall line (Marrone et al.
//! 2011), fitted there to a linear field by weighted least squares, so the ghost velocity
//! continues the fluid's profile antisymmetrically through the wall (Adami's average around w
//! itself made `poiseuille` too fast). Walls are static (v_wall = 0); a free-slip wall is
//! skipped by the viscous sum.

use super::model::{Model, density, is_fluid_like};
use super::neighbours::CellGrid;
use super::particles::Particles;

/// [p, rho, u, v] of wall particle `w`, extrapolated from its fluid neighbours. A wall
/// particle with no fluid in reach gets the ambient state (p = 0, rho = rho0, at rest).
pub fn extrapolate(m: &Model, parts: &Particles, vol: &[f64], grid: &CellGrid, w: usize) -> [f64; 4] {
    let mut sw = 0.0;
    let mut sp = 0.0;
    let mut sv = [0.0; 2];
    grid.for_each_neighbour(w, &parts.x, &parts.y, m.kernel.support(), |f, rx, ry, r2| {
        if !is_fluid_like(parts.kind[f]) {
            return;
        }
        let wk = m.kernel.w(r2.sqrt());
        sw += wk;
        // r_wf = r_w - r_f = (rx, ry)
        sp += (parts.p[f] + parts.rho[f] * (m.gravity[0] * rx + m.gravity[1] * ry)) * wk;
        sv[0] += parts.u[f] * wk;
        sv[1] += parts.v[f] * wk;
    });
    if sw <= 0.0 {
        return [0.0, m.rho0, 0.0, 0.0];
    }
    let p = pressure(m, sp, sw);
    let (mut u, mut v) = (sv[0] / sw, sv[1] / sw);
    if parts.no_slip[w] {
        let (mx, my) = mirror(m.walls, parts.x[w], parts.y[w]);
        let mut fit = LinearFit::default();
        grid.for_each_near_point(mx, my, &parts.x, &parts.y, m.kernel.support(), |f, rx, ry, r2| {
            if is_fluid_like(parts.kind[f]) {
                // (rx, ry) = r* - r_f: the fluid particle sits at -(rx, ry) from the mirror point.
                fit.add(m.kernel.w(r2.sqrt()) * vol[f], [-rx, -ry], [parts.u[f], parts.v[f]]);
            }
        });
        (u, v) = match fit.value() {
            Some([fu, fv]) => (-fu, -fv),
            None => (0.0, 0.0),
        };
    }
    [p, density(p, m.rho0, m.c0), u, v]
}

/// p_w from the sums `sp` = sum_f (p_f + rho_f g . r_wf) W_wf and `sw` = sum_f W_wf > 0, never
/// below -p_b: a wall in tension would pull a free surface's particles through it.
#[inline(always)]
pub fn pressure(m: &Model, sp: f64, sw: f64) -> f64 {
    (sp / sw).max(-m.p_background)
}

/// A weighted least-squares fit of a linear field f(r* + d) = f0 + G d to samples (d_j, f_j)
/// around a point r*, for two components at once: the first-order consistent value f0 there,
/// unbiased by a one-sided support (the Shepard average, f0 alone, is not).
#[derive(Debug, Default, Clone, Copy)]
struct LinearFit {
    /// sum w [1, dx, dy] (x) [1, dx, dy], upper triangle: s00 s01 s02 s11 s12 s22.
    m: [f64; 6],
    /// sum w f_c [1, dx, dy] for each component c.
    b: [[f64; 3]; 2],
}

impl LinearFit {
    fn add(&mut self, w: f64, d: [f64; 2], f: [f64; 2]) {
        let e = [1.0, d[0], d[1]];
        self.m[0] += w;
        self.m[1] += w * d[0];
        self.m[2] += w * d[1];
        self.m[3] += w * d[0] * d[0];
        self.m[4] += w * d[0] * d[1];
        self.m[5] += w * d[1] * d[1];
        for (bc, fc) in self.b.iter_mut().zip(f) {
            for (bk, ek) in bc.iter_mut().zip(e) {
                *bk += w * fc * ek;
            }
        }
    }

    /// f0 from the 3x3 normal equations (Cramer's rule); the Shepard average where they are
    /// ill-conditioned (samples on a line, too few), None without samples.
    fn value(&self) -> Option<[f64; 2]> {
        let [a, b, c, d, e, f] = self.m;
        if a <= 0.0 {
            return None;
        }
        // Cofactors of the first column of [[a b c] [b d e] [c e f]].
        let (k0, k1, k2) = (d * f - e * e, c * e - b * f, b * e - c * d);
        let det = a * k0 + b * k1 + c * k2;
        // The determinant's scale a^3 <|d|^2>^2 = a (d + f)^2; below 1e-3 of it, fall back.
        let scale = a * (d + f) * (d + f);
        if !(det.is_finite() && det > 1e-3 * scale) {
            return Some([self.b[0][0] / a, self.b[1][0] / a]);
        }
        let f0 = |r: &[f64; 3]| (k0 * r[0] + k1 * r[1] + k2 * r[2]) / det;
        Some([f0(&self.b[0]), f0(&self.b[1])])
    }
}

/// The mirror image of a wall particle across the wall lines of the box `walls` =
/// [x_min, x_max, y_min, y_max] (through the corner for a corner particle).
#[inline(always)]
pub fn mirror(walls: [f64; 4], x: f64, y: f64) -> (f64, f64) {
    let mx = if x < walls[0] {
        2.0 * walls[0] - x
    } else if x > walls[1] {
        2.0 * walls[1] - x
    } else {
        x
    };
    let my = if y < walls[2] {
        2.0 * walls[2] - y
    } else if y > walls[3] {
        2.0 * walls[3] - y
    } else {
        y
    };
    (mx, my)
}

/// The unit normal from wall particle (x, y) towards its mirror image in the fluid (zero for a
/// particle on no wall's far side).
#[inline(always)]
pub fn normal(walls: [f64; 4], x: f64, y: f64) -> [f64; 2] {
    let (mx, my) = mirror(walls, x, y);
    let (nx, ny) = (mx - x, my - y);
    let n2 = nx * nx + ny * ny;
    if n2 > 0.0 {
        let inv = 1.0 / n2.sqrt();
        [nx * inv, ny * inv]
    } else {
        [0.0; 2]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A linear field is recovered exactly from a one-sided support (the fluid beyond a wall's
    /// first-layer mirror point), where the Shepard average is biased; samples on a line fall
    /// back to that average; no samples, no value.
    #[test]
    fn linear_fit_is_exact_on_one_side_and_falls_back_on_a_line() {
        let field = |x: f64, y: f64| [0.3 + 2.0 * x - y, -0.1 + 0.5 * y];
        let mut fit = LinearFit::default();
        let (mut sw, mut sf) = (0.0, 0.0);
        for i in -3..=3 {
            for j in 0..=3 {
                let d = [i as f64 * 0.1, j as f64 * 0.1 - 0.05];
                let w = 1.0 / (1.0 + d[0] * d[0] + d[1] * d[1]);
                let f = field(d[0], d[1]);
                fit.add(w, d, f);
                sw += w;
                sf += w * f[0];
            }
        }
        let v = fit.value().unwrap();
        assert!((v[0] - 0.3).abs() < 1e-12 && (v[1] + 0.1).abs() < 1e-12, "{v:?}");
        assert!((sf / sw - 0.3).abs() > 0.05, "the Shepard average is biased here");

        let mut line = LinearFit::default();
        for i in 0..4 {
            line.add(1.0, [i as f64 * 0.1, 0.0], [i as f64, 0.0]);
        }
        assert_eq!(line.value().unwrap(), [1.5, 0.0]);
        assert!(LinearFit::default().value().is_none());
    }
}
