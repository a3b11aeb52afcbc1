//! The live window: winit + wgpu + egui over the solver thread of [`crate::app`].
//!
//! The window thread never waits on the solver: each redraw takes the newest published frame
//! (if any), builds the egui panel, draws the particles into the central area with the same
//! renderer as the offscreen frames, then egui on top, and presents.

mod panel;
pub mod plots;

use std::sync::Arc;
use std::time::Instant;

use winit::application::ApplicationHandler;
use winit::event::{StartCause, WindowEvent};
use winit::event_loop::{ActiveEventLoop, ControlFlow, EventLoop};
use winit::window::{Window, WindowId};

use crate::app::{Command, Frame, Options as AppOptions, SolverThread};
use crate::render::arrows::ArrowField;
use crate::render::field::Field;
use crate::render::gpu::{
    Gpu, Offscreen, Renderer, Scene as DrawScene, begin_overlay_pass, begin_particle_pass, legend_rect,
};
use crate::scene::Loaded;
use panel::{Action, Panel};

/// Time between redraws while the solver runs ahead.
const RUN_AHEAD_REDRAW: std::time::Duration = std::time::Duration::from_millis(250);

/// How the window starts.
#[derive(Debug, Clone)]
pub struct Options {
    pub size: [u32; 2],
    pub field: Field,
    pub range: Option<(f64, f64)>,
    /// Solver threads (default: all cores but one, at least one).
    pub threads: Option<usize>,
    /// A saved state to open on (its scene is `loaded`'s).
    pub state: Option<std::path::PathBuf>,
    /// Start at t = 0 even where the scene has a developed state.
    pub from_start: bool,
    /// Open with velocity arrows drawn, in this style.
    pub arrows: Option<crate::render::arrows::ArrowStyle>,
    /// Boxes [x0, x1, y0, y1] (m) whose fluid is marked once the scene opens.
    pub marks: Vec<[f64; 4]>,
    /// What steps the solver.
    pub backend: crate::backend::Backend,
}

/// Opens the window on `loaded` and runs until it is closed. Errors (no display, no graphics
/// adapter) come back as one line.
pub fn run(loaded: Loaded, opts: Options) -> Result<(), String> {
    let event_loop = EventLoop::new().map_err(|e| {
        format!("cannot open a window ({e}); without a display run with --no-window, or under Xvfb")
    })?;
    let threads = opts.threads.unwrap_or_else(|| {
        std::thread::available_parallelism().map_or(1, |n| n.get().saturating_sub(1).max(1))
    });
    let app_opts = AppOptions {
        field: opts.field,
        threads: Some(threads),
        background: true,
        backend: opts.backend,
        ..AppOptions::default()
    };
    let solver = SolverThread::spawn(loaded.scene.clone(), app_opts)
        .map_err(|e| format!("cannot start the solver thread: {e}"))?;
    let mut panel = Panel::new(&loaded, &opts);
    match &opts.state {
        Some(path) => solver.send(Command::LoadState(path.clone())),
        None if opts.from_start => {}
        None => {
            // A built-in jet opens developed: from its cached state, else run ahead to it once.
            let mut actions = Vec::new();
            if let Some(line) = panel.developed(&loaded.scene, false, &mut actions) {
                eprintln!("jetsph: {line}");
            }
            for a in actions {
                if let Action::Send(c) = a {
                    solver.send(c);
                }
            }
        }
    }
    for &[x0, x1, y0, y1] in &opts.marks {
        solver.send(Command::Mark { x: [x0, x1], y: [y0, y1] });
    }
    let mut app =
        App { panel, solver, gfx: None, ctx: egui::Context::default(), frame: None, error: None, opts };
    event_loop.run_app(&mut app).map_err(|e| format!("window: {e}"))?;
    match app.error {
        Some(e) => Err(e),
        None => Ok(()),
    }
}

