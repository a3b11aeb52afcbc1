//! Stepping a solver through a scene's output times: the loop a headless run and the live
//! window's solver thread share. Every step ends at or before the next output time, so both
//! reach the same states there, bit for bit, and record the same rows.

use crate::diagnostics::SeriesRow;
use crate::diagnostics::jet::{self, JetRow};
use crate::scene::Scene;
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
        Run { scene, solver, every, k: 1 }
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
        let result = self.solver.step(t_out.min(t_max));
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
