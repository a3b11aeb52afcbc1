//! `jetsph study`: speed against accuracy. Runs a validation scene headless over a sweep (the
//! dx list times each `--vary`), measures each run's wall time, throughput and error against
//! the scene's reference (diagnostics::reference), and writes `study.csv` and two charts.
//! Runs go in parallel (`--jobs`, each on its own thread pool); finished rows are kept, so a
//! stopped study resumes where it was.

pub mod builtin;
pub mod chart;
pub mod plan;
pub mod table;

use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::mpsc;

use anyhow::{Context, Result, anyhow, bail};

use crate::diagnostics::reference::{self, Reference};
use crate::headless::{self, RunOptions};
use crate::scene;
use plan::{PlannedRun, Vary};
use table::Row;

/// Options of `jetsph study`.
#[derive(Debug, Clone, clap::Args)]
pub struct StudyArgs {
    /// A scene with an error measure (taylor-green, poiseuille, open-channel, hydrostatic,
    /// free-jet, tank-bottom-jet, dam-break), built-in or a .toml path. Without --dx and --vary, its built-in sweep where it has one.
    pub scene: String,
    /// Particle spacings to run (m), comma separated; default: the scene's own.
    #[arg(long, value_delimiter = ',', value_name = "LIST")]
    pub dx: Vec<f64>,
    /// A scene field and its values, e.g. --vary resolution.h_over_dx=1.33,1.5 (repeatable:
    /// the study runs every combination).
    #[arg(long = "vary", value_name = "KEY=V1,V2,...")]
    pub vary: Vec<String>,
    /// Folder of study.csv and the charts (rows already there with the same settings are kept
    /// and not run again).
    #[arg(long, value_name = "DIR", default_value = "study")]
    pub out: PathBuf,
    /// Simulated time of every run (s); default: the scene's (or its built-in study's).
    #[arg(long, value_name = "S")]
    pub t_end: Option<f64>,
    /// Runs at once; default: the cores over --threads (threads per run, default 1).
    #[arg(long, value_name = "N")]
    pub jobs: Option<usize>,
    /// The study chart's cost axis: wall time, or the run's CPU time (one thread a run only),
    /// which does not grow when other processes share the cores.
    #[arg(long, value_enum, default_value_t = Cost::Wall)]
    pub cost: Cost,
    /// No progress output.
    #[arg(long, short)]
    pub quiet: bool,
}

/// The cost axis of the study chart.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Cost {
    Wall,
    Cpu,
}

impl Cost {
    fn column(self) -> &'static str {
        match self {
            Cost::Wall => "wall_time_s",
            Cost::Cpu => "cpu_time_s",
        }
    }
    fn label(self) -> &'static str {
        match self {
            Cost::Wall => "wall time of the run (s)",
            Cost::Cpu => "CPU time of the run (s)",
        }
    }
}

/// The measurement columns, in order (the scene's secondary measures follow `error_measure`).
const HEAD: &[&str] = &["status", "error", "error_measure"];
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