/// The window's graphics: surface, device, the particle renderer and egui's.
struct Gfx {
    window: Arc<Window>,
    surface: wgpu::Surface<'static>,
    config: wgpu::SurfaceConfiguration,
    gpu: Gpu,
    particles: Renderer,
    egui: egui_wgpu::Renderer,
    state: egui_winit::State,
    /// For screenshots, made on first use.
    offscreen: Option<Offscreen>,
}

struct App {
    opts: Options,
    panel: Panel,
    solver: SolverThread,
    gfx: Option<Gfx>,
    ctx: egui::Context,
    frame: Option<Frame>,
    error: Option<String>,
}

impl App {
    fn init(&mut self, el: &ActiveEventLoop) -> Result<Gfx, String> {
        let attrs = Window::default_attributes()
            .with_title("jetsph")
            .with_inner_size(winit::dpi::PhysicalSize::new(self.opts.size[0], self.opts.size[1]));
        let window = Arc::new(el.create_window(attrs).map_err(|e| format!("cannot create the window: {e}"))?);
        let desc =
            wgpu::InstanceDescriptor::new_with_display_handle_from_env(Box::new(el.owned_display_handle()));
        let instance = wgpu::Instance::new(desc);
        let surface = instance
            .create_surface(window.clone())
            .map_err(|e| format!("cannot draw into the window: {e}"))?;
        let gpu = Gpu::on(instance, Some(&surface))?;
        let caps = surface.get_capabilities(&gpu.adapter);
        // egui expects a non-sRGB target; so do the renderer's colours.
        let format = caps
            .formats
            .iter()
            .copied()
            .find(|f| !f.is_srgb())
            .or_else(|| caps.formats.first().copied())
            .ok_or("the window's surface offers no format")?;
        let size = window.inner_size();
        // A software rasteriser's FIFO present waited 130 ms a frame under Xvfb: on a CPU
        // adapter present at once (there is no display refresh to wait for).
        let present_mode = if gpu.adapter.get_info().device_type == wgpu::DeviceType::Cpu {
            wgpu::PresentMode::AutoNoVsync
        } else {
            wgpu::PresentMode::AutoVsync
        };
        let config = wgpu::SurfaceConfiguration {
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
            format,
            width: size.width.max(1),
            height: size.height.max(1),
            present_mode,
            desired_maximum_frame_latency: 2,
            alpha_mode: caps.alpha_modes.first().copied().unwrap_or(wgpu::CompositeAlphaMode::Auto),
            view_formats: vec![],
            color_space: wgpu::SurfaceColorSpace::Auto,
        };
        surface.configure(&gpu.device, &config);
        let particles = Renderer::new(&gpu.device, format);
        let egui = egui_wgpu::Renderer::new(&gpu.device, format, egui_wgpu::RendererOptions::default());
        let state = egui_winit::State::new(
            self.ctx.clone(),
            egui::ViewportId::ROOT,
            &window,
            Some(window.scale_factor() as f32),
            None,
            Some(gpu.device.limits().max_texture_dimension_2d as usize),
        );
        self.panel.adapter = gpu.describe();
        Ok(Gfx { window, surface, config, gpu, particles, egui, state, offscreen: None })
    }

    /// Takes the newest frame from the solver thread, if one came.
    fn poll_frames(&mut self) {
        if let Some(f) = self.solver.latest() {
            self.panel.on_frame(&f);
            self.frame = Some(f);
        }
    }

