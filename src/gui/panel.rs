//! The egui side of the window: the control panel, the read-outs, the plots, and the mouse and
//! keyboard on the particle view. It turns what the user does into [`Action`]s.

use std::collections::VecDeque;
use std::path::PathBuf;
use std::time::{Duration, Instant};

use egui::{Color32, Key, Sense};
use egui_plot::{Legend, Line, LineStyle, Plot, PlotPoints};

use super::Options;
use super::fit_rect;
use super::plots::{JetAxis, JetProfile, Probe};
use crate::app::{Command, Frame, Status};
use crate::diagnostics::Interpolator;
use crate::render::field::{self, Field};
use crate::render::frames::bounds;
use crate::render::gpu::legend_rect;
use crate::render::view::View;
use crate::scene::{self, Loaded, Scene};

/// What the window must do after the panel ran.
pub(crate) enum Action {
    Send(Command),
    Screenshot,
    Quit,
}

/// The panel's state between frames.
pub(crate) struct Panel {
    /// The graphics adapter, for the read-outs.
    pub adapter: String,
    /// The particle view's area (points), set each frame.
    pub central: egui::Rect,
    pub view: View,
    /// Disc radius (m): half the scene's particle spacing.
    pub radius: f64,
    /// A one-line status (screenshot written, scene error).
    pub message: Option<String>,
    scene: Scene,
    scene_label: String,
    field: Field,
    auto_range: bool,
    fixed: (f64, f64),
    auto: (f64, f64),
    generation: Option<u64>,
    probes: Vec<Probe>,
    axis: Option<JetAxis>,
    profile: JetProfile,
    profile_at: Option<Instant>,
    frames: VecDeque<Instant>,
    fps: f64,
    /// Smoothed milliseconds a frame spends building the UI, waiting for the surface,
    /// drawing and presenting.
    timings: [f64; 4],
    pace: bool,
    pace_factor: f64,
    readout: Option<PathBuf>,
    readout_at: Instant,
    /// The jet sliders' values (None: no nozzle), reset from each new generation's frames.
    velocity: Option<f64>,
    position: Option<f64>,
    slider_generation: u64,
    sent_at: Instant,
    /// The velocity slider's rectangle (points), for the smoke test's read-outs.
    velocity_rect: Option<egui::Rect>,
    pixels_per_point: f32,
    save_path: String,
    /// A scene asked of the solver thread, to be written to `save_path` when it comes.
    saving: Option<crossbeam_channel::Receiver<Scene>>,
}

impl Panel {
    pub fn new(loaded: &Loaded, opts: &Options) -> Self {
        let scene = loaded.scene.clone();
        let (auto_range, fixed) = match opts.range {
            Some(r) => (false, r),
            None => (true, (0.0, 1.0)),
        };
        Panel {
            adapter: String::new(),
            central: egui::Rect::NOTHING,
            view: View::new(([0.0, 1.0], [0.0, 1.0])),
            radius: 0.5 * scene.resolution.dx,
            message: None,
            axis: JetAxis::of(&scene),
            scene_label: scene.name.clone(),
            scene,
            field: opts.field,
            auto_range,
            fixed,
            auto: (0.0, 1.0),
            generation: None,
            probes: Vec::new(),
            profile: JetProfile::default(),
            profile_at: None,
            frames: VecDeque::new(),
            fps: 0.0,
            timings: [0.0; 4],
            pace: false,
            pace_factor: 1.0,
            readout: std::env::var_os("JETSPH_READOUT").map(PathBuf::from),
            readout_at: Instant::now(),
            velocity: None,
            position: None,
            slider_generation: u64::MAX,
            sent_at: Instant::now(),
            velocity_rect: None,
            pixels_per_point: 1.0,
            save_path: "jetsph-session.toml".into(),
            saving: None,
        }
    }

    /// The colour range for `f`: fixed, or the frame's automatic one.
    pub fn range(&self) -> (f64, f64) {
        if self.auto_range { self.auto } else { self.fixed }
    }

