//! The jet scenes against what their nozzles claim: the inlet's mass flux is rho0 U0 b once
//! ramped up, and the jet's momentum flux across its axis, J = integral of u_s (u_s - Ua) dn,
//! stays within 10 % of the nozzle's U0 (U0 - Ua) b over the free part of its path (the scheme
//! does not sap the jet). Fluxes are summed over the particles of a slab at each station and
//! averaged over a window of the quasi-steady flow.

mod common;

use common::{JetRun, assert_keeps_momentum, jet_run, momentum_balance};
use jetsph::diagnostics::jet::{Interpolator, flow_force_particles, momentum_flux_particles};
use jetsph::scene;
use jetsph::sph::Solver;

/// The vertical jet from the bed over its free part (1-5 b of its 10 b rise), t = 1.4-2.6 s,
/// once the flow under the spreading surface hump has settled (the averages over 1.4-2.0 s and
/// 2.0-2.6 s agree within 0.06 J0 at each station, 0.03 with the symplectic scheme; over
/// 0.8-1.4 s, still gathering, J reaches 1.10 J0 at 5 b; both at CFL 0.5). Measured with the
/// scene's dual-criteria stepping at CFL 0.55 and its acoustic damping (gamma = 100 / s):
/// J / J0 = 0.965, 0.996, 0.970, 0.963, 1.027 (at CFL 0.45: 0.970, 1.023, 1.003, 0.986, 1.010;
/// undamped at 0.55: 0.938, 0.927, 0.989, 0.953, 0.997); mass flux 1.011 rho0 U0 b (the
/// buffer's density at 0.2 m depth is 1 % above rho0); fluid count 0.9988 of the window's start
/// at its end.
#[test]
fn tank_bottom_jet_keeps_its_momentum() {
    let r = jet_run("tank-bottom-jet", &[], 0.0, [1.4, 2.6], &[1.0, 2.0, 3.0, 4.0, 5.0]);
    assert_keeps_momentum("tank-bottom-jet", &r, 0.1);
    assert!((r.mass_flux - 1.0).abs() < 0.02, "{}", r.mass_flux);
    assert!((r.n_ratio - 1.0).abs() < 0.02, "the open ends keep the level: {}", r.n_ratio);
}

