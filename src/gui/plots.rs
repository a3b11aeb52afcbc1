//! The live plots' data: the jet's cross-sections along its axis (centreline velocity,
//! half-width and volume flux, with the laminar similarity law beside them) and the probes'
//! time series.

use crate::diagnostics::jet::{self, Interpolator};
use crate::scene::{Profile, Scene};
use crate::sph::Snapshot;
use crate::sph::solver::JetExit;

/// Jet centreline velocity and half-width at stations along the axis.
#[derive(Debug, Clone, Default)]
pub struct JetProfile {
    /// (s, u_max) and (s, half-width), s from the nozzle (m).
    pub u_max: Vec<[f64; 2]>,
    pub half_width: Vec<[f64; 2]>,
    /// (s, Q): the volume flux, which grows along the axis as the jet draws water in (m^2/s).
    pub volume_flux: Vec<[f64; 2]>,
    /// The similarity law at the same stations (empty without a physical viscosity).
    pub law_u_max: Vec<[f64; 2]>,
    pub law_half_width: Vec<[f64; 2]>,
    pub law_volume_flux: Vec<[f64; 2]>,
    /// The law's viscosity is the artificial viscosity's effective one.
    pub effective_nu: bool,
    /// The jet's penetration (m) and whether it reached a surface or wall first
    /// ([`jet::penetration`] of the sections from 2 b, every b, up to the first gap).
    pub penetration: Option<(f64, bool)>,
}

/// Measures a scene's jet where it issues now.
#[derive(Debug, Clone)]
pub struct JetAxis {
    profile: Profile,
    /// Physical viscosity, or the artificial viscosity's alpha and h for its effective
    /// nu = alpha h c0 / 8 (Monaghan's form on a lattice; c0 follows the jet).
    nu: Option<f64>,
    alpha_h: f64,
    domain: ([f64; 2], [f64; 2]),
    dx: f64,
    /// The current the jet issues into (m/s).
    ambient: f64,
}

impl JetAxis {
    /// For `scene` (None: it has no nozzle).
    pub fn of(scene: &Scene) -> Option<JetAxis> {
        let j = scene.jet.as_ref()?;
        Some(JetAxis {
            profile: j.profile,
            nu: scene.fluid.nu,
            alpha_h: scene.fluid.alpha * scene.h(),
            domain: (scene.domain.x, scene.domain.y),
            dx: scene.resolution.dx,
            ambient: jet::ambient_speed(scene),
        })
    }

    /// Sections every slot width from 2 slot widths out to 90 % of the way across the domain,
    /// on lines reaching to the nearer side, for a jet issuing at `exit` with mean velocity
    /// `velocity` (which sets the law's K = U^2 b) at sound speed `c0`.
    pub fn measure(&self, s: &Snapshot, h: f64, exit: &JetExit, velocity: f64, c0: f64) -> JetProfile {
        let ip = Interpolator::new(s, h);
        let mut p = JetProfile { effective_nu: self.nu.is_none(), ..JetProfile::default() };
        let (o, d, b) = (exit.centre, exit.direction, exit.width);
        let ((x0, x1), (y0, y1)) =
            ((self.domain.0[0], self.domain.0[1]), (self.domain.1[0], self.domain.1[1]));
        // Distance to the far side along the axis, and to the nearer side across it.
        let length = if d[0] != 0.0 {
            (if d[0] > 0.0 { x1 - o[0] } else { o[0] - x0 }).abs()
        } else {
            (if d[1] > 0.0 { y1 - o[1] } else { o[1] - y0 }).abs()
        };
        let reach = if d[0] != 0.0 { (o[1] - y0).min(y1 - o[1]) } else { (o[0] - x0).min(x1 - o[0]) };
        let k = jet::nozzle_momentum_flux(self.profile, velocity, b);
        let mut dist = 2.0 * b;
        let mut centreline = Vec::new();
        let mut gap = false;
        while dist < 0.9 * length && reach > 2.0 * self.dx {
            if let Some(sec) = jet::section(&ip, o, d, dist, 0.95 * reach, 0.5 * self.dx) {
                p.u_max.push([dist, sec.u_max]);
                p.half_width.push([dist, sec.half_width]);
                if sec.volume_flux.is_finite() {
                    p.volume_flux.push([dist, sec.volume_flux]);
                }
                if !gap {
                    centreline.push((dist, sec.u_max));
                }
            } else {
                gap = true;
            }
            let nu = self.nu.unwrap_or(self.alpha_h * c0 / 8.0);
            if nu > 0.0 && k > 0.0 {
                let (u, hw) = jet::bickley(k, nu, dist);
                p.law_u_max.push([dist, u]);
                p.law_half_width.push([dist, hw]);
                p.law_volume_flux.push([dist, jet::bickley_volume_flux(k, nu, dist)]);
            }
            dist += b;
        }
        p.penetration =
            (!centreline.is_empty()).then(|| jet::penetration(&centreline, velocity, self.ambient));
        p
    }
}

