//! Each validation scene's error against its reference (exact solution or published law),
//! in one place, so that `tests/validation.rs`, `tests/open_boundary.rs` and `jetsph study`
//! compute the same number. A scene is looked up by its `name`; [`REFERENCES`] is the
//! registry (to add a scene: one entry with its measure and, where the geometry must follow
//! dx, its resize rule).

use super::SeriesRow;
use crate::scene::Scene;
use crate::sph::{JetExit, Snapshot, Solver};

/// One run's error, the quantity it measures, and any secondary measures.
#[derive(Debug, Clone, PartialEq)]
pub struct Measured {
    /// The error the study charts (dimensionless, relative).
    pub error: f64,
    /// Secondary measures, (column name, value).
    pub extra: Vec<(&'static str, f64)>,
}

/// A validation scene's error measure.
#[derive(Debug, Clone, Copy)]
pub struct Reference {
    /// The scene's `name`.
    pub scene: &'static str,
    /// What `error` is, for the chart's axis and the CSV's `error_measure` column.
    pub measure: &'static str,
    /// Names of the secondary measures, in [`Measured::extra`] order.
    pub extra: &'static [&'static str],
    /// Overrides every study run of the scene starts from, before its spacing and sweep
    /// (the free jet's small box): part of the measure's definition.
    pub fixed: &'static [&'static str],
    /// Overrides that set the spacing to dx, with whatever geometry must follow it.
    pub resize: fn(&Scene, f64) -> Vec<String>,
    /// The error of a finished run: (scene, series rows, last snapshot).
    pub error: fn(&Scene, &[SeriesRow], &Snapshot) -> Result<Measured, String>,
    /// A measure averaged over states sampled during the run, which the study uses instead of
    /// `error` where present (`error` is then the same measure on the last state alone).
    pub sampled: Option<Sampled>,
}

/// A time-averaged measure: `intervals + 1` samples evenly spaced over `window`.
#[derive(Debug, Clone, Copy)]
pub struct Sampled {
    /// First and last sample time (s).
    pub window: [f64; 2],
    pub intervals: usize,
    /// One sample's values, from the running solver.
    pub sample: fn(&Scene, &Solver) -> Result<Vec<f64>, String>,
    /// The error from the samples taken.
    pub error: fn(&Scene, &[Vec<f64>]) -> Result<Measured, String>,
}

/// The validation scenes with an error measure.
pub const REFERENCES: &[Reference] = &[
    Reference {
        scene: "taylor-green",
        measure: "relative error of the kinetic-energy decay rate vs 16 pi^2 nu / L^2",
        extra: &["decay_rate"],
        fixed: &[],
        resize: dx_only,
        error: taylor_green,
        sampled: None,
    },
    Reference {
        scene: "poiseuille",
        measure: "relative L2 error of u(y) vs the Poiseuille parabola",
        extra: &[],
        fixed: &[],
        resize: poiseuille_resize,
        error: poiseuille,
        sampled: None,
    },
    Reference {
        scene: "open-channel",
        measure: "largest relative mean-depth error |h/H - 1|",
        extra: &["flow_mismatch"],
        fixed: &[],
        resize: dx_only,
        error: open_channel,
        sampled: None,
    },
    Reference {
        scene: "hydrostatic",
        measure: "pressure RMS error / (rho0 g H)",
        extra: &["max_speed_over_sqrt_gh"],
        fixed: &[],
        resize: dx_only,
        error: hydrostatic,
        sampled: None,
    },
    Reference {
        scene: "free-jet",
        measure: "near-field momentum-flux error, mean over 2-6 b of |J/J0 - 1|, t = 6-8 s",
        extra: FREE_JET_FLUX.columns,
        fixed: FREE_JET_BOX,
        resize: dx_only,
        error: free_jet_last,
        sampled: Some(Sampled {
            window: FREE_JET_FLUX.window,
            intervals: 20,
            sample: free_jet_sample,
            error: free_jet_error,
        }),
    },
    Reference {
        scene: "tank-bottom-jet",
        measure: "momentum-flux error of the bed jet, mean over 1-5 b of |J/J0 - 1|, t = 1.4-2.6 s",
        extra: TANK_JET_FLUX.columns,
        fixed: &[],
        resize: dx_only,
        error: tank_jet_last,
        sampled: Some(Sampled {
            window: TANK_JET_FLUX.window,
            intervals: 40,
            sample: tank_jet_sample,
            error: tank_jet_error,
        }),
    },
    Reference {
        scene: "dam-break",
        measure: "largest relative surge-front error vs Martin & Moyce (1952), T = 0.84 to the wall, after a fitted start-up delay",
        extra: &["delay_t", "error_unshifted", "error_vs_mps"],
        fixed: &[],
        resize: dx_only,
        error: dam_break_last,
        sampled: Some(Sampled {
            window: [0.0, 0.36],
            intervals: 144,
            sample: dam_break_sample,
            error: dam_break_error,
        }),
    },
];

