//! Saved states and restarts: a run stopped at an output time and restarted writes what the
//! straight run wrote, bit for bit; a restart may change the jet and the run's end, nothing
//! that the saved particles embody; damaged state files are refused whole.

mod common;

use std::path::Path;

fn jetsph(args: &[&str]) -> (Option<i32>, String) {
    let out = common::jetsph(args);
    (out.status.code(), String::from_utf8_lossy(&out.stderr).into_owned())
}

/// Every file a run wrote, relative to its folder, but the summary (its wall time) and the
/// states (their timings).
fn outputs(dir: &Path) -> Vec<String> {
    let mut files = Vec::new();
    for sub in ["", "snapshots"] {
        for e in std::fs::read_dir(dir.join(sub)).unwrap().flatten() {
            let rel = Path::new(sub).join(e.file_name()).display().to_string();
            if e.file_type().unwrap().is_file() && rel != "summary.json" {
                files.push(rel);
            }
        }
    }
    files.sort();
    files
}

/// Runs `case` with `set` to `t_end`, saving states every `every`; then restarts a copy from
/// the state of series row `row` into its own folder and compares every output.
fn straight_and_restarted(case: &str, set: &[&str], t_end: &str, every: &str, row: usize) {
    let tmp = tempfile::tempdir().unwrap();
    let (a, b) = (tmp.path().join("straight"), tmp.path().join("restarted"));
    let every = format!("output.every={every}");
    let mut args = vec![case, "--no-window", "-q", "--t-end", t_end, "--set", &every, "--save-state"];
    for s in set {
        args.extend(["--set", s]);
    }
    let a_str = a.to_str().unwrap().to_string();
    let mut straight = args.clone();
    straight.extend(["--out", &a_str]);
    let (code, err) = jetsph(&straight);
    assert_eq!(code, Some(0), "{err}");
    copy_dir(&a, &b);
    let state = b.join("states").join(format!("{row:06}.state"));
    let (code, err) = jetsph(&["--no-window", "--restart", state.to_str().unwrap()]);
    assert_eq!(code, Some(0), "{err}");
    assert!(err.contains(&format!("(series row {row})")), "{err}");
    let files = outputs(&a);
    assert_eq!(files, outputs(&b), "the same files");
    assert!(files.len() > 3, "{files:?}");
    for f in &files {
        assert!(
            std::fs::read(a.join(f)).unwrap() == std::fs::read(b.join(f)).unwrap(),
            "{case}: {f} differs"
        );
    }
    let series = std::fs::read_to_string(b.join("series.csv")).unwrap();
    eprintln!(
        "{case}: restarted at row {row}, {} files identical, {} series rows",
        files.len(),
        series.lines().count() - 1
    );
}

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap().flatten() {
        let target = to.join(e.file_name());
        if e.file_type().unwrap().is_dir() {
            copy_dir(&e.path(), &target);
        } else {
            std::fs::copy(e.path(), target).unwrap();
        }
    }
}

/// The default scene (open boundaries, a ramping nozzle, buffers and lanes; neighbour lists
/// rebuilt every step) in a 15 b tank, restarted at t = 0.05 s of 0.1 s.
#[test]
fn a_restarted_jet_writes_the_straight_runs_outputs_bit_for_bit() {
    let small = ["domain.x=[-0.15,0.15]", "fluid.blocks=[{x=[-0.15,0.15],y=[0.0,0.2]}]"];
    straight_and_restarted("tank-bottom-jet", &small, "0.1", "0.025", 2);
}

/// Taylor-Green (periodic, neighbour lists kept over steps: the lists and their skin are in
/// the state), restarted at its second output.
#[test]
fn a_restarted_periodic_vortex_writes_the_same_outputs() {
    straight_and_restarted("taylor-green", &["resolution.dx=0.04"], "0.2", "0.05", 2);
}

/// The jet's speed may change at a restart (said in a line, blended in as a slider's change);
/// the spacing may not (one line naming it, exit 2); a truncated state is refused whole,
/// naming the file, and the folder is left as it was; `--out` may name a new folder.
#[test]
fn a_restart_changes_the_jet_but_refuses_other_fields_and_damaged_files() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("run");
    let d = dir.to_str().unwrap();
    let small = ["--set", "domain.x=[-0.15,0.15]", "--set", "fluid.blocks=[{x=[-0.15,0.15],y=[0.0,0.2]}]"];
    let mut args =
        vec!["tank-bottom-jet", "--no-window", "-q", "--t-end", "0.02", "--set", "output.every=0.01"];
    args.extend(small);
    args.extend(["--save-state", "--out", d]);
    let (code, err) = jetsph(&args);
    assert_eq!(code, Some(0), "{err}");
    let state = dir.join("states/000001.state");
    let s = state.to_str().unwrap();

    let (code, err) = jetsph(&["--no-window", "--restart", s, "--set", "resolution.dx=0.004"]);
    assert_eq!(code, Some(2), "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.contains("resolution.dx") && err.contains(s), "{err}");

    let before = std::fs::read(dir.join("series.csv")).unwrap();
    let bytes = std::fs::read(&state).unwrap();
    let cut = tmp.path().join("cut.state");
    std::fs::write(&cut, &bytes[..bytes.len() / 2]).unwrap();
    let (code, err) = jetsph(&["--no-window", "--restart", cut.to_str().unwrap(), "--out", d]);
    assert_eq!(code, Some(2), "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.contains("cut.state") && err.contains("truncated"), "{err}");
    assert_eq!(std::fs::read(dir.join("series.csv")).unwrap(), before, "nothing touched");

    let (code, err) =
        jetsph(&["--no-window", "--restart", s, "--set", "jet.velocity=1.5", "--t-end", "0.03"]);
    assert_eq!(code, Some(0), "{err}");
    assert!(err.contains("restart: jet.velocity: 1.0 -> 1.5"), "{err}");
    assert!(err.contains("restart: time.t_end: 0.02 -> 0.03"), "{err}");
    let series = std::fs::read_to_string(dir.join("series.csv")).unwrap();
    let last = series.lines().last().unwrap();
    assert!(last.starts_with("0.03,"), "{last}");

    // Into a folder that does not exist yet: it is made, snapshots and all.
    let fresh = tmp.path().join("fresh/run");
    let (code, err) = jetsph(&["--no-window", "-q", "--restart", s, "--out", fresh.to_str().unwrap()]);
    assert_eq!(code, Some(0), "{err}");
    let index = std::fs::read_to_string(fresh.join("snapshots/index.csv")).unwrap();
    assert!(index.lines().count() > 1, "{index}");
}
