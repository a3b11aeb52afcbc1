//! Stepping a solver through a scene's output times: the loop a headless run and the live
//! window's solver thread share. Every step ends at or before the next output time, so both
//! reach the same states there, bit for bit, and record the same rows.

use crate::backend::{Backend, Stepper};
use crate::diagnostics::SeriesRow;
use crate::diagnostics::jet::{self, JetRow};
use crate::scene::Scene;
use crate::sph::integrator::step_limits;
use crate::sph::model::Viscosity;
use crate::sph::{Instability, Snapshot, Solver};

/// The output interval: the scene's, or t_end / 20.
pub fn output_interval(scene: &Scene) -> f64 {
    if scene.output.every > 0.0 { scene.output.every } else { scene.time.t_end / 20.0 }
}

/// The k-th output time (k >= 1; the initial state is output 0): k * every, the first one
/// at or past t_end capped to t_end. Later ones (a window running on) are the plain multiples.
pub fn output_time(k: u64, every: f64, t_end: f64) -> f64 {
    let t = k as f64 * every;
    if (k - 1) as f64 * every < t_end { t.min(t_end) } else { t }
}

/// A scene's solver and its output clock.
pub struct Run {
    scene: Scene,
    solver: Solver,
    stepper: Stepper,
    every: f64,
    /// The index of the next output time.
    k: u64,
}

/// What a run records at an output time.
#[derive(Debug, Clone)]
pub struct Record {
    pub series: SeriesRow,
    /// The state, where asked for.
    pub snapshot: Option<Snapshot>,
    /// The jet's sections, where asked for and the scene has a nozzle.
    pub jet: Option<Vec<JetRow>>,
}

impl Run {
    /// Builds the solver of `scene` at t = 0.
    pub fn new(scene: Scene) -> Self {
        let solver = Solver::new(&scene);
        let every = output_interval(&scene);
        Run { scene, solver, stepper: Stepper::Cpu, every, k: 1 }
    }

    /// A run continuing from a saved state: `solver` as saved, its clock at output index `k`.
    pub fn resumed(scene: Scene, solver: Solver, k: u64) -> Self {
        let every = output_interval(&scene);
        Run { scene, solver, stepper: Stepper::Cpu, every, k }
    }

    /// Steps the run on `backend` from now on; returns the line that says which was chosen
    /// (none where the CPU was asked for), or why it cannot be had.
    pub fn use_backend(&mut self, backend: Backend) -> Result<Option<String>, String> {
        let (stepper, line) = Stepper::choose(backend, &self.solver)?;
        self.stepper = stepper;
        Ok(line)
    }

    /// Has the backend hand its state back after every step (see
    /// [`Stepper::hand_back_each_step`]).
    pub fn hand_back_each_step(&mut self) {
        self.stepper.hand_back_each_step();
    }

    /// Splits the backend's time by stage from now on (see [`Stepper::time_stages`]).
    pub fn time_stages(&mut self) -> bool {
        self.stepper.time_stages()
    }

    /// The index of the next output time (the run's clock, as a saved state keeps it).
    pub fn next_output_index(&self) -> u64 {
        self.k
    }

    /// The run's state to save, as series row `row` of a run whose fluid mass at t = 0 was
    /// `mass_initial`; `scene_toml` is its scene as TOML.
    pub fn state<'a>(
        &'a self,
        scene_toml: &'a str,
        row: u64,
        mass_initial: f64,
    ) -> crate::output::StateRef<'a> {
        crate::output::StateRef { scene_toml, row, next_output: self.k, mass_initial, solver: &self.solver }
    }

    pub fn scene(&self) -> &Scene {
        &self.scene
    }

    pub fn solver(&self) -> &Solver {
        &self.solver
    }

    /// The solver, for set-point changes between steps.
    pub fn solver_mut(&mut self) -> &mut Solver {
        &mut self.solver
    }

    /// The output interval (s).
    pub fn every(&self) -> f64 {
        self.every
    }

    /// The next output time ahead of the solver.
    pub fn next_output(&self) -> f64 {
        output_time(self.k, self.every, self.scene.time.t_end)
    }

    /// Whether the solver has reached the scene's end time.
    pub fn finished(&self) -> bool {
        self.solver.time() >= self.scene.time.t_end
    }

    /// One step, ending at or before the next output time and `t_max`: whether it reached
    /// the output time (its rows are then due), or the instability that stopped the solver.
    pub fn step(&mut self, t_max: f64) -> Result<bool, Instability> {
        let t_out = self.next_output();
        let result = self.stepper.step(&mut self.solver, t_out.min(t_max));
        let reached = self.solver.time() >= t_out;
        if reached {
            self.k += 1;
        }
        result.map(|()| reached)
    }

    /// The current state's records: the series row; with `jet`, the jet's rows (a nozzle's
    /// scene only); with `snapshot`, the snapshot.
    pub fn record(&self, jet: bool, snapshot: bool) -> Record {
        let series = SeriesRow::of(&self.solver);
        let exit = self.solver.jet_exit().filter(|_| jet);
        let snap = (snapshot || exit.is_some()).then(|| self.solver.snapshot());
        let jet = exit.zip(snap.as_ref()).map(|(e, s)| jet::rows(&self.scene, &self.solver, s, &e));
        Record { series, snapshot: snap.filter(|_| snapshot), jet }
    }
}

/// Bytes a particle takes in one snapshot (its CSV row and its VTK PolyData entry): 275 in
/// `tank-bottom-jet`'s snapshots (2.4 MB for 8,858 particles).
pub const SNAPSHOT_BYTES_PER_PARTICLE: f64 = 300.0;

