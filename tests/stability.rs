//! Stability where SPH methods are known to fail: pressure noise without density diffusion,
//! the tensile instability, the detection of a run going unstable, and long runs through open
//! boundaries. Each bound is stated with the numbers measured when it was set (release test
//! profile).

mod common;

use common::{load, run};
use jetsph::diagnostics::{noise, reference};
use jetsph::headless::{self, RunOptions};
use jetsph::sph::Solver;

/// Pressure noise of a still tank after 2 s: RMS of p - <p> over rho0 g H (diagnostics::noise).
fn hydrostatic_noise(set: &[&str]) -> f64 {
    let mut all = vec!["time.t_end=2.0"];
    all.extend_from_slice(set);
    let (sc, rep) = run("hydrostatic", &all);
    assert!(rep.instability.is_none(), "{set:?}: {:?}", rep.instability);
    let (dx, h) = (sc.resolution.dx, sc.resolution.dx * sc.resolution.h_over_dx);
    let depth = sc.depth();
    noise::pressure_noise(&rep.last, h, dx, sc.fluid.rho0 * 9.81 * depth)
}

/// (a) Weakly compressible SPH without density diffusion fills a still tank with
/// particle-scale pressure noise; delta-SPH's diffusion term keeps it near the level of the
/// start-up. Measured (in units of rho0 g H, alpha = 0.01): 7.0e-4 with delta-SPH, 5.85e-3
/// without (8.3 times); one step after the start 4.7e-4. At the scene's alpha = 0.05 the
/// artificial viscosity damps much of it: 5.4e-4 with, 1.12e-3 without (2.1 times), which is
/// why the test lowers alpha.
#[test]
fn pressure_noise_without_delta_far_above_delta_sph() {
    let with = hydrostatic_noise(&["fluid.alpha=0.01"]);
    let without = hydrostatic_noise(&["fluid.alpha=0.01", "physics.density_diffusion=none"]);
    eprintln!("hydrostatic (alpha 0.01): pressure noise {with:.3e} with delta-SPH, {without:.3e} without");
    assert!(without > 4.0 * with, "noise {without} without delta vs {with} with");
}

/// (b) Tensile instability: where the pressure is negative, SPH particles attract and pair up
/// (clump) unless the pressure term stays repulsive (Marrone's switch, p_b - p_a where p_a <
/// 0). The Taylor-Green vortex (50 x 50 particles) carries negative pressure in its cores until
/// t = 0.14 s; sampled every 0.02 s, the nearest-neighbour distance of the particles at p < 0
/// stays above 0.8 dx with the switch on (measured 0.847 dx) and, as this scene shows, off too
/// (0.836 dx): with shifting its lattice holds either way, so the switch is not what protects it.
/// (Without shifting the lattice fails at the stagnation points, at positive pressure: the next
/// test.)
#[test]
fn taylor_green_tension_stays_free_of_clumping_with_or_without_the_switch() {
    for switch in [true, false] {
        let set = format!("physics.tensile_switch={switch}");
        let sc = load("taylor-green", &["resolution.dx=0.02", &set]);
        assert!(sc.physics.shifting, "the scene's default");
        let mut solver = Solver::new(&sc);
        let period = [Some(sc.domain.x), Some(sc.domain.y)];
        let (mut sampled, mut worst) = (0usize, f64::INFINITY);
        for k in 1..=7 {
            solver.run_to(0.02 * k as f64).expect("stable");
            let s = solver.snapshot();
            let c = noise::clumping(&s, sc.resolution.dx, period, |i| s.p[i] < 0.0);
            if c.n > 0 {
                sampled += c.n;
                worst = worst.min(c.min);
                assert_eq!(c.below_half, 0.0, "{set}, t = {}: clumping {c:?}", s.t);
            }
        }
        eprintln!(
            "taylor-green, {set}: nearest neighbour at p < 0 at least {worst:.3} dx over {sampled} samples"
        );
        assert!(sampled > 1000, "{set}: too little negative pressure to test: {sampled}");
        assert!(worst > 0.8, "{set}: clumping at p < 0: nearest neighbour {worst} dx");
    }
}