    /// A new frame came: refit the view on a new generation, sample the probes.
    pub fn on_frame(&mut self, f: &Frame) {
        if self.generation != Some(f.generation) {
            self.generation = Some(f.generation);
            self.view = View::new(bounds(&f.snapshot));
            for p in &mut self.probes {
                p.series.clear();
            }
            self.profile = JetProfile::default();
            self.profile_at = None;
        }
        self.auto = field::auto_range(f.field, &f.snapshot.kind, &f.values);
        if !self.probes.is_empty() {
            let ip = Interpolator::new(&f.snapshot, f.h);
            for p in &mut self.probes {
                p.sample(&ip, f.snapshot.t);
            }
        }
        // Jet sections cost a few milliseconds: twice a second is enough for the eye.
        if let (Some(axis), Some(exit), Some(u)) = (&self.axis, &f.stats.jet_exit, f.stats.jet_velocity)
            && self.profile_at.is_none_or(|t| t.elapsed() >= Duration::from_millis(500))
        {
            self.profile = axis.measure(&f.snapshot, f.h, exit, u, f.stats.c0);
            self.profile_at = Some(Instant::now());
        }
        if f.generation != self.slider_generation {
            self.slider_generation = f.generation;
            self.velocity = f.stats.jet_velocity;
            self.position = f.stats.jet_position;
        }
    }

    /// Counts a presented frame (for the frame rate read-out) and the time its parts took.
    pub fn frame_drawn(&mut self, now: Instant, parts: [Duration; 4]) {
        for (t, p) in self.timings.iter_mut().zip(parts) {
            *t = 0.9 * *t + 0.1 * 1e3 * p.as_secs_f64();
        }
        self.frames.push_back(now);
        while self.frames.front().is_some_and(|t| now.duration_since(*t) > Duration::from_secs(1)) {
            self.frames.pop_front();
        }
        if self.frames.len() >= 2 {
            let span = now.duration_since(self.frames[0]).as_secs_f64();
            self.fps = (self.frames.len() - 1) as f64 / span.max(1e-9);
        }
    }

    /// With `JETSPH_READOUT=FILE`, writes the read-outs as one `key=value` line (at most five
    /// times a second, and on exit): what the Xvfb smoke test reads.
    pub fn write_readout(&mut self, f: Option<&Frame>, now: bool) {
        let Some(path) = &self.readout else { return };
        if !now && self.readout_at.elapsed() < Duration::from_millis(200) {
            return;
        }
        self.readout_at = Instant::now();
        let Some(f) = f else { return };
        let status = match &f.status {
            Status::Running => "running",
            Status::Paused => "paused",
            Status::Unstable(_) => "unstable",
        };
        let slider = self.velocity_rect.map_or(String::new(), |r| {
            let k = self.pixels_per_point;
            format!(
                " velocity_slider={},{},{},{}",
                (r.min.x * k).round(),
                (r.min.y * k).round(),
                (r.max.x * k).round(),
                (r.max.y * k).round()
            )
        });
        let line = format!(
            "t={:.5} steps={} fps={:.1} particles={} fluid={} field={} status={} jet_velocity={:.4} \
             jet_position={:.4} ui_ms={:.1} acquire_ms={:.1} draw_ms={:.1} present_ms={:.1}{slider}\n",
            f.stats.t,
            f.stats.steps,
            self.fps,
            f.stats.n_particles,
            f.stats.n_fluid,
            f.field.name(),
            status,
            f.stats.jet_velocity.unwrap_or(0.0),
            f.stats.jet_position.unwrap_or(0.0),
            self.timings[0],
            self.timings[1],
            self.timings[2],
            self.timings[3],
        );
        // Written whole then renamed, so a reader never sees half a line.
        let tmp = path.with_extension("tmp");
        if std::fs::write(&tmp, line).is_ok() {
            let _ = std::fs::rename(&tmp, path);
        }
    }

    /// Builds the whole UI for one frame.
    pub fn ui(&mut self, ui: &mut egui::Ui, frame: Option<&Frame>, actions: &mut Vec<Action>) {
        self.keys(ui, frame, actions);
        // Panels without a fill: the renderer's clear colour shows through, and a software
        // rasteriser is spared filling a third of the window twice.
        let panel_frame = egui::Frame::NONE.inner_margin(8);
        egui::Panel::left("controls").resizable(false).exact_size(270.0).frame(panel_frame).show(ui, |ui| {
            egui::ScrollArea::vertical().show(ui, |ui| self.controls(ui, frame, actions));
        });
        egui::Panel::bottom("plots")
            .resizable(false)
            .exact_size(210.0)
            .frame(panel_frame)
            .show(ui, |ui| self.plots(ui));
        egui::CentralPanel::no_frame().show(ui, |ui| self.particle_view(ui, frame));
        self.write_readout(frame, false);
    }

