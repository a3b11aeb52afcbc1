//! Construction: the particles, the neighbour grid and the scheme's constants of a scene.

use super::{Solver, Work};
use crate::scene::{Scene, Side};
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
        let h = res.h_over_dx * res.dx;
        let c0 = setup::sound_speed(scene);
        let model = Self::model_for(scene, c0, scene.jet.as_ref().map(|j| j.velocity));
        let kernel = model.kernel;
        let parts = setup::build_particles(scene, c0);
        let d = &scene.domain;
        let layers = setup::wall_layers(scene) as f64 * res.dx;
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
        Solver {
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
            vol: Vec::new(),
            rates: Vec::new(),
            s0: Vec::new(),
            acc: Vec::new(),
            scratch: PermuteScratch::default(),
            shift: Vec::new(),
            shifting: scene.physics.shifting,
            shifting_strength: scene.physics.shifting_strength,
            dx: res.dx,
            n_fluid0,
            excess_integral: 0.0,
            zones: open_boundary::zones(scene, layers),
            open_sides: open_boundary::open_sides(scene),
            imposed: setup::imposed_pressure(scene, c0),
            scene: scene.clone(),
            next_change: 0,
            notes: Vec::new(),
        }
    }

    /// The scheme's constants for a scene at sound speed c0 (the artificial viscosity and
    /// the density diffusion scale with h c0) and jet velocity U (the background pressure, a
    /// fraction of the jet's dynamic pressure, scales with (U / U_scene)^2).
    pub(super) fn model_for(scene: &Scene, c0: f64, jet_velocity: Option<f64>) -> Model {
        let pb_scale = match (&scene.jet, jet_velocity) {
            (Some(j), Some(u)) => (u / j.velocity).powi(2),
            _ => 1.0,
        };
        let res = &scene.resolution;
        let h = res.h_over_dx * res.dx;
        let viscosity = match scene.fluid.nu {
            Some(nu) => Viscosity::Laminar { nu },
            None => Viscosity::Artificial { alpha_h_c0: scene.fluid.alpha * h * c0 },
        };
        let kernel = Kernel::new(h);
        Model {
            kernel,
            rho0: scene.fluid.rho0,
            c0,
            viscosity,
            diffusion_coef: scene.physics.delta * h * c0,
            diffusion: scene.physics.density_diffusion,
            tensile_switch: scene.physics.tensile_switch,
            // Not in a tank: pressure strips under a free surface (see `rates`).
            tensile_at_outflow: !scene.physics.free_surface || scene.pressure.is_empty(),
            gravity: scene.fluid.gravity,
            walls: {
                // Only wall sides mirror: a bed running on under an open side's buffer is a
                // bed there, not a corner.
                let d = &scene.domain;
                let line = |v: f64, s: Side, away: f64| if s.is_wall() { v } else { away };
                [
                    line(d.x[0], d.left, f64::NEG_INFINITY),
                    line(d.x[1], d.right, f64::INFINITY),
                    line(d.y[0], d.bottom, f64::NEG_INFINITY),
                    line(d.y[1], d.top, f64::INFINITY),
                ]
            },
            p_background: scene.physics.background_pressure * pb_scale,
            volume_rate: match scene.physics.volume_relaxation {
                0.0 => 0.0,
                tau => c0 / (tau * h),
            },
            lattice_shepard: kernel.lattice_shepard(res.dx),
        }
    }
}
