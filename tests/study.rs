//! `jetsph study`: the table, the charts, resuming, and refusals.

mod common;

use common::jetsph;

fn read_rows(path: &std::path::Path) -> Vec<csv::StringRecord> {
    csv::Reader::from_path(path).unwrap().records().map(|r| r.unwrap()).collect()
}

/// A 2 x 2 sweep of short hydrostatic runs writes four rows with every setting as a column,
/// both charts in both formats; a rerun with one more value runs only the new pair.
#[test]
fn study_writes_table_and_charts_and_resumes() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path().to_str().unwrap();
    let args = |alphas: &str| {
        vec![
            "study".to_string(),
            "hydrostatic".into(),
            "--dx".into(),
            "0.1,0.05".into(),
            "--vary".into(),
            format!("fluid.alpha={alphas}"),
            "--t-end".into(),
            "0.05".into(),
            "--out".into(),
            d.into(),
            "--jobs".into(),
            "2".into(),
        ]
    };
    let run = |a: Vec<String>| {
        let a: Vec<&str> = a.iter().map(String::as_str).collect();
        let out = jetsph(&a);
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        String::from_utf8_lossy(&out.stderr).to_string()
    };
    let first = run(args("0.02,0.05"));
    assert!(first.contains("4 to run"), "{first}");
    let path = dir.path().join("study.csv");
    let header: Vec<String> =
        csv::Reader::from_path(&path).unwrap().headers().unwrap().iter().map(str::to_string).collect();
    for col in
        ["scene", "t_end", "dx", "fluid.alpha", "status", "error", "wall_time_s", "particle_updates_per_s"]
    {
        assert!(header.iter().any(|h| h == col), "no column {col}: {header:?}");
    }
    let rows = read_rows(&path);
    assert_eq!(rows.len(), 4);
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    for r in &rows {
        assert_eq!(&r[col("status")], "ok", "{r:?}");
        let e: f64 = r[col("error")].parse().unwrap();
        assert!(e > 0.0 && e < 0.1, "hydrostatic error {e}");
    }
    for f in ["study.svg", "study.png", "convergence.svg", "convergence.png"] {
        assert!(std::fs::metadata(dir.path().join(f)).unwrap().len() > 1000, "{f}");
    }
    let svg = std::fs::read_to_string(dir.path().join("convergence.svg")).unwrap();
    assert!(svg.contains("alpha=0.02: order"), "observed order in the legend");

    let second = run(args("0.02,0.05,0.1"));
    assert!(second.contains("6 runs, 4 already in"), "{second}");
    assert!(second.contains("2 to run"), "{second}");
    let rows2 = read_rows(&path);
    assert_eq!(rows2.len(), 6);
    assert_eq!(rows2[..4], rows[..], "finished rows kept as they were");
}

/// Exit code 2 and one line naming what is wrong.
fn assert_refused(args: &[&str], must_name: &[&str]) {
    let out = jetsph(args);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
    assert_eq!(err.trim_end().lines().count(), 1, "{args:?}: {err}");
    assert!(!err.contains("panicked"), "{err}");
    for s in must_name {
        assert!(err.contains(s), "{args:?}: {err} does not name {s}");
    }
}

#[test]
fn study_refuses_bad_input_in_one_line() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path().to_str().unwrap();
    assert_refused(
        &["study", "tank-top-jet", "--out", d],
        &["tank-top-jet", "no error measure", "dam-break"],
    );
    assert_refused(
        &["study", "hydrostatic", "--vary", "time.integrator=euler", "--out", d],
        &["time.integrator"],
    );
    assert_refused(&["study", "hydrostatic", "--vary", "fluid.alpha", "--out", d], &["--vary", "KEY=V1,V2"]);
    assert_refused(&["study", "hydrostatic", "--dx", "0.1,0", "--out", d], &["--dx"]);
    assert_refused(&["study", "hydrostatic", "--jobs", "0", "--out", d], &["--jobs"]);
    assert_refused(&["study", "hydrostatic", "--t-end", "0", "--out", d], &["--t-end"]);
    assert_refused(&["study", "hydrostatic", "--cost", "cpu", "--threads", "2", "--out", d], &["--cost cpu"]);
}