/// Without particle shifting the Taylor-Green lattice degrades at the stagnation points
/// (compression along one axis, stretching along the other): the smallest nearest-neighbour
/// distance falls to 0.46 dx by t = 0.18 s and the density bound breaks at t = 0.19 s (measured,
/// 50 x 50 particles, h/dx = 1.33). The solver must stop it there, saying what and where. (At
/// the scene's h/dx = 1.5 the lattice degrades as badly but the run survives: its decay rate
/// is 2.6 times the exact one.)
#[test]
fn taylor_green_without_shifting_is_caught_at_the_stagnation_points() {
    let (_, rep) = run(
        "taylor-green",
        &["resolution.dx=0.02", "resolution.h_over_dx=1.33", "physics.shifting=false", "time.t_end=0.3"],
    );
    let e = rep.instability.expect("the known failure happens");
    eprintln!("taylor-green without shifting: {e}");
    assert!(e.t > 0.1 && e.t < 0.25, "{e}");
    assert!(e.what.contains("density") && e.what.contains("fluid particle"), "{e}");
    // A stagnation point of u = sin(kx) cos(ky), v = -cos(kx) sin(ky): (x, y) a multiple of
    // 1/2 m, within a tenth of the box.
    let at = |v: f64| (v * 2.0 - (v * 2.0).round()).abs() < 0.2;
    let (x, y) = parse_position(&e.what);
    assert!(at(x) && at(y), "not at a stagnation point: {e}");
}

/// `(x, y)` from `... at (x, y) m ...`.
fn parse_position(what: &str) -> (f64, f64) {
    let s = &what[what.find(" at (").expect("a position") + 5..];
    let s = &s[..s.find(')').expect("closing parenthesis")];
    let (x, y) = s.split_once(", ").expect("two coordinates");
    (x.trim().parse().unwrap(), y.trim().parse().unwrap())
}

/// (c) Runs forced unstable are caught while their state is still finite, with a message
/// that names what failed first (the density bound), the particle and where it is, and the
/// command line exits with code 1 saying the same.
/// - The symplectic scheme at CFL 3 (its default is 0.25) goes unstable in an oscillating way:
///   the largest density error, 1.0-1.1 % in the first two steps, jumps to 3.8 % at step 3
///   and hovers at 3-10 % until it passes the 10 % bound at step 16 (measured), where the run
///   stops: 0.03 s of simulated time, 13 steps after the error left its 1 % band.
/// - The Verlet scheme (the default, at 0.5) at CFL 3: past 2 % at step 2, its error grows more
///   slowly and passes the bound at step 35 (measured), t = 0.065 s.
/// - A sound speed of 1 x sqrt(g H) (the rule asks for 10) breaks the bound at step 1.
#[test]
fn forced_instability_stops_within_a_few_steps_naming_what_failed() {
    let cases: [(&[&str], u64, u64); 3] = [
        (&["time.integrator=symplectic", "time.cfl=3"], 20, 15),
        (&["time.cfl=3"], 40, 35),
        (&["physics.mach_factor=1"], 1, 0),
    ];
    for (set, max_steps, max_after_onset) in cases {
        let sc = load("hydrostatic", set);
        let mut solver = Solver::new(&sc);
        let mut onset = None;
        let err = loop {
            match solver.step(f64::INFINITY) {
                Ok(()) => {
                    let e = solver.totals().max_abs_density_error;
                    if e > 0.02 && onset.is_none() {
                        onset = Some(solver.steps());
                    }
                    assert!(solver.steps() < 200, "{set:?}: did not go unstable");
                }
                Err(e) => break e,
            }
        };
        let onset = onset.unwrap_or(err.step);
        eprintln!("{set:?}: density error past 2 % at step {onset}, stopped at step {}: {err}", err.step);
        assert!(err.step <= max_steps, "{set:?}: stopped at step {}", err.step);
        assert!(err.step - onset <= max_after_onset, "{set:?}: {} steps after the onset", err.step - onset);
        assert!(err.what.contains("density") && err.what.contains("from rho0"), "{err}");
        assert!(err.what.contains("fluid particle") && err.what.contains(") m"), "{err}");
        let snap = solver.snapshot();
        assert!(snap.rho.iter().chain(&snap.u).chain(&snap.x).all(|v| v.is_finite()), "caught before NaN");

        let mut args = vec!["hydrostatic", "--no-window", "-q", "--threads", "1"];
        set.iter().for_each(|s| args.extend(["--set", s]));
        let out = common::jetsph(&args);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{stderr}");
        assert!(stderr.contains(&format!("error: {err}")), "the CLI names the same failure: {stderr}");
    }
}

