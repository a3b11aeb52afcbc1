//! Solid walls of fixed dummy particles (Adami, Hu & Adams 2012; physics.md section 5).
//!
//! Each wall particle w takes its pressure from the fluid around it, corrected for the body
//! force so a wall under water carries the hydrostatic load:
//!
//! ```text
//! p_w   = [ sum_f p_f W_wf + g . sum_f rho_f r_wf W_wf ] / sum_f W_wf
//! rho_w = rho0 + p_w / c0^2
//! v_w   = 2 v_wall - v~(r_w*)                            (no-slip ghost velocity)
//! ```
//!
//! where v~(r_w*) is the Shepard-interpolated fluid velocity at the wall particle's mirror
//! image r_w* across the wall line (Marrone et al. 2011's ghost rule), so the ghost velocity
//! continues the fluid's velocity profile antisymmetrically through the wall. Adami's simpler
//! v~ = sum_f v_f W_wf / sum_f W_wf, averaged around the wall particle itself, gives a deep
//! layer the velocity of the first fluid row and made `poiseuille` 3.5 % too fast at 40
//! particles across (the mirror rule: see the poiseuille test).
//!
//! Walls here are static (v_wall = 0, a_w = 0). A free-slip wall is skipped by the viscous sum.

use super::equations::{Model, density, is_fluid_like};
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
    // No suction: a wall in tension would pull a free surface's particles through it (the
    // top corner of a collapsing column crossed the wall line at t = 0.1 s without this).
    let p = (sp / sw).max(-m.p_background);
    let (mut u, mut v) = (sv[0] / sw, sv[1] / sw);
    if parts.no_slip[w] {
        let (mx, my) = mirror(m.walls, parts.x[w], parts.y[w]);
        let (mut sw, mut su, mut svv) = (0.0, 0.0, 0.0);
        grid.for_each_near_point(mx, my, &parts.x, &parts.y, m.kernel.support(), |f, _, _, r2| {
            if is_fluid_like(parts.kind[f]) {
                let wk = m.kernel.w(r2.sqrt()) * vol[f];
                sw += wk;
                su += parts.u[f] * wk;
                svv += parts.v[f] * wk;
            }
        });
        (u, v) = if sw > 0.0 { (-su / sw, -svv / sw) } else { (0.0, 0.0) };
    }
    [p, density(p, m.rho0, m.c0), u, v]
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
