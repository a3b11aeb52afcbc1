//! The discharge of a tank's open ends, held so that its water volume stays the start's.

use super::{ImposedPressure, Zone, ZoneKind};
use crate::sph::particles::Particles;
use crate::sph::snapshot::Kind;

/// Time over which a tank's open ends return its water volume to the start's (s).
pub const VOLUME_RELAXATION: f64 = 2.0;

/// Integral time of the ends' volume hold (s): the time integral of the volume excess over
/// it is added to the excess, so a steady offset goes too. With [`VOLUME_RELAXATION`] T_V the
/// volume follows s^2 + s / T_V + 1 / (T_V T_I) = 0, overdamped (roots -0.14 and -0.36 1/s).
pub const VOLUME_INTEGRAL_TIME: f64 = 10.0;

/// Sets the discharge of the pressure zones under a free surface (a tank's open ends). Each
/// strip keeps the velocity profile it copies from the fluid beside it, so a two-layer
/// exchange passes, shifted by one outward speed so that its mean outward speed is
/// ```text
/// u_b = Q_in / (n H) + (E + I / T_I) / (n H T_V),   E = V - V0,   I = int E dt
/// ```
/// Q_in the inflows' volume flux now, n the number of such zones, H the water depth, E the
/// fluid's volume over the start's (`excess`, m^2), I its time integral (`excess_integral`,
/// m^2 s), T_V = [`VOLUME_RELAXATION`] and T_I = [`VOLUME_INTEGRAL_TIME`]. The ends then pass
/// what the nozzle brings and drain any surplus, as a flume's outlet weirs do.
///
/// The discharge is held because the imposed level alone cannot set the net flux once the
/// jet's recirculation reaches the ends and they exchange fluid in two layers (out along the
/// surface, back along the bed); the integral part because the fluid's flux through an end is
/// not quite the strip's mean speed times H. So held, tank-bottom-jet's fluid stays within
/// 0.42 % of its start (`tests/stability.rs`; measurements: docs/notes/2026-12-21-tank-long-run.md).
pub fn hold_discharge(
    parts: &mut Particles,
    zones: &[Zone],
    imposed: &ImposedPressure,
    depth: f64,
    t: f64,
    excess: f64,
    excess_integral: f64,
) {
    if imposed.hydrostatic.is_none() {
        return;
    }
    let open = zones.iter().filter(|z| z.kind == ZoneKind::Pressure).count();
    if open == 0 {
        return;
    }
    let q_in: f64 = zones
        .iter()
        .filter(|z| z.kind == ZoneKind::Inflow)
        .map(|z| z.mean_speed(t) * (z.span[1] - z.span[0]))
        .sum();
    let held = excess + excess_integral / VOLUME_INTEGRAL_TIME;
    let u_b = (q_in + held / VOLUME_RELAXATION) / (open as f64 * depth);
    for z in zones.iter().filter(|z| z.kind == ZoneKind::Pressure) {
        let member = |p: &Particles, i: usize| p.kind[i] == Kind::Outflow && z.holds(p.x[i], p.y[i]);
        let (mut sum, mut n) = (0.0, 0usize);
        for i in (0..parts.len()).filter(|&i| member(parts, i)) {
            sum -= parts.u[i] * z.normal[0] + parts.v[i] * z.normal[1];
            n += 1;
        }
        if n == 0 {
            continue;
        }
        let d = u_b - sum / n as f64;
        for i in 0..parts.len() {
            if member(parts, i) {
                parts.u[i] -= d * z.normal[0];
                parts.v[i] -= d * z.normal[1];
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene;
    use crate::sph::open_boundary::zones;
    use crate::sph::particles::ParticleInit;

    /// The tank's right pressure strip, flowing out at the nozzle's share plus 1 cm/s with a
    /// profile (faster on top), is brought to the share and keeps its profile; a volume excess
    /// adds excess / (n H T_V), its integral integral / (T_I n H T_V); without a free surface
    /// nothing changes.
    #[test]
    fn pressure_zone_passes_the_nozzles_flux() {
        let sc = scene::load("tank-bottom-jet", &[]).unwrap().scene;
        let z = zones(&sc, 0.02);
        let h = 0.2;
        let imposed = ImposedPressure { rho0: 1000.0, c0: 14.0, hydrostatic: Some((9.81, h)) };
        let u_ext = 1.0 * 0.02 / (2.0 * h); // U0 b over the two ends' depth
        let strip = |u: f64| {
            let mut p = Particles::default();
            for k in 0..10 {
                let mut q =
                    ParticleInit::at_rest(0.505, 0.01 + 0.02 * k as f64, 0.0, 1000.0, 0.005, Kind::Outflow);
                q.u = u + 0.01 * (k as f64 - 4.5); // outward on the right
                p.push(q);
            }
            p
        };
        let mean = |p: &Particles| p.u.iter().sum::<f64>() / p.len() as f64;
        let mut p = strip(u_ext + 0.01);
        hold_discharge(&mut p, &z, &imposed, h, 10.0, 0.0, 0.0);
        assert!((mean(&p) - u_ext).abs() < 1e-12, "{}", mean(&p));
        assert!((p.u[9] - p.u[0] - 0.09).abs() < 1e-12, "the profile is kept");
        let mut p = strip(u_ext);
        hold_discharge(&mut p, &z, &imposed, h, 10.0, 0.004, 0.0);
        let want = u_ext + 0.004 / (VOLUME_RELAXATION * 2.0 * h);
        assert!((mean(&p) - want).abs() < 1e-12, "{} against {want}", mean(&p));
        // An integral of the excess I adds I / (T_I n H T_V); a deficit's draws less.
        let mut p = strip(u_ext);
        hold_discharge(&mut p, &z, &imposed, h, 10.0, 0.0, -0.02);
        let want = u_ext - 0.02 / (VOLUME_INTEGRAL_TIME * VOLUME_RELAXATION * 2.0 * h);
        assert!((mean(&p) - want).abs() < 1e-12, "{} against {want}", mean(&p));
        let still = ImposedPressure { hydrostatic: None, ..imposed };
        let mut p = strip(u_ext + 0.01);
        hold_discharge(&mut p, &z, &still, h, 10.0, 0.0, 0.0);
        assert!((mean(&p) - u_ext - 0.01).abs() < 1e-12);
    }
}
