//! The velocity arrows' controls, their sampling for the particle view (once a new frame, view
//! or style, on the window's thread: the solver does nothing for them).

use super::Panel;
use crate::app::Frame;
use crate::render::arrows::{ArrowField, ArrowStyle};
use crate::render::view::{Rect, Transform};

/// The shortest wall time between two samplings for new snapshots of one view.
const RESAMPLE: std::time::Duration = std::time::Duration::from_millis(100);

/// What an arrow field was sampled for: the frame (its generation and time), the view and the
/// style; another key means sampling again.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct ArrowKey {
    generation: u64,
    t: f64,
    transform: [f64; 5],
    viewport: Rect,
    style: ArrowStyle,
}

impl Panel {
    /// The arrows as the panel sets them; None: off.
    pub fn arrow_style(&self) -> Option<ArrowStyle> {
        self.arrows_on.then_some(self.arrow_style)
    }

    /// The arrows sampled for the particle view, where on.
    pub fn arrow_field(&self) -> Option<&ArrowField> {
        if self.arrows_on { self.arrows.as_ref().map(|(_, f)| f) } else { None }
    }

    pub(super) fn arrow_controls(&mut self, ui: &mut egui::Ui) {
        ui.checkbox(&mut self.arrows_on, "velocity arrows")
            .on_hover_text("length grows as the square root of the speed, so the slow inflow shows");
        if !self.arrows_on {
            return;
        }
        ui.add(egui::Slider::new(&mut self.arrow_style.spacing_px, 12.0..=80.0).text("spacing (px)"));
        let mut auto = self.arrow_style.speed.is_none();
        ui.horizontal(|ui| {
            if ui.checkbox(&mut auto, "automatic scale").changed() {
                self.arrow_style.speed = if auto {
                    None
                } else {
                    Some(self.arrows.as_ref().map_or(1.0, |(_, f)| f.speed.max(1e-3)))
                };
            }
            if let Some(v) = self.arrow_style.speed.as_mut() {
                ui.add(egui::DragValue::new(v).speed(0.005).range(1e-3..=100.0).suffix(" m/s"));
            }
        });
    }

    /// Samples the arrows for `frame` seen through `transform` in `viewport` (target pixels),
    /// unless they were for the same.
    pub(super) fn update_arrows(&mut self, frame: &Frame, transform: &Transform, viewport: Rect) {
        if !self.arrows_on {
            return;
        }
        let key = ArrowKey {
            generation: frame.generation,
            t: frame.snapshot.t,
            transform: [
                transform.scale,
                transform.centre[0],
                transform.centre[1],
                transform.centre_px[0],
                transform.centre_px[1],
            ],
            viewport,
            style: self.arrow_style,
        };
        // A new snapshot alone is sampled at most ten times a second: the flow the arrows show
        // changes slowly beside the particles, and each sampling is an interpolation of the
        // whole snapshot on this thread.
        let fresh = |k: &ArrowKey| {
            *k == key || (ArrowKey { t: key.t, ..*k } == key && self.arrows_at.elapsed() < RESAMPLE)
        };
        if self.arrows.as_ref().is_some_and(|(k, _)| fresh(k)) {
            return;
        }
        self.arrows_at = std::time::Instant::now();
        let f = ArrowField::sample(
            &frame.snapshot,
            frame.h,
            2.0 * self.radius,
            transform,
            viewport,
            self.arrow_style,
        );
        self.arrows = Some((key, f));
    }
}
