//! Error measures of the validation scenes against their exact solutions or published data,
//! shared by the tests and the study command.

pub mod interpolate;
pub mod jet;
pub mod noise;
pub mod reference;
pub mod series;
pub mod vorticity;

pub use interpolate::Interpolator;
pub use series::SeriesRow;

use crate::sph::{Kind, Snapshot};

/// Relative L2 error of the fluid's u against the steady plane Poiseuille profile
/// ```text
/// u(y) = F (y - y0) (L - (y - y0)) / (2 nu)
/// ```
/// between plates at y0 and y0 + L:  sqrt( sum (u - u_exact)^2 / sum u_exact^2 ).
pub fn poiseuille_error(s: &Snapshot, force: f64, nu: f64, y0: f64, width: f64) -> f64 {
    let (mut num, mut den) = (0.0, 0.0);
    for i in fluid(s) {
        let y = s.y[i] - y0;
        let exact = force * y * (width - y) / (2.0 * nu);
        num += (s.u[i] - exact).powi(2);
        den += exact * exact;
    }
    (num / den).sqrt()
}

/// Decay rate of the kinetic energy, the least-squares slope of -ln KE against t.
/// For the Taylor-Green vortex in a unit box the exact rate is 16 pi^2 / Re.
pub fn kinetic_energy_decay_rate(series: &[SeriesRow]) -> f64 {
    let pts: Vec<(f64, f64)> =
        series.iter().filter(|r| r.kinetic_energy > 0.0).map(|r| (r.t, r.kinetic_energy.ln())).collect();
    let n = pts.len() as f64;
    let (mt, mk) = (pts.iter().map(|p| p.0).sum::<f64>() / n, pts.iter().map(|p| p.1).sum::<f64>() / n);
    let cov: f64 = pts.iter().map(|p| (p.0 - mt) * (p.1 - mk)).sum();
    let var: f64 = pts.iter().map(|p| (p.0 - mt).powi(2)).sum();
    -cov / var
}

/// Hydrostatic errors of a still tank of depth `depth` (free surface at y0 + depth):
/// (RMS of p - rho0 g (H - y) over the fluid, divided by rho0 g H;  max |v| / sqrt(g H)).
pub fn hydrostatic_error(s: &Snapshot, rho0: f64, g: f64, y0: f64, depth: f64) -> (f64, f64) {
    let (mut sum, mut n, mut vmax) = (0.0, 0usize, 0.0f64);
    for i in fluid(s) {
        let exact = rho0 * g * (depth - (s.y[i] - y0));
        sum += (s.p[i] - exact).powi(2);
        n += 1;
        vmax = vmax.max(s.u[i].hypot(s.v[i]));
    }
    ((sum / n as f64).sqrt() / (rho0 * g * depth), vmax / (g * depth).sqrt())
}

/// The surge front: the largest x reached by the fluid (particle centre plus dx/2).
pub fn surge_front(s: &Snapshot, dx: f64) -> f64 {
    fluid(s).map(|i| s.x[i]).fold(f64::NEG_INFINITY, f64::max) + 0.5 * dx
}

/// Free-surface level over `[x0, x1)`: the highest fluid particle there plus dx/2.
pub fn surface_level(s: &Snapshot, x0: f64, x1: f64, dx: f64) -> f64 {
    fluid(s).filter(|&i| s.x[i] >= x0 && s.x[i] < x1).map(|i| s.y[i]).fold(f64::NEG_INFINITY, f64::max)
        + 0.5 * dx
}

/// Martin & Moyce (1952), the 2:1 column's measured surge front: (T, Z) pairs, Z = x / a,
/// T = t sqrt(2 g / a) (assets/README.md gives the table's source and checks).
pub fn martin_moyce() -> Vec<(f64, f64)> {
    table(include_str!("../../assets/martin-moyce-1952-surge-front.csv"))
}

/// Koshizuka & Oka (1996), the same 2:1 collapse computed with MPS: (T, Z) pairs as above.
pub fn koshizuka_oka_mps() -> Vec<(f64, f64)> {
    table(include_str!("../../assets/koshizuka-oka-1996-mps-surge-front.csv"))
}

