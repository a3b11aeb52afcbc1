//! Jet cross-sections by SPH interpolation on probe lines (issue 3's jet diagnostics).
//!
//! A probe line crosses the jet at a station; on it the velocity and tracer are interpolated
//! with the Shepard-normalised kernel sum f(r) = sum_b f_b W(r - r_b) V_b / sum_b W(r - r_b) V_b
//! over fluid and buffer particles (V_b = dx^2, the lattice volume, since snapshots carry no
//! mass), which is exact for a constant field and needs no binning.

use crate::sph::kernel::Kernel;
use crate::sph::neighbours::{Axis, CellGrid};
use crate::sph::{Kind, Snapshot};

/// Interpolates snapshots at arbitrary points.
pub struct Interpolator {
    kernel: Kernel,
    grid: CellGrid,
    x: Vec<f64>,
    y: Vec<f64>,
    u: Vec<f64>,
    v: Vec<f64>,
    tracer: Vec<f64>,
}

/// Interpolated values at a point: (u, v, tracer), or None where no particle is in reach.
pub type Sample = Option<(f64, f64, f64)>;

impl Interpolator {
    /// Bins the non-wall particles of `s` for a kernel of smoothing length `h`.
    pub fn new(s: &Snapshot, h: f64) -> Self {
        let kernel = Kernel::new(h);
        let keep: Vec<usize> = (0..s.len()).filter(|&i| s.kind[i] != Kind::Wall).collect();
        let pick = |f: &[f64]| keep.iter().map(|&i| f[i]).collect::<Vec<f64>>();
        let (x, y) = (pick(&s.x), pick(&s.y));
        let ((x0, x1), (y0, y1)) = (bounds(&x), bounds(&y));
        let support = kernel.support();
        let mut grid = CellGrid::new(
            Axis::new(x0 - support, x1 + support, support, false),
            Axis::new(y0 - support, y1 + support, support, false),
        );
        grid.set_range(support);
        let order = grid.sort(&x, &y).to_vec();
        let by = |f: &[f64]| order.iter().map(|&o| f[o as usize]).collect::<Vec<f64>>();
        Interpolator {
            kernel,
            x: by(&x),
            y: by(&y),
            u: by(&pick(&s.u)),
            v: by(&pick(&s.v)),
            tracer: by(&pick(&s.tracer)),
            grid,
        }
    }

    /// (u, v, tracer) at (px, py).
    pub fn at(&self, px: f64, py: f64) -> Sample {
        let (mut sw, mut su, mut sv, mut sc) = (0.0, 0.0, 0.0, 0.0);
        self.grid.for_each_near_point(px, py, &self.x, &self.y, self.kernel.support(), |b, _, _, r2| {
            let w = self.kernel.w(r2.sqrt());
            sw += w;
            su += w * self.u[b];
            sv += w * self.v[b];
            sc += w * self.tracer[b];
        });
        (sw > 0.0).then(|| (su / sw, sv / sw, sc / sw))
    }
}

fn bounds(v: &[f64]) -> (f64, f64) {
    v.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| (a.min(x), b.max(x)))
}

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
    let pts: Vec<(f64, f64, f64)> = profile(ip, origin, dir, s, reach, step).into_iter().flatten().collect();
    section_of(s, &pts, ambient)
}

