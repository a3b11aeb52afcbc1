//! The wgpu particle renderer: one instanced draw of discs (particles, radius dx/2 in world
//! units) and pixel-space rectangles (the legend bar), the same for the window and offscreen.

use bytemuck::{Pod, Zeroable};

use super::arrows::ArrowField;
use super::colormap::{self, BACKGROUND};
use super::legend::Labels;
use super::view::{Rect, Transform};
use super::viridis::VIRIDIS;
use crate::sph::{Kind, Snapshot};

/// A device and its queue, with the adapter's name for the read-outs.
pub struct Gpu {
    pub instance: wgpu::Instance,
    pub adapter: wgpu::Adapter,
    pub device: wgpu::Device,
    pub queue: wgpu::Queue,
}

impl Gpu {
    /// A device with no surface (offscreen frames), on any backend `WGPU_BACKEND` allows.
    pub fn headless() -> Result<Gpu, String> {
        let instance = wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle_from_env());
        Gpu::on(instance, None)
    }

    /// A device on `instance` able to present to `surface` (if any).
    pub fn on(instance: wgpu::Instance, surface: Option<&wgpu::Surface<'_>>) -> Result<Gpu, String> {
        let adapter = pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions {
            power_preference: wgpu::PowerPreference::default(),
            force_fallback_adapter: false,
            compatible_surface: surface,
            apply_limit_buckets: false,
        }))
        .map_err(|e| {
            format!(
                "no graphics adapter found ({e}); install Mesa (libvulkan1 mesa-vulkan-drivers \
                 libegl1 libgl1-mesa-dri) for software rendering, or run with --no-window"
            )
        })?;
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("jetsph"),
            required_limits: wgpu::Limits::downlevel_webgl2_defaults().using_resolution(adapter.limits()),
            ..Default::default()
        }))
        .map_err(|e| format!("the graphics adapter refused a device: {e}"))?;
        Ok(Gpu { instance, adapter, device, queue })
    }

    /// "name (backend)" of the adapter.
    pub fn describe(&self) -> String {
        let i = self.adapter.get_info();
        format!("{} ({:?})", i.name, i.backend)
    }
}

/// One quad: a disc (shape 0, centre and radius in metres), a rectangle (shape 1, pixels) or
/// an arrow (shape 2: its middle in metres, `half` its half-vector in pixels, y up).
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
struct Quad {
    centre: [f32; 2],
    half: [f32; 2],
    colour: [u8; 4],
    shape: u32,
}

#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
struct ViewUniform {
    world_scale: [f32; 2],
    world_offset: [f32; 2],
    px_scale: [f32; 2],
    px_offset: [f32; 2],
    min_radius_px: f32,
    _pad: [f32; 3],
}

/// What to draw: a snapshot coloured by `values` over `range`, seen through `transform`.
pub struct Scene<'a> {
    pub snapshot: &'a Snapshot,
    /// The shown field, one value a particle.
    pub values: &'a [f32],
    pub range: (f64, f64),
    pub transform: Transform,
    /// Disc radius (m): half the particle spacing.
    pub radius: f64,
    /// The viridis bar, in target pixels (see [`legend_rect`]); None: no legend.
    pub legend: Option<Rect>,
    /// Velocity arrows over the particles ([`ArrowField::sample`]); None: none.
    pub arrows: Option<&'a ArrowField>,
    /// Offscreen: the legend's words, painted over the frame (the window paints its own).
    pub labels: Option<&'a Labels>,
}

/// The arrows' colour: black over marked (white) fluid would vanish into neither; a light
/// cyan shows over every colour of the map, over marks and over the background.
pub const ARROW_COLOUR: [u8; 3] = [120, 230, 255];

/// The legend bar's place in a viewport: at its right edge, 16 px wide, the middle 60 %.
pub fn legend_rect(viewport: Rect) -> Rect {
    let (w, h) = (16.0, (0.6 * viewport[3]).round());
    [viewport[0] + viewport[2] - w - 60.0, viewport[1] + (0.2 * viewport[3]).round(), w, h]
}

