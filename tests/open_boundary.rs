//! Inflow and outflow buffers on the `open-channel` scene (issue 3's first target).

use jetsph::diagnostics::reference;
use jetsph::headless::{self, RunOptions};
use jetsph::scene;

/// Ten flow-through times of uniform channel flow through an inflow and an outflow buffer.
///
/// - Mass is booked exactly: initial + in - out = final (to rounding).
/// - Over the last flow-through time the mass flow in equals the flow out (measured 0.2 %
///   apart, bound 1 %), and the particle count and kinetic energy are steady over the second
///   half (measured 0.0 % and 0.01 %, bound 1 %).
/// - The mean depth, fluid volume over channel length (each particle dx^2), stays within 1 %
///   of H at every output (measured: at most 0.7 % above).
/// - The local surface level, the highest particle of each 0.1 m slab plus dx/2, stays within
///   2 % of H (measured: 1.7 % above in the two slabs behind the inlet, 0.1-1.0 % elsewhere).
///   That measure moves in steps of a fraction of dx = 10 % of H, so 2 % is twice its
///   resolution. Before the inlet left its pressure free (velocity imposed alone), the mean
///   depth drifted 1.7 % and the inlet slab's level 2.1 % above H.
#[test]
fn open_channel_holds_depth_and_flow() {
    let loaded = scene::load("open-channel", &[]).unwrap();
    let sc = &loaded.scene;
    let rep = headless::run(sc, &RunOptions::default()).unwrap();
    assert!(rep.instability.is_none(), "{:?}", rep.instability);
    let s = &rep.summary;
    let balance = s.mass_initial + s.mass_in - s.mass_out - s.mass_final;
    assert!(balance.abs() < 1e-9 * s.mass_initial, "mass balance {balance}");
    assert!(s.mass_in > 9.0 * s.mass_initial, "ten flow-through times pass {} kg", s.mass_in);

    let at = |t: f64| rep.series.iter().find(|r| (r.t - t).abs() < 1e-9).expect("row");
    let m = reference::reference("open-channel").unwrap();
    let measured = (m.error)(sc, &rep.series, &rep.last).unwrap();
    let mismatch = measured.extra[0].1;
    eprintln!("open-channel: last second: in and out {mismatch:.4} apart");
    assert!(mismatch < 0.01, "in and out {mismatch} apart");
    let (mid, end) = (at(5.0), at(10.0));
    let dn = (end.n_fluid as f64 - mid.n_fluid as f64).abs() / mid.n_fluid as f64;
    let dk = (end.kinetic_energy - mid.kinetic_energy).abs() / mid.kinetic_energy;
    eprintln!("open-channel: t 5 -> 10 s: particles {dn:.4}, kinetic energy {dk:.4}");
    assert!(dn < 0.01 && dk < 0.01, "not steady: {dn} {dk}");

    let (h, dx) = (0.1, sc.resolution.dx);
    let worst = measured.error;
    eprintln!("open-channel: mean depth within {worst:.4} of H");
    assert!(worst < 0.01, "mean depth off by {worst}");
    for k in 0..6 {
        let x0 = 0.1 * k as f64;
        let level = jetsph::diagnostics::surface_level(&rep.last, x0, x0 + 0.1, dx);
        eprintln!("open-channel: level over [{x0:.1}, {:.1}) m: {:.4} H", x0 + 0.1, level / h);
        assert!((level / h - 1.0).abs() < 0.02, "x {x0}: level {level}");
    }
}

/// The free jet from a slot in a wall through two-way pressure boundaries, 2 s: the fluid
/// stays whole (particle count within 1 %; measured below 0.5 %) and mass is booked exactly.
/// Before the strips' particles moved along their lanes only, and without the background
/// pressure, voids grew beside the nozzle and the count fell 10 % in 4 s. (Mass in through the
/// zones is printed against the jet's own; it counts particles that cross the lines both
/// ways, so it is no measure of entrainment yet.)
#[test]
fn free_jet_stays_whole_through_pressure_zones() {
    let loaded = scene::load("free-jet", &["time.t_end=2".to_string()]).unwrap();
    let rep = headless::run(&loaded.scene, &RunOptions::default()).unwrap();
    assert!(rep.instability.is_none(), "{:?}", rep.instability);
    let s = &rep.summary;
    let balance = s.mass_initial + s.mass_in - s.mass_out - s.mass_final;
    assert!(balance.abs() < 1e-9 * s.mass_initial, "mass balance {balance}");
    let n0 = rep.series[0].n_fluid as f64;
    let worst = rep.series.iter().map(|r| (r.n_fluid as f64 / n0 - 1.0).abs()).fold(0.0, f64::max);
    // The jet's own inflow: rho0 U0 b over 2 s less half the 0.5 s ramp.
    let jet = 1000.0 * 0.1 * 0.02 * (2.0 - 0.25);
    eprintln!(
        "free-jet: particle count within {worst:.4}; mass in {:.3} kg, the jet's {jet:.3} kg",
        s.mass_in
    );
    assert!(worst < 0.01, "fluid count varied by {worst}");
}

/// Still water behind three open pressure sides stays still: the free jet's box in the study's
/// size (20 b x 12 b) with the jet at 1 mm/s (c0 and the background pressure of the 0.1 m/s
/// jet kept), 3 s. Every fluid particle stays below 2 mm/s (measured: 0.96 mm/s, the nozzle's
/// own fluid; 1.05 mm/s at the former p_b = 5 Pa) and the box's mean pressure within 0.05 Pa
/// of the sides' 0 (measured -0.006 Pa). Before the strips on the top and bottom reached into
/// the corners beside the outlet, the corners' truncated kernels let the background pressure
/// push fluid out there: 15.7 mm/s and -0.49 Pa here (measured with the corners left empty,
/// p_b = 5 Pa).
#[test]
fn still_water_behind_pressure_sides_stays_still() {
    use jetsph::diagnostics::reference::FREE_JET_BOX;
    use jetsph::sph::{Kind, Solver};
    let mut set: Vec<String> = FREE_JET_BOX.iter().map(|s| s.to_string()).collect();
    set.extend(["jet.velocity=0.001", "physics.u_ref=0.1"].map(String::from));
    let sc = scene::load("free-jet", &set).unwrap().scene;
    let mut sim = Solver::new(&sc);
    sim.run_to(3.0).unwrap();
    let s = sim.snapshot();
    let fluid: Vec<usize> = (0..s.len()).filter(|&i| s.kind[i] == Kind::Fluid).collect();
    let fastest = fluid.iter().map(|&i| s.u[i].hypot(s.v[i])).fold(0.0, f64::max);
    let mean_p = fluid.iter().map(|&i| s.p[i]).sum::<f64>() / fluid.len() as f64;
    eprintln!("still box: fastest fluid particle {:.2} mm/s, mean pressure {mean_p:.4} Pa", 1e3 * fastest);
    assert!(fastest < 2e-3, "fastest fluid particle {fastest} m/s");
    assert!(mean_p.abs() < 0.05, "mean pressure {mean_p} Pa");
}
