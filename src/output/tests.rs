use std::fs;
use std::path::Path;

use super::*;
use crate::sph::snapshot::Kind;

/// Three particles of different kinds with values that stress round-tripping.
fn three() -> Snapshot {
    Snapshot {
        t: 0.125,
        step: 40,
        id: vec![0, 7, u64::from(u32::MAX) + 5],
        kind: vec![Kind::Fluid, Kind::Wall, Kind::Outflow],
        x: vec![0.1, -0.0, 1.0 / 3.0],
        y: vec![0.2, 1e-300, 5e-324],
        u: vec![1e20, -2.5e-7, 0.0],
        v: vec![f64::MAX, f64::MIN_POSITIVE, -1.0],
        p: vec![101325.123456789, -3.3e-5, 12345678901234567.0],
        rho: vec![1000.0000000001, 999.9999999999, 1000.0],
        tracer: vec![0.0, 1.0, 0.30000000000000004],
        mark: vec![1.0, 0.0, 0.0],
    }
}

fn row(t: f64) -> SeriesRow {
    SeriesRow {
        t,
        dt: 1e-5,
        steps: 10,
        n_fluid: 3,
        kinetic_energy: 0.5,
        mass_in: 1.0,
        mass_out: 0.25,
        max_abs_density_error: 0.01,
        mass_total: 2.0,
        c0: 30.0,
        max_speed: 3.0,
        created: 7,
        deleted: 5,
        mass_jet: 0.5,
        jet_velocity: 0.3,
        jet_position: f64::NAN,
        wall_contacts: 2,
    }
}

fn assert_same_bits(a: &[f64], b: &[f64]) {
    assert_eq!(a.len(), b.len());
    for (x, y) in a.iter().zip(b) {
        assert_eq!(x.to_bits(), y.to_bits(), "{x:e} vs {y:e}");
    }
}

/// Checks that the `<...>` tags of `text` nest properly and returns the element names in
/// opening order.
fn check_tags(text: &str) -> Vec<String> {
    let mut stack: Vec<String> = Vec::new();
    let mut opened = Vec::new();
    let mut rest = text;
    while let Some(start) = rest.find('<') {
        let end = rest[start..].find('>').expect("unclosed tag") + start;
        let tag = &rest[start + 1..end];
        rest = &rest[end + 1..];
        if tag.starts_with('?') {
            assert!(tag.ends_with('?'), "bad declaration <{tag}>");
        } else if let Some(name) = tag.strip_prefix('/') {
            assert_eq!(stack.pop().as_deref(), Some(name), "mismatched </{name}>");
        } else {
            let name = tag.split_whitespace().next().unwrap().trim_end_matches('/');
            opened.push(name.to_string());
            if !tag.ends_with('/') {
                stack.push(name.to_string());
            }
        }
    }
    assert!(stack.is_empty(), "unclosed elements {stack:?}");
    opened
}

/// Value of `attr="..."` in `tag`.
fn attr<'a>(tag: &'a str, attr: &str) -> Option<&'a str> {
    let key = format!(" {attr}=\"");
    let i = tag.find(&key)? + key.len();
    Some(&tag[i..i + tag[i..].find('"')?])
}

/// (Name, number of tokens) of every DataArray of a VTK file; all tokens must parse.
fn data_arrays(text: &str) -> Vec<(String, usize)> {
    let mut out = Vec::new();
    let mut rest = text;
    while let Some(i) = rest.find("<DataArray") {
        let open_end = rest[i..].find('>').unwrap() + i;
        let tag = &rest[i..open_end];
        let close = rest[open_end..].find("</DataArray>").unwrap() + open_end;
        let body = &rest[open_end + 1..close];
        for tok in body.split_whitespace() {
            tok.parse::<f64>().unwrap_or_else(|e| panic!("{tok:?}: {e}"));
        }
        out.push((attr(tag, "Name").unwrap().to_string(), body.split_whitespace().count()));
        rest = &rest[close..];
    }
    out
}