/// The background colour as a clear colour.
fn clear_colour() -> wgpu::Color {
    let c = |v: u8| v as f64 / 255.0;
    wgpu::Color { r: c(BACKGROUND[0]), g: c(BACKGROUND[1]), b: c(BACKGROUND[2]), a: 1.0 }
}

/// The particles' render pass into `view`, cleared to the background (window and offscreen).
pub fn begin_particle_pass<'a>(
    enc: &'a mut wgpu::CommandEncoder,
    view: &'a wgpu::TextureView,
) -> wgpu::RenderPass<'a> {
    enc.begin_render_pass(&wgpu::RenderPassDescriptor {
        label: Some("particles"),
        color_attachments: &[Some(wgpu::RenderPassColorAttachment {
            view,
            depth_slice: None,
            resolve_target: None,
            ops: wgpu::Operations { load: wgpu::LoadOp::Clear(clear_colour()), store: wgpu::StoreOp::Store },
        })],
        ..Default::default()
    })
}

/// A render pass over what `view` holds (egui's, on top of the particles), with no lifetime
/// tied to the encoder (as egui's renderer takes it).
pub fn begin_overlay_pass(
    enc: &mut wgpu::CommandEncoder,
    view: &wgpu::TextureView,
    label: &str,
) -> wgpu::RenderPass<'static> {
    enc.begin_render_pass(&wgpu::RenderPassDescriptor {
        label: Some(label),
        color_attachments: &[Some(wgpu::RenderPassColorAttachment {
            view,
            depth_slice: None,
            resolve_target: None,
            ops: wgpu::Operations { load: wgpu::LoadOp::Load, store: wgpu::StoreOp::Store },
        })],
        ..Default::default()
    })
    .forget_lifetime()
}

/// The pipeline, its view uniform and a growable instance buffer.
pub struct Renderer {
    pipeline: wgpu::RenderPipeline,
    uniform: wgpu::Buffer,
    bind_group: wgpu::BindGroup,
    instances: wgpu::Buffer,
    capacity: usize,
    quads: Vec<Quad>,
    count: u32,
}

