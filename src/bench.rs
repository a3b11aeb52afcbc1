//! `jetsph bench`: throughput of the full right-hand side (both neighbour passes, every
//! term) on a periodic box of fluid (a Taylor-Green vortex, particle shifting off) at several
//! particle counts, with the time split between neighbour search, sums and integration; and
//! with `--scenes`, the real speed of whole scenes (open boundaries and outputs included),
//! split by stage of the step.

use std::time::Instant;

use anyhow::{Result, bail};

use crate::backend::{Backend, Stepper};
use crate::scene;
use crate::sph::Solver;

/// Options of `jetsph bench`.
#[derive(Debug, Clone, clap::Args)]
pub struct BenchArgs {
    /// Fluid particle counts to measure (each rounded to a square lattice, of at least
    /// 7.5 h / dx a side: the smallest periodic box the solver takes).
    #[arg(long, value_delimiter = ',', default_values_t = vec![10_000usize, 100_000, 1_000_000])]
    pub sizes: Vec<usize>,
    /// Steps timed at each size (after two warm-up steps).
    #[arg(long, default_value_t = 10)]
    pub steps: u64,
    /// Timed repetitions at each size; the fastest is reported (wall times on a shared
    /// machine vary by up to 2x between runs of the same binary).
    #[arg(long, default_value_t = 3)]
    pub repeat: u32,
    /// Smoothing length over particle spacing.
    #[arg(long, default_value_t = 1.33)]
    pub h_over_dx: f64,
    /// Time integrator (dual, verlet, symplectic or rk4).
    #[arg(long, default_value = "verlet")]
    pub integrator: String,
    /// Instead of the lattice: run these scenes (built-in names or files), each from t = 0 as
    /// a headless run does, outputs written to a temporary folder, e.g.
    /// `--scenes tank-bottom-jet,free-jet,taylor-green`.
    #[arg(long, value_delimiter = ',')]
    pub scenes: Vec<String>,
    /// Wall seconds each scene runs for (`--scenes`; it stops earlier at its t_end).
    #[arg(long, default_value_t = 20.0)]
    pub seconds: f64,
    /// Scene field overrides for `--scenes`, as for a run (`--set time.integrator=symplectic`).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// What steps the solver: cpu, gpu (with `--integrator dual`, or scenes under dual-criteria
    /// stepping) or auto. The GPU's time is split by stage with timestamp queries where the
    /// adapter has them (each dispatch then a pass of its own).
    #[arg(long, value_name = "cpu|gpu|auto", default_value = "cpu", value_parser = |s: &str| s.parse::<Backend>())]
    pub backend: Backend,
}

/// One scene's measured speed (`--scenes`).
#[derive(Debug, Clone, serde::Serialize)]
pub struct SceneRow {
    pub scene: String,
    /// Fluid particles at the end.
    pub particles: usize,
    pub sim_time: f64,
    pub steps: u64,
    pub wall_s: f64,
    pub sim_seconds_per_wall_second: f64,
    pub particle_updates_per_s: f64,
    /// Shares of the wall time: neighbour search, pass 1, pass 2, shifting, integration, open
    /// boundaries, checks, output (records and files), and the rest.
    pub fractions: [f64; 9],
}

/// The names of [`SceneRow::fractions`].
pub const STAGES: [&str; 9] =
    ["neigh", "pass1", "pass2", "shift", "integ", "bounds", "checks", "output", "other"];

/// Runs one scene from t = 0 for `seconds` of wall time (or to its t_end), writing its outputs
/// into `out` as a headless run does, and splits the time by stage.
pub fn measure_scene(
    case: &str,
    set: &[String],
    seconds: f64,
    out: &std::path::Path,
    backend: Backend,
) -> Result<SceneRow> {
    let loaded = scene::load(case, set).map_err(|e| anyhow::anyhow!("{e}"))?;
    let sc = loaded.scene;
    let mut dir = Some(crate::output::OutputDir::create(out, sc.output.snapshots)?);
    let start = Instant::now();
    let mut run = crate::run::Run::new(sc.clone());
    run.use_backend(backend).map_err(anyhow::Error::msg)?;
    if !run.time_stages() {
        eprintln!("{case}: the GPU adapter has no timestamp queries: its time shows as integ");
    }
    let mut t_output = 0.0;
    let t0 = Instant::now();
    crate::headless::write_record(&run, dir.as_mut())?;
    t_output += t0.elapsed().as_secs_f64();
    while !run.finished() && start.elapsed().as_secs_f64() < seconds {
        let reached = run.step(f64::INFINITY).map_err(|e| anyhow::anyhow!("{case}: {e}"))?;
        if reached {
            let t0 = Instant::now();
            crate::headless::write_record(&run, dir.as_mut())?;
            t_output += t0.elapsed().as_secs_f64();
        }
    }
    let wall = start.elapsed().as_secs_f64();
    let solver = run.solver();
    let w = solver.work();
    let stages = [
        w.time_neighbours,
        w.time_pass1,
        w.time_pass2,
        w.time_shifting,
        w.time_integrate,
        w.time_boundaries,
        w.time_checks,
        t_output,
    ];
    let other = (wall - stages.iter().sum::<f64>()).max(0.0);
    let mut fractions = [0.0; 9];
    for (f, t) in fractions.iter_mut().zip(stages.iter().chain([other].iter())) {
        *f = t / wall;
    }
    Ok(SceneRow {
        scene: sc.name.clone(),
        particles: solver.totals().n_fluid,
        sim_time: solver.time(),
        steps: solver.steps(),
        wall_s: wall,
        sim_seconds_per_wall_second: solver.time() / wall,
        particle_updates_per_s: w.particle_updates as f64 / wall,
        fractions,
    })
}