    fn keys(&mut self, ui: &egui::Ui, frame: Option<&Frame>, actions: &mut Vec<Action>) {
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

    fn controls(&mut self, ui: &mut egui::Ui, frame: Option<&Frame>, actions: &mut Vec<Action>) {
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
                    actions.push(Action::Send(Command::LoadScene(Box::new(l.scene))));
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
        self.jet_controls(ui, frame, actions);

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

        ui.separator();
        if let Some(f) = frame {
            let s = &f.stats;
            egui::Grid::new("readouts").num_columns(2).show(ui, |ui| {
                let mut row = |k: &str, v: String| {
                    ui.label(k);
                    ui.monospace(v);
                    ui.end_row();
                };
                row("sim time", format!("{:.4} s", s.t));
                row("speed", format!("{:.4} sim s / wall s", s.sim_per_wall));
                row("particles", format!("{} ({} fluid)", s.n_particles, s.n_fluid));
                row("steps", format!("{} ({:.0} /s)", s.steps, s.steps_per_s));
                row("dt", format!("{:.3e} s", s.dt));
                row("frame rate", format!("{:.1} fps", self.fps));
            });
        }
        ui.small(&self.adapter);

        ui.separator();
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
            "drag: pan · wheel: zoom · click: probe · space: pause · R: reset · S: screenshot · Ctrl+Q: quit",
        );
    }

    /// The jet velocity and nozzle position sliders (sent at most ten times a second while
    /// dragged, and once more when let go), and Save scene.
    fn jet_controls(&mut self, ui: &mut egui::Ui, frame: Option<&Frame>, actions: &mut Vec<Action>) {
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

    fn set_scene(&mut self, scene: Scene, label: String) {
        self.radius = 0.5 * scene.resolution.dx;
        self.axis = JetAxis::of(&scene);
        self.scene = scene;
        self.scene_label = label;
        self.probes.clear();
        self.generation = None;
    }

    /// The jet's centreline velocity and half-width beside the probes' time series; the probes
    /// alone, across the whole strip, in a scene without a nozzle (no jet axis to plot along).
    fn plots(&mut self, ui: &mut egui::Ui) {
        let h = (ui.available_height() - 4.0).max(60.0);
        if self.axis.is_none() {
            self.probe_plot(ui, h);
            return;
        }
        ui.columns(3, |cols| {
            let p = &self.profile;
            let law = if p.effective_nu { "laminar law, nu = alpha h c0 / 8" } else { "laminar law" };
            Plot::new("u_max")
                .height(h)
                .show_background(false)
                .legend(Legend::default())
                .x_axis_label("distance from the nozzle (m)")
                .y_axis_label("centreline u (m/s)")
                .show(&mut cols[0], |pl| {
                    pl.line(Line::new("SPH", PlotPoints::from(p.u_max.clone())));
                    pl.line(
                        Line::new(law, PlotPoints::from(p.law_u_max.clone()))
                            .style(LineStyle::dashed_loose()),
                    );
                });
            Plot::new("half_width")
                .height(h)
                .show_background(false)
                .legend(Legend::default())
                .x_axis_label("distance from the nozzle (m)")
                .y_axis_label("half-width (m)")
                .show(&mut cols[1], |pl| {
                    pl.line(Line::new("SPH", PlotPoints::from(p.half_width.clone())));
                    pl.line(
                        Line::new(law, PlotPoints::from(p.law_half_width.clone()))
                            .style(LineStyle::dashed_loose()),
                    );
                });
            self.probe_plot(&mut cols[2], h);
        });
    }

    /// The probes' speed |u| and tracer against time.
    fn probe_plot(&self, ui: &mut egui::Ui, h: f32) {
        Plot::new("probes")
            .height(h)
            .show_background(false)
            .legend(Legend::default())
            .x_axis_label("t (s)")
            .y_axis_label("probe |u| (m/s), tracer")
            .show(ui, |pl| {
                for (k, pr) in self.probes.iter().enumerate() {
                    let speed: Vec<[f64; 2]> = pr.series.iter().map(|r| [r[0], r[1].hypot(r[2])]).collect();
                    let tracer: Vec<[f64; 2]> = pr.series.iter().map(|r| [r[0], r[3]]).collect();
                    pl.line(Line::new(format!("P{} |u|", k + 1), PlotPoints::from(speed)));
                    pl.line(
                        Line::new(format!("P{} tracer", k + 1), PlotPoints::from(tracer))
                            .style(LineStyle::dotted_loose()),
                    );
                }
            });
    }

    fn particle_view(&mut self, ui: &mut egui::Ui, frame: Option<&Frame>) {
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
    }
}

/// A legend number: 3 significant digits, scientific when very small or large.
fn fmt(v: f64) -> String {
    if v == 0.0 || (1e-2..1e4).contains(&v.abs()) { format!("{v:.3}") } else { format!("{v:.2e}") }
}