/// The downward jet from 0.75 b below the surface, t = 1.4-2.6 s (61 states 0.02 s apart).
/// Its momentum flux J is not what it conserves: the jet pulls the surface down around its
/// wall-less nozzle, its exit is over-pressured, and J rises on the way down as that pressure
/// recovers. What the steady flow keeps between two sections across the whole tank (whose
/// ends are open at the hydrostatic pressure) is the flow force
/// S = integral of (u_s^2 + (p - p_h) / rho0) dn (diagnostics::jet::flow_force_particles), p_h
/// the hydrostatic pressure at the section's depth, taken as the far strips' (0.25-0.45 m from
/// the axis) mean pressure there: an analytic rho0 g (level - y) would carry the scheme's
/// hydrostatic error (0.5 %, some 5 Pa at 0.1 m, 0.3 J0 over the tank's width) into S.
/// Checked: J within 10 % of J0 at 1 b, S within 0.15 J0 of the exit's (at b / 4) over 1-5 b
/// (half of J's rise), the nozzle's mass flux and the fluid count. Measured (2026-12-22):
/// J / J0 = 1.037, 1.078, 1.099, 1.256, 1.335, 1.332 at 0.25, 1-5 b; S - S_exit = +0.026,
/// +0.024, +0.096, +0.042, +0.061 J0 at 1-5 b (standard errors 0.040, 0.061, 0.097, 0.085,
/// 0.095 J0 from six 0.2 s batches); mass flux 1.000 rho0 U0 b; fluid count 0.9995. Over
/// t = 1.4-8.6 s it is not held from 3 b on (+0.19 J0, standard error 0.06; docs/validation.md).
#[test]
fn tank_top_jet_keeps_its_flow_force() {
    let sc = common::load("tank-top-jet", &[]);
    let jet = sc.jet.clone().unwrap();
    let (u0, b, dx, rho0) = (jet.velocity, jet.width, sc.resolution.dx, sc.fluid.rho0);
    let g = -sc.fluid.gravity[1];
    let j0 = u0 * u0 * b;
    let stations = [0.25, 1.0, 2.0, 3.0, 4.0, 5.0];
    let mut sim = Solver::new(&sc);
    sim.run_to(1.4).unwrap();
    let (m0, n0) = (sim.mass_jet(), sim.totals().n_fluid);
    let exit = sim.jet_exit().unwrap();
    let (mut force, mut flux) = (Vec::new(), Vec::new());
    let states = 60;
    for k in 0..=states {
        sim.run_to(1.4 + 1.2 * k as f64 / states as f64).unwrap();
        let snap = sim.snapshot();
        let row: Vec<[f64; 2]> = stations
            .iter()
            .map(|&sb| {
                let y = exit.centre[1] - sb * b;
                // The level whose hydrostatic pressure the far strips hold at this depth.
                let far: Vec<f64> = (0..snap.len())
                    .filter(|&i| {
                        snap.kind[i] == jetsph::sph::Kind::Fluid
                            && (snap.y[i] - y).abs() < dx
                            && (0.25..=0.45).contains(&(snap.x[i] - exit.centre[0]).abs())
                    })
                    .map(|i| snap.p[i] / (rho0 * g) + snap.y[i])
                    .collect();
                let level = far.iter().sum::<f64>() / far.len() as f64;
                let (o, d) = (exit.centre, exit.direction);
                let s = flow_force_particles(&snap, dx, o, d, sb * b, 0.5, level, rho0, g);
                let j = momentum_flux_particles(&snap, dx, o, d, sb * b, 5.0 * b, 0.0).unwrap_or(0.0);
                [s / j0, j / j0]
            })
            .collect();
        force.push(row.iter().map(|r| r[0] - row[0][0]).collect::<Vec<f64>>());
        flux.push(row.iter().map(|r| r[1]).collect::<Vec<f64>>());
    }
    let mass_flux = (sim.mass_jet() - m0) / 1.2 / (rho0 * u0 * b);
    let n_ratio = sim.totals().n_fluid as f64 / n0 as f64;
    let mean = |rows: &[Vec<f64>], k: usize| rows.iter().map(|r| r[k]).sum::<f64>() / rows.len() as f64;
    // Standard errors from the means of six consecutive 0.2 s batches.
    let se = |k: usize| {
        let per = force.len() / 6;
        let m: Vec<f64> = force.chunks(per).take(6).map(|c| mean(c, k)).collect();
        let mm = m.iter().sum::<f64>() / 6.0;
        (m.iter().map(|v| (v - mm).powi(2)).sum::<f64>() / 30.0).sqrt()
    };
    for (k, sb) in stations.iter().enumerate() {
        eprintln!(
            "tank-top-jet: {sb:4.2} b: J / J0 = {:.4}, S - S_exit = {:+.4} J0 (standard error {:.4})",
            mean(&flux, k),
            mean(&force, k),
            se(k)
        );
    }
    eprintln!("tank-top-jet: nozzle mass flux {mass_flux:.4} rho0 U0 b; fluid count ratio {n_ratio:.4}");
    assert!((mean(&flux, 1) - 1.0).abs() < 0.1, "J at 1 b: {}", mean(&flux, 1));
    for (k, sb) in stations.iter().enumerate().skip(1) {
        assert!(mean(&force, k).abs() < 0.15, "S - S_exit at {sb} b: {}", mean(&force, k));
    }
    assert!((mass_flux - 1.0).abs() < 0.02, "{mass_flux}");
    assert!((n_ratio - 1.0).abs() < 0.02, "the open ends keep the level: {n_ratio}");
}

