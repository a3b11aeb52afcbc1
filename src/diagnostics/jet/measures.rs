//! A jet's measures over a time window, for sweeps of inflow settings: how far it penetrates,
//! its centreline velocity, half-width and volume flux at stations, the ambient flow it
//! entrains, its trajectory's angle and the hump it raises on a free surface. Each is taken
//! from the mean flow of states sampled over the window (the mean profiles of
//! [`MeanProfiles`], the mean surface height), never averaged from instantaneous measures.

use super::{Interpolator, MeanProfiles, Section, ambient_speed, stations, volume_flux};
use crate::diagnostics::least_squares_slope;
use crate::scene::Scene;
use crate::sph::{JetExit, Kind, Solver};

/// The fraction of the exit's excess velocity U0 - Ua at which the jet's penetration is read.
pub const PENETRATION_FRACTION: f64 = 0.5;

/// The share of the penetration over which the entrainment is read (from 2 b on).
pub const FREE_SHARE: f64 = 0.6;

/// The stations, in slot widths b from the exit, of the per-station measures.
pub const STATIONS_B: [usize; 4] = [2, 5, 10, 20];

/// One measure: its column in `sweep.csv` and what it is (the chart's caption, docs/).
#[derive(Debug, Clone, Copy)]
pub struct MeasureDef {
    pub column: &'static str,
    pub definition: &'static str,
}

/// The measures in column order.
pub const MEASURES: &[MeasureDef] = &[
    MeasureDef {
        column: "penetration_m",
        definition: "penetration (m): first distance along the axis where the mean centreline excess velocity u_c - Ua falls to half the exit's U0 - Ua, or the last station with fluid where the jet meets a surface or wall first",
    },
    MeasureDef {
        column: "penetration_at_boundary",
        definition: "1 where the jet reached a surface or wall before slowing to half its exit excess velocity, else 0",
    },
    MeasureDef {
        column: "entrainment_velocity_m_s",
        definition: "entrainment velocity (m/s): half the least-squares slope dQ/ds of the volume flux over the stations from 2 b to 60 % of the penetration (inflow on each side)",
    },
    MeasureDef {
        column: "trajectory_angle_deg",
        definition: "trajectory angle (degrees): atan of the least-squares slope of the velocity maximum's offset from the nozzle axis against s, over the stations to the penetration; positive to the axis' left",
    },
    MeasureDef {
        column: "hump_m",
        definition: "surface hump (m): the mean free surface's highest rise above its mean height over the domain (free-surface scenes)",
    },
    MeasureDef { column: "u_c_2b_m_s", definition: "mean centreline velocity at 2 b (m/s)" },
    MeasureDef { column: "b_half_2b_m", definition: "velocity half-width at 2 b (m)" },
    MeasureDef { column: "q_2b_m2_s", definition: "volume flux at 2 b (m^2/s)" },
    MeasureDef { column: "u_c_5b_m_s", definition: "mean centreline velocity at 5 b (m/s)" },
    MeasureDef { column: "b_half_5b_m", definition: "velocity half-width at 5 b (m)" },
    MeasureDef { column: "q_5b_m2_s", definition: "volume flux at 5 b (m^2/s)" },
    MeasureDef { column: "u_c_10b_m_s", definition: "mean centreline velocity at 10 b (m/s)" },
    MeasureDef { column: "b_half_10b_m", definition: "velocity half-width at 10 b (m)" },
    MeasureDef { column: "q_10b_m2_s", definition: "volume flux at 10 b (m^2/s)" },
    MeasureDef { column: "u_c_20b_m_s", definition: "mean centreline velocity at 20 b (m/s)" },
    MeasureDef { column: "b_half_20b_m", definition: "velocity half-width at 20 b (m)" },
    MeasureDef { column: "q_20b_m2_s", definition: "volume flux at 20 b (m^2/s)" },
    MeasureDef {
        column: "jet_velocity_m_s",
        definition: "the nozzle's mean set exit speed over the window (m/s)",
    },
    MeasureDef { column: "samples", definition: "states sampled over the window" },
];

/// The free surface's height summed over samples in bins of width `bin` from `x0`: per
/// bin (sum of the height, samples).
type SurfaceBins = (f64, f64, Vec<(f64, u32)>);

