//! The jet's controls: velocity and nozzle sliders, and saving the session as a scene.

use std::path::PathBuf;
use std::time::{Duration, Instant};

use egui::Color32;

use super::{Action, Panel};
use crate::app::{Command, Frame};

impl Panel {
    /// The jet velocity and nozzle position sliders (sent at most ten times a second while
    /// dragged, and once more when let go), and Save scene.
    pub(super) fn jet_controls(
        &mut self,
        ui: &mut egui::Ui,
        frame: Option<&Frame>,
        actions: &mut Vec<Action>,
    ) {
        ui.label("Jet");
        self.pixels_per_point = ui.ctx().pixels_per_point();
        let (Some(jet), Some(v), Some(p)) =
            (self.scene.jet.clone(), self.velocity.as_mut(), self.position.as_mut())
        else {
            self.velocity_rect = None;
            ui.label("this scene has no nozzle ([jet])");
            return;
        };
        let due = self.sent_at.elapsed() >= Duration::from_millis(100);
        ui.spacing_mut().slider_width = 130.0;
        let r = ui.add(
            egui::Slider::new(v, 0.1 * jet.velocity..=3.0 * jet.velocity).text("U (m/s)").max_decimals(4),
        );
        // The rail: the slider's left part (its value box and label follow).
        self.velocity_rect = Some(egui::Rect::from_min_size(
            r.rect.min,
            egui::vec2(ui.spacing().slider_width, r.rect.height()),
        ));
        if (r.changed() && due) || r.drag_stopped() {
            actions.push(Action::Send(Command::SetJetVelocity(*v)));
            self.sent_at = Instant::now();
        }
        if let Some([lo, hi]) = self.scene.jet_position_range() {
            let r = ui.add(egui::Slider::new(p, lo..=hi).text("nozzle (m)"));
            if (r.changed() && due) || r.drag_stopped() {
                actions.push(Action::Send(Command::MoveNozzle(*p)));
                self.sent_at = Instant::now();
            }
        }
        if let Some(m) = frame.and_then(|f| f.message.as_ref()) {
            ui.colored_label(Color32::from_rgb(255, 180, 90), m);
        }
        ui.horizontal(|ui| {
            if ui
                .button("Save scene")
                .on_hover_text("the scene with this session's changes as its schedule")
                .clicked()
            {
                let (tx, rx) = crossbeam_channel::bounded(1);
                actions.push(Action::Send(Command::SaveScene(tx)));
                self.saving = Some(rx);
            }
            ui.text_edit_singleline(&mut self.save_path);
        });
        // The solver thread answers between steps: write the file when the scene comes.
        if let Some(rx) = &self.saving
            && let Ok(scene) = rx.try_recv()
        {
            self.saving = None;
            let path = PathBuf::from(&self.save_path);
            self.message = Some(match crate::app::write_scene(&scene, &path) {
                Ok(()) => format!("saved {} (replays to t = {:.4} s)", path.display(), scene.time.t_end),
                Err(e) => e,
            });
        }
    }
}