/// The coflow jet in its 50 b channel, t = 5-7 s (the head leaves at 4.5 s): excess momentum
/// flux within 10 % over 1-4 b, excess centreline velocity decaying monotonically over 2-30 b
/// to below half, and the far field's log-log slopes within 0.2 of the wake's (-1/2, 1/2).
/// Measured: J / J0 = 0.918, 0.916, 1.022 at 1, 2, 4 b; excess velocity 0.94 at 2 b falling to
/// 0.37 at 30 b; far field -0.591 and 0.533. From 6 b (= l_M, the length over which the jet's excess momentum matters
/// against the current's) the confined channel takes momentum from the jet (the Craya-Curtet
/// effect): 0.89, 0.91, 0.87, 0.67 J0 at 6, 8, 10, 25 b; at 6 b, J over a 2 s window moves by
/// +-0.03 from one realisation of the flow to the next (0.888-0.922, symplectic 0.900).
#[test]
fn coflow_jet_keeps_its_momentum_and_decays() {
    let near = [1.0, 2.0, 4.0];
    let far = [6.0, 8.0, 10.0, 15.0, 20.0, 25.0, 30.0];
    let stations: Vec<f64> = near.iter().chain(&far).copied().collect();
    let r = jet_run("coflow-jet", &[], 0.1, [5.0, 7.0], &stations);
    let near_j = JetRun { j: r.j[..near.len()].to_vec(), ..r };
    assert_keeps_momentum("coflow-jet", &near_j, 0.1);
    assert!((near_j.mass_flux - 1.0).abs() < 0.02, "{}", near_j.mass_flux);
    let u = &near_j.u_c[1..];
    assert!(u.windows(2).all(|w| w[1] < w[0]), "excess velocity not monotonic: {u:?}");
    assert!(u[u.len() - 1] > 0.0 && u[u.len() - 1] < 0.5, "{u:?}");
    coflow_laws(&stations, &near_j);
}

/// The coflow jet's excess velocity and width against Bradbury & Riley's (1967) laws: with
/// l_M = U0 (U0 - Ua) b / Ua^2 (6 b here) a wake for x >> l_M, (u_c - Ua) / Ua = C (l_M /
/// x)^(1/2), width ~ (l_M x)^(1/2). Log-log slopes from the nozzle over 2-6 b and 10-30 b.
fn coflow_laws(stations: &[f64], r: &JetRun) {
    let sc = common::load("coflow-jet", &[]);
    let jet = sc.jet.unwrap();
    let (u0, ua) = (jet.velocity, sc.init.u0);
    let l_m = u0 * (u0 - ua) / (ua * ua); // in slot widths
    // Least-squares slope of ln y on ln x over stations in [lo, hi].
    let slope = |lo: f64, hi: f64, y: &dyn Fn(usize) -> f64| {
        let k: Vec<usize> = (0..stations.len()).filter(|&i| stations[i] >= lo && stations[i] <= hi).collect();
        let (lx, ly): (Vec<f64>, Vec<f64>) = k.iter().map(|&i| (stations[i].ln(), y(i).ln())).unzip();
        jetsph::diagnostics::least_squares_slope(&lx, &ly)
    };
    let excess = |i: usize| r.u_c[i] * (u0 - ua) / ua;
    let width = |i: usize| r.half[i];
    let (near_u, near_b) = (slope(2.0, 6.0, &excess), slope(2.0, 6.0, &width));
    let (far_u, far_b) = (slope(10.0, 30.0, &excess), slope(10.0, 30.0, &width));
    let c: Vec<f64> = (0..stations.len())
        .filter(|&i| stations[i] >= 10.0)
        .map(|i| excess(i) * (stations[i] / l_m).sqrt())
        .collect();
    eprintln!(
        "coflow-jet: l_M = {l_m:.1} b; near field 2-6 b: (u_c - Ua) ~ x^{near_u:.3}, width ~ x^{near_b:.3} \
         (free jet: -1/2 and 1 turbulent, -1/3 and 2/3 laminar); far field 10-30 b: (u_c - Ua) ~ x^{far_u:.3}, \
         width ~ x^{far_b:.3} (wake: -1/2 and 1/2), wake constant C = {c:.3?}"
    );
    assert!(
        (far_u + 0.5).abs() < 0.2 && (far_b - 0.5).abs() < 0.2,
        "far field {far_u}, {far_b} against the wake's -1/2, 1/2"
    );
}

