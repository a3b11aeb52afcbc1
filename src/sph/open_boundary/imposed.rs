//! The pressure and density a zone imposes on its buffer particles.

use crate::sph::model::density;

/// The imposed pressure and density at height y: hydrostatic under a free surface at `level`,
/// p = rho0 c0^2 (exp(g (level - y) / c0^2) - 1) (the initial state's profile), ambient (0)
/// above it or without one; the density from the equation of state.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Copy, PartialEq)]
pub struct ImposedPressure {
    pub rho0: f64,
    pub c0: f64,
    /// |g| and the free-surface level, where the scene has a free surface.
    pub hydrostatic: Option<(f64, f64)>,
}

impl ImposedPressure {
    pub fn at(&self, y: f64) -> (f64, f64) {
        let p = match self.hydrostatic {
            Some((g, level)) if y < level => {
                self.rho0 * self.c0 * self.c0 * (g * (level - y) / (self.c0 * self.c0)).exp_m1()
            }
            _ => 0.0,
        };
        (p, density(p, self.rho0, self.c0))
    }

    /// As [`Self::at`] for fluid entering the domain at inward normal speed `u_in` (m/s)
    /// from still surroundings at the imposed pressure: Bernoulli's static pressure
    /// ```text
    /// p = p_imposed - rho0 u_in^2 / 2   (u_in > 0; p_imposed where the flow leaves)
    /// ```
    /// (OpenFOAM's "entrainment pressure"). Fluid let in at the imposed static pressure would
    /// arrive with rho0 u_in^2 / 2 more total head than the still water it comes from, and
    /// the boundary would become a source of energy
    /// (measurements: docs/notes/2026-12-21-open-boundaries.md).
    pub fn entering(&self, y: f64, u_in: f64) -> (f64, f64) {
        let (p, rho) = self.at(y);
        if u_in <= 0.0 {
            return (p, rho);
        }
        let p = p - 0.5 * self.rho0 * u_in * u_in;
        (p, density(p, self.rho0, self.c0))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene;
    use crate::sph::open_boundary::{exchange, inflow_particle, open_sides, zones};
    use crate::sph::particles::Particles;
    use crate::sph::snapshot::Kind;

    /// A pressure strip imposes the static pressure on what leaves, and on what enters the
    /// still-water pressure less its dynamic pressure: a strip particle moving in at 0.1 m/s
    /// sits at -rho0 u^2 / 2 = -5 Pa, one moving out at the imposed 0.
    #[test]
    fn pressure_zone_lets_fluid_in_at_its_total_pressure() {
        let set = ["outflow=[]".to_string(), "pressure=[{side=\"right\"}]".to_string()];
        let sc = scene::load("open-channel", &set).unwrap().scene;
        let (z, sides) = (zones(&sc, 0.03), open_sides(&sc));
        let imposed = ImposedPressure { rho0: 1000.0, c0: 10.0, hydrostatic: None };
        let mut p = Particles::default();
        for (x, u) in [(0.61, -0.1), (0.62, 0.1)] {
            let mut q = inflow_particle(&z[0], x, 0.05, 0.0, 0.01, &imposed);
            (q.kind, q.u) = (Kind::Outflow, u);
            p.push(q);
        }
        exchange(&mut p, &z, &sides, 0.01, 1e-6, 0.01, &imposed, &[]);
        assert!((p.p[0] + 5.0).abs() < 1e-9, "entering: {}", p.p[0]);
        assert!((p.rho[0] - density(-5.0, 1000.0, 10.0)).abs() < 1e-12);
        assert_eq!(p.p[1], 0.0, "leaving");
        assert_eq!(imposed.entering(0.0, -0.3), imposed.at(0.0));
    }
}
