//! The read-outs: the counters beside the controls, and with `JETSPH_READOUT=FILE` the
//! same as one `key=value` line in FILE, which the window's smoke test reads.

use std::time::{Duration, Instant};

use super::Panel;
use crate::app::{Frame, Status};

impl Panel {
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
            "t={:.5} steps={} sim_per_wall={:.4} fps={:.1} particles={} fluid={} field={} status={} jet_velocity={:.4} \
             jet_position={:.4} jet_changes={} ui_ms={:.1} acquire_ms={:.1} draw_ms={:.1} present_ms={:.1}{slider}\n",
            f.stats.t,
            f.stats.steps,
            f.stats.sim_per_wall,
            self.fps,
            f.stats.n_particles,
            f.stats.n_fluid,
            f.field.name(),
            status,
            f.stats.jet_velocity.unwrap_or(0.0),
            f.stats.jet_position.unwrap_or(0.0),
            self.changes_sent,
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

    /// The counters of the newest frame and the window's frame rate.
    pub(super) fn readouts(&self, ui: &mut egui::Ui, frame: Option<&Frame>) {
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
                if let Some((pen, at_boundary)) = self.profile.penetration {
                    let how = if at_boundary { " (reaches the boundary)" } else { "" };
                    row("jet penetration", format!("{pen:.3} m{how}"));
                }
            });
        }
    }
}