/// Runs the study; `threads` is the worker threads of each run.
pub fn run(args: &StudyArgs, threads: usize) -> Result<()> {
    let base = scene::load(&args.scene, &[]).map_err(|e| anyhow!("{e}"))?.scene;
    let Some(reference) = reference::reference(&base.name) else {
        bail!(
            "study: scene `{}` has no error measure to chart; the scenes with one are {}",
            base.name,
            reference::reference_names()
        );
    };
    if args.jobs == Some(0) {
        bail!("--jobs: must be at least 1");
    }
    if args.cost == Cost::Cpu && threads != 1 {
        bail!("--cost cpu: needs one thread a run (--threads 1), got --threads {threads}");
    }
    let (mut dx, mut vary_args, mut t_end) = (args.dx.clone(), args.vary.clone(), args.t_end);
    let mut builtin_note = None;
    if dx.is_empty()
        && vary_args.is_empty()
        && let Some(b) = builtin::builtin_study(&base.name)
    {
        dx = b.dx.to_vec();
        vary_args = b.vary.iter().map(|s| s.to_string()).collect();
        t_end = t_end.or(b.t_end);
        builtin_note = Some(format!(
            "study: the built-in sweep of {}: --dx {dx:?} --vary {}",
            base.name,
            vary_args.join(" --vary ")
        ));
    }
    if let Some(t) = t_end
        && !(t.is_finite() && t > 0.0)
    {
        bail!("--t-end: must be a positive number of seconds (got {t})");
    }
    let vary: Vec<Vary> =
        vary_args.iter().map(|v| Vary::parse(v)).collect::<Result<_, _>>().map_err(|e| anyhow!(e))?;
    let runs = plan::plan(&args.scene, reference, &base, &dx, &vary, t_end).map_err(|e| anyhow!(e))?;
    // Said once the sweep is known to be valid, so that bad input gets exactly one line.
    if let Some(note) = builtin_note.filter(|_| !args.quiet) {
        eprintln!("{note}");
    }

    std::fs::create_dir_all(&args.out).with_context(|| format!("--out {}", args.out.display()))?;
    let path = args.out.join("study.csv");
    let (old_settings, old_measured, mut old_rows) = table::read(&path)?;
    // A run that failed for want of a thread pool or a file is tried again; unstable runs are
    // results (the same settings go unstable again) and are kept.
    old_rows.retain(|r| r.get(table::STATUS).map(String::as_str) != Some("failed"));
    let settings_cols = table::union(&old_settings, &plan::setting_columns(&vary));
    let measured: Vec<String> =
        HEAD.iter().chain(reference.extra).chain(TAIL).map(|s| s.to_string()).collect();
    let header = [settings_cols.clone(), table::union(&measured, &old_measured)].concat();

    // A planned run is done when a kept row has exactly its settings.
    let done: Vec<Option<&Row>> = runs
        .iter()
        .map(|r| old_rows.iter().find(|row| table::same_settings(row, &old_settings, &r.settings)))
        .collect();
    let mut pending: Vec<usize> = (0..runs.len()).filter(|&i| done[i].is_none()).collect();
    // Finest first: the longest runs start early, so the last ones to finish are short.
    pending.sort_by(|&a, &b| runs[a].scene.resolution.dx.total_cmp(&runs[b].scene.resolution.dx));
    if !args.quiet {
        eprintln!(
            "study: {} runs, {} already in {}, {} to run",
            runs.len(),
            runs.len() - pending.len(),
            path.display(),
            pending.len()
        );
    }
    let mut table = table::Table::create(&path, header, &old_rows)?;
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let jobs = args.jobs.unwrap_or((cores / threads).max(1)).min(pending.len()).max(1);

    let mut rows: Vec<Option<Row>> = done.iter().map(|r| r.cloned()).collect();
    let progress = progress_bar(pending.len(), args.quiet);
    let mut failure = None;
    execute(&runs, &pending, jobs, threads, reference, |i, row| {
        let line = format!("{}: {}", describe(&runs[i]), outcome(&row));
        if progress.is_hidden() {
            if !args.quiet {
                eprintln!("study: {line}");
            }
        } else {
            progress.println(line);
        }
        progress.inc(1);
        if let Err(e) = table.append(&row) {
            failure = Some(e);
            return false;
        }
        rows[i] = Some(row);
        true
    });
    progress.finish_and_clear();
    if let Some(e) = failure {
        return Err(e);
    }

    let points: Vec<chart::Point> =
        rows.iter().flatten().filter_map(|r| point(r, &vary, args.cost)).collect();
    let labels = chart::Labels {
        title: format!(
            "{}, t_end = {} s, {} thread{} a run",
            base.name,
            t_end.unwrap_or(base.time.t_end),
            threads,
            if threads == 1 { "" } else { "s" }
        ),
        measure: reference.measure.to_string(),
        cost: args.cost.label().to_string(),
    };
    chart::study_chart(&args.out, &labels, &points)?;
    chart::convergence_chart(&args.out, &labels, &points)?;
    if !args.quiet {
        for &i in &chart::pareto_front(&points) {
            let p = &points[i];
            eprintln!(
                "study: Pareto front: {} dx = {:e} m: error {:.3e} in {:.2} s",
                p.series, p.dx, p.error, p.cost
            );
        }
        eprintln!("study: wrote {} and study.svg/png, convergence.svg/png beside it", path.display());
    }
    Ok(())
}

