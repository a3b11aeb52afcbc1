//! Construction: the particles, the neighbour grid and the scheme's constants of a scene.

use super::nozzle::JetSetup;
use super::{Solver, Work};
use crate::scene::{DensityDiffusion, Scene, Side, SoundSpeedRule};
use crate::sph::kernel::Kernel;
use crate::sph::model::{Model, Viscosity};
use crate::sph::neighbours::{Axis, CellGrid};
use crate::sph::open_boundary;
use crate::sph::particles::PermuteScratch;
use crate::sph::setup;
use crate::sph::snapshot::Kind;

impl Solver {
    /// Builds the particles of a validated scene.
    pub fn new(scene: &Scene) -> Self {
        let res = &scene.resolution;
        let h = scene.h();
        let rule = ModelRule::new(scene);
        let jet_velocity = scene.jet.as_ref().map(|j| j.velocity);
        let c0 = rule.sound.c0(jet_velocity);
        let model = rule.model(c0, jet_velocity);
        let kernel = model.kernel;
        let d = &scene.domain;
        let wall_layers = scene.wall_layers();
        let layers = scene.layers_depth();
        let zones = open_boundary::zones(scene, layers);
        let imposed = setup::imposed_pressure(scene, c0);
        let parts = setup::build_particles(scene, c0, &zones, &imposed);
        let axis = |min: f64, max: f64, lo: Side, hi: Side| {
            let periodic = lo == Side::Periodic;
            let ext = |s: Side| match s {
                Side::NoSlip | Side::FreeSlip => layers,
                Side::None => 2.0 * h,
                Side::Open => layers + 2.0 * h,
                Side::Periodic => 0.0,
            };
            Axis::new(min - ext(lo), max + ext(hi), kernel.support(), periodic)
        };
        let grid =
            CellGrid::new(axis(d.x[0], d.x[1], d.left, d.right), axis(d.y[0], d.y[1], d.bottom, d.top));
        let integrator = scene.time.integrator;
        let n_fluid0 = parts.kind.iter().filter(|&&k| k == Kind::Fluid).count();
        let mut solver = Solver {
            parts,
            model,
            grid,
            integrator,
            cfl: scene.time.cfl.unwrap_or_else(|| integrator.default_cfl()),
            domain: (d.x, d.y),
            sides: [d.left, d.right, d.bottom, d.top],
            t: 0.0,
            step: 0,
            dt: 0.0,
            skin: 0.2 * h,
            skin_used: 0.2 * h,
            built_at: Vec::new(),
            moved: 0.0,
            last_reach: 0.0,
            mass_in: 0.0,
            mass_out: 0.0,
            mass_jet: 0.0,
            created: 0,
            deleted: 0,
            wall_contacts: 0,
            work: Work::default(),
            aux: Vec::new(),
            wall_state: Vec::new(),
            vol: Vec::new(),
            rates: Vec::new(),
            s0: Vec::new(),
            acc: Vec::new(),
            scratch: PermuteScratch::default(),
            shift: Vec::new(),
            pairs: Default::default(),
            balance: Vec::new(),
            wall_pressure: Vec::new(),
            packed: Vec::new(),
            shifting: scene.physics.shifting,
            verlet_ready: false,
            a_max_last: 0.0,
            shifting_strength: scene.physics.shifting_strength,
            damping: crate::sph::damping::AcousticDamping::new(
                scene.physics.acoustic_damping,
                (d.x, d.y),
                [d.left, d.right, d.bottom, d.top],
                res.dx,
            ),
            divergence: Vec::new(),
            dx: res.dx,
            n_fluid0,
            excess_integral: 0.0,
            zones,
            open_sides: open_boundary::open_sides(scene),
            imposed,
            rule,
            jet: JetSetup::new(scene),
            name: scene.name.clone(),
            depth: scene.depth(),
            nu: scene.fluid.nu.unwrap_or(0.0),
            wall_layers,
            blocks: scene.fluid.blocks.clone(),
            next_change: 0,
            marks: scene.marks.clone(),
            next_mark: 0,
            notes: Vec::new(),
        };
        // Marks at t = 0 are on the first snapshot.
        solver.apply_marks();
        solver
    }
}

/// What the scheme's constants are derived from, read from the scene once: [`Self::model`]
/// gives them at sound speed c0 (the artificial viscosity and the density diffusion scale with
/// h c0) and jet velocity U (the background pressure, a fraction of the jet's dynamic pressure,
/// scales with (U / U_scene)^2).
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, PartialEq)]
pub(super) struct ModelRule {
    /// The scene's sound-speed rule, which c0 follows as the jet's set-point changes.
    pub(super) sound: SoundSpeedRule,
    /// The scene's jet velocity, the background pressure's reference.
    jet_velocity: Option<f64>,
    h: f64,
    kernel: Kernel,
    rho0: f64,
    nu: Option<f64>,
    alpha: f64,
    delta: f64,
    diffusion: DensityDiffusion,
    tensile_switch: bool,
    tensile_at_outflow: bool,
    gravity: [f64; 2],
    walls: [f64; 4],
    background_pressure: f64,
    volume_relaxation: f64,
    lattice_shepard: f64,
}

impl ModelRule {
    pub(super) fn new(scene: &Scene) -> Self {
        let h = scene.h();
        let kernel = Kernel::new(h);
        // Only wall sides mirror: a bed running on under an open side's buffer is a bed
        // there, not a corner.
        let d = &scene.domain;
        let line = |v: f64, s: Side, away: f64| if s.is_wall() { v } else { away };
        ModelRule {
            sound: scene.sound_speed_rule(),
            jet_velocity: scene.jet.as_ref().map(|j| j.velocity),
            h,
            kernel,
            rho0: scene.fluid.rho0,
            nu: scene.fluid.nu,
            alpha: scene.fluid.alpha,
            delta: scene.physics.delta,
            diffusion: scene.physics.density_diffusion,
            tensile_switch: scene.physics.tensile_switch,
            // Not in a tank: pressure strips under a free surface (see `rates`).
            tensile_at_outflow: !scene.physics.free_surface || scene.pressure.is_empty(),
            gravity: scene.fluid.gravity,
            walls: [
                line(d.x[0], d.left, f64::NEG_INFINITY),
                line(d.x[1], d.right, f64::INFINITY),
                line(d.y[0], d.bottom, f64::NEG_INFINITY),
                line(d.y[1], d.top, f64::INFINITY),
            ],
            background_pressure: scene.physics.background_pressure,
            volume_relaxation: scene.physics.volume_relaxation,
            lattice_shepard: kernel.lattice_shepard(scene.resolution.dx),
        }
    }

    /// The scheme's constants at sound speed c0 and jet velocity `jet_velocity`.
    pub(super) fn model(&self, c0: f64, jet_velocity: Option<f64>) -> Model {
        let pb_scale = match (self.jet_velocity, jet_velocity) {
            (Some(j), Some(u)) => (u / j).powi(2),
            _ => 1.0,
        };
        let h = self.h;
        let viscosity = Viscosity::of(self.nu, self.alpha, h, c0);
        Model {
            kernel: self.kernel,
            rho0: self.rho0,
            c0,
            viscosity,
            diffusion_coef: self.delta * h * c0,
            diffusion: self.diffusion,
            tensile_switch: self.tensile_switch,
            tensile_at_outflow: self.tensile_at_outflow,
            gravity: self.gravity,
            walls: self.walls,
            p_background: self.background_pressure * pb_scale,
            volume_rate: match self.volume_relaxation {
                0.0 => 0.0,
                tau => c0 / (tau * h),
            },
            lattice_shepard: self.lattice_shepard,
        }
    }
}
