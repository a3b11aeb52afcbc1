//! Velocity arrows on a regular grid over the fluid, so that the slow ambient flow drawn
//! into a jet shows beside the jet itself.
//!
//! The velocity at each grid point is the snapshot's SPH interpolation, Shepard-normalised:
//! u(x) = sum_b u_b W(x - x_b) / sum_b W(x - x_b), over the fluid and buffer particles; points
//! where the kernel sum is below half a full lattice's (outside the water, over walls, at the
//! free surface's edge) get no arrow. An arrow's length grows as the square root of the speed,
//! L = 0.9 spacing sqrt(|u| / u_ref): a drift at 1 % of the jet's speed is drawn a tenth as
//! long as the jet's arrows rather than a hundredth, and u_ref (the largest speed shown, or the
//! user's) is drawn the full 0.9 spacing and named in the legend.

use super::view::{Rect, Transform};
use crate::diagnostics::Interpolator;
use crate::sph::Snapshot;

/// How arrows are laid out and scaled.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ArrowStyle {
    /// Distance between grid points (target pixels).
    pub spacing_px: f64,
    /// The speed drawn at full length (m/s); None: the largest speed among the arrows.
    pub speed: Option<f64>,
}

impl Default for ArrowStyle {
    fn default() -> Self {
        ArrowStyle { spacing_px: 28.0, speed: None }
    }
}

/// One arrow: the grid point (m) and the velocity there (m/s).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Arrow {
    pub at: [f64; 2],
    pub velocity: [f64; 2],
}

/// The arrows of one view and the scale they are drawn at.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ArrowField {
    pub arrows: Vec<Arrow>,
    /// The speed drawn at full length (m/s).
    pub speed: f64,
    pub spacing_px: f64,
}

impl ArrowField {
    /// Samples `s` on a grid `style.spacing_px` apart over the part of `viewport` (target
    /// pixels) that `transform` maps the world into; `h` is the smoothing length and `dx` the
    /// particle spacing (for the half-lattice threshold of the kernel sum).
    pub fn sample(
        s: &Snapshot,
        h: f64,
        dx: f64,
        transform: &Transform,
        viewport: Rect,
        style: ArrowStyle,
    ) -> Self {
        let ip = Interpolator::new(s, h);
        let spacing = style.spacing_px.max(4.0);
        let [x0, y0, w, hgt] = viewport.map(f64::from);
        let (nx, ny) = ((w / spacing).floor() as usize, (hgt / spacing).floor() as usize);
        // The grid centred in the viewport.
        let (ox, oy) =
            (x0 + 0.5 * (w - (nx as f64 - 1.0) * spacing), y0 + 0.5 * (hgt - (ny as f64 - 1.0) * spacing));
        let full = 1.0 / (dx * dx);
        let mut arrows = Vec::new();
        for j in 0..ny {
            for i in 0..nx {
                let at = transform.to_world([ox + i as f64 * spacing, oy + j as f64 * spacing]);
                let (sw, u, v) = ip.velocity(at[0], at[1]);
                if sw >= 0.5 * full {
                    arrows.push(Arrow { at, velocity: [u, v] });
                }
            }
        }
        let largest = arrows.iter().map(|a| a.velocity[0].hypot(a.velocity[1])).fold(0.0, f64::max);
        let speed = style.speed.filter(|v| *v > 0.0).unwrap_or(largest);
        ArrowField { arrows, speed, spacing_px: spacing }
    }

    /// An arrow's length in pixels for `speed` (m/s): 0.9 spacing sqrt(speed / u_ref),
    /// at most 0.9 spacing.
    pub fn length_px(&self, speed: f64) -> f64 {
        if self.speed <= 0.0 {
            return 0.0;
        }
        0.9 * self.spacing_px * (speed / self.speed).clamp(0.0, 1.0).sqrt()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::view::View;
    use crate::sph::Kind;

    /// A block of fluid in uniform flow (0.3, -0.1) m/s: every grid point inside it gets that
    /// velocity, none outside, and the automatic scale draws it at full length; a speed 100
    /// times smaller is drawn a tenth as long.
    #[test]
    fn uniform_flow_gives_equal_arrows_inside_the_fluid_only() {
        let dx = 0.01;
        let mut s = Snapshot::default();
        for j in 0..40 {
            for i in 0..40 {
                s.id.push(s.id.len() as u64);
                s.kind.push(Kind::Fluid);
                s.x.push(i as f64 * dx);
                s.y.push(j as f64 * dx);
                s.u.push(0.3);
                s.v.push(-0.1);
                s.p.push(0.0);
                s.rho.push(1000.0);
                s.tracer.push(0.0);
            }
        }
        // The view spans 0-0.8 m across: the fluid fills the left half.
        let view = View::new(([0.0, 0.8], [0.0, 0.39]));
        let vp = [0.0, 0.0, 800.0, 400.0];
        let t = view.transform(vp);
        let f = ArrowField::sample(&s, 1.33 * dx, dx, &t, vp, ArrowStyle::default());
        assert!(!f.arrows.is_empty());
        for a in &f.arrows {
            assert!(a.at[0] < 0.4 && a.at[1] < 0.4, "an arrow outside the fluid at {:?}", a.at);
            assert!((a.velocity[0] - 0.3).abs() < 1e-12 && (a.velocity[1] + 0.1).abs() < 1e-12);
        }
        let speed = 0.3f64.hypot(0.1);
        assert!((f.speed - speed).abs() < 1e-12);
        assert!((f.length_px(speed) - 0.9 * 28.0).abs() < 1e-9);
        assert!((f.length_px(0.01 * speed) - 0.09 * 28.0).abs() < 1e-9);
        // A fixed scale at twice the speed draws it at 1/sqrt 2 of full length.
        let g = ArrowField::sample(
            &s,
            1.33 * dx,
            dx,
            &t,
            vp,
            ArrowStyle { speed: Some(2.0 * speed), ..Default::default() },
        );
        assert!((g.length_px(speed) / (0.9 * 28.0) - 0.5f64.sqrt()).abs() < 1e-9);
    }
}
