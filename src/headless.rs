//! The headless run: steps a [`Run`] to the scene's end time, writing its records (series
//! row, snapshot, jet rows) at every output time, with a progress bar on a terminal and plain
//! progress lines otherwise, and a summary at the end.

use std::io::IsTerminal;
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use anyhow::Result;

use crate::diagnostics::SeriesRow;
use crate::output::{self, OutputDir, SavedState, Summary};
use crate::run::Run;
use crate::scene::Scene;
use crate::sph::{Instability, Snapshot, Solver};

/// How to run.
#[derive(Debug, Clone, Default)]
pub struct RunOptions {
    /// Where to write outputs; none: nothing written.
    pub out: Option<PathBuf>,
    /// Replace another run's outputs in `out` (else such a folder is refused).
    pub overwrite: bool,
    /// Show progress on stderr.
    pub progress: bool,
    /// Set (by Ctrl+C or SIGTERM): the run stops after its current step, status `interrupted`.
    pub interrupt: Option<Arc<AtomicBool>>,
    /// With `out`: write the solver's state at each output time as `states/NNNNNN.state`.
    pub save_state: bool,
    /// Boxes [x0, x1, y0, y1] (m) whose fluid is marked before the first step
    /// ([`Solver::mark_fluid_in`]).
    pub marks: Vec<[f64; 4]>,
    /// The backend that steps the run.
    pub backend: crate::backend::Backend,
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
    run_from(scene, opts, None, observe_every, observe)
}

/// [`run`] continuing from `state` (a saved state of `scene`, with any changes a restart may
/// make already applied to the solver): its outputs continue the folder `opts.out` from the
/// state's series row, as the run that saved it would have written them.
pub fn restart(scene: &Scene, opts: &RunOptions, state: SavedState) -> Result<RunReport> {
    run_from(scene, opts, Some(state), f64::INFINITY, &mut |_| Ok(()))
}