/// The free jet's study box: 20 b downstream, 6 b to each side (the near field, a tenth of
/// the scene's particles). Its head leaves the box by t = 4 s at U0 = 0.1 m/s.
pub const FREE_JET_BOX: &[&str] =
    &["domain.x=[0.0,0.4]", "domain.y=[-0.12,0.12]", "fluid.blocks=[{x=[0.0,0.4],y=[-0.12,0.12]}]"];

/// The reference of the scene named `name`.
pub fn reference(name: &str) -> Option<&'static Reference> {
    REFERENCES.iter().find(|r| r.scene == name)
}

/// The scenes with a reference, comma separated, for error messages.
pub fn reference_names() -> String {
    REFERENCES.iter().map(|r| r.scene).collect::<Vec<_>>().join(", ")
}

fn dx_only(_: &Scene, dx: f64) -> Vec<String> {
    vec![format!("resolution.dx={dx:?}")]
}

/// Poiseuille: the periodic length stays 20 dx (validation needs three neighbour ranges,
/// 3 * 2.5 h = 11 dx at h/dx = 1.5), the plates where they are.
pub fn poiseuille_resize(scene: &Scene, dx: f64) -> Vec<String> {
    let (x0, len) = (scene.domain.x[0], 20.0 * dx);
    let y = scene.domain.y;
    vec![
        format!("resolution.dx={dx:?}"),
        format!("domain.x=[{x0:?}, {:?}]", x0 + len),
        format!("fluid.blocks=[{{x=[{x0:?}, {:?}], y=[{:?}, {:?}]}}]", x0 + len, y[0], y[1]),
    ]
}

/// Taylor-Green: |rate / (16 pi^2 nu / L^2) - 1|, the rate fitted to ln KE over the series
/// (KE ~ exp(-4 nu k^2 t), k = 2 pi / L).
fn taylor_green(scene: &Scene, series: &[SeriesRow], _: &Snapshot) -> Result<Measured, String> {
    let nu = scene.fluid.nu.ok_or("taylor-green: the measure needs fluid.nu")?;
    let len = scene.domain.x[1] - scene.domain.x[0];
    let exact = 16.0 * std::f64::consts::PI.powi(2) * nu / (len * len);
    let rate = super::kinetic_energy_decay_rate(series);
    Ok(Measured { error: (rate / exact - 1.0).abs(), extra: vec![("decay_rate", rate)] })
}

/// Poiseuille: relative L2 error of the last snapshot's u(y) against F y (L - y) / (2 nu).
fn poiseuille(scene: &Scene, _: &[SeriesRow], last: &Snapshot) -> Result<Measured, String> {
    let nu = scene.fluid.nu.ok_or("poiseuille: the measure needs fluid.nu")?;
    let width = scene.domain.y[1] - scene.domain.y[0];
    let e = super::poiseuille_error(last, scene.fluid.gravity[0], nu, scene.domain.y[0], width);
    Ok(Measured { error: e, extra: vec![] })
}

/// Hydrostatic: the last snapshot's pressure RMS error over rho0 g H (and max |v| / sqrt(g H)).
fn hydrostatic(scene: &Scene, _: &[SeriesRow], last: &Snapshot) -> Result<Measured, String> {
    let depth = scene.depth();
    let g = scene.g();
    let (p, v) = super::hydrostatic_error(last, scene.fluid.rho0, g, scene.domain.y[0], depth);
    Ok(Measured { error: p, extra: vec![("max_speed_over_sqrt_gh", v)] })
}

/// Open channel: the largest relative error of the mean depth h = N dx^2 / L over all outputs
/// (each fluid particle holds dx^2), and the mismatch of mass in and out over the last
/// flow-through time L / U (see [`channel_flow_mismatch`]).
fn open_channel(scene: &Scene, series: &[SeriesRow], _: &Snapshot) -> Result<Measured, String> {
    let depth = scene.depth();
    let dx = scene.resolution.dx;
    let len = scene.domain.x[1] - scene.domain.x[0];
    let worst = channel_depth_error(series, dx, len, depth);
    let u = scene.inflow.first().ok_or("open-channel: the measure needs an inflow")?.velocity;
    let mismatch = channel_flow_mismatch(series, len / u);
    Ok(Measured { error: worst, extra: vec![("flow_mismatch", mismatch)] })
}