/// A probe: a fixed point and its (t, u, v, tracer) history.
#[derive(Debug, Clone)]
pub struct Probe {
    pub at: [f64; 2],
    pub series: Vec<[f64; 4]>,
}

/// At most this many samples a probe (older ones are thinned out by half).
const MAX_SAMPLES: usize = 4000;

impl Probe {
    pub fn new(at: [f64; 2]) -> Self {
        Probe { at, series: Vec::new() }
    }

    /// Samples the state at time `t` interpolated by `ip` (once per time).
    pub fn sample(&mut self, ip: &Interpolator, t: f64) {
        if self.series.last().is_some_and(|r| r[0] >= t) {
            return;
        }
        if let Some((u, v, c)) = ip.at(self.at[0], self.at[1]) {
            self.series.push([t, u, v, c]);
        }
        if self.series.len() > MAX_SAMPLES {
            let kept: Vec<[f64; 4]> = self.series.iter().step_by(2).copied().collect();
            self.series = kept;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sph::Kind;

    /// Bickley's jet itself, sampled on a lattice (dx = 2 mm, its half-width 6-25 dx) from a
    /// slot at the origin along +x with the free jet's K = U0^2 b and nu: the measured
    /// centreline velocity and volume flux stay within 3 % of the laws drawn beside them
    /// (measured within 1.3 % and 0.7 % over 2-17 b), and Q grows along the axis.
    #[test]
    fn measures_bickleys_jet_as_its_laws() {
        let set: Vec<String> =
            ["domain.x=[0.0,0.4]", "domain.y=[-0.15,0.15]", "fluid.blocks=[{x=[0.0,0.4],y=[-0.15,0.15]}]"]
                .iter()
                .map(|s| s.to_string())
                .collect();
        let scene = crate::scene::load("free-jet", &set).unwrap().scene;
        let axis = JetAxis::of(&scene).unwrap();
        let jet = scene.jet.as_ref().unwrap();
        let (u0, b, nu) = (jet.velocity, jet.width, scene.fluid.nu.unwrap());
        let k = u0 * u0 * b;
        let dx = 0.002;
        let mut s = Snapshot::default();
        for i in 0..=200 {
            for j in -75..=75 {
                let (x, y) = (i as f64 * dx, j as f64 * dx);
                let xs = x.max(0.5 * b);
                let um = 0.4543 * (k * k / (nu * xs)).cbrt();
                let xi = 0.2752 * (k / (nu * nu)).cbrt() * y / xs.powf(2.0 / 3.0);
                s.id.push(s.id.len() as u64);
                s.kind.push(Kind::Fluid);
                s.x.push(x);
                s.y.push(y);
                s.u.push(um / xi.cosh().powi(2));
                s.v.push(0.0);
                s.p.push(0.0);
                s.rho.push(1000.0);
                s.tracer.push(0.0);
            }
        }
        let exit = JetExit { centre: [0.0, 0.0], direction: [1.0, 0.0], width: b };
        let p = axis.measure(&s, 1.33 * dx, &exit, u0, 14.0);
        assert!(p.u_max.len() >= 15 && p.volume_flux.len() == p.u_max.len(), "{}", p.u_max.len());
        for ((u, lu), (q, lq)) in
            p.u_max.iter().zip(&p.law_u_max).zip(p.volume_flux.iter().zip(&p.law_volume_flux))
        {
            assert!((u[1] / lu[1] - 1.0).abs() < 0.03, "u_max {} against {} at {} m", u[1], lu[1], u[0]);
            assert!((q[1] / lq[1] - 1.0).abs() < 0.03, "Q {} against {} at {} m", q[1], lq[1], q[0]);
        }
        assert!(p.volume_flux.windows(2).all(|w| w[1][1] > w[0][1]), "Q grows: {:?}", p.volume_flux);
    }
}
