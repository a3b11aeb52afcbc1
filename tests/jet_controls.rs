//! The nozzle's set-points change while a simulation runs: through the solver's API (what the
//! GUI calls) and through a schedule in the scene file, with the same result.

mod common;

use jetsph::scene;
use jetsph::sph::{Kind, Snapshot, Solver};

/// The free jet in a smaller box (8 slot widths each way), for speed.
fn free_jet(extra: &[&str]) -> scene::Scene {
    let set: Vec<&str> = common::SMALL_FREE_JET.iter().chain(extra).copied().collect();
    common::load("free-jet", &set)
}

fn count(s: &Snapshot, kind: Kind, f: impl Fn(f64, f64) -> bool) -> usize {
    (0..s.len()).filter(|&i| s.kind[i] == kind && f(s.x[i], s.y[i])).count()
}

/// Moving the slot along its wall: the wall opens in front and closes behind, the buffer fills
/// exactly the new slot, no fluid gets into the wall, and mass is booked exactly.
#[test]
fn nozzle_moves_along_its_wall() {
    let sc = free_jet(&[]);
    let mut sim = Solver::new(&sc);
    sim.run_to(0.6).unwrap();
    let before = sim.snapshot();
    let walls = count(&before, Kind::Wall, |_, _| true);
    let buffer = count(&before, Kind::Inflow, |_, _| true);
    let applied = sim.set_jet_position(0.05).unwrap();
    assert!((applied - 0.05).abs() < 1e-12, "{applied}");
    sim.run_to(1.0).unwrap();
    let middle = sim.snapshot();
    sim.run_to(1.2).unwrap();
    let after = sim.snapshot();
    let x0 = sc.domain.x[0];
    // The slot was [-0.01, 0.01] (4 lanes of dx = 5 mm) and is [0.04, 0.06].
    let in_old = |x: f64, y: f64| x < x0 && (-0.01..0.01).contains(&y);
    let in_new = |x: f64, y: f64| x < x0 && (0.04..0.06).contains(&y);
    // Half-way through the blend the old lanes still inject, slower, and the new ones have
    // opened.
    assert_eq!(count(&middle, Kind::Wall, in_new), 0);
    assert_eq!(count(&middle, Kind::Inflow, in_old), buffer);
    assert_eq!(count(&middle, Kind::Inflow, in_new), buffer);
    assert_eq!(count(&after, Kind::Wall, |_, _| true), walls, "as many wall lanes closed as opened");
    assert_eq!(count(&after, Kind::Wall, in_new), 0, "the wall opened over the new slot");
    assert_eq!(count(&after, Kind::Wall, in_old), count(&before, Kind::Inflow, in_old), "and closed behind");
    assert_eq!(count(&after, Kind::Inflow, in_new), buffer, "the buffer fills the new slot");
    assert_eq!(count(&after, Kind::Inflow, |_, _| true), buffer);
    assert_eq!(count(&after, Kind::Fluid, |x, _| x < x0), 0, "no fluid in the plate");
    let t = sim.totals();
    let initial = Solver::new(&sc).totals().mass;
    let balance = initial + sim.mass_in() - sim.mass_out() - t.mass;
    assert!(balance.abs() < 1e-9 * initial, "mass balance {balance}");
    // The whole new slot injects at the set velocity.
    let us: Vec<f64> =
        (0..after.len()).filter(|&i| after.kind[i] == Kind::Inflow).map(|i| after.u[i]).collect();
    assert!(us.iter().all(|u| (u - 0.1).abs() < 1e-12), "{:?}", &us[..3]);
}

/// A faster jet raises the sound speed by the rule c0 = mach_factor max(u_ref, U_peak, sqrt(g H)), here 10 U0 as soon as its set-point
/// is given (the blend's faster end counts), the buffer reaches the new speed after the blend,
/// and a slower jet lowers c0 again once blended in.
#[test]
fn jet_velocity_follows_its_set_point() {
    let sc = free_jet(&[]);
    let mut sim = Solver::new(&sc);
    assert!((sim.c0() - 1.0).abs() < 1e-12);
    sim.run_to(0.6).unwrap();
    sim.set_jet_velocity(0.3).unwrap();
    sim.run_to(0.65).unwrap();
    assert!((sim.c0() - 3.0).abs() < 1e-12, "c0 = {}", sim.c0());
    sim.run_to(1.2).unwrap();
    let s = sim.snapshot();
    let us: Vec<f64> = (0..s.len()).filter(|&i| s.kind[i] == Kind::Inflow).map(|i| s.u[i]).collect();
    assert!(us.iter().all(|u| (u - 0.3).abs() < 1e-12), "{:?}", &us[..3]);
    assert_eq!(sim.jet_exit_speed(), Some(0.3));
    sim.set_jet_velocity(0.1).unwrap();
    sim.run_to(1.5).unwrap();
    assert!((sim.c0() - 3.0).abs() < 1e-12, "c0 holds while the jet slows: {}", sim.c0());
    sim.run_to(1.8).unwrap();
    assert!((sim.c0() - 1.0).abs() < 1e-12, "c0 back to 1 m/s: {}", sim.c0());
}

/// A schedule in the scene file does what the same calls do at the same times: the runs are
/// bit-identical (the GUI's saved scenes replay this way).
#[test]
fn schedule_replays_api_calls() {
    let schedule = "jet.schedule=[{t=0.3,velocity=0.2},{t=0.5,position=0.04}]";
    let mut a = Solver::new(&free_jet(&[schedule]));
    a.run_to(1.1).unwrap();
    let mut b = Solver::new(&free_jet(&[]));
    b.run_to(0.3).unwrap();
    b.set_jet_velocity(0.2).unwrap();
    b.run_to(0.5).unwrap();
    b.set_jet_position(0.04).unwrap();
    b.run_to(1.1).unwrap();
    let (sa, sb) = (a.snapshot(), b.snapshot());
    assert_eq!(a.steps(), b.steps());
    assert_eq!(sa.x, sb.x);
    assert_eq!(sa.u, sb.u);
    assert_eq!(sa.tracer, sb.tracer);
    assert!((a.jet_position().unwrap() - 0.04).abs() < 1e-12);
}

/// Bad set-points are refused with a message; positions are clamped to the slot's range.
#[test]
fn set_points_are_checked() {
    let sc = free_jet(&[]);
    let mut sim = Solver::new(&sc);
    assert!(sim.set_jet_velocity(f64::NAN).unwrap_err().contains("> 0 m/s"));
    let top = sim.set_jet_position(10.0).unwrap();
    let [_, hi] = sc.jet_position_range().unwrap();
    assert!(top <= hi + 1e-12 && top > hi - 0.004, "{top}");
    let mut none = Solver::new(&scene::load("hydrostatic", &[]).unwrap().scene);
    assert!(none.set_jet_velocity(0.2).unwrap_err().contains("no nozzle"));
}
