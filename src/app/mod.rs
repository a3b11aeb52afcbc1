//! The solver thread of the live app: it owns a [`Run`] (the solver and its output clock, as
//! a headless run steps it), steps it as fast as it can or paced to a real-time factor,
//! applies [`Command`]s between steps and publishes [`Frame`]s over a channel of capacity 1
//! that never blocks it (a frame not yet taken is replaced by the newer one). No GUI types:
//! the window, a test or a script drive it alike.
//!
//! A jet set-point change asked at time t is applied at t + dt (the next step ends there, as
//! a schedule entry ends a headless step), so the scene saved with the changes as its
//! schedule replays the session bit for bit.

pub mod developed;

use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use crossbeam_channel::{Receiver, RecvTimeoutError, Sender, TryRecvError, TrySendError};

use crate::render::field::{self, Field};
use crate::run::Run;
use crate::scene::{JetChange, MarkChange, Scene};
use crate::sph::{JetExit, Kind, Snapshot};

/// What the GUI (or a test) asks of the solver thread. Applied between steps, in order.
#[derive(Debug, Clone)]
pub enum Command {
    /// Stop stepping (a frame is still published, marked paused).
    Pause,
    /// Step again.
    Resume,
    /// Paused: one step, then stay paused. Running: pause.
    Step,
    /// Rebuild the current scene from t = 0.
    Reset,
    /// Replace the scene (and start it from t = 0, keeping the paused state).
    LoadScene(Box<Scene>),
    /// Colour by this field (the solver thread computes its values, vorticity included).
    ShowField(Field),
    /// Pace to this many simulated seconds per wall second; None: as fast as possible.
    SetPace(Option<f64>),
    /// Step on this backend from now on (the frame's message says which, or why not).
    SetBackend(crate::backend::Backend),
    /// Set the jet's mean exit velocity (m/s), from the end of the next step on.
    SetJetVelocity(f64),
    /// Move the nozzle's slot centre along its side (m), from the end of the next step on.
    MoveNozzle(f64),
    /// Save the solver's whole state to this file (output::state; `jetsph --restart FILE`
    /// continues it headless or in the window); the frame's message says where.
    SaveState(std::path::PathBuf),
    /// Continue from a saved state instead (its scene with it), keeping the paused state.
    LoadState(std::path::PathBuf),
    /// Step at full speed, publishing a frame only every quarter second, until this
    /// simulated time (or an instability); then go on as before.
    RunAhead(f64),
    /// Save the state to this file when the run first reaches this time (the developed
    /// state's cache, see [`developed`]).
    SaveAt(f64, std::path::PathBuf),
    /// Mark the fluid inside the box x in [x0, x1], y in [y0, y1] (m) ([`Solver::mark_fluid_in`]).
    ///
    /// [`Solver::mark_fluid_in`]: crate::sph::Solver::mark_fluid_in
    Mark { x: [f64; 2], y: [f64; 2] },
    /// Remove every mark.
    ClearMarks,
    /// Reply with the scene as it would replay this session: the changes made so far as its
    /// jet schedule and its marks, its end time the next output time (a headless run of it ends where the
    /// session is when stepped on to that time).
    SaveScene(Sender<Scene>),
    /// End the thread.
    Quit,
}

/// Whether the solver steps.
#[derive(Debug, Clone, PartialEq)]
pub enum Status {
    Running,
    Paused,
    /// The solver stopped: the instability message. Reset or LoadScene starts again.
    Unstable(String),
}

/// Counters published with each frame.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Stats {
    /// Simulated time (s) and steps.
    pub t: f64,
    pub steps: u64,
    /// The last step's dt (s).
    pub dt: f64,
    /// Fluid particles, and all particles.
    pub n_fluid: usize,
    pub n_particles: usize,
    /// Steps per wall second and simulated seconds per wall second, over the last second
    /// of stepping (0 while paused).
    pub steps_per_s: f64,
    pub sim_per_wall: f64,
    /// The jet's velocity and slot-centre set-points (m/s, m), pending changes included, and
    /// where it issues now (None: the scene has no nozzle).
    pub jet_velocity: Option<f64>,
    pub jet_position: Option<f64>,
    pub jet_exit: Option<JetExit>,
    /// The sound speed now (m/s; it follows the jet's velocity).
    pub c0: f64,
}

