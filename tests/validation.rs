//! Validation of the headless solver against exact solutions and published data.
//! Each tolerance is stated with the error measured when it was set (release test profile).

mod common;

use jetsph::diagnostics::{self, reference};
use jetsph::headless::{self, RunOptions, RunReport};
use jetsph::scene;

/// The scene's error as the study computes it (diagnostics::reference).
fn measure(sc: &scene::Scene, rep: &RunReport) -> reference::Measured {
    let r = reference::reference(&sc.name).expect("a validation scene");
    (r.error)(sc, &rep.series, &rep.last).expect("measure")
}

/// [`common::run`], which must end stable.
fn run(case: &str, set: &[&str]) -> (scene::Scene, RunReport) {
    let (sc, report) = common::run(case, set);
    assert!(report.instability.is_none(), "{case}: {:?}", report.instability);
    (sc, report)
}

/// A still tank 0.5 m deep after 2 s: pressure RMS error 0.44 % of rho0 g H and largest
/// speed 0.37 % of sqrt(g H) (0.40 % before the volume relaxation; h/dx = 1.5, dx = H / 25);
/// bound 1 % each.
/// Every fluid particle stays in the tank (the solver stops a run on any that leaves).
#[test]
fn hydrostatic_pressure_matches_rho_g_depth() {
    let (sc, rep) = run("hydrostatic", &[]);
    let m = measure(&sc, &rep);
    let (p_err, v_err) = (m.error, m.extra[0].1);
    eprintln!("hydrostatic: pressure RMS error {:.4} of rho0 g H, max speed {:.4} of sqrt(gH)", p_err, v_err);
    assert!(p_err < 0.01, "pressure error {p_err}");
    assert!(v_err < 0.01, "speed {v_err}");
    assert_eq!(rep.summary.particles_fluid_final, rep.series[0].n_fluid);
    assert!(rep.summary.mass_balance_error.abs() < 1e-9 * rep.summary.mass_initial);
}

/// Poiseuille's observed orders' bounds, 10 -> 20 and 20 -> 40 across: about 0.35 each side of
/// those measured (1.56 and 0.92).
const POIS_ORDER: [std::ops::Range<f64>; 2] = [1.2..1.9, 0.6..1.3];
/// Taylor-Green's observed order's bounds at h/dx = 1.33, 25 -> 50 particles: about 0.3 each
/// side of that measured (1.42; the symplectic scheme's is 0.64).
const TG_ORDER: std::ops::Range<f64> = 1.1..1.75;

fn poiseuille_error(dx: Option<f64>) -> f64 {
    // The periodic length follows dx (the study's resize rule: 20 dx).
    let base = scene::load("poiseuille", &[]).unwrap().scene;
    let set = dx.map(|d| reference::poiseuille_resize(&base, d)).unwrap_or_default();
    let set: Vec<&str> = set.iter().map(|s| s.as_str()).collect();
    let (sc, rep) = run("poiseuille", &set);
    measure(&sc, &rep).error
}

/// Steady Poiseuille profile at the scene's 20 particles across: relative L2 error 0.86 % when
/// set (Morris viscosity, no-slip ghosts fitted linearly at the mirror points, h/dx = 1.5);
/// bound 1 %. At 40 across 0.46 % (u_max 0.43 % high: the viscous sum's lattice
/// factor 0.997). At h/dx = 1.33 that factor (0.98) makes it 2.6 %; with Shepard-averaged
/// ghosts the walls dragged as if 0.12-0.15 dx inside the fluid (3.2 % here, 1.8 % at 40).
#[test]
fn poiseuille_profile_within_one_percent() {
    let e = poiseuille_error(None);
    eprintln!("poiseuille: L2 relative error {e:.4}");
    assert!(e < 0.01, "error {e}");
}

/// Errors fall as dx shrinks, 10, 20 and 40 particles across, at observed orders within
/// `POIS_ORDER` (measured: errors 2.54 %, 0.86 %, 0.46 %, orders 1.56 and 0.92; 5 s).
#[test]
fn poiseuille_converges() {
    let w = 0.001;
    let dxs = [w / 10.0, w / 20.0, w / 40.0];
    let errs: Vec<f64> = dxs.iter().map(|&d| poiseuille_error(Some(d))).collect();
    for i in 0..2 {
        let order = diagnostics::observed_order(dxs[i], errs[i], dxs[i + 1], errs[i + 1]);
        eprintln!(
            "poiseuille: dx {:.2e} -> {:.2e}: error {:.4} -> {:.4}, order {order:.2}",
            dxs[i],
            dxs[i + 1],
            errs[i],
            errs[i + 1]
        );
        assert!(errs[i + 1] < errs[i], "no convergence: {errs:?}");
        assert!(POIS_ORDER[i].contains(&order), "order {order:.2} out of {:?}", POIS_ORDER[i]);
    }
}

