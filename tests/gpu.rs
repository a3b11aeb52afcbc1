//! The GPU backend against the CPU backend, the reference, on small validation scenes under
//! dual-criteria stepping (f64 on the CPU, f32 on the GPU). Runs on whatever adapter wgpu
//! finds: Mesa's lavapipe in CI. Where none exists a test says so and passes, unless
//! JETSPH_REQUIRE_ADAPTER=1 (set by .ci/run) or CI=true, where it fails.
#![cfg(feature = "gpu")]

mod common;

use jetsph::backend::Backend;
use jetsph::diagnostics::reference::reference;
use jetsph::headless::{self, RunOptions, RunReport};
use jetsph::scene::Scene;

/// Whether a GPU adapter exists; where one is required a missing one fails the test instead.
fn adapter() -> bool {
    let required = std::env::var("JETSPH_REQUIRE_ADAPTER").as_deref() == Ok("1")
        || std::env::var("CI").as_deref() == Ok("true");
    match jetsph::gpu::Compute::open(false) {
        Ok(_) => true,
        Err(e) if required => panic!("an adapter is required here and {e}"),
        Err(e) => {
            eprintln!("skipped: {e}");
            false
        }
    }
}

/// `case` with `set`, under dual-criteria stepping, on `backend`.
fn run_on(backend: Backend, case: &str, set: &[&str]) -> (Scene, RunReport) {
    let mut set = set.to_vec();
    set.push("time.integrator=dual");
    let sc = common::load(case, &set);
    let opts = RunOptions { backend, ..RunOptions::default() };
    let report = headless::run(&sc, &opts).expect("run");
    assert!(report.instability.is_none(), "{case} on {backend:?}: {:?}", report.instability);
    (sc, report)
}

/// The scene's reference measure (its error and secondary measures) on both backends.
fn both(case: &str, set: &[&str]) -> [(f64, Vec<f64>, RunReport); 2] {
    [Backend::Cpu, Backend::Gpu].map(|b| {
        let (sc, r) = run_on(b, case, set);
        let m = (reference(case).unwrap().error)(&sc, &r.series, &r.last).unwrap();
        (m.error, m.extra.iter().map(|e| e.1).collect(), r)
    })
}

/// Still water: the pressure's RMS error against rho0 g (H - y) after 1 s (three acoustic
/// crossings of the depth), and the largest speed, as on the CPU; the mass books exact.
#[test]
fn hydrostatic_matches_the_cpu() {
    if !adapter() {
        return;
    }
    let [(cpu, cx, cr), (gpu, gx, gr)] = both("hydrostatic", &["time.t_end=1.0"]);
    eprintln!(
        "pressure RMS error / (rho0 g H): cpu {cpu:.5}, gpu {gpu:.5}; |v|/sqrt(gH): cpu {}, gpu {}",
        cx[0], gx[0]
    );
    assert!((gpu - cpu).abs() < 0.1 * cpu + 1e-3, "cpu {cpu}, gpu {gpu}");
    // f32 positions and densities leave a little more noise: 0.00067 and 0.00099.
    assert!(gx[0] < 0.002, "cpu {}, gpu {}", cx[0], gx[0]);
    assert_eq!(gr.summary.steps, cr.summary.steps);
    assert!(gr.summary.mass_balance_error.abs() < 1e-9, "{}", gr.summary.mass_balance_error);
}

/// The fluid's kinetic energy at every output after the first within `tol` of the CPU's.
fn energies_agree(cpu: &RunReport, gpu: &RunReport, tol: f64) {
    for (c, g) in cpu.series.iter().zip(&gpu.series).skip(1) {
        let (ec, eg) = (c.kinetic_energy, g.kinetic_energy);
        assert!((eg / ec - 1.0).abs() < tol, "t = {}: kinetic energy cpu {ec}, gpu {eg}", c.t);
    }
}