/// Runs `pending` (indices into `runs`) on `jobs` workers of `threads` threads each, calling
/// `done(i, row)` on this thread as each finishes; `done` returning false stops the study
/// after the runs in flight.
fn execute(
    runs: &[PlannedRun],
    pending: &[usize],
    jobs: usize,
    threads: usize,
    reference: &Reference,
    mut done: impl FnMut(usize, Row) -> bool,
) {
    let next = AtomicUsize::new(0);
    let stop = AtomicBool::new(false);
    let (tx, rx) = mpsc::channel();
    std::thread::scope(|s| {
        for _ in 0..jobs {
            let tx = tx.clone();
            let (next, stop) = (&next, &stop);
            s.spawn(move || {
                let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build();
                loop {
                    let k = next.fetch_add(1, Ordering::Relaxed);
                    if k >= pending.len() || stop.load(Ordering::Relaxed) {
                        break;
                    }
                    let i = pending[k];
                    let row = match &pool {
                        Ok(p) => p.install(|| run_one(&runs[i], reference)),
                        Err(e) => failed_row(&runs[i], &format!("thread pool: {e}")),
                    };
                    if tx.send((i, row)).is_err() {
                        break;
                    }
                }
            });
        }
        drop(tx);
        for (i, row) in rx {
            if !done(i, row) {
                stop.store(true, Ordering::Relaxed);
            }
        }
    });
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

/// One run, headless, and its row.
fn run_one(run: &PlannedRun, reference: &Reference) -> Row {
    let cpu0 = thread_cpu_seconds();
    // A sampled measure's samples, taken as the run passes each sample time (the first step
    // at or past it; observing does not change the steps).
    let mut samples = Vec::new();
    let mut sample_error = None;
    let result = match &reference.sampled {
        None => headless::run(&run.scene, &RunOptions::default()),
        Some(sm) => {
            let every = (sm.window[1] - sm.window[0]) / sm.intervals as f64;
            headless::run_observed(&run.scene, &RunOptions::default(), every, &mut |solver| {
                let t = solver.time();
                if sample_error.is_none() && t >= sm.window[0] - 1e-9 && t < sm.window[1] + 0.5 * every {
                    match (sm.sample)(&run.scene, solver) {
                        Ok(v) => samples.push(v),
                        Err(e) => sample_error = Some(e),
                    }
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
    put("error_measure", reference.measure.to_string());
    let measured = match (&reference.sampled, sample_error) {
        (None, _) => (reference.error)(&run.scene, &report.series, &report.last),
        (Some(_), Some(e)) => Err(e),
        // At least half the window sampled, else the run ended early.
        (Some(sm), None) if samples.len() <= sm.intervals / 2 => Err(format!(
            "{} samples in t = {}-{} s, want {}: t_end too short?",
            samples.len(),
            sm.window[0],
            sm.window[1],
            sm.intervals + 1
        )),
        (Some(sm), None) => (sm.error)(&run.scene, &samples),
    };
    match (&report.instability, measured) {
        (Some(e), _) => {
            put("status", "unstable".into());
            put("error", "NaN".into());
            put("message", e.to_string());
        }
        (None, Err(m)) => {
            put("status", "no-measure".into());
            put("error", "NaN".into());
            put("message", m);
        }
        (None, Ok(m)) => {
            put("status", "ok".into());
            put("error", format!("{:?}", m.error));
            for (k, v) in m.extra {
                put(k, format!("{v:?}"));
            }
        }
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

fn failed_row(run: &PlannedRun, message: &str) -> Row {
    let mut row: Row = run.settings.iter().cloned().collect();
    row.insert("status".into(), "failed".into());
    row.insert("error".into(), "NaN".into());
    row.insert("message".into(), message.to_string());
    row
}

/// The chart point of a row: series named by the varied settings other than dx.
fn point(row: &Row, vary: &[Vary], cost: Cost) -> Option<chart::Point> {
    let num = |k: &str| row.get(k)?.parse::<f64>().ok();
    let series = if vary.is_empty() {
        "scene defaults".to_string()
    } else {
        vary.iter()
            .map(|v| format!("{}={}", short(&v.key), row.get(&v.key).map_or("", String::as_str)))
            .collect::<Vec<_>>()
            .join(", ")
    };
    Some(chart::Point { series, dx: num("dx_m")?, cost: num(cost.column())?, error: num("error")? })
}

/// The last segment of a dotted key (`resolution.h_over_dx` -> `h_over_dx`).
fn short(key: &str) -> &str {
    key.rsplit('.').next().unwrap_or(key)
}

/// `dx=... key=value ...` of a run, for progress lines.
fn describe(run: &PlannedRun) -> String {
    let parts: Vec<String> = run
        .settings
        .iter()
        .skip(1)
        .filter(|(k, v)| !v.is_empty() && k != "t_end")
        .map(|(k, v)| format!("{}={v}", short(k)))
        .collect();
    if parts.is_empty() { "scene defaults".into() } else { parts.join(" ") }
}

fn outcome(row: &Row) -> String {
    let get = |k: &str| row.get(k).map_or("", String::as_str);
    let wall: f64 = get("wall_time_s").parse().unwrap_or(f64::NAN);
    match get("status") {
        "ok" => format!("error {:.3e}, {wall:.1} s wall", get("error").parse::<f64>().unwrap_or(f64::NAN)),
        other => format!("{other}: {}", get("message")),
    }
}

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

#[cfg(test)]
mod tests {
    use super::*;

    /// A sampled measure whose run ends before its window is a `no-measure` row saying why,
    /// not an error from too few samples; the study's fixed box applies (a tenth of the
    /// scene's particles).
    #[test]
    fn sampled_measure_short_of_its_window_says_so() {
        let base = scene::load("free-jet", &[]).unwrap().scene;
        let r = reference::reference("free-jet").unwrap();
        let runs = plan::plan("free-jet", r, &base, &[], &[], Some(0.05)).unwrap();
        assert_eq!(runs[0].scene.domain.x, [0.0, 0.4], "the measure's box");
        let row = run_one(&runs[0], r);
        assert_eq!(row["status"], "no-measure", "{row:?}");
        assert!(row["message"].contains("0 samples in t = 6-8 s"), "{row:?}");
    }
}
