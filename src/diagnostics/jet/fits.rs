//! Power laws fitted to a jet's measured decay and spread.

/// A power law y = a (x - x0)^n fitted to samples.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct PowerLaw {
    pub a: f64,
    pub n: f64,
    /// The virtual origin (m).
    pub x0: f64,
}

/// Fits y = a (x - x0)^n to each of the series `ys` (sharing abscissae `xs` and one virtual
/// origin x0, as a jet's centreline velocity and half-width do): for each x0 on a fine grid in
/// `x0_range` below min(xs), least squares of log y on log(x - x0); the x0 with the smallest
/// summed residual wins. Returns one law a series.
pub fn fit_power_laws(xs: &[f64], ys: &[&[f64]], x0_range: [f64; 2]) -> Vec<PowerLaw> {
    let xmin = xs.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = x0_range[1].min(xmin - 1e-9 * xmin.abs().max(1.0));
    let fit = |x0: f64, y: &[f64]| {
        let lx: Vec<f64> = xs.iter().map(|x| (x - x0).ln()).collect();
        let ly: Vec<f64> = y.iter().map(|v| v.ln()).collect();
        let m = lx.len() as f64;
        let (mx, my) = (lx.iter().sum::<f64>() / m, ly.iter().sum::<f64>() / m);
        let sxx: f64 = lx.iter().map(|v| (v - mx).powi(2)).sum();
        let sxy: f64 = lx.iter().zip(&ly).map(|(a, b)| (a - mx) * (b - my)).sum();
        let n = sxy / sxx;
        let c = my - n * mx;
        let res: f64 = lx.iter().zip(&ly).map(|(a, b)| (b - c - n * a).powi(2)).sum();
        (PowerLaw { a: c.exp(), n, x0 }, res)
    };
    let steps = 2000;
    let best = (0..=steps)
        .map(|k| x0_range[0] + (hi - x0_range[0]) * k as f64 / steps as f64)
        .map(|x0| {
            let fits: Vec<(PowerLaw, f64)> = ys.iter().map(|y| fit(x0, y)).collect();
            let r: f64 = fits.iter().map(|f| f.1).sum();
            (fits, r)
        })
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .expect("a non-empty grid");
    best.0.into_iter().map(|f| f.0).collect()
}

#[cfg(test)]
mod tests {
    use super::super::bickley;
    use super::*;

    /// The fit recovers a Bickley jet's laws and virtual origin from samples over 10-40 b.
    #[test]
    fn power_law_fit_recovers_bickley() {
        let (k, nu, x0) = (2e-4, 6.6667e-5, -0.05);
        let xs: Vec<f64> = (10..=40).step_by(3).map(|i| i as f64 * 0.02).collect();
        let (um, yh): (Vec<f64>, Vec<f64>) = xs.iter().map(|&x| bickley(k, nu, x - x0)).unzip();
        let laws = fit_power_laws(&xs, &[&um, &yh], [-0.3, 0.1]);
        assert!((laws[0].n + 1.0 / 3.0).abs() < 1e-3 && (laws[1].n - 2.0 / 3.0).abs() < 1e-3, "{laws:?}");
        assert!((laws[0].x0 - x0).abs() < 1e-3);
        let (a_u, a_b) = bickley(k, nu, 1.0);
        assert!((laws[0].a / a_u - 1.0).abs() < 1e-2 && (laws[1].a / a_b - 1.0).abs() < 1e-2);
    }
}
