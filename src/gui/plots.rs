//! The live plots' data: the jet's cross-sections along its axis (with the laminar similarity
//! law beside them) and the probes' time series.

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
    /// The similarity law at the same stations (empty without a physical viscosity).
    pub law_u_max: Vec<[f64; 2]>,
    pub law_half_width: Vec<[f64; 2]>,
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