/// Largest number of steps, and largest output size (bytes), a run may take without `--force`.
pub const MAX_STEPS: f64 = 1e8;
pub const MAX_OUTPUT_BYTES: f64 = 1e10;

/// What a run of a scene will cost, estimated before it starts from the step that the scene
/// implies: the solver's limits ([`step_limits`]) at the sound speed of the fastest jet the
/// scene sets, with the flow's speed left out and g for the acceleration, and the output
/// interval (each step ends at or before an output time); and the snapshots' size.
#[derive(Debug, Clone, PartialEq)]
pub struct Estimate {
    pub dt: f64,
    pub steps: f64,
    /// The limit that sets dt, with the fields behind it.
    pub step_limit: String,
    pub fluid_particles: f64,
    pub snapshots: f64,
    pub output_bytes: f64,
}

impl Estimate {
    pub fn of(scene: &Scene) -> Self {
        let h = scene.h();
        let jet_fastest = scene
            .jet
            .as_ref()
            .map(|j| j.schedule.iter().filter_map(|c| c.velocity).fold(j.velocity, f64::max));
        let c0 = scene.sound_speed(jet_fastest);
        let cfl = scene.time.cfl.unwrap_or_else(|| scene.time.integrator.default_cfl());
        let visc = Viscosity::of(scene.fluid.nu, scene.fluid.alpha, h, c0);
        let (nu, k) = (visc.nu(), visc.dt_factor());
        let [acoustic, viscous, force] = step_limits(cfl, k, h, c0, nu, 0.0, scene.g());
        // Every step ends at or before the next output time.
        let every = output_interval(scene);
        let dt = acoustic.min(viscous).min(force).min(every);
        let step_limit = if dt == every {
            format!("output.every = {every:e} s: each step ends at or before the next output time")
        } else if dt == acoustic {
            format!(
                "the acoustic limit time.cfl h / c0 (time.cfl = {cfl}, h = {h:.3e} m, c0 = {c0:.3e} m/s from \
                 physics.mach_factor = {} times the fastest of physics.u_ref, jet.velocity and sqrt(g H))",
                scene.physics.mach_factor
            )
        } else if dt == viscous {
            format!(
                "the viscous limit {k} h^2 / nu (nu = {nu:.3e} m^2/s from fluid.nu or fluid.alpha, h = {h:.3e} m)"
            )
        } else {
            format!("the body-force limit 0.25 sqrt(h / g) (h = {h:.3e} m from resolution.dx)")
        };
        let dx = scene.resolution.dx;
        let fluid_particles: f64 =
            scene.fluid.blocks.iter().map(|b| (b.x[1] - b.x[0]) * (b.y[1] - b.y[0]) / (dx * dx)).sum();
        let snapshots = if scene.output.snapshots { (scene.time.t_end / every).floor() + 2.0 } else { 0.0 };
        Estimate {
            dt,
            steps: scene.time.t_end / dt,
            step_limit,
            fluid_particles,
            snapshots,
            output_bytes: snapshots * fluid_particles * SNAPSHOT_BYTES_PER_PARTICLE,
        }
    }

    /// Why a run is refused without `--force`: more than [`MAX_STEPS`] steps or more than
    /// [`MAX_OUTPUT_BYTES`] of snapshots (`writes`: whether it writes any), in one line.
    pub fn refusal(&self, writes: bool) -> Option<String> {
        if self.steps.is_nan() || self.steps > MAX_STEPS {
            return Some(format!(
                "the run would take about {:.1e} steps (dt about {:.1e} s, set by {}; time.t_end over dt), \
                 more than {MAX_STEPS:.0e}: add --force to run it anyway",
                self.steps, self.dt, self.step_limit
            ));
        }
        if writes && self.output_bytes > MAX_OUTPUT_BYTES {
            return Some(format!(
                "the run would write about {:.1} GB ({:.0} snapshots, output.every and time.t_end, of {:.0} fluid \
                 particles, resolution.dx), more than {:.0} GB: add --force to write them anyway",
                self.output_bytes / 1e9,
                self.snapshots,
                self.fluid_particles,
                MAX_OUTPUT_BYTES / 1e9
            ));
        }
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every built-in scene runs unrefused, writing its snapshots, and so does the tank's
    /// 50 s run (2.1e5 steps estimated at the Verlet scheme's step; the symplectic scheme's
    /// run, at half that step, took the 4.2e5 its estimate said); a jet at 1e9 m/s is refused on
    /// its step count and a snapshot every nanosecond on its steps (each ends at an output).
    #[test]
    fn estimates_refuse_only_runs_that_cannot_finish() {
        for (name, _) in crate::scene::builtin_list() {
            let sc = crate::scene::load(&name, &[]).unwrap().scene;
            let e = Estimate::of(&sc);
            assert!(e.refusal(true).is_none(), "{name}: {e:?}");
            assert!(e.steps > 0.0 && e.output_bytes > 0.0, "{name}: {e:?}");
        }
        let long = crate::scene::load("tank-bottom-jet", &["time.t_end=50.0".into()]).unwrap().scene;
        let e = Estimate::of(&long);
        assert!((1.5e5..3e5).contains(&e.steps) && e.refusal(true).is_none(), "{e:?}");
        let fast = crate::scene::load("tank-bottom-jet", &["jet.velocity=1e9".into()]).unwrap().scene;
        let why = Estimate::of(&fast).refusal(false).expect("refused");
        assert!(why.contains("steps") && why.contains("jet.velocity") && why.contains("--force"), "{why}");
        let often = crate::scene::load("taylor-green", &["output.every=1e-9".into()]).unwrap().scene;
        let why = Estimate::of(&often).refusal(true).expect("refused");
        assert!(why.contains("output.every"), "{why}");
    }
}
