//! The headless run: steps a solver to the scene's end time, writing series rows and
//! snapshots every output interval, with a progress bar on a terminal and plain progress lines
//! otherwise, and a summary at the end.

use std::io::IsTerminal;
use std::path::PathBuf;
use std::time::Instant;

use anyhow::Result;

use crate::diagnostics::jet::{self, Interpolator};
use crate::output::{JetRow, OutputDir, SeriesRow, Summary};
use crate::scene::Scene;
use crate::sph::{Instability, JetExit, Snapshot, Solver};

/// How to run.
#[derive(Debug, Clone, Default)]
pub struct RunOptions {
    /// Where to write outputs; none: nothing written.
    pub out: Option<PathBuf>,
    /// Show progress on stderr.
    pub progress: bool,
}

/// What a run produced.
#[derive(Debug, Clone)]
pub struct RunReport {
    pub summary: Summary,
    pub instability: Option<Instability>,
    /// Every output interval's row (also in series.csv).
    pub series: Vec<SeriesRow>,
    /// The final state.
    pub last: Snapshot,
}

/// The jet's cross-sections at its stations (one b apart) in a snapshot, for `jet.csv`.
fn jet_rows(scene: &Scene, solver: &Solver, snap: &Snapshot, exit: &JetExit) -> Vec<JetRow> {
    let ip = Interpolator::new(snap, solver.h());
    let dx = scene.resolution.dx;
    let ambient = jet::ambient_speed(scene);
    let reach = 10.0 * exit.width;
    jet::stations(scene, exit)
        .into_iter()
        .filter_map(|s| {
            let sec =
                jet::section_in_current(&ip, exit.centre, exit.direction, s, reach, 0.25 * dx, ambient)?;
            let flux = jet::momentum_flux_particles(snap, dx, exit.centre, exit.direction, s, reach, ambient);
            Some(JetRow {
                t: solver.time(),
                section: sec,
                momentum_flux: flux.unwrap_or(f64::NAN),
                jet_velocity: solver.jet_velocity().unwrap_or(f64::NAN),
                jet_position: solver.jet_position().unwrap_or(f64::NAN),
            })
        })
        .collect()
}

/// The output interval: the scene's, or t_end / 20.
pub fn output_interval(scene: &Scene) -> f64 {
    if scene.output.every > 0.0 { scene.output.every } else { scene.time.t_end / 20.0 }
}

/// Runs `scene` to its `time.t_end` on the current rayon pool.
pub fn run(scene: &Scene, opts: &RunOptions) -> Result<RunReport> {
    run_observed(scene, opts, f64::INFINITY, &mut |_| Ok(()))
}

