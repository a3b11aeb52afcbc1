//! `jetsph sweep`: any scene over the cartesian product of any scene fields, each run in
//! `DIR/runs/NAME/` with its usual outputs and its row of measures (`row.json`), the rows in
//! `DIR/sweep.csv`, charted in `DIR/sweep.svg/png`. Three ways to run it:
//! - directly, `--jobs` runs at once on this machine (resumable: rows already in sweep.csv
//!   are kept);
//! - `--plan DIR`: writes `DIR/jobs.txt`, one command a run, each runnable on its own (GNU
//!   parallel, a Slurm job array), then `--collect DIR` gathers their rows into sweep.csv and
//!   the chart;
//! - `--only NAME` (one line of jobs.txt): one planned run.
//!
//! The plan itself (scene, fields, values, window) is kept in `DIR/plan.json`, so that collect
//! and every job see the same runs.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, anyhow, bail};
use serde::{Deserialize, Serialize};

use super::plan::{self, PlannedRun, Vary};
use super::table::{self, Row};
use super::{Measure, describe, panels, short};
use crate::diagnostics::jet::MEASURES;
use crate::scene;

/// Options of `jetsph sweep`.
#[derive(Debug, Clone, clap::Args)]
pub struct SweepArgs {
    /// The scene, built-in or a .toml path (not with --collect).
    #[arg(required_unless_present = "collect")]
    pub scene: Option<String>,
    /// A scene field and its values, `KEY=V1,V2,...` or `KEY=FROM:TO:N` (N evenly spaced
    /// values), KEY a dotted field as for --set; repeatable: every combination is run.
    #[arg(long = "vary", value_name = "KEY=VALUES")]
    pub vary: Vec<String>,
    /// A scene field set the same in every run, as for a run's --set (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// Simulated time of every run (s); default: the scene's.
    #[arg(long, value_name = "S")]
    pub t_end: Option<f64>,
    /// The window the jet's measures average over, `T0,T1` (s); default: the last quarter of
    /// each run.
    #[arg(long, value_name = "T0,T1")]
    pub window: Option<String>,
    /// Runs at once; default: the cores over --threads (threads per run, default 1).
    #[arg(long, value_name = "N")]
    pub jobs: Option<usize>,
    /// Folder of sweep.csv, the chart and the runs' folders.
    #[arg(long, value_name = "DIR", default_value = "sweep")]
    pub out: PathBuf,
    /// Write the plan into DIR (DIR/jobs.txt: one command a run) instead of running it.
    #[arg(long, value_name = "DIR", conflicts_with_all = ["collect", "only"])]
    pub plan: Option<PathBuf>,
    /// Gather the finished runs of the plan in DIR into DIR/sweep.csv and the chart.
    #[arg(long, value_name = "DIR", conflicts_with_all = ["scene", "only"])]
    pub collect: Option<PathBuf>,
    /// Run only the planned run NAME into DIR/runs/NAME (a line of jobs.txt).
    #[arg(long, value_name = "NAME")]
    pub only: Option<String>,
    /// No progress output.
    #[arg(long, short)]
    pub quiet: bool,
}

/// What defines a sweep's runs, kept in `DIR/plan.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct Spec {
    /// `plan.json`'s format.
    version: u32,
    /// As given, or a scene file's absolute path.
    scene: String,
    vary: Vec<String>,
    set: Vec<String>,
    t_end: Option<f64>,
    window: Option<[f64; 2]>,
}

const SPEC_VERSION: u32 = 1;

/// A sweep's planned runs with their folder names.
struct Planned {
    spec: Spec,
    vary: Vec<Vary>,
    runs: Vec<PlannedRun>,
    names: Vec<String>,
}

/// Runs `jetsph sweep`; `threads` is the worker threads of each run.
pub fn run(args: &SweepArgs, threads: usize) -> Result<()> {
    if let Some(dir) = &args.collect {
        let spec = read_spec(dir)?;
        let planned = plan_of(spec)?;
        return collect(dir, &planned, args.quiet);
    }
    let scene_arg = args.scene.clone().expect("clap requires a scene without --collect");
    let spec = spec_of(args, &scene_arg)?;
    let planned = plan_of(spec)?;
    if args.jobs == Some(0) {
        bail!("--jobs: must be at least 1");
    }
    if let Some(dir) = &args.plan {
        return write_plan(dir, &planned, args.quiet);
    }
    let dir = &args.out;
    if let Some(name) = &args.only {
        let spec = read_spec(dir)?;
        if spec != planned.spec {
            bail!(
                "--only {name}: {} holds another sweep's plan; give the same fields as its jobs.txt",
                dir.display()
            );
        }
        let Some(i) = planned.names.iter().position(|n| n == name) else {
            bail!("--only {name}: no such run in the plan of {} (see its jobs.txt)", dir.display());
        };
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build()?;
        let row = pool.install(|| run_into(dir, &planned, i))?;
        if !args.quiet {
            eprintln!("sweep: {}: {}", describe(&planned.runs[i]), outcome(&row));
        }
        return Ok(());
    }
    write_spec(dir, &planned.spec)?;
    direct(dir, &planned, args, threads)
}