/// One published state: the snapshot, the shown field's value per particle and the counters.
#[derive(Debug, Clone)]
pub struct Frame {
    pub snapshot: Snapshot,
    pub field: Field,
    pub values: Vec<f32>,
    pub status: Status,
    pub stats: Stats,
    /// Counts resets and scene changes: plots and probes of an older generation are stale.
    pub generation: u64,
    /// The scene's name and smoothing length (m).
    pub scene_name: String,
    pub h: f64,
    /// The last command's word, one line: a refused set-point, where a state was saved.
    pub message: Option<String>,
    /// The time a run-ahead is stepping to, while it does.
    pub ahead: Option<f64>,
}

/// How the thread runs.
#[derive(Debug, Clone)]
pub struct Options {
    /// Start paused.
    pub paused: bool,
    /// Simulated seconds per wall second; None: free-running.
    pub pace: Option<f64>,
    /// Shortest wall time between two published frames while running.
    pub publish_every: Duration,
    /// Rayon threads of the solver (None: the global pool). The live app leaves a core to
    /// the window on small machines.
    pub threads: Option<usize>,
    /// Run the solver's threads at a lower priority (nice 10, Linux) so that a window sharing
    /// the machine gets the processor first and keeps its frame rate; the solver takes the rest.
    pub background: bool,
    pub field: Field,
    /// What steps the solver (`--backend`); where it cannot be had the CPU does, and the
    /// frame's message says why.
    pub backend: crate::backend::Backend,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            paused: false,
            pace: None,
            publish_every: Duration::from_millis(20),
            threads: None,
            background: false,
            field: Field::default(),
            backend: crate::backend::Backend::Cpu,
        }
    }
}

/// Lowers the calling thread's scheduling priority to nice 10 (best effort: a failure only
/// means the window shares the processor evenly).
fn lower_priority() {
    #[cfg(target_os = "linux")]
    // SAFETY: gettid and setpriority take no pointers; on Linux PRIO_PROCESS with a thread id
    // changes that thread only.
    unsafe {
        let tid = libc::gettid();
        libc::setpriority(libc::PRIO_PROCESS, tid as libc::id_t, 10);
    }
}

/// Writes a scene saved by [`Command::SaveScene`] as TOML, with a header saying what it is.
pub fn write_scene(scene: &Scene, path: &std::path::Path) -> Result<(), String> {
    let body = toml::to_string(scene).map_err(|e| format!("cannot write the scene: {e}"))?;
    let n = scene.jet.as_ref().map_or(0, |j| j.schedule.len());
    let text = format!(
        "# Saved by the jetsph window: scene {} with the session's {n} set-point changes as\n\
         # [jet].schedule. `jetsph THIS_FILE --no-window` replays the session to t_end = {} s.\n{body}",
        scene.name, scene.time.t_end
    );
    std::fs::write(path, text).map_err(|e| format!("{}: {e}", path.display()))
}

/// The handle the GUI holds: the two channel ends and the thread.
pub struct SolverThread {
    commands: Sender<Command>,
    frames: Receiver<Frame>,
    handle: Option<JoinHandle<()>>,
}

impl SolverThread {
    /// Starts the thread on `scene` (building the particles there, not on the caller's thread).
    pub fn spawn(scene: Scene, opts: Options) -> std::io::Result<Self> {
        let (cmd_tx, cmd_rx) = crossbeam_channel::unbounded();
        let (frame_tx, frame_rx) = crossbeam_channel::bounded(1);
        let drain = frame_rx.clone();
        let background = opts.background;
        let pool = match (opts.threads, background) {
            (None, false) => None,
            (n, _) => Some(
                rayon::ThreadPoolBuilder::new()
                    .num_threads(n.unwrap_or(0))
                    .thread_name(|i| format!("jetsph-solver-{i}"))
                    .start_handler(move |_| {
                        if background {
                            lower_priority();
                        }
                    })
                    .build()
                    .map_err(std::io::Error::other)?,
            ),
        };
        let handle = std::thread::Builder::new().name("jetsph-solver".into()).spawn(move || {
            if background {
                lower_priority();
            }
            let mut w = Worker::new(scene, opts, frame_tx, drain, cmd_rx);
            match pool {
                Some(p) => p.install(|| w.run()),
                None => w.run(),
            }
        })?;
        Ok(SolverThread { commands: cmd_tx, frames: frame_rx, handle: Some(handle) })
    }