/// The Taylor-Green vortex (periodic, laminar viscosity, shifting): the kinetic energy's
/// decay rate over 0.2 s within 1 % of the CPU's (measured: 1.630 and 1.620 s^-1 against the
/// exact 1.579), and the energy at every output within 1 %.
#[test]
fn taylor_green_decays_as_on_the_cpu() {
    if !adapter() {
        return;
    }
    let [(_, cx, cr), (_, gx, gr)] = both("taylor-green", &["time.t_end=0.2"]);
    let (cpu, gpu) = (cx[0], gx[0]);
    eprintln!("decay rate: cpu {cpu:.4}, gpu {gpu:.4} s^-1");
    assert!((gpu / cpu - 1.0).abs() < 0.01, "cpu {cpu}, gpu {gpu}");
    energies_agree(&cr, &gr, 0.01);
}

/// The dam break at half the scene's resolution: the surge front at every output within one
/// particle spacing of the CPU's, and the kinetic energy within 3 %.
#[test]
fn dam_break_front_runs_as_on_the_cpu() {
    if !adapter() {
        return;
    }
    let set = ["resolution.dx=0.0125", "time.t_end=0.2", "output.every=0.04"];
    let [cpu, gpu] = [Backend::Cpu, Backend::Gpu].map(|b| run_on(b, "dam-break", &set));
    let dx = 0.0125;
    let front = |r: &RunReport| jetsph::diagnostics::surge_front(&r.last, dx);
    let (fc, fg) = (front(&cpu.1), front(&gpu.1));
    eprintln!("front at 0.2 s: cpu {fc:.4} m, gpu {fg:.4} m");
    assert!((fc - fg).abs() < dx, "cpu {fc}, gpu {fg}");
    energies_agree(&cpu.1, &gpu.1, 0.03);
}

/// Poiseuille flow (periodic in x, no-slip walls, laminar viscosity) started from rest: the
/// profile's error against the parabola at t = 1 s as on the CPU.
#[test]
fn poiseuille_profile_matches_the_cpu() {
    if !adapter() {
        return;
    }
    let [(cpu, _, _), (gpu, _, _)] = both("poiseuille", &[]);
    eprintln!("profile L2 error: cpu {cpu:.5}, gpu {gpu:.5}");
    assert!((gpu - cpu).abs() < 0.1 * cpu + 2e-3, "cpu {cpu}, gpu {gpu}");
}

/// The default scene in a narrow tank (0.2 m wide) to t = 0.2 s: its open boundaries stay the
/// CPU solver's, each advection step's pass 1 and sub-steps go to the GPU. The momentum flux
/// at 1-6 slot widths within 0.5 % of the CPU's (measured: 0.024 % at most), the mass in
/// through the nozzle within 0.5 %, the particles created and the fluid count within 1 %, the
/// mass books exact on both.
#[test]
fn tank_bottom_jet_runs_as_on_the_cpu() {
    if !adapter() {
        return;
    }
    let set = ["domain.x=[-0.1,0.1]", "fluid.blocks=[{x=[-0.1,0.1],y=[0.0,0.2]}]", "time.t_end=0.2"];
    let runs = [Backend::Cpu, Backend::Gpu].map(|b| {
        let mut run = jetsph::run::Run::new(common::load("tank-bottom-jet", &set));
        run.use_backend(b).unwrap();
        let mass0 = run.solver().totals().mass;
        while !run.finished() {
            run.step(f64::INFINITY).unwrap();
        }
        let rec = run.record(true, false);
        let s = run.solver();
        let books = (s.totals().mass - (mass0 + s.mass_in() - s.mass_out())) / mass0;
        assert!(books.abs() < 1e-12, "{b:?}: mass booked to {books:e}");
        (rec.jet.unwrap(), rec.series, s.created(), s.mass_jet())
    });
    let [(jc, sc, cc, mc), (jg, sg, cg, mg)] = &runs;
    eprintln!("mass in through the nozzle: cpu {mc}, gpu {mg} kg/m");
    assert!((mg / mc - 1.0).abs() < 0.005, "nozzle mass: cpu {mc}, gpu {mg}");
    for (c, g) in jc.iter().zip(jg).take(6) {
        let (a, b) = (c.momentum_flux, g.momentum_flux);
        eprintln!("J at {:.2} m: cpu {a:.6e}, gpu {b:.6e}", c.section.s);
        assert!((b / a - 1.0).abs() < 0.005, "at {} m: cpu {a}, gpu {b}", c.section.s);
    }
    assert!((cg.abs_diff(*cc) as f64) < 0.01 * *cc as f64, "created: cpu {cc}, gpu {cg}");
    assert!(
        sg.n_fluid.abs_diff(sc.n_fluid) as f64 <= 0.01 * sc.n_fluid as f64,
        "{} {}",
        sc.n_fluid,
        sg.n_fluid
    );
    assert!((sg.mass_total - sc.mass_total).abs() < 0.01 * sc.mass_total);
}