/// The spec of the command line, checked: at least one field, a window inside the runs.
fn spec_of(args: &SweepArgs, scene_arg: &str) -> Result<Spec> {
    if args.vary.is_empty() {
        bail!("sweep: no --vary: give at least one field to sweep, e.g. --vary jet.velocity=0.5,1.0");
    }
    if let Some(t) = args.t_end
        && !(t.is_finite() && t > 0.0)
    {
        bail!("--t-end: must be a positive number of seconds (got {t})");
    }
    let window = args.window.as_deref().map(parse_window).transpose()?;
    // A scene file is named by its absolute path, so that jobs run from any folder.
    let path = Path::new(scene_arg);
    let scene = if scene_arg.ends_with(".toml") && path.exists() {
        std::fs::canonicalize(path).with_context(|| scene_arg.to_string())?.display().to_string()
    } else {
        scene_arg.to_string()
    };
    Ok(Spec {
        version: SPEC_VERSION,
        scene,
        vary: args.vary.clone(),
        set: args.set.clone(),
        t_end: args.t_end,
        window,
    })
}

fn parse_window(s: &str) -> Result<[f64; 2]> {
    let bad = || anyhow!("--window {s}: expected T0,T1 in seconds with 0 <= T0 < T1");
    let (a, b) = s.split_once(',').ok_or_else(bad)?;
    let (a, b): (f64, f64) = (a.trim().parse().map_err(|_| bad())?, b.trim().parse().map_err(|_| bad())?);
    if !(a.is_finite() && b.is_finite() && a >= 0.0 && a < b) {
        return Err(bad());
    }
    Ok([a, b])
}

/// The planned runs of `spec`, every point loaded and validated (one line naming the field
/// where a value is refused), with unique folder names.
fn plan_of(spec: Spec) -> Result<Planned> {
    let base = scene::load(&spec.scene, &spec.set).map_err(|e| anyhow!("{e}"))?.scene;
    let vary: Vec<Vary> =
        spec.vary.iter().map(|v| Vary::parse(v)).collect::<Result<_, _>>().map_err(|e| anyhow!(e))?;
    if let Some(w) = spec.window {
        let t_end = spec.t_end.unwrap_or(base.time.t_end);
        if w[1] > t_end + 1e-12 {
            bail!("--window {},{}: ends after the runs' t_end = {t_end} s", w[0], w[1]);
        }
    }
    let runs =
        plan::plan(&spec.scene, &base, &spec.set, true, None, &vary, spec.t_end).map_err(|e| anyhow!(e))?;
    let mut names: Vec<String> = Vec::with_capacity(runs.len());
    for r in &runs {
        let mut name = run_name(r);
        if names.contains(&name) {
            name = format!("{name}_{}", names.len());
        }
        names.push(name);
    }
    Ok(Planned { spec, vary, runs, names })
}

/// A run's folder name: its varied settings, `key=value` joined by `_`, with characters other
/// than letters, digits, `.`, `-`, `+`, `=` and `_` replaced by `-`.
fn run_name(run: &PlannedRun) -> String {
    let parts: Vec<String> = run
        .settings
        .iter()
        .filter(|(k, _)| !matches!(k.as_str(), "scene" | "set" | "t_end"))
        .map(|(k, v)| format!("{}={v}", short(k)))
        .collect();
    parts
        .join("_")
        .chars()
        .map(|c| if c.is_ascii_alphanumeric() || ".-+=_".contains(c) { c } else { '-' })
        .collect()
}

fn spec_path(dir: &Path) -> PathBuf {
    dir.join("plan.json")
}

