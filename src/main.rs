//! The `jetsph` command line: runs a scene headless (or, with the `gui` feature, live).

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

use jetsph::headless::{self, RunOptions};
use jetsph::scene;

/// Plane jets into water bodies with weakly compressible delta-SPH.
#[derive(Parser, Debug)]
#[command(version, about, args_conflicts_with_subcommands = true)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
    /// A built-in scene name (see --list-cases) or a path to a scene .toml file.
    case: Option<String>,
    /// Run without a window (headless).
    #[arg(long)]
    no_window: bool,
    /// Override the scene's end time (simulated seconds).
    #[arg(long, value_name = "SECONDS")]
    t_end: Option<f64>,
    /// Write summary.json, series.csv and snapshots into DIR.
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Override any scene field by its dotted path, e.g. --set resolution.dx=0.004.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<String>,
    /// Worker threads (default: all cores).
    #[arg(long, value_name = "N", global = true)]
    threads: Option<usize>,
    /// What steps the solver: cpu (the reference), gpu (wgpu compute; scenes under
    /// time.integrator = "dual"), or auto (the GPU where a hardware adapter exists).
    #[arg(long, value_name = "cpu|gpu|auto", default_value = "cpu", value_parser = parse_backend)]
    backend: jetsph::backend::Backend,
    /// List the built-in scenes and exit.
    #[arg(long)]
    list_cases: bool,
    /// No progress output.
    #[arg(long, short)]
    quiet: bool,
    /// With --out: replace another run's outputs in DIR (only the files jetsph writes).
    #[arg(long)]
    overwrite: bool,
    /// The window: start a built-in jet scene at t = 0, not at its developed state.
    #[arg(long)]
    from_start: bool,
    /// With --out: save the solver's whole state at each output time as DIR/states/NNNNNN.state.
    #[arg(long)]
    save_state: bool,
    /// Continue a headless run from a saved state (DIR/states/NNNNNN.state), into its own
    /// folder DIR unless --out; --set may change jet.velocity, jet.position, time.t_end and
    /// output.* only.
    #[arg(long, value_name = "FILE", conflicts_with = "case")]
    restart: Option<PathBuf>,
    /// Run even where the estimate says the run would take more than 1e8 steps or write more
    /// than 10 GB.
    #[arg(long)]
    force: bool,
    /// With --no-window: write PNG frames of the run into DIR (offscreen rendering).
    #[arg(long, value_name = "DIR")]
    frames: Option<PathBuf>,
    /// Simulated seconds between frames (default 0.05).
    #[arg(long, value_name = "SECONDS", default_value_t = 0.05)]
    frame_every: f64,
    /// Frame (or initial window) size in pixels.
    #[arg(long, value_name = "WxH", default_value = "1280x720", value_parser = parse_size)]
    size: [u32; 2],
    /// The field colouring the fluid: speed, u, v, pressure, vorticity, tracer.
    #[arg(long, value_name = "NAME", default_value = "speed", value_parser = parse_field)]
    field: jetsph::render::field::Field,
    /// A fixed colour range LO,HI (default: automatic).
    #[arg(long, value_name = "LO,HI", value_parser = parse_range)]
    range: Option<(f64, f64)>,
    /// Velocity arrows over the fluid, PIXELS apart (default 28), in frames and in the window.
    /// Their length grows as the square root of the speed, so the slow inflow beside a jet shows.
    #[arg(long, value_name = "PIXELS", num_args = 0..=1, default_missing_value = "28")]
    arrows: Option<f64>,
    /// Mark the fluid inside the box X0,X1,Y0,Y1 (m) at the start (repeatable): it is drawn
    /// white for its life and written to the snapshots' `mark` column.
    #[arg(long, value_name = "X0,X1,Y0,Y1", value_parser = parse_box)]
    mark: Vec<[f64; 4]>,
    /// The speed (m/s) an arrow is drawn full length at (default: the largest speed shown).
    #[arg(long, value_name = "M/S", requires = "arrows")]
    arrow_speed: Option<f64>,
}