/// A box that empties through its open sides is stopped, though each particle that leaves
/// does so legitimately: the still tank with its bed opened falls out freely, and half its
/// fluid has left when the column has dropped a quarter of its 0.5 m depth, at
/// t = sqrt(0.5 m / g) = 0.226 s (measured: stopped at 0.2265 s, 624 of 1250 particles left).
/// (A free jet at zero background pressure with the tensile switch drained to 6 % of its fluid
/// over 30 s and ran on to its end before this check.)
#[test]
fn draining_box_is_stopped() {
    let (_, rep) = run("hydrostatic", &["domain.bottom=open", "time.t_end=1.0"]);
    let err = rep.instability.expect("a draining box is unstable");
    assert!(err.what.contains("draining"), "{err}");
    assert!((err.t - (0.5f64 / 9.81).sqrt()).abs() < 0.02, "stopped at t = {}", err.t);
}

/// (d) Uniform channel flow for `n` flow-through times (L / U = 1 s): no instability, fluid
/// mass and mean depth within 1 % of their initial values at every output, mass booked
/// exactly, and in/out flow rates matched over the last flow-through time.
fn channel_long_run(n: f64) {
    let t_end = format!("time.t_end={n:?}");
    let (sc, rep) = run("open-channel", &[&t_end, "output.every=0.5"]);
    assert!(rep.instability.is_none(), "{:?}", rep.instability);
    let m0 = rep.series[0].mass_total;
    let mass_drift = rep.series.iter().map(|r| (r.mass_total / m0 - 1.0).abs()).fold(0.0, f64::max);
    let r = reference::reference("open-channel").unwrap();
    let m = (r.error)(&sc, &rep.series, &rep.last).unwrap();
    let (depth_drift, mismatch) = (m.error, m.extra[0].1);
    let s = &rep.summary;
    let balance = s.mass_initial + s.mass_in - s.mass_out - s.mass_final;
    let levels: Vec<f64> = (0..6)
        .map(|k| {
            jetsph::diagnostics::surface_level(
                &rep.last,
                0.1 * k as f64,
                0.1 * (k + 1) as f64,
                sc.resolution.dx,
            ) / 0.1
        })
        .collect();
    eprintln!(
        "open-channel, {n} flow-through times: mass drift {mass_drift:.4}, mean depth drift {depth_drift:.4}, \
         in/out mismatch {mismatch:.4}, surface levels / H at the end {levels:.3?}, {:.0} s wall",
        s.wall_time_s
    );
    assert!(balance.abs() < 1e-9 * s.mass_initial, "mass balance {balance}");
    assert!(mass_drift < 0.01, "mass drifted {mass_drift}");
    assert!(depth_drift < 0.01, "mean depth drifted {depth_drift}");
    assert!(mismatch < 0.01, "flow in and out {mismatch} apart");
}

/// Three flow-through times, in CI. Measured: mass and mean depth 0.50 % above the start
/// (the channel fills a little in its first second), flow in and out matched to 0.00 %,
/// surface levels 0.999-1.014 H; 10 s wall on two busy cores.
#[test]
fn open_channel_three_flow_through_times() {
    channel_long_run(3.0);
}

/// Fifty flow-through times (61 s on two cores). Measured: mass and mean depth 0.50 % above
/// the start (it fills a little in its first second, then holds), flow in and out matched over
/// the last flow-through time to 0.00 %, surface levels at the end 1.001-1.016 H (the 1.6 % in
/// the two slabs behind the inlet; symplectic 1.001-1.017 H). Before the volume relaxation:
/// 0.67 % (0.50 % after 3 and 10 flow-through times), the same levels.
#[test]
#[ignore = "slow tier: 50 flow-through times"]
fn open_channel_fifty_flow_through_times() {
    channel_long_run(50.0);
}

/// Mean water level over `|x|` in `[lo, hi)` (both sides of the jet): the fluid volume there,
/// N dx^2 (each fluid particle holds its lattice volume), over the strips' length.
fn mean_level(s: &jetsph::sph::Snapshot, dx: f64, lo: f64, hi: f64) -> f64 {
    let n = (0..s.len())
        .filter(|&i| s.kind[i] == jetsph::sph::Kind::Fluid && (lo..hi).contains(&s.x[i].abs()))
        .count();
    n as f64 * dx * dx / (2.0 * (hi - lo))
}

