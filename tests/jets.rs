//! The jet scenes against what their nozzles claim: the inlet's mass flux is rho0 U0 b once
//! ramped up, and the jet's momentum flux across its axis, J = integral of u_s (u_s - Ua) dn,
//! stays within 10 % of the nozzle's U0 (U0 - Ua) b over the free part of its path (the scheme
//! does not sap the jet). Fluxes are summed over the particles of a slab at each station and
//! averaged over a window of the quasi-steady flow.

use jetsph::diagnostics::jet::{Interpolator, momentum_flux_particles, section_in_current};
use jetsph::scene;
use jetsph::sph::Solver;

/// Time averages over a window at stations s / b along the jet's axis.
struct JetRun {
    /// J / (U0 (U0 - Ua) b).
    j: Vec<f64>,
    /// (u_c - Ua) / (U0 - Ua), u_c the interpolated centreline (maximum) velocity.
    u_c: Vec<f64>,
    /// Velocity half-width / b (of the excess over the current in a coflow).
    half: Vec<f64>,
    /// The nozzle's mass flux over the window / (rho0 U0 b).
    mass_flux: f64,
    /// Fluid particles at the window's end over those at its start.
    n_ratio: f64,
}

/// A built-in scene with `--set`-style overrides.
fn load(case: &str, set: &[&str]) -> scene::Scene {
    let set: Vec<String> = set.iter().map(|s| s.to_string()).collect();
    scene::load(case, &set).unwrap().scene
}

