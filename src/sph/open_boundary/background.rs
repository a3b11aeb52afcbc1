//! The background pressure's systematic pull beside the pressure strips, cancelled.

use rayon::prelude::*;

use super::{Zone, ZoneKind};
use crate::sph::kernel::Kernel;
use crate::sph::neighbours::CellGrid;
use crate::sph::particles::Particles;
use crate::sph::snapshot::Kind;

/// Half-width of the window along a strip over which [`balance_background`] averages, in
/// kernel supports: short enough to follow the imbalance into a corner (where two strips
/// meet it is twice a side's), long enough to hold about ten particles of a row.
pub const BALANCE_WINDOW: f64 = 2.0;

/// Cancels the systematic part of the background pressure's pull beside the pressure
/// strips, keeping its fluctuating part.
///
/// The background pressure p_b enters each pair's pressure term as 2 p_b, so a fluid
/// particle feels -2 p_b G / rho_a with G = sum_b grad_a W V_b. Inside the fluid G averages
/// to zero (its fluctuations keep a disordered arrangement regular); on the first rows beside
/// a strip the strip's lattice supplies 3-13 % less of the sum than the disordered fluid it
/// faces, and the net pull out of the domain (about 13 mm/s^2 at p_b = 1 Pa) holds the fluid
/// there below the sides' ambient pressure.
///
/// So for each fluid particle whose kernel reaches a strip's particles, and no wall's or
/// inflow's (where other terms balance G), and for each pressure zone whose line lies within
/// its kernel's reach, the mean of G . n over its neighbours along that line (one dx deep row,
/// counted from the line, within [`BALANCE_WINDOW`] supports along it) is taken, and
/// ```text
/// dv_a/dt += 2 p_b mean(G . n) n / rho_a
/// ```
/// only the local mean of the normal imbalance goes. Only pressure zones: their lanes that
/// draw fluid in are refilled on the lattice, and it is against the lattice that the fluid's
/// sum falls short; an outflow strip is made of the fluid's own particles
/// (measurements: docs/notes/2026-12-21-open-boundaries.md).
#[allow(clippy::too_many_arguments)]
pub fn balance_background(
    zones: &[Zone],
    parts: &Particles,
    vol: &[f64],
    grid: &CellGrid,
    kernel: Kernel,
    p_background: f64,
    dx: f64,
    rates: &mut [[f64; 3]],
) {
    if p_background == 0.0 || zones.iter().all(|z| z.kind != ZoneKind::Pressure) {
        return;
    }
    let support = kernel.support();
    let (x, y) = (&parts.x[..], &parts.y[..]);
    let beside = |z: &Zone, a: usize| {
        let (s, tau) = z.coords(x[a], y[a]);
        (z.kind == ZoneKind::Pressure && (0.0..support).contains(&s) && z.covers(tau)).then_some((s, tau))
    };
    // (zone, row, tau, G . n, particle) for each particle beside a strip and each zone it
    // is beside.
    let mut found: Vec<(usize, i64, f64, f64, usize)> = (0..parts.len())
        .into_par_iter()
        .with_min_len(1024)
        .flat_map_iter(|a| {
            let near = parts.kind[a] == Kind::Fluid && zones.iter().any(|z| beside(z, a).is_some());
            let mut g = [0.0; 2];
            let (mut strip, mut other) = (false, false);
            if near {
                grid.for_each_neighbour(a, x, y, support, |b, rx, ry, r2| {
                    let kb = parts.kind[b];
                    strip |= kb == Kind::Outflow;
                    other |= matches!(kb, Kind::Wall | Kind::Inflow);
                    let f = kernel.grad_factor(r2.sqrt()) * vol[b];
                    g[0] += f * rx;
                    g[1] += f * ry;
                });
            }
            let keep = near && strip && !other;
            zones.iter().enumerate().filter(move |_| keep).filter_map(move |(zi, z)| {
                let (s, tau) = beside(z, a)?;
                Some((zi, (s / dx).floor() as i64, tau, g[0] * z.normal[0] + g[1] * z.normal[1], a))
            })
        })
        .collect();
    found.sort_unstable_by(|p, q| (p.0, p.1).cmp(&(q.0, q.1)).then(p.2.total_cmp(&q.2)));
    let half = BALANCE_WINDOW * support;
    let mut sums = Vec::with_capacity(found.len() + 1);
    for group in found.chunk_by(|p, q| (p.0, p.1) == (q.0, q.1)) {
        // Prefix sums of G . n along the row, then each particle's window mean.
        sums.clear();
        sums.push(0.0);
        for e in group {
            sums.push(sums[sums.len() - 1] + e.3);
        }
        for &(zi, _, tau, _, a) in group {
            let lo = group.partition_point(|e| e.2 < tau - half);
            let hi = group.partition_point(|e| e.2 <= tau + half);
            let mean = (sums[hi] - sums[lo]) / (hi - lo) as f64;
            let c = 2.0 * p_background * mean / parts.rho[a];
            rates[a][0] += c * zones[zi].normal[0];
            rates[a][1] += c * zones[zi].normal[1];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::{self, Edge};
    use crate::sph::open_boundary::zones;
    use crate::sph::particles::ParticleInit;

    /// Beside a pressure strip, the correction takes out the local mean of the background
    /// pressure's normal pull along each row and nothing else: a jittered fluid under the top
    /// strip of the free jet's box, periodic along it (0.2 m), p_b = 1 Pa. Before, the first
    /// row is pulled outwards on average (measured 2.6 mm/s^2); after, each particle that
    /// reaches the strip is shifted by its window's mean pull, every row's mean pull is gone
    /// (row 0: to 2.5 % of it; the rows behind, whose mean is below their noise, to within two
    /// standard errors), their fluctuations stay (spread kept within 20 %), the tangential
    /// pull is untouched, and so is every other particle.
    #[test]
    fn background_balance_cancels_each_rows_mean_pull() {
        let sc = scene::load("free-jet", &[]).unwrap().scene;
        let (dx, rho0, pbg) = (sc.resolution.dx, 1000.0, 1.0);
        let kernel = Kernel::new(sc.h());
        let support = kernel.support();
        let z = zones(&sc, 3.0 * dx);
        let top = z.iter().find(|z| z.edge == Edge::Top).unwrap();
        let (y_line, nrm) = (top.origin[1], top.normal);
        let mut p = Particles::default();
        // A deterministic jitter of up to 0.15 dx each way.
        let mut seed = 12345u64;
        let mut jitter = || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            0.3 * dx * ((seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5)
        };
        for i in 0..40 {
            let x = 0.3 + (i as f64 + 0.5) * dx;
            for j in 0..3 {
                p.push(ParticleInit::at_rest(
                    x,
                    y_line + (j as f64 + 0.5) * dx,
                    0.0,
                    rho0,
                    dx,
                    Kind::Outflow,
                ));
            }
            for j in 0..12 {
                let (jx, jy) = (jitter(), jitter());
                let y = y_line - (j as f64 + 0.5) * dx + jy;
                p.push(ParticleInit::at_rest(x + jx, y, 0.0, rho0, dx, Kind::Fluid));
            }
        }
        let mut grid = CellGrid::new(
            crate::sph::neighbours::Axis::new(0.3, 0.5, support, true),
            crate::sph::neighbours::Axis::new(y_line - 0.1, y_line + 0.05, support, false),
        );
        grid.set_range(support);
        let order = grid.sort(&p.x, &p.y).to_vec();
        p.permute(&order, &mut Default::default());
        grid.build_lists(&p.x, &p.y);
        let vol: Vec<f64> = p.mass.iter().zip(&p.rho).map(|(m, r)| m / r).collect();
        // The background pull -2 p_b G / rho of each particle.
        let pull = |a: usize| {
            let mut g = [0.0; 2];
            grid.for_each_neighbour(a, &p.x, &p.y, support, |b, rx, ry, r2| {
                let f = kernel.grad_factor(r2.sqrt()) * vol[b];
                g[0] += f * rx;
                g[1] += f * ry;
            });
            [-2.0 * pbg * g[0] / p.rho[a], -2.0 * pbg * g[1] / p.rho[a]]
        };
        let mut rates = vec![[0.0; 3]; p.len()];
        balance_background(&z, &p, &vol, &grid, kernel, pbg, dx, &mut rates);
        // The fluid particles whose kernel reaches the strip's.
        let beside = |a: usize| {
            let mut reach = false;
            grid.for_each_neighbour(a, &p.x, &p.y, support, |b, _, _, _| reach |= p.kind[b] == Kind::Outflow);
            p.kind[a] == Kind::Fluid && reach
        };
        let (rows, half) = ((support / dx).ceil() as usize, BALANCE_WINDOW * support);
        for a in (0..p.len()).filter(|&a| !beside(a)) {
            assert_eq!(rates[a], [0.0; 3], "a particle out of the strip's reach at {}", y_line - p.y[a]);
        }
        for row in 0..rows {
            let members: Vec<usize> = (0..p.len())
                .filter(|&a| beside(a) && ((y_line - p.y[a]) / dx).floor() as usize == row)
                .collect();
            if row > 1 && members.is_empty() {
                continue; // (2h = 2.66 dx: few if any in row 2 reach the strip's first row)
            }
            let n = members.len() as f64;
            let along = |v: [f64; 2]| v[0] * nrm[0] + v[1] * nrm[1];
            let before = members.iter().map(|&a| along(pull(a))).sum::<f64>() / n;
            let after =
                members.iter().map(|&a| along(pull(a)) + along([rates[a][0], rates[a][1]])).sum::<f64>() / n;
            let spread = |f: &dyn Fn(usize) -> f64| {
                (members.iter().map(|&a| (f(a) - before).powi(2)).sum::<f64>() / n).sqrt()
            };
            let corrected = |a: usize| along(pull(a)) + along([rates[a][0], rates[a][1]]);
            let (s0, s1) = (spread(&|a| along(pull(a))), spread(&corrected));
            if row == 0 {
                assert!(before < -2e-3, "row 0 pulled {before} m/s^2 along n before (outwards < 0)");
                // The windows are one-sided at the ends of the strip (0.3 and 0.5 m) and do
                // not wrap, so the row's mean keeps a little (measured 2.5 % of it).
                assert!(after.abs() < 0.05 * before.abs(), "row {row}: {before} -> {after}");
            }
            // Every row: the mean left is within 5 % of the mean before, or within two standard
            // errors of the row's mean pull where the fluctuations hide the mean (row 1: 2.5 ->
            // 1.1 mm/s^2, standard error 4.5 mm/s^2).
            let standard_error = s0 / n.sqrt();
            assert!(
                after.abs() < (0.05 * before.abs()).max(2.0 * standard_error),
                "row {row}: mean pull {before} -> {after}, standard error {standard_error}"
            );
            assert!(s1 > 0.8 * s0, "row {row}: the fluctuations went from {s0} to {s1}");
            for &a in &members {
                assert_eq!(rates[a][0], 0.0, "no tangential change");
                // Each particle's shift is its window's mean pull, sum by sum.
                let window: Vec<usize> =
                    members.iter().copied().filter(|&m| (p.x[m] - p.x[a]).abs() <= half).collect();
                let mean = window.iter().map(|&m| along(pull(m))).sum::<f64>() / window.len() as f64;
                assert!((along([rates[a][0], rates[a][1]]) + mean).abs() < 1e-12, "row {row}");
            }
        }
    }
}