/// Largest |N dx^2 / (L H) - 1| over the rows: the mean depth's drift from H.
pub fn channel_depth_error(series: &[SeriesRow], dx: f64, len: f64, depth: f64) -> f64 {
    series.iter().map(|r| (r.n_fluid as f64 * dx * dx / len / depth - 1.0).abs()).fold(0.0, f64::max)
}

/// |in - out| / in of the mass passed over the last `window` seconds of the series (from the
/// last row at or before t_end - window); NaN when the series is shorter than the window.
pub fn channel_flow_mismatch(series: &[SeriesRow], window: f64) -> f64 {
    let Some(b) = series.last() else { return f64::NAN };
    let Some(a) = series.iter().rev().find(|r| r.t <= b.t - window + 1e-9) else { return f64::NAN };
    let (q_in, q_out) = (b.mass_in - a.mass_in, b.mass_out - a.mass_out);
    (q_in - q_out).abs() / q_in
}

/// A jet scene's momentum-flux measure: J / J0 at stations along the axis (slot widths from
/// the exit) averaged over a window, J the particle-summed momentum flux
/// ([`crate::diagnostics::jet::momentum_flux_particles`], within 5 b of the axis), J0 the
/// nozzle's (U0^2 b for a uniform exit). Where nothing takes momentum from the jet, J keeps J0.
struct JetFlux {
    scene: &'static str,
    stations: &'static [f64],
    columns: &'static [&'static str],
    window: [f64; 2],
}

/// The free jet's near field: past the kernel-wide exit region, before its box's far side.
const FREE_JET_FLUX: JetFlux = JetFlux {
    scene: "free-jet",
    stations: &[2.0, 3.0, 4.0, 5.0, 6.0],
    columns: &["j_2b", "j_3b", "j_4b", "j_5b", "j_6b"],
    window: [6.0, 8.0],
};

/// The bed jet's free part, 1-5 b of its 10 b rise, once the flow under the spreading surface
/// hump has settled (averages over 1.4-2.0 s and 2.0-2.6 s agree within 0.06 J0 at each station).
const TANK_JET_FLUX: JetFlux = JetFlux {
    scene: "tank-bottom-jet",
    stations: &[1.0, 2.0, 3.0, 4.0, 5.0],
    columns: &["j_1b", "j_2b", "j_3b", "j_4b", "j_5b"],
    window: [1.4, 2.6],
};

impl JetFlux {
    /// J / J0 at the stations in one state.
    fn fluxes(&self, scene: &Scene, snap: &Snapshot, exit: &JetExit) -> Result<Vec<f64>, String> {
        let name = self.scene;
        let jet = scene.jet.as_ref().ok_or_else(|| format!("{name}: the measure needs a [jet]"))?;
        let (b, dx) = (exit.width, scene.resolution.dx);
        let j0 = super::jet::nozzle_momentum_flux(jet.profile, jet.velocity, b);
        self.stations
            .iter()
            .map(|&k| {
                super::jet::momentum_flux_particles(
                    snap,
                    dx,
                    exit.centre,
                    exit.direction,
                    k * b,
                    5.0 * b,
                    0.0,
                )
                .map(|j| j / j0)
                .ok_or_else(|| format!("{name}: no jet at {k} b at t = {:.3} s", snap.t))
            })
            .collect()
    }

    fn sample(&self, scene: &Scene, solver: &Solver) -> Result<Vec<f64>, String> {
        let exit = solver.jet_exit().ok_or_else(|| format!("{}: the measure needs a nozzle", self.scene))?;
        self.fluxes(scene, &solver.snapshot(), &exit)
    }

    /// The mean over the stations of |<J / J0> - 1|, <> the average over the samples.
    fn error(&self, samples: &[Vec<f64>]) -> Result<Measured, String> {
        if samples.is_empty() {
            let [t0, t1] = self.window;
            return Err(format!("{}: no samples in t = {t0}-{t1} s (t_end too short?)", self.scene));
        }
        let n = samples.len() as f64;
        let mean: Vec<f64> =
            (0..self.stations.len()).map(|k| samples.iter().map(|s| s[k]).sum::<f64>() / n).collect();
        let error = mean.iter().map(|j| (j - 1.0).abs()).sum::<f64>() / mean.len() as f64;
        Ok(Measured { error, extra: self.columns.iter().copied().zip(mean).collect() })
    }

    /// The same measure on the last snapshot alone (a noisier estimate), for callers without
    /// samples; the exit is the scene's nozzle as the solver places it.
    fn last(&self, scene: &Scene, last: &Snapshot) -> Result<Measured, String> {
        let exit = Solver::new(scene)
            .jet_exit()
            .ok_or_else(|| format!("{}: the measure needs a nozzle", self.scene))?;
        self.error(&[self.fluxes(scene, last, &exit)?])
    }
}