    /// Queues a command (never blocks).
    pub fn send(&self, c: Command) {
        // The thread only ends on Quit or drop; a send after that has nobody to tell.
        let _ = self.commands.send(c);
    }

    /// The newest frame published since the last call, if any (never blocks).
    pub fn latest(&self) -> Option<Frame> {
        self.frames.try_recv().ok()
    }

    /// Waits up to `timeout` for a frame (for tests and scripts; the GUI uses [`Self::latest`]).
    pub fn wait_frame(&self, timeout: Duration) -> Option<Frame> {
        self.frames.recv_timeout(timeout).ok()
    }

    /// Waits up to `timeout` for a frame satisfying `pred`, dropping the others.
    pub fn wait_for(&self, timeout: Duration, pred: impl Fn(&Frame) -> bool) -> Option<Frame> {
        let end = Instant::now() + timeout;
        loop {
            let left = end.checked_duration_since(Instant::now())?;
            let f = self.frames.recv_timeout(left).ok()?;
            if pred(&f) {
                return Some(f);
            }
        }
    }
}

impl Drop for SolverThread {
    fn drop(&mut self) {
        let _ = self.commands.send(Command::Quit);
        if let Some(h) = self.handle.take() {
            let _ = h.join();
        }
    }
}

/// The thread's state.
struct Worker {
    /// The scene, its solver and the output clock, as in a headless run.
    run: Run,
    opts: Options,
    status: Status,
    generation: u64,
    frames: Sender<Frame>,
    drain: Receiver<Frame>,
    commands: Receiver<Command>,
    last_publish: Instant,
    /// Wall time and (steps, simulated time) at the start of the rate window.
    rate_from: (Instant, u64, f64),
    rates: (f64, f64),
    /// Pacing anchor: wall instant and simulated time when pacing last (re)started.
    pace_from: (Instant, f64),
    /// Set-point changes waiting for the end of the next step, and those applied.
    pending: Vec<JetChange>,
    applied: Vec<JetChange>,
    /// Marks made (and cleared) in this session, at the times they were made.
    marks: Vec<MarkChange>,
    message: Option<String>,
    /// The fluid mass at the run's t = 0 (kg/m), which a saved state keeps for its books.
    mass_initial: f64,
    /// The target of a run-ahead in progress.
    ahead: Option<f64>,
    /// A state to save when the run reaches a time.
    save_at: Option<(f64, std::path::PathBuf)>,
}

/// Puts `run` on `backend`: the line that says which was chosen (none for the CPU asked for),
/// or why the CPU steps it instead.
fn use_backend(run: &mut Run, backend: crate::backend::Backend) -> Option<String> {
    match run.use_backend(backend) {
        Ok(line) => line,
        Err(e) => Some(format!("{e}; the CPU steps it")),
    }
}

impl Worker {
    fn new(
        scene: Scene,
        opts: Options,
        frames: Sender<Frame>,
        drain: Receiver<Frame>,
        commands: Receiver<Command>,
    ) -> Self {
        let now = Instant::now();
        let mut run = Run::new(scene);
        let message = use_backend(&mut run, opts.backend);
        Worker {
            mass_initial: run.solver().totals().mass,
            ahead: None,
            save_at: None,
            run,
            pending: Vec::new(),
            applied: Vec::new(),
            marks: Vec::new(),
            message,
            status: if opts.paused { Status::Paused } else { Status::Running },
            opts,
            generation: 0,
            frames,
            drain,
            commands,
            last_publish: now,
            rate_from: (now, 0, 0.0),
            rates: (0.0, 0.0),
            pace_from: (now, 0.0),
        }
    }

