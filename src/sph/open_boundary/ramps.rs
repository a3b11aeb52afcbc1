//! The imposed inflow speed in time: the set-point's blend and the lanes of a moving nozzle
//! opening or closing.

use super::Zone;

/// One lattice lane of a moving nozzle, opening or closing: its inflow speed's gain goes from
/// `g0` to `g1` over [`LANE_BLEND`] from `t0`. A slot that jumped at once would shut off the
/// fluid leaving its old lanes (a suction of rho0 c0 U, 20 times the jet's dynamic pressure,
/// drawing the fluid back through the wall) and start the new ones impulsively (a density
/// jump U / c0 = 10 %, the stability bound).
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, PartialEq)]
pub struct LaneRamp {
    pub span: [f64; 2],
    pub t0: f64,
    pub g0: f64,
    pub g1: f64,
}

/// Time over which a moving nozzle's lanes open and close (s): the fluid column ahead of a
/// closing lane, a slot width b long, is stopped with a pressure of about rho0 U b / T, below
/// the jet's dynamic pressure rho0 U^2 / 2 for T > 2 b / U (0.4 s for the free jet).
pub const LANE_BLEND: f64 = 0.5;

impl LaneRamp {
    /// The gain at time t: g0 + (g1 - g0) 0.5 (1 - cos(pi (t - t0) / T)).
    pub fn gain(&self, t: f64) -> f64 {
        let a = ((t - self.t0) / LANE_BLEND).clamp(0.0, 1.0);
        self.g0 + (self.g1 - self.g0) * 0.5 * (1.0 - (std::f64::consts::PI * a).cos())
    }
    pub fn done(&self, t: f64) -> bool {
        t >= self.t0 + LANE_BLEND
    }
    pub fn contains(&self, tau: f64) -> bool {
        tau >= self.span[0] && tau < self.span[1]
    }
}

/// Time over which a change of the jet's velocity set-point is blended in (s): an impulsive
/// change sends a pressure wave rho0 c0 dU through the tank; blended over many acoustic times
/// it is a smooth acceleration instead.
pub const SETPOINT_BLEND: f64 = 0.5;

impl Zone {
    /// The gain of the lane at tau at time t: 1, or its ramp's while it opens or closes.
    pub fn gain(&self, t: f64, tau: f64) -> f64 {
        self.ramps.iter().find(|r| r.contains(tau)).map_or(1.0, |r| r.gain(t))
    }

    /// The mean inflow speed at time t: the set-point, blended in from the previous one as
    /// U = U_from + (U_set - U_from) 0.5 (1 - cos(pi (t - t_from) / blend)) while blending.
    pub fn mean_speed(&self, t: f64) -> f64 {
        let a = (t - self.t_from) / self.blend;
        if self.blend > 0.0 && a < 1.0 {
            let f = 0.5 * (1.0 - (std::f64::consts::PI * a.max(0.0)).cos());
            self.from + (self.velocity - self.from) * f
        } else {
            self.velocity
        }
    }

    /// Sets a new mean speed set-point at time t, blended in over `blend` seconds.
    pub fn set_velocity(&mut self, t: f64, velocity: f64, blend: f64) {
        self.from = self.mean_speed(t);
        self.t_from = t;
        self.blend = blend;
        self.velocity = velocity;
    }

    /// The imposed inflow speed at time t and position tau: the mean speed times the profile
    /// (uniform on a closing lane outside the slot) times the lane's gain.
    pub fn speed(&self, t: f64, tau: f64) -> f64 {
        let in_slot = tau >= self.span[0] && tau < self.span[1];
        let shape = if in_slot {
            let b = self.span[1] - self.span[0];
            self.profile.shape(2.0 * (tau - self.span[0]) / b - 1.0)
        } else {
            1.0
        };
        self.mean_speed(t) * shape * self.gain(t, tau)
    }
}

#[cfg(test)]
mod tests {
    use crate::scene::Profile;
    use crate::sph::open_boundary::channel;

    /// The parabolic profile's mean over the slot is the set velocity; the ramp is smooth.
    #[test]
    fn profile_mean_and_ramp() {
        let (_, mut z, _) = channel();
        let z = &mut z[0];
        z.profile = Profile::Parabolic;
        let n = 10_000;
        let b = z.span[1] - z.span[0];
        let mean: f64 =
            (0..n).map(|i| z.speed(1.0, z.span[0] + (i as f64 + 0.5) * b / n as f64)).sum::<f64>() / n as f64;
        assert!((mean - z.velocity).abs() < 1e-6 * z.velocity, "{mean}");
        z.profile = Profile::Uniform;
        z.blend = 2.0;
        assert_eq!(z.speed(0.0, 0.05), 0.0);
        assert!((z.speed(1.0, 0.05) - 0.5 * z.velocity).abs() < 1e-12);
        assert_eq!(z.speed(3.0, 0.05), z.velocity);
    }
}