/// The arrows `--arrows` and `--arrow-speed` ask for.
fn arrow_style(cli: &Cli) -> Result<Option<jetsph::render::arrows::ArrowStyle>, String> {
    let Some(spacing_px) = cli.arrows else { return Ok(None) };
    if !(spacing_px.is_finite() && (8.0..=400.0).contains(&spacing_px)) {
        return Err(format!("--arrows: {spacing_px} pixels apart; allowed: 8 to 400"));
    }
    if let Some(v) = cli.arrow_speed
        && !(v.is_finite() && v > 0.0)
    {
        return Err(format!("--arrow-speed: {v} m/s; allowed: a positive speed"));
    }
    Ok(Some(jetsph::render::arrows::ArrowStyle { spacing_px, speed: cli.arrow_speed }))
}

fn parse_size(s: &str) -> Result<[u32; 2], String> {
    let bad = || format!("'{s}': expected WIDTHxHEIGHT, e.g. 1280x720 (each 16 to 8192)");
    let (w, h) = s.split_once('x').ok_or_else(bad)?;
    let (w, h): (u32, u32) = (w.parse().map_err(|_| bad())?, h.parse().map_err(|_| bad())?);
    if !(16..=8192).contains(&w) || !(16..=8192).contains(&h) {
        return Err(bad());
    }
    Ok([w, h])
}

fn parse_field(s: &str) -> Result<jetsph::render::field::Field, String> {
    use jetsph::render::field::Field;
    Field::from_name(s)
        .ok_or_else(|| format!("'{s}': expected one of {}", Field::ALL.map(|f| f.name()).join(", ")))
}

fn parse_box(s: &str) -> Result<[f64; 4], String> {
    let bad = || format!("'{s}': expected X0,X1,Y0,Y1 in metres with X0 < X1 and Y0 < Y1");
    let v: Vec<f64> =
        s.split(',').map(|t| t.trim().parse::<f64>()).collect::<Result<_, _>>().map_err(|_| bad())?;
    match v[..] {
        [x0, x1, y0, y1] if v.iter().all(|c| c.is_finite()) && x0 < x1 && y0 < y1 => Ok([x0, x1, y0, y1]),
        _ => Err(bad()),
    }
}

fn parse_range(s: &str) -> Result<(f64, f64), String> {
    let bad = || format!("'{s}': expected LO,HI with LO < HI");
    let (a, b) = s.split_once(',').ok_or_else(bad)?;
    let (a, b): (f64, f64) = (a.trim().parse().map_err(|_| bad())?, b.trim().parse().map_err(|_| bad())?);
    if !a.is_finite() || !b.is_finite() || a >= b {
        return Err(bad());
    }
    Ok((a, b))
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Throughput of the full right-hand side at several particle counts.
    Bench(jetsph::bench::BenchArgs),
    /// Speed against accuracy: a sweep of a validation scene (dx list x --vary values), its
    /// errors and costs in DIR/study.csv, charted in study.svg/png and convergence.svg/png.
    Study(jetsph::sweep::study::StudyArgs),
    /// Any scene over any fields (--vary KEY=V1,V2,... or KEY=FROM:TO:N): each run in
    /// DIR/runs/, the jet's measures and the mass books in DIR/sweep.csv, charted in
    /// DIR/sweep.svg/png; --plan DIR writes one command a run for a cluster, --collect DIR
    /// gathers them.
    Sweep(jetsph::sweep::command::SweepArgs),
}

fn parse_backend(s: &str) -> Result<jetsph::backend::Backend, String> {
    s.parse()
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match run(cli) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(2)
        }
    }
}

