//! The particle view's interaction (pan, zoom, probes by clicking) and what egui draws on
//! it: probe markers, the legend's labels and the title.

use egui::{Color32, Sense};

use super::super::fit_rect;
use super::super::plots::Probe;
use super::{Action, Panel};
use crate::app::Command;
use crate::app::Frame;
use crate::diagnostics::Interpolator;
use crate::render::arrows::ArrowField;
use crate::render::gpu::legend_rect;
use crate::render::legend::Labels;

impl Panel {
    pub(super) fn particle_view(
        &mut self,
        ui: &mut egui::Ui,
        frame: Option<&Frame>,
        actions: &mut Vec<Action>,
    ) {
        let (rect, resp) = ui.allocate_exact_size(ui.available_size(), Sense::click_and_drag());
        self.central = rect;
        let ppp = ui.ctx().pixels_per_point();
        let vp = [rect.min.x * ppp, rect.min.y * ppp, rect.width() * ppp, rect.height() * ppp];
        let fit = fit_rect(vp);
        // Marking: a drag spans a box, whose fluid is marked when it is let go.
        if self.marking {
            let to_world =
                |p: egui::Pos2| self.view.transform(fit).to_world([(p.x * ppp) as f64, (p.y * ppp) as f64]);
            if resp.drag_started() {
                self.mark_from = resp.interact_pointer_pos();
            }
            if resp.drag_stopped()
                && let (Some(a), Some(b)) = (self.mark_from.take(), resp.interact_pointer_pos())
            {
                let (wa, wb) = (to_world(a), to_world(b));
                let x = [wa[0].min(wb[0]), wa[0].max(wb[0])];
                let y = [wa[1].min(wb[1]), wa[1].max(wb[1])];
                actions.push(Action::Send(Command::Mark { x, y }));
            }
        } else if resp.dragged() {
            let d = resp.drag_delta() * ppp;
            self.view.pan_by(fit, [d.x as f64, d.y as f64]);
        }
        if resp.hovered() {
            let (scroll, pos) = ui.input(|i| (i.smooth_scroll_delta.y, i.pointer.hover_pos()));
            if scroll != 0.0
                && let Some(p) = pos
            {
                self.view.zoom_at(
                    fit,
                    [(p.x * ppp) as f64, (p.y * ppp) as f64],
                    (scroll as f64 * 0.003).exp(),
                );
            }
        }
        if resp.clicked()
            && let Some(p) = resp.interact_pointer_pos()
        {
            let w = self.view.transform(fit).to_world([(p.x * ppp) as f64, (p.y * ppp) as f64]);
            let mut probe = Probe::new(w);
            if let Some(f) = frame {
                probe.sample(&Interpolator::new(&f.snapshot, f.h), f.snapshot.t);
            }
            self.probes.push(probe);
        }
        let painter = ui.painter_at(rect);
        if let (true, Some(a), Some(b)) = (self.marking, self.mark_from, resp.interact_pointer_pos()) {
            painter.rect_stroke(
                egui::Rect::from_two_pos(a, b),
                0.0,
                egui::Stroke::new(1.5, Color32::WHITE),
                egui::StrokeKind::Middle,
            );
        }
        let t = self.view.transform(fit);
        for (k, pr) in self.probes.iter().enumerate() {
            let q = t.to_px(pr.at);
            let c = egui::pos2(q[0] as f32 / ppp, q[1] as f32 / ppp);
            painter.circle_stroke(c, 5.0, egui::Stroke::new(2.0, Color32::WHITE));
            painter.text(
                c + egui::vec2(7.0, -7.0),
                egui::Align2::LEFT_BOTTOM,
                format!("P{}", k + 1),
                egui::FontId::proportional(13.0),
                Color32::WHITE,
            );
        }
        // Legend labels beside the bar the renderer draws.
        let Some(f) = frame else {
            painter.text(
                rect.center(),
                egui::Align2::CENTER_CENTER,
                "building the scene...",
                egui::FontId::proportional(16.0),
                Color32::GRAY,
            );
            return;
        };
        self.update_arrows(f, &t, fit);
        self.labels(f, self.arrow_field()).paint(&painter, rect, legend_rect(vp).map(|v| v / ppp));
    }

    /// The legend's words for frame `f` with `arrows` drawn (the window's, and its
    /// screenshots').
    pub fn labels(&self, f: &Frame, arrows: Option<&ArrowField>) -> Labels {
        Labels::of(&f.snapshot, &f.scene_name, f.field, self.range(), arrows)
    }
}