/// The measures' accumulator: add states over the window, then [`JetMeasures::finish`].
pub struct JetMeasures {
    exit: JetExit,
    ambient: f64,
    profiles: MeanProfiles,
    surface: Option<SurfaceBins>,
    u0_sum: f64,
    samples: usize,
}

impl JetMeasures {
    /// For the jet of `solver` (None where the scene has no nozzle): stations every b out to
    /// one b short of the domain, probe lines reaching 10 b to each side sampled every dx / 4.
    pub fn new(scene: &Scene, solver: &Solver) -> Option<Self> {
        let exit = solver.jet_exit()?;
        let dx = scene.resolution.dx;
        let st = stations(scene, &exit);
        let profiles = MeanProfiles::new(exit.centre, exit.direction, &st, 10.0 * exit.width, 0.25 * dx);
        let surface = scene.physics.free_surface.then(|| {
            let [x0, x1] = scene.domain.x;
            let bin = 2.0 * dx;
            (x0, bin, vec![(0.0, 0); ((x1 - x0) / bin).ceil().max(1.0) as usize])
        });
        Some(JetMeasures { exit, ambient: ambient_speed(scene), profiles, surface, u0_sum: 0.0, samples: 0 })
    }

    /// Adds the solver's current state.
    pub fn add(&mut self, solver: &Solver) {
        let snap = solver.snapshot();
        self.profiles.add(&Interpolator::new(&snap, solver.h()));
        if let Some((x0, bin, bins)) = &mut self.surface {
            // The surface height of each bin: its highest fluid particle.
            let mut top = vec![f64::NEG_INFINITY; bins.len()];
            for i in (0..snap.len()).filter(|&i| snap.kind[i] == Kind::Fluid) {
                let k = ((snap.x[i] - *x0) / *bin).floor();
                if k >= 0.0 && (k as usize) < top.len() {
                    top[k as usize] = top[k as usize].max(snap.y[i]);
                }
            }
            for (acc, t) in bins.iter_mut().zip(top) {
                if t.is_finite() {
                    *acc = (acc.0 + t, acc.1 + 1);
                }
            }
        }
        self.u0_sum += solver.jet_velocity().unwrap_or(f64::NAN);
        self.samples += 1;
    }

    /// The measures, in [`MEASURES`] order (NaN where one is undefined: a station beyond the
    /// domain, no free surface, too few stations for a slope).
    pub fn finish(&self) -> Vec<f64> {
        let b = self.exit.width;
        let ua = self.ambient;
        let u0 = self.u0_sum / self.samples.max(1) as f64;
        let sections = self.profiles.sections_in_current(ua);
        let st = self.profiles.stations();
        let centreline: Vec<(f64, f64)> =
            st.iter().zip(&sections).map_while(|(&s, sec)| sec.map(|sec| (s, sec.u_max))).collect();
        let (penetration, at_boundary) = penetration(&centreline, u0, ua);
        let fluxes: Vec<Option<f64>> =
            (0..st.len()).map(|k| volume_flux(&self.profiles.profile(k), ua)).collect();
        // Stations of the free jet: from 2 b to FREE_SHARE of the penetration, short of where
        // a surface or wall ahead slows it (near one the axial flux falls as the jet turns).
        let free: Vec<usize> = (0..st.len())
            .filter(|&k| st[k] >= 2.0 * b - 1e-9 && st[k] <= FREE_SHARE * penetration + 1e-9)
            .collect();
        let slope = |f: &dyn Fn(usize) -> Option<f64>, ks: &[usize]| {
            let pts: Vec<(f64, f64)> = ks.iter().filter_map(|&k| f(k).map(|v| (st[k], v))).collect();
            if pts.len() < 3 {
                return f64::NAN;
            }
            let (xs, ys): (Vec<f64>, Vec<f64>) = pts.into_iter().unzip();
            least_squares_slope(&xs, &ys)
        };
        let entrainment = 0.5 * slope(&|k| fluxes[k], &free);
        let to_penetration: Vec<usize> = (0..st.len()).filter(|&k| st[k] <= penetration + 1e-9).collect();
        let angle = slope(&|k| sections[k].map(|s| s.y_max), &to_penetration).atan().to_degrees();
        let hump = self.surface.as_ref().map_or(f64::NAN, |(_, _, bins)| {
            let levels: Vec<f64> = bins.iter().filter(|a| a.1 > 0).map(|a| a.0 / a.1 as f64).collect();
            let mean = levels.iter().sum::<f64>() / levels.len() as f64;
            levels.iter().fold(f64::NEG_INFINITY, |m, &l| m.max(l)) - mean
        });
        let mut out = vec![penetration, if at_boundary { 1.0 } else { 0.0 }, entrainment, angle, hump];
        for k in STATIONS_B {
            let at = st.iter().position(|&s| (s - k as f64 * b).abs() < 1e-6 * b);
            let sec: Option<Section> = at.and_then(|i| sections[i]);
            out.push(sec.map_or(f64::NAN, |s| s.u_max));
            out.push(sec.map_or(f64::NAN, |s| s.half_width));
            out.push(at.and_then(|i| fluxes[i]).unwrap_or(f64::NAN));
        }
        out.push(u0);
        out.push(self.samples as f64);
        out
    }
}

