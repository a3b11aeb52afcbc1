//! The plots under the view: the jet's centreline velocity, half-width and volume flux
//! against the laminar law, and the probes' time series.

use egui_plot::{Legend, Line, LineStyle, Plot, PlotPoints};

use super::Panel;

impl Panel {
    /// The jet's centreline velocity, half-width and volume flux beside the probes' time
    /// series; the probes alone, across the whole strip, in a scene without a nozzle (no jet
    /// axis to plot along).
    pub(super) fn plots(&mut self, ui: &mut egui::Ui) {
        let h = (ui.available_height() - 4.0).max(60.0);
        if self.axis.is_none() {
            self.probe_plot(ui, h);
            return;
        }
        ui.columns(4, |cols| {
            let p = &self.profile;
            let law = if p.effective_nu { "laminar law, nu = alpha h c0 / 8" } else { "laminar law" };
            jet_plot(&mut cols[0], h, "u_max", "centreline u (m/s)", &p.u_max, law, &p.law_u_max);
            jet_plot(&mut cols[1], h, "half_width", "half-width (m)", &p.half_width, law, &p.law_half_width);
            let q = "volume flux Q (m^2/s)";
            jet_plot(&mut cols[2], h, "volume_flux", q, &p.volume_flux, law, &p.law_volume_flux);
            self.probe_plot(&mut cols[3], h);
        });
    }

    /// The probes' speed |u| and tracer against time.
    pub(super) fn probe_plot(&self, ui: &mut egui::Ui, h: f32) {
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
}

/// One measure of the jet along its axis, `sph` beside the laminar `law` (dashed), `h` high.
fn jet_plot(
    ui: &mut egui::Ui,
    h: f32,
    id: &str,
    y_label: &str,
    sph: &[[f64; 2]],
    law_name: &str,
    law: &[[f64; 2]],
) {
    Plot::new(id)
        .height(h)
        .show_background(false)
        .legend(Legend::default())
        .x_axis_label("distance from the nozzle (m)")
        .y_axis_label(y_label)
        .show(ui, |pl| {
            pl.line(Line::new("SPH", PlotPoints::from(sph.to_vec())));
            pl.line(Line::new(law_name, PlotPoints::from(law.to_vec())).style(LineStyle::dashed_loose()));
        });
}
