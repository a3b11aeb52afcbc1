//! Sweeps: a scene run headless over the cartesian product of scene fields, one row of
//! measures per run in a CSV table, charted. One engine serves two commands:
//! - `jetsph study` (study.rs): a validation scene over spacings and fields, its measure the
//!   error against the scene's reference (diagnostics::reference), charted against cost;
//! - `jetsph sweep` (command.rs): any scene over any fields, its measures the jet's
//!   (diagnostics::jet::JetMeasures) and the mass books, each run in its own folder with its
//!   usual outputs, charted against each varied field; also as a plan of one command a run for
//!   a cluster, whose results are collected afterwards.
//!
//! Runs go in parallel (each on its own thread pool); finished rows are kept, so a stopped
//! sweep resumes where it was.

pub mod builtin;
pub mod chart;
pub mod command;
pub mod panels;
pub mod plan;
pub mod study;
pub mod table;

use std::path::Path;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::mpsc;

use crate::diagnostics::jet::{JetMeasures, MEASURES};
use crate::diagnostics::reference::Reference;
use crate::headless::{self, RunOptions};
use plan::PlannedRun;
use table::Row;

/// What a sweep measures in each run.
#[derive(Debug, Clone, Copy)]
pub enum Measure {
    /// The error against the scene's reference (a study).
    Reference(&'static Reference),
    /// The jet's measures over `[t0, t1]` (s), or over the last quarter of the run.
    Jet { window: Option<[f64; 2]> },
}

/// A study's first measurement columns (the reference's secondary measures follow).
const STUDY_HEAD: &[&str] = &["status", "error", "error_measure"];
/// A jet sweep's mass books, after the jet's measures.
const BOOKS: &[&str] = &["mass_in_kg_per_m", "mass_out_kg_per_m", "mass_balance_error", "fluid_count_ratio"];
/// Every run's cost and run columns, last.
const TAIL: &[&str] = &[
    "wall_time_s",
    "cpu_time_s",
    "particle_updates_per_s",
    "sim_seconds_per_wall_second",
    "steps",
    "particles",
    "dx_m",
    "threads",
    "message",
];

impl Measure {
    /// The measurement columns, `status` first.
    pub fn columns(&self) -> Vec<String> {
        let cols: Vec<&str> = match self {
            Measure::Reference(r) => STUDY_HEAD.iter().chain(r.extra).chain(TAIL).copied().collect(),
            Measure::Jet { .. } => std::iter::once("status")
                .chain(MEASURES.iter().map(|m| m.column))
                .chain(BOOKS.iter().copied())
                .chain(TAIL.iter().copied())
                .collect(),
        };
        cols.into_iter().map(str::to_string).collect()
    }