fn free_jet_sample(scene: &Scene, solver: &Solver) -> Result<Vec<f64>, String> {
    FREE_JET_FLUX.sample(scene, solver)
}
fn free_jet_error(_: &Scene, samples: &[Vec<f64>]) -> Result<Measured, String> {
    FREE_JET_FLUX.error(samples)
}
fn free_jet_last(scene: &Scene, _: &[SeriesRow], last: &Snapshot) -> Result<Measured, String> {
    FREE_JET_FLUX.last(scene, last)
}
fn tank_jet_sample(scene: &Scene, solver: &Solver) -> Result<Vec<f64>, String> {
    TANK_JET_FLUX.sample(scene, solver)
}
fn tank_jet_error(_: &Scene, samples: &[Vec<f64>]) -> Result<Measured, String> {
    TANK_JET_FLUX.error(samples)
}
fn tank_jet_last(scene: &Scene, _: &[SeriesRow], last: &Snapshot) -> Result<Measured, String> {
    TANK_JET_FLUX.last(scene, last)
}

/// The dam break's column width a and the time scale sqrt(2 g / a) of Martin & Moyce's T.
fn dam_break_scales(scene: &Scene) -> Result<(f64, f64), String> {
    let block = scene.fluid.blocks.first().ok_or("dam-break: the measure needs the fluid column")?;
    let a = block.x[1] - block.x[0];
    let g = scene.g();
    Ok((a, (2.0 * g / a).sqrt()))
}

/// One sample of the surge front: [T, Z], T = t sqrt(2 g / a), Z its distance from the
/// column's back wall over a.
fn dam_break_sample(scene: &Scene, solver: &Solver) -> Result<Vec<f64>, String> {
    let (a, scale) = dam_break_scales(scene)?;
    let x0 = scene.fluid.blocks[0].x[0];
    let front = super::surge_front(&solver.snapshot(), scene.resolution.dx);
    Ok(vec![solver.time() * scale, (front - x0) / a])
}

/// The front's history against Martin & Moyce's measurements from T = 0.84 (Z = 1.22) to
/// the wall, with the experiment's start-up delay fitted (0-0.6 in T: its column takes time
/// to be released, and inviscid computations run 10-19 % ahead of it at equal T); also the
/// unshifted error and the error against Koshizuka & Oka's MPS computation (no delay).
fn dam_break_error(scene: &Scene, samples: &[Vec<f64>]) -> Result<Measured, String> {
    let (a, _) = dam_break_scales(scene)?;
    let wall = (scene.domain.x[1] - scene.fluid.blocks[0].x[0]) / a;
    let front: Vec<(f64, f64)> = samples.iter().map(|s| (s[0], s[1])).collect();
    let before_wall = |r: Vec<(f64, f64)>| r.into_iter().filter(|p| p.1 < wall).collect::<Vec<_>>();
    let measured: Vec<(f64, f64)> =
        before_wall(super::martin_moyce()).into_iter().filter(|p| p.0 > 0.8).collect();
    let (delay, error) = super::fit_front_delay(&front, &measured, 0.6);
    if !error.is_finite() {
        return Err(
            "dam-break: the run does not reach the front's last measured point (t_end too short?)".into()
        );
    }
    let unshifted = super::front_error(&front, &measured, 0.0);
    let mps = super::front_error(&front, &before_wall(super::koshizuka_oka_mps()), 0.0);
    Ok(Measured {
        error,
        extra: vec![("delay_t", delay), ("error_unshifted", unshifted), ("error_vs_mps", mps)],
    })
}

/// The dam break's measure needs the front's history, not one state.
fn dam_break_last(_: &Scene, _: &[SeriesRow], _: &Snapshot) -> Result<Measured, String> {
    Err("dam-break: the measure needs the front's history (a sampled run)".into())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The free jet's error averages J / J0 over the samples first, then takes |mean - 1|
    /// station by station: a jet swinging +-10 % about J0 has no error, one 10 % short has.
    #[test]
    fn free_jet_error_averages_before_the_deviation() {
        let sc = crate::scene::load("free-jet", &[]).unwrap().scene;
        let swing = [vec![0.9, 1.1, 0.9, 1.1, 0.9], vec![1.1, 0.9, 1.1, 0.9, 1.1]];
        assert!(free_jet_error(&sc, &swing).unwrap().error < 1e-12);
        let short = free_jet_error(&sc, &[vec![0.9; 5], vec![0.9; 5]]).unwrap();
        assert!((short.error - 0.1).abs() < 1e-12, "{short:?}");
        assert_eq!(short.extra[4], ("j_6b", 0.9));
        assert!(free_jet_error(&sc, &[]).is_err());
    }
}
