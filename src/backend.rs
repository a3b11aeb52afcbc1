//! Which backend steps a run: the CPU solver, the reference, or the GPU's (feature `gpu`),
//! which runs the same scheme on the device and hands the state back at output times.

use crate::sph::{Instability, Solver};

/// The backend asked for (`--backend`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Backend {
    #[default]
    Cpu,
    Gpu,
    /// The GPU where a hardware adapter exists and it can run the scene, else the CPU.
    Auto,
}

impl std::str::FromStr for Backend {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "cpu" => Ok(Backend::Cpu),
            "gpu" => Ok(Backend::Gpu),
            "auto" => Ok(Backend::Auto),
            _ => Err(format!("--backend: '{s}'; allowed: cpu, gpu, auto")),
        }
    }
}

impl std::fmt::Display for Backend {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Backend::Cpu => "cpu",
            Backend::Gpu => "gpu",
            Backend::Auto => "auto",
        })
    }
}

/// Advection steps the GPU takes between two hand-backs of its state to the solver.
pub const GPU_STEPS: u64 = 16;

/// What steps a run's solver.
#[derive(Default)]
pub enum Stepper {
    #[default]
    Cpu,
    /// The GPU, with the advection steps it takes between two hand-backs of its state.
    #[cfg(feature = "gpu")]
    Gpu(Box<crate::gpu::GpuStepper>, u64),
}

impl Stepper {
    /// The stepper `backend` asks for on `solver`, with the line that says which was chosen
    /// and on what (none for the CPU asked for); an error where `gpu` cannot be had.
    pub fn choose(backend: Backend, solver: &Solver) -> Result<(Stepper, Option<String>), String> {
        match backend {
            Backend::Cpu => Ok((Stepper::Cpu, None)),
            #[cfg(feature = "gpu")]
            Backend::Gpu => {
                let g = crate::gpu::Compute::open(false)
                    .and_then(|c| crate::gpu::GpuStepper::new(solver, c))
                    .map_err(|e| format!("--backend gpu: {e}"))?;
                let line = format!("backend: gpu on {}", g.describe());
                Ok((Stepper::Gpu(Box::new(g), GPU_STEPS), Some(line)))
            }
            #[cfg(feature = "gpu")]
            Backend::Auto => {
                let chosen =
                    crate::gpu::Compute::open(true).and_then(|c| crate::gpu::GpuStepper::new(solver, c));
                Ok(match chosen {
                    Ok(g) => {
                        let line = format!("backend: gpu on {} (auto)", g.describe());
                        (Stepper::Gpu(Box::new(g), GPU_STEPS), Some(line))
                    }
                    Err(why) => (Stepper::Cpu, Some(format!("backend: cpu (auto: {why})"))),
                })
            }
            #[cfg(not(feature = "gpu"))]
            Backend::Gpu => {
                let _ = solver;
                Err("--backend gpu: this build has no GPU backend (built without the `gpu` feature)".into())
            }
            #[cfg(not(feature = "gpu"))]
            Backend::Auto => {
                Ok((Stepper::Cpu, Some("backend: cpu (auto: built without the `gpu` feature)".into())))
            }
        }
    }

    /// Has the GPU hand its state back after every advection step (a run observed between
    /// output times: offscreen frames, a sweep's samples), as the CPU's steps come.
    pub fn hand_back_each_step(&mut self) {
        #[cfg(feature = "gpu")]
        if let Stepper::Gpu(_, steps) = self {
            *steps = 1;
        }
    }

    /// Splits the GPU's time by stage from now on (timestamp queries, one pass a dispatch:
    /// `jetsph bench`): whether it can; the CPU splits its time always.
    pub fn time_stages(&mut self) -> bool {
        match self {
            Stepper::Cpu => true,
            #[cfg(feature = "gpu")]
            Stepper::Gpu(g, _) => g.time_stages(),
        }
    }

    /// Advances `solver` towards `t_max`: the CPU one step, the GPU up to [`GPU_STEPS`]
    /// advection steps (one where [`Self::hand_back_each_step`]), its state written back at
    /// the end (so progress and Ctrl+C follow within that many steps; the split, by count,
    /// keeps runs repeatable).
    pub fn step(&mut self, solver: &mut Solver, t_max: f64) -> Result<(), Instability> {
        match self {
            Stepper::Cpu => solver.step(t_max),
            #[cfg(feature = "gpu")]
            Stepper::Gpu(g, steps) => g.advance(solver, t_max, *steps),
        }
    }
}
