//! The entrainment flow a pressure zone may impose: what a plane jet from a slot in a wall
//! draws from the still fluid around it.

use super::Zone;

/// What a pressure zone that carries the nozzle's entrainment flow is given: the jet's
/// momentum flux over U0^2 b, and the time over which that flow takes over from the one the
/// strip copies from the fluid, 0.5 (1 - cos(pi t / T)), T = 2 L / U0 (L the domain's length
/// along the jet): the starting jet's head, at about U0 / 2, takes that long to cross the
/// box, and its entrainment flow builds up behind it. Imposed at once, it would set the whole
/// box moving impulsively, a pressure wave rho0 c0 u several times the background pressure
/// (measurements: docs/notes/2026-12-21-open-boundaries.md).
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Copy, PartialEq)]
pub struct EntrainmentSet {
    pub k: f64,
    pub ramp: f64,
}

/// The flow that a plane jet issuing from a slot in a plane wall draws from unbounded still
/// fluid, at leading order far from the slot (the outer flow of W. Schneider's analysis of
/// jets through walls, J. Fluid Mech. 1985): the potential flow
/// ```text
/// psi = A r^(1/3) cos(theta/3 + pi/3),   A = (36 K nu)^(1/3)
/// ```
/// (r, theta) polar about the slot, theta from the jet's axis; the wall, theta = pi/2, is a
/// streamline, and psi at the jet's edge, A r^(1/3) / 2, is half the volume flux of Bickley's
/// jet, Q = 2 (4.5 K nu x)^(1/3). In the jet's frame (xi along the axis, eta across it)
/// ```text
/// u_xi  = -(A/3) r^(-2/3) sin(pi/3 - 2 theta/3)
/// u_eta = -(A/3) r^(-2/3) cos(pi/3 - 2 theta/3) sign(eta)
/// ```
/// towards the axis, and back towards the wall beside it (along the wall, only towards the
/// slot). Its pressure is p_ambient - rho |u|^2 / 2.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Copy, PartialEq)]
pub struct Entrainment {
    pub centre: [f64; 2],
    pub direction: [f64; 2],
    /// A (m^(5/3)/s).
    pub a: f64,
    /// Its weight against the velocity the strip copies from the fluid (the start-up blend).
    pub gain: f64,
    /// The kinematic viscosity (m^2/s), for the wall's boundary layer.
    pub nu: f64,
}

impl Entrainment {
    /// The entrainment flow of a jet of momentum flux K (m^3/s^2) from `centre` along the unit
    /// vector `direction`, in a fluid of kinematic viscosity nu.
    pub fn new(centre: [f64; 2], direction: [f64; 2], k: f64, nu: f64) -> Self {
        Entrainment { centre, direction, a: (36.0 * k.max(0.0) * nu).cbrt(), gain: 1.0, nu }
    }

    /// (xi, eta) of a point: along the jet's axis from the slot, and across it.
    fn coords(&self, x: f64, y: f64) -> (f64, f64) {
        let (rx, ry) = (x - self.centre[0], y - self.centre[1]);
        let [dx, dy] = self.direction;
        (rx * dx + ry * dy, ry * dx - rx * dy)
    }

    /// The velocity a strip imposes: [`Self::velocity`] times 1 - exp(-xi / delta), the
    /// no-slip wall's boundary layer under the flow along it, delta = sqrt(nu |eta| / U) for
    /// the speed U = (A/3) |eta|^(-2/3) along the wall at the distance |eta| from the slot.
    /// The potential flow slips along the wall at U: imposed up to the wall, it would pour
    /// fluid into the corner between the wall and a strip faster than the no-slip fluid there
    /// can carry it away.
    pub fn strip_velocity(&self, x: f64, y: f64) -> [f64; 2] {
        let (xi, eta) = self.coords(x, y);
        let delta = (3.0 * self.nu * eta.abs().powf(5.0 / 3.0) / self.a).sqrt();
        let w = if delta > 0.0 { -(-xi.max(0.0) / delta).exp_m1() } else { 1.0 };
        let [u, v] = self.velocity(x, y);
        [w * u, w * v]
    }

    /// The flow's velocity at (x, y); zero at the slot itself.
    pub fn velocity(&self, x: f64, y: f64) -> [f64; 2] {
        let (xi, eta) = self.coords(x, y);
        let [dx, dy] = self.direction;
        let r = xi.hypot(eta);
        if r == 0.0 {
            return [0.0, 0.0];
        }
        let theta = eta.abs().atan2(xi);
        let (sin, cos) = (std::f64::consts::FRAC_PI_3 - 2.0 * theta / 3.0).sin_cos();
        let c = -self.a / (3.0 * r.powf(2.0 / 3.0));
        let (u_xi, u_eta) = (c * sin, c * cos * eta.signum());
        [u_xi * dx - u_eta * dy, u_xi * dy + u_eta * dx]
    }
}