/// Samples (n, u_s, C) on the probe line of station `s`: n across the jet from its axis, u_s
/// the streamwise velocity, C the tracer; None where no particle is in reach.
pub fn profile(
    ip: &Interpolator,
    origin: [f64; 2],
    dir: [f64; 2],
    s: f64,
    reach: f64,
    step: f64,
) -> Vec<Option<(f64, f64, f64)>> {
    let normal = [-dir[1], dir[0]];
    let n = (2.0 * reach / step).round() as usize + 1;
    (0..n)
        .map(|k| {
            let e = -reach + k as f64 * step;
            let (px, py) = (origin[0] + s * dir[0] + e * normal[0], origin[1] + s * dir[1] + e * normal[1]);
            ip.at(px, py).map(|(u, v, c)| (e, u * dir[0] + v * dir[1], c))
        })
        .collect()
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
                self.sums[k].iter_mut().zip(profile(ip, self.origin, self.dir, s, self.reach, self.step))
            {
                if let Some((e, u, c)) = p {
                    *acc = (acc.0 + e, acc.1 + u, acc.2 + c, acc.3 + 1);
                }
            }
        }
    }

    /// The sections of the mean profiles (None where a station has no clear jet).
    pub fn sections(&self) -> Vec<Option<Section>> {
        self.stations
            .iter()
            .zip(&self.sums)
            .map(|(&s, sums)| {
                let pts: Vec<(f64, f64, f64)> = sums
                    .iter()
                    .filter(|a| a.3 > 0)
                    .map(|a| {
                        let n = a.3 as f64;
                        (a.0 / n, a.1 / n, a.2 / n)
                    })
                    .collect();
                section_of(s, &pts, 0.0)
            })
            .collect()
    }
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
    })
}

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
        profile(ip, origin, dir, s, reach, step).into_iter().map(|p| p.map(|(_, u, _)| u)).collect();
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

/// The jet's kinematic momentum flux J = integral of u_s (u_s - u_a) dn across the axis at
/// distance `s`, summed over the particles themselves: J = sum_i V_i u_s (u_s - u_a) / (2 dx)
/// over the fluid particles of a slab 2 dx thick centred on the station, within `reach` of
/// the axis, whose excess u_s - u_a is above 1 % of the slab's peak (V_i = dx^2). Unlike the
/// kernel-interpolated [`momentum_flux`] it is unbiased where the jet is only a few particles
/// wide: smoothing a slot-wide top hat by the kernel takes about 15 % off the integral of its
/// square at b = 4 dx.
pub fn momentum_flux_particles(
    snap: &Snapshot,
    dx: f64,
    origin: [f64; 2],
    dir: [f64; 2],
    s: f64,
    reach: f64,
    ambient: f64,
) -> Option<f64> {
    let normal = [-dir[1], dir[0]];
    let slab: Vec<f64> = (0..snap.len())
        .filter(|&i| snap.kind[i] == Kind::Fluid)
        .filter_map(|i| {
            let (rx, ry) = (snap.x[i] - origin[0], snap.y[i] - origin[1]);
            let (si, ni) = (rx * dir[0] + ry * dir[1], rx * normal[0] + ry * normal[1]);
            ((si - s).abs() < dx && ni.abs() <= reach).then(|| snap.u[i] * dir[0] + snap.v[i] * dir[1])
        })
        .collect();
    let peak = slab.iter().map(|u| u - ambient).fold(f64::NEG_INFINITY, f64::max);
    if peak.is_nan() || peak <= 0.0 {
        return None;
    }
    let sum: f64 = slab.iter().filter(|&&u| u - ambient > 0.01 * peak).map(|u| u * (u - ambient)).sum();
    Some(sum * dx * dx / (2.0 * dx))
}

/// The current a scene's jet issues into, along its axis (m/s): the speed of an inflow on the
/// nozzle's side (a coflow), else 0.
pub fn ambient_speed(scene: &crate::scene::Scene) -> f64 {
    let Some(j) = &scene.jet else { return 0.0 };
    scene.inflow.iter().find(|z| z.side == j.side).map_or(0.0, |z| z.velocity)
}

