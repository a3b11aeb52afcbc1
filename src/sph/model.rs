//! The scheme's model: the constants of the right-hand side fixed for a step, the viscous
//! term, the equation of state and the eigenvalue thresholds that tell interior particles from
//! those near a free surface. Shared by equations.rs (the sums) and walls.rs (the dummies).

use super::kernel::Kernel;
use super::snapshot::Kind;
use crate::scene::DensityDiffusion;

/// The viscous term, a pluggable choice (after TrixiParticles' viscosity types).
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Copy, PartialEq)]
pub enum Viscosity {
    /// Monaghan's artificial viscosity, coefficient alpha h c0:
    /// ```text
    /// alpha h c0 (rho0 / rho_a) sum_b pi_ab grad_a W_ab V_b,  pi_ab = v_ba . r_ba / |r|^2,
    /// ```
    /// equivalent to nu = alpha h c0 / 8 in the continuum (0.82 of that on a lattice at
    /// h/dx = 1.33), so it serves as a stabiliser.
    Artificial { alpha_h_c0: f64 },
    /// Morris et al. (1997) laminar viscosity for a physical nu:
    /// ```text
    /// sum_b V_b nu (rho_a + rho_b) / rho_a (r_ab . grad_a W_ab) / |r|^2 v_ab
    ///   = sum_b V_b nu (rho_a + rho_b) / rho_a F(r) v_ab,
    /// ```
    /// whose lattice shear viscosity is 0.98 nu at h/dx = 1.33. F has no 1/r singularity, so
    /// it needs no regularisation |r|^2 + eta^2 (which would lower the viscosity further).
    Laminar { nu: f64 },
}

impl Viscosity {
    /// A scene's viscous term: Morris' for a physical `nu`, else Monaghan's with coefficient
    /// alpha h c0 (at smoothing length h and sound speed c0).
    pub fn of(nu: Option<f64>, alpha: f64, h: f64, c0: f64) -> Self {
        match nu {
            Some(nu) => Viscosity::Laminar { nu },
            None => Viscosity::Artificial { alpha_h_c0: alpha * h * c0 },
        }
    }

    /// The kinematic viscosity this term stands for (m^2/s).
    pub fn nu(&self) -> f64 {
        match *self {
            Viscosity::Artificial { alpha_h_c0 } => alpha_h_c0 / 8.0,
            Viscosity::Laminar { nu } => nu,
        }
    }

    /// k in the step limit dt <= k h^2 / nu: below the operators' forward-Euler stability
    /// limits on a lattice (0.114 for the Monaghan form, 0.29-0.36 for Morris').
    pub fn dt_factor(&self) -> f64 {
        match self {
            Viscosity::Artificial { .. } => 0.1,
            Viscosity::Laminar { .. } => 0.125,
        }
    }
}

/// The constants of the right-hand side, fixed for a step.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Copy, PartialEq)]
pub struct Model {
    pub kernel: Kernel,
    pub rho0: f64,
    pub c0: f64,
    pub viscosity: Viscosity,
    /// delta h c0: the coefficient of the density-diffusion sum.
    pub diffusion_coef: f64,
    pub diffusion: DensityDiffusion,
    pub tensile_switch: bool,
    /// Whether the switch also acts in pairs with outflow particles: not where pressure strips
    /// sit under a free surface, a tank's open ends (see the pressure term of
    /// [`rates`](super::equations::rates)).
    pub tensile_at_outflow: bool,
    pub gravity: [f64; 2],
    /// The wall lines [x_min, x_max, y_min, y_max] of the fluid box (infinite where a side
    /// is not a wall), across which wall particles mirror.
    pub walls: [f64; 4],
    /// Background pressure p_b added to every gauge pressure in the momentum equation.
    pub p_background: f64,
    /// 1 / tau of the volume relaxation (1/s; 0: off), see
    /// [`volume_error`](super::equations::volume_error).
    pub volume_rate: f64,
    /// The Shepard sum of a full lattice support, [`Kernel::lattice_shepard`].
    pub lattice_shepard: f64,
}

impl Model {
    /// Regularisation eta^2 = 0.01 h^2 of 1 / |r|^2 in the viscous term.
    #[inline(always)]
    pub fn eta2(&self) -> f64 {
        0.01 * self.kernel.h() * self.kernel.h()
    }
}

/// Linearised Tait equation of state, p = c0^2 (rho - rho0).
#[inline(always)]
pub fn pressure(rho: f64, rho0: f64, c0: f64) -> f64 {
    c0 * c0 * (rho - rho0)
}

/// Density from pressure, the inverse of [`pressure`].
#[inline(always)]
pub fn density(p: f64, rho0: f64, c0: f64) -> f64 {
    rho0 + p / (c0 * c0)
}

/// True for particles that carry fluid (and so enter density diffusion and viscosity fully).
#[inline(always)]
pub fn is_fluid_like(k: Kind) -> bool {
    !matches!(k, Kind::Wall)
}

/// Smallest eigenvalue of the renormalisation matrix above which a particle counts as inside
/// the fluid (full kernel support); below it the particle is on or near a free surface
/// (Marrone et al. 2010 use 0.75 for a surface's vicinity).
pub const INTERIOR_EIGENVALUE: f64 = 0.75;

/// Smallest eigenvalue of the renormalisation matrix above which a particle's support counts
/// as full for the volume relaxation (0.979 on a lattice at h/dx = 1.33; a particle one dx
/// below a free surface sees 0.6-0.7).
pub const FULL_SUPPORT_EIGENVALUE: f64 = 0.9;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn equation_of_state_round_trips() {
        let p = pressure(1003.0, 1000.0, 20.0);
        assert_eq!(p, 1200.0);
        assert!((density(p, 1000.0, 20.0) - 1003.0).abs() < 1e-12);
    }
}