/// Each zone's entrainment flow at time t, for the nozzle as it is then (its mean speed U,
/// ramp and set-point changes included, its place and width): K = k U^2 b for a zone's k,
/// weighted by the zone's start-up blend ([`EntrainmentSet`]).
pub fn entrainment_flows(zones: &[Zone], t: f64, nu: f64) -> Vec<Option<Entrainment>> {
    let nozzle = zones.iter().find(|z| z.nozzle);
    zones
        .iter()
        .map(|z| {
            let (set, jet) = (z.entrainment?, nozzle?);
            let c = 0.5 * (jet.span[0] + jet.span[1]);
            let centre = [jet.origin[0] + c * jet.tangent[0], jet.origin[1] + c * jet.tangent[1]];
            let u = jet.mean_speed(t);
            let mut flow =
                Entrainment::new(centre, jet.normal, set.k * u * u * (jet.span[1] - jet.span[0]), nu);
            let a = (t / set.ramp).clamp(0.0, 1.0);
            flow.gain = 0.5 * (1.0 - (std::f64::consts::PI * a).cos());
            Some(flow)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The entrainment flow is a potential flow (no divergence, no vorticity, by central
    /// differences: below 1e-6 of |u| / r), the wall is a streamline (no flow through it), and
    /// across any half-circle about the slot it draws the volume flux of Bickley's jet at that
    /// distance, Q = 2 u_max y_half / acosh(sqrt 2) (the difference, 6e-5, is the rounding of
    /// `bickley`'s constants).
    #[test]
    fn entrainment_is_bickleys_and_potential() {
        use crate::diagnostics::jet::bickley;
        let (k, nu) = (2e-4, 6.6667e-5);
        // A slot in a left wall at (0, 0.1), blowing along +x; and the same turned to +y.
        for (centre, dir) in [([0.0, 0.1], [1.0, 0.0]), ([0.3, 0.0], [0.0, 1.0])] {
            let f = Entrainment::new(centre, dir, k, nu);
            let at = |xi: f64, eta: f64| {
                f.velocity(centre[0] + xi * dir[0] - eta * dir[1], centre[1] + xi * dir[1] + eta * dir[0])
            };
            // Back in the jet's frame.
            let frame = |u: [f64; 2]| (u[0] * dir[0] + u[1] * dir[1], u[1] * dir[0] - u[0] * dir[1]);
            for (xi, eta) in [(0.1, 0.05), (0.3, -0.2), (0.05, 0.4), (0.8, 0.1)] {
                let e = 1e-5;
                let (ux1, _) = frame(at(xi + e, eta));
                let (ux0, _) = frame(at(xi - e, eta));
                let (_, ue1) = frame(at(xi, eta + e));
                let (_, ue0) = frame(at(xi, eta - e));
                let (ue_x1, _) = frame(at(xi, eta + e));
                let (ue_x0, _) = frame(at(xi, eta - e));
                let (_, ve1) = frame(at(xi + e, eta));
                let (_, ve0) = frame(at(xi - e, eta));
                let (u, v) = frame(at(xi, eta));
                let scale = u.hypot(v) / xi.hypot(eta);
                let div = (ux1 - ux0 + ue1 - ue0) / (2.0 * e);
                let curl = (ve1 - ve0 - (ue_x1 - ue_x0)) / (2.0 * e);
                assert!(div.abs() < 1e-6 * scale && curl.abs() < 1e-6 * scale, "{div} {curl} {scale}");
                // Towards the axis, and back towards the wall.
                assert!(u < 0.0 && v * eta < 0.0, "({xi}, {eta}): ({u}, {v})");
            }
            for eta in [0.05, -0.3] {
                let (u, v) = frame(at(0.0, eta));
                assert!(u.abs() < 1e-12 && v * eta < 0.0, "{u} {v}");
            }
            for r in [0.2, 0.5, 1.0] {
                let n = 20000;
                let q: f64 = (0..n)
                    .map(|i| {
                        let th =
                            -std::f64::consts::FRAC_PI_2 + std::f64::consts::PI * (i as f64 + 0.5) / n as f64;
                        let (u, v) = frame(at(r * th.cos(), r * th.sin()));
                        -(u * th.cos() + v * th.sin()) * r * std::f64::consts::PI / n as f64
                    })
                    .sum();
                let (u_max, half) = bickley(k, nu, r);
                let q_jet = 2.0 * u_max * half / 2f64.sqrt().acosh();
                assert!((q / q_jet - 1.0).abs() < 2e-4, "r = {r}: {q} against {q_jet}");
            }
        }
    }
}