fn write_spec(dir: &Path, spec: &Spec) -> Result<()> {
    std::fs::create_dir_all(dir).with_context(|| format!("--out {}", dir.display()))?;
    let path = spec_path(dir);
    if path.exists() {
        let old = read_spec(dir)?;
        if &old != spec {
            bail!(
                "{}: holds another sweep's plan (scene {}, --vary {}); pick another --out or move it away",
                path.display(),
                old.scene,
                old.vary.join(" --vary ")
            );
        }
        return Ok(());
    }
    let text = serde_json::to_string_pretty(spec)?;
    std::fs::write(&path, text + "\n").with_context(|| format!("{}", path.display()))
}

fn read_spec(dir: &Path) -> Result<Spec> {
    let path = spec_path(dir);
    let text = std::fs::read_to_string(&path)
        .with_context(|| format!("{}: no sweep plan here (write one with --plan)", path.display()))?;
    let spec: Spec =
        serde_json::from_str(&text).map_err(|e| anyhow!("{}: not a sweep plan: {e}", path.display()))?;
    if spec.version != SPEC_VERSION {
        bail!("{}: plan version {}, this jetsph reads version {SPEC_VERSION}", path.display(), spec.version);
    }
    Ok(spec)
}

/// The setting and measurement columns of sweep.csv.
fn columns(planned: &Planned) -> (Vec<String>, Vec<String>) {
    let measure = Measure::Jet { window: planned.spec.window };
    (plan::setting_columns(true, false, &planned.vary), measure.columns())
}

/// Runs planned run i into `dir/runs/NAME` and writes its row there (`row.json`).
fn run_into(dir: &Path, planned: &Planned, i: usize) -> Result<Row> {
    let out = dir.join("runs").join(&planned.names[i]);
    let measure = Measure::Jet { window: planned.spec.window };
    let row = super::run_one(&planned.runs[i], &measure, Some(&out));
    if out.is_dir() {
        let path = out.join("row.json");
        std::fs::write(&path, serde_json::to_string_pretty(&row)? + "\n")
            .with_context(|| format!("{}", path.display()))?;
    }
    Ok(row)
}

/// Runs the pending runs here, `--jobs` at once, appending each row to sweep.csv as it
/// finishes, then draws the chart.
fn direct(dir: &Path, planned: &Planned, args: &SweepArgs, threads: usize) -> Result<()> {
    let path = dir.join("sweep.csv");
    let (settings, measured) = columns(planned);
    let mut resumed = table::resume(&path, &planned.runs, &settings, &measured)?;
    let pending = resumed.pending.clone();
    if !args.quiet {
        eprintln!(
            "sweep: {} runs, {} already in {}, {} to run",
            planned.runs.len(),
            planned.runs.len() - pending.len(),
            path.display(),
            pending.len()
        );
    }
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let jobs = args.jobs.unwrap_or((cores / threads).max(1)).min(pending.len()).max(1);
    let work = |i: usize| {
        run_into(dir, planned, i).unwrap_or_else(|e| super::failed_row(&planned.runs[i], &format!("{e:#}")))
    };
    super::run_pending("sweep", &planned.runs, &mut resumed, jobs, threads, args.quiet, work, outcome)?;
    // Rewritten in the plan's order (rows were appended as runs finished).
    let in_order: Vec<Row> = resumed.rows.iter().flatten().cloned().collect();
    table::Table::create(&path, resumed.table.header().to_vec(), &in_order)?;
    finish(dir, planned, &resumed.rows, args.quiet)
}

/// The chart of the rows, and where the outputs are.
fn finish(dir: &Path, planned: &Planned, rows: &[Option<Row>], quiet: bool) -> Result<()> {
    let rows: Vec<&Row> = rows.iter().flatten().collect();
    let title = format!(
        "{}, t_end = {} s, {} of {} runs measured{}",
        planned.runs[0].scene.name,
        planned.spec.t_end.unwrap_or(planned.runs[0].scene.time.t_end),
        rows.iter().filter(|r| r.get("status").map(String::as_str) == Some("ok")).count(),
        planned.runs.len(),
        if planned.spec.set.is_empty() {
            String::new()
        } else {
            format!("; --set {}", planned.spec.set.join(" "))
        },
    );
    panels::sweep_chart(dir, &title, &planned.vary, &rows)?;
    if !quiet {
        eprintln!("sweep: wrote {} and sweep.svg/png beside it", dir.join("sweep.csv").display());
    }
    Ok(())
}