impl Renderer {
    /// For targets of `format` (a non-sRGB format: colours are written as given).
    pub fn new(device: &wgpu::Device, format: wgpu::TextureFormat) -> Self {
        let shader = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("particles"),
            source: wgpu::ShaderSource::Wgsl(include_str!("particles.wgsl").into()),
        });
        let uniform = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("view"),
            size: std::mem::size_of::<ViewUniform>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("view"),
            entries: &[wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::VERTEX,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Uniform,
                    has_dynamic_offset: false,
                    min_binding_size: None,
                },
                count: None,
            }],
        });
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("view"),
            layout: &layout,
            entries: &[wgpu::BindGroupEntry { binding: 0, resource: uniform.as_entire_binding() }],
        });
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("particles"),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        let attributes = wgpu::vertex_attr_array![0 => Float32x2, 1 => Float32x2, 2 => Unorm8x4, 3 => Uint32];
        let pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("particles"),
            layout: Some(&pipeline_layout),
            vertex: wgpu::VertexState {
                module: &shader,
                entry_point: Some("vs"),
                compilation_options: Default::default(),
                buffers: &[Some(wgpu::VertexBufferLayout {
                    array_stride: std::mem::size_of::<Quad>() as u64,
                    step_mode: wgpu::VertexStepMode::Instance,
                    attributes: &attributes,
                })],
            },
            primitive: wgpu::PrimitiveState::default(),
            depth_stencil: None,
            multisample: wgpu::MultisampleState::default(),
            fragment: Some(wgpu::FragmentState {
                module: &shader,
                entry_point: Some("fs"),
                compilation_options: Default::default(),
                targets: &[Some(wgpu::ColorTargetState {
                    format,
                    blend: None,
                    write_mask: wgpu::ColorWrites::ALL,
                })],
            }),
            multiview_mask: None,
            cache: None,
        });
        let capacity = 1024;
        let instances = Self::instance_buffer(device, capacity);
        Renderer { pipeline, uniform, bind_group, instances, capacity, quads: Vec::new(), count: 0 }
    }

    fn instance_buffer(device: &wgpu::Device, n: usize) -> wgpu::Buffer {
        device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("quads"),
            size: (n * std::mem::size_of::<Quad>()) as u64,
            usage: wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        })
    }

    /// Uploads the quads of `scene` for a target of `size` pixels.
    pub fn prepare(&mut self, device: &wgpu::Device, queue: &wgpu::Queue, scene: &Scene<'_>, size: [u32; 2]) {
        let s = scene.snapshot;
        let (lo, hi) = scene.range;
        let r = scene.radius as f32;
        self.quads.clear();
        // Walls and buffers first, so the fluid is drawn over them where they overlap.
        let disc = |i: usize, c: [u8; 3]| Quad {
            centre: [s.x[i] as f32, s.y[i] as f32],
            half: [r, r],
            colour: [c[0], c[1], c[2], 255],
            shape: 0,
        };
        for i in 0..s.len() {
            if let Some(c) = colormap::kind_colour(s.kind[i]) {
                self.quads.push(disc(i, c));
            }
        }
        for i in 0..s.len() {
            if s.kind[i] == Kind::Fluid {
                let c = if s.marked(i) {
                    colormap::MARK
                } else {
                    colormap::viridis(scene.values.get(i).map_or(f64::NAN, |v| *v as f64), lo, hi)
                };
                self.quads.push(disc(i, c));
            }
        }
        if let Some(f) = scene.arrows {
            for a in &f.arrows {
                let speed = a.velocity[0].hypot(a.velocity[1]);
                let len = f.length_px(speed);
                if speed > 0.0 && len >= 1.0 {
                    let k = 0.5 * len / speed;
                    let c = ARROW_COLOUR;
                    self.quads.push(Quad {
                        centre: [a.at[0] as f32, a.at[1] as f32],
                        half: [(k * a.velocity[0]) as f32, (k * a.velocity[1]) as f32],
                        colour: [c[0], c[1], c[2], 255],
                        shape: 2,
                    });
                }
            }
        }
        if let Some([x, y, w, h]) = scene.legend {
            // One row of pixels a band, top (high) to bottom (low).
            let rows = h.max(1.0) as usize;
            for k in 0..rows {
                let f = 1.0 - (k as f64 + 0.5) / rows as f64;
                let c = VIRIDIS[(f * 255.0).round() as usize];
                self.quads.push(Quad {
                    centre: [x + 0.5 * w, y + k as f32 + 0.5],
                    half: [0.5 * w, 0.5],
                    colour: [c[0], c[1], c[2], 255],
                    shape: 1,
                });
            }
        }
        if self.quads.len() > self.capacity {
            self.capacity = self.quads.len().next_power_of_two();
            self.instances = Self::instance_buffer(device, self.capacity);
        }
        queue.write_buffer(&self.instances, 0, bytemuck::cast_slice(&self.quads));
        self.count = self.quads.len() as u32;
        let t = &scene.transform;
        let (w, h) = (size[0].max(1) as f64, size[1].max(1) as f64);
        // px -> ndc: x_ndc = 2 px / w - 1, y_ndc = 1 - 2 py / h; world -> px from the transform.
        let (psx, psy) = (2.0 / w, -2.0 / h);
        let wsx = t.scale * psx;
        let wsy = -t.scale * psy;
        let wox = (t.centre_px[0] - t.centre[0] * t.scale) * psx - 1.0;
        let woy = (t.centre_px[1] + t.centre[1] * t.scale) * psy + 1.0;
        let u = ViewUniform {
            world_scale: [wsx as f32, wsy as f32],
            world_offset: [wox as f32, woy as f32],
            px_scale: [psx as f32, psy as f32],
            px_offset: [-1.0, 1.0],
            min_radius_px: 0.75,
            _pad: [0.0; 3],
        };
        queue.write_buffer(&self.uniform, 0, bytemuck::bytes_of(&u));
    }

    /// Draws what [`Self::prepare`] uploaded.
    pub fn draw(&self, pass: &mut wgpu::RenderPass<'_>) {
        if self.count == 0 {
            return;
        }
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, &self.bind_group, &[]);
        pass.set_vertex_buffer(0, self.instances.slice(..));
        pass.draw(0..6, 0..self.count);
    }
}