#[test]
fn floats_round_trip() {
    let vals = [
        0.0,
        -0.0,
        1.0,
        0.1,
        1e-5,
        9.99999e-6,
        1e16,
        9.999999999999998e15,
        5e-324,
        f64::MAX,
        -f64::MIN_POSITIVE,
        std::f64::consts::PI * 1e-200,
    ];
    for x in vals {
        let mut buf = Vec::new();
        write_f64(&mut buf, x).unwrap();
        let s = String::from_utf8(buf).unwrap();
        assert!(s.len() <= 25, "{s}");
        assert_eq!(s.parse::<f64>().unwrap().to_bits(), x.to_bits(), "{s}");
    }
}

#[test]
fn snapshot_csv_round_trips_bit_exactly() {
    let tmp = tempfile::tempdir().unwrap();
    let mut out = OutputDir::create(tmp.path(), true).unwrap();
    let s = three();
    out.write_snapshot(&s).unwrap();

    let path = tmp.path().join("snapshots/000000.csv");
    let text = fs::read_to_string(&path).unwrap();
    assert_eq!(text.lines().next(), Some("id,kind,x,y,u,v,p,rho,tracer,mark"));
    assert_eq!(text.lines().count(), 4);
    assert!(text.lines().nth(2).unwrap().starts_with("7,wall,"));

    let back = read_snapshot_csv(&path).unwrap();
    assert_eq!(back.id, s.id);
    assert_eq!(back.kind, s.kind);
    assert_eq!(back.t.to_bits(), s.t.to_bits(), "t comes from index.csv");
    assert_eq!(back.step, 0);
    for (a, b) in [
        (&back.x, &s.x),
        (&back.y, &s.y),
        (&back.u, &s.u),
        (&back.v, &s.v),
        (&back.p, &s.p),
        (&back.rho, &s.rho),
        (&back.tracer, &s.tracer),
    ] {
        assert_same_bits(a, b);
    }
}

#[test]
fn non_finite_values_survive_csv() {
    let tmp = tempfile::tempdir().unwrap();
    let mut out = OutputDir::create(tmp.path(), true).unwrap();
    let mut s = three();
    s.p = vec![f64::NAN, f64::INFINITY, f64::NEG_INFINITY];
    out.write_snapshot(&s).unwrap();
    let back = read_snapshot_csv(&tmp.path().join("snapshots/000000.csv")).unwrap();
    assert!(back.p[0].is_nan());
    assert_eq!(&back.p[1..], &[f64::INFINITY, f64::NEG_INFINITY]);
    // The .vtp stays parsable by VTK: no nan/inf tokens.
    let vtp = fs::read_to_string(tmp.path().join("snapshots/000000.vtp")).unwrap();
    assert!(!vtp.to_lowercase().contains("nan") && !vtp.contains("inf"));
    data_arrays(&vtp);
}

#[test]
fn read_rejects_wrong_header_naming_file() {
    let tmp = tempfile::tempdir().unwrap();
    let path = tmp.path().join("bad.csv");
    fs::write(&path, "id,kind,x,y\n1,fluid,0,0\n").unwrap();
    let err = format!("{:#}", read_snapshot_csv(&path).unwrap_err());
    assert!(err.contains("bad.csv") && err.contains("header"), "{err}");

    fs::write(&path, "id,kind,x,y,u,v,p,rho,tracer,mark\n1,foam,0,0,0,0,0,0,0,0\n").unwrap();
    let err = format!("{:#}", read_snapshot_csv(&path).unwrap_err());
    assert!(err.contains("bad.csv: line 2") && err.contains("foam"), "{err}");
}