/// [`run`], calling `observe` at t = 0 and after the first step at or past every multiple of
/// `observe_every` (s) (offscreen frames). The steps are the same as [`run`]'s: observing does not
/// shorten any step.
pub fn run_observed(
    scene: &Scene,
    opts: &RunOptions,
    observe_every: f64,
    observe: &mut dyn FnMut(&Solver) -> Result<()>,
) -> Result<RunReport> {
    let mut out = match &opts.out {
        Some(dir) => Some(OutputDir::create(dir, scene.output.snapshots)?),
        None => None,
    };
    let start = Instant::now();
    let mut solver = Solver::new(scene);
    let t_end = scene.time.t_end;
    let every = output_interval(scene);
    let mass_initial = solver.totals().mass;
    let mut series = Vec::new();
    let emit = |solver: &Solver, out: &mut Option<OutputDir>, series: &mut Vec<SeriesRow>| -> Result<()> {
        let tot = solver.totals();
        let row = SeriesRow {
            t: solver.time(),
            dt: solver.dt(),
            steps: solver.steps(),
            n_fluid: tot.n_fluid,
            kinetic_energy: tot.kinetic_energy,
            mass_in: solver.mass_in(),
            mass_out: solver.mass_out(),
            max_abs_density_error: tot.max_abs_density_error,
            mass_total: tot.mass,
            c0: solver.c0(),
            max_speed: tot.max_speed,
            created: solver.created(),
            deleted: solver.deleted(),
            mass_jet: solver.mass_jet(),
            jet_velocity: solver.jet_velocity().unwrap_or(f64::NAN),
            jet_position: solver.jet_position().unwrap_or(f64::NAN),
            wall_contacts: solver.wall_contacts(),
        };
        if let Some(o) = out.as_mut() {
            o.write_series_row(&row)?;
            let snap = (o.snapshots_enabled() || solver.jet_exit().is_some()).then(|| solver.snapshot());
            if let Some(snap) = &snap {
                if o.snapshots_enabled() {
                    o.write_snapshot(snap)?;
                }
                if let Some(exit) = solver.jet_exit() {
                    o.write_jet_rows(&jet_rows(scene, solver, snap, &exit))?;
                }
            }
        }
        series.push(row);
        Ok(())
    };
    emit(&solver, &mut out, &mut series)?;
    observe(&solver)?;
    let mut next_observe = observe_every;
    let progress = Progress::new(opts.progress, t_end);
    let mut k = 1u64;
    let mut instability = None;
    while solver.time() < t_end && instability.is_none() {
        let t_next = (k as f64 * every).min(t_end);
        while solver.time() < t_next {
            if let Err(e) = solver.step(t_next) {
                instability = Some(e);
                break;
            }
            if solver.time() >= next_observe {
                observe(&solver)?;
                while next_observe <= solver.time() {
                    next_observe += observe_every;
                }
            }
        }
        if solver.time() >= t_next || instability.is_some() {
            emit(&solver, &mut out, &mut series)?;
            k += 1;
        }
        for note in solver.take_notes() {
            progress.note(&note);
        }
        progress.update(solver.time(), solver.steps());
    }
    progress.finish();
    let wall = start.elapsed().as_secs_f64();
    let tot = solver.totals();
    let work = solver.work();
    let res = &scene.resolution;
    let summary = Summary {
        case: scene.name.clone(),
        status: if instability.is_some() { "unstable" } else { "ok" }.into(),
        message: instability.as_ref().map_or_else(|| "completed".into(), |e| e.to_string()),
        sim_time: solver.time(),
        steps: solver.steps(),
        wall_time_s: wall,
        particles_fluid_final: tot.n_fluid,
        particle_updates_per_s: work.particle_updates as f64 / wall.max(1e-9),
        sim_seconds_per_wall_second: solver.time() / wall.max(1e-9),
        mass_initial,
        mass_final: tot.mass,
        mass_in: solver.mass_in(),
        mass_out: solver.mass_out(),
        mass_balance_error: mass_initial + solver.mass_in() - solver.mass_out() - tot.mass,
        wall_contacts: solver.wall_contacts(),
        threads: rayon::current_num_threads(),
        dx: res.dx,
        h_over_dx: res.h_over_dx,
        c0: solver.c0(),
    };
    if let Some(o) = &out {
        o.write_summary(&summary)?;
    }
    Ok(RunReport { summary, instability, series, last: solver.snapshot() })
}

/// Progress display: an indicatif bar on a terminal, plain lines every tenth otherwise.
struct Progress {
    bar: Option<indicatif::ProgressBar>,
    enabled: bool,
    t_end: f64,
    next_line: std::cell::Cell<f64>,
    start: Instant,
}

impl Progress {
    fn new(enabled: bool, t_end: f64) -> Self {
        let bar = (enabled && std::io::stderr().is_terminal()).then(|| {
            let b = indicatif::ProgressBar::new(1000);
            b.set_style(
                indicatif::ProgressStyle::with_template("{bar:40} {msg} [{elapsed_precise}, eta {eta}]")
                    .expect("static template"),
            );
            b
        });
        Progress { bar, enabled, t_end, next_line: 0.1.into(), start: Instant::now() }
    }

    fn update(&self, t: f64, steps: u64) {
        let frac = (t / self.t_end).clamp(0.0, 1.0);
        if let Some(b) = &self.bar {
            b.set_position((frac * 1000.0) as u64);
            b.set_message(format!("t = {t:.4} s, {steps} steps"));
        } else if self.enabled && frac + 1e-12 >= self.next_line.get() {
            eprintln!(
                "progress: {:3.0}%  t = {t:.4} s  steps = {steps}  wall = {:.1} s",
                100.0 * frac,
                self.start.elapsed().as_secs_f64()
            );
            while self.next_line.get() <= frac + 1e-12 {
                self.next_line.set(self.next_line.get() + 0.1);
            }
        }
    }

    /// A one-line note (printed even when quiet: it says the run differs from its scene).
    fn note(&self, line: &str) {
        match &self.bar {
            Some(b) => b.println(format!("note: {line}")),
            None => eprintln!("note: {line}"),
        }
    }

    fn finish(&self) {
        if let Some(b) = &self.bar {
            b.finish_and_clear();
        }
    }
}