/// An RGBA8 image, rows top to bottom.
pub struct Image {
    pub width: u32,
    pub height: u32,
    pub rgba: Vec<u8>,
}

impl Image {
    pub fn pixel(&self, x: u32, y: u32) -> [u8; 4] {
        let i = 4 * (y as usize * self.width as usize + x as usize);
        [self.rgba[i], self.rgba[i + 1], self.rgba[i + 2], self.rgba[i + 3]]
    }

    /// Writes a PNG at the fastest compression (a 1280x720 frame in about 10 ms).
    pub fn write_png(&self, path: &std::path::Path) -> Result<(), String> {
        let fail = |e: &dyn std::fmt::Display| format!("{}: {e}", path.display());
        let file = std::fs::File::create(path).map_err(|e| fail(&e))?;
        let mut enc = png::Encoder::new(std::io::BufWriter::new(file), self.width, self.height);
        enc.set_color(png::ColorType::Rgba);
        enc.set_depth(png::BitDepth::Eight);
        enc.set_compression(png::Compression::Fastest);
        let mut w = enc.write_header().map_err(|e| fail(&e))?;
        w.write_image_data(&self.rgba).map_err(|e| fail(&e))?;
        w.finish().map_err(|e| fail(&e))
    }
}

/// Draws into a texture and reads it back: frames with no window.
pub struct Offscreen {
    device: wgpu::Device,
    queue: wgpu::Queue,
    renderer: Renderer,
    /// The legend's painter, made with the first frame that has labels.
    text: Option<(egui::Context, egui_wgpu::Renderer)>,
    texture: wgpu::Texture,
    readback: wgpu::Buffer,
    size: [u32; 2],
    padded_row: u32,
}

/// The offscreen format: plain RGBA8, so pixels read back are the colours drawn.
pub const OFFSCREEN_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;

impl Offscreen {
    /// On a device (the window's, or a headless one).
    pub fn new(device: &wgpu::Device, queue: &wgpu::Queue, size: [u32; 2]) -> Self {
        let renderer = Renderer::new(device, OFFSCREEN_FORMAT);
        let (texture, readback, padded_row) = Self::targets(device, size);
        Offscreen {
            device: device.clone(),
            queue: queue.clone(),
            renderer,
            text: None,
            texture,
            readback,
            size,
            padded_row,
        }
    }

    fn targets(device: &wgpu::Device, size: [u32; 2]) -> (wgpu::Texture, wgpu::Buffer, u32) {
        let texture = device.create_texture(&wgpu::TextureDescriptor {
            label: Some("offscreen"),
            size: wgpu::Extent3d { width: size[0], height: size[1], depth_or_array_layers: 1 },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: OFFSCREEN_FORMAT,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
            view_formats: &[],
        });
        let padded_row =
            (4 * size[0]).div_ceil(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT) * wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
        let readback = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("readback"),
            size: (padded_row * size[1]) as u64,
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        (texture, readback, padded_row)
    }

    pub fn size(&self) -> [u32; 2] {
        self.size
    }

    /// Changes the frame size.
    pub fn resize(&mut self, size: [u32; 2]) {
        if size != self.size {
            (self.texture, self.readback, self.padded_row) = Self::targets(&self.device, size);
            self.size = size;
        }
    }