/// Mean height of the free surface over `[x0, x1)`: the top fluid particle's height plus dx / 2
/// in each column 2 dx wide, averaged. Unlike a particle count this sees the space the
/// particles take up, so it sinks if they crowd closer than their densities say.
fn surface_height(s: &jetsph::sph::Snapshot, dx: f64, x0: f64, x1: f64) -> f64 {
    let n = ((x1 - x0) / (2.0 * dx)).round() as usize;
    let w = (x1 - x0) / n as f64;
    let sum: f64 = (0..n)
        .map(|k| jetsph::diagnostics::surface_level(s, x0 + k as f64 * w, x0 + (k + 1) as f64 * w, dx))
        .sum();
    sum / n as f64
}

/// (d) The vertical jet in the shallow tank (H = 0.2 m, U0 = 1 m/s, open ends at the
/// hydrostatic pressure) for `n` flow-through times L / U0, the tank's length over the jet's
/// speed (1 s; the open channel's is its length over its speed): no instability, mass booked
/// exactly, the fluid particle count within 1 % of its start, and the water level, the free
/// surface's mean height over the whole tank, within 1 % of H at every 0.5 s. Also reported,
/// not bounded: the mean level far from the jet (0.25 m <= |x| < 0.45 m, 12.5-22.5 b out,
/// short of the ends' strips), which stands 1-2 % low under the surface currents,
/// and the jet fluid's front (tracer >= 0.5) and when it first reaches the ends.
fn tank_bottom_jet_long_run(n: f64) {
    let sc0 = load("tank-bottom-jet", &[]);
    let [x0, x1] = sc0.domain.x;
    let jet = sc0.jet.as_ref().expect("the tank has a jet");
    let flow_through = (x1 - x0) / jet.velocity;
    let t_end = format!("time.t_end={:?}", n * flow_through);
    let sc = load("tank-bottom-jet", &[&t_end, "output.every=0.5", "output.snapshots=false"]);
    let (dx, depth, xj) = (sc.resolution.dx, 0.2, jet.position);
    // (t, surface height, far level, jet fluid's front |x - x_jet|)
    let mut levels = Vec::new();
    let rep = headless::run_observed(&sc, &RunOptions::default(), 0.5, &mut |s: &Solver| {
        let snap = s.snapshot();
        let front = (0..snap.len())
            .filter(|&i| snap.kind[i] == jetsph::sph::Kind::Fluid && snap.tracer[i] >= 0.5)
            .map(|i| (snap.x[i] - xj).abs())
            .fold(0.0, f64::max);
        levels.push((s.time(), surface_height(&snap, dx, x0, x1), mean_level(&snap, dx, 0.25, 0.45), front));
        Ok(())
    })
    .expect("run");
    let n0 = rep.series[0].n_fluid as f64;
    let count_drift = rep.series.iter().map(|r| (r.n_fluid as f64 / n0 - 1.0).abs()).fold(0.0, f64::max);
    let worst = |f: fn(&(f64, f64, f64, f64)) -> f64| {
        levels
            .iter()
            .map(|l| (l.0, f(l) / depth))
            .max_by(|a, b| (a.1 - 1.0).abs().total_cmp(&(b.1 - 1.0).abs()))
            .unwrap()
    };
    let (t_worst, level_worst) = worst(|l| l.1);
    let (t_far, far_worst) = worst(|l| l.2);
    let reach = (x1 - xj).min(xj - x0) - 2.0 * dx;
    let arrival = levels.iter().find(|l| l.3 >= reach).map(|l| l.0);
    let every = (5.0 * flow_through / 0.5).round().max(1.0) as usize;
    let counts: Vec<f64> = rep.series.iter().step_by(every).map(|r| r.n_fluid as f64 / n0).collect();
    let lv: Vec<f64> = levels.iter().step_by(every).map(|l| l.1 / depth).collect();
    let far: Vec<f64> = levels.iter().step_by(every).map(|l| l.2 / depth).collect();
    let fronts: Vec<f64> = levels.iter().take(13).map(|l| l.3).collect();
    let s = &rep.summary;
    let balance = s.mass_initial + s.mass_in - s.mass_out - s.mass_final;
    eprintln!(
        "tank-bottom-jet, {n} flow-through times ({} s): {:?}; every {} s: fluid count / start {counts:.4?} (worst \
         drift {count_drift:.4}), surface height / H {lv:.4?} (worst {level_worst:.4} at t = {t_worst:.1} s), far \
         level / H {far:.4?} (worst {far_worst:.4} at t = {t_far:.1} s); jet fluid's front every 0.5 s to 6 s \
         {fronts:.3?} m, at the ends ({reach:.3} m) first at {arrival:?} s; mass balance {balance:.2e} kg/m; \
         {} steps, {:.0} s wall",
        n * flow_through,
        s.message,
        5.0 * flow_through,
        s.steps,
        s.wall_time_s
    );
    assert!(rep.instability.is_none(), "{:?}", rep.instability);
    assert!(balance.abs() < 1e-9 * s.mass_initial, "mass balance {balance}");
    assert!(count_drift < 0.01, "fluid particle count drifted {count_drift}");
    assert!((level_worst - 1.0).abs() < 0.01, "water level {level_worst} H at t = {t_worst} s");
}

