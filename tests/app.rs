//! The solver thread driven through its command channel, as the window drives it.

mod common;

use std::time::Duration;

use jetsph::app::{Command, Options, SolverThread, Status};
use jetsph::headless::{self, RunOptions};
use jetsph::render::field::Field;
use jetsph::scene;
use jetsph::sph::Kind;

const WAIT: Duration = Duration::from_secs(60);

fn coarse_jet() -> scene::Scene {
    scene::load("free-jet", &["resolution.dx=0.01".into(), "jet.width=0.04".into()]).unwrap().scene
}

/// Pause freezes the published state, Step advances exactly one step, Resume runs on, Reset
/// starts again from t = 0 in a new generation, and LoadScene swaps the scene.
#[test]
fn pause_step_resume_reset_load() {
    let app = SolverThread::spawn(coarse_jet(), Options::default()).unwrap();
    let f = app.wait_for(WAIT, |f| f.stats.steps >= 3).expect("steps while running");
    assert_eq!(f.status, Status::Running);
    assert_eq!(f.values.len(), f.snapshot.len());
    assert_eq!(f.generation, 0);

    app.send(Command::Pause);
    let paused = app.wait_for(WAIT, |f| f.status == Status::Paused).expect("a paused frame");
    // Nothing more is published while paused.
    assert!(app.wait_frame(Duration::from_millis(300)).is_none());

    app.send(Command::Step);
    let stepped = app.wait_frame(WAIT).expect("a frame after Step");
    assert_eq!(stepped.status, Status::Paused);
    assert_eq!(stepped.stats.steps, paused.stats.steps + 1);
    assert!(stepped.stats.t > paused.stats.t);
    assert_eq!(stepped.snapshot.t, stepped.stats.t);

    app.send(Command::Resume);
    let later = app.wait_for(WAIT, |f| f.stats.steps >= stepped.stats.steps + 3).expect("runs again");
    assert_eq!(later.status, Status::Running);

    app.send(Command::Reset);
    let reset = app.wait_for(WAIT, |f| f.generation == 1).expect("a reset frame");
    assert!(reset.stats.steps < later.stats.steps);
    // The first frame of the new generation is the initial state.
    assert!(reset.stats.t < 0.05, "{}", reset.stats.t);

    app.send(Command::Pause);
    app.send(Command::LoadScene(Box::new(scene::load("hydrostatic", &[]).unwrap().scene)));
    let loaded = app.wait_for(WAIT, |f| f.generation == 2).expect("a frame of the new scene");
    assert_eq!(loaded.scene_name, "hydrostatic");
    assert_eq!(loaded.stats.steps, 0);
    assert_eq!(loaded.status, Status::Paused);
}

/// ShowField switches the published values; vorticity is computed on the solver thread.
#[test]
fn shown_field_values() {
    let app = SolverThread::spawn(coarse_jet(), Options { paused: true, ..Options::default() }).unwrap();
    app.send(Command::ShowField(Field::Tracer));
    let f = app.wait_for(WAIT, |f| f.field == Field::Tracer).unwrap();
    for (v, c) in f.values.iter().zip(&f.snapshot.tracer) {
        assert_eq!(*v, *c as f32);
    }
    app.send(Command::ShowField(Field::Vorticity));
    let f = app.wait_for(WAIT, |f| f.field == Field::Vorticity).unwrap();
    // Fluid at rest at t = 0: no vorticity.
    assert!(f.values.iter().all(|w| w.abs() < 1e-6));
}

/// Paced at 0.05 simulated seconds per wall second, the solver does not run ahead by more
/// than the step it takes when the pace allows one (an advection step of the coarse jet is
/// about 0.03 s).
#[test]
fn pacing_holds_the_real_time_factor() {
    let opts = Options { pace: Some(0.05), ..Options::default() };
    let app = SolverThread::spawn(coarse_jet(), opts).unwrap();
    let start = std::time::Instant::now();
    std::thread::sleep(Duration::from_millis(1500));
    let f = app.wait_frame(WAIT).unwrap();
    let wall = start.elapsed().as_secs_f64();
    let (t, dt) = (f.stats.t, f.stats.dt);
    assert!(t <= 0.05 * wall + dt + 1e-9, "t = {t} after {wall} s (step {dt} s)");
    assert!(t >= 0.05 * wall - 2.0 * dt - 0.02, "t = {t} after {wall} s: behind the pace");
    assert!(f.stats.t > 0.0);
}

