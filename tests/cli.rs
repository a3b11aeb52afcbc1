//! The command line's contract: outputs, exit codes and one-line errors.

mod common;

use std::path::Path;

use common::jetsph;

/// Exit code 2 and exactly one line on stderr, naming `must_name`, with no panic.
fn assert_bad_input(args: &[&str], must_name: &[&str]) {
    let out = jetsph(args);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
    assert_eq!(err.trim_end().lines().count(), 1, "{args:?}: not one line: {err}");
    assert!(err.starts_with("error: "), "{err}");
    assert!(!err.contains("panicked") && !err.contains("RUST_BACKTRACE"), "{err}");
    for s in must_name {
        assert!(err.contains(s), "{args:?}: {err} does not name {s}");
    }
}

#[test]
fn bad_input_gets_one_line_and_exit_2() {
    assert_bad_input(&["no-such-scene", "--no-window"], &["no-such-scene", "hydrostatic"]);
    assert_bad_input(&["/nonexistent/x.toml", "--no-window"], &["/nonexistent/x.toml"]);
    assert_bad_input(&["hydrostatic", "--no-window", "--set", "resolution.dx=-0.01"], &["resolution.dx"]);
    assert_bad_input(&["hydrostatic", "--no-window", "--set", "resolution.spacing=0.01"], &["spacing"]);
    assert_bad_input(&["hydrostatic", "--no-window", "--set", "domain.wall_layers=1"], &["wall_layers"]);
    assert_bad_input(
        &["hydrostatic", "--no-window", "--set", "domain.left=wal"],
        &["domain.left", "no-slip"],
    );
    assert_bad_input(&["hydrostatic", "--no-window", "--set", "nodot"], &["nodot"]);
    assert_bad_input(&["hydrostatic", "--no-window", "--threads", "0"], &["--threads"]);
    assert_bad_input(&["hydrostatic", "--no-window", "--arrows", "5"], &["--arrows", "8 to 400"]);
    assert_bad_input(
        &["hydrostatic", "--no-window", "--set", "marks=[{t=0.0,x=[0.1,0.0],y=[0.0,0.1]}]"],
        &["marks[0].x", "lo < hi"],
    );
    assert_bad_input(
        &["hydrostatic", "--no-window", "--set", "marks=[{t=0.0,x=[0.0,0.1]}]"],
        &["marks[0]", "clear"],
    );
    assert_bad_input(
        &["hydrostatic", "--no-window", "--arrows", "--arrow-speed", "0"],
        &["--arrow-speed", "positive"],
    );
    assert_bad_input(&["free-jet", "--no-window", "--set", "jet.width=0.6"], &["jet.width", "wider"]);
    // The benchmark's options are checked before it runs, by their own names.
    assert_bad_input(&["bench", "--sizes", "0"], &["--sizes"]);
    assert_bad_input(&["bench", "--h-over-dx", "9"], &["--h-over-dx", "[1, 3]"]);
    assert_bad_input(&["bench", "--integrator", "euler"], &["--integrator", "rk4"]);
    assert_bad_input(&["bench", "--steps", "0"], &["--steps"]);
    assert_bad_input(&["bench", "--scenes", "nope"], &["--scenes", "nope"]);
    // Runs that could never finish are refused before they start, naming the field.
    assert_bad_input(
        &["tank-bottom-jet", "--no-window", "--set", "jet.velocity=1e9"],
        &["jet.velocity", "--force"],
    );
    assert_bad_input(&["tank-bottom-jet", "--no-window", "--set", "time.cfl=1e-12"], &["time.cfl", "steps"]);
    assert_bad_input(
        &["taylor-green", "--no-window", "--set", "output.every=1e-9"],
        &["output.every", "steps"],
    );
    assert_bad_input(&["bench", "--scenes", "taylor-green", "--seconds", "0"], &["--seconds"]);
    assert_bad_input(
        &["bench", "--scenes", "taylor-green", "--set", "time.integrator=euler"],
        &["time.integrator", "verlet"],
    );
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("bad.toml");
    std::fs::write(&bad, "name = \"x\"\n[domain\nx = [0, 1]\n").unwrap();
    assert_bad_input(&[bad.to_str().unwrap(), "--no-window"], &["bad.toml", "line 2"]);
}