#[test]
fn vtp_is_well_formed_with_right_counts() {
    let tmp = tempfile::tempdir().unwrap();
    let mut out = OutputDir::create(tmp.path(), true).unwrap();
    let s = three();
    out.write_snapshot(&s).unwrap();
    let text = fs::read_to_string(tmp.path().join("snapshots/000000.vtp")).unwrap();

    assert!(text.starts_with("<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\""));
    assert!(text.contains("version=\"0.1\"") && text.contains("byte_order=\"LittleEndian\""));
    assert!(text.trim_end().ends_with("</VTKFile>"));
    assert!(text.contains("NumberOfPoints=\"3\"") && text.contains("NumberOfVerts=\"3\""));
    let opened = check_tags(&text);
    for el in ["VTKFile", "PolyData", "Piece", "PointData", "Points", "Verts"] {
        assert_eq!(opened.iter().filter(|e| *e == el).count(), 1, "{el}");
    }

    let arrays = data_arrays(&text);
    let expect = [
        ("TimeValue", 1),
        ("id", 3),
        ("kind", 3),
        ("velocity", 9),
        ("pressure", 3),
        ("density", 3),
        ("tracer", 3),
        ("mark", 3),
        ("Points", 9),
        ("connectivity", 3),
        ("offsets", 3),
    ];
    let got: Vec<(&str, usize)> = arrays.iter().map(|(n, c)| (n.as_str(), *c)).collect();
    assert_eq!(got, expect);

    // Spot-check contents: kinds as codes, z = 0, offsets 1..=n.
    let body = |name: &str| -> Vec<String> {
        let i = text.find(&format!("Name=\"{name}\"")).unwrap();
        let start = text[i..].find('>').unwrap() + i + 1;
        let end = text[start..].find("</DataArray>").unwrap() + start;
        text[start..end].split_whitespace().map(String::from).collect()
    };
    assert_eq!(body("kind"), ["0", "1", "3"]);
    assert_eq!(body("mark"), ["1", "0", "0"]);
    assert_eq!(body("offsets"), ["1", "2", "3"]);
    assert_eq!(body("Points")[2], "0");
    assert_eq!(body("Points")[0].parse::<f64>().unwrap(), 0.1);
}

#[test]
fn index_and_pvd_list_every_snapshot() {
    let tmp = tempfile::tempdir().unwrap();
    let mut out = OutputDir::create(tmp.path(), true).unwrap();
    let sdir = tmp.path().join("snapshots");
    assert_eq!(fs::read_to_string(sdir.join("index.csv")).unwrap(), "file,t\n");
    check_tags(&fs::read_to_string(sdir.join("snapshots.pvd")).unwrap());

    let mut s = three();
    for t in [0.0, 0.05, 0.1] {
        s.t = t;
        out.write_snapshot(&s).unwrap();
        // Complete after every call, while the writer is still alive.
        let index = fs::read_to_string(sdir.join("index.csv")).unwrap();
        assert_eq!(index.lines().count(), out.snapshot_count() + 1);
    }
    let index = fs::read_to_string(sdir.join("index.csv")).unwrap();
    assert_eq!(index, "file,t\n000000.csv,0\n000001.csv,0.05\n000002.csv,0.1\n");

    let pvd = fs::read_to_string(sdir.join("snapshots.pvd")).unwrap();
    let opened = check_tags(&pvd);
    assert_eq!(opened.iter().filter(|e| *e == "DataSet").count(), 3);
    assert!(pvd.contains("type=\"Collection\""));
    assert!(pvd.contains("timestep=\"0.05\" group=\"\" part=\"0\" file=\"000001.vtp\""));
    for f in ["000000", "000001", "000002"] {
        assert!(sdir.join(format!("{f}.csv")).is_file());
        assert!(sdir.join(format!("{f}.vtp")).is_file());
    }
    assert!(!sdir.join("snapshots.pvd.tmp").exists());
    assert_eq!(read_snapshot_csv(&sdir.join("000001.csv")).unwrap().t, 0.05);
}

#[test]
fn snapshots_off_is_a_no_op() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("a/b");
    let mut out = OutputDir::create(&dir, false).unwrap();
    assert!(dir.is_dir() && !dir.join("snapshots").exists());
    assert!(!out.snapshots_enabled());
    out.write_snapshot(&three()).unwrap();
    assert!(!dir.join("snapshots").exists());
    assert_eq!(out.dir(), dir.as_path());
}

#[test]
fn mismatched_lengths_are_rejected() {
    let tmp = tempfile::tempdir().unwrap();
    let mut out = OutputDir::create(tmp.path(), true).unwrap();
    let mut s = three();
    s.rho.pop();
    let err = out.write_snapshot(&s).unwrap_err().to_string();
    assert!(err.contains("rho"), "{err}");
    assert!(!tmp.path().join("snapshots/000000.csv").exists());
    assert_eq!(out.snapshot_count(), 0);
}

#[test]
fn create_error_names_path() {
    let tmp = tempfile::tempdir().unwrap();
    let file = tmp.path().join("plain");
    fs::write(&file, "x").unwrap();
    let err = format!("{:#}", OutputDir::create(&file.join("sub"), true).unwrap_err());
    assert!(err.contains("plain"), "{err}");
}

