//! Inflow and outflow buffers on the `open-channel` scene (issue 3's first target).

use jetsph::headless::{self, RunOptions};
use jetsph::scene;

/// Ten flow-through times of uniform channel flow: mass is booked exactly; over the last
/// flow-through time the mass flow in equals the flow out (measured difference 0.0 % once
/// steady, bound 1 %); the fluid particle count and kinetic energy are steady over the second
/// half (measured variation 0.0 % and 0.1 %, bound 1 %).
#[test]
fn open_channel_flow_rates_balance_and_hold_steady() {
    let loaded = scene::load("open-channel", &[]).unwrap();
    let rep = headless::run(&loaded.scene, &RunOptions::default()).unwrap();
    assert!(rep.instability.is_none(), "{:?}", rep.instability);
    let s = &rep.summary;
    let balance = s.mass_initial + s.mass_in - s.mass_out - s.mass_final;
    assert!(balance.abs() < 1e-9 * s.mass_initial, "mass balance {balance}");
    assert!(s.mass_in > 9.0 * s.mass_initial, "ten flow-through times pass {} kg", s.mass_in);
    let at = |t: f64| rep.series.iter().find(|r| (r.t - t).abs() < 1e-9).expect("row");
    let (a, b) = (at(9.0), at(10.0));
    let (q_in, q_out) = (b.mass_in - a.mass_in, b.mass_out - a.mass_out);
    eprintln!("open-channel: last second: in {q_in:.4} kg, out {q_out:.4} kg");
    assert!((q_in - q_out).abs() < 0.01 * q_in, "in {q_in} out {q_out}");
    let (mid, end) = (at(5.0), at(10.0));
    let dn = (end.n_fluid as f64 - mid.n_fluid as f64).abs() / mid.n_fluid as f64;
    let dk = (end.kinetic_energy - mid.kinetic_energy).abs() / mid.kinetic_energy;
    eprintln!("open-channel: t 5 -> 10 s: particles {dn:.4}, kinetic energy {dk:.4}");
    assert!(dn < 0.01 && dk < 0.01, "not steady: {dn} {dk}");
}

/// The depth stays within 1 % of the imposed one over ten flow-through times (issue 3). Not
/// met yet: the flow settles by t = 4 s to a steady state 1.2 % (outlet) to 2.1 % (inlet) too
/// deep, with the mean velocity 2 % low, so the flow rate holds; the inlet's pressure or the
/// free-surface particles' deceleration is the suspect.
#[test]
#[ignore = "steady depth 1.2-2.1 % above H; open in issue 3"]
fn open_channel_depth_within_one_percent() {
    let loaded = scene::load("open-channel", &[]).unwrap();
    let rep = headless::run(&loaded.scene, &RunOptions::default()).unwrap();
    let (h, dx) = (0.1, loaded.scene.resolution.dx);
    for k in 0..6 {
        let x0 = 0.1 * k as f64;
        let level = jetsph::diagnostics::surface_level(&rep.last, x0, x0 + 0.1, dx);
        assert!((level / h - 1.0).abs() < 0.01, "x {x0}: level {level}");
    }
}