/// Writes `dir/plan.json` and `dir/jobs.txt`: one shell command a planned run, each running
/// it on its own into `dir/runs/NAME` with one thread.
fn write_plan(dir: &Path, planned: &Planned, quiet: bool) -> Result<()> {
    write_spec(dir, &planned.spec)?;
    let dir_abs = std::fs::canonicalize(dir).with_context(|| format!("--plan {}", dir.display()))?;
    let exe = std::env::current_exe().context("the jetsph executable's path")?;
    let spec = &planned.spec;
    let mut common = vec![quote(&exe.display().to_string()), "sweep --threads 1".into(), quote(&spec.scene)];
    for v in &spec.vary {
        common.push(format!("--vary {}", quote(v)));
    }
    for s in &spec.set {
        common.push(format!("--set {}", quote(s)));
    }
    if let Some(t) = spec.t_end {
        common.push(format!("--t-end {t:?}"));
    }
    if let Some([a, b]) = spec.window {
        common.push(format!("--window {a:?},{b:?}"));
    }
    common.push(format!("--out {}", quote(&dir_abs.display().to_string())));
    let common = common.join(" ");
    let lines: Vec<String> =
        planned.names.iter().map(|n| format!("{common} --only {} -q\n", quote(n))).collect();
    let path = dir.join("jobs.txt");
    std::fs::write(&path, lines.concat()).with_context(|| format!("{}", path.display()))?;
    if !quiet {
        eprintln!(
            "sweep: wrote {} runs to {} (one command a line); then: jetsph sweep --collect {}",
            lines.len(),
            path.display(),
            dir.display()
        );
    }
    Ok(())
}

/// `s` in single quotes for a POSIX shell.
fn quote(s: &str) -> String {
    if s.chars().all(|c| c.is_ascii_alphanumeric() || "/._-+=:,".contains(c)) {
        s.to_string()
    } else {
        format!("'{}'", s.replace('\'', "'\\''"))
    }
}

/// Gathers the rows of the runs finished under `dir/runs` into `dir/sweep.csv` (rewritten)
/// and the chart, saying which planned runs have no row yet.
fn collect(dir: &Path, planned: &Planned, quiet: bool) -> Result<()> {
    let (settings, measured) = columns(planned);
    let mut rows: Vec<Option<Row>> = Vec::with_capacity(planned.runs.len());
    let mut missing = Vec::new();
    for name in &planned.names {
        let path = dir.join("runs").join(name).join("row.json");
        match std::fs::read_to_string(&path) {
            Ok(text) => {
                let row: Row = serde_json::from_str(&text)
                    .map_err(|e| anyhow!("{}: not a run's row: {e}", path.display()))?;
                rows.push(Some(row));
            }
            Err(_) => {
                missing.push(name.clone());
                rows.push(None);
            }
        }
    }
    let path = dir.join("sweep.csv");
    let header = [settings, measured].concat();
    let found: Vec<Row> = rows.iter().flatten().cloned().collect();
    table::Table::create(&path, header, &found)?;
    if !quiet {
        eprintln!("sweep: collected {} of {} runs into {}", found.len(), planned.runs.len(), path.display());
        if !missing.is_empty() {
            eprintln!("sweep: not finished yet: {}", missing.join(", "));
        }
    }
    if found.is_empty() {
        bail!("{}: no finished run to collect yet", dir.join("runs").display());
    }
    finish(dir, planned, &rows, quiet)
}

fn outcome(row: &Row) -> String {
    let get = |k: &str| row.get(k).map_or("", String::as_str);
    let wall: f64 = get("wall_time_s").parse().unwrap_or(f64::NAN);
    match get("status") {
        "ok" => {
            let pen: f64 = get(MEASURES[0].column).parse().unwrap_or(f64::NAN);
            format!("penetration {pen:.3} m, {wall:.1} s wall")
        }
        other => format!("{other}: {}", get("message")),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_and_quotes_are_shell_safe() {
        let spec = Spec {
            version: SPEC_VERSION,
            scene: "tank-bottom-jet".into(),
            vary: vec!["jet.velocity=0.5,1.0".into(), "fluid.gravity=[0.0,-9.81],[0.0,-4.9]".into()],
            set: vec![],
            t_end: Some(0.1),
            window: None,
        };
        let p = plan_of(spec).unwrap();
        assert_eq!(p.names.len(), 4);
        assert_eq!(p.names[1], "velocity=0.5_gravity=-0.0--4.9-");
        assert_eq!(quote("a b'c"), "'a b'\\''c'");
        assert_eq!(quote("jet.velocity=0.5,1.0"), "jet.velocity=0.5,1.0");
    }
}