    /// Renders `scene` and reads the pixels back.
    pub fn render(&mut self, scene: &Scene<'_>) -> Result<Image, String> {
        let (device, queue) = (&self.device, &self.queue);
        self.renderer.prepare(device, queue, scene, self.size);
        let view = self.texture.create_view(&wgpu::TextureViewDescriptor::default());
        let mut enc = device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("frame") });
        {
            let mut pass = begin_particle_pass(&mut enc, &view);
            self.renderer.draw(&mut pass);
        }
        let mut cmds = Vec::new();
        if let Some(labels) = scene.labels {
            cmds = self.paint_labels(labels, &view, &mut enc);
        }
        let (device, queue) = (&self.device, &self.queue);
        enc.copy_texture_to_buffer(
            self.texture.as_image_copy(),
            wgpu::TexelCopyBufferInfo {
                buffer: &self.readback,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(self.padded_row),
                    rows_per_image: None,
                },
            },
            wgpu::Extent3d { width: self.size[0], height: self.size[1], depth_or_array_layers: 1 },
        );
        cmds.push(enc.finish());
        queue.submit(cmds);
        let slice = self.readback.slice(..);
        let (tx, rx) = std::sync::mpsc::channel();
        slice.map_async(wgpu::MapMode::Read, move |r| {
            let _ = tx.send(r);
        });
        device.poll(wgpu::PollType::wait_indefinitely()).map_err(|e| format!("render: {e}"))?;
        rx.recv().map_err(|e| format!("render: {e}"))?.map_err(|e| format!("render: {e}"))?;
        let row = 4 * self.size[0] as usize;
        let mut rgba = Vec::with_capacity(row * self.size[1] as usize);
        {
            let data = slice.get_mapped_range().map_err(|e| format!("render: {e}"))?;
            for r in data.chunks(self.padded_row as usize) {
                rgba.extend_from_slice(&r[..row]);
            }
        }
        self.readback.unmap();
        Ok(Image { width: self.size[0], height: self.size[1], rgba })
    }

    /// Paints `labels` with egui over `view` (the whole frame, at one point a pixel, the
    /// colour bar where [`legend_rect`] puts it); returns egui's buffer uploads to submit first.
    fn paint_labels(
        &mut self,
        labels: &Labels,
        view: &wgpu::TextureView,
        enc: &mut wgpu::CommandEncoder,
    ) -> Vec<wgpu::CommandBuffer> {
        let (device, queue) = (&self.device, &self.queue);
        let (ctx, egui) = self.text.get_or_insert_with(|| {
            (egui::Context::default(), egui_wgpu::Renderer::new(device, OFFSCREEN_FORMAT, Default::default()))
        });
        let (w, h) = (self.size[0] as f32, self.size[1] as f32);
        let screen = egui::Rect::from_min_size(egui::Pos2::ZERO, egui::vec2(w, h));
        let raw = egui::RawInput { screen_rect: Some(screen), ..Default::default() };
        let out = ctx.run_ui(raw, |ui| {
            labels.paint(ui.painter(), screen, legend_rect([0.0, 0.0, w, h]));
        });
        let jobs = ctx.tessellate(out.shapes, out.pixels_per_point);
        for (id, deltas) in &out.textures_delta.set {
            for delta in deltas {
                egui.update_texture(device, queue, *id, delta);
            }
        }
        let desc =
            egui_wgpu::ScreenDescriptor { size_in_pixels: self.size, pixels_per_point: out.pixels_per_point };
        let cmds = egui.update_buffers(device, queue, enc, &jobs, &desc);
        {
            let mut pass = begin_overlay_pass(enc, view, "legend");
            egui.render(&mut pass, &jobs, &desc);
        }
        for id in &out.textures_delta.free {
            egui.free_texture(id);
        }
        cmds
    }
}
