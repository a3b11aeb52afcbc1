//! The particle view's interaction (pan, zoom, probes by clicking) and what egui draws on
//! it: probe markers, the legend's labels and the title.

use egui::{Color32, Sense};

use super::super::fit_rect;
use super::super::plots::Probe;
use super::{Action, Panel};
use crate::app::Command;
use crate::app::Frame;
use crate::diagnostics::Interpolator;
use crate::render::gpu::legend_rect;
use crate::sph::Kind;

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
        let [lx, ly, lw, lh] = legend_rect(vp).map(|v| v / ppp);
        let (lo, hi) = self.range();
        let font = egui::FontId::monospace(12.0);
        let x = lx + lw + 4.0;
        painter.text(
            egui::pos2(x, ly),
            egui::Align2::LEFT_CENTER,
            fmt(hi),
            font.clone(),
            Color32::LIGHT_GRAY,
        );
        painter.text(
            egui::pos2(x, ly + 0.5 * lh),
            egui::Align2::LEFT_CENTER,
            fmt(0.5 * (lo + hi)),
            font.clone(),
            Color32::LIGHT_GRAY,
        );
        painter.text(
            egui::pos2(x, ly + lh),
            egui::Align2::LEFT_CENTER,
            fmt(lo),
            font.clone(),
            Color32::LIGHT_GRAY,
        );
        let title = if f.field.unit().is_empty() {
            f.field.name().to_string()
        } else {
            format!("{} ({})", f.field.name(), f.field.unit())
        };
        painter.text(
            egui::pos2(lx + lw, ly - 10.0),
            egui::Align2::CENTER_BOTTOM,
            title,
            egui::FontId::proportional(13.0),
            Color32::LIGHT_GRAY,
        );
        painter.text(
            rect.left_top() + egui::vec2(8.0, 6.0),
            egui::Align2::LEFT_TOP,
            format!("{}  t = {:.3} s", f.scene_name, f.stats.t),
            egui::FontId::proportional(14.0),
            Color32::LIGHT_GRAY,
        );
        self.update_arrows(f, &t, fit);
        let marked = (0..f.snapshot.len())
            .filter(|&i| f.snapshot.marked(i) && f.snapshot.kind[i] == Kind::Fluid)
            .count();
        let lines: Vec<String> = self
            .arrow_legend()
            .into_iter()
            .chain((marked > 0).then(|| format!("white: marked water ({marked} particles)")))
            .collect();
        if !lines.is_empty() {
            let line = lines.join("   ");
            painter.text(
                rect.left_bottom() + egui::vec2(8.0, -6.0),
                egui::Align2::LEFT_BOTTOM,
                line,
                egui::FontId::proportional(13.0),
                Color32::LIGHT_GRAY,
            );
        }
    }
}

/// A legend number: 3 significant digits, scientific when very small or large.
pub(super) fn fmt(v: f64) -> String {
    if v == 0.0 || (1e-2..1e4).contains(&v.abs()) { format!("{v:.3}") } else { format!("{v:.2e}") }
}