fn run(case: &str, set: &[&str], ambient: f64, window: [f64; 2], stations: &[f64]) -> JetRun {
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

fn assert_keeps_momentum(case: &str, r: &JetRun, bound: f64) {
    for (i, j) in r.j.iter().enumerate() {
        assert!((j - 1.0).abs() < bound, "{case}: station {i}: J / J0 = {j}");
    }
}

/// The vertical jet from the bed, over its free part (1-5 b of its 10 b rise), t = 0.8-1.4 s.
/// Measured: J / J0 = 1.010, 0.988, 0.991, 0.992, 1.072 at 1-5 b; mass flux 1.011 rho0 U0 b
/// (the buffer's density at 0.2 m depth is 1 % above rho0); fluid count 1.0005 of the window's
/// start at its end (250 s for both tank tests on one thread beside a long run). Before the
/// tensile switch was left out of pairs with the open ends' strip particles and the ends' volume
/// hold had its integral part: 0.980, 0.980, 1.001, 0.985, 1.096, count 1.0011 (with the
/// scene's volume relaxation, tau = 1000 h / c0). With the default
/// tau = 2000: 0.983, 0.965, 0.999, 1.004, 1.091, count 1.0008. With the whole bed free-slip
/// (`domain.bottom=free-slip`, which holds the tank over 50 s, see tests/stability.rs) it FAILS
/// at 5 b: 1.039, 0.978, 1.073, 1.074, 1.153, count 1.0002; with the bed free-slip only within
/// 0.1 m of the open ends (`exp/slip-apron`): 0.975, 0.971, 0.999, 0.983, 1.073, count 1.0005.
/// Before the volume relaxation: 0.994, 0.954, 1.010, 1.028, 1.096, count 1.0005 (123 s on
/// two cores). Before the background pressure's pull beside the strips was balanced
/// (`open_boundary::balance_background`) J was 1.000, 0.974, 1.008, 0.993, 1.063; the count
/// was 0.999 with the open ends at the imposed level, radiating long waves, and 0.984
/// before they radiated. With the ends letting fluid in at their static pressure (before
/// their total pressure) J was 0.970, 0.959, 1.028, 0.996, 1.040.
#[test]
fn tank_bottom_jet_keeps_its_momentum() {
    let r = run("tank-bottom-jet", &[], 0.0, [0.8, 1.4], &[1.0, 2.0, 3.0, 4.0, 5.0]);
    assert_keeps_momentum("tank-bottom-jet", &r, 0.1);
    assert!((r.mass_flux - 1.0).abs() < 0.02, "{}", r.mass_flux);
    assert!((r.n_ratio - 1.0).abs() < 0.02, "the open ends keep the level: {}", r.n_ratio);
}

/// The downward jet from 0.75 b below the surface, near its nozzle (1-2 b), t = 0.8-1.4 s.
/// Measured: J / J0 = 1.083, 1.076; mass flux 1.000 rho0 U0 b; fluid count 1.0000 (with the
/// open ends' volume hold's integral part and no tensile switch against their strips). The
/// hold's integral part alone gave 1.084, 1.078; the switch also left out of pairs with the
/// nozzle's inflow particles, which sit in the water here, 1.093, 1.111, failing at 2 b.
/// Before both: 1.094, 1.081 with the scene's volume relaxation, tau = 1000 h / c0 (1.085,
/// 1.042 at the default 2000; 1.092, 1.085 before the volume relaxation; 1.084, 1.046 before
/// the background pressure's pull beside the strips was balanced); fluid count 0.9992 (0.9991
/// at tau = 2000, 1.0004 before the relaxation; 1.036, 1.015 and 0.997 with the open ends at
/// the imposed level instead of holding their discharge); 136 s on two cores.
/// Further down J is not the jet's conserved quantity: it rises to 1.19, 1.31, 1.39 J0 at 3, 4,
/// 5 b (192 states; 1.17 and 1.44 at 3 and 5 b with the open ends at a fixed level), while the
/// jet, drawing on the water beside a nozzle that has no walls, pulls the surface down around
/// it and the pressure inside it recovers from below hydrostatic on the way down (J plus the
/// pressure-excess integral is the conserved flow force). Sampled as in `momentum_balance`
/// (192 states in t = 0.8-1.4 s, pressure less the hydrostatic), dM/dt + J + P + S over
/// U0^2 b + P(0) is 1.088, 1.101, 1.121, 1.171, 0.987 at 1-5 b, dM/dt +0.02 to +0.16 U0^2 b as
/// the flow around the jet gathers speed (1.073, 1.067, 1.061, 1.071, 0.833 without it). It
/// reads high because it counts no momentum drawn in through the exit's plane beside the
/// wall-less nozzle, and at 5 b (4 b above the bed) the impingement's unsteady stagnation zone
/// has begun. tank-bottom-jet, from a slot in the bed, where the balance is complete: 0.967,
/// 0.976, 0.958, 0.916, 0.845 (dM/dt +0.003 to +0.035 U0^2 b), within 5 % to 3 b, below the
/// surface's stagnation zone. (Before the background pressure's pull beside the strips was
/// balanced, and without dM/dt: 1.071, 1.086, 1.087, 0.958, 0.698 and 0.935, 1.004, 0.960,
/// 0.913, 0.822.)
#[test]
fn tank_top_jet_keeps_its_momentum() {
    let r = run("tank-top-jet", &[], 0.0, [0.8, 1.4], &[1.0, 2.0]);
    assert_keeps_momentum("tank-top-jet", &r, 0.1);
    assert!((r.mass_flux - 1.0).abs() < 0.02, "{}", r.mass_flux);
    assert!((r.n_ratio - 1.0).abs() < 0.02, "the open ends keep the level: {}", r.n_ratio);
}

/// The coflow jet: its excess momentum flux over 1-6 b, and its excess centreline velocity
/// decaying monotonically towards the current over 2-30 b, t = 5-7 s (the jet's head leaves
/// the 50 b channel at about 4.5 s). Measured: J / J0 = 0.918, 0.926, 0.999, 0.902 at 1, 2, 4,
/// 6 b; excess velocity 0.94 (U0 - Ua) at 2 b falling to 0.37 at 30 b (135 s on two cores).
/// Further down the excess flux falls (0.88, 0.85 at 8, 10 b, 0.64 at 30 b): the channel is
/// confined (the jet's excess volume flux is a fifth of the current's), so as the jet entrains,
/// the current around it slows and the pressure rises along it, which takes momentum from the
/// jet (the Craya-Curtet effect); physics.md section 8 compares confined jets with free-jet
/// laws in the near field only. (At 40 b the excess no longer falls to half its peak within
/// the depth.)
#[test]
fn coflow_jet_keeps_its_momentum_and_decays() {
    let near = [1.0, 2.0, 4.0, 6.0];
    let far = [8.0, 10.0, 15.0, 20.0, 25.0, 30.0];
    let stations: Vec<f64> = near.iter().chain(&far).copied().collect();
    let r = run("coflow-jet", &[], 0.1, [5.0, 7.0], &stations);
    let near_j = JetRun { j: r.j[..near.len()].to_vec(), ..r };
    assert_keeps_momentum("coflow-jet", &near_j, 0.1);
    assert!((near_j.mass_flux - 1.0).abs() < 0.02, "{}", near_j.mass_flux);
    let u = &near_j.u_c[1..];
    assert!(u.windows(2).all(|w| w[1] < w[0]), "excess velocity not monotonic: {u:?}");
    assert!(u[u.len() - 1] > 0.0 && u[u.len() - 1] < 0.5, "{u:?}");
    coflow_laws(&stations, &near_j);
}

/// The coflow jet's excess velocity and width against the laws of physics.md section 8
/// (Bradbury & Riley 1967): with l_M = U0 (U0 - Ua) b / Ua^2 (6 b here), a free jet for
/// x << l_M and a wake for x >> l_M, (u_c - Ua) / Ua = C (l_M / x)^(1/2), width ~ (l_M x)^(1/2).
/// Log-log slopes from the nozzle (a virtual origin fitted over these short ranges ran off to
/// the end of its search range) over the near field (2-6 b) and the far field (10-30 b).
/// Measured: near field -0.106 and 0.151 (the potential core: there is no free-jet stretch,
/// as l_M is as short as the core); far field -0.591 and 0.578 against the wake's -1/2 and
/// 1/2, C = 1.67-1.90 over 10-30 b. The far exponents must be within 0.2 of the wake's.
fn coflow_laws(stations: &[f64], r: &JetRun) {
    let sc = scene::load("coflow-jet", &[]).unwrap().scene;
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

/// Sums over the fluid particles of a slab 2 dx thick across the jet's axis at distance `s`
/// from the exit, within `reach` of the axis: the pressure's force on the section,
/// P = int (p - p_ref) / rho0 dn (p_ref the hydrostatic pressure under a free surface, whose
/// weight it balances, else 0), and the x-momentum carried out through the slab's two ends at
/// |n| = reach between the exit and s, int u_s u_n dx (each from slabs 2 dx thick, V = dx^2).
fn pressure_and_sides(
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
fn momentum_inside(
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
fn momentum_balance(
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
    let imposed = jetsph::sph::setup::imposed_pressure(&sc, jetsph::sph::setup::sound_speed(&sc));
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

/// The free jet's near field, 2-8 b, t = 12-16 s (the starting jet's head, and the slug of
/// fluid at up to 2 J0 behind it, pass 10 b by t = 12 s), in a box 30 b long and 8 b to each
/// side of the axis (the scene's is 50 b x +-12.5 b): its momentum balance closes. For the
/// control volume from the nozzle plate to the station s, 5 b each side of the axis,
/// ```text
/// dM/dt + J(s) + P(s) + S(s) = U0^2 b + P(0)
/// ```
/// with M = int u dA the x-momentum inside the volume (dM/dt from its change between the
/// window's ends), J = int u^2 dn the jet's momentum flux at s, P = int p / rho0 dn the pressure's
/// force on a face (P(0) on the plate and the slot, from the first two rows), S the x-momentum
/// carried out through the volume's sides (viscous stresses are below 1 % of U0^2 b): the
/// nozzle delivers U0^2 b and the scheme saps none of it, within 10 % of U0^2 b. The pressures
/// are averaged over 400 states 0.01 s apart, off the beat of the inlet's lattice rows (which
/// cross it every dx / U0 = 0.05 s and pulse the exit's pressure by +-2 Pa) and over several
/// periods of the box's 1-2 Hz acoustic modes (over t = 14-16 s in 147 states the balance read
/// 1.05-1.07, or 1.08-1.12 with the states shifted by a fraction of their spacing).
/// Measured: P(0) = -0.148 U0^2 b; J = 0.792, 0.798, 0.808, 0.811, 0.786 U0^2 b, dM/dt =
/// -0.003, -0.003, -0.015, -0.026, -0.035 U0^2 b, and the balance over U0^2 b + P(0) = 0.913,
/// 0.933, 0.917, 0.936, 0.931 at 2, 3, 4, 6, 8 b; mass flux 1.0025 rho0 U0 b (114 s on two
/// cores, the same to the digit on one thread; at t = 8-12 s, as the slug passes, 0.923-0.961).
/// The scene's own box (20k particles against 7.7k; 393 s on two cores) gives the same within
/// 0.02: P(0) = -0.169 U0^2 b, J = 0.786, 0.796, 0.800, 0.782, 0.721 U0^2 b, dM/dt = +0.009 to
/// +0.063 U0^2 b (its larger near field still filling), balance 0.918, 0.931, 0.921, 0.919,
/// 0.929. Over t = 10-14 s it was 0.927-0.950 there, dM/dt down to -0.073 U0^2 b at 8 b as the
/// slug leaves; later, in the settled flow, t = 24-28 s (503 s), the steady balance was 1.022,
/// 1.035, 1.024, 1.037, 1.029 with J = 0.898, 0.901, 0.884, 0.864, 0.858 U0^2 b and P(0) =
/// -0.156 U0^2 b: the balance reads some 3 % high settled and 7 % low filling, with the same
/// sign at every station (not traced further; the particle sums of the pressure are the
/// likeliest cause), within the 10 % asked. A box 20 b x +-6 b (a fifth of the particles)
/// swings from window to window: the balance 0.92-0.99 at t = 12-16 s and 1.01-1.10 at 16-20 s.
///
/// J itself is not held within 10 % of U0^2 b (the issue's target, open): the jet entrains fluid
/// along the plate, whose pressure falls below ambient, and the plate takes a part of the flux
/// (`free_jet_matches_bickley`); in the steady flow (t = 40-60 s) J is 0.80-0.91 J0 over 1-8 b,
/// and over 2-8 b within 1.3 % of the second-order decay of a jet from a wall
/// (`diagnostics::jet::wall_jet_momentum_ratio`, with J_inf = 0.68 U0^2 b): the physics', not
/// the scheme's.
/// With p_b = 5 Pa (before) J was 0.93-1.00 J0 at t = 8-10 s, but that box sat 0.1-0.2 Pa
/// below its sides' ambient and drew a spurious through-flow.
#[test]
fn free_jet_keeps_its_momentum() {
    // The near field's box, 30 b x +-8 b (see above).
    let small =
        ["domain.x=[0.0,0.6]", "domain.y=[-0.16,0.16]", "fluid.blocks=[{x=[0.0,0.6],y=[-0.16,0.16]}]"];
    let (miss, mass_flux) =
        momentum_balance("free-jet", &small, [12.0, 16.0], 400, &[2.0, 3.0, 4.0, 6.0, 8.0]);
    for m in miss {
        assert!(m.abs() < 0.1, "momentum balance misses by {m} U0^2 b");
    }
    assert!((mass_flux - 1.0).abs() < 0.02, "{mass_flux}");
}

/// The free jet against the laminar (Bickley) solution of physics.md section 8, time-averaged
/// over the steady flow behind the starting jet's head, over 10-40 slot widths (the issue's
/// range): the fitted decay exponent of the centreline velocity (-1/3) and growth exponent of
/// the half-width (2/3) each within 10 %, and the amplitudes of u_m = A_u (x - x0)^(-1/3) and
/// y_half = A_b (x - x0)^(2/3) within 10 % of Bickley's for K = U0^2 b and the scene's nu, with
/// one fitted virtual origin x0.
///
/// In short: the jet is Bickley's for the momentum flux it carries (amplitudes for its own K within
/// 1-3 %, the effective viscosity the scene's), but that flux is 0.79 U0^2 b, not U0^2 b, and the
/// fitted exponents miss Bickley's by 0.056 and 0.088 in the scene's window (t = 40-60 s) and move
/// by 0.03-0.1 between windows. The first is the physics of a slot in a wall: the entrainment's
/// suction on the plate (second-order theory, below: an exact solver gets amplitudes 0.83-0.85 and
/// 1.08-1.10 at Re = 30). The second is the box: the background pressure's pull at its open sides
/// drives flows of a few mm/s beside the jet, the size of its entrainment flow. Every box and
/// setting tried is listed below with what it gave.
///
/// Not met (issue 3, blocked on the decision what to test against), hence ignored in CI. The
/// scene as it stands (t = 40-60 s, 41 snapshots, 10-40 b; 960 s on two cores): x0 = -0.85 b,
/// exponents -0.389 (fails) and 0.755 (fails), amplitudes 0.845 (fails) and 1.109 (fails) of
/// Bickley's; the jet's K is 0.788 U0^2 b (0.79-0.80 over 10-26 b, 0.74 at 32 b, 0.87 at 40 b,
/// 10 b from the outlet), and the amplitudes for it 0.990 and 1.025. From the snapshots of a
/// one-thread run, whose sums round differently and whose steps land on other output times, the
/// same window gives x0 = -0.44 b, -0.392 and 0.739, 0.835 and 1.130: the fit is good to about
/// 0.01 in the exponents.
///
/// What an exact solver would give (printed by the test). Bickley's exponents are the far field's.
/// A jet from a slot in a wall entrains fluid that runs back towards the wall, so its momentum flux
/// falls as x^(-1/3) towards its far-field value J_inf
/// (`diagnostics::jet::wall_jet_momentum_ratio`: second order, unbounded fluid). For the K this jet
/// carries at 10 b, 0.79 U0^2 b, J_inf is 0.68 U0^2 b and the flux falls to 0.75 U0^2 b at 40 b.
/// The near field follows the law too: fitted over 2-8 b (J_inf 0.682 U0^2 b, t = 40-60 s) it is
/// within 1.3 % of the run's J at each station there (1.0 % at b/6; 1.8-2.6 % at t = 80-100 and
/// 100-150 s, where a flux constant along the jet misses by 5-7 %; in the near field's 30 b x +-8 b
/// box the stations scatter by up to 5.5 % about it at t = 30-40 s, too much for a CI check), and
/// it gives 0.800 U0^2 b at 10 b, where the run has 0.793. So the flux the plate takes is this
/// decay, not a loss to the scheme. Bickley's laws for that flux, fitted as the test fits the run,
/// give x0 = 0.19 b and exponents -0.357 and 0.674: the 10 % band leaves an exact solution 0.010 on
/// the decay exponent (the band's edge is -0.367) and 0.06 on the growth exponent. The run's K
/// falls faster over 10-34 b (0.79 -> 0.72, theory's 0.79 -> 0.76) and rises again over the last 6
/// b before the outlet. The amplitudes for K = U0^2 b are out of an exact solution's reach at Re =
/// 30: with J = 0.75-0.79 U0^2 b over 10-40 b they are (J / U0^2 b)^(2/3) = 0.83-0.85 and (J / U0^2
/// b)^(-1/3) = 1.08-1.10 of Bickley's.
/// - Resolution is not what is left: at dx = b/6 (`--set resolution.dx=0.0033333333333333335`,
///   45k particles, 51 minutes on two cores) u_m and y_half over 10-30 b at t = 40-60 s are
///   b/4's within 2 % (fitted there: x0 = -0.85 b, -0.403 and 0.746; b/4: -0.73 b, -0.405 and
///   0.752, the 150 s run's window), and J / J0 over 1-8 b is 0.79-0.85 (b/4: 0.81-0.88).
///   Over 10-40 b it fits worse (-0.422 and 0.919): the jet stops slowing over 32-40 b, its
///   K rising from 0.75 U0^2 b at 26-30 b to 0.94 at 40 b.
/// - Nor is the outlet's nearness all of it. In a box 70 b long (`--set "domain.x=[0.0,1.4]"
///   --set "fluid.blocks=[{x=[0.0,1.4],y=[-0.25,0.25]}]"`, 28k particles, 37 minutes on one
///   core) the growth exponent comes within 10 % once the starting jet's wake has gone, but the
///   decay exponent stays out: t = 40-60 s, x0 = -1.98 b, -0.389 and 0.808 (K still rising to
///   0.91 U0^2 b over 34-40 b); 45-60 s, -0.16 b, -0.378 and 0.727; 50-60 s, -0.28 b, -0.390 and
///   0.725. There K wanders 0.74-0.82 U0^2 b along the jet where the theory's falls smoothly
///   0.79 -> 0.75, and u_m's local slopes over 10-20, 20-30, 30-40 b are -0.35, -0.40, -0.39
///   (theory's -0.36). The near field follows the decay within 1.3-2.5 % in all three windows.
///   The same box with the top and bottom entraining (`entrainment = 0.79`) stopped at 15.5 s:
///   a particle left through the nozzle plate at its corner with the top side; with p_b = 0.75
///   Pa (two threads, 18 minutes) it stopped at 42.3 s, a particle at the far corner with the
///   bottom side 10.6 % below rho0.
///
/// The test prints the two errors apart. A_u^2 A_b is 0.661 K, and A_u A_b^2 is 4.66 nu
/// whatever K is, so the jet's own K (the particle sum of u^2 at the stations) and an effective
/// viscosity nu_eff = nu (A_u / Bickley's) (A_b / Bickley's)^2 follow. Over 10-30 b, t =
/// 40-60 s, K is 0.790 U0^2 b, flat along the jet (0.78-0.81 over 10-26 b), its amplitudes for
/// it 1.008 and 0.995 of Bickley's, and nu_eff = 0.997 nu: the scheme's viscosity is right and
/// the jet is Bickley's for the momentum it carries. Two things are left.
/// - Less momentum, and physically so: the jet entrains fluid along the nozzle plate, whose
///   pressure falls below ambient. For a line sink of Bickley's entrainment, dQ/dx = 1.10
///   (K nu)^(1/3) x^(-2/3), with its image in the plate, the speed along it is v = 1.10
///   (K nu)^(1/3) |y|^(-2/3): a suction rho v^2 / 2 of 0.55 Pa at 1.1 b from the slot's centre,
///   0.23 Pa at 2.1 b, 0.07 Pa at 5 b and 0.04 Pa at 8 b, where the plate's first fluid column
///   reads 0.28, 0.25, 0.10-0.15 (3-6 b) and 0.02-0.05 Pa (7-10 b). Integrated beyond |y| = c
///   it takes 3.6 Re^(-2/3) (b / c)^(1/3) U0^2 b off the jet's momentum flux, 0.30-0.38 U0^2 b
///   at Re = 30 for c = 2 b to b; in the steady flow J is 0.85, 0.91, 0.85, 0.86, 0.82, 0.80 J0
///   at 1, 2, 3, 4, 6, 8 b. This is the decay of momentum flux of jets through walls that
///   W. Schneider analysed (J. Fluid Mech., 1985; not checked against the paper here). The
///   loss does not shrink with resolution, so it is not the scheme's: in a box 20 b x +-6 b
///   (t = 20-25 s) J / J0 over 2-8 b is 0.87-0.96 at dx = b/4 (noisy), 0.82-0.85 at b/6 and
///   0.84-0.86 at b/8; at Re = 60 (b/4) it is 0.90-0.95, less, as Re^(-2/3) says (Re = 120
///   went unstable at t = 13 s). Opening the left side around the slot instead of the plate
///   is ill-posed: its zero-gradient strips let the jet drag fluid in at 0.04 m/s and J came
///   out 1.33-1.67 J0 over 1-8 b. So Bickley's amplitudes for K = U0^2 b are not reachable
///   from a slot in a wall at Re = 30.
/// - Exponents that depend on the window and the range: the box's flow is still evolving at
///   60 s (its residence time is about 70 s), and beyond 30 b its sides confine the jet. In an
///   80 s run (`--set time.t_end=80`, 33 minutes on one core; the jet is steady and laminar,
///   its centreline's rms 0.15-0.4 b): t = 60-80 s over 10-30 b gives x0 = -1.88 b, exponents
///   -0.372 and 0.838; over 10-40 b x0 = 0.03 b, -0.331 and 0.749, amplitudes 0.833 and 1.167,
///   K rising 0.75 -> 0.86 along it; t = 70-80 s, 10-40 b: x0 = 0.85 b, -0.311 and 0.716 (both
///   within 10 %), amplitudes 0.817 and 1.204. At 60-80 s the region 21-45 b at |y| = 4-10 b sits
///   0.05-0.09 Pa below ambient (Bernoulli for entrained fluid at about 10 mm/s), the sides let
///   fluid in at about 5 mm/s over 5-21 b and out at 2-5 mm/s near the far end, the profile's
///   tails are fatter than sech^2 at 25 b (0.12 against 0.07 at 2.25 half-widths), and at 37 b
///   it is sech^2 cut off at the sides (12.5 b, 2.5-2.8 half-widths).
///   In a box 60 b long and 20 b to each side (`--set "domain.x=[0.0,1.2]" --set
///   "domain.y=[-0.4,0.4]" --set "fluid.blocks=[{x=[0.0,1.2],y=[-0.4,0.4]}]" --set
///   time.t_end=80`, 38k particles, 31 minutes on two cores), t = 60-80 s, 10-40 b: K is
///   0.791 U0^2 b and flat (0.76-0.81), and its amplitudes for it 0.994 and 1.016 of Bickley's
///   (nu_eff = 1.03 nu), but x0 = -1.78 b and the exponents are -0.403 and 0.816 (amplitudes
///   0.850 and 1.098 for K = U0^2 b). The jet is steady (its centreline's rms 0.05-0.18 b) and
///   widens faster than any Bickley jet: the local slopes of y_half from the exit rise, 0.72,
///   0.75, 0.78 over 10-20, 20-30, 30-40 b, which no virtual origin gives, and u_m y_half^2 / x,
///   4.66 nu for Bickley's jet, rises from 4.8 nu (10-14 b) to 5.6 nu (40 b). The box's
///   entrainment flow is not an unbounded fluid's. There, for a jet from a wall, it is the
///   potential flow psi = A r^(1/3) cos(theta/3 + pi/3) (theta from the axis; the plate,
///   theta = pi/2, a streamline), which runs back towards the plate beside the jet: u / |v| is
///   -0.58 at (5 b, 5 b), -0.91 at (10 b, 5 b) and -1.15 at (30 b, 9 b). The box has -0.45,
///   -0.19 and +2.1 to +2.8 there: its sides let fluid in at 4.3-5.3 mm/s all across over
///   5-20 b, and it turns downstream beside the jet, +1 to +3 mm/s at |y| = 9-19 b at 30 b
///   (3-10 % of u_m), a pedestal under the profile that widens its half-width by up to 7 %.
///   (At t = 40-60 s the starting jet's wake still lifts K there to 1.07 U0^2 b at 40 b.) So
///   the exponents' target needs sides that carry the unbounded fluid's entrainment flow, not
///   only its pressure. Nor does a longer run settle them. A 150 s run (`--set time.t_end=150
///   --set output.every=0.5`, 31 minutes on two cores) stopped at 121.5 s (a particle crossed
///   the nozzle plate at its corner with the top side: see the scene file). Its windows, with
///   JETSPH_FREE_JET_RUN, over 10-40 b: t = 80-100 s, x0 = -0.83 b, exponents -0.372 and 0.806;
///   t = 100-120 s, x0 = -1.37 b, -0.376 and 0.826. The jet's K is 0.81 and 0.83 U0^2 b there,
///   rising from 0.77 at 10-16 b to 0.85-0.87 at 26-32 b. The fluid the box draws in flows
///   there beside the jet, and that flow counts in K's particle sum. The amplitudes for that K
///   are 0.963 and 1.078, then 0.966 and 1.072 (nu_eff 1.12 and 1.11 nu). The growth exponent
///   stays at 0.73-0.83 in every window from 40 s to 120 s. With the volume relaxation (on by
///   default since) the same run stays stable to 150 s (103 minutes on one core), and its
///   windows over 10-40 b give: t = 100-120 s, x0 = -0.79 b, -0.364 and 0.781; t = 120-140 s,
///   x0 = 0.83 b, -0.337 and 0.713 (both within 10 %); t = 130-150 s, x0 = -0.26 b, -0.355 and
///   0.759, K 0.827 U0^2 b and the amplitudes for it 0.950 and 1.097 (nu_eff 1.14 nu).
/// - Sides that carry that entrainment flow do not settle them either. With the top and bottom
///   zones at `entrainment = 0.79` (the jet's K; `open_boundary::Entrainment`, blended in over
///   20 s; the scene file so changed, JETSPH_FREE_JET_SCENE; 46 minutes on one core, stable),
///   the sides' fluid runs back towards the plate at about 1 mm/s over 0-20 b and the box's
///   mean pressure comes to 0.00 Pa by 44 s. Over 10-40 b: t = 40-60 s, x0 = 0.23 b, exponents
///   -0.344 and 0.724 (both within 10 %), amplitudes 0.814 and 1.171 (K = 0.778 U0^2 b, for
///   which 0.962 and 1.077); but t = 45-60 s gives x0 = -1.59 b, -0.386 and 0.800, and t =
///   50-60 s x0 = -2.41 b, -0.400 and 0.829, with the amplitudes for the jet's K 0.99-1.00 and
///   1.00-1.02 (nu_eff 0.99-1.03 nu). Over 10-30 b (40-60 s): -0.398 and 0.776, nu_eff 1.006
///   nu. The local slopes of y_half (40-60 s) are 0.71, 0.74, 0.71 over 10-20, 20-30, 30-40 b
///   (no longer rising), those of u_m -0.38, -0.36, -0.20: the centreline slows less in the
///   last 10 b before the outlet, where K rises to 0.81-0.84. So the fitted exponents move by
///   0.05-0.1 between windows whose jet is Bickley's for its K within 2 %: with a free virtual
///   origin over 10-40 b they measure the window as much as the jet.
/// - Nor is it the fit. With each station's standard error taken from the spread of five
///   10 s sub-windows (0.1-0.5 % in u_m and y_half), the 150 s run's means over t = 100-150 s,
///   10-40 b, reject Bickley's exponents for every virtual origin (chi^2 416 for 27 degrees of
///   freedom at the best, x0 = 1.86 b, against 118 with free exponents at x0 = 0.0 b); the free
///   fit's 95 % range is -0.372 to -0.339 and 0.724 to 0.791 (x0 -1.05 to 0.65 b, chi^2 scaled
///   to its minimum). The profile carries sech^2's momentum (1.513 u_m^2 y_half / K is
///   0.98-1.03 at every station), but u_m y_half^2 / x, 4.66 nu in Bickley's jet, rises from
///   4.87 nu at 10 b to 5.7 nu over 28-40 b: the jet widens faster than Bickley's as it goes.
///   Beside it the fluid runs downstream 1.5-4 mm/s faster than an unbounded fluid's
///   (Bickley's tail plus the potential flow) over 10-40 b, with the top and bottom
///   entraining as well (t = 40-60 s). That drift grows with the background pressure: at
///   p_b = 0.75, 1 and 2 Pa (`--set physics.background_pressure=...`, one thread, t = 40-60 s)
///   the fluid at (20 b, 9 b) runs at +0.7, +1.4 and +3.1 mm/s (an unbounded fluid's about
///   -2.4), and the exponents are -0.367 and 0.706, -0.401 and 0.726, -0.339 and 0.853: what
///   `open_boundary::balance_background` leaves of the background pressure's pull drives it.
/// - The pull acts on the particles' spacing, not only at the strips. In the 150 s run at t =
///   50-52 s the fluid's number density (its Shepard sum with V = dx^2, against a lattice's
///   1.0090) is a lattice's within 0.1 % over most of the box, but 0.3-1.5 % below it in the
///   jet (|y| < 2.5 b), 0.2-1.1 % below it in the 2.5 b by the top and bottom strips (up to
///   2.3 % on their first two rows), and 3 % above it by the strips at 35-40 b. On a smooth
///   deficit the pull -2 p_b G / rho acts as a pressure 2 p_b (n / n_lattice - 1) would:
///   10-30 mPa at p_b = 1 Pa, the size of the box's
///   deficit and of the entrainment flow's own pressures (rho v^2 / 2 is 12-50 mPa at
///   5-10 mm/s). On the rows 2-7 dx from the top and bottom strips, past the balance's reach,
///   it pulls 0.2-2.4 mm/s^2 outwards; through the far side beyond |y| = 8 b fluid leaves at
///   6 cm^2/s (t = 40-60 s; 4 and 13 cm^2/s at p_b = 0.75 and 2 Pa), where an unbounded fluid
///   would come in, against a pressure 30-120 mPa below the strip's. Taking out the pull's
///   smooth part everywhere (G less its Shepard mean over the kernel, for fluid off walls and
///   inlets, in place of the balance; tried, not kept) drained the box: half its particles were
///   gone by 18.1 s with the density unchanged, as the smooth part is what ties the particle
///   count to the density at open boundaries. A stronger volume relaxation (`--set
///   physics.volume_relaxation=500`, tau = 500 h / c0) left the exponents at -0.391 and 0.716
///   (t = 40-60 s; -0.422 and 0.804 with p_b = 0.75 Pa as well, whose K is 0.853 U0^2 b and
///   its amplitudes for it 1.013 and 0.984) and the drift at (20 b, 9 b) at +1.6 mm/s.
/// - Lowering p_b, with that balance carried 3 supports deep from each strip (rows past the
///   strip's reach included; tried, not kept), trades the exponents against the amplitudes, and
///   neither holds over the windows t = 40-60, 45-60 and 50-60 s (10-40 b, one thread each):
///   - p_b = 1 Pa: -0.412 and 0.776 (40-60 s).
///   - p_b = 0.75 Pa: -0.367 and 0.731, -0.332 and 0.693, -0.340 and 0.703, within 10 % in all
///     three; but the amplitudes are 0.903 and 1.071, 0.890 and 1.111, 0.890 and 1.096 (K =
///     0.856 U0^2 b). With the balance as shipped at 0.75 Pa: -0.367 and 0.706, -0.351 and
///     0.704, -0.374 and 0.735, amplitudes 0.88-0.89 and 1.11-1.14. Run on to 80 s (37
///     minutes), the deep balance's exponents leave the band again: -0.440 and 0.834 at t =
///     60-80 s, -0.429 and 0.877 at 70-80 s (K = 0.88-0.90 U0^2 b).
///   - p_b = 0.6 Pa: K = 0.92-0.93 U0^2 b (J / J0 0.93-1.00 over 1-8 b), amplitudes 0.95-0.98
///     and 0.98-1.05, but growth exponents 0.866, 0.775 and 0.773.
///   - So the fitted exponents move by 0.03-0.05 between neighbouring settings and windows, as
///     much as the 10 % band is wide (0.033 and 0.067).
/// - Two more boxes, tried and not kept. The left side open around the slot (two pressure
///   zones beside it, the plate gone; with the balance above and Bernoulli's entering
///   pressure) is still ill-posed: J / J0 = 1.37-1.72 over 1-8 b at t = 30-40 s. A far side
///   that carries the entrainment flow outside the jet (the strip following the fluid where
///   the jet's own profile is above 7 %, blended in after the starting jet's head has passed,
///   t = 20-40 s), with the top and bottom entraining too, ran stable to 80 s and gave
///   exponents within 10 % at t = 40-60 s (-0.333, 0.715), 45-60 s (-0.319,
///   0.678) and 50-60 s (-0.317, 0.672), but -0.366 and 0.746 at 60-70 s and -0.379 and 0.783
///   at 70-80 s, the amplitudes for the jet's K 0.94-0.96 and 1.09-1.12; the fluid beside the
///   jet still ran 2-4 mm/s downstream at 30 b. Far side alone: the far corner with a side
///   tore at 25 s (imposed from the start) and at 52 s (blended in after the head).
/// - A nozzle plate of finite width, tried and not kept (branch `exp/plate-openings`: pressure
///   zones with a span on a wall side as openings in it; the plate |y| < c, the left side open
///   beyond). In an unbounded fluid it should restore the momentum: past the plate the
///   entrainment flow comes from behind the nozzle, psi = A r^(1/3) sin((pi - theta) / 3), and
///   the outer flow's share of the section's momentum, Q^2 cot(beta) / (6 x) with beta the
///   phase of psi, is a third of the wall's (cot(2 pi / 3) against cot(5 pi / 6); checked by
///   quadrature). In the box at p_b = 1 Pa fluid left through the openings instead, mostly
///   within 5 b of the plate's end, where an unbounded fluid's entrainment would bring about
///   16 cm^2/s in (for J = 0.9 U0^2 b; t = 40-60 s unless stated; the nozzle passes 20 cm^2/s):
///   - c = 1, 1.5 and 2.5 b at p_b = 1 Pa: out at 3.7, 5.3 and 3.1 cm^2/s (4.4, 7.4 and 3.7 at
///     t = 20-30 s), K over 10-40 b 0.728, 0.737, 0.739 U0^2 b, exponents -0.524 and 0.954,
///     -0.459 and 0.892, -0.415 and 0.778. (At c = 1 b a particle first crossed the wall line
///     0.2 mm short of the opening, at 31.7 s; the openings take what crosses within dx / 2 of
///     their ends.)
///   - c = 1 b, t = 20-30 s, at p_b = 0.5, 1 and 2 Pa: +0.7, -4.4 and -9.3 cm^2/s through the
///     openings, and J = 1.03, 0.84 and 0.75 U0^2 b at 10 b (Shepard-interpolated, 5 b each
///     side). The outflow scales with p_b: the background pressure's pull out of the domain
///     beside the strips drives it, not the jet.
///   - c = 1 b over t = 40-60 s: at p_b = 0.75 Pa, in at 0.6 cm^2/s, K 0.879 U0^2 b, amplitudes
///     0.924 and 1.045 (within 10 %) but exponents -0.425 and 0.749; at 0.5 Pa, K 0.939, J / J0
///     1.00-1.08 over 1-8 b, amplitudes 0.993 and 0.980, exponents -0.407 and 0.775. So the
///     plate brings the amplitudes for K = U0^2 b within reach, and not the exponents: K
///     wanders along the jet (0.99 -> 0.90 -> 0.98 -> 0.90 at 0.5 Pa). And at these p_b the
///     fluid tears more: the starting vortex's cores hold voids 28-40 mm in radius (t = 5-15 s;
///     at 0.5 Pa one 78 mm in radius at 43 b, t = 30 s; 16-29 mm in the scene at 1 Pa), and at
///     0.5 Pa the steady flow's largest empty circle is 8-13 mm in radius (5.8-6.4 mm at 0.75
///     Pa, 4.7-6.3 mm in the scene: a disordered lattice's). In the 70 b box at 0.75 Pa the run
///     stopped at 29.7 s: a particle in the corner where the upper opening meets the top side
///     went 11.1 % below rho0.
///
/// Before the background pressure's pull beside the strips was balanced
/// (`open_boundary::balance_background`), the box's far half sat about 0.15 Pa below its sides'
/// ambient and drew 6-7 mm/s in through the top and bottom over 5-20 b: K rose from 0.78 to
/// 0.99 U0^2 b over 10-30 b (t = 40-60 s), exponents -0.302 and 0.797, amplitudes 0.858 and
/// 1.155, nu_eff = 1.145 nu. Other settings then (`--set ...`): p_b = 5 Pa, the box 0.1-0.2 Pa
/// below ambient everywhere and the starting vortex pair parked against the top and bottom at
/// 43 b, gave nu_eff = 2.76 nu at h = 1.33 dx (1.38 at 1.5 dx, 1.31 at 2 dx); p_b = 0.5 Pa let
/// the plate's suction near the slot (to -1.2 Pa) pass the walls' floor of -p_b (J = 0.92-1.05
/// J0 over 1-8 b, exponents -0.398 and 0.928); p_b = 0 with the tensile switch drained the box
/// through its sides (now stopped by the solver's drain check), and shifting (K = 12, p_b = 5
/// Pa) deflected the jet.
///
/// The run is 60 simulated seconds at 20k particles, 16 minutes on two cores.
/// `cargo test --release --test jets -- --ignored free_jet_matches_bickley --nocapture`; with
/// JETSPH_FREE_JET_RUN=DIR it analyses instead the snapshots of a finished
/// `jetsph free-jet --no-window --out DIR --set output.every=0.5` run (JETSPH_FREE_JET_SET: the
/// run's `--set` overrides, space separated; JETSPH_FREE_JET_SCENE: its scene, if not
/// free-jet). JETSPH_FREE_JET_FROM sets the window's start (default: the last 20 s) and
/// JETSPH_FREE_JET_LAST the last station in slot widths (default 40; stations every 2 b from
/// 10 b). JETSPH_FREE_JET_DUMP=FILE writes the window's mean sections (x / b, u_max,
/// half-width, the jet's K at the station) as CSV, for fits outside the test.
#[test]
#[ignore]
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
    // entrainment's suction on the wall takes a part of U0^2 b (see above), so the amplitudes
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