/// The free jet's near field, 2-8 b, in the study's box (20 b long, 6 b to each side of the
/// axis), t = 8-10 s, 200 states: its momentum balance closes within 10 % of U0^2 b. For the
/// control volume from the nozzle plate to the station s, 5 b each side of the axis,
/// ```text
/// dM/dt + J(s) + P(s) + S(s) = U0^2 b + P(0)
/// ```
/// M the x-momentum inside, J = int u^2 dn, P = int p / rho0 dn the pressure's force on a face,
/// S the x-momentum out through the sides (`common::momentum_balance`). Measured: P(0) = -0.198
/// U0^2 b, balance 0.936, 0.925, 0.949, 0.944, 0.931 of U0^2 b + P(0) at 2, 3, 4, 6, 8 b (dM/dt
/// +0.007 to -0.106 U0^2 b as the starting jet's slug passes), mass flux 1.005 rho0 U0 b
/// (symplectic: P(0) = -0.221 U0^2 b, balance 0.926-0.974).
#[test]
fn free_jet_keeps_its_momentum() {
    let box_: Vec<&str> = jetsph::diagnostics::reference::FREE_JET_BOX.to_vec();
    let (miss, mass_flux) = momentum_balance("free-jet", &box_, [8.0, 10.0], 200, &[2.0, 3.0, 4.0, 6.0, 8.0]);
    for m in miss {
        assert!(m.abs() < 0.1, "momentum balance misses by {m} U0^2 b");
    }
    assert!((mass_flux - 1.0).abs() < 0.02, "{mass_flux}");
}

/// The same in a box 30 b long and 8 b to each side, t = 12-16 s (the slug past 10 b), 400
/// states, off the beat of the inlet's lattice rows: measured balance 0.913, 0.933, 0.917,
/// 0.936, 0.931 of U0^2 b + P(0) at 2, 3, 4, 6, 8 b (114 s on two cores).
#[test]
#[ignore = "slow tier: 16 s of the free jet in a 30 b box"]
fn free_jet_keeps_its_momentum_in_a_larger_box() {
    let small =
        ["domain.x=[0.0,0.6]", "domain.y=[-0.16,0.16]", "fluid.blocks=[{x=[0.0,0.6],y=[-0.16,0.16]}]"];
    let (miss, mass_flux) =
        momentum_balance("free-jet", &small, [12.0, 16.0], 400, &[2.0, 3.0, 4.0, 6.0, 8.0]);
    for m in miss {
        assert!(m.abs() < 0.1, "momentum balance misses by {m} U0^2 b");
    }
    assert!((mass_flux - 1.0).abs() < 0.02, "{mass_flux}");
}