/// The tank's pressure noise away from the jet, as the RMS over 2 cm cells of each cell's mean
/// pressure's standard deviation in time (diagnostics::noise::CellNoise), in the cells at
/// 0.24-0.40 m to each side of the axis below y = 0.16 m, over 61 states at t = 0.8-1.4 s, over
/// the jet's dynamic pressure rho0 U0^2 / 2 = 500 Pa. Undamped, the tank's acoustic modes (bed
/// to surface, 18 and 55 Hz, and end to end) ring at 62 Pa (12.5 %); the scene's acoustic
/// damping (gamma = 100 / s) takes that to 12.9 Pa (2.6 %). Measured 2026-12-22.
fn tank_noise(set: &[&str]) -> f64 {
    let sc = load("tank-bottom-jet", set);
    let u0 = sc.jet.as_ref().unwrap().velocity;
    let mut sim = Solver::new(&sc);
    let mut cells = [
        noise::CellNoise::new([-0.4, -0.24], [0.0, 0.16], 0.02),
        noise::CellNoise::new([0.24, 0.4], [0.0, 0.16], 0.02),
    ];
    let (t0, t1, n) = (0.8, 1.4, 60);
    for k in 0..=n {
        sim.run_to(t0 + (t1 - t0) * k as f64 / n as f64).unwrap();
        let snap = sim.snapshot();
        cells.iter_mut().for_each(|c| c.add(&snap));
    }
    let [(l, nl), (r, nr)] = cells.map(|c| c.rms());
    assert_eq!((nl, nr), (64, 64), "every cell held water throughout");
    ((l * l + r * r) / 2.0).sqrt() / (0.5 * sc.fluid.rho0 * u0 * u0)
}

/// (e) The acoustic damping takes the tank's ringing out: the noise of [`tank_noise`] below
/// 5 % of the jet's dynamic pressure with it, above 10 % without (about 20 s).
#[test]
fn acoustic_damping_quiets_the_tank() {
    let damped = tank_noise(&[]);
    let undamped = tank_noise(&["physics.acoustic_damping=0"]);
    eprintln!(
        "tank-bottom-jet: pressure noise {:.2} % damped, {:.2} % undamped",
        100.0 * damped,
        100.0 * undamped
    );
    assert!(damped < 0.05, "damped: {damped}");
    assert!(undamped > 0.10, "undamped: {undamped}");
}

/// Shifting beside a buffer: a free jet with shifting on (K = 12) runs through its start.
/// Shifted against the inflow buffer's imposed lattice, a particle just past the inlet was
/// pushed back through the nozzle plate at t = 0.205 s (step 125); with buffers' neighbours
/// left unshifted the run reaches 1 s (about 12 s wall).
#[test]
fn shifting_leaves_buffers_alone() {
    let (_, rep) = run(
        "free-jet",
        &["time.t_end=1.0", "output.every=0.5", "physics.shifting=true", "physics.shifting_strength=12"],
    );
    assert!(rep.instability.is_none(), "{:?}", rep.instability);
}