/// `jetsph bench --scenes`: each scene's speed and where its time goes, as a table.
pub fn run_scenes(args: &BenchArgs) -> Result<()> {
    println!(
        "backend: {}, threads: {}, {} s of wall time a scene{}",
        args.backend,
        rayon::current_num_threads(),
        args.seconds,
        if args.set.is_empty() { String::new() } else { format!(", --set {}", args.set.join(" --set ")) }
    );
    print!(
        "{:>16} {:>9} {:>8} {:>7} {:>10} {:>11}",
        "scene", "particles", "t (s)", "steps", "sim s/s", "updates/s"
    );
    for s in STAGES {
        print!(" {s:>6}");
    }
    println!();
    let root = std::env::temp_dir().join(format!("jetsph-bench-{}", std::process::id()));
    for case in &args.scenes {
        let dir = root.join(case.replace(['/', '.'], "_"));
        let r = measure_scene(case, &args.set, args.seconds, &dir, args.backend);
        let _ = std::fs::remove_dir_all(&dir);
        let r = r?;
        print!(
            "{:>16} {:>9} {:>8.4} {:>7} {:>10.4} {:>11.4e}",
            r.scene,
            r.particles,
            r.sim_time,
            r.steps,
            r.sim_seconds_per_wall_second,
            r.particle_updates_per_s
        );
        for f in r.fractions {
            print!(" {:>5.1}%", 100.0 * f);
        }
        println!();
    }
    let _ = std::fs::remove_dir_all(&root);
    Ok(())
}

/// One measured size.
#[derive(Debug, Clone, serde::Serialize)]
pub struct BenchRow {
    pub particles: usize,
    pub particle_updates_per_s: f64,
    pub ns_per_particle_update: f64,
    pub neighbours_fraction: f64,
    pub sums_fraction: f64,
    pub integrate_fraction: f64,
    /// Nominal neighbours within 2h on the lattice, pi (2h/dx)^2 - 1.
    pub mean_neighbours: f64,
}

/// Measures one size.
pub fn measure(
    n: usize,
    steps: u64,
    repeat: u32,
    h_over_dx: f64,
    integrator: &str,
    backend: Backend,
) -> Result<BenchRow> {
    let side = ((n as f64).sqrt().round() as usize).max(min_side(h_over_dx));
    let dx = 1.0 / side as f64;
    let set = [
        format!("resolution.dx={dx:?}"),
        format!("resolution.h_over_dx={h_over_dx:?}"),
        format!("time.integrator={integrator}"),
        // The right-hand side alone: shifting is a separate, optional pass.
        "physics.shifting=false".to_string(),
    ];
    let loaded = scene::load("taylor-green", &set).map_err(|e| anyhow::anyhow!("{e}"))?;
    let mut solver = Solver::new(&loaded.scene);
    let (mut stepper, _) = Stepper::choose(backend, &solver).map_err(anyhow::Error::msg)?;
    if !stepper.time_stages() {
        eprintln!("the GPU adapter has no timestamp queries: its time shows as integ");
    }
    let mut steps_of = |solver: &mut Solver, k: u64| -> Result<()> {
        match &mut stepper {
            #[cfg(feature = "gpu")]
            Stepper::Gpu(g, _) => g.advance(solver, f64::INFINITY, k),
            _ => (0..k).try_for_each(|_| solver.step(f64::INFINITY)),
        }
        .map_err(|e| anyhow::anyhow!("{e}"))
    };
    steps_of(&mut solver, 2)?;
    // The fastest of `repeat` timed blocks, with its work counters.
    let mut best: Option<(f64, crate::sph::Work, crate::sph::Work)> = None;
    for _ in 0..repeat.max(1) {
        let w0 = solver.work();
        let start = Instant::now();
        steps_of(&mut solver, steps)?;
        let wall = start.elapsed().as_secs_f64();
        if best.as_ref().is_none_or(|b| wall < b.0) {
            best = Some((wall, w0, solver.work()));
        }
    }
    let (wall, w0, w) = best.expect("at least one repetition");
    let updates = (w.particle_updates - w0.particle_updates) as f64;
    if updates == 0.0 {
        bail!("no particle updates measured");
    }
    let split = [
        w.time_neighbours - w0.time_neighbours,
        (w.time_pass1 + w.time_pass2 + w.time_shifting) - (w0.time_pass1 + w0.time_pass2 + w0.time_shifting),
        w.time_integrate - w0.time_integrate,
    ];
    let total: f64 = split.iter().sum::<f64>().max(1e-12);
    let h = solver.h();
    let mean_neighbours = std::f64::consts::PI * (2.0 * h / dx).powi(2) - 1.0;
    Ok(BenchRow {
        particles: solver.totals().n_fluid,
        particle_updates_per_s: updates / wall,
        ns_per_particle_update: wall / updates * 1e9,
        neighbours_fraction: split[0] / total,
        sums_fraction: split[1] / total,
        integrate_fraction: split[2] / total,
        mean_neighbours,
    })
}