    /// The sampling window and interval of a run to `t_end`, where the measure samples states.
    fn window(&self, t_end: f64) -> Option<([f64; 2], usize)> {
        match self {
            Measure::Reference(r) => r.sampled.map(|s| (s.window, s.intervals)),
            Measure::Jet { window } => Some((window.unwrap_or([0.75 * t_end, t_end]), 20)),
        }
    }
}

/// Runs `n` jobs (`work(k)`, k < n) on `jobs` workers of `threads` threads each, calling
/// `done(k, row)` on this thread as each finishes; `done` returning false stops the sweep
/// after the runs in flight.
fn execute(
    n: usize,
    jobs: usize,
    threads: usize,
    work: impl Fn(usize) -> Row + Sync,
    failed: impl Fn(usize, &str) -> Row + Sync,
    mut done: impl FnMut(usize, Row) -> bool,
) {
    let next = AtomicUsize::new(0);
    let stop = AtomicBool::new(false);
    let (tx, rx) = mpsc::channel();
    std::thread::scope(|s| {
        for _ in 0..jobs {
            let tx = tx.clone();
            let (next, stop, work, failed) = (&next, &stop, &work, &failed);
            s.spawn(move || {
                let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build();
                loop {
                    let k = next.fetch_add(1, Ordering::Relaxed);
                    if k >= n || stop.load(Ordering::Relaxed) {
                        break;
                    }
                    let row = match &pool {
                        Ok(p) => p.install(|| work(k)),
                        Err(e) => failed(k, &format!("thread pool: {e}")),
                    };
                    if tx.send((k, row)).is_err() {
                        break;
                    }
                }
            });
        }
        drop(tx);
        for (k, row) in rx {
            if !done(k, row) {
                stop.store(true, Ordering::Relaxed);
            }
        }
    });
}

/// Runs the pending runs of `resumed` (`work(i)`, i a planned run's index), `jobs` at once
/// on `threads` threads each, recording each row in the table as it finishes and saying
/// `who: settings: outcome(row)` (a progress bar on a terminal). Stops at the first row that
/// cannot be written.
#[allow(clippy::too_many_arguments)]
pub fn run_pending(
    who: &str,
    runs: &[PlannedRun],
    resumed: &mut table::Resumed,
    jobs: usize,
    threads: usize,
    quiet: bool,
    work: impl Fn(usize) -> Row + Sync,
    outcome: fn(&Row) -> String,
) -> anyhow::Result<()> {
    let pending = resumed.pending.clone();
    let progress = progress_bar(pending.len(), quiet);
    let mut failure = None;
    execute(
        pending.len(),
        jobs,
        threads,
        |k| work(pending[k]),
        |k, m| failed_row(&runs[pending[k]], m),
        |k, row| {
            let i = pending[k];
            let line = format!("{}: {}", describe(&runs[i]), outcome(&row));
            if progress.is_hidden() {
                if !quiet {
                    eprintln!("{who}: {line}");
                }
            } else {
                progress.println(line);
            }
            progress.inc(1);
            if let Err(e) = resumed.record(i, row) {
                failure = Some(e);
                return false;
            }
            true
        },
    );
    progress.finish_and_clear();
    failure.map_or(Ok(()), Err)
}

/// CPU seconds this thread has used (user + system, Linux's /proc, 10 ms ticks); None
/// elsewhere. With one thread a run, the run's CPU time, which unlike its wall time does not
/// grow when other processes share the cores.
fn thread_cpu_seconds() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/thread-self/stat").ok()?;
    // Fields after the command name's closing parenthesis: state is field 3, utime 14, stime 15.
    let rest: Vec<&str> = stat[stat.rfind(')')? + 1..].split_whitespace().collect();
    let ticks: f64 = rest.get(11)?.parse::<f64>().ok()? + rest.get(12)?.parse::<f64>().ok()?;
    Some(ticks / 100.0)
}

/// What a run's sampling gathered.
enum Samples {
    Reference(Vec<Vec<f64>>),
    Jet(Option<JetMeasures>),
}

/// One run, headless (its outputs in `out` where given, replacing an unfinished attempt's),
/// and its row.
pub fn run_one(run: &PlannedRun, measure: &Measure, out: Option<&Path>) -> Row {
    let cpu0 = thread_cpu_seconds();
    let opts = RunOptions { out: out.map(Path::to_path_buf), overwrite: true, ..RunOptions::default() };
    let mut samples = match measure {
        Measure::Reference(_) => Samples::Reference(Vec::new()),
        Measure::Jet { .. } => Samples::Jet(None),
    };
    let mut sample_error = None;
    // Samples are taken as the run passes each sample time (the first step at or past it;
    // observing does not change the steps).
    let result = match measure.window(run.scene.time.t_end) {
        None => headless::run(&run.scene, &opts),
        Some((window, intervals)) => {
            let every = (window[1] - window[0]) / intervals as f64;
            headless::run_observed(&run.scene, &opts, every, &mut |solver| {
                let t = solver.time();
                if sample_error.is_some() || t < window[0] - 1e-9 || t >= window[1] + 0.5 * every {
                    return Ok(());
                }
                match (&mut samples, measure) {
                    (Samples::Reference(v), Measure::Reference(r)) => {
                        match (r.sampled.expect("a sampled measure").sample)(&run.scene, solver) {
                            Ok(s) => v.push(s),
                            Err(e) => sample_error = Some(e),
                        }
                    }
                    (Samples::Jet(j), _) => {
                        if j.is_none() {
                            *j = JetMeasures::new(&run.scene, solver);
                        }
                        if let Some(j) = j {
                            j.add(solver);
                        }
                    }
                    _ => unreachable!("samples follow the measure"),
                }
                Ok(())
            })
        }
    };
    let cpu = match (cpu0, thread_cpu_seconds()) {
        (Some(a), Some(b)) if rayon::current_num_threads() == 1 => format!("{:?}", b - a),
        _ => String::new(),
    };
    let report = match result {
        Ok(r) => r,
        Err(e) => return failed_row(run, &format!("{e:#}")),
    };
    let s = &report.summary;
    let mut row: Row = run.settings.iter().cloned().collect();
    let mut put = |k: &str, v: String| {
        row.insert(k.to_string(), v);
    };
    let measured: Result<Vec<(&str, f64)>, String> = match (measure, samples) {
        (Measure::Reference(r), Samples::Reference(samples)) => {
            put("error_measure", r.measure.to_string());
            reference_error(r, run, &report, &samples, sample_error)
                .map(|m| std::iter::once(("error", m.error)).chain(m.extra).collect())
        }
        (Measure::Jet { .. }, Samples::Jet(None)) => Err(if run.scene.jet.is_none() {
            "the scene has no nozzle: no jet to measure".to_string()
        } else {
            "no state sampled in the window: t_end too short?".to_string()
        }),
        (Measure::Jet { .. }, Samples::Jet(Some(j))) => {
            Ok(MEASURES.iter().map(|m| m.column).zip(j.finish()).collect())
        }
        _ => unreachable!("samples follow the measure"),
    };
    let nan_error = matches!(measure, Measure::Reference(_));
    match (&report.instability, measured) {
        (Some(e), _) => {
            put("status", "unstable".into());
            if nan_error {
                put("error", "NaN".into());
            }
            put("message", e.to_string());
        }
        (None, Err(m)) => {
            put("status", "no-measure".into());
            if nan_error {
                put("error", "NaN".into());
            }
            put("message", m);
        }
        (None, Ok(m)) => {
            put("status", "ok".into());
            for (k, v) in m {
                put(k, format!("{v:?}"));
            }
        }
    }
    if matches!(measure, Measure::Jet { .. }) {
        let n0 = report.series.first().map_or(f64::NAN, |r| r.n_fluid as f64);
        put("mass_in_kg_per_m", format!("{:?}", s.mass_in));
        put("mass_out_kg_per_m", format!("{:?}", s.mass_out));
        put("mass_balance_error", format!("{:?}", s.mass_balance_error));
        put("fluid_count_ratio", format!("{:?}", s.particles_fluid_final as f64 / n0));
    }
    put("wall_time_s", format!("{:?}", s.wall_time_s));
    put("cpu_time_s", cpu);
    put("particle_updates_per_s", format!("{:?}", s.particle_updates_per_s));
    put("sim_seconds_per_wall_second", format!("{:?}", s.sim_seconds_per_wall_second));
    put("steps", s.steps.to_string());
    put("particles", s.particles_fluid_final.to_string());
    put("dx_m", format!("{:?}", s.dx));
    put("threads", s.threads.to_string());
    row
}