/// Fifty flow-through times L / U0 (50 s). Measured with the symplectic scheme (about an hour on
/// two cores): stable to 50 s, the count 0.9959-1.0023 of its start, the level 0.9919-1.0033 H.
/// With the Verlet default at CFL 0.5 (861 s): the count 0.9969-1.0015, the level 0.9898-1.0000
/// H, its worst at t = 13.5 s, 0.02 % of H past its 1 % bound; at CFL 0.4 (939 s) 0.9928 H at
/// worst. At the scene's CFL 0.45 (2026-12-22, one thread, 4394 s beside other work): the count
/// within 0.30 %, the level 0.9921-1.0000 H (worst at t = 43.5 s), the far level 0.9825 H at
/// worst, mass booked to 5.5e-12 kg/m. Under the scene's dual-criteria stepping at CFL 0.45
/// (2026-12-22, 408 s on two cores): with tau = 700 h / c0 the count within 0.41 %, the level
/// 0.9906-1.0000 H (worst at t = 12 s), the far level 0.9831 H at worst, mass booked to
/// 1.1e-11 kg/m; with tau = 1000 the level reached 0.9896 H at t = 9.5 s. At the scene's CFL
/// 0.55 (2026-12-22, 321 s on two cores): the count within 0.42 %, the level 0.9907-1.0000 H
/// (worst at t = 47.5 s), the far level 0.9816 H at worst, mass booked to 2.3e-11 kg/m. (Measurements:
/// docs/notes/2026-12-21-tank-long-run.md, docs/notes/2026-12-22-tank-cfl.md,
/// docs/notes/2026-12-22-dual-criteria.md.)
#[test]
#[ignore = "slow tier: 50 flow-through times, about 6 minutes"]
fn tank_bottom_jet_fifty_flow_through_times() {
    tank_bottom_jet_long_run(50.0);
}

/// The free jet's study box (20 b x 12 b, diagnostics::reference::FREE_JET_BOX) and `set`.
fn free_jet_small(set: &[&str]) -> Vec<String> {
    reference::FREE_JET_BOX.iter().chain(set).map(|s| s.to_string()).collect()
}

/// (a) The same in a jet: the free jet (Re = 30, physical viscosity, no artificial viscosity
/// to damp the acoustic noise) in its small box for 2 s. Interior pressure noise over the
/// jet's dynamic pressure rho0 U0^2 / 2: measured 3.35e-2 with delta-SPH, 0.247 without
/// (7.4 times; 3.16e-2 and 0.224 at p_b = 5 Pa); both runs 10 s wall on two cores.
#[test]
fn jet_pressure_noise_without_delta_far_above_delta_sph() {
    let noise_of = |set: &[&str]| {
        let set = free_jet_small(set);
        let set: Vec<&str> = set.iter().map(String::as_str).collect();
        let (sc, rep) = run("free-jet", &set);
        assert!(rep.instability.is_none(), "{set:?}: {:?}", rep.instability);
        let (dx, h) = (sc.resolution.dx, sc.resolution.dx * sc.resolution.h_over_dx);
        let u0 = sc.jet.as_ref().unwrap().velocity;
        noise::pressure_noise(&rep.last, h, dx, 0.5 * sc.fluid.rho0 * u0 * u0)
    };
    let with = noise_of(&["time.t_end=2.0"]);
    let without = noise_of(&["time.t_end=2.0", "physics.density_diffusion=none"]);
    eprintln!(
        "free-jet (2 s): pressure noise {with:.3e} with delta-SPH, {without:.3e} without (rho0 U0^2 / 2)"
    );
    assert!(without > 4.0 * with, "noise {without} without delta vs {with} with");
}

/// `jetsph ARGS` (the built binary): (exit code, stderr).
fn cli(args: &[&str]) -> (Option<i32>, String) {
    let out = common::jetsph(args);
    (out.status.code(), String::from_utf8_lossy(&out.stderr).into_owned())
}

/// The coflow jet in a 0.3 m channel (15 b), for short runs.
const COFLOW_SHORT: [&str; 2] = ["domain.x=[0.0,0.3]", "fluid.blocks=[{x=[0.0,0.3],y=[0.0,0.2]}]"];

