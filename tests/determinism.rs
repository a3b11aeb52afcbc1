//! Runs are bit-identical whatever the thread count.

mod common;

use jetsph::headless::{self, RunOptions};

fn run_with_threads(case: &str, set: &[&str], threads: usize) -> jetsph::sph::Snapshot {
    let sc = common::load(case, set);
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
    pool.install(|| headless::run(&sc, &RunOptions::default()).unwrap().last)
}

#[test]
fn one_and_two_threads_give_identical_snapshots() {
    // Walls, gravity, a free surface and both density-gradient passes.
    let a = run_with_threads("dam-break", &["time.t_end=0.02", "resolution.dx=0.0125"], 1);
    let b = run_with_threads("dam-break", &["time.t_end=0.02", "resolution.dx=0.0125"], 2);
    assert_eq!(a, b);
    // Inflow and outflow buffers: particles created and deleted.
    let a = run_with_threads("open-channel", &["time.t_end=0.3"], 1);
    let b = run_with_threads("open-channel", &["time.t_end=0.3"], 2);
    assert!(a.kind.contains(&jetsph::sph::Kind::Inflow));
    assert_eq!(a, b);
    // A nozzle that speeds up and moves along its wall (lanes opened and closed), pressure
    // strips passing flow both ways.
    let jet = [
        "time.t_end=0.8",
        "domain.x=[0.0,0.16]",
        "domain.y=[-0.08,0.08]",
        "fluid.blocks=[{x=[0.0,0.16],y=[-0.08,0.08]}]",
        "jet.schedule=[{t=0.1,velocity=0.15},{t=0.2,position=0.03}]",
    ];
    let a = run_with_threads("free-jet", &jet, 1);
    let b = run_with_threads("free-jet", &jet, 2);
    assert_eq!(a, b);
    // Periodic boundaries and particle shifting.
    let a = run_with_threads("taylor-green", &["time.t_end=0.02", "resolution.dx=0.025"], 1);
    let b = run_with_threads("taylor-green", &["time.t_end=0.02", "resolution.dx=0.025"], 2);
    assert_eq!(a, b);
}
