//! The jet's controls: velocity and nozzle sliders, and saving the session as a scene.

use std::path::PathBuf;

use super::{Action, Panel};
use crate::app::Command;

impl Panel {
    /// The jet velocity and nozzle position sliders, and Save scene. A slider sends one change
    /// when it is let go (or clicked, or a value typed), not one at every position a drag
    /// passes: each change blends in over half a second of simulated time, and a nozzle moved
    /// through many positions would open a slot at each.
    pub(super) fn jet_controls(&mut self, ui: &mut egui::Ui, actions: &mut Vec<Action>) {
        ui.label("Jet");
        self.pixels_per_point = ui.ctx().pixels_per_point();
        let (Some(jet), Some(v), Some(p)) =
            (self.scene.jet.clone(), self.velocity.as_mut(), self.position.as_mut())
        else {
            self.velocity_rect = None;
            ui.label("this scene has no nozzle ([jet])");
            return;
        };
        ui.spacing_mut().slider_width = 130.0;
        let r = ui.add(
            egui::Slider::new(v, 0.1 * jet.velocity..=3.0 * jet.velocity).text("U (m/s)").max_decimals(4),
        );
        // The rail: the slider's left part (its value box and label follow).
        self.velocity_rect = Some(egui::Rect::from_min_size(
            r.rect.min,
            egui::vec2(ui.spacing().slider_width, r.rect.height()),
        ));
        if committed(&r) && self.sent[0] != Some(*v) {
            actions.push(Action::Send(Command::SetJetVelocity(*v)));
            self.sent[0] = Some(*v);
            self.changes_sent += 1;
        }
        if let Some([lo, hi]) = self.scene.jet_position_range() {
            let r = ui.add(egui::Slider::new(p, lo..=hi).text("nozzle (m)"));
            if committed(&r) && self.sent[1] != Some(*p) {
                actions.push(Action::Send(Command::MoveNozzle(*p)));
                self.sent[1] = Some(*p);
                self.changes_sent += 1;
            }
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

/// Whether a slider's value is final this frame: let go after a drag, or changed without one
/// (a click on the rail, a typed value, the keyboard).
fn committed(r: &egui::Response) -> bool {
    r.drag_stopped() || (r.changed() && !r.dragged())
}
