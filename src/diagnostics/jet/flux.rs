//! The jet's kinematic momentum flux J = integral of u_s (u_s - u_a) dn across its axis,
//! from the interpolated profile or summed over the particles, and the nozzle's.

use super::Interpolator;
use crate::scene::Profile;
use crate::sph::{Kind, Snapshot};

/// The jet's kinematic momentum flux across the section at distance `s` along its axis,
/// J = integral of u_s (u_s - u_a) dn (u_a the co-flowing current's speed, 0 in still fluid),
/// by the trapezoidal rule on a line of half-length `reach` sampled every `step`, from the
/// velocity maximum outwards on each side until the excess u_s - u_a falls below 1 % of its
/// peak (the ambient return flow around a jet in a tank is not the jet's momentum). In a free
/// jet J is conserved along the axis: it equals the nozzle's U0^2 b (uniform exit profile).
pub fn momentum_flux(
    ip: &Interpolator,
    origin: [f64; 2],
    dir: [f64; 2],
    s: f64,
    reach: f64,
    step: f64,
    ambient: f64,
) -> Option<f64> {
    let speed: Vec<Option<f64>> =
        ip.line(origin, dir, s, reach, step).into_iter().map(|p| p.map(|(_, u, _)| u)).collect();
    let (imax, peak) = speed
        .iter()
        .enumerate()
        .filter_map(|(k, u)| u.map(|u| (k, u - ambient)))
        .max_by(|a, b| a.1.total_cmp(&b.1))?;
    if peak <= 0.0 {
        return None;
    }
    // u_s (u_s - u_a) at sample k, where the excess is still above 1 % of the peak.
    let f = |k: usize| {
        speed.get(k).copied().flatten().filter(|u| u - ambient > 0.01 * peak).map(|u| u * (u - ambient))
    };
    let mut j = 0.0;
    for dirn in [1isize, -1] {
        let mut k = imax;
        while let Some((a, next)) = f(k).zip(k.checked_add_signed(dirn)) {
            let Some(b) = f(next) else { break };
            j += 0.5 * (a + b) * step;
            k = next;
        }
    }
    Some(j)
}

/// The fluid particles of the slab 2 dx thick across the axis (from `origin` along `dir`) at
/// distance `s`, within `reach` of the axis, each with its velocity along the axis u_s.
fn slab(
    snap: &Snapshot,
    dx: f64,
    origin: [f64; 2],
    dir: [f64; 2],
    s: f64,
    reach: f64,
) -> impl Iterator<Item = (usize, f64)> + '_ {
    let normal = [-dir[1], dir[0]];
    (0..snap.len()).filter(|&i| snap.kind[i] == Kind::Fluid).filter_map(move |i| {
        let (rx, ry) = (snap.x[i] - origin[0], snap.y[i] - origin[1]);
        let (si, ni) = (rx * dir[0] + ry * dir[1], rx * normal[0] + ry * normal[1]);
        ((si - s).abs() < dx && ni.abs() <= reach).then(|| (i, snap.u[i] * dir[0] + snap.v[i] * dir[1]))
    })
}

/// The jet's kinematic momentum flux J = integral of u_s (u_s - u_a) dn across the axis at
/// distance `s`, summed over the particles themselves: J = sum_i V_i u_s (u_s - u_a) / (2 dx)
/// over the fluid particles of a slab 2 dx thick centred on the station, within `reach` of
/// the axis, whose excess u_s - u_a is above 1 % of the slab's peak (V_i = dx^2). Unlike
/// [`momentum_flux`] it is unbiased where the jet is a few particles wide (the kernel's
/// smoothing takes about 15 % off a top hat's integral of u^2 at b = 4 dx).
pub fn momentum_flux_particles(
    snap: &Snapshot,
    dx: f64,
    origin: [f64; 2],
    dir: [f64; 2],
    s: f64,
    reach: f64,
    ambient: f64,
) -> Option<f64> {
    let slab: Vec<f64> = slab(snap, dx, origin, dir, s, reach).map(|(_, us)| us).collect();
    let peak = slab.iter().map(|u| u - ambient).fold(f64::NEG_INFINITY, f64::max);
    if peak.is_nan() || peak <= 0.0 {
        return None;
    }
    let sum: f64 = slab.iter().filter(|&&u| u - ambient > 0.01 * peak).map(|u| u * (u - ambient)).sum();
    Some(sum * dx * dx / (2.0 * dx))
}

/// The kinematic flow force across the whole section at distance `s` along a vertical jet's
/// axis (gravity along -y), S / rho0 = integral of (u_s^2 + (p - p_h) / rho0) dn, summed over
/// the fluid particles of a slab 2 dx thick within `reach` of the axis as
/// sum_i V_i (u_s^2 + (p_i - p_h(y_i)) / rho0) / (2 dx) (V_i = dx^2), p_h = rho0 g (level - y)
/// the hydrostatic pressure under the surface `level`. Between two sections that span the
/// tank, with open ends at the hydrostatic pressure, the steady flow conserves it: what the
/// jet gains in momentum flux it loses in pressure (the flow force of a plunging jet).
#[allow(clippy::too_many_arguments)]
pub fn flow_force_particles(
    snap: &Snapshot,
    dx: f64,
    origin: [f64; 2],
    dir: [f64; 2],
    s: f64,
    reach: f64,
    level: f64,
    rho0: f64,
    g: f64,
) -> f64 {
    let sum: f64 = slab(snap, dx, origin, dir, s, reach)
        .map(|(i, us)| us * us + (snap.p[i] - rho0 * g * (level - snap.y[i])) / rho0)
        .sum();
    sum * dx * dx / (2.0 * dx)
}

/// The kinematic momentum flux K = int u^2 dy of a slot of width `b` at mean velocity `u`
/// (m^3/s^2): K = f U^2 b, f the profile's [`Profile::momentum_factor`] (1 uniform, 1.2 parabolic).
pub fn nozzle_momentum_flux(profile: Profile, u: f64, b: f64) -> f64 {
    profile.momentum_factor() * u * u * b
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nozzle_momentum_flux_of_each_profile() {
        assert!((nozzle_momentum_flux(Profile::Uniform, 0.1, 0.02) - 2e-4).abs() < 1e-15);
        assert!((nozzle_momentum_flux(Profile::Parabolic, 0.1, 0.02) - 2.4e-4).abs() < 1e-15);
    }
}
