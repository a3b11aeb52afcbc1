//! What a buffer leaves free, extrapolated from the fluid beside it.

use super::{Entrainment, Zone, ZoneKind};
use crate::sph::kernel::Kernel;
use crate::sph::model::density;
use crate::sph::neighbours::CellGrid;
use crate::sph::particles::Particles;
use crate::sph::snapshot::Kind;

/// Extrapolates from the fluid, by Shepard averages over the kernel support, what a buffer
/// leaves free: an outflow particle's velocity, sum_f v_f W V_f / sum_f W V_f, and an inflow
/// particle's pressure, sum_f (p_f + rho_f g . r_if) W V_f / sum_f W V_f (the walls' rule), with
/// its density from the equation of state. Buffer particles out of reach keep their values.
/// A strip that carries a jet's entrainment flow (`flows`, one a zone) blends its velocity
/// into that flow's, u + gain (u_flow - u), and takes the fluid's pressure.
///
/// The inflow is subcritical in the acoustic sense: only its velocity may be given, and an
/// imposed pressure there too would over-specify it. Likewise an outflow's velocity is left to
/// the fluid, so that the imposed pressure, not a fixed volume flux, sets the level.
#[allow(clippy::too_many_arguments)]
pub fn extrapolate_buffers(
    parts: &mut Particles,
    zones: &[Zone],
    grid: &CellGrid,
    kernel: &Kernel,
    gravity: [f64; 2],
    rho0: f64,
    c0: f64,
    flows: &[Option<Entrainment>],
) {
    let mut new = Vec::new();
    let h = kernel.h();
    for i in 0..parts.len() {
        let kind = parts.kind[i];
        if !matches!(kind, Kind::Inflow | Kind::Outflow) {
            continue;
        }
        let (xi, yi) = (parts.x[i], parts.y[i]);
        // Velocity: around the particle itself in an outflow strip (outer layers out of the
        // fluid's reach keep theirs, which holds the open channel within 0.7 % of its depth);
        // in a pressure strip from the fluid at the particle's lane, h inside the line, so the
        // whole strip moves with the fluid next to it and can feed an inflow. Pressure: around
        // the particle itself.
        let at = zones.iter().position(|z| z.near(xi, yi));
        let lane = at.map(|zi| &zones[zi]).filter(|z| kind == Kind::Outflow && z.kind == ZoneKind::Pressure);
        let (qx, qy) = match lane {
            Some(z) => {
                let (s, _) = z.coords(xi, yi);
                (xi + (h - s) * z.normal[0], yi + (h - s) * z.normal[1])
            }
            None => (xi, yi),
        };
        let (mut sw, mut su, mut sv) = (0.0, 0.0, 0.0);
        grid.for_each_near_point(qx, qy, &parts.x, &parts.y, kernel.support(), |b, _, _, r2| {
            if parts.kind[b] == Kind::Fluid {
                let w = kernel.w(r2.sqrt()) * parts.mass[b] / parts.rho[b];
                sw += w;
                su += w * parts.u[b];
                sv += w * parts.v[b];
            }
        });
        let (mut pw, mut sp) = (0.0, 0.0);
        grid.for_each_near_point(xi, yi, &parts.x, &parts.y, kernel.support(), |b, rx, ry, r2| {
            if parts.kind[b] == Kind::Fluid {
                let w = kernel.w(r2.sqrt()) * parts.mass[b] / parts.rho[b];
                pw += w;
                sp += w * (parts.p[b] + parts.rho[b] * (gravity[0] * rx + gravity[1] * ry));
            }
        });
        // A pressure strip's particles move along their lanes only (the normal component):
        // drifting sideways, they would leave their segment and be lost.
        let vel = (sw > 0.0).then(|| match lane {
            Some(z) => {
                let un = (su * z.normal[0] + sv * z.normal[1]) / sw;
                (un * z.normal[0], un * z.normal[1])
            }
            None => (su / sw, sv / sw),
        });
        // An entraining strip blends into its entrainment flow.
        let flow = at.and_then(|zi| flows.get(zi).copied().flatten()).filter(|_| kind == Kind::Outflow);
        let vel = match flow {
            Some(f) => {
                let (u, v) = vel.unwrap_or((parts.u[i], parts.v[i]));
                let [fu, fv] = f.strip_velocity(xi, yi);
                Some((u + f.gain * (fu - u), v + f.gain * (fv - v)))
            }
            None => vel,
        };
        let p = (pw > 0.0).then(|| sp / pw);
        new.push((i, vel, p, flow.is_some()));
    }
    for (i, vel, p, entraining) in new {
        if parts.kind[i] == Kind::Outflow {
            if let Some((u, v)) = vel {
                parts.u[i] = u;
                parts.v[i] = v;
            }
            // An entraining strip's pressure follows the fluid, as an inlet's does
            // (`exchange` blends it in).
            if let (true, Some(p)) = (entraining, p) {
                parts.p[i] = p;
            }
        } else if let Some(p) = p {
            parts.p[i] = p;
            parts.rho[i] = density(p, rho0, c0);
        }
    }
}