fn run(cli: Cli) -> Result<ExitCode, String> {
    if cli.threads == Some(0) {
        return Err("--threads: must be at least 1".into());
    }
    if let Some(Command::Study(args)) = &cli.command {
        // Each run gets its own pool of --threads threads (default 1; the runs go in parallel).
        jetsph::sweep::study::run(args, cli.threads.unwrap_or(1)).map_err(|e| format!("{e:#}"))?;
        return Ok(ExitCode::SUCCESS);
    }
    if let Some(Command::Sweep(args)) = &cli.command {
        jetsph::sweep::command::run(args, cli.threads.unwrap_or(1)).map_err(|e| format!("{e:#}"))?;
        return Ok(ExitCode::SUCCESS);
    }
    if let Some(n) = cli.threads {
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build_global()
            .map_err(|e| format!("--threads: {e}"))?;
    }
    if let Some(Command::Bench(args)) = cli.command {
        jetsph::bench::run(&args).map_err(|e| format!("{e:#}"))?;
        return Ok(ExitCode::SUCCESS);
    }
    if cli.list_cases {
        for (name, description) in scene::builtin_list() {
            println!("{name:<16} {description}");
        }
        return Ok(ExitCode::SUCCESS);
    }
    if let Some(file) = &cli.restart {
        return restart(file, &cli);
    }
    // A state file given as the scene: as --restart.
    if let Some(case) = cli.case.as_deref().filter(|c| c.ends_with(".state")) {
        return restart(std::path::Path::new(case), &cli);
    }
    let case = cli.case.as_deref().unwrap_or(scene::DEFAULT_CASE);
    let mut set = cli.set.clone();
    if let Some(t) = cli.t_end {
        set.push(format!("time.t_end={t:?}"));
    }
    let loaded = scene::load(case, &set).map_err(|e| e.to_string())?;
    for w in scene::warnings(&loaded.scene) {
        eprintln!("warning: {}: {w}", loaded.origin);
    }
    let estimate = jetsph::run::Estimate::of(&loaded.scene);
    let writes = cli.no_window && cli.out.is_some();
    if !cli.force
        && let Some(why) = estimate.refusal(writes)
    {
        return Err(format!("{}: {why}", loaded.origin));
    }
    if cli.frames.is_some() && !cli.no_window {
        return Err("--frames writes offscreen frames of a headless run: add --no-window".into());
    }
    if !cli.frame_every.is_finite() || cli.frame_every <= 0.0 {
        return Err("--frame-every: must be positive".into());
    }
    arrow_style(&cli)?;
    if !cli.no_window {
        return open_window(loaded, &cli);
    }
    if cli.save_state && cli.out.is_none() {
        return Err("--save-state: the states go into the run's folder: add --out DIR".into());
    }
    let opts = RunOptions {
        out: cli.out.clone(),
        overwrite: cli.overwrite,
        progress: !cli.quiet,
        interrupt: Some(interrupt_on_signals()?),
        save_state: cli.save_state,
        marks: cli.mark.clone(),
        backend: cli.backend,
    };
    let report = match &cli.frames {
        None => headless::run(&loaded.scene, &opts).map_err(|e| format!("{e:#}"))?,
        Some(dir) => run_with_frames(&loaded.scene, &opts, dir, &cli)?,
    };
    Ok(report_end(&report, opts.out.as_deref()))
}

/// `--restart FILE`: continues the saved run, headless, into its own folder or `--out`.
fn restart(file: &std::path::Path, cli: &Cli) -> Result<ExitCode, String> {
    if !cli.no_window {
        // The window opens on the state; its sliders change the jet.
        if !cli.set.is_empty() || cli.t_end.is_some() {
            return Err("--restart in the window: --set and --t-end apply to headless restarts (add --no-window); the window's sliders change the jet".into());
        }
        let r = jetsph::restart::prepare(file, &[])?;
        let loaded = scene::Loaded {
            origin: file.display().to_string(),
            toml: r.state.scene_toml.clone(),
            scene: r.scene,
        };
        return open_window(loaded, cli);
    }
    if cli.frames.is_some() {
        return Err("--restart: --frames is not available on a restarted run".into());
    }
    let mut set = cli.set.clone();
    if let Some(t) = cli.t_end {
        set.push(format!("time.t_end={t:?}"));
    }
    let r = jetsph::restart::prepare(file, &set)?;
    let out = match (&cli.out, &r.home) {
        (Some(o), _) => o.clone(),
        (None, Some(h)) => h.clone(),
        (None, None) => {
            return Err(format!(
                "--restart {}: not in a run's states/ folder: add --out DIR",
                file.display()
            ));
        }
    };
    let own = r.home.as_ref().is_some_and(|h| same_folder(h, &out));
    if !own {
        jetsph::output::claim(&out, cli.overwrite).map_err(|e| format!("{e:#}"))?;
    }
    if !cli.quiet {
        for c in &r.changes {
            eprintln!("restart: {c}");
        }
        eprintln!(
            "restart: {} from t = {:.4} s (series row {}) into {}",
            r.scene.name,
            r.state.solver.time(),
            r.state.row,
            out.display()
        );
    }
    let opts = RunOptions {
        out: Some(out),
        overwrite: false,
        progress: !cli.quiet,
        interrupt: Some(interrupt_on_signals()?),
        save_state: cli.save_state,
        marks: cli.mark.clone(),
        backend: cli.backend,
    };
    let report = headless::restart(&r.scene, &opts, r.state).map_err(|e| format!("{e:#}"))?;
    Ok(report_end(&report, opts.out.as_deref()))
}

