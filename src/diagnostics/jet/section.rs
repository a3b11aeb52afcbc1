//! Cross-sections of a jet: its centreline velocity, half-widths, trajectory and tracer
//! centroid on a probe line across its axis, instantaneous or of the mean profile.

use super::Interpolator;

/// One cross-section of a jet.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Section {
    /// Distance along the jet axis from the nozzle (m).
    pub s: f64,
    /// Centreline (maximum) streamwise velocity (m/s).
    pub u_max: f64,
    /// Half-width: half the distance between the points where u = u_max / 2 (m).
    pub half_width: f64,
    /// Tracer half-width: half the distance between the points where C = C_max / 2 (m).
    pub tracer_half_width: f64,
    /// Cross-stream position of the velocity maximum (m, from the axis).
    pub y_max: f64,
    /// Tracer centroid, sum C n / sum C over the line (m, from the axis).
    pub tracer_centroid: f64,
    /// Volume flux beyond the current's ([`volume_flux`], m^2/s; NaN without a positive peak).
    pub volume_flux: f64,
}

/// The cross-section at distance `s` along a jet issuing at `origin` in direction `dir`
/// (unit vector), sampled on a line of half-length `reach` every `step`. Streamwise velocity
/// is the component along `dir`. None where the line finds no fluid or no clear maximum.
pub fn section(
    ip: &Interpolator,
    origin: [f64; 2],
    dir: [f64; 2],
    s: f64,
    reach: f64,
    step: f64,
) -> Option<Section> {
    section_in_current(ip, origin, dir, s, reach, step, 0.0)
}

/// [`section`] of a jet in a co-flowing current of speed `ambient`: the half-width is where
/// the excess velocity u_s - ambient falls to half its peak.
pub fn section_in_current(
    ip: &Interpolator,
    origin: [f64; 2],
    dir: [f64; 2],
    s: f64,
    reach: f64,
    step: f64,
    ambient: f64,
) -> Option<Section> {
    let pts: Vec<(f64, f64, f64)> = ip.line(origin, dir, s, reach, step).into_iter().flatten().collect();
    section_of(s, &pts, ambient)
}

/// Time-averaged profiles of a jet at fixed stations: the average of the instantaneous
/// profiles, whose centreline velocity and half-width are those of the mean flow (averaging
/// the instantaneous maxima instead would bias a wavering jet's centreline velocity upwards).
pub struct MeanProfiles {
    origin: [f64; 2],
    dir: [f64; 2],
    stations: Vec<f64>,
    reach: f64,
    step: f64,
    /// Per station and sample point: (sum n, sum u_s, sum C, count).
    sums: Vec<Vec<(f64, f64, f64, u32)>>,
}

impl MeanProfiles {
    pub fn new(origin: [f64; 2], dir: [f64; 2], stations: &[f64], reach: f64, step: f64) -> Self {
        let n = (2.0 * reach / step).round() as usize + 1;
        MeanProfiles {
            origin,
            dir,
            stations: stations.to_vec(),
            reach,
            step,
            sums: vec![vec![(0.0, 0.0, 0.0, 0); n]; stations.len()],
        }
    }

    /// Adds the profiles of one snapshot.
    pub fn add(&mut self, ip: &Interpolator) {
        for (k, &s) in self.stations.iter().enumerate() {
            for (acc, p) in
                self.sums[k].iter_mut().zip(ip.line(self.origin, self.dir, s, self.reach, self.step))
            {
                if let Some((e, u, c)) = p {
                    *acc = (acc.0 + e, acc.1 + u, acc.2 + c, acc.3 + 1);
                }
            }
        }
    }

    /// The sections of the mean profiles (None where a station has no clear jet).
    pub fn sections(&self) -> Vec<Option<Section>> {
        self.sections_in_current(0.0)
    }