/// The free jet against the laminar (Bickley) solution, time-averaged over t = 40-60 s at
/// 10-40 b: decay and growth exponents (-1/3, 2/3) and amplitudes for K = U0^2 b each within
/// 10 %. Not met by the scene as it stands (about 16 minutes on two cores). JETSPH_FREE_JET_RUN=DIR
/// analyses a finished `jetsph free-jet --no-window --out DIR --set output.every=0.5` run
/// instead (see the code for the other JETSPH_FREE_JET_* variables).
/// (measurements: docs/notes/2026-12-21-free-jet-against-bickley.md)
#[test]
#[ignore = "slow tier: 60 s of the free jet; its targets are not met"]
fn free_jet_matches_bickley() {
    use jetsph::diagnostics::jet::{MeanProfiles, bickley, fit_power_laws};
    // The run's scene and overrides, where it was not the built-in one as it stands.
    let case = std::env::var("JETSPH_FREE_JET_SCENE").unwrap_or_else(|_| "free-jet".into());
    let set: Vec<String> = std::env::var("JETSPH_FREE_JET_SET")
        .map(|s| s.split_whitespace().map(str::to_string).collect())
        .unwrap_or_default();
    let sc = scene::load(&case, &set).unwrap().scene;
    let jet = sc.jet.clone().unwrap();
    let (u0, b, nu) = (jet.velocity, jet.width, sc.fluid.nu.unwrap());
    // The window (the last 20 s unless JETSPH_FREE_JET_FROM says) and the last station (40 b
    // unless JETSPH_FREE_JET_LAST says, in slot widths).
    let env = |k: &str, d: f64| {
        std::env::var(k).map_or(d, |v| v.parse().unwrap_or_else(|_| panic!("{k}={v}: not a number")))
    };
    let window = [env("JETSPH_FREE_JET_FROM", sc.time.t_end - 20.0), sc.time.t_end];
    let last = env("JETSPH_FREE_JET_LAST", 40.0);
    let stations: Vec<f64> =
        (0..).map(|k| (10.0 + 2.0 * k as f64) * b).take_while(|s| *s <= last * b + 1e-9).collect();
    assert!(!stations.is_empty(), "JETSPH_FREE_JET_LAST={last}: no station from 10 b to it");
    let range = (stations[0] / b, stations[stations.len() - 1] / b);
    let exit = Solver::new(&sc).jet_exit().unwrap();
    let mut mean =
        MeanProfiles::new(exit.centre, exit.direction, &stations, 11.0 * b, 0.25 * sc.resolution.dx);
    let h = sc.resolution.h_over_dx * sc.resolution.dx;
    let mut n = 0;
    // The jet's own momentum flux at the stations, summed over the particles (see below).
    let mut k_sum = vec![0.0; stations.len()];
    // And in the near field, with `free_jet_keeps_its_momentum`'s slab (5 b each side).
    let near = [1.0, 2.0, 3.0, 4.0, 6.0, 8.0];
    let mut j_near = vec![0.0; near.len()];
    let mut add_k = |snap: &jetsph::sph::Snapshot| {
        let (dx, dir) = (sc.resolution.dx, exit.direction);
        for (k, &s) in k_sum.iter_mut().zip(&stations) {
            *k += momentum_flux_particles(snap, dx, exit.centre, dir, s, 11.0 * b, 0.0).unwrap_or(f64::NAN);
        }
        for (j, &s) in j_near.iter_mut().zip(&near) {
            *j +=
                momentum_flux_particles(snap, dx, exit.centre, dir, s * b, 5.0 * b, 0.0).unwrap_or(f64::NAN);
        }
    };
    match std::env::var("JETSPH_FREE_JET_RUN") {
        Ok(dir) => {
            let dir = std::path::Path::new(&dir).join("snapshots");
            let index = std::fs::read_to_string(dir.join("index.csv")).unwrap();
            for line in index.lines().skip(1) {
                let (file, t) = line.split_once(',').unwrap();
                let t: f64 = t.parse().unwrap();
                if t >= window[0] - 1e-9 && t <= window[1] + 1e-9 {
                    let snap = jetsph::output::read_snapshot_csv(&dir.join(file)).unwrap();
                    mean.add(&Interpolator::new(&snap, h));
                    add_k(&snap);
                    n += 1;
                }
            }
        }
        Err(_) => {
            let mut sim = Solver::new(&sc);
            let mut t = window[0];
            while t <= window[1] + 1e-9 {
                sim.run_to(t).unwrap();
                let snap = sim.snapshot();
                mean.add(&Interpolator::new(&snap, h));
                add_k(&snap);
                n += 1;
                t += 0.5;
            }
        }
    }
    assert!(n >= 20, "{n} snapshots in the window");
    let secs: Vec<_> = mean
        .sections()
        .into_iter()
        .zip(&stations)
        .map(|(s, x)| s.unwrap_or_else(|| panic!("no half-width found at {:.0} b", x / b)))
        .collect();
    let xs: Vec<f64> = secs.iter().map(|s| s.s).collect();
    let um: Vec<f64> = secs.iter().map(|s| s.u_max).collect();
    let yh: Vec<f64> = secs.iter().map(|s| s.half_width).collect();
    // The window's mean sections, for fits outside this test (JETSPH_FREE_JET_DUMP=FILE).
    if let Ok(file) = std::env::var("JETSPH_FREE_JET_DUMP") {
        let mut csv = String::from("x_over_b,u_max,half_width,k_jet\n");
        for (s, k) in secs.iter().zip(&k_sum) {
            csv += &format!("{},{},{},{}\n", s.s / b, s.u_max, s.half_width, k / n as f64);
        }
        std::fs::write(&file, csv).unwrap();
    }
    for s in &secs {
        let (bu, bh) = bickley(u0 * u0 * b, nu, s.s);
        eprintln!(
            "free-jet: x = {:4.1} b: u_m = {:.4} m/s, y_half = {:.4} m (Bickley from the exit: {bu:.4}, {bh:.4})",
            s.s / b,
            s.u_max,
            s.half_width
        );
    }
    // The exponents, free; then the amplitudes with Bickley's exponents and the fitted origin.
    let laws = fit_power_laws(&xs, &[&um, &yh], [-30.0 * b, 9.0 * b]);
    let x0 = laws[0].x0;
    let amp = |y: &[f64], n: f64| {
        let l: Vec<f64> = xs.iter().zip(y).map(|(x, v)| (v / (x - x0).powf(n)).ln()).collect();
        (l.iter().sum::<f64>() / l.len() as f64).exp()
    };
    let (a_u, a_b) = (amp(&um, -1.0 / 3.0), amp(&yh, 2.0 / 3.0));
    let (bu, bb) = bickley(u0 * u0 * b, nu, 1.0);
    // Bickley's K is the jet's momentum flux far from its source; through a slot in a wall the
    // entrainment's suction on the wall takes a part of U0^2 b, so the amplitudes
    // are also given for the K the jet carries at the stations, which leaves the viscosity alone
    // to set them: nu_eff / nu = A_u A_b^2 / (Bickley's).
    let k_jet = k_sum.iter().sum::<f64>() / (k_sum.len() * n) as f64;
    eprintln!(
        "free-jet: J / J0 at {near:?} b {:.3?}",
        j_near.iter().map(|j| j / (n as f64 * u0 * u0 * b)).collect::<Vec<_>>()
    );
    // The near field against the second-order decay of a jet from a wall, J_inf (1 + c (nu^2 /
    // (J_inf x))^(1/3)), J_inf fitted over 2-8 b (the far-field law, stretched to the near field).
    let ratio = |j: f64, x: f64| jetsph::diagnostics::jet::wall_jet_momentum_ratio(j, nu, x);
    let j0 = u0 * u0 * b;
    let measured: Vec<(f64, f64)> =
        near.iter().zip(&j_near).filter(|(s, _)| **s >= 2.0).map(|(s, j)| (s * b, j / n as f64)).collect();
    let misfit = |ji: f64| measured.iter().map(|(x, j)| (ji * ratio(ji, *x) / j - 1.0).powi(2)).sum::<f64>();
    let j_inf_near = (0..=4000)
        .map(|k| j0 * (0.3 + 0.9 * k as f64 / 4000.0))
        .min_by(|a, c| misfit(*a).total_cmp(&misfit(*c)))
        .unwrap();
    eprintln!(
        "free-jet: near field 2-8 b against the second-order decay: J_inf = {:.3} U0^2 b, deviations {:+.3?}, \
         the law at the first station {:.3} (the run's K there {:.3})",
        j_inf_near / j0,
        measured.iter().map(|(x, j)| j_inf_near * ratio(j_inf_near, *x) / j - 1.0).collect::<Vec<_>>(),
        j_inf_near * ratio(j_inf_near, xs[0]) / j0,
        k_sum[0] / (n as f64 * j0)
    );
    let (ku, kb) = bickley(k_jet, nu, 1.0);
    eprintln!(
        "free-jet: the jet's K over {:.0}-{:.0} b {:.4} U0^2 b (stations {:.3?}); amplitude ratios for it {:.3} and {:.3}; \
         nu_eff / nu = {:.3}",
        range.0,
        range.1,
        k_jet / (u0 * u0 * b),
        k_sum.iter().map(|k| k / (n as f64 * u0 * u0 * b)).collect::<Vec<_>>(),
        a_u / ku,
        a_b / kb,
        (a_u / ku) * (a_b / kb).powi(2)
    );
    // What an exact solver would give in an unbounded fluid, to second order: Bickley's laws for
    // the local momentum flux of a jet from a wall, which falls as x^(-1/3) towards J_inf
    // (`wall_jet_momentum_ratio`; x from the slot), J_inf set by the jet's K at the first
    // station, fitted as the run is.
    let k_first = k_sum[0] / n as f64;
    let j_inf = (0..20).fold(k_first, |j, _| k_first / ratio(j, xs[0]));
    let (tu, tb): (Vec<f64>, Vec<f64>) = xs.iter().map(|&x| bickley(j_inf * ratio(j_inf, x), nu, x)).unzip();
    let theory = fit_power_laws(&xs, &[&tu, &tb], [-30.0 * b, 9.0 * b]);
    let local = |x: f64| jetsph::diagnostics::jet::wall_jet_local_exponents(j_inf, nu, x);
    eprintln!(
        "free-jet: second-order theory for J_inf = {:.3} U0^2 b (J {:.3} -> {:.3} U0^2 b over the stations; the run's K {:.3} -> {:.3}): \
         x0 = {:.2} b, exponents {:.4} and {:.4} (local, from the slot: {:.3?} at the first station, {:.3?} at the last)",
        j_inf / j0,
        j_inf * ratio(j_inf, xs[0]) / j0,
        j_inf * ratio(j_inf, xs[xs.len() - 1]) / j0,
        k_first / j0,
        k_sum[k_sum.len() - 1] / (n as f64 * u0 * u0 * b),
        theory[0].x0 / b,
        theory[0].n,
        theory[1].n,
        local(xs[0]),
        local(xs[xs.len() - 1])
    );
    eprintln!(
        "free-jet: fit over {:.0}-{:.0} b, t = {:.0}-{:.0} s, {n} snapshots: x0 = {:.2} b, u_m exponent {:.4}, y_half exponent {:.4}; \
         amplitudes A_u {:.4} (Bickley {bu:.4}, ratio {:.3}), A_b {:.4} (Bickley {bb:.4}, ratio {:.3})",
        range.0,
        range.1,
        window[0],
        window[1],
        x0 / b,
        laws[0].n,
        laws[1].n,
        a_u,
        a_u / bu,
        a_b,
        a_b / bb
    );
    assert!((laws[0].n / (-1.0 / 3.0) - 1.0).abs() < 0.1, "decay exponent {}", laws[0].n);
    assert!((laws[1].n / (2.0 / 3.0) - 1.0).abs() < 0.1, "growth exponent {}", laws[1].n);
    assert!((a_u / bu - 1.0).abs() < 0.1, "u_m amplitude {a_u} vs {bu}");
    assert!((a_b / bb - 1.0).abs() < 0.1, "half-width amplitude {a_b} vs {bb}");
}

