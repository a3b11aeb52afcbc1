//! Helpers shared by the integration tests: scenes with `--set` overrides, headless runs, the
//! command line, and the jets' momentum fluxes and balances. (Each test binary uses a part.)
#![allow(dead_code)]

use std::process::{Command, Output};

use jetsph::diagnostics::jet::{Interpolator, momentum_flux_particles, section_in_current};
use jetsph::headless::{self, RunOptions, RunReport};
use jetsph::scene;
use jetsph::sph::Solver;

/// The free jet in a box 8 slot widths each way (the scene's is 50 b x 25 b), for speed.
pub const SMALL_FREE_JET: [&str; 3] =
    ["domain.x=[0.0,0.16]", "domain.y=[-0.08,0.08]", "fluid.blocks=[{x=[0.0,0.16],y=[-0.08,0.08]}]"];

/// `--set` strings as the scene loader takes them.
pub fn strings(set: &[&str]) -> Vec<String> {
    set.iter().map(|s| s.to_string()).collect()
}

/// A built-in scene with `--set`-style overrides.
pub fn load(case: &str, set: &[&str]) -> scene::Scene {
    let set = strings(set);
    scene::load(case, &set).unwrap().scene
}

/// A headless run of a built-in scene with overrides (no outputs written).
pub fn run(case: &str, set: &[&str]) -> (scene::Scene, RunReport) {
    let sc = load(case, set);
    let report = headless::run(&sc, &RunOptions::default()).expect("run");
    (sc, report)
}

/// `jetsph ARGS`, the built binary.
pub fn jetsph(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_jetsph")).args(args).output().expect("runs")
}

/// Time averages over a window at stations s / b along the jet's axis.
pub struct JetRun {
    /// J / (U0 (U0 - Ua) b).
    pub j: Vec<f64>,
    /// (u_c - Ua) / (U0 - Ua), u_c the interpolated centreline (maximum) velocity.
    pub u_c: Vec<f64>,
    /// Velocity half-width / b (of the excess over the current in a coflow).
    pub half: Vec<f64>,
    /// The nozzle's mass flux over the window / (rho0 U0 b).
    pub mass_flux: f64,
    /// Fluid particles at the window's end over those at its start.
    pub n_ratio: f64,
}

/// Runs `case` to `window[0]` and averages over 21 states to `window[1]`, at `stations` (slot
/// widths from the exit), in a current `ambient` (m/s).
pub fn jet_run(case: &str, set: &[&str], ambient: f64, window: [f64; 2], stations: &[f64]) -> JetRun {
    let sc = load(case, set);
    let jet = sc.jet.clone().unwrap();
    let (u0, b, dx) = (jet.velocity, jet.width, sc.resolution.dx);
    let mut sim = Solver::new(&sc);
    sim.run_to(window[0]).unwrap();
    let (m0, n0) = (sim.mass_jet(), sim.totals().n_fluid);
    let exit = sim.jet_exit().unwrap();
    let (mut j, mut u_c, mut half) =
        (vec![0.0; stations.len()], vec![0.0; stations.len()], vec![0.0; stations.len()]);
    let samples = 20;
    for k in 0..=samples {
        sim.run_to(window[0] + (window[1] - window[0]) * k as f64 / samples as f64).unwrap();
        let snap = sim.snapshot();
        let ip = Interpolator::new(&snap, sim.h());
        for (i, &sb) in stations.iter().enumerate() {
            let s = sb * b;
            let jk = momentum_flux_particles(&snap, dx, exit.centre, exit.direction, s, 5.0 * b, ambient)
                .unwrap_or_else(|| panic!("{case}: no jet at {sb} b, t = {}", sim.time()));
            let sec = section_in_current(&ip, exit.centre, exit.direction, s, 5.0 * b, 0.25 * dx, ambient)
                .unwrap_or_else(|| panic!("{case}: no jet section at {sb} b, t = {}", sim.time()));
            j[i] += jk / (u0 * (u0 - ambient) * b) / (samples + 1) as f64;
            u_c[i] += (sec.u_max - ambient) / (u0 - ambient) / (samples + 1) as f64;
            half[i] += sec.half_width / b / (samples + 1) as f64;
        }
    }
    let mass_flux = (sim.mass_jet() - m0) / (window[1] - window[0]) / (sc.fluid.rho0 * u0 * b);
    let n_ratio = sim.totals().n_fluid as f64 / n0 as f64;
    for (i, s) in stations.iter().enumerate() {
        eprintln!(
            "{case}: s = {s:4.1} b: J / J0 = {:.4}, excess centreline velocity {:.4}, half-width {:.3} b",
            j[i], u_c[i], half[i]
        );
    }
    eprintln!("{case}: nozzle mass flux {mass_flux:.4} rho0 U0 b; fluid count ratio {n_ratio:.4}");
    JetRun { j, u_c, half, mass_flux, n_ratio }
}