/// The penetration (m) and whether a boundary set it, from a jet's centreline velocities
/// `(s, u_c)` at successive stations from the exit (up to the first without a section): the
/// first station where the excess u_c - ua is at most [`PENETRATION_FRACTION`] of u0 - ua,
/// interpolated linearly from the station before; else the last station (the jet met a
/// surface or wall). NaN without a station.
pub fn penetration(centreline: &[(f64, f64)], u0: f64, ua: f64) -> (f64, bool) {
    let level = PENETRATION_FRACTION * (u0 - ua);
    let mut last: Option<(f64, f64)> = None;
    for &(s, u) in centreline {
        let ex = u - ua;
        if ex <= level {
            return match last {
                Some((s0, e0)) => (s0 + (e0 - level) / (e0 - ex) * (s - s0), false),
                None => (s, false),
            };
        }
        last = Some((s, ex));
    }
    match last {
        Some((s, _)) => (s, true),
        None => (f64::NAN, false),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Read where the excess velocity crosses half the exit's, between stations; at the last
    /// station where the fluid ends first.
    #[test]
    fn penetration_interpolates_or_stops_at_the_boundary() {
        let (p, wall) = penetration(&[(1.0, 1.0), (2.0, 0.8), (3.0, 0.4), (4.0, 0.2)], 1.0, 0.0);
        assert!((p - 2.75).abs() < 1e-12 && !wall, "{p}");
        // In a current of 0.2: half of the excess 0.8 is 0.4 above it, 0.6.
        let (p, _) = penetration(&[(1.0, 1.0), (2.0, 0.7), (3.0, 0.5)], 1.0, 0.2);
        assert!((p - 2.5).abs() < 1e-12, "{p}");
        let (p, wall) = penetration(&[(1.0, 1.0), (2.0, 0.9)], 1.0, 0.0);
        assert!(p == 2.0 && wall);
        assert!(penetration(&[], 1.0, 0.0).0.is_nan());
    }

    /// The per-station columns of MEASURES follow STATIONS_B in the order `finish` writes
    /// them (u_c, b_half, q a station, after the five jet-wide measures).
    #[test]
    fn station_columns_follow_the_stations() {
        for (i, k) in STATIONS_B.iter().enumerate() {
            let at = 5 + 3 * i;
            assert_eq!(MEASURES[at].column, format!("u_c_{k}b_m_s"));
            assert_eq!(MEASURES[at + 1].column, format!("b_half_{k}b_m"));
            assert_eq!(MEASURES[at + 2].column, format!("q_{k}b_m2_s"));
        }
        assert_eq!(MEASURES.len(), 5 + 3 * STATIONS_B.len() + 2);
    }

    /// A triangle of excess velocity 1 at its peak and half-width 1 holds unit flux, the ends
    /// taken where it crosses zero between samples; the current's share is left out.
    #[test]
    fn volume_flux_of_a_triangle() {
        let pts: Vec<(f64, f64, f64)> =
            (-8..=8).map(|k| k as f64 * 0.25).map(|n| (n, 0.3 + (1.0 - n.abs()).max(-0.2), 0.0)).collect();
        let q = volume_flux(&pts, 0.3).unwrap();
        assert!((q - 1.0).abs() < 1e-12, "{q}");
        assert!(volume_flux(&pts, 2.0).is_none());
    }
}
