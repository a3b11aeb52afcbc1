//! `jetsph sweep`: a jet scene over a field, run directly, resumed, and as a plan of jobs
//! whose rows are collected; bad input refused before anything runs.

mod common;

use std::collections::HashMap;
use std::path::Path;
use std::process::Command;

/// A tank of 15 b (0.3 m) a side of the slot's 50 b, its jet ramped up in 0.1 s, to 0.6 s:
/// the measures average t = 0.45-0.6 s. About 10 s a run on one core.
const SMALL_TANK: [&str; 8] = [
    "--set",
    "domain.x=[-0.15,0.15]",
    "--set",
    "fluid.blocks=[{x=[-0.15,0.15],y=[0.0,0.2]}]",
    "--set",
    "jet.ramp=0.1",
    "--t-end",
    "0.6",
];

fn sweep(extra: &[&str]) -> (Option<i32>, String) {
    let mut args = vec!["sweep", "tank-bottom-jet", "--vary", "jet.velocity=0.5,1.0"];
    args.extend(SMALL_TANK);
    args.extend(extra);
    let out = common::jetsph(&args);
    (out.status.code(), String::from_utf8_lossy(&out.stderr).into_owned())
}

fn rows(path: &Path) -> Vec<HashMap<String, String>> {
    let mut rd = csv::Reader::from_path(path).expect("sweep.csv");
    let header: Vec<String> = rd.headers().unwrap().iter().map(str::to_string).collect();
    rd.records()
        .map(|r| header.iter().cloned().zip(r.unwrap().iter().map(str::to_string)).collect())
        .collect()
}

fn num(row: &HashMap<String, String>, k: &str) -> f64 {
    row[k].parse().unwrap_or_else(|_| panic!("{k} = {:?}", row[k]))
}

/// Both speeds measured, the faster jet penetrating further (measured 0.149 m at 1 m/s, 7.5 b,
/// against 0.072 m at 0.5 m/s), the mass books exact; a second sweep into the same folder runs
/// nothing; the plan's jobs, run two at a time by GNU parallel (or xargs where it is missing)
/// and collected, give the same rows but for the timings.
#[test]
fn a_sweep_of_two_jet_speeds_resumes_and_its_plan_collects_the_same_rows() {
    let tmp = tempfile::tempdir().unwrap();
    let direct = tmp.path().join("direct");
    let d = direct.to_str().unwrap();
    let (code, err) = sweep(&["--out", d, "--jobs", "2"]);
    assert_eq!(code, Some(0), "{err}");
    let got = rows(&direct.join("sweep.csv"));
    assert_eq!(got.len(), 2, "{got:?}");
    let by_speed = |v: &str| got.iter().find(|r| r["jet.velocity"] == v).expect("a row per speed");
    let (slow, fast) = (by_speed("0.5"), by_speed("1.0"));
    for r in [slow, fast] {
        assert_eq!(r["status"], "ok", "{r:?}");
        assert!(num(r, "mass_balance_error").abs() < 1e-9, "{r:?}");
        assert_eq!(num(r, "samples"), 21.0);
    }
    let (ps, pf) = (num(slow, "penetration_m"), num(fast, "penetration_m"));
    eprintln!("penetration: {ps:.4} m at 0.5 m/s, {pf:.4} m at 1 m/s");
    assert!(pf > 1.5 * ps && ps > 0.02, "penetration {ps} at 0.5 m/s, {pf} at 1 m/s");
    assert!(num(fast, "u_c_2b_m_s") > 1.5 * num(slow, "u_c_2b_m_s"));
    for f in
        ["sweep.svg", "sweep.png", "plan.json", "runs/velocity=0.5/row.json", "runs/velocity=1.0/series.csv"]
    {
        assert!(direct.join(f).is_file(), "{f} missing");
    }

    let (code, err) = sweep(&["--out", d]);
    assert_eq!(code, Some(0), "{err}");
    assert!(err.contains("2 runs, 2 already in") && err.contains("0 to run"), "{err}");

    let planned = tmp.path().join("plan");
    let p = planned.to_str().unwrap();
    let (code, err) = sweep(&["--plan", p]);
    assert_eq!(code, Some(0), "{err}");
    let jobs = std::fs::read_to_string(planned.join("jobs.txt")).unwrap();
    assert_eq!(jobs.lines().count(), 2, "{jobs}");
    let has_parallel = Command::new("parallel").arg("--version").output().is_ok_and(|o| o.status.success());
    let jobs_file = std::fs::File::open(planned.join("jobs.txt")).unwrap();
    let status = if has_parallel {
        Command::new("parallel").args(["-j", "2"]).stdin(jobs_file).status()
    } else {
        Command::new("xargs").args(["-P", "2", "-d", "\n", "-n", "1", "sh", "-c"]).stdin(jobs_file).status()
    };
    assert!(status.unwrap().success(), "the jobs ran");
    let out = common::jetsph(&["sweep", "--collect", p]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "{err}");
    assert!(err.contains("collected 2 of 2 runs"), "{err}");
    let collected = rows(&planned.join("sweep.csv"));
    let timing = ["wall_time_s", "cpu_time_s", "particle_updates_per_s", "sim_seconds_per_wall_second"];
    for (a, b) in got.iter().zip(&collected) {
        for (k, v) in a {
            if !timing.contains(&k.as_str()) {
                assert_eq!(Some(v), b.get(k), "column {k}");
            }
        }
    }
}

/// Each mistake is one line naming it, exit code 2, before any run (no folder made).
#[test]
fn bad_sweeps_are_refused_in_one_line() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("s");
    let o = out.to_str().unwrap();
    let cases: [(&[&str], &str); 6] = [
        (&["sweep", "tank-bottom-jet", "--vary", "jet.speed=0.5,1.0", "--out", o], "jet.speed"),
        (&["sweep", "tank-bottom-jet", "--vary", "jet.velocity=0.5,-1.0", "--out", o], "jet.velocity"),
        (&["sweep", "tank-bottom-jet", "--vary", "jet.velocity=", "--out", o], "empty value"),
        (&["sweep", "tank-bottom-jet", "--vary", "jet.velocity=0.5:2.0:1", "--out", o], "at least 2"),
        (&["sweep", "tank-bottom-jet", "--out", o], "no --vary"),
        (
            &["sweep", "tank-bottom-jet", "--vary", "jet.velocity=0.5,1.0", "--window", "2,9", "--out", o],
            "--window",
        ),
    ];
    for (args, names) in cases {
        let r = common::jetsph(args);
        let err = String::from_utf8_lossy(&r.stderr);
        assert_eq!(r.status.code(), Some(2), "{args:?}: {err}");
        assert_eq!(err.lines().count(), 1, "{args:?}: {err}");
        assert!(err.contains(names), "{args:?}: {err}");
        assert!(!out.exists(), "{args:?} made its folder");
    }
}
