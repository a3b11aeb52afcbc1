//! Saved states in the window: Save state and Load state (the file named beside them), a
//! state or scene file dropped on the window, and running ahead to a time at full speed.

use std::path::Path;

use super::{Action, Panel};
use crate::app::{Command, Frame};
use crate::scene;

impl Panel {
    /// The state controls: the file, Save state, Load state, and Run ahead with its progress.
    pub(super) fn state_controls(
        &mut self,
        ui: &mut egui::Ui,
        frame: Option<&Frame>,
        actions: &mut Vec<Action>,
    ) {
        ui.label("State");
        ui.text_edit_singleline(&mut self.state_path);
        ui.horizontal(|ui| {
            if ui
                .button("Save state")
                .on_hover_text("the whole solver state: Load state or --restart continues it")
                .clicked()
            {
                actions.push(Action::Send(Command::SaveState(self.state_path.clone().into())));
            }
            if ui.button("Load state").clicked() {
                let path = self.state_path.clone();
                self.open_file(Path::new(&path), actions);
            }
        });
        // The solver thread's word on the last command (a state saved, a set-point refused).
        if let Some(m) = frame.and_then(|f| f.message.as_ref()) {
            ui.colored_label(egui::Color32::from_rgb(255, 180, 90), m);
        }
        let t = frame.map_or(0.0, |f| f.stats.t);
        match frame.and_then(|f| f.ahead) {
            Some(target) => {
                let from = self.ahead_from.get_or_insert(t);
                let done = ((t - *from) / (target - *from).max(1e-12)).clamp(0.0, 1.0) as f32;
                ui.add(
                    egui::ProgressBar::new(done)
                        .text(format!("running ahead to t = {target:.2} s: {t:.3} s")),
                );
            }
            None => {
                self.ahead_from = None;
                ui.horizontal(|ui| {
                    if self.ahead_to <= t {
                        self.ahead_to = (t + 1.0).ceil();
                    }
                    if ui
                        .button("Run ahead")
                        .on_hover_text("step at full speed without drawing, then show the result")
                        .clicked()
                    {
                        actions.push(Action::Send(Command::RunAhead(self.ahead_to)));
                    }
                    ui.label("to t =");
                    ui.add(
                        egui::DragValue::new(&mut self.ahead_to).speed(0.1).range(t..=f64::MAX).suffix(" s"),
                    );
                });
            }
        }
    }

    /// Where `scene` has a developed state (app::developed): opens it if cached, else runs
    /// ahead to it at full speed once, caching it there; `load` also starts the scene (a
    /// scene picked, not yet running). Returns a line saying which, with the cache's path.
    pub(crate) fn developed(
        &mut self,
        scene: &scene::Scene,
        load: bool,
        actions: &mut Vec<Action>,
    ) -> Option<String> {
        let Some((td, path)) = crate::app::developed::developed_state(scene) else {
            if load {
                actions.push(Action::Send(Command::LoadScene(Box::new(scene.clone()))));
            }
            return None;
        };
        if path.is_file() {
            match crate::restart::prepare(&path, &[]) {
                Ok(_) => {
                    actions.push(Action::Send(Command::LoadState(path.clone())));
                    return Some(format!(
                        "opening {} at its developed state, t = {td} s ({})",
                        scene.name,
                        path.display()
                    ));
                }
                // A cache from another build that no longer reads: made again below.
                Err(e) => self.message = Some(e),
            }
        }
        if load {
            actions.push(Action::Send(Command::LoadScene(Box::new(scene.clone()))));
        }
        actions.push(Action::Send(Command::SaveAt(td, path.clone())));
        actions.push(Action::Send(Command::RunAhead(td)));
        Some(format!(
            "{}: running ahead once to its developed state, t = {td} s, cached in {} for next time (--from-start: start at t = 0)",
            scene.name,
            path.display()
        ))
    }

    /// Opens a state (`.state`) or scene (`.toml`) file: the window continues from the state,
    /// or starts the scene. A file that cannot be read is a message.
    pub(crate) fn open_file(&mut self, path: &Path, actions: &mut Vec<Action>) {
        let label =
            path.file_name().map_or_else(|| path.display().to_string(), |n| n.to_string_lossy().into_owned());
        if path.extension().is_some_and(|e| e == "toml") {
            match scene::load(&path.display().to_string(), &[]) {
                Ok(l) => {
                    self.set_scene(l.scene.clone(), label);
                    actions.push(Action::Send(Command::LoadScene(Box::new(l.scene))));
                }
                Err(e) => self.message = Some(e.to_string()),
            }
            return;
        }
        // The scene comes with the state: the sliders and the jet's axis follow it.
        match crate::restart::prepare(path, &[]) {
            Ok(r) => {
                self.set_scene(r.scene, label);
                actions.push(Action::Send(Command::LoadState(path.to_path_buf())));
            }
            Err(e) => self.message = Some(e),
        }
    }
}
