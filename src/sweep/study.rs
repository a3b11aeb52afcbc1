//! `jetsph study`: speed against accuracy. Runs a validation scene headless over a sweep (the
//! dx list times each `--vary`), measures each run's wall time, throughput and error against
//! the scene's reference (diagnostics::reference), and writes `study.csv` and two charts.
//! Runs go in parallel (`--jobs`, each on its own thread pool); finished rows are kept, so a
//! stopped study resumes where it was. The sweep engine (mod.rs) with the reference's error as
//! its measure.

use std::path::PathBuf;

use anyhow::{Result, anyhow, bail};

use super::plan::{self, Spacings, Vary};
use super::table::{self, Row};
use super::{Measure, builtin, chart, short};
use crate::diagnostics::reference;
use crate::scene;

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
    let fixed: Vec<String> = reference.fixed.iter().map(|s| s.to_string()).collect();
    let spacings = Some(Spacings { dx: &dx, resize: reference.resize });
    let runs =
        plan::plan(&args.scene, &base, &fixed, false, spacings, &vary, t_end).map_err(|e| anyhow!(e))?;
    // Said once the sweep is known to be valid, so that bad input gets exactly one line.
    if let Some(note) = builtin_note.filter(|_| !args.quiet) {
        eprintln!("{note}");
    }
    let measure = Measure::Reference(reference);
    let path = args.out.join("study.csv");
    let columns = plan::setting_columns(false, true, &vary);
    let mut resumed = table::resume(&path, &runs, &columns, &measure.columns())?;
    // Finest first: the longest runs start early, so the last ones to finish are short.
    resumed.pending.sort_by(|&a, &b| runs[a].scene.resolution.dx.total_cmp(&runs[b].scene.resolution.dx));
    if !args.quiet {
        eprintln!(
            "study: {} runs, {} already in {}, {} to run",
            runs.len(),
            runs.len() - resumed.pending.len(),
            path.display(),
            resumed.pending.len()
        );
    }
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let pending = resumed.pending.clone();
    let jobs = args.jobs.unwrap_or((cores / threads).max(1)).min(pending.len()).max(1);
    let work = |i: usize| super::run_one(&runs[i], &measure, None);
    super::run_pending("study", &runs, &mut resumed, jobs, threads, args.quiet, work, outcome)?;
    let rows = resumed.rows;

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

fn outcome(row: &Row) -> String {
    let get = |k: &str| row.get(k).map_or("", String::as_str);
    let wall: f64 = get("wall_time_s").parse().unwrap_or(f64::NAN);
    match get("status") {
        "ok" => format!("error {:.3e}, {wall:.1} s wall", get("error").parse::<f64>().unwrap_or(f64::NAN)),
        other => format!("{other}: {}", get("message")),
    }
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
        let fixed: Vec<String> = r.fixed.iter().map(|s| s.to_string()).collect();
        let runs = plan::plan("free-jet", &base, &fixed, false, None, &[], Some(0.05)).unwrap();
        assert_eq!(runs[0].scene.domain.x, [0.0, 0.4], "the measure's box");
        let row = super::super::run_one(&runs[0], &Measure::Reference(r), None);
        assert_eq!(row["status"], "no-measure", "{row:?}");
        assert!(row["message"].contains("0 samples in t = 6-8 s"), "{row:?}");
    }
}