/// Every station's J / J0 within `bound` of 1.
pub fn assert_keeps_momentum(case: &str, r: &JetRun, bound: f64) {
    for (i, j) in r.j.iter().enumerate() {
        assert!((j - 1.0).abs() < bound, "{case}: station {i}: J / J0 = {j}");
    }
}

/// Sums over the fluid particles of a slab 2 dx thick across the jet's axis at distance `s`
/// from the exit, within `reach` of the axis: the pressure's force on the section,
/// P = int (p - p_ref) / rho0 dn (p_ref the hydrostatic pressure under a free surface, whose
/// weight it balances, else 0), and the x-momentum carried out through the slab's two ends at
/// |n| = reach between the exit and s, int u_s u_n dx (each from slabs 2 dx thick, V = dx^2).
pub fn pressure_and_sides(
    snap: &jetsph::sph::Snapshot,
    exit: &jetsph::sph::JetExit,
    dx: f64,
    (rho0, p_ref): (f64, &dyn Fn(f64) -> f64),
    s: f64,
    reach: f64,
) -> (f64, f64) {
    let (d, n) = (exit.direction, [-exit.direction[1], exit.direction[0]]);
    let (mut p, mut side) = (0.0, 0.0);
    for i in (0..snap.len()).filter(|&i| snap.kind[i] == jetsph::sph::Kind::Fluid) {
        let (rx, ry) = (snap.x[i] - exit.centre[0], snap.y[i] - exit.centre[1]);
        let (si, ni) = (rx * d[0] + ry * d[1], rx * n[0] + ry * n[1]);
        if (si - s).abs() < dx && ni.abs() <= reach {
            p += (snap.p[i] - p_ref(snap.y[i])) / rho0 * dx / 2.0;
        }
        if si > 0.0 && si < s && (ni.abs() - reach).abs() < dx {
            let (us, un) = (snap.u[i] * d[0] + snap.v[i] * d[1], snap.u[i] * n[0] + snap.v[i] * n[1]);
            side += us * un * ni.signum() * dx / 2.0;
        }
    }
    (p, side)
}

/// The momentum along the jet's axis, M = int u_s dA, of the fluid between the exit and each
/// distance in `s`, within `reach` of the axis (V = dx^2 a particle).
pub fn momentum_inside(
    snap: &jetsph::sph::Snapshot,
    exit: &jetsph::sph::JetExit,
    dx: f64,
    s: impl Iterator<Item = f64>,
    reach: f64,
) -> Vec<f64> {
    let d = exit.direction;
    s.map(|s| {
        (0..snap.len())
            .filter(|&i| snap.kind[i] == jetsph::sph::Kind::Fluid)
            .filter_map(|i| {
                let (rx, ry) = (snap.x[i] - exit.centre[0], snap.y[i] - exit.centre[1]);
                let (si, ni) = (rx * d[0] + ry * d[1], -rx * d[1] + ry * d[0]);
                (si > 0.0 && si < s && ni.abs() <= reach)
                    .then(|| (snap.u[i] * d[0] + snap.v[i] * d[1]) * dx * dx)
            })
            .sum()
    })
    .collect()
}

