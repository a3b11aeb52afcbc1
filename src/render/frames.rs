//! Offscreen PNG frames of snapshots: `--frames DIR` and the window's screenshot key.

use std::path::{Path, PathBuf};

use super::arrows::{ArrowField, ArrowStyle};
use super::field::{self, Field};
use super::gpu::{Gpu, Image, Offscreen, Scene, legend_rect};
use super::legend::Labels;
use super::view::View;
use crate::sph::Snapshot;

/// How frames look.
#[derive(Debug, Clone)]
pub struct Style {
    /// The scene's name, for the legend's heading.
    pub name: String,
    pub field: Field,
    /// Fixed colour range; None: automatic per frame.
    pub range: Option<(f64, f64)>,
    /// Disc radius (m), half the particle spacing.
    pub radius: f64,
    /// Smoothing length (m), for vorticity and the arrows' interpolation.
    pub h: f64,
    /// Velocity arrows over the particles; None: none.
    pub arrows: Option<ArrowStyle>,
}

/// Renders one snapshot to an image with the whole domain in view (the view fitted to the
/// bounds of `view_of`'s particles, or given).
pub fn render(
    off: &mut Offscreen,
    s: &Snapshot,
    values: &[f32],
    style: &Style,
    view: &View,
) -> Result<Image, String> {
    let size = off.size();
    let range = style.range.unwrap_or_else(|| field::auto_range(style.field, &s.kind, values));
    let rect = [0.0, 0.0, size[0] as f32, size[1] as f32];
    // Leave the right-hand strip to the legend.
    let fit = [0.0, 0.0, size[0] as f32 - 90.0, size[1] as f32];
    let transform = view.transform(fit);
    let arrows = style.arrows.map(|a| ArrowField::sample(s, style.h, 2.0 * style.radius, &transform, fit, a));
    let labels = Labels::of(s, &style.name, style.field, range, arrows.as_ref());
    off.render(&Scene {
        snapshot: s,
        values,
        range,
        transform,
        radius: style.radius,
        legend: Some(legend_rect(rect)),
        arrows: arrows.as_ref(),
        labels: Some(&labels),
    })
}

/// The bounding box of every particle of `s` (walls and buffers included).
pub fn bounds(s: &Snapshot) -> ([f64; 2], [f64; 2]) {
    let b = |v: &[f64]| v.iter().fold([f64::INFINITY, f64::NEG_INFINITY], |[a, b], &x| [a.min(x), b.max(x)]);
    if s.is_empty() { ([0.0, 1.0], [0.0, 1.0]) } else { (b(&s.x), b(&s.y)) }
}

/// Writes numbered PNG frames `frame-00000.png`, ... into a directory.
pub struct FrameWriter {
    gpu: Gpu,
    off: Offscreen,
    dir: PathBuf,
    style: Style,
    view: Option<View>,
    next: usize,
}

impl FrameWriter {
    /// Opens a headless device and creates `dir`.
    pub fn new(dir: &Path, size: [u32; 2], style: Style) -> Result<Self, String> {
        std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
        let gpu = Gpu::headless()?;
        let off = Offscreen::new(&gpu.device, &gpu.queue, size);
        Ok(FrameWriter { gpu, off, dir: dir.to_path_buf(), style, view: None, next: 0 })
    }

    /// The adapter in use.
    pub fn adapter(&self) -> String {
        self.gpu.describe()
    }

    /// Renders and writes the next frame; returns its path.
    pub fn write(&mut self, s: &Snapshot) -> Result<PathBuf, String> {
        let view = *self.view.get_or_insert_with(|| View::new(bounds(s)));
        let values = field::values(s, self.style.field, self.style.h);
        let img = render(&mut self.off, s, &values, &self.style, &view)?;
        let path = self.dir.join(format!("frame-{:05}.png", self.next));
        img.write_png(&path)?;
        self.next += 1;
        Ok(path)
    }

    pub fn written(&self) -> usize {
        self.next
    }
}