#[test]
fn series_has_header_and_is_flushed_per_row() {
    let tmp = tempfile::tempdir().unwrap();
    let mut out = OutputDir::create(tmp.path(), false).unwrap();
    let path = tmp.path().join("series.csv");
    assert!(!path.exists());
    out.write_series_row(&row(0.0)).unwrap();
    let mut r = row(0.5);
    r.max_speed = f64::NAN;
    out.write_series_row(&r).unwrap();
    let text = fs::read_to_string(&path).unwrap(); // `out` still alive: must be flushed
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(
        lines[0],
        "t,dt,steps,n_fluid,kinetic_energy,mass_in,mass_out,max_abs_density_error,mass_total,c0,max_speed,\
         created,deleted,mass_jet,jet_velocity,jet_position,wall_contacts"
    );
    assert_eq!(lines[1], "0,0.00001,10,3,0.5,1,0.25,0.01,2,30,3,7,5,0.5,0.3,NaN,2");
    assert_eq!(lines[2], "0.5,0.00001,10,3,0.5,1,0.25,0.01,2,30,NaN,7,5,0.5,0.3,NaN,2");
    assert_eq!(lines.len(), 3);
}

fn summary() -> Summary {
    Summary {
        case: "jet".into(),
        status: "unstable".into(),
        message: "density error 0.3 > 0.1".into(),
        sim_time: 1.5,
        steps: 1000,
        wall_time_s: 2.0,
        particles_fluid_final: 5000,
        particle_updates_per_s: 2.5e6,
        sim_seconds_per_wall_second: 0.75,
        mass_initial: 10.0,
        mass_final: f64::NAN,
        mass_in: 1.0,
        mass_out: 0.5,
        mass_balance_error: f64::INFINITY,
        wall_contacts: 3,
        threads: 16,
        dx: 0.01,
        h_over_dx: 1.3,
        c0: 40.0,
    }
}

#[test]
fn summary_json_parses_with_all_fields() {
    let tmp = tempfile::tempdir().unwrap();
    let out = OutputDir::create(tmp.path(), false).unwrap();
    out.write_summary(&summary()).unwrap();
    let text = fs::read_to_string(tmp.path().join("summary.json")).unwrap();
    assert!(text.contains("\n  \"case\""), "pretty printed");
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    let obj = v.as_object().unwrap();
    let fields = [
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
        "mass_balance_error",
        "wall_contacts",
        "threads",
        "dx",
        "h_over_dx",
        "c0",
    ];
    assert_eq!(obj.len(), fields.len());
    for f in fields {
        assert!(obj.contains_key(f), "{f}");
    }
    assert_eq!(obj["status"], "unstable");
    assert_eq!(obj["steps"], 1000);
    assert_eq!(obj["wall_contacts"], 3);
    assert_eq!(obj["h_over_dx"], 1.3);
    assert!(obj["mass_final"].is_null() && obj["mass_balance_error"].is_null());
    assert!(!tmp.path().join("summary.json.tmp").exists());
}

/// 100k particles: csv + vtp well under a second (release/test profile). A wall-clock bound,
/// so in the slow tier, run on an idle machine.
#[test]
#[ignore = "slow tier: a wall-clock bound, for an idle machine"]
fn write_100k_is_fast() {
    let n = 100_000;
    let f = |k: usize| (0..n).map(|i| (i * k) as f64 * 0.001_234_567 + 0.1).collect();
    let s = Snapshot {
        t: 1.0,
        step: 1,
        id: (0..n as u64).collect(),
        kind: (0..n).map(|i| if i % 10 == 0 { Kind::Wall } else { Kind::Fluid }).collect(),
        x: f(1),
        y: f(2),
        u: f(3),
        v: f(5),
        p: f(7),
        rho: f(11),
        tracer: f(13),
        mark: vec![0.0; n],
    };
    let tmp = tempfile::tempdir().unwrap();
    let mut out = OutputDir::create(tmp.path(), true).unwrap();
    let t0 = std::time::Instant::now();
    out.write_snapshot(&s).unwrap();
    let dt = t0.elapsed();
    eprintln!("100k particles: {dt:?}");
    assert!(dt.as_secs_f64() < 1.0, "{dt:?}");
    let back = read_snapshot_csv(Path::new(&tmp.path().join("snapshots/000000.csv"))).unwrap();
    assert_eq!(back.len(), n);
}