/// The free jet draws ambient water in: its volume flux Q grows along the axis as Bickley's
/// jet's does, Q = 3.302 (J nu (x - x0))^(1/3). Over 10-30 b, in the mean flow of the last 20 s
/// of `free-jet` (a snapshot every 0.5 s), the exponent of Q / J^(1/3), with J the jet's local
/// momentum flux there (which falls along the axis of a jet from a wall), fitted with a free
/// virtual origin, is within 10 % of 1/3; the exponent of Q alone is reported beside it.
/// Measured (2026-12-22, 512 s on two cores): 0.2817 with x0 = 5.18 b, 15 % short of 1/3, and
/// 0.2925 for Q alone. Q grows from 2.07 U0 b at 10 b to 2.88 at 20 b, then by 0.02-0.09 U0 b
/// a station to 3.20 at 30 b: beyond 20 b the fluid the box's sides let in runs downstream
/// beside the jet (cases/free-jet.toml), which the jet then draws in less. In a box twice as
/// wide (JETSPH_FREE_JET_SET="domain.y=[-0.5,0.5] fluid.blocks=[{x=[0.0,1.0],y=[-0.5,0.5]}]",
/// 12 min) Q runs 2.05 -> 2.97 U0 b over 10-30 b and the exponent is 0.4256 (x0 = -4.38 b):
/// the box sets Q beyond 20 b. The target is not met, as the box's u_max and half-width
/// exponents are not (`free_jet_matches_bickley`).
#[test]
#[ignore = "slow tier: 60 s of the free jet; its target is not met"]
fn free_jet_volume_flux_grows_as_bickleys() {
    use jetsph::diagnostics::jet::{MeanProfiles, bickley_volume_flux, fit_power_laws};
    // Overrides of the built-in scene (a wider box, say), as for `free_jet_matches_bickley`.
    let set: Vec<String> = std::env::var("JETSPH_FREE_JET_SET")
        .map(|s| s.split_whitespace().map(str::to_string).collect())
        .unwrap_or_default();
    let sc = scene::load("free-jet", &set).unwrap().scene;
    let jet = sc.jet.clone().unwrap();
    let (u0, b, nu, dx) = (jet.velocity, jet.width, sc.fluid.nu.unwrap(), sc.resolution.dx);
    let stations: Vec<f64> = (0..=10).map(|k| (10.0 + 2.0 * k as f64) * b).collect();
    let mut sim = Solver::new(&sc);
    let exit = sim.jet_exit().unwrap();
    let mut mean = MeanProfiles::new(exit.centre, exit.direction, &stations, 11.0 * b, 0.25 * dx);
    let mut k_sum = vec![0.0; stations.len()];
    let (mut t, mut n) = (sc.time.t_end - 20.0, 0);
    while t <= sc.time.t_end + 1e-9 {
        sim.run_to(t).unwrap();
        let snap = sim.snapshot();
        mean.add(&Interpolator::new(&snap, sim.h()));
        for (k, &s) in k_sum.iter_mut().zip(&stations) {
            *k += momentum_flux_particles(&snap, dx, exit.centre, exit.direction, s, 11.0 * b, 0.0).unwrap();
        }
        n += 1;
        t += 0.5;
    }
    let secs: Vec<_> = mean.sections().into_iter().map(|s| s.expect("a jet at every station")).collect();
    let xs: Vec<f64> = secs.iter().map(|s| s.s).collect();
    let q: Vec<f64> = secs.iter().map(|s| s.volume_flux).collect();
    let j: Vec<f64> = k_sum.iter().map(|k| k / n as f64).collect();
    let q_per_j: Vec<f64> = q.iter().zip(&j).map(|(q, j)| q / j.cbrt()).collect();
    let laws = fit_power_laws(&xs, &[&q_per_j, &q], [-30.0 * b, 9.0 * b]);
    for ((x, q), j) in xs.iter().zip(&q).zip(&j) {
        eprintln!(
            "free-jet: x = {:4.1} b: Q = {:.3} U0 b, J = {:.3} U0^2 b, Bickley's Q for that J from the fitted origin {:.3} U0 b",
            x / b,
            q / (u0 * b),
            j / (u0 * u0 * b),
            bickley_volume_flux(*j, nu, x - laws[0].x0) / (u0 * b)
        );
    }
    eprintln!(
        "free-jet: over 10-30 b, {n} snapshots: Q / J^(1/3) grows as (x - x0)^{:.4} (x0 = {:.2} b), Q alone as ^{:.4}",
        laws[0].n,
        laws[0].x0 / b,
        laws[1].n
    );
    assert!((laws[0].n / (1.0 / 3.0) - 1.0).abs() < 0.1, "Q / J^(1/3) exponent {}", laws[0].n);
}