fn taylor_green_rate_error(set: &[&str]) -> f64 {
    let (sc, rep) = run("taylor-green", set);
    measure(&sc, &rep).error
}

/// Taylor-Green vortex at Re = 100, the scene's 50 x 50 particles at h/dx = 1.5, t in
/// [0, 0.5]: the fitted decay rate of the kinetic energy is 0.71 % below 16 pi^2 / Re (0.68 %
/// before the volume relaxation; 0.6-0.9 % over CFL 0.125-1 and shifting strengths 6-24: the
/// weak compressibility's floor); bound 1 %. With the viscous sum's former regularisation
/// |r|^2 + 0.01 h^2 the rate was 2 % slow; with Sun et al.'s shifting strength (K = 1),
/// 3.7 % fast. Without particle shifting the lattice degrades (the rate 2.6 times exact).
#[test]
fn taylor_green_decay_rate_within_one_percent() {
    let e = taylor_green_rate_error(&[]);
    eprintln!("taylor-green: decay rate error {e:.4}");
    assert!(e < 0.01, "rate error {e}");
}

/// The symplectic scheme (`time.integrator = "symplectic"`: two evaluations a step; the vortex
/// at its scene's CFL 0.5, the tank at the scheme's 0.25, half the Verlet default) on the same vortex: decay-rate error 0.71 % (Verlet
/// 0.76 %), bound 1 %; and on the still tank: pressure RMS error 0.44 % of rho0 g H, largest
/// speed 0.37 % of sqrt(g H) (Verlet 0.44 %, 0.35 %), bounds 1 %.
#[test]
fn symplectic_keeps_taylor_green_and_the_still_tank() {
    let e = taylor_green_rate_error(&["time.integrator=symplectic"]);
    eprintln!("taylor-green, symplectic: decay rate error {e:.4}");
    assert!(e < 0.01, "rate error {e}");
    let (sc, rep) = run("hydrostatic", &["time.integrator=symplectic"]);
    let m = measure(&sc, &rep);
    let (p_err, v_err) = (m.error, m.extra[0].1);
    eprintln!(
        "hydrostatic, symplectic: pressure RMS error {p_err:.4} of rho0 g H, max speed {v_err:.4} of sqrt(gH)"
    );
    assert!(p_err < 0.01 && v_err < 0.01, "pressure error {p_err}, speed {v_err}");
    assert!(rep.summary.mass_balance_error.abs() < 1e-9 * rep.summary.mass_initial);
}

/// At h/dx = 1.33 the particles' disorder adds dissipation that falls with dx: decay-rate
/// errors at 25 x 25 and 50 x 50 particles 2.33 % -> 0.87 %, order 1.42 (2 s), within
/// `TG_ORDER` (symplectic: 1.89 % -> 1.22 %, order 0.64).
/// (At the scene's h/dx = 1.5 both sit at the 0.4-0.7 % floor.)
#[test]
fn taylor_green_converges() {
    let ns = [25usize, 50];
    let errs: Vec<f64> = ns
        .iter()
        .map(|&n| {
            let dx = format!("resolution.dx={:?}", 1.0 / n as f64);
            taylor_green_rate_error(&[dx.as_str(), "resolution.h_over_dx=1.33"])
        })
        .collect();
    let order = diagnostics::observed_order(1.0 / 25.0, errs[0], 1.0 / 50.0, errs[1]);
    eprintln!(
        "taylor-green: 25 -> 50 particles: rate error {:.4} -> {:.4}, order {order:.2}",
        errs[0], errs[1]
    );
    assert!(errs[1] < errs[0], "no convergence: {errs:?}");
    assert!(TG_ORDER.contains(&order), "order {order:.2} out of {TG_ORDER:?}");
}

