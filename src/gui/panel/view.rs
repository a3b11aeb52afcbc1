//! The particle view's interaction (pan, zoom, probes by clicking) and what egui draws on
//! it: probe markers, the legend's labels and the title.

use egui::{Color32, Sense};

use super::super::fit_rect;
use super::super::plots::Probe;
use super::Panel;
use crate::app::Frame;
use crate::diagnostics::Interpolator;
use crate::render::gpu::legend_rect;

impl Panel {
    pub(super) fn particle_view(&mut self, ui: &mut egui::Ui, frame: Option<&Frame>) {
        let (rect, resp) = ui.allocate_exact_size(ui.available_size(), Sense::click_and_drag());
        self.central = rect;
        let ppp = ui.ctx().pixels_per_point();
        let vp = [rect.min.x * ppp, rect.min.y * ppp, rect.width() * ppp, rect.height() * ppp];
        let fit = fit_rect(vp);
        if resp.dragged() {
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
        if let Some(line) = self.arrow_legend() {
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