    fn redraw(&mut self, el: &ActiveEventLoop) {
        self.poll_frames();
        let Some(gfx) = self.gfx.as_mut() else { return };
        let t0 = Instant::now();
        let raw = gfx.state.take_egui_input(&gfx.window);
        let ctx = self.ctx.clone();
        let mut actions = Vec::new();
        let out = ctx.run_ui(raw, |ui| self.panel.ui(ui, self.frame.as_ref(), &mut actions));
        gfx.state.handle_platform_output(&gfx.window, out.platform_output);
        for a in actions {
            match a {
                Action::Send(c) => self.solver.send(c),
                Action::Quit => el.exit(),
                Action::Screenshot => {
                    let msg = match screenshot(gfx, &self.panel, self.frame.as_ref()) {
                        Ok(p) => format!("screenshot: {}", p.display()),
                        Err(e) => format!("screenshot failed: {e}"),
                    };
                    self.panel.message = Some(msg);
                }
            }
        }
        let ppp = out.pixels_per_point;
        let jobs = ctx.tessellate(out.shapes, ppp);
        let Gfx { surface, config, gpu, particles, egui, .. } = gfx;
        // egui's texture changes are applied every frame, drawn or not (a debug build asserts).
        let mut deltas = out.textures_delta;
        for (id, set) in deltas.set.drain() {
            for delta in set {
                egui.update_texture(&gpu.device, &gpu.queue, id, &delta);
            }
        }
        let free = |egui: &mut egui_wgpu::Renderer, deltas: &mut egui::TexturesDelta| {
            for id in deltas.free.drain() {
                egui.free_texture(&id);
            }
        };
        let t1 = Instant::now();
        let frame_tex = match surface.get_current_texture() {
            wgpu::CurrentSurfaceTexture::Success(t) | wgpu::CurrentSurfaceTexture::Suboptimal(t) => t,
            wgpu::CurrentSurfaceTexture::Outdated | wgpu::CurrentSurfaceTexture::Lost => {
                surface.configure(&gpu.device, config);
                free(egui, &mut deltas);
                return;
            }
            _ => {
                free(egui, &mut deltas);
                return;
            }
        };
        let t2 = Instant::now();
        let size = [config.width, config.height];
        let view = frame_tex.texture.create_view(&wgpu::TextureViewDescriptor::default());
        // The particles fill the central area left by the panels.
        let c = self.panel.central;
        let vp = [c.min.x * ppp, c.min.y * ppp, c.width() * ppp, c.height() * ppp];
        let has_frame = self.frame.is_some();
        if let Some(f) = &self.frame {
            let range = self.panel.range();
            particles.prepare(
                &gpu.device,
                &gpu.queue,
                &DrawScene {
                    snapshot: &f.snapshot,
                    values: &f.values,
                    range,
                    transform: self.panel.view.transform(fit_rect(vp)),
                    radius: self.panel.radius,
                    legend: Some(legend_rect(vp)),
                    arrows: self.panel.arrow_field(),
                    labels: None,
                },
                size,
            );
        }
        let screen = egui_wgpu::ScreenDescriptor { size_in_pixels: size, pixels_per_point: ppp };
        let mut enc =
            gpu.device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("window") });
        let mut cmds = egui.update_buffers(&gpu.device, &gpu.queue, &mut enc, &jobs, &screen);
        {
            let mut pass = begin_particle_pass(&mut enc, &view);
            if has_frame && vp[2] >= 1.0 && vp[3] >= 1.0 {
                let x0 = (vp[0].max(0.0) as u32).min(size[0] - 1);
                let y0 = (vp[1].max(0.0) as u32).min(size[1] - 1);
                let w = (vp[2] as u32).min(size[0] - x0).max(1);
                let h = (vp[3] as u32).min(size[1] - y0).max(1);
                pass.set_scissor_rect(x0, y0, w, h);
                particles.draw(&mut pass);
            }
        }
        {
            let mut pass = begin_overlay_pass(&mut enc, &view, "egui");
            egui.render(&mut pass, &jobs, &screen);
        }
        cmds.push(enc.finish());
        gpu.queue.submit(cmds);
        let t3 = Instant::now();
        gpu.queue.present(frame_tex);
        free(egui, &mut deltas);
        let t4 = Instant::now();
        self.panel.frame_drawn(t4, [t1 - t0, t2 - t1, t3 - t2, t4 - t3]);
    }
}