/// An unstable run reports its message and stays alive: Reset starts it again.
#[test]
fn instability_is_reported_and_reset_recovers() {
    // A wall-less dam break: the column falls out of the domain.
    let s = scene::load("dam-break", &["domain.bottom=\"none\"".into()]).unwrap().scene;
    let app = SolverThread::spawn(s, Options::default()).unwrap();
    let f = app.wait_for(WAIT, |f| matches!(f.status, Status::Unstable(_))).expect("goes unstable");
    let Status::Unstable(msg) = &f.status else { unreachable!() };
    assert!(msg.contains("unstable at t ="), "{msg}");
    app.send(Command::Reset);
    let r = app.wait_for(WAIT, |f| f.generation == 1).unwrap();
    assert_eq!(r.status, Status::Running);
    assert_eq!(r.stats.steps, 0);
}

/// The free jet in a 8 b x 8 b box, output every 0.05 s.
fn small_jet() -> scene::Scene {
    let mut set = common::SMALL_FREE_JET.to_vec();
    set.extend(["output.every=0.05", "jet.ramp=0.05"]);
    common::load("free-jet", &set)
}

/// Steps a paused session until `pred` holds for the published frame.
fn step_until(app: &SolverThread, pred: impl Fn(&jetsph::app::Frame) -> bool) -> jetsph::app::Frame {
    for _ in 0..10_000 {
        app.send(Command::Step);
        let f = app.wait_frame(WAIT).expect("a frame after each step");
        if pred(&f) {
            return f;
        }
    }
    panic!("never got there");
}

/// The jet commands change the running simulation (velocity, then the nozzle's place), marks
/// are made, cleared and made again, and the scene saved afterwards, with those changes as
/// its schedule and its marks, replays the session bit for bit in a headless run, the marked
/// particles included.
#[test]
fn jet_commands_and_the_saved_scene_replays_the_session() {
    let app = SolverThread::spawn(small_jet(), Options { paused: true, ..Options::default() }).unwrap();
    let f0 = app.wait_frame(WAIT).unwrap();
    assert_eq!(f0.stats.jet_velocity, Some(0.1));
    assert!(f0.stats.jet_position.unwrap().abs() <= 0.002 + 1e-12, "{:?}", f0.stats.jet_position);
    app.send(Command::Mark { x: [0.1, 0.16], y: [-0.08, 0.0] });
    let f = app.wait_frame(WAIT).unwrap();
    let marked = |s: &jetsph::sph::Snapshot| (0..s.len()).filter(|&i| s.marked(i)).count();
    assert!(marked(&f.snapshot) > 0);
    step_until(&app, |f| f.stats.steps == 20);
    app.send(Command::ClearMarks);
    assert_eq!(marked(&app.wait_frame(WAIT).unwrap().snapshot), 0);
    step_until(&app, |f| f.stats.steps == 30);
    app.send(Command::Mark { x: [0.0, 0.04], y: [0.0, 0.08] });
    app.wait_frame(WAIT).unwrap();
    step_until(&app, |f| f.stats.steps == 40);
    app.send(Command::SetJetVelocity(0.15));
    let f = app.wait_frame(WAIT).unwrap();
    assert_eq!(f.stats.jet_velocity, Some(0.15), "the read-out shows the new set-point at once");
    let f = step_until(&app, |f| f.stats.steps == 80);
    assert_eq!(f.stats.jet_velocity, Some(0.15));
    app.send(Command::MoveNozzle(0.03));
    app.wait_frame(WAIT).unwrap();
    let f = step_until(&app, |f| f.stats.steps == 120);
    let exit = f.stats.jet_exit.unwrap();
    assert!((exit.centre[1] - 0.03).abs() <= 0.004, "the nozzle moved: {:?}", exit.centre);
    assert!((f.stats.jet_position.unwrap() - exit.centre[1]).abs() < 1e-12);
    // The wall opened over the new slot: inflow buffer particles behind it.
    let s = &f.snapshot;
    let moved = (0..s.len()).filter(|&i| s.kind[i] == Kind::Inflow && s.y[i] > 0.02 && s.x[i] < 0.0).count();
    assert!(moved > 0);
    // A bad set-point is refused with a message and leaves the schedule alone.
    app.send(Command::SetJetVelocity(-1.0));
    let f = app.wait_frame(WAIT).unwrap();
    assert!(f.message.as_deref().unwrap_or("").contains("> 0 m/s"), "{:?}", f.message);

    let (tx, rx) = crossbeam_channel::bounded(1);
    app.send(Command::SaveScene(tx));
    let saved = rx.recv_timeout(WAIT).unwrap();
    app.wait_frame(WAIT).unwrap();
    let schedule = &saved.jet.as_ref().unwrap().schedule;
    assert_eq!(schedule.len(), 2, "{schedule:?}");
    assert_eq!(schedule[0].velocity, Some(0.15));
    assert_eq!(schedule[1].position, Some(0.03));
    assert_eq!(saved.marks.len(), 3, "{:?}", saved.marks);
    assert!(saved.marks[1].clear && saved.marks[0].t == 0.0 && saved.marks[2].t > saved.marks[1].t);
    let t_end = saved.time.t_end;
    assert!(t_end > f.stats.t && t_end <= f.stats.t + 0.05 + 1e-12);
    let last = step_until(&app, |f| f.stats.t >= t_end);
    assert_eq!(last.stats.t, t_end, "the session stops on the output time");

    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("session.toml");
    jetsph::app::write_scene(&saved, &path).unwrap();
    let replay_scene = scene::load(path.to_str().unwrap(), &[]).unwrap().scene;
    assert_eq!(replay_scene, saved);
    let report = headless::run(&replay_scene, &RunOptions::default()).unwrap();
    assert_eq!(report.summary.steps, last.stats.steps);
    let (a, b) = (&report.last, &last.snapshot);
    assert_eq!(a.t, b.t);
    assert_eq!(a.id, b.id);
    assert_eq!(a.x, b.x);
    assert_eq!(a.y, b.y);
    assert_eq!(a.u, b.u);
    assert_eq!(a.p, b.p);
    assert_eq!(a.tracer, b.tracer);
    assert_eq!(a.mark, b.mark);
    assert!(marked(a) > 0);
}