    fn run(&mut self) {
        self.publish();
        loop {
            // Block for commands only when there is nothing to step (or pacing says wait).
            let wait = match (&self.status, self.ahead) {
                (Status::Unstable(_), _) => Some(Duration::MAX),
                (_, Some(_)) => None,
                (Status::Running, None) => self.pace_wait(),
                _ => Some(Duration::MAX),
            };
            let cmd = match wait {
                None => match self.commands.try_recv() {
                    Ok(c) => Some(c),
                    Err(TryRecvError::Empty) => None,
                    Err(TryRecvError::Disconnected) => return,
                },
                Some(d) => {
                    let got = if d == Duration::MAX {
                        self.commands.recv().map_err(|_| RecvTimeoutError::Disconnected)
                    } else {
                        self.commands.recv_timeout(d)
                    };
                    match got {
                        Ok(c) => Some(c),
                        Err(RecvTimeoutError::Timeout) => None,
                        Err(RecvTimeoutError::Disconnected) => return,
                    }
                }
            };
            if let Some(c) = cmd {
                if !self.apply(c) {
                    return;
                }
                continue;
            }
            if let Some(target) = self.ahead {
                self.step();
                let unstable = matches!(self.status, Status::Unstable(_));
                if unstable || self.run.solver().time() >= target - 1e-12 {
                    self.ahead = None;
                    self.restart_clocks();
                    self.publish();
                } else if self.last_publish.elapsed() >= Duration::from_millis(250) {
                    self.publish();
                }
            } else if self.status == Status::Running && self.pace_wait().is_none() {
                self.step();
                if self.last_publish.elapsed() >= self.opts.publish_every {
                    self.publish();
                }
            }
        }
    }

    /// How long pacing wants the thread to wait before the next step (None: step now).
    fn pace_wait(&self) -> Option<Duration> {
        let factor = self.opts.pace?;
        let ahead =
            self.run.solver().time() - self.pace_from.1 - factor * self.pace_from.0.elapsed().as_secs_f64();
        (ahead > 0.0).then(|| Duration::from_secs_f64((ahead / factor).min(0.05)))
    }

    /// Applies one command; false: quit.
    fn apply(&mut self, c: Command) -> bool {
        match c {
            Command::Quit => return false,
            Command::Pause => {
                if self.status == Status::Running {
                    self.status = Status::Paused;
                }
            }
            Command::Resume => {
                if self.status == Status::Paused {
                    self.status = Status::Running;
                    self.restart_clocks();
                }
            }
            Command::Step => {
                if self.status != Status::Running {
                    if self.status == Status::Paused {
                        self.step();
                    }
                } else {
                    self.status = Status::Paused;
                }
            }
            Command::Reset => self.rebuild(self.run.scene().clone()),
            Command::LoadScene(s) => self.rebuild(*s),
            Command::ShowField(f) => self.opts.field = f,
            Command::SetBackend(b) => {
                self.opts.backend = b;
                self.message = use_backend(&mut self.run, b).or_else(|| Some("backend: cpu".into()));
            }
            Command::SetPace(p) => {
                self.opts.pace = p.filter(|f| *f > 0.0);
                self.restart_clocks();
            }
            Command::SetJetVelocity(v) => self.queue(JetChange { t: 0.0, velocity: Some(v), position: None }),
            Command::MoveNozzle(p) => self.queue(JetChange { t: 0.0, velocity: None, position: Some(p) }),
            Command::SaveScene(reply) => {
                let _ = reply.send(self.saved_scene());
            }
            Command::SaveState(path) => self.message = Some(self.save_state(&path)),
            Command::LoadState(path) => match crate::restart::prepare(&path, &[]) {
                Ok(r) => {
                    let (name, t) = (r.scene.name.clone(), r.state.solver.time());
                    self.mass_initial = r.state.mass_initial;
                    self.reset_to(Run::resumed(r.scene, r.state.solver, r.state.next_output));
                    self.message = Some(format!("loaded {name} at t = {t:.4} s from {}", path.display()));
                }
                Err(e) => self.message = Some(e),
            },
            Command::SaveAt(t, path) => self.save_at = Some((t, path)),
            Command::Mark { x, y } => {
                let n = self.run.solver_mut().mark_fluid_in(x, y);
                let t = self.run.solver().time();
                self.marks.push(MarkChange { t, x: Some(x), y: Some(y), clear: false });
                self.message = Some(format!("marked {n} particles ({} in all)", self.run.solver().marked()));
            }
            Command::ClearMarks => {
                self.run.solver_mut().clear_marks();
                let t = self.run.solver().time();
                self.marks.push(MarkChange { t, x: None, y: None, clear: true });
                self.message = None;
            }
            Command::RunAhead(t) => {
                if t > self.run.solver().time() && !matches!(self.status, Status::Unstable(_)) {
                    self.ahead = Some(t);
                }
            }
        }
        self.publish();
        true
    }