    /// [`Self::sections`] in a current of speed `ambient` (see [`section_in_current`]).
    pub fn sections_in_current(&self, ambient: f64) -> Vec<Option<Section>> {
        (0..self.stations.len()).map(|k| section_of(self.stations[k], &self.profile(k), ambient)).collect()
    }

    /// The mean profile at station k: (n, u_s, C) at the sample points any snapshot reached.
    pub fn profile(&self, k: usize) -> Vec<(f64, f64, f64)> {
        self.sums[k]
            .iter()
            .filter(|a| a.3 > 0)
            .map(|a| {
                let n = a.3 as f64;
                (a.0 / n, a.1 / n, a.2 / n)
            })
            .collect()
    }

    /// The stations (m along the axis).
    pub fn stations(&self) -> &[f64] {
        &self.stations
    }
}

/// The volume flux of a profile of (n, u_s, C) samples in order across a jet in a current of
/// speed `ambient`: the integral of the excess velocity u_s - ambient over the run of samples
/// around its peak where it is positive (trapezoidal, the ends at the zero crossings), the
/// flux the jet carries beyond the current's (m^2/s); None without a positive peak.
pub fn volume_flux(pts: &[(f64, f64, f64)], ambient: f64) -> Option<f64> {
    let ex = |k: usize| pts[k].1 - ambient;
    let (imax, _) = pts.iter().enumerate().max_by(|a, b| a.1.1.total_cmp(&b.1.1))?;
    if ex(imax).is_nan() || ex(imax) <= 0.0 {
        return None;
    }
    let (mut lo, mut hi) = (imax, imax);
    while lo > 0 && ex(lo - 1) > 0.0 {
        lo -= 1;
    }
    while hi + 1 < pts.len() && ex(hi + 1) > 0.0 {
        hi += 1;
    }
    let mut q: f64 = (lo..hi).map(|k| 0.5 * (ex(k) + ex(k + 1)) * (pts[k + 1].0 - pts[k].0)).sum();
    // The triangles out to where the excess crosses zero between samples.
    let tail = |inner: usize, outer: usize| {
        let (a, b) = (ex(inner), ex(outer));
        0.5 * a * (a / (a - b)) * (pts[outer].0 - pts[inner].0).abs()
    };
    if lo > 0 {
        q += tail(lo, lo - 1);
    }
    if hi + 1 < pts.len() {
        q += tail(hi, hi + 1);
    }
    Some(q)
}

/// The section of a profile of (n, u_s, C) samples in order across the jet, in a current of
/// speed `ambient`.
fn section_of(s: f64, pts: &[(f64, f64, f64)], ambient: f64) -> Option<Section> {
    if pts.len() < 3 {
        return None;
    }
    let (imax, &(y_max, u_max, _)) = pts.iter().enumerate().max_by(|a, b| a.1.1.total_cmp(&b.1.1))?;
    // No jet (yet) where nothing moves faster than the ambient: no section, rather than the
    // half-width of noise.
    if u_max.is_nan() || u_max <= ambient {
        return None;
    }
    let c_max = pts.iter().map(|p| p.2).fold(f64::NEG_INFINITY, f64::max);
    let half_width = width_at(pts, imax, ambient + 0.5 * (u_max - ambient), |p| p.1)?;
    let icmax = pts.iter().position(|p| p.2 == c_max)?;
    let tracer_half_width =
        if c_max > 0.0 { width_at(pts, icmax, 0.5 * c_max, |p| p.2).unwrap_or(f64::NAN) } else { f64::NAN };
    let (sc, scy) = pts.iter().fold((0.0, 0.0), |(a, b), p| (a + p.2, b + p.2 * p.0));
    Some(Section {
        s,
        u_max,
        half_width,
        tracer_half_width,
        y_max,
        tracer_centroid: if sc > 0.0 { scy / sc } else { f64::NAN },
        volume_flux: volume_flux(pts, ambient).unwrap_or(f64::NAN),
    })
}

