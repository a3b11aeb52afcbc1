//! Runs are bit-identical whatever the thread count.

mod common;

use jetsph::headless::{self, RunOptions};

/// The last snapshot of `case` with `set` run on one and on two threads, asserted equal.
fn same_on_one_and_two_threads(case: &str, set: &[&str]) -> jetsph::sph::Snapshot {
    let sc = common::load(case, set);
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| headless::run(&sc, &RunOptions::default()).unwrap().last)
    };
    let a = run(1);
    assert_eq!(a, run(2), "{case}");
    a
}

#[test]
fn one_and_two_threads_give_identical_snapshots() {
    // Walls, gravity, a free surface and both density-gradient passes.
    same_on_one_and_two_threads("dam-break", &["time.t_end=0.02", "resolution.dx=0.0125"]);
    // Inflow and outflow buffers: particles created and deleted.
    let a = same_on_one_and_two_threads("open-channel", &["time.t_end=0.3"]);
    assert!(a.kind.contains(&jetsph::sph::Kind::Inflow));
    // A nozzle that speeds up and moves along its wall (lanes opened and closed), pressure
    // strips passing flow both ways.
    let jet = [
        "time.t_end=0.8",
        "domain.x=[0.0,0.16]",
        "domain.y=[-0.08,0.08]",
        "fluid.blocks=[{x=[0.0,0.16],y=[-0.08,0.08]}]",
        "jet.schedule=[{t=0.1,velocity=0.15},{t=0.2,position=0.03}]",
    ];
    same_on_one_and_two_threads("free-jet", &jet);
    // Dual-criteria stepping (the default scene's): the frozen pairs of a narrow tank with its
    // jet and open ends.
    let tank = ["time.t_end=0.1", "domain.x=[-0.15,0.15]", "fluid.blocks=[{x=[-0.15,0.15],y=[0.0,0.2]}]"];
    let a = same_on_one_and_two_threads("tank-bottom-jet", &tank);
    assert!(a.kind.contains(&jetsph::sph::Kind::Inflow));
    // Periodic boundaries and particle shifting.
    same_on_one_and_two_threads("taylor-green", &["time.t_end=0.02", "resolution.dx=0.025"]);
}