    /// Queues a set-point change for the end of the next step (at once before the first
    /// step, which a replay applies before its first step too). Bad values are refused here
    /// with a message, so the schedule only ever holds changes the solver accepts.
    fn queue(&mut self, mut c: JetChange) {
        self.message = None;
        let (Some(_), Some(limits)) = (self.run.solver().jet_velocity(), self.run.scene().jet_limits())
        else {
            self.message = Some(format!("scene {} has no nozzle ([jet]) to control", self.run.scene().name));
            return;
        };
        if let Some(v) = c.velocity
            && let Err(e) = limits.check_velocity(v)
        {
            self.message = Some(format!("jet velocity: {e}"));
            return;
        }
        if let Some(p) = c.position {
            match limits.check_position(p) {
                Ok(p) => c.position = Some(p),
                Err(e) => {
                    self.message = Some(format!("jet position: {e}"));
                    return;
                }
            }
        }
        let t = self.run.solver().time();
        c.t = if self.run.solver().steps() == 0 { t } else { t + self.run.solver().dt().max(1e-9) };
        // A later change of the same set-point replaces one still waiting.
        self.pending.retain(|q| {
            !(q.t == c.t
                && (q.velocity.is_some() && c.velocity.is_some()
                    || q.position.is_some() && c.position.is_some()))
        });
        self.pending.push(c);
        if self.run.solver().steps() == 0 {
            self.apply_due();
        }
    }

    /// Applies the pending changes due now, in the order they came, and records them.
    fn apply_due(&mut self) {
        let t = self.run.solver().time();
        let due: Vec<JetChange> = self.pending.iter().filter(|c| c.t <= t + 1e-12).copied().collect();
        self.pending.retain(|c| c.t > t + 1e-12);
        for c in due {
            if let Some(v) = c.velocity
                && let Err(e) = self.run.solver_mut().set_jet_velocity(v)
            {
                self.message = Some(e);
                continue;
            }
            if let Some(p) = c.position
                && let Err(e) = self.run.solver_mut().set_jet_position(p)
            {
                self.message = Some(e);
                continue;
            }
            self.applied.push(c);
        }
    }

    /// The scene that replays this session: the applied and pending changes merged into the
    /// jet's schedule in time order, the output interval written out, and the end time the
    /// next output time (the session stops there too when stepped on: a headless run of the
    /// file then ends in the same state, bit for bit).
    fn saved_scene(&self) -> Scene {
        let mut s = self.run.scene().clone();
        s.output.every = self.run.every();
        s.time.t_end = self.run.next_output();
        if let Some(j) = s.jet.as_mut() {
            let mut all: Vec<JetChange> = j.schedule.clone();
            all.extend(self.applied.iter().chain(&self.pending).copied());
            // Stable: equal times keep their order (the file's first, then the session's).
            all.sort_by(|a, b| a.t.total_cmp(&b.t));
            j.schedule = all;
        }
        // The scene's own marks, then the session's, in time order (stable, as above).
        s.marks.extend(self.marks.iter().copied());
        s.marks.sort_by(|a, b| a.t.total_cmp(&b.t));
        s
    }

    /// Writes the state to `path`: the line saying where, or what failed.
    fn save_state(&self, path: &std::path::Path) -> String {
        let scene_toml = match toml::to_string(self.run.scene()) {
            Ok(t) => t,
            Err(e) => return format!("save state: cannot write the scene: {e}"),
        };
        // The rows passed so far number next_output_index; this state follows the last.
        let row = self.run.next_output_index() - 1;
        match crate::output::write_state(path, &self.run.state(&scene_toml, row, self.mass_initial)) {
            Ok(()) => {
                format!("saved the state at t = {:.4} s to {}", self.run.solver().time(), path.display())
            }
            Err(e) => format!("save state: {e:#}"),
        }
    }