/// Half the distance between the crossings of `level` on either side of the peak at `ipeak`,
/// each found by linear interpolation between samples.
fn width_at(
    pts: &[(f64, f64, f64)],
    ipeak: usize,
    level: f64,
    f: impl Fn(&(f64, f64, f64)) -> f64,
) -> Option<f64> {
    let cross = |a: &(f64, f64, f64), b: &(f64, f64, f64)| {
        let (fa, fb) = (f(a), f(b));
        a.0 + (level - fa) / (fb - fa) * (b.0 - a.0)
    };
    let hi = (ipeak..pts.len() - 1).find(|&k| f(&pts[k + 1]) < level).map(|k| cross(&pts[k], &pts[k + 1]))?;
    let lo = (1..=ipeak).rev().find(|&k| f(&pts[k - 1]) < level).map(|k| cross(&pts[k], &pts[k - 1]))?;
    Some(0.5 * (hi - lo))
}

#[cfg(test)]
mod tests {
    use super::super::{momentum_flux, momentum_flux_particles};
    use super::*;
    use crate::sph::{Kind, Snapshot};

    /// matches l acosh(sqrt 2) = 0.8814 l and the maximum 1 within 1 % (measured below 0.5 %).
    #[test]
    fn bickley_profile_half_width() {
        let (dx, l) = (0.002, 0.02);
        let mut s = Snapshot::default();
        let mut id = 0;
        for i in 0..100 {
            for j in 0..100 {
                let (x, y) = ((i as f64 + 0.5) * dx, (j as f64 + 0.5) * dx - 0.1);
                let u = 1.0 / (y / l).cosh().powi(2);
                s.id.push(id);
                id += 1;
                s.kind.push(Kind::Fluid);
                s.x.push(x);
                s.y.push(y);
                s.u.push(u);
                s.v.push(0.0);
                s.p.push(0.0);
                s.rho.push(1000.0);
                s.tracer.push(u);
            }
        }
        let ip = Interpolator::new(&s, 1.33 * dx);
        let sec = section(&ip, [0.0, 0.0], [1.0, 0.0], 0.1, 0.08, 0.0005).unwrap();
        let want = l * 2f64.sqrt().acosh();
        assert!((sec.half_width / want - 1.0).abs() < 0.01, "{} vs {want}", sec.half_width);
        assert!((sec.tracer_half_width / want - 1.0).abs() < 0.01);
        assert!((sec.u_max - 1.0).abs() < 0.01, "{}", sec.u_max);
        assert!(sec.y_max.abs() < dx && sec.tracer_centroid.abs() < 1e-3);
        // Volume flux: integral of sech^2 = 2 l (the tails beyond 0.08 m, 4 l, hold 0.07 % of
        // it); measured within 0.1 %.
        assert!((sec.volume_flux / (2.0 * l) - 1.0).abs() < 0.002, "{}", sec.volume_flux);
        // Momentum flux: integral of sech^4 = 4 l / 3, less the tails below 1 % of the peak
        // (0.02 % of it); measured within 0.3 %.
        let j = momentum_flux(&ip, [0.0, 0.0], [1.0, 0.0], 0.1, 0.08, 0.0005, 0.0).unwrap();
        assert!((j / (4.0 * l / 3.0) - 1.0).abs() < 0.005, "{j}");
        // Summed over the particles (the lattice's midpoint rule): within 0.3 % too.
        let jp = momentum_flux_particles(&s, dx, [0.0, 0.0], [1.0, 0.0], 0.1, 0.08, 0.0).unwrap();
        assert!((jp / (4.0 * l / 3.0) - 1.0).abs() < 0.003, "{jp}");
        // In a current u_a the excess flux integral u (u - u_a): u_a = 0 gives the same.
        let ja = momentum_flux(&ip, [0.0, 0.0], [1.0, 0.0], 0.1, 0.08, 0.0005, 0.1).unwrap();
        assert!(ja < j && ja > 0.5 * j, "{ja}");
    }
}