/// Stations along a jet's axis for its diagnostics: every slot width b from b until one b
/// short of the domain's boundary.
pub fn stations(scene: &crate::scene::Scene, exit: &crate::sph::JetExit) -> Vec<f64> {
    let d = &scene.domain;
    let [cx, cy] = exit.centre;
    let [ex, ey] = exit.direction;
    let reach = |c: f64, e: f64, lo: f64, hi: f64| {
        if e > 1e-12 {
            (hi - c) / e
        } else if e < -1e-12 {
            (lo - c) / e
        } else {
            f64::INFINITY
        }
    };
    let length = reach(cx, ex, d.x[0], d.x[1]).min(reach(cy, ey, d.y[0], d.y[1]));
    let b = exit.width;
    (1..).map(|k| k as f64 * b).take_while(|s| *s <= length - b + 1e-9).collect()
}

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
/// [`x0_range`] below min(xs), least squares of log y on log(x - x0); the x0 with the smallest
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

/// The kinematic momentum flux K = int u^2 dy of a slot of width `b` at mean velocity `u`
/// (m^3/s^2): U^2 b for a uniform profile, 1.2 U^2 b for a parabolic one.
pub fn nozzle_momentum_flux(profile: crate::scene::Profile, u: f64, b: f64) -> f64 {
    let shape = match profile {
        crate::scene::Profile::Uniform => 1.0,
        crate::scene::Profile::Parabolic => 1.2,
    };
    shape * u * u * b
}

/// The laminar plane jet's similarity law (Bickley 1937; Schlichting, Boundary-Layer Theory,
/// sec. 11.2): at distance s from a virtual origin, for kinematic momentum flux K and viscosity
/// nu, u = u_max sech^2(xi) with u_max = 0.4543 (K^2 / (nu s))^(1/3) and
/// xi = 0.2752 (K / nu^2)^(1/3) y / s^(2/3), so the half-width (u = u_max / 2 at xi = 0.8814) is
/// 3.203 (nu^2 s^2 / K)^(1/3). Returns (u_max, half-width).
pub fn bickley(k: f64, nu: f64, s: f64) -> (f64, f64) {
    let u_max = 0.4543 * (k * k / (nu * s)).cbrt();
    let half = 2f64.sqrt().acosh() / 0.2752 * (nu * nu * s * s / k).cbrt();
    (u_max, half)
}

/// The coefficient c of [`wall_jet_momentum_ratio`]: (3 sqrt 3 / 2) (3.302 / 3)^2.
pub const WALL_JET_MOMENTUM_DECAY: f64 = 3.147_48;

/// The momentum flux J(x) of a laminar plane jet from a slot in a wall, at distance x from the
/// wall, over its far-field value J_inf, to second order in an unbounded fluid:
/// ```text
/// J(x) / J_inf = 1 + c (nu^2 / (J_inf x))^(1/3),   c = (3 sqrt 3 / 2) (3.302 / 3)^2 = 3.147.
/// ```
/// Bickley's jet entrains Q = 3.302 (J nu x)^(1/3); outside it the potential flow of a line sink
/// beside a wall, psi = A r^(1/3) cos(theta / 3 + pi / 3) with A = 3.302 (J nu)^(1/3) (J for
/// J_inf, to this order; theta
/// from the axis, the wall at theta = pi / 2), reaches the jet running back towards the wall
/// (u_x = -(sqrt 3 / 2) (A / 3) x^(-2/3) beside it), so the jet takes in negative momentum as it
/// entrains. Across a whole section int (u^2 + p / rho) dy is conserved; the outer flow's share,
/// int (u_x^2 - u_y^2) / 2 dy with Bernoulli's p, is -(3 sqrt 3 / 2) (A / 3)^2 x^(-1/3), so the
/// jet's own flux falls towards J_inf as x^(-1/3) (the decay of momentum flux in submerged jets
/// that W. Schneider analysed, J. Fluid Mech. 154, 1985; the constant derived here, not checked
/// against the paper). At Re = U0 b / nu = 30 and J = 0.8 U0^2 b it is 1.163 at 10 b and 1.103
/// at 40 b: with Bickley's laws for the local J, u_max falls as x^(-0.364) to x^(-0.354) and the
/// half-width grows as x^(0.682) to x^(0.677) over 10-40 b, not as x^(-1/3) and x^(2/3).
pub fn wall_jet_momentum_ratio(j_inf: f64, nu: f64, x: f64) -> f64 {
    1.0 + WALL_JET_MOMENTUM_DECAY * (nu * nu / (j_inf * x)).cbrt()
}