/// The part of a viewport the domain is fitted into: all but the legend's strip on the right.
pub(crate) fn fit_rect(vp: [f32; 4]) -> [f32; 4] {
    [vp[0], vp[1], (vp[2] - 90.0).max(1.0), vp[3]]
}

/// Writes the current frame as the offscreen renderer draws it, at the window's size.
fn screenshot(gfx: &mut Gfx, panel: &Panel, frame: Option<&Frame>) -> Result<std::path::PathBuf, String> {
    let f = frame.ok_or("nothing to draw yet")?;
    let size = [gfx.config.width.max(16), gfx.config.height.max(16)];
    let off = gfx.offscreen.get_or_insert_with(|| Offscreen::new(&gfx.gpu.device, &gfx.gpu.queue, size));
    off.resize(size);
    let vp = [0.0, 0.0, size[0] as f32, size[1] as f32];
    let transform = panel.view.transform(fit_rect(vp));
    let arrows = panel
        .arrow_style()
        .map(|a| ArrowField::sample(&f.snapshot, f.h, 2.0 * panel.radius, &transform, fit_rect(vp), a));
    let img = off.render(&DrawScene {
        snapshot: &f.snapshot,
        values: &f.values,
        range: panel.range(),
        transform,
        radius: panel.radius,
        legend: Some(legend_rect(vp)),
        arrows: arrows.as_ref(),
        labels: Some(&panel.labels(f, arrows.as_ref())),
    })?;
    let path = std::path::PathBuf::from(format!("jetsph-{}-t{:08.4}.png", f.scene_name, f.stats.t));
    img.write_png(&path)?;
    Ok(path)
}

impl ApplicationHandler for App {
    fn resumed(&mut self, el: &ActiveEventLoop) {
        if self.gfx.is_some() {
            return;
        }
        match self.init(el) {
            Ok(g) => {
                g.window.request_redraw();
                self.gfx = Some(g);
            }
            Err(e) => {
                self.error = Some(e);
                el.exit();
            }
        }
    }

    fn window_event(&mut self, el: &ActiveEventLoop, _: WindowId, event: WindowEvent) {
        let Some(gfx) = self.gfx.as_mut() else { return };
        let _ = gfx.state.on_window_event(&gfx.window, &event);
        match event {
            WindowEvent::CloseRequested => el.exit(),
            WindowEvent::Resized(size) => {
                gfx.config.width = size.width.max(1);
                gfx.config.height = size.height.max(1);
                gfx.surface.configure(&gfx.gpu.device, &gfx.config);
                gfx.window.request_redraw();
            }
            WindowEvent::DroppedFile(path) => {
                let mut actions = Vec::new();
                self.panel.open_file(&path, &mut actions);
                for a in actions {
                    if let Action::Send(c) = a {
                        self.solver.send(c);
                    }
                }
            }
            WindowEvent::RedrawRequested => {
                self.redraw(el);
                // While the solver runs ahead it publishes four frames a second: drawing them
                // as they come, not continuously, leaves the processor to the solver.
                if self.frame.as_ref().is_some_and(|f| f.ahead.is_some()) {
                    el.set_control_flow(ControlFlow::WaitUntil(Instant::now() + RUN_AHEAD_REDRAW));
                } else if let Some(g) = &self.gfx {
                    el.set_control_flow(ControlFlow::Wait);
                    g.window.request_redraw();
                }
            }
            _ => {}
        }
    }

    fn new_events(&mut self, _: &ActiveEventLoop, cause: StartCause) {
        if let (StartCause::ResumeTimeReached { .. }, Some(g)) = (cause, &self.gfx) {
            g.window.request_redraw();
        }
    }

    fn exiting(&mut self, _: &ActiveEventLoop) {
        self.solver.send(Command::Quit);
        self.panel.write_readout(self.frame.as_ref(), true);
    }
}