    /// Starts `scene` from t = 0.
    fn rebuild(&mut self, scene: Scene) {
        let run = Run::new(scene);
        self.mass_initial = run.solver().totals().mass;
        self.reset_to(run);
    }

    /// Goes on with `run` (a new scene, or a loaded state): no changes pending or recorded.
    fn reset_to(&mut self, mut run: Run) {
        let said = use_backend(&mut run, self.opts.backend);
        self.run = run;
        self.ahead = None;
        self.save_at = None;
        self.pending.clear();
        self.applied.clear();
        self.marks.clear();
        self.message = said;
        self.generation += 1;
        if matches!(self.status, Status::Unstable(_)) {
            self.status = Status::Running;
        }
        self.restart_clocks();
    }

    fn restart_clocks(&mut self) {
        let now = Instant::now();
        self.rate_from = (now, self.run.solver().steps(), self.run.solver().time());
        self.pace_from = (now, self.run.solver().time());
    }

    fn step(&mut self) {
        self.apply_due();
        // The step ends at or before the next output time, exactly as in a headless run, and
        // at or before the next pending change.
        let t_change = self.pending.iter().map(|c| c.t).min_by(f64::total_cmp).unwrap_or(f64::INFINITY);
        if let Err(e) = self.run.step(t_change) {
            self.status = Status::Unstable(e.to_string());
            self.rates = (0.0, 0.0);
            self.publish();
            return;
        }
        if let Some((t, path)) = self.save_at.take_if(|(t, _)| self.run.solver().time() >= *t - 1e-12) {
            if let Some(dir) = path.parent() {
                let _ = std::fs::create_dir_all(dir);
            }
            let said = self.save_state(&path);
            self.message = Some(if said.starts_with("saved") {
                format!(
                    "the developed state (t = {t} s) is cached in {}: the window opens there next time",
                    path.display()
                )
            } else {
                said
            });
        }
        let (t0, s0, sim0) = self.rate_from;
        let wall = t0.elapsed().as_secs_f64();
        if wall >= 1.0 {
            self.rates =
                ((self.run.solver().steps() - s0) as f64 / wall, (self.run.solver().time() - sim0) / wall);
            self.rate_from = (Instant::now(), self.run.solver().steps(), self.run.solver().time());
        }
    }

    /// Publishes the current state, replacing a frame the receiver has not taken.
    fn publish(&mut self) {
        self.last_publish = Instant::now();
        let snapshot = self.run.solver().snapshot();
        let values = field::values(&snapshot, self.opts.field, self.run.solver().h());
        let running = self.status == Status::Running;
        let stats = Stats {
            t: self.run.solver().time(),
            steps: self.run.solver().steps(),
            dt: self.run.solver().dt(),
            n_fluid: snapshot.kind.iter().filter(|k| **k == Kind::Fluid).count(),
            n_particles: snapshot.len(),
            steps_per_s: if running { self.rates.0 } else { 0.0 },
            sim_per_wall: if running { self.rates.1 } else { 0.0 },
            jet_velocity: self
                .pending
                .iter()
                .rev()
                .find_map(|c| c.velocity)
                .or(self.run.solver().jet_velocity()),
            jet_position: self
                .pending
                .iter()
                .rev()
                .find_map(|c| c.position)
                .or(self.run.solver().jet_position()),
            jet_exit: self.run.solver().jet_exit(),
            c0: self.run.solver().c0(),
        };
        let frame = Frame {
            snapshot,
            field: self.opts.field,
            values,
            status: self.status.clone(),
            stats,
            generation: self.generation,
            scene_name: self.run.scene().name.clone(),
            h: self.run.solver().h(),
            message: self.message.clone(),
            ahead: self.ahead,
        };
        if let Err(TrySendError::Full(frame)) = self.frames.try_send(frame) {
            // Drop the stale frame; only this thread sends, so the slot is then free.
            let _ = self.drain.try_recv();
            let _ = self.frames.try_send(frame);
        }
    }
}