/// A state saved from the window loads back to the same particles; a run ahead from it
/// reaches its target at full speed, publishing a frame at most every quarter second, then
/// stays paused; a damaged file is a message, not a crash.
#[test]
fn saved_state_loads_back_and_runs_ahead() {
    let tmp = tempfile::tempdir().unwrap();
    let path = tmp.path().join("jet.state");
    let opts = Options { paused: true, ..Options::default() };
    let app = SolverThread::spawn(small_jet(), opts).unwrap();
    step_until(&app, |f| f.stats.steps >= 20);
    app.send(Command::SaveState(path.clone()));
    // The frame published with the message is the state saved.
    let saved = app.wait_for(WAIT, |f| f.message.is_some()).expect("a frame after saving");
    assert!(saved.message.as_deref().is_some_and(|m| m.contains("saved the state")), "{:?}", saved.message);
    step_until(&app, |f| f.stats.steps >= 30);

    app.send(Command::LoadState(path.clone()));
    let loaded = app.wait_for(WAIT, |f| f.generation == 1).expect("the loaded state");
    assert_eq!(loaded.status, Status::Paused);
    assert_eq!(loaded.stats.steps, saved.stats.steps);
    assert_eq!(loaded.snapshot.x, saved.snapshot.x);
    assert_eq!(loaded.snapshot.p, saved.snapshot.p);

    let target = loaded.stats.t + 0.05;
    let start = std::time::Instant::now();
    app.send(Command::RunAhead(target));
    let frames = std::cell::Cell::new(0);
    let done = app
        .wait_for(WAIT, |f| {
            frames.set(frames.get() + 1);
            f.ahead.is_none() && f.stats.t >= target - 1e-12
        })
        .expect("reaches the target");
    let frames = frames.get();
    let wall = start.elapsed().as_secs_f64();
    assert_eq!(done.status, Status::Paused);
    assert!(frames as f64 <= 4.0 * wall + 3.0, "{frames} frames in {wall:.2} s");
    eprintln!("run ahead {:.3} s of simulated time in {wall:.2} s, {frames} frames", 0.05);

    std::fs::write(&path, b"not a state").unwrap();
    app.send(Command::LoadState(path.clone()));
    let f = app
        .wait_for(WAIT, |f| f.message.as_deref().is_some_and(|m| !m.contains("loaded")))
        .expect("a frame with the message");
    assert!(f.message.as_deref().is_some_and(|m| m.contains("not a jetsph state file")), "{:?}", f.message);
    assert_eq!(f.generation, 1, "nothing loaded");
}

/// SaveAt writes the state once the run reaches its time, and says so (the developed state's
/// cache, which the window opens on next time).
#[test]
fn a_state_is_saved_when_the_run_reaches_its_time() {
    let tmp = tempfile::tempdir().unwrap();
    let path = tmp.path().join("cache").join("developed.state");
    let app = SolverThread::spawn(small_jet(), Options { paused: true, ..Options::default() }).unwrap();
    app.send(Command::SaveAt(0.02, path.clone()));
    let f = step_until(&app, |f| f.message.as_deref().is_some_and(|m| m.contains("is cached in")));
    assert!(f.stats.t >= 0.02, "{}", f.stats.t);
    let state = jetsph::output::read_state(&path).expect("a state file");
    assert!(state.solver.time() >= 0.02 && state.solver.time() < 0.02 + 0.01);
}