/// The dam break runs to T = 3.2 without a particle crossing a wall (the solver would stop
/// it), conserves mass exactly, and its front (the foremost fluid particle,
/// `diagnostics::surge_front`), sampled every 0.01 s, only advances until it meets the far
/// wall, and stays there (within dx). Measured: it advances at every sample, by at least
/// 0.56 dx, and meets the wall at t = 0.34 s.
#[test]
fn dam_break_runs_clean() {
    let sc = common::load("dam-break", &["output.every=0.01"]);
    let dx = sc.resolution.dx;
    let mut front = Vec::new();
    let rep = headless::run_observed(&sc, &RunOptions::default(), 0.01, &mut |s| {
        front.push(diagnostics::surge_front(&s.snapshot(), dx));
        Ok(())
    })
    .unwrap();
    assert!(rep.instability.is_none(), "{:?}", rep.instability);
    assert!(rep.summary.mass_balance_error.abs() < 1e-9 * rep.summary.mass_initial);
    assert_eq!(rep.summary.particles_fluid_final, rep.series[0].n_fluid);
    assert!(rep.summary.sim_time >= sc.time.t_end - 1e-12);
    let wall = sc.domain.x[1];
    let meet = front.iter().position(|&f| f > wall - dx).expect("the front meets the far wall");
    let least = front[..=meet].windows(2).map(|w| w[1] - w[0]).fold(f64::INFINITY, f64::min);
    eprintln!(
        "dam break: {} fronts; least advance {:.3} dx before the wall, met at sample {meet}; then {:?} m",
        front.len(),
        least / dx,
        &front[meet..]
    );
    assert!(meet > 20, "met the wall at sample {meet}: {front:?}");
    assert!(least > 0.0, "the front went back by {} m: {front:?}", -least);
    assert!(front[meet..].iter().all(|&f| f > wall - dx), "the front left the wall: {front:?}");
}

/// At a / 80 the top corner of the column slides down the back wall in tension; before walls
/// stopped pulling on fluid in tension (p_a < 0) a particle crossed the wall line at t = 0.055 s.
#[test]
fn dam_break_fine_resolution_stays_out_of_walls() {
    let (_, rep) = run("dam-break", &["resolution.dx=0.003125", "time.t_end=0.07"]);
    assert_eq!(rep.summary.particles_fluid_final, rep.series[0].n_fluid);
}

/// The surge front (Z = x / a against T = t sqrt(2 g / a)) up to the far wall (Z = 4), at the
/// default a / 40, against two published references:
///
/// - Koshizuka & Oka's (1996) MPS computation of the same collapse, on the same clock: within
///   3 % over T = 0.96-2.94 (measured 1.2 %). A second method, as inviscid as this one, agrees.
/// - Martin & Moyce's (1952) measurements (their table for n^2 = 2, see assets/README.md),
///   whose column takes time to be released: with that start-up delay fitted (measured 0.26 in
///   T, bounded to 0.1-0.4 so that a wrong speed cannot hide behind it), the front is within
///   5 % from T = 0.84 to the wall (measured 2.2 %) and runs at 0.97 of the measured speed
///   over Z = 1.67-3.89 (bound 5 %).
#[test]
fn dam_break_front_matches_martin_moyce() {
    let sc = scene::load("dam-break", &[]).unwrap().scene;
    let sm = reference::reference("dam-break").unwrap().sampled.expect("a sampled measure");
    let every = (sm.window[1] - sm.window[0]) / sm.intervals as f64;
    let mut samples = Vec::new();
    let rep = headless::run_observed(&sc, &RunOptions::default(), every, &mut |s| {
        samples.push((sm.sample)(&sc, s).map_err(anyhow::Error::msg)?);
        Ok(())
    })
    .unwrap();
    assert!(rep.instability.is_none(), "{:?}", rep.instability);
    let m = (sm.error)(&sc, &samples).unwrap();
    let (e_exp, delay, e_raw, e_mps) = (m.error, m.extra[0].1, m.extra[1].1, m.extra[2].1);
    // Speed over the run-out: least-squares slopes dZ/dT of both over Z = 1.67-3.89.
    let front: Vec<(f64, f64)> = samples.iter().map(|s| (s[0], s[1])).collect();
    let measured = diagnostics::martin_moyce();
    let slope = |pts: &[(f64, f64)]| {
        let (t, z): (Vec<f64>, Vec<f64>) = pts.iter().copied().unzip();
        diagnostics::least_squares_slope(&t, &z)
    };
    let runout =
        |pts: &[(f64, f64)]| pts.iter().copied().filter(|p| p.1 >= 1.67 && p.1 <= 3.89).collect::<Vec<_>>();
    let speed = slope(&runout(&front)) / slope(&runout(&measured));
    eprintln!(
        "dam break: vs MPS {:.2} %; vs experiment {:.1} % unshifted, {:.2} % with delay {delay:.3}; \
         run-out speed {speed:.3} of measured",
        100.0 * e_mps,
        100.0 * e_raw,
        100.0 * e_exp
    );
    assert!(e_mps < 0.03, "front {:.1} % from Koshizuka & Oka's MPS", 100.0 * e_mps);
    assert!((0.1..=0.4).contains(&delay), "fitted start-up delay {delay}");
    assert!(e_exp < 0.05, "front {:.1} % from Martin & Moyce after the start-up delay", 100.0 * e_exp);
    assert!((speed - 1.0).abs() < 0.05, "run-out speed {speed:.3} of the measured");
}