/// Whether two paths name the same folder.
fn same_folder(a: &std::path::Path, b: &std::path::Path) -> bool {
    match (std::fs::canonicalize(a), std::fs::canonicalize(b)) {
        (Ok(a), Ok(b)) => a == b,
        _ => a == b,
    }
}

/// The run's last line and exit code: 0 done, 1 unstable, 130 interrupted.
fn report_end(report: &headless::RunReport, out: Option<&std::path::Path>) -> ExitCode {
    let s = &report.summary;
    eprintln!(
        "{}: {} at t = {:.4} s after {} steps, {:.1} s wall, {:.3e} particle-updates/s, {:.3} simulated s per wall s",
        s.case,
        s.status,
        s.sim_time,
        s.steps,
        s.wall_time_s,
        s.particle_updates_per_s,
        s.sim_seconds_per_wall_second
    );
    match &report.instability {
        Some(e) => {
            eprintln!("error: {e}");
            ExitCode::from(1)
        }
        None if s.status == "interrupted" => {
            let kept = out.map_or(String::new(), |d| format!("; outputs so far in {}", d.display()));
            eprintln!("interrupted: stopped at t = {:.4} s{kept}", s.sim_time);
            ExitCode::from(130)
        }
        None => ExitCode::SUCCESS,
    }
}

/// A flag that Ctrl+C (SIGINT) or SIGTERM sets, for the headless run to stop after its step and
/// write its summary; a second signal exits at once (code 130).
fn interrupt_on_signals() -> Result<std::sync::Arc<std::sync::atomic::AtomicBool>, String> {
    use std::sync::atomic::{AtomicBool, Ordering};
    let flag = std::sync::Arc::new(AtomicBool::new(false));
    let f = flag.clone();
    ctrlc::set_handler(move || {
        if f.swap(true, Ordering::Relaxed) {
            std::process::exit(130);
        }
    })
    .map_err(|e| format!("installing the Ctrl+C handler: {e}"))?;
    Ok(flag)
}

/// The live window (feature `gui`).
#[cfg(feature = "gui")]
fn open_window(loaded: scene::Loaded, cli: &Cli) -> Result<ExitCode, String> {
    let opts = jetsph::gui::Options {
        size: cli.size,
        field: cli.field,
        range: cli.range,
        threads: cli.threads,
        state: cli
            .restart
            .clone()
            .or_else(|| cli.case.as_ref().filter(|c| c.ends_with(".state")).map(PathBuf::from)),
        from_start: cli.from_start,
        arrows: arrow_style(cli)?,
        marks: cli.mark.clone(),
        backend: cli.backend,
    };
    jetsph::gui::run(loaded, opts)?;
    Ok(ExitCode::SUCCESS)
}

#[cfg(not(feature = "gui"))]
fn open_window(_: scene::Loaded, _: &Cli) -> Result<ExitCode, String> {
    Err("this build has no window (built without the `gui` feature): add --no-window".into())
}

/// A headless run writing offscreen PNG frames every `--frame-every` simulated seconds.
#[cfg(feature = "gui")]
fn run_with_frames(
    scene: &scene::Scene,
    opts: &RunOptions,
    dir: &std::path::Path,
    cli: &Cli,
) -> Result<headless::RunReport, String> {
    use jetsph::render::frames::{FrameWriter, Style};
    let style = Style {
        name: scene.name.clone(),
        field: cli.field,
        range: cli.range,
        radius: 0.5 * scene.resolution.dx,
        h: scene.h(),
        arrows: arrow_style(cli)?,
    };
    let mut writer = FrameWriter::new(dir, cli.size, style)?;
    if !cli.quiet {
        eprintln!("frames: rendering on {} into {}", writer.adapter(), dir.display());
    }
    let report = headless::run_observed(scene, opts, cli.frame_every, &mut |solver| {
        writer.write(&solver.snapshot()).map(|_| ()).map_err(anyhow::Error::msg)
    })
    .map_err(|e| format!("{e:#}"))?;
    if !cli.quiet {
        eprintln!("frames: {} PNG files in {}", writer.written(), dir.display());
    }
    Ok(report)
}

#[cfg(not(feature = "gui"))]
fn run_with_frames(
    _: &scene::Scene,
    _: &RunOptions,
    _: &std::path::Path,
    _: &Cli,
) -> Result<headless::RunReport, String> {
    Err("--frames needs the offscreen renderer of the `gui` feature (build with default features)".into())
}