fn run_from(
    scene: &Scene,
    opts: &RunOptions,
    state: Option<SavedState>,
    observe_every: f64,
    observe: &mut dyn FnMut(&Solver) -> Result<()>,
) -> Result<RunReport> {
    let mut out = match (&opts.out, &state) {
        (Some(dir), None) => {
            output::claim(dir, opts.overwrite)?;
            Some(OutputDir::create(dir, scene.output.snapshots)?)
        }
        (Some(dir), Some(s)) => Some(OutputDir::resume(dir, s.row, s.solver.time(), scene.output.snapshots)?),
        (None, _) => None,
    };
    let scene_toml = if opts.save_state { toml::to_string(scene)? } else { String::new() };
    let interrupted = || opts.interrupt.as_ref().is_some_and(|f| f.load(Ordering::Relaxed));
    if opts.progress {
        let e = crate::run::Estimate::of(scene);
        let size = if out.is_some() {
            format!(", {:.2e} bytes of snapshots", e.output_bytes)
        } else {
            String::new()
        };
        // A restart has only the rest of the run to go.
        let t_from = state.as_ref().map_or(0.0, |s| s.solver.time());
        let share = ((scene.time.t_end - t_from) / scene.time.t_end).clamp(0.0, 1.0);
        eprintln!(
            "{}: about {:.2e} steps of {:.2e} s to t = {} s{size}",
            scene.name,
            e.steps * share,
            e.dt,
            scene.time.t_end
        );
    }
    let start = Instant::now();
    let (mut run, mass_initial, mut row) = match state {
        None => {
            let run = Run::new(scene.clone());
            let mass = run.solver().totals().mass;
            (run, mass, 0)
        }
        Some(s) => (Run::resumed(scene.clone(), s.solver, s.next_output), s.mass_initial, s.row),
    };
    if let Some(line) = run.use_backend(opts.backend).map_err(anyhow::Error::msg)?
        && opts.progress
    {
        eprintln!("{line}");
    }
    if observe_every.is_finite() {
        run.hand_back_each_step();
    }
    for &[x0, x1, y0, y1] in &opts.marks {
        run.solver_mut().mark_fluid_in([x0, x1], [y0, y1]);
    }
    // Each state recorded is series row `row`, and saved as such.
    let save = |run: &Run, out: Option<&OutputDir>, row: u64| -> Result<()> {
        let Some(o) = out.filter(|_| opts.save_state) else { return Ok(()) };
        o.write_state(row, &run.state(&scene_toml, row, mass_initial))
    };
    // Rates count this run's own steps (a restart's solver carries the earlier ones).
    let (t0, updates0) = (run.solver().time(), run.solver().work().particle_updates);
    let mut series = Vec::new();
    if row == 0 {
        series.push(write_record(&run, out.as_mut())?);
        save(&run, out.as_ref(), row)?;
    } else {
        series.push(SeriesRow::of(run.solver()));
    }
    observe(run.solver())?;
    let mut next_observe = observe_every;
    let progress = Progress::new(opts.progress, scene.time.t_end, (t0, run.solver().steps()));
    let mut instability = None;
    let mut stopped = false;
    // Whether the state reached is recorded (the last step ended at an output time).
    let mut recorded = true;
    while !run.finished() && instability.is_none() {
        if interrupted() {
            // The state reached is recorded as an output of its own, where it is not yet.
            if !recorded {
                row += 1;
                series.push(write_record(&run, out.as_mut())?);
                save(&run, out.as_ref(), row)?;
            }
            stopped = true;
            break;
        }
        let reached = match run.step(f64::INFINITY) {
            Ok(reached) => {
                let t = run.solver().time();
                if t >= next_observe {
                    observe(run.solver())?;
                    while next_observe <= t {
                        next_observe += observe_every;
                    }
                }
                reached
            }
            Err(e) => {
                instability = Some(e);
                true
            }
        };
        recorded = reached;
        if reached {
            row += 1;
            series.push(write_record(&run, out.as_mut())?);
            if instability.is_none() {
                save(&run, out.as_ref(), row)?;
            }
            for note in run.solver_mut().take_notes() {
                progress.note(&note);
            }
            progress.update(run.solver().time(), run.solver().steps());
        }
    }
    progress.finish();
    let solver = run.solver();
    let wall = start.elapsed().as_secs_f64();
    let tot = solver.totals();
    let work = solver.work();
    let res = &scene.resolution;
    let summary = Summary {
        case: scene.name.clone(),
        status: if instability.is_some() {
            "unstable"
        } else if stopped {
            "interrupted"
        } else {
            "ok"
        }
        .into(),
        message: match (&instability, stopped) {
            (Some(e), _) => e.to_string(),
            (None, true) => format!("interrupted at t = {:.4} s", solver.time()),
            (None, false) => "completed".into(),
        },
        sim_time: solver.time(),
        steps: solver.steps(),
        wall_time_s: wall,
        particles_fluid_final: tot.n_fluid,
        particle_updates_per_s: (work.particle_updates - updates0) as f64 / wall.max(1e-9),
        sim_seconds_per_wall_second: (solver.time() - t0) / wall.max(1e-9),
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

/// Records the run's current state and writes it where there is an output folder: the series
/// row, the snapshot (where the folder takes snapshots) and the jet's rows. Returns the row.
pub fn write_record(run: &Run, out: Option<&mut OutputDir>) -> Result<SeriesRow> {
    let snapshots = out.as_ref().map(|o| o.snapshots_enabled());
    let rec = run.record(snapshots.is_some(), snapshots == Some(true));
    if let Some(o) = out {
        o.write_series_row(&rec.series)?;
        if let Some(snap) = &rec.snapshot {
            o.write_snapshot(snap)?;
        }
        if let Some(rows) = &rec.jet {
            o.write_jet_rows(rows)?;
        }
    }
    Ok(rec.series)
}

/// Progress display: an indicatif bar on a terminal, plain lines every tenth otherwise.
struct Progress {
    bar: Option<indicatif::ProgressBar>,
    enabled: bool,
    t_end: f64,
    next_line: std::cell::Cell<f64>,
    start: Instant,
    /// Simulated time and steps at the start (a restart's are not zero).
    from: (f64, u64),
    /// Whether the measured estimate has been said.
    measured: std::cell::Cell<bool>,
}

impl Progress {
    fn new(enabled: bool, t_end: f64, from: (f64, u64)) -> Self {
        let bar = (enabled && std::io::stderr().is_terminal()).then(|| {
            let b = indicatif::ProgressBar::new(1000);
            b.set_style(
                indicatif::ProgressStyle::with_template("{bar:40} {msg} [{elapsed_precise}]")
                    .expect("static template"),
            );
            b
        });
        let next_line = ((from.0 / t_end * 10.0).floor() + 1.0) / 10.0;
        Progress {
            bar,
            enabled,
            t_end,
            next_line: next_line.into(),
            start: Instant::now(),
            from,
            measured: false.into(),
        }
    }

    fn update(&self, t: f64, steps: u64) {
        let frac = (t / self.t_end).clamp(0.0, 1.0);
        let wall = self.start.elapsed().as_secs_f64();
        // The wall time left at the mean rate so far (simulated seconds per wall second).
        let (t0, steps0) = self.from;
        let rate = (t - t0) / wall.max(1e-9);
        let left = if rate > 0.0 { (self.t_end - t).max(0.0) / rate } else { f64::NAN };
        if self.enabled && !self.measured.get() && wall >= 2.0 && t > t0 {
            self.measured.set(true);
            let line = format!(
                "estimate: {:.0} steps/s, {rate:.3} simulated s per wall s measured: about {left:.0} s of wall time to t = {} s",
                (steps - steps0) as f64 / wall,
                self.t_end
            );
            match &self.bar {
                Some(b) => b.println(line),
                None => eprintln!("{line}"),
            }
        }
        if let Some(b) = &self.bar {
            b.set_position((frac * 1000.0) as u64);
            b.set_message(format!("t = {t:.4} s, {steps} steps, {left:.0} s left"));
        } else if self.enabled && frac + 1e-12 >= self.next_line.get() {
            eprintln!(
                "progress: {:3.0}%  t = {t:.4} s  steps = {steps}  wall = {wall:.1} s  left = {left:.0} s",
                100.0 * frac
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