/// Peak resident memory of this process (bytes), where the OS reports it.
pub fn peak_rss_bytes() -> Option<u64> {
    let s = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = s.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}

/// Smallest lattice side of the benchmark's unit box, in particle spacings: the shortest
/// period a periodic axis takes ([`scene::min_periodic_length`]) for 2h = 2 h_over_dx dx.
fn min_side(h_over_dx: f64) -> usize {
    (scene::min_periodic_length(2.0 * h_over_dx) * (1.0 + 1e-9)).ceil() as usize
}

/// Checks the options before anything runs, naming the option and what it allows.
pub fn check(args: &BenchArgs) -> Result<()> {
    if args.sizes.is_empty() || args.sizes.contains(&0) {
        bail!("--sizes: each particle count must be >= 1 (got {:?})", args.sizes);
    }
    let [lo, hi] = scene::H_OVER_DX;
    if !(lo..=hi).contains(&args.h_over_dx) {
        bail!("--h-over-dx: must be in [{lo}, {hi}] (got {})", args.h_over_dx);
    }
    if !matches!(args.integrator.as_str(), "dual" | "verlet" | "symplectic" | "rk4") {
        bail!("--integrator: must be dual, verlet, symplectic or rk4 (got {})", args.integrator);
    }
    if !(args.seconds.is_finite() && args.seconds > 0.0) {
        bail!("--seconds: must be > 0 (got {})", args.seconds);
    }
    for case in &args.scenes {
        scene::load(case, &args.set).map_err(|e| anyhow::anyhow!("--scenes: {e}"))?;
    }
    if args.steps == 0 {
        bail!("--steps: must be >= 1 (got 0)");
    }
    if args.repeat == 0 {
        bail!("--repeat: must be >= 1 (got 0)");
    }
    if args.backend != Backend::Cpu && args.scenes.is_empty() && args.integrator != "dual" {
        bail!("--backend {}: the GPU backend steps --integrator dual only", args.backend);
    }
    Ok(())
}

/// Runs the benchmark and prints a table.
pub fn run(args: &BenchArgs) -> Result<()> {
    check(args)?;
    if !args.scenes.is_empty() {
        return run_scenes(args);
    }
    println!(
        "backend: {}, threads: {}, h/dx = {}, integrator = {}, {} steps a size, best of {}",
        args.backend,
        rayon::current_num_threads(),
        args.h_over_dx,
        args.integrator,
        args.steps,
        args.repeat
    );
    println!(
        "{:>10} {:>14} {:>10} {:>8} {:>8} {:>8} {:>10} {:>12}",
        "particles", "updates/s", "ns/update", "neigh%", "sums%", "integ%", "neighbours", "peak RSS MB"
    );
    for &n in &args.sizes {
        let r = measure(n, args.steps, args.repeat, args.h_over_dx, &args.integrator, args.backend)?;
        println!(
            "{:>10} {:>14.4e} {:>10.1} {:>8.1} {:>8.1} {:>8.1} {:>10.1} {:>12.0}",
            r.particles,
            r.particle_updates_per_s,
            r.ns_per_particle_update,
            100.0 * r.neighbours_fraction,
            100.0 * r.sums_fraction,
            100.0 * r.integrate_fraction,
            r.mean_neighbours,
            peak_rss_bytes().map_or(f64::NAN, |b| b as f64 / 1e6)
        );
    }
    Ok(())
}