/// Local power-law exponents (d ln u_max / d ln x, d ln y_half / d ln x) at x of Bickley's laws
/// carried by the second-order momentum flux of [`wall_jet_momentum_ratio`]: with
/// e = d ln J / d ln x = -(1/3) (r - 1) / r, r = J / J_inf, they are -1/3 + 2 e / 3 and
/// 2/3 - e / 3.
pub fn wall_jet_local_exponents(j_inf: f64, nu: f64, x: f64) -> (f64, f64) {
    let r = wall_jet_momentum_ratio(j_inf, nu, x);
    let e = -(r - 1.0) / (3.0 * r);
    (-1.0 / 3.0 + 2.0 * e / 3.0, 2.0 / 3.0 - e / 3.0)
}

/// Shepard-interpolated (u, v, tracer) at (px, py) over the non-wall particles of `s`, by a
/// plain loop (a handful of probes a frame need no grid). None where no particle is in reach.
pub fn probe(s: &Snapshot, h: f64, px: f64, py: f64) -> Sample {
    let kernel = Kernel::new(h);
    let r2max = kernel.support().powi(2);
    let (mut sw, mut su, mut sv, mut sc) = (0.0, 0.0, 0.0, 0.0);
    for i in 0..s.len() {
        if s.kind[i] == Kind::Wall {
            continue;
        }
        let r2 = (s.x[i] - px).powi(2) + (s.y[i] - py).powi(2);
        if r2 < r2max {
            let w = kernel.w(r2.sqrt());
            sw += w;
            su += w * s.u[i];
            sv += w * s.v[i];
            sc += w * s.tracer[i];
        }
    }
    (sw > 0.0).then(|| (su / sw, sv / sw, sc / sw))
}

#[cfg(test)]
mod tests {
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

    /// The law conserves the momentum flux: int u^2 dy = u_max^2 * (4/3) / (0.2752 (K/nu^2)^(1/3)
    /// / s^(2/3)) = K at every s, and the half-width is 0.8814 / xi-scale.
    #[test]
    fn bickley_law_conserves_momentum() {
        let (k, nu) = (2e-4, 6.6667e-5);
        for s in [0.05, 0.2, 1.0] {
            let (u, b) = bickley(k, nu, s);
            let scale = 0.2752 * (k / (nu * nu)).cbrt() / s.powf(2.0 / 3.0);
            let flux = u * u * 4.0 / 3.0 / scale;
            assert!((flux / k - 1.0).abs() < 2e-3, "{flux} vs {k}");
            assert!((b * scale - 2f64.sqrt().acosh()).abs() < 1e-3);
        }
    }

