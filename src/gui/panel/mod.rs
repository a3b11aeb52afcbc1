//! The egui side of the window: the control panel, the read-outs, the plots, and the mouse and
//! keyboard on the particle view. It turns what the user does into [`Action`]s.

use std::collections::VecDeque;
use std::path::PathBuf;
use std::time::{Duration, Instant};

mod arrows;
mod charts;
mod controls;
mod jet;
mod readout;
mod state;
mod view;

use super::Options;
use super::plots::{JetAxis, JetProfile, Probe};
use crate::app::{Command, Frame};
use crate::diagnostics::Interpolator;
use crate::render::arrows::{ArrowField, ArrowStyle};
use crate::render::field::{self, Field};
use crate::render::frames::bounds;
use crate::render::view::View;
use crate::scene::{Loaded, Scene};
use arrows::ArrowKey;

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
    /// What steps the solver, as chosen in the panel (or by `--backend`).
    backend: crate::backend::Backend,
    readout: Option<PathBuf>,
    readout_at: Instant,
    /// The jet sliders' values (None: no nozzle), reset from each new generation's frames.
    velocity: Option<f64>,
    position: Option<f64>,
    slider_generation: u64,
    /// The velocity and position last sent (or the solver's at a new generation), so that a
    /// slider sends one change a drag.
    sent: [Option<f64>; 2],
    /// Set-point changes the sliders sent (the smoke test's `jet_changes`).
    changes_sent: u64,
    /// The velocity slider's rectangle (points), for the smoke test's read-outs.
    velocity_rect: Option<egui::Rect>,
    pixels_per_point: f32,
    save_path: String,
    /// A scene asked of the solver thread, to be written to `save_path` when it comes.
    saving: Option<crossbeam_channel::Receiver<Scene>>,
    /// The state file of Save state and Load state.
    state_path: String,
    /// Run ahead's target time (s), and the time a run-ahead in progress started from.
    ahead_to: f64,
    ahead_from: Option<f64>,
    /// Velocity arrows: whether drawn, their spacing and scale (None: automatic), and the
    /// field last sampled with what it was sampled for.
    arrows_on: bool,
    arrow_style: ArrowStyle,
    arrows: Option<(ArrowKey, ArrowField)>,
    arrows_at: Instant,
    /// The marking tool: whether a drag marks fluid (instead of panning), and where it began.
    marking: bool,
    mark_from: Option<egui::Pos2>,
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
            backend: opts.backend,
            readout: std::env::var_os("JETSPH_READOUT").map(PathBuf::from),
            readout_at: Instant::now(),
            velocity: None,
            position: None,
            slider_generation: u64::MAX,
            sent: [None, None],
            changes_sent: 0,
            velocity_rect: None,
            pixels_per_point: 1.0,
            save_path: "jetsph-session.toml".into(),
            saving: None,
            state_path: format!("jetsph-{}.state", loaded.scene.name),
            ahead_to: 0.0,
            ahead_from: None,
            arrows_on: opts.arrows.is_some(),
            arrow_style: opts.arrows.unwrap_or_default(),
            arrows: None,
            arrows_at: Instant::now(),
            marking: false,
            mark_from: None,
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
            self.sent = [f.stats.jet_velocity, f.stats.jet_position];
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
        egui::CentralPanel::no_frame().show(ui, |ui| self.particle_view(ui, frame, actions));
        self.write_readout(frame, false);
    }
}
