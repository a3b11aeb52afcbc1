//! Quantities derived from a scene, each defined once here and used by validation, the
//! particle setup and the solver alike: the smoothing length, the wall layers, |g|, the
//! depth, the sound-speed rule, the exit profile's factors, and the check of a jet set-point.

use super::schema::{Edge, Profile, Scene};
use super::validate::layers_needed;

impl Scene {
    /// The smoothing length h = h_over_dx dx (m).
    pub fn h(&self) -> f64 {
        self.resolution.h_over_dx * self.resolution.dx
    }

    /// The kernel support 2h (m).
    pub fn support(&self) -> f64 {
        2.0 * self.h()
    }

    /// Wall (and buffer) layers: the scene's, or the fewest whose depth covers the support 2h.
    pub fn wall_layers(&self) -> usize {
        self.domain.wall_layers.unwrap_or_else(|| layers_needed(self.resolution.dx, self.support()))
    }

    /// The depth of the wall and buffer layers, wall_layers dx (m).
    pub fn layers_depth(&self) -> f64 {
        self.wall_layers() as f64 * self.resolution.dx
    }

    /// The magnitude g = |fluid.gravity| of the body force (m/s^2).
    pub fn g(&self) -> f64 {
        self.fluid.gravity[0].hypot(self.fluid.gravity[1])
    }

    /// Depth H: the highest fluid block top above the domain's floor (m).
    pub fn depth(&self) -> f64 {
        self.fluid.blocks.iter().map(|b| b.y[1] - self.domain.y[0]).fold(0.0, f64::max)
    }

    /// The domain's length across side `e`, normal to it (m): how far a jet from it can reach.
    pub fn length_across(&self, e: Edge) -> f64 {
        let d = &self.domain;
        match e {
            Edge::Left | Edge::Right => d.x[1] - d.x[0],
            Edge::Bottom | Edge::Top => d.y[1] - d.y[0],
        }
    }

    /// The scene's sound-speed rule (see [`SoundSpeedRule`]).
    pub fn sound_speed_rule(&self) -> SoundSpeedRule {
        let p = &self.physics;
        let g = self.g();
        SoundSpeedRule {
            u_ref: p.u_ref,
            mach_factor: p.mach_factor,
            profile: self.jet.as_ref().map(|j| j.profile),
            surface_speed: p.free_surface.then(|| (g * self.depth()).sqrt()),
        }
    }

    /// Sound speed c0 by the scene's rule at the jet's mean exit velocity `jet_velocity`.
    pub fn sound_speed(&self, jet_velocity: Option<f64>) -> f64 {
        self.sound_speed_rule().c0(jet_velocity)
    }

    /// What the jet's set-points may be, where the scene has a jet.
    pub fn jet_limits(&self) -> Option<JetLimits> {
        self.jet_position_range().map(|position| JetLimits { position })
    }
}

/// The check of a jet set-point, the one scene validation, the solver's controls and the
/// window's worker apply: a velocity finite and > 0, a position finite and taken into the
/// range of the slot's centre along its side ([`Scene::jet_position_range`]).
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Copy, PartialEq)]
pub struct JetLimits {
    /// `[lo, hi]`: the range of the slot's centre (m).
    pub position: [f64; 2],
}

impl JetLimits {
    /// The velocity set-point (m/s), or why it is refused (without the field's name).
    pub fn check_velocity(&self, velocity: f64) -> Result<f64, String> {
        if velocity.is_finite() && velocity > 0.0 {
            Ok(velocity)
        } else {
            Err(format!("must be > 0 m/s (got {velocity})"))
        }
    }

    /// The position the nozzle takes for set-point `position` (m), clamped into the range, or
    /// why it is refused (without the field's name).
    pub fn check_position(&self, position: f64) -> Result<f64, String> {
        if !position.is_finite() {
            return Err(format!("must be finite (got {position})"));
        }
        let [lo, hi] = self.position;
        Ok(position.max(lo).min(hi))
    }

    /// Whether `position` is taken as it is (within the range, to 1 nm): what a scene file's
    /// positions must be.
    pub fn takes_position(&self, position: f64) -> bool {
        self.check_position(position).is_ok_and(|p| (p - position).abs() <= 1e-9)
    }
}

/// The sound-speed rule c0 = mach_factor max(u_ref, U_peak, sqrt(g H)): U_peak the nozzle's
/// peak exit speed at its mean velocity, the sqrt(g H) term only under a free surface (H the
/// [`Scene::depth`]). Evaluated at the jet's set-point, so a faster jet keeps the rule's Mach
/// number 1 / mach_factor.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Copy, PartialEq)]
pub struct SoundSpeedRule {
    pub u_ref: f64,
    pub mach_factor: f64,
    /// The nozzle's exit profile, where the scene has one.
    pub profile: Option<Profile>,
    /// sqrt(g H) under a free surface.
    pub surface_speed: Option<f64>,
}

impl SoundSpeedRule {
    /// c0 at the jet's mean exit velocity `jet_velocity` (m/s).
    pub fn c0(&self, jet_velocity: Option<f64>) -> f64 {
        let mut u = self.u_ref;
        if let (Some(profile), Some(v)) = (self.profile, jet_velocity) {
            u = u.max(profile.peak_speed(v));
        }
        if let Some(s) = self.surface_speed {
            u = u.max(s);
        }
        self.mach_factor * u
    }
}

impl Profile {
    /// Peak exit speed at mean speed `mean` (1.5 U for a parabola).
    pub fn peak_speed(self, mean: f64) -> f64 {
        match self {
            Profile::Uniform => mean,
            Profile::Parabolic => 1.5 * mean,
        }
    }

    /// u / U at e = 2 s / b - 1 across the slot (s from its edge, b its width): 1, or
    /// 1.5 (1 - e^2).
    pub fn shape(self, e: f64) -> f64 {
        match self {
            Profile::Uniform => 1.0,
            Profile::Parabolic => 1.5 * (1.0 - e * e),
        }
    }

    /// The exit momentum flux over rho U^2 b: the mean of shape^2 across the slot (1, or 6 / 5).
    pub fn momentum_factor(self) -> f64 {
        match self {
            Profile::Uniform => 1.0,
            Profile::Parabolic => 1.2,
        }
    }
}