/// (b) High Mach: a jet faster than the scene's `physics.u_ref` (coflow-jet: u_ref = 0.1 m/s
/// is the current; its jet is 0.3 m/s) keeps the rule c0 >= mach_factor max|u| (10 here) by itself. At
/// 0.6 m/s from the start the solver's c0 is 6 m/s, not 10 u_ref = 1 m/s; raised to 0.6 m/s
/// during a run (a schedule) c0 goes from 3 to 6 m/s and the headless run says so in a
/// `note:` line. The fluid's largest speed stays under 1.1 c0 / 10 (the jet overshoots U0 a
/// little): measured 0.1083, max|u| = 0.65 m/s, 8 % above U0 = 0.6 m/s, so
/// the rule holds on the imposed speed and to 8 % on the flow's.
#[test]
fn fast_jet_raises_the_sound_speed_with_a_note() {
    let mut set: Vec<&str> = COFLOW_SHORT.to_vec();
    set.extend(["jet.velocity=0.6", "time.t_end=0.8", "output.every=0.1"]);
    let (sc, rep) = run("coflow-jet", &set);
    assert!(rep.instability.is_none(), "{:?}", rep.instability);
    assert!(sc.physics.u_ref * sc.physics.mach_factor < 2.0, "u_ref alone would give c0 = 1 m/s");
    assert!((rep.summary.c0 - 6.0).abs() < 1e-9, "c0 = {}", rep.summary.c0);
    let mach = rep.series.iter().map(|r| r.max_speed / r.c0).fold(0.0, f64::max);
    eprintln!("coflow-jet at 0.6 m/s: c0 = {} m/s, largest max|u| / c0 = {mach:.4}", rep.summary.c0);
    assert!(mach < 0.11, "Mach number {mach} with c0 = {}", rep.summary.c0);

    let mut args = vec!["coflow-jet", "--no-window", "-q", "--threads", "1", "--t-end", "0.2"];
    for s in COFLOW_SHORT.iter().chain(&["jet.schedule=[{t=0.1,velocity=0.6}]"]) {
        args.extend(["--set", s]);
    }
    let (code, stderr) = cli(&args);
    eprintln!("{stderr}");
    assert_eq!(code, Some(0), "{stderr}");
    let note = stderr.lines().find(|l| l.starts_with("note: ") && l.contains("sound speed c0 = "));
    let note = note.unwrap_or_else(|| panic!("no note on the sound speed: {stderr}"));
    assert!(note.contains("c0 = 6.0000 m/s (was 3.0000)"), "{note}");
}

/// (b) A scene that breaks the rule on purpose (`physics.mach_factor` below 10) runs, with a
/// `warning:` line naming the field and the density error to expect.
#[test]
fn low_mach_factor_is_warned_about() {
    let mut args = vec!["coflow-jet", "--no-window", "-q", "--threads", "1", "--t-end", "0.01"];
    for s in COFLOW_SHORT.iter().chain(&["physics.mach_factor=8"]) {
        args.extend(["--set", s]);
    }
    let (code, stderr) = cli(&args);
    assert_eq!(code, Some(0), "{stderr}");
    let w: Vec<&str> = stderr.lines().filter(|l| l.starts_with("warning: ")).collect();
    assert_eq!(w.len(), 1, "{stderr}");
    assert!(w[0].contains("physics.mach_factor = 8") && w[0].contains("2 %"), "{}", w[0]);
    let (_, quiet) = cli(&["coflow-jet", "--no-window", "-q", "--threads", "1", "--t-end", "0.01"]);
    assert!(!quiet.contains("warning:"), "the scene's own mach_factor is not warned about: {quiet}");
}

/// (c) Too coarse: a slot of fewer than 4 particle spacings (the free jet's b = 2 cm at
/// dx = 1 cm, 2 dx) is refused before anything runs: exit code 2, one line naming `jet.width`,
/// the reason and the largest dx that would do.
#[test]
fn slot_under_four_spacings_is_refused() {
    for (dx, lanes) in [("0.01", "2.00"), ("0.006666666666666667", "3.00")] {
        let set = format!("resolution.dx={dx}");
        let (code, stderr) = cli(&["free-jet", "--no-window", "-q", "--set", &set]);
        assert_eq!(code, Some(2), "{stderr}");
        assert_eq!(stderr.trim_end().lines().count(), 1, "not one line: {stderr}");
        assert!(stderr.starts_with("error: ") && stderr.contains("jet.width"), "{stderr}");
        assert!(
            stderr.contains(&format!("{lanes} particle spacings")) && stderr.contains("dx <= 0.005 m"),
            "{stderr}"
        );
        assert!(!stderr.contains("  "), "a garbled message: {stderr}");
    }
}