    /// The constant of `wall_jet_momentum_ratio`, from the potential flow itself: the outer
    /// flow's int (u_x^2 - u_y^2) / 2 dy along a section x = 1 (velocities by finite
    /// differences of psi, both sides), -c (J nu)^(2/3), and, apart, the x-momentum the jet
    /// takes in beside it from x = 1 on, int 2 u_x u_y dx, +c (J nu)^(2/3) = J(1) - J_inf: the
    /// two balances agree. Both within 0.1 %.
    #[test]
    fn wall_jet_momentum_decay_constant() {
        let a = 3.302; // (J nu)^(1/3) = 1
        let psi = |x: f64, y: f64| {
            let (r, th) = (x.hypot(y), y.atan2(x));
            a * r.cbrt() * (th / 3.0 + std::f64::consts::FRAC_PI_3).cos()
        };
        let vel = |x: f64, y: f64| {
            let d = 1e-9 * x.hypot(y);
            let u = (psi(x, y + d) - psi(x, y - d)) / (2.0 * d);
            let v = -(psi(x + d, y) - psi(x - d, y)) / (2.0 * d);
            (u, v)
        };
        // y = tan(t), t = (pi / 2) (1 - w^3): dy = sec^2 t (3 pi / 2) w^2 dw, which takes out
        // the integrand's cos(t)^(-2/3) at t -> pi / 2 (y -> infinity).
        let n = 200_000;
        let half_pi = std::f64::consts::FRAC_PI_2;
        let section: f64 = (0..n)
            .map(|k| {
                let w = (k as f64 + 0.5) / n as f64;
                let t = half_pi * (1.0 - w.powi(3));
                let (u, v) = vel(1.0, t.tan());
                0.5 * (u * u - v * v) / t.cos().powi(2) * 3.0 * half_pi * w * w / n as f64
            })
            .sum::<f64>()
            * 2.0;
        // x = 1 / s^3 (s in (0, 1]): dx = 3 s^-4 ds, the integrand x^(-4/3) becomes 3 ds.
        let intake: f64 = (0..n)
            .map(|k| {
                let s = (k as f64 + 0.5) / n as f64;
                let x = s.powi(-3);
                let (u, v) = vel(x, 1e-6 * x); // just above the axis
                2.0 * u * v * 3.0 * s.powi(-4) / n as f64
            })
            .sum();
        let c = WALL_JET_MOMENTUM_DECAY;
        assert!((section / -c - 1.0).abs() < 1e-3, "section {section} vs -{c}");
        assert!((intake / c - 1.0).abs() < 1e-3, "intake {intake} vs {c}");
        // Re = 30, J = 0.8 U0^2 b: the figures quoted in the doc.
        let (u0, b) = (0.1, 0.02);
        let (j, nu) = (0.8 * u0 * u0 * b, u0 * b / 30.0);
        assert!((wall_jet_momentum_ratio(j, nu, 10.0 * b) - 1.163).abs() < 1e-3);
        assert!((wall_jet_momentum_ratio(j, nu, 40.0 * b) - 1.103).abs() < 1e-3);
        let (nu10, nb10) = wall_jet_local_exponents(j, nu, 10.0 * b);
        let (nu40, nb40) = wall_jet_local_exponents(j, nu, 40.0 * b);
        assert!((nu10 + 0.364).abs() < 1e-3 && (nu40 + 0.354).abs() < 1e-3, "{nu10} {nu40}");
        assert!((nb10 - 0.682).abs() < 1e-3 && (nb40 - 0.677).abs() < 1e-3, "{nb10} {nb40}");
    }

    #[test]
    fn momentum_flux_and_probe() {
        use crate::scene::Profile;
        assert!((nozzle_momentum_flux(Profile::Uniform, 0.1, 0.02) - 2e-4).abs() < 1e-15);
        assert!((nozzle_momentum_flux(Profile::Parabolic, 0.1, 0.02) - 2.4e-4).abs() < 1e-15);
        let mut s = Snapshot::default();
        for j in 0..20 {
            for i in 0..20 {
                s.id.push(s.id.len() as u64);
                s.kind.push(Kind::Fluid);
                s.x.push(i as f64 * 0.01);
                s.y.push(j as f64 * 0.01);
                s.u.push(0.3);
                s.v.push(-0.1);
                s.p.push(0.0);
                s.rho.push(1000.0);
                s.tracer.push(0.5);
            }
        }
        let (u, v, c) = probe(&s, 0.0133, 0.055, 0.1).unwrap();
        assert!((u - 0.3).abs() < 1e-12 && (v + 0.1).abs() < 1e-12 && (c - 0.5).abs() < 1e-12);
        assert!(probe(&s, 0.0133, 1.0, 1.0).is_none());
    }

    /// A lattice carrying the Bickley profile u = sech^2(y / l): the interpolated half-width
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