/// A study run's error: from its samples where the reference samples, else from its end.
fn reference_error(
    r: &Reference,
    run: &PlannedRun,
    report: &headless::RunReport,
    samples: &[Vec<f64>],
    sample_error: Option<String>,
) -> Result<crate::diagnostics::reference::Measured, String> {
    match (&r.sampled, sample_error) {
        (None, _) => (r.error)(&run.scene, &report.series, &report.last),
        (Some(_), Some(e)) => Err(e),
        // At least half the window sampled, else the run ended early.
        (Some(sm), None) if samples.len() <= sm.intervals / 2 => Err(format!(
            "{} samples in t = {}-{} s, want {}: t_end too short?",
            samples.len(),
            sm.window[0],
            sm.window[1],
            sm.intervals + 1
        )),
        (Some(sm), None) => (sm.error)(&run.scene, samples),
    }
}

/// The row of a run that could not run (no thread pool, no output folder).
pub fn failed_row(run: &PlannedRun, message: &str) -> Row {
    let mut row: Row = run.settings.iter().cloned().collect();
    row.insert("status".into(), "failed".into());
    row.insert("message".into(), message.to_string());
    row
}

/// The last segment of a dotted key (`resolution.h_over_dx` -> `h_over_dx`).
pub fn short(key: &str) -> &str {
    key.rsplit('.').next().unwrap_or(key)
}

/// `dx=... key=value ...` of a run, for progress lines (the scene, its fixed overrides and
/// t_end left out).
pub fn describe(run: &PlannedRun) -> String {
    let parts: Vec<String> = run
        .settings
        .iter()
        .filter(|(k, v)| !v.is_empty() && !matches!(k.as_str(), "scene" | "set" | "t_end"))
        .map(|(k, v)| format!("{}={v}", short(k)))
        .collect();
    if parts.is_empty() { "scene defaults".into() } else { parts.join(" ") }
}

/// A progress bar over `n` runs (hidden when quiet).
fn progress_bar(n: usize, quiet: bool) -> indicatif::ProgressBar {
    if quiet {
        return indicatif::ProgressBar::hidden();
    }
    let bar = indicatif::ProgressBar::new(n as u64);
    bar.set_style(
        indicatif::ProgressStyle::with_template("{bar:40} {pos}/{len} runs [{elapsed_precise}, eta {eta}]")
            .expect("static template"),
    );
    bar
}
