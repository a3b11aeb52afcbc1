//! The control panel: scene picker, run buttons, pace, colouring and the keyboard shortcuts.

use egui::{Color32, Key};

use super::{Action, Panel};
use crate::app::{Command, Frame, Status};
use crate::backend::Backend;
use crate::gui::plots::JetAxis;
use crate::render::field::Field;
use crate::scene::{self, Scene};

impl Panel {
    pub(super) fn keys(&mut self, ui: &egui::Ui, frame: Option<&Frame>, actions: &mut Vec<Action>) {
        if ui.ctx().egui_wants_keyboard_input() {
            return;
        }
        // First presses only: a held key's repeats (or a doubled event) do not act twice.
        let pressed = |key: Key, ctrl: bool| {
            ui.input(|i| {
                i.events.iter().any(|e| {
                    matches!(e, egui::Event::Key { key: k, pressed: true, repeat: false, modifiers, .. }
                        if *k == key && modifiers.ctrl == ctrl)
                })
            })
        };
        let (space, r, s, quit) = (
            pressed(Key::Space, false),
            pressed(Key::R, false),
            pressed(Key::S, false),
            pressed(Key::Q, true),
        );
        if space {
            let paused = frame.is_some_and(|f| f.status == Status::Paused);
            actions.push(Action::Send(if paused { Command::Resume } else { Command::Pause }));
        }
        if r {
            actions.push(Action::Send(Command::Reset));
        }
        if s {
            actions.push(Action::Screenshot);
        }
        if quit {
            actions.push(Action::Quit);
        }
    }

    pub(super) fn controls(&mut self, ui: &mut egui::Ui, frame: Option<&Frame>, actions: &mut Vec<Action>) {
        ui.heading("jetsph");
        // Scene picker: the built-in scenes (and the file the app was started on).
        let mut pick = None;
        egui::ComboBox::from_label("scene").selected_text(self.scene_label.clone()).show_ui(ui, |ui| {
            for (name, description) in scene::builtin_list() {
                if ui.selectable_label(self.scene_label == name, &name).on_hover_text(description).clicked() {
                    pick = Some(name);
                }
            }
        });
        if let Some(name) = pick {
            match scene::load(&name, &[]) {
                Ok(l) => {
                    self.set_scene(l.scene.clone(), name);
                    if let Some(line) = self.developed(&l.scene, true, actions) {
                        self.message = Some(line);
                    }
                }
                Err(e) => self.message = Some(e.to_string()),
            }
        }

        ui.separator();
        let status = frame.map(|f| &f.status);
        ui.horizontal(|ui| {
            let paused = status == Some(&Status::Paused);
            if ui.button(if paused { "Resume" } else { "Pause" }).on_hover_text("space").clicked() {
                actions.push(Action::Send(if paused { Command::Resume } else { Command::Pause }));
            }
            if ui.button("Step").clicked() {
                actions.push(Action::Send(Command::Step));
            }
            if ui.button("Reset").on_hover_text("R").clicked() {
                actions.push(Action::Send(Command::Reset));
            }
            if ui.button("Screenshot").on_hover_text("S").clicked() {
                actions.push(Action::Screenshot);
            }
        });
        if let Some(Status::Unstable(msg)) = status {
            ui.colored_label(Color32::from_rgb(255, 110, 90), format!("The solver stopped: {msg}"));
            if ui.button("Reset").clicked() {
                actions.push(Action::Send(Command::Reset));
            }
        }

        ui.separator();
        self.jet_controls(ui, actions);

        ui.separator();
        self.state_controls(ui, frame, actions);

        ui.separator();
        ui.horizontal(|ui| {
            ui.label("pace");
            if ui.checkbox(&mut self.pace, "real-time factor").changed() {
                actions.push(Action::Send(Command::SetPace(self.pace.then_some(self.pace_factor))));
            }
        });
        if self.pace {
            let r = ui.add(
                egui::Slider::new(&mut self.pace_factor, 0.01..=10.0)
                    .logarithmic(true)
                    .text("sim s / wall s"),
            );
            if r.changed() {
                actions.push(Action::Send(Command::SetPace(Some(self.pace_factor))));
            }
        }

        let before = self.backend;
        egui::ComboBox::from_label("solver on").selected_text(self.backend.to_string()).show_ui(ui, |ui| {
            for b in [Backend::Cpu, Backend::Gpu, Backend::Auto] {
                ui.selectable_value(&mut self.backend, b, b.to_string());
            }
        });
        if self.backend != before {
            actions.push(Action::Send(Command::SetBackend(self.backend)));
        }

        ui.separator();
        let before = self.field;
        egui::ComboBox::from_label("colour by").selected_text(self.field.name()).show_ui(ui, |ui| {
            for f in Field::ALL {
                ui.selectable_value(&mut self.field, f, f.name());
            }
        });
        if self.field != before {
            actions.push(Action::Send(Command::ShowField(self.field)));
        }
        ui.checkbox(&mut self.auto_range, "automatic range");
        if self.auto_range {
            self.fixed = self.auto;
            ui.label(format!("{:.4} to {:.4} {}", self.auto.0, self.auto.1, self.field.unit()));
        } else {
            ui.horizontal(|ui| {
                let step = ((self.fixed.1 - self.fixed.0).abs() * 0.005).max(1e-6);
                ui.add(egui::DragValue::new(&mut self.fixed.0).speed(step).prefix("lo "));
                ui.add(egui::DragValue::new(&mut self.fixed.1).speed(step).prefix("hi "));
            });
            if self.fixed.1 <= self.fixed.0 {
                self.fixed.1 = self.fixed.0 + 1e-6;
            }
        }

        self.arrow_controls(ui);

        ui.separator();
        self.readouts(ui, frame);
        ui.small(&self.adapter);

        ui.separator();
        ui.horizontal(|ui| {
            ui.checkbox(&mut self.marking, "mark water")
                .on_hover_text("drag a box over the view: its water is drawn white for as long as it lives");
            if ui.button("clear marks").clicked() {
                actions.push(Action::Send(Command::ClearMarks));
            }
        });
        ui.horizontal(|ui| {
            let n = self.probes.len();
            ui.label(format!("{n} probe{} (click the view)", if n == 1 { "" } else { "s" }));
            if ui.button("clear").clicked() {
                self.probes.clear();
            }
        });
        if let Some(m) = &self.message {
            ui.separator();
            ui.label(m);
        }
        ui.separator();
        ui.small(
            "drag: pan (or mark) · wheel: zoom · click: probe · space: pause · R: reset · S: screenshot · Ctrl+Q: quit",
        );
    }

    pub(super) fn set_scene(&mut self, scene: Scene, label: String) {
        self.radius = 0.5 * scene.resolution.dx;
        self.axis = JetAxis::of(&scene);
        self.scene = scene;
        self.scene_label = label;
        self.probes.clear();
        self.generation = None;
    }
}
