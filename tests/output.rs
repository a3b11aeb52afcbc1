//! A headless jet run's files read back by other readers than jetsph's own: jet.csv with the
//! csv crate and the ParaView snapshots (.vtp) with vtkio, against the run's final state.

mod common;

use std::path::Path;

use jetsph::headless::{self, RunOptions, RunReport};
use jetsph::sph::Snapshot;
use vtkio::model::{Attribute, DataSet, Piece};

/// The free jet in its small box (8 b each way), ramped up in 0.05 s, for 0.8 s, outputs every
/// 0.2 s, into `dir`.
fn jet_run(dir: &Path) -> (jetsph::scene::Scene, RunReport) {
    let mut set = common::SMALL_FREE_JET.to_vec();
    set.extend(["time.t_end=0.8", "output.every=0.2", "jet.ramp=0.05"]);
    let sc = common::load("free-jet", &set);
    let opts = RunOptions { out: Some(dir.to_path_buf()), ..RunOptions::default() };
    let rep = headless::run(&sc, &opts).expect("run");
    assert!(rep.instability.is_none(), "{:?}", rep.instability);
    (sc, rep)
}

/// jet.csv: the documented header, and at the last output time a row per station one b apart
/// from 1 b on, its section, momentum and volume fluxes finite (the tracer's columns are NaN where no jet
/// fluid has arrived) and the set-points the scene's. At 1 b the starting jet's centreline
/// velocity is within 0.8-1.3 U0 and its momentum flux within 0.5-1.5 U0^2 b (measured 1.113
/// and 1.239: the starting vortex adds to it), which a column out of place would miss.
/// The VTK snapshot at the end, parsed by vtkio: one point per particle at the particles'
/// positions, and its pressure and velocity arrays are the run's final state's, bit for bit.
#[test]
fn jet_csv_and_vtk_snapshots_read_back() {
    let dir = tempfile::tempdir().unwrap();
    let (sc, rep) = jet_run(dir.path());
    let jet = sc.jet.as_ref().unwrap();
    let (u0, b) = (jet.velocity, jet.width);

    let mut reader = csv::Reader::from_path(dir.path().join("jet.csv")).unwrap();
    let header: Vec<String> = reader.headers().unwrap().iter().map(str::to_string).collect();
    assert_eq!(
        header.join(","),
        "t,s,u_max,half_width,tracer_half_width,y_max,tracer_centroid,momentum_flux,volume_flux,\
         bickley_volume_flux,entrainment_velocity,jet_velocity,jet_position"
    );
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    let rows: Vec<Vec<f64>> = reader
        .records()
        .map(|r| r.unwrap().iter().map(|v| v.parse::<f64>().unwrap_or_else(|e| panic!("{v}: {e}"))).collect())
        .collect();
    let t_end = sc.time.t_end;
    let last: Vec<&Vec<f64>> = rows.iter().filter(|r| (r[col("t")] - t_end).abs() < 1e-9).collect();
    assert!(last.len() >= 2, "stations at t = {t_end}: {}", last.len());
    for r in &last {
        let finite =
            ["s", "u_max", "half_width", "y_max", "momentum_flux", "volume_flux", "bickley_volume_flux"];
        assert!(finite.iter().all(|c| r[col(c)].is_finite()), "{r:?}");
        assert_eq!(r[col("jet_velocity")], u0);
        assert!(r[col("jet_position")].abs() <= 0.5 * sc.resolution.dx, "{r:?}");
    }
    let s: Vec<f64> = last.iter().map(|r| r[col("s")] / b).collect();
    assert!(s.windows(2).all(|w| ((w[1] - w[0]) - 1.0).abs() < 1e-9), "stations one b apart: {s:?}");
    assert!((s[0] - 1.0).abs() < 1e-9, "the first station at {} b", s[0]);
    let (u, j) = (last[0][col("u_max")] / u0, last[0][col("momentum_flux")] / (u0 * u0 * b));
    eprintln!("jet.csv at 1 b, t = {t_end} s: u_max {u:.3} U0, momentum flux {j:.3} U0^2 b");
    assert!((0.8..1.3).contains(&u), "u_max {u} U0 at 1 b");
    assert!((0.5..1.5).contains(&j), "momentum flux {j} U0^2 b at 1 b");
    // The volume flux at 1 b against a sech^2 profile of the section's own u_max and
    // half-width, Q = 2 u_max y_half / acosh(sqrt 2) (2.33 U0 b; measured 2.08, 0.89 of it: the
    // profile there is flatter than sech^2), which a flux integrated over the wrong run or
    // against the wrong ambient would miss; the entrainment velocity between stations finite
    // (at t = 0.8 s the starting jet's Q still falls towards its front).
    let (q, ve) = (last[0][col("volume_flux")], last[1][col("entrainment_velocity")]);
    let sech2 = 2.0 * last[0][col("u_max")] * last[0][col("half_width")] / 2f64.sqrt().acosh();
    eprintln!("jet.csv at 1 b: volume flux {:.3} U0 b, {:.3} of a sech^2 profile's", q / (u0 * b), q / sech2);
    assert!((q / sech2 - 1.0).abs() < 0.25, "volume flux {q} against {sech2} m^2/s at 1 b");
    assert!(ve.is_finite(), "entrainment velocity {ve} at 2 b");

    let index = std::fs::read_to_string(dir.path().join("snapshots/index.csv")).unwrap();
    let (file, t) = index.lines().last().unwrap().split_once(',').unwrap();
    assert_eq!(t.parse::<f64>().unwrap(), t_end);
    let vtp = Path::new(file).with_extension("vtp");
    let vtk = vtkio::Vtk::import(dir.path().join("snapshots").join(&vtp))
        .unwrap_or_else(|e| panic!("vtkio cannot read {}: {e:?}", vtp.display()));
    check_vtk(&vtk.data, &rep.last);
}

/// One inline PolyData piece holding `s`: points (x, y, 0), `pressure` and `velocity` (u, v, 0).
fn check_vtk(data: &DataSet, s: &Snapshot) {
    let DataSet::PolyData { pieces, .. } = data else { panic!("not PolyData: {data:?}") };
    assert_eq!(pieces.len(), 1);
    let Piece::Inline(piece) = &pieces[0] else { panic!("not an inline piece") };
    assert_eq!(piece.num_points(), s.len());
    let points: Vec<f64> = piece.points.clone().cast_into().unwrap();
    let expected: Vec<f64> = (0..s.len()).flat_map(|i| [s.x[i], s.y[i], 0.0]).collect();
    assert!(points == expected, "the points are not the particles' positions");
    let array = |name: &str| -> Vec<f64> {
        let a = piece.data.point.iter().find_map(|a| match a {
            Attribute::DataArray(d) if d.name == name => Some(d.data.clone()),
            _ => None,
        });
        a.unwrap_or_else(|| panic!("no point array {name}")).cast_into().unwrap()
    };
    assert!(array("pressure") == s.p, "pressure differs from the final state's");
    let velocity: Vec<f64> = (0..s.len()).flat_map(|i| [s.u[i], s.v[i], 0.0]).collect();
    assert!(array("velocity") == velocity, "velocity differs from the final state's");
    assert!(s.p.iter().any(|p| *p != 0.0), "a pressure field to compare");
}
