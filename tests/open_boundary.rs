//! Open boundaries: inflow and outflow buffers on the `open-channel` scene, and the free jet's
//! pressure sides.

use jetsph::diagnostics::reference;
use jetsph::headless::{self, RunOptions};
use jetsph::scene;

/// Ten flow-through times of uniform channel flow through an inflow and an outflow buffer: mass
/// booked exactly; over the last flow-through time flow in equals flow out (measured 0.00 %
/// apart, bound 1 %); particle count and kinetic energy steady over the second half (0.00 %,
/// bound 1 %); the mean depth within 1 % of H at every output (at most 0.50 % above);
/// each 0.1 m slab's surface level (its highest particle plus dx/2, which moves in steps of a
/// fraction of dx = 10 % of H) within 2 % of H (1.6 % above behind the inlet).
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
/// of the sides' 0 (measured -0.006 Pa; with the corners beside the outlet left out of the
/// strips, 15.7 mm/s and -0.49 Pa).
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

/// Sides that carry the jet's entrainment flow (`entrainment = k` on a pressure zone): the
/// free jet's box in the study's size (20 b x 12 b), its top and bottom entraining, run past
/// their start-up blend (2 L / U0 = 8 s) to 8.5 s. The fluid stays whole (count within 2 %;
/// measured 1.0104) and mass is booked exactly; every strip particle on those sides moves with
/// `Entrainment::strip_velocity` (K = 0.79 U0^2 b) within 1 % of the flow's speed (measured
/// 5.2e-5); the volume flux they carry across each side, sum u_n dx^2 / L, is the imposed one
/// within 5 % (measured 0.976 of it).
#[test]
fn entraining_sides_carry_the_jets_entrainment_flow() {
    use jetsph::diagnostics::reference::FREE_JET_BOX;
    use jetsph::sph::open_boundary::Entrainment;
    use jetsph::sph::{Kind, Solver};
    let mut set: Vec<String> = FREE_JET_BOX.iter().map(|s| s.to_string()).collect();
    set.push(
        "pressure=[{side=\"right\"},{side=\"bottom\",entrainment=0.79},{side=\"top\",entrainment=0.79}]"
            .into(),
    );
    let sc = scene::load("free-jet", &set).unwrap().scene;
    let (dx, y_top, x_end) = (sc.resolution.dx, sc.domain.y[1], sc.domain.x[1]);
    let depth = sc.layers_depth();
    let mut sim = Solver::new(&sc);
    let start = sim.totals();
    sim.run_to(8.5).unwrap();
    let s = sim.snapshot();
    let end = sim.totals();
    let (n0, n) = (start.n_fluid as f64, end.n_fluid as f64);
    let balance = start.mass + sim.mass_in() - sim.mass_out() - end.mass;
    assert!(balance.abs() < 1e-9 * start.mass, "mass balance {balance}");
    assert!((n / n0 - 1.0).abs() < 0.02, "fluid count {n} against {n0}");
    let exit = sim.jet_exit().unwrap();
    let (u0, nu) = (sc.jet.as_ref().unwrap().velocity, sc.fluid.nu.unwrap());
    let flow = Entrainment::new(exit.centre, exit.direction, 0.79 * u0 * u0 * exit.width, nu);
    let (mut worst, mut count) = (0.0f64, 0);
    // Inward volume flux per side from the strip's first row of lanes (x within the side).
    let mut pushed = [0.0; 2];
    for i in 0..s.len() {
        let (x, y) = (s.x[i], s.y[i]);
        if s.kind[i] != Kind::Outflow || y.abs() < y_top || x > x_end {
            continue;
        }
        let [fu, fv] = flow.strip_velocity(x, y);
        let miss = (s.u[i] - fu).hypot(s.v[i] - fv) / flow.velocity(x, y)[0].hypot(flow.velocity(x, y)[1]);
        worst = worst.max(miss);
        count += 1;
        // Each strip particle holds dx^2 of the strip, depth L: its share of the flux across
        // the side is u_n dx^2 / L.
        pushed[usize::from(y > 0.0)] += -s.v[i] * y.signum() * dx * dx / depth;
    }
    // What the strips should push in: the imposed flow's normal part over the side's lanes
    // (at the strip's mid-depth); and the potential flow's own, psi at the side's ends
    // (0 at the plate, A r^(1/3) cos(theta/3 + pi/3) at the far corner), which the wall's
    // boundary layer trims.
    let lanes = ((x_end - sc.domain.x[0]) / dx).round() as usize;
    let imposed: f64 = (0..lanes)
        .map(|k| -flow.strip_velocity(sc.domain.x[0] + (k as f64 + 0.5) * dx, y_top + 0.5 * depth)[1] * dx)
        .sum();
    let (xr, yr) = (x_end - exit.centre[0], y_top - exit.centre[1]);
    let theta = yr.atan2(xr);
    let psi = flow.a * xr.hypot(yr).cbrt() * (theta / 3.0 + std::f64::consts::FRAC_PI_3).cos();
    eprintln!(
        "entraining sides: {count} strip particles, worst velocity miss {worst:.2e} of the flow's speed; \
         inward flux {:.4e} and {:.4e} m^2/s against the imposed {imposed:.4e} (psi {psi:.4e}); fluid \
         count {:.4} of the start",
        pushed[0],
        pushed[1],
        n / n0
    );
    assert!(count > 100, "{count} strip particles");
    assert!(worst < 0.01, "strip velocity misses the entrainment flow by {worst} of its speed");
    for q in pushed {
        assert!((q / imposed - 1.0).abs() < 0.05, "inward flux {q} against the imposed {imposed}");
    }
}
