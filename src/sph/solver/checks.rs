//! Stability checks: a run that goes wrong stops with the reason.

use rayon::prelude::*;

use super::Solver;
use crate::scene::Side;
use crate::sph::snapshot::Kind;

/// Largest |rho - rho0| / rho0 a weakly compressible run tolerates before it is declared
/// unstable: ten times the 1 % the sound-speed rule aims at.
pub const MAX_DENSITY_ERROR: f64 = 0.1;

/// Smallest share of its starting fluid particles a run with open sides may keep before it is
/// declared unstable: a box draining through its open sides keeps every particle's density in
/// bounds, so only the count shows it.
pub const MIN_FLUID_SHARE: f64 = 0.5;

/// Why a run was stopped.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("unstable at t = {t:.6} s (step {step}): {what}")]
pub struct Instability {
    pub t: f64,
    pub step: u64,
    pub what: String,
}

impl Solver {
    /// Stability checks on the fluid: finite values, density within bounds, inside the domain,
    /// and with open sides at least [`MIN_FLUID_SHARE`] of the starting fluid particles left.
    /// Reports the first offending particle (lowest id) so the message is reproducible.
    /// `n_fluid`: the fluid particle count, given where the scene has open sides.
    pub(super) fn check(&self, n_fluid: Option<usize>) -> Result<(), Instability> {
        let p = &self.parts;
        let rho0 = self.model.rho0;
        let ((x0, x1), (y0, y1)) =
            ((self.domain.0[0], self.domain.0[1]), (self.domain.1[0], self.domain.1[1]));
        let [left, right, bottom, top] = self.sides;
        let (b, skin) = (&self.built_at, self.skin_used);
        // Leaving through a periodic side re-enters; through an open one is the zones' business.
        let closed = |s: Side| !matches!(s, Side::Periodic | Side::Open);
        let bad = (0..p.len())
            .into_par_iter()
            .with_min_len(4096)
            .filter_map(|i| {
                if p.kind[i] != Kind::Fluid {
                    return None;
                }
                let (x, y) = (p.x[i], p.y[i]);
                let at = || format!("fluid particle {} at ({x:.4}, {y:.4}) m", p.id[i]);
                let (mx, my) = (self.grid.ax.delta(x - b[i][0]), self.grid.ay.delta(y - b[i][1]));
                let moved = (mx * mx + my * my).sqrt();
                let what = if ![x, y, p.u[i], p.v[i], p.rho[i]].iter().all(|v| v.is_finite()) {
                    format!("{}: non-finite state (u = {}, v = {}, rho = {})", at(), p.u[i], p.v[i], p.rho[i])
                } else if (p.rho[i] - rho0).abs() > MAX_DENSITY_ERROR * rho0 {
                    format!(
                        "{}: density {:.2} kg/m^3 is {:.1}% from rho0 (bound {:.0}%)",
                        at(),
                        p.rho[i],
                        100.0 * (p.rho[i] - rho0) / rho0,
                        100.0 * MAX_DENSITY_ERROR
                    )
                } else if moved > 0.5 * skin {
                    format!("{}: moved {moved:.3e} m since the neighbour lists were built, beyond half their skin", at())
                } else if let Some(side) = [
                    (x < x0 && closed(left), "left"),
                    (x > x1 && closed(right), "right"),
                    (y < y0 && closed(bottom), "bottom"),
                    (y > y1 && closed(top), "top"),
                ]
                .iter()
                .find(|c| c.0)
                .map(|c| c.1)
                {
                    format!("{} left the domain through its {side} side", at())
                } else {
                    return None;
                };
                Some((p.id[i], what))
            })
            .min_by_key(|b| b.0);
        if let Some((_, what)) = bad {
            return Err(Instability { t: self.t, step: self.step, what });
        }
        // Particles leave through open sides one by one, each legitimately: only their count
        // shows a box emptying.
        let Some(n) = n_fluid.filter(|_| self.n_fluid0 > 0) else {
            return Ok(());
        };
        if (n as f64) < MIN_FLUID_SHARE * self.n_fluid0 as f64 {
            let what = format!(
                "the fluid is draining out through the open sides: {n} fluid particles of the {} at the start \
                 (bound {:.0}%)",
                self.n_fluid0,
                100.0 * MIN_FLUID_SHARE
            );
            return Err(Instability { t: self.t, step: self.step, what });
        }
        Ok(())
    }
}