/// Two runs on one device are the same to the bit (the sort's order within a cell does not
/// depend on the atomics' order).
#[test]
fn gpu_runs_repeat_bit_for_bit() {
    if !adapter() {
        return;
    }
    let set = ["time.t_end=0.05", "output.every=0.025"];
    let a = run_on(Backend::Gpu, "taylor-green", &set).1;
    let b = run_on(Backend::Gpu, "taylor-green", &set).1;
    assert!(a.last.x == b.last.x && a.last.u == b.last.u && a.last.p == b.last.p, "runs differ");
    assert_eq!(
        a.series.iter().map(|r| r.kinetic_energy).collect::<Vec<_>>(),
        b.series.iter().map(|r| r.kinetic_energy).collect::<Vec<_>>()
    );
}

/// A scene the backend cannot run (another integrator), and an adapter that does not exist,
/// are one-line errors with exit code 2; `auto` falls back to the CPU and says why.
#[test]
fn gpu_refusals_are_one_line_errors() {
    let out = common::jetsph(&["hydrostatic", "--no-window", "--backend", "gpu", "-q"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("time.integrator=dual"), "{err}");
    let none = std::process::Command::new(env!("CARGO_BIN_EXE_jetsph"))
        .args(["hydrostatic", "--no-window", "--backend", "gpu", "--set", "time.integrator=dual", "-q"])
        .env("WGPU_BACKEND", "metal")
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&none.stderr);
    assert_eq!(none.status.code(), Some(2), "{err}");
    assert!(err.contains("no GPU adapter found"), "{err}");
    let auto = std::process::Command::new(env!("CARGO_BIN_EXE_jetsph"))
        .args([
            "hydrostatic",
            "--no-window",
            "--backend",
            "auto",
            "--set",
            "time.integrator=dual",
            "--t-end",
            "0.01",
        ])
        .env("WGPU_BACKEND", "metal")
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&auto.stderr);
    assert!(auto.status.success() && err.contains("backend: cpu (auto: no GPU adapter found"), "{err}");
    let bad = common::jetsph(&["hydrostatic", "--no-window", "--backend", "tpu"]);
    assert_eq!(bad.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("allowed: cpu, gpu, auto"));
}

/// The window's solver thread switches backend on command between steps: the frame's message
/// names the backend and the run goes on from where it was; a scene the GPU cannot run stays
/// on the CPU, and the message says why.
#[test]
fn solver_thread_switches_backend() {
    use jetsph::app::{Command, Options, SolverThread};
    if !adapter() {
        return;
    }
    let wait = std::time::Duration::from_secs(120);
    let says = |f: &jetsph::app::Frame, what: &str| f.message.as_deref().is_some_and(|m| m.contains(what));
    let app =
        SolverThread::spawn(common::load("taylor-green", &["time.integrator=dual"]), Options::default())
            .unwrap();
    app.wait_for(wait, |f| f.stats.steps >= 2).expect("steps on the CPU");
    app.send(Command::SetBackend(Backend::Gpu));
    let on_gpu = app.wait_for(wait, |f| says(f, "backend: gpu on")).expect("a frame on the GPU");
    let later = app.wait_for(wait, |f| f.stats.steps >= on_gpu.stats.steps + 3).expect("steps on the GPU");
    assert!(later.stats.t > on_gpu.stats.t);
    app.send(Command::SetBackend(Backend::Cpu));
    let back = app.wait_for(wait, |f| says(f, "backend: cpu")).expect("back on the CPU");
    app.wait_for(wait, |f| f.stats.steps >= back.stats.steps + 3).expect("steps on the CPU again");

    let app = SolverThread::spawn(common::load("hydrostatic", &[]), Options::default()).unwrap();
    app.send(Command::SetBackend(Backend::Gpu));
    let f = app.wait_for(wait, |f| says(f, "the CPU steps it")).expect("a refusal");
    assert!(says(&f, "time.integrator=dual"), "{:?}", f.message);
}