/// A two-column CSV table with a header line.
fn table(text: &str) -> Vec<(f64, f64)> {
    text.lines()
        .skip(1)
        .filter_map(|l| {
            let (t, z) = l.split_once(',')?;
            Some((t.trim().parse().ok()?, z.trim().parse().ok()?))
        })
        .collect()
}

/// Linear interpolation of a curve sampled at increasing abscissae; `None` outside it.
pub fn interpolate(curve: &[(f64, f64)], t: f64) -> Option<f64> {
    let k = curve.iter().position(|p| p.0 >= t)?;
    if k == 0 {
        return (curve[0].0 == t).then_some(curve[0].1);
    }
    let (p0, p1) = (curve[k - 1], curve[k]);
    Some(p0.1 + (p1.1 - p0.1) * (t - p0.0) / (p1.0 - p0.0))
}

/// Largest relative error max_k |Z_sim(T_k - delay) / Z_k - 1| of a simulated front against
/// reference points (T_k, Z_k), the simulation started `delay` later than the reference's
/// clock. Points the simulation does not reach count as infinite error.
pub fn front_error(sim: &[(f64, f64)], reference: &[(f64, f64)], delay: f64) -> f64 {
    reference
        .iter()
        .map(|&(t, z)| interpolate(sim, t - delay).map_or(f64::INFINITY, |zs| (zs / z - 1.0).abs()))
        .fold(0.0, f64::max)
}

/// The delay in [0, max_delay] (searched in steps of 0.005) that minimises [`front_error`],
/// and that error: the one-parameter fit of an experiment's start-up (a released column
/// does not start at the instant its clock does) before the shapes of the curves are compared.
pub fn fit_front_delay(sim: &[(f64, f64)], reference: &[(f64, f64)], max_delay: f64) -> (f64, f64) {
    let steps = (max_delay / 0.005).round() as usize;
    (0..=steps)
        .map(|k| {
            let d = k as f64 * 0.005;
            (d, front_error(sim, reference, d))
        })
        .fold((0.0, f64::INFINITY), |best, c| if c.1 < best.1 { c } else { best })
}

/// Least-squares slope of ys on xs.
pub fn least_squares_slope(xs: &[f64], ys: &[f64]) -> f64 {
    let n = xs.len() as f64;
    let (mx, my) = (xs.iter().sum::<f64>() / n, ys.iter().sum::<f64>() / n);
    let sxy: f64 = xs.iter().zip(ys).map(|(x, y)| (x - mx) * (y - my)).sum();
    sxy / xs.iter().map(|x| (x - mx).powi(2)).sum::<f64>()
}

/// Observed order of convergence between errors e1 at spacing dx1 and e2 at dx2.
pub fn observed_order(dx1: f64, e1: f64, dx2: f64, e2: f64) -> f64 {
    (e1 / e2).ln() / (dx1 / dx2).ln()
}

fn fluid(s: &Snapshot) -> impl Iterator<Item = usize> + '_ {
    (0..s.len()).filter(|&i| s.kind[i] == Kind::Fluid)
}

#[cfg(test)]
mod front_tests {
    use super::*;

    /// A front that runs 0.2 behind a reference is recovered with its delay and no error.
    #[test]
    fn fitted_delay_recovers_a_shift() {
        let sim: Vec<(f64, f64)> =
            (0..400).map(|k| (k as f64 * 0.01, 1.0 + (k as f64 * 0.01).powi(2))).collect();
        let reference: Vec<(f64, f64)> =
            [1.0, 1.5, 2.0, 2.5].iter().map(|&t: &f64| (t, 1.0 + (t - 0.2).powi(2))).collect();
        let (d, e) = fit_front_delay(&sim, &reference, 0.5);
        assert!((d - 0.2).abs() < 1e-9 && e < 1e-3, "delay {d}, error {e}");
        assert!(front_error(&sim, &reference, 0.0) > 0.1);
        assert_eq!(front_error(&sim, &[(9.0, 1.0)], 0.0), f64::INFINITY);
    }
}
