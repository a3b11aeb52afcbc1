//! The legend's words: the field's name and unit over the colour bar, its range beside it, the
//! scene and time at the top left, and what the arrows and the marks mean at the bottom left.
//! Painted with egui, by the window over its particle view and by the offscreen frames over
//! theirs (gpu.rs), so a frame in a slide says what the window says.

use egui::{Align2, Color32, FontId, Painter, Pos2, Rect};

use super::arrows::ArrowField;
use super::field::Field;
use crate::sph::{Kind, Snapshot};

/// What the legend says.
#[derive(Debug, Clone, PartialEq)]
pub struct Labels {
    /// The field's name with its unit, e.g. "speed (m/s)".
    pub title: String,
    /// The colour range (low, high).
    pub range: (f64, f64),
    /// e.g. "tank-bottom-jet  t = 1.200 s".
    pub heading: String,
    /// The arrows' scale line, where arrows are drawn.
    pub arrows: Option<String>,
    /// Marked fluid particles shown (0: no line).
    pub marked: usize,
}

impl Labels {
    /// The labels of snapshot `s` of scene `name`, coloured by `field` over `range`, with
    /// `arrows` drawn over it (or none).
    pub fn of(
        s: &Snapshot,
        name: &str,
        field: Field,
        range: (f64, f64),
        arrows: Option<&ArrowField>,
    ) -> Self {
        let title = if field.unit().is_empty() {
            field.name().to_string()
        } else {
            format!("{} ({})", field.name(), field.unit())
        };
        Labels {
            title,
            range,
            heading: format!("{name}  t = {:.3} s", s.t),
            arrows: arrows.map(|a| Labels::arrow_line(a.speed)),
            marked: (0..s.len()).filter(|&i| s.marked(i) && s.kind[i] == Kind::Fluid).count(),
        }
    }

    /// The arrows' line for an arrow field drawn full length at `speed` (m/s).
    pub fn arrow_line(speed: f64) -> String {
        format!("arrows: full length {} m/s, length ~ sqrt(speed)", number(speed))
    }

    /// The bottom line: the arrows' scale and the marks, where there are any.
    pub fn bottom_line(&self) -> Option<String> {
        let marks = (self.marked > 0).then(|| format!("white: marked water ({} particles)", self.marked));
        let parts: Vec<String> = self.arrows.iter().cloned().chain(marks).collect();
        (!parts.is_empty()).then(|| parts.join("   "))
    }

    /// Paints the labels: `view` is the particle view and `bar` the colour bar
    /// ([`super::gpu::legend_rect`]), both in points.
    pub fn paint(&self, painter: &Painter, view: Rect, bar: [f32; 4]) {
        let [lx, ly, lw, lh] = bar;
        let (lo, hi) = self.range;
        let font = FontId::monospace(12.0);
        let x = lx + lw + 4.0;
        for (y, v) in [(ly, hi), (ly + 0.5 * lh, 0.5 * (lo + hi)), (ly + lh, lo)] {
            painter.text(Pos2::new(x, y), Align2::LEFT_CENTER, number(v), font.clone(), Color32::LIGHT_GRAY);
        }
        painter.text(
            Pos2::new(lx + lw, ly - 10.0),
            Align2::CENTER_BOTTOM,
            &self.title,
            FontId::proportional(13.0),
            Color32::LIGHT_GRAY,
        );
        painter.text(
            view.left_top() + egui::vec2(8.0, 6.0),
            Align2::LEFT_TOP,
            &self.heading,
            FontId::proportional(14.0),
            Color32::LIGHT_GRAY,
        );
        if let Some(line) = self.bottom_line() {
            painter.text(
                view.left_bottom() + egui::vec2(8.0, -6.0),
                Align2::LEFT_BOTTOM,
                line,
                FontId::proportional(13.0),
                Color32::LIGHT_GRAY,
            );
        }
    }
}

/// A legend number: three decimals, scientific when very small or large.
pub fn number(v: f64) -> String {
    if v == 0.0 || (1e-2..1e4).contains(&v.abs()) { format!("{v:.3}") } else { format!("{v:.2e}") }
}