/// `bench --scenes` runs each scene as a headless run does and prints a row per scene with its
/// speed and every stage's share of the wall time, which sum to 100 %.
#[test]
fn bench_scenes_reports_speed_and_stages() {
    let out =
        jetsph(&["bench", "--threads", "1", "--scenes", "taylor-green,tank-bottom-jet", "--seconds", "0.5"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8_lossy(&out.stdout);
    let header = text.lines().find(|l| l.contains("sim s/s")).expect("a header");
    for stage in jetsph::bench::STAGES {
        assert!(header.contains(stage), "stage {stage} in {header}");
    }
    for scene in ["taylor-green", "tank-bottom-jet"] {
        let row = text.lines().find(|l| l.trim_start().starts_with(scene)).expect("a row a scene");
        let shares: f64 =
            row.split_whitespace().filter_map(|w| w.strip_suffix('%')?.parse::<f64>().ok()).sum();
        assert!((shares - 100.0).abs() < 0.5, "{scene}: stages sum to {shares} %");
        let sim_per_wall: f64 = row.split_whitespace().nth(4).unwrap().parse().unwrap();
        assert!(sim_per_wall > 0.0, "{row}");
    }
}

/// `--list-cases` names every built-in scene, with its description, and the built-in scenes are
/// the files in cases/ (one each, by the file's stem).
#[test]
fn list_cases_names_every_builtin() {
    let mut files: Vec<String> = std::fs::read_dir(Path::new(env!("CARGO_MANIFEST_DIR")).join("cases"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .map(|p| p.file_stem().unwrap().to_string_lossy().into_owned())
        .collect();
    files.sort();
    let mut builtin: Vec<String> = jetsph::scene::BUILTIN.iter().map(|(n, _)| n.to_string()).collect();
    builtin.sort();
    assert_eq!(builtin, files, "the built-in scenes against cases/*.toml");
    let out = jetsph(&["--list-cases"]);
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    for name in &files {
        let line = text.lines().find(|l| l.split_whitespace().next() == Some(name.as_str()));
        let line = line.unwrap_or_else(|| panic!("{name} not listed: {text}"));
        assert!(line.len() > name.len() + 10, "{name} without a description: {text}");
    }
    assert_eq!(text.lines().filter(|l| !l.trim().is_empty()).count(), files.len(), "{text}");
}

fn read(p: &Path) -> String {
    std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

#[test]
fn headless_run_writes_the_documented_outputs() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path().to_str().unwrap();
    let out = jetsph(&[
        "hydrostatic",
        "--no-window",
        "--t-end",
        "0.02",
        "--out",
        d,
        "--set",
        "resolution.dx=0.05",
        "--set",
        "output.every=0.01",
        "--threads",
        "2",
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let summary: serde_json::Value = serde_json::from_str(&read(&dir.path().join("summary.json"))).unwrap();
    for key in [
        "case",
        "status",
        "message",
        "sim_time",
        "steps",
        "wall_time_s",
        "particles_fluid_final",
        "particle_updates_per_s",
        "sim_seconds_per_wall_second",
        "mass_initial",
        "mass_final",
        "mass_in",
        "mass_out",
    ] {
        assert!(summary.get(key).is_some(), "summary.json lacks {key}");
    }
    assert_eq!(summary["status"], "ok");
    assert_eq!(summary["case"], "hydrostatic");
    assert!((summary["sim_time"].as_f64().unwrap() - 0.02).abs() < 1e-12);
    let series = read(&dir.path().join("series.csv"));
    assert!(series.starts_with("t,dt,steps,n_fluid,kinetic_energy,mass_in,mass_out,max_abs_density_error"));
    assert_eq!(series.lines().count(), 1 + 3, "rows at t = 0, 0.01, 0.02: {series}");
    let index = read(&dir.path().join("snapshots/index.csv"));
    assert_eq!(index.lines().next(), Some("file,t"));
    assert_eq!(index.lines().count(), 1 + 3);
    let first = read(&dir.path().join("snapshots/000000.csv"));
    assert_eq!(first.lines().next(), Some("id,kind,x,y,u,v,p,rho,tracer,mark"));
    assert!(first.lines().skip(1).all(|l| ["fluid", "wall"].contains(&l.split(',').nth(1).unwrap())));
    assert!(read(&dir.path().join("snapshots/000002.vtp")).contains("<VTKFile"));
}

/// A sound speed far below the rule c0 = mach_factor max(u_ref, U_peak, sqrt(g H)) (c0 = 2.2 m/s for a 0.5 m column) makes the
/// density error leave its 10 % bound: exit code 1, status "unstable", a message saying when
/// and where, and the outputs so far kept.
#[test]
fn unstable_run_exits_1_with_when_and_where() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path().to_str().unwrap();
    let out = jetsph(&["dam-break", "--no-window", "--out", d, "--set", "physics.mach_factor=1", "-q"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(
        err.contains("unstable at t = ") && err.contains("fluid particle") && err.contains(" m"),
        "{err}"
    );
    let summary: serde_json::Value = serde_json::from_str(&read(&dir.path().join("summary.json"))).unwrap();
    assert_eq!(summary["status"], "unstable");
    assert!(summary["message"].as_str().unwrap().contains("step"));
    assert!(dir.path().join("snapshots/000000.csv").exists());
}

/// Without a display the window says so in one line (exit 2), and --frames asks for
/// --no-window; the headless mode is untouched.
#[cfg(feature = "gui")]
#[test]
fn window_without_display_and_frames_without_no_window() {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_jetsph"))
        .args(["hydrostatic"])
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY")
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    assert!(err.contains("--no-window"), "{err}");
    assert_bad_input(&["hydrostatic", "--frames", "/tmp/x"], &["--no-window"]);
    // Clap's own errors (exit 2, with a usage hint).
    for (args, name) in [(["--size", "12x7"], "WIDTHxHEIGHT"), (["--field", "colour"], "vorticity")] {
        let out = jetsph(&[&["hydrostatic", "--no-window"][..], &args[..]].concat());
        assert_eq!(out.status.code(), Some(2));
        assert!(String::from_utf8_lossy(&out.stderr).contains(name));
    }
}

/// `--frames DIR` (here with the velocity arrows) writes a PNG at t = 0 and after every
/// `--frame-every` of simulated time
/// (needs a graphics adapter: Mesa's llvmpipe does; skipped with a line where none exists,
/// unless JETSPH_REQUIRE_ADAPTER=1, set by .ci/run, where it fails).
#[cfg(feature = "gui")]
#[test]
fn frames_are_written() {
    if let Err(e) = jetsph::render::gpu::Gpu::headless() {
        assert!(
            std::env::var("JETSPH_REQUIRE_ADAPTER").as_deref() != Ok("1"),
            "JETSPH_REQUIRE_ADAPTER=1 and {e}"
        );
        eprintln!("skipped: no graphics adapter ({e})");
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let frames = dir.path().join("frames");
    let out = jetsph(&[
        "hydrostatic",
        "--no-window",
        "-q",
        "--t-end",
        "0.02",
        "--frames",
        frames.to_str().unwrap(),
        "--frame-every",
        "0.01",
        "--size",
        "320x200",
        "--field",
        "pressure",
        "--arrows",
        "16",
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let mut names: Vec<String> =
        std::fs::read_dir(&frames).unwrap().map(|e| e.unwrap().file_name().into_string().unwrap()).collect();
    names.sort();
    assert_eq!(names, ["frame-00000.png", "frame-00001.png", "frame-00002.png"]);
    let png = std::fs::read(frames.join("frame-00002.png")).unwrap();
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    // Width and height in the IHDR chunk.
    assert_eq!(u32::from_be_bytes(png[16..20].try_into().unwrap()), 320);
    assert_eq!(u32::from_be_bytes(png[20..24].try_into().unwrap()), 200);
}

/// An output folder holds one run: a second run into it is refused in one line naming the
/// folder (exit 2, nothing touched), unless `--overwrite`, which removes the first run's
/// outputs, and only those: a Taylor-Green run to 0.04 s (5 snapshots) then one to 0.01 s
/// leaves 2 snapshots, and a file of the user's stays.
#[test]
fn an_output_folder_holds_one_run() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path().to_str().unwrap();
    let run = |t_end: &str, extra: &[&str]| {
        let mut args = vec!["taylor-green", "--no-window", "-q", "--out", d, "--t-end", t_end];
        args.extend(["--set", "output.every=0.01", "--set", "resolution.dx=0.05"]);
        args.extend(extra);
        jetsph(&args)
    };
    assert!(run("0.04", &[]).status.success());
    std::fs::write(dir.path().join("notes.txt"), "mine").unwrap();
    let snapshots = || {
        let mut v: Vec<String> = std::fs::read_dir(dir.path().join("snapshots"))
            .unwrap()
            .map(|e| e.unwrap().file_name().into_string().unwrap())
            .filter(|n| n.ends_with(".csv") && n != "index.csv")
            .collect();
        v.sort();
        v
    };
    assert_eq!(snapshots().len(), 5);
    assert_bad_input(
        &["taylor-green", "--no-window", "-q", "--out", d, "--t-end", "0.01"],
        &[d, "another run's outputs", "--overwrite"],
    );
    assert_eq!(snapshots().len(), 5, "a refused run touches nothing");
    let out = run("0.01", &["--overwrite"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert_eq!(snapshots(), ["000000.csv", "000001.csv"]);
    assert_eq!(read(&dir.path().join("notes.txt")), "mine");
}

/// Ctrl+C (SIGINT) on a headless run: it stops after its step, writes summary.json with status
/// `interrupted` and the time reached, saves the state reached (--save-state), says so in one
/// line and exits with 130.
#[test]
fn an_interrupted_run_writes_its_summary_and_exits_130() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path().to_str().unwrap();
    let child = std::process::Command::new(env!("CARGO_BIN_EXE_jetsph"))
        .args(["dam-break", "--no-window", "-q", "--threads", "1", "--out", d, "--save-state"])
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // Once the run has written its first row it is stepping.
    let series = dir.path().join("series.csv");
    let start = std::time::Instant::now();
    while !series.exists() && start.elapsed().as_secs() < 60 {
        std::thread::sleep(std::time::Duration::from_millis(50));
    }
    std::thread::sleep(std::time::Duration::from_millis(500));
    let pid = child.id().to_string();
    assert!(std::process::Command::new("kill").args(["-INT", &pid]).status().unwrap().success());
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(130), "{err}");
    assert_eq!(err.lines().filter(|l| l.starts_with("interrupted: ")).count(), 1, "{err}");
    let summary: serde_json::Value = serde_json::from_str(&read(&dir.path().join("summary.json"))).unwrap();
    assert_eq!(summary["status"], "interrupted");
    let t = summary["sim_time"].as_f64().unwrap();
    assert!(t > 0.0 && t < 1.0, "stopped at t = {t}");
    assert!(summary["message"].as_str().unwrap().contains("interrupted at t ="));
    // The state reached is saved, as the last state file (--save-state).
    let last =
        std::fs::read_dir(dir.path().join("states")).unwrap().flatten().map(|e| e.path()).max().unwrap();
    let state = jetsph::output::read_state(&last).unwrap();
    // (serde_json reads summary.json's floats to within an ulp, not always to the bit.)
    let ts = state.solver.time();
    assert!((ts - t).abs() <= 1e-15 * t, "{}: state at t = {ts}, summary {t}", last.display());
}