/// The momentum balance of a jet's near field over `window`, sampled in `samples` states spread
/// evenly over it (off the beat of the inlet's lattice rows), at `stations` (slot widths from
/// the exit), 5 b each side of the axis: dM/dt + J(s) + P(s) + S(s) against U0^2 b + P(0) (see
/// `free_jet_keeps_its_momentum`), dM/dt the change over the window of the momentum inside.
/// Returns the balance's miss (dM/dt + J + P + S - U0^2 b - P(0)) / (U0^2 b) at each station,
/// and the nozzle's mass flux over rho0 U0 b.
pub fn momentum_balance(
    case: &str,
    set: &[&str],
    window: [f64; 2],
    samples: usize,
    stations: &[f64],
) -> (Vec<f64>, f64) {
    let sc = load(case, set);
    let jet = sc.jet.clone().unwrap();
    let (u0, b, dx, rho0) = (jet.velocity, jet.width, sc.resolution.dx, sc.fluid.rho0);
    // The hydrostatic profile the open ends impose (0 without a free surface).
    let imposed =
        jetsph::sph::setup::imposed_pressure(&sc, sc.sound_speed(sc.jet.as_ref().map(|j| j.velocity)));
    let hydro = |y: f64| imposed.at(y).0;
    let j0 = u0 * u0 * b;
    let reach = 5.0 * b;
    let mut sim = Solver::new(&sc);
    sim.run_to(window[0]).unwrap();
    let m0 = sim.mass_jet();
    let exit = sim.jet_exit().unwrap();
    let n = stations.len();
    let inside_start = momentum_inside(&sim.snapshot(), &exit, dx, stations.iter().map(|sb| sb * b), reach);
    let (mut j, mut p, mut side) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    let mut p_exit = 0.0;
    let every = (window[1] - window[0]) / samples as f64;
    for k in 0..samples {
        sim.run_to(window[0] + k as f64 * every).unwrap();
        let snap = sim.snapshot();
        p_exit += pressure_and_sides(&snap, &exit, dx, (rho0, &hydro), dx, reach).0 / samples as f64;
        for (i, &sb) in stations.iter().enumerate() {
            let s = sb * b;
            j[i] += momentum_flux_particles(&snap, dx, exit.centre, exit.direction, s, reach, 0.0)
                .unwrap_or_else(|| panic!("{case}: no jet at {sb} b, t = {}", sim.time()))
                / samples as f64;
            let (ps, ss) = pressure_and_sides(&snap, &exit, dx, (rho0, &hydro), s, reach);
            p[i] += ps / samples as f64;
            side[i] += ss / samples as f64;
        }
    }
    let mass_flux = (sim.mass_jet() - m0) / (sim.time() - window[0]) / (rho0 * u0 * b);
    sim.run_to(window[1]).unwrap();
    let inside_end = momentum_inside(&sim.snapshot(), &exit, dx, stations.iter().map(|sb| sb * b), reach);
    let unsteady: Vec<f64> =
        (0..n).map(|i| (inside_end[i] - inside_start[i]) / (window[1] - window[0])).collect();
    let inflow = j0 + p_exit;
    eprintln!("{case}: P(0) = {:.4} U0^2 b; nozzle mass flux {mass_flux:.4} rho0 U0 b", p_exit / j0);
    for (i, sb) in stations.iter().enumerate() {
        eprintln!(
            "{case}: s = {sb:3.1} b: J {:.4}, P {:+.4}, S {:+.4}, dM/dt {:+.4} (of U0^2 b); balance {:.4}, steady {:.4}",
            j[i] / j0,
            p[i] / j0,
            side[i] / j0,
            unsteady[i] / j0,
            (j[i] + p[i] + side[i] + unsteady[i]) / inflow,
            (j[i] + p[i] + side[i]) / inflow
        );
    }
    let miss = (0..n).map(|i| (j[i] + p[i] + side[i] + unsteady[i] - inflow) / j0).collect();
    (miss, mass_flux)
}