/// Offscreen frames of a run on the GPU come as on the CPU: one after the first step at or
/// past each multiple of --frame-every (the GPU hands its state back every step there).
#[test]
fn gpu_frames_come_as_on_the_cpu() {
    if !adapter() {
        return;
    }
    let count = |backend: &str| {
        let dir = tempfile::tempdir().unwrap();
        let frames = dir.path().join("frames");
        let f = frames.to_str().unwrap();
        let args = ["taylor-green", "--no-window", "--backend", backend, "--set", "time.integrator=dual"];
        let out = common::jetsph(
            &[&args[..], &["--t-end", "0.1", "--frames", f, "--frame-every", "0.02", "-q"]].concat(),
        );
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        std::fs::read_dir(&frames).unwrap().count()
    };
    let (cpu, gpu) = (count("cpu"), count("gpu"));
    assert!(cpu >= 5, "{cpu} frames");
    assert_eq!(gpu, cpu);
}

/// A lattice large enough that the cell counts' scan has more than 256 blocks (its top level
/// then runs several blocks a thread) and that lavapipe's 128 MB binding holds shorter pair
/// lists than asked (the rest walk their cells): 325,000 particles of the Taylor-Green
/// vortex to t = 0.2 ms (two advection steps), the velocities the same to f32 rounding.
#[test]
fn a_large_lattice_sorts_and_steps_as_on_the_cpu() {
    if !adapter() {
        return;
    }
    let set = [
        "resolution.dx=0.0019230769230769232",
        "physics.shifting=false",
        "time.integrator=dual",
        "time.t_end=2e-4",
    ];
    let sc = common::load("taylor-green", &set);
    let [cpu, gpu] = [Backend::Cpu, Backend::Gpu].map(|b| {
        let mut run = jetsph::run::Run::new(sc.clone());
        run.use_backend(b).unwrap();
        let n = run.solver().parts.len();
        assert!(n >= 270_000, "{n} particles");
        while !run.finished() {
            run.step(f64::INFINITY).unwrap();
        }
        run.solver().snapshot()
    });
    assert_eq!(cpu.t, gpu.t);
    assert!(cpu.step >= 2, "{} steps", cpu.step);
    let by_id = |s: &jetsph::sph::Snapshot| {
        let mut v: Vec<(u64, f64, f64)> = (0..s.len()).map(|i| (s.id[i], s.u[i], s.v[i])).collect();
        v.sort_by_key(|e| e.0);
        v
    };
    let (c, g) = (by_id(&cpu), by_id(&gpu));
    let worst = c.iter().zip(&g).map(|(a, b)| (a.1 - b.1).hypot(a.2 - b.2)).fold(0.0, f64::max);
    eprintln!("largest velocity difference after two steps: {worst:e} m/s (U = 1 m/s)");
    assert!(worst < 1e-4, "{worst}");
}

/// An unstable run on the GPU is stopped as on the CPU: the check on the state the device
/// hands back names the time, the step and the particle, and the exit code is 1 (the dam
/// break at three times the acoustic CFL number: a particle 13 % over rho0 within 0.1 s).
#[test]
fn an_unstable_gpu_run_stops_with_when_and_where() {
    if !adapter() {
        return;
    }
    let set = ["time.integrator=dual", "time.cfl=3", "resolution.dx=0.0125"];
    let mut args = vec!["dam-break", "--no-window", "--backend", "gpu", "--t-end", "0.3", "-q"];
    for s in &set {
        args.extend(["--set", s]);
    }
    let out = common::jetsph(&args);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(
        err.contains("unstable at t = ") && err.contains("fluid particle") && err.contains("rho0"),
        "{err}"
    );
}
