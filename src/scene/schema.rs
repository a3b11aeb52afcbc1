//! The scene file's schema: what a `cases/*.toml` file may contain.
//!
//! Every struct rejects unknown fields, so a typo in a scene file or a `--set` key is an error
//! that names the field, never a silently ignored setting. Optional fields carry their defaults
//! here, next to their documentation.

use serde::{Deserialize, Serialize};

/// A whole scene: geometry, fluid, numerical scheme, run length and outputs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scene {
    /// Short name, used in outputs (`summary.json`'s `case`).
    pub name: String,
    /// One line saying what the scene shows (printed by `--list-cases`).
    pub description: String,
    pub domain: Domain,
    pub fluid: Fluid,
    #[serde(default)]
    pub physics: Physics,
    pub resolution: Resolution,
    pub time: Time,
    #[serde(default)]
    pub output: Output,
    /// Initial velocity/pressure field of the fluid.
    #[serde(default)]
    pub init: Init,
    /// The nozzle: a slot that injects jet fluid (tracer 1), the quantity the GUI's sliders
    /// and the schedule drive. At most one a scene.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub jet: Option<Jet>,
    /// Inflow zones: buffers of particles that inject fluid through a segment of an open side.
    #[serde(default)]
    pub inflow: Vec<Inflow>,
    /// Outflow zones: strips past a segment of an open side where fluid leaves the domain.
    #[serde(default)]
    pub outflow: Vec<Outflow>,
    /// Pressure zones: strips at the imposed pressure that pass flow both ways (the sides of
    /// a free jet, which entrains ambient fluid through them).
    #[serde(default)]
    pub pressure: Vec<Outflow>,
    /// Marks made on the water during the run, in time order (the window's marking tool,
    /// `--mark`): no physics reads them; marked water is drawn white and written as `mark`.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub marks: Vec<MarkChange>,
}

/// At simulated time `t`, mark the fluid in the box `x` by `y` (m), or clear every mark.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MarkChange {
    /// When (simulated s).
    pub t: f64,
    /// The box, [x0, x1] and [y0, y1] (m): both, or neither where `clear`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub x: Option<[f64; 2]>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub y: Option<[f64; 2]>,
    /// Clear every mark instead.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub clear: bool,
}

/// A side of the domain, by name.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Edge {
    Left,
    Right,
    Bottom,
    Top,
}

/// An inflow zone (after Federico et al. 2012): a strip of buffer particles behind a segment
/// of an open side, moving into the domain at the imposed velocity; each one that crosses the
/// inlet line becomes fluid and is replaced one buffer length behind.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Inflow {
    /// The open side the inlet lies on.
    pub side: Edge,
    /// `[from, to]`: the inlet segment, as coordinates along the side (m).
    pub span: [f64; 2],
    /// Inflow speed normal to the side, into the domain (m/s); the profile's mean.
    pub velocity: f64,
    #[serde(default)]
    pub profile: Profile,
    /// Time over which the velocity ramps up smoothly from zero (s); 0: none.
    #[serde(default)]
    pub ramp: f64,
    /// Tracer C carried by the injected fluid (1: jet fluid, 0: ambient).
    #[serde(default)]
    pub tracer: f64,
}

/// A nozzle: an inflow zone of width `width` centred at `position` along a side, injecting
/// jet fluid (tracer C = 1) normal to it. On a wall side it is a slot in the wall; on an open
/// side it takes precedence over an inflow there (the current of a coflow jet); with `inset`
/// its exit lies inside the domain, the buffer behind it (a nozzle below a free surface).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Jet {
    /// The side the nozzle faces out of.
    pub side: Edge,
    /// Slot centre along the side (m); snapped so the slot's edges lie on the lattice.
    pub position: f64,
    /// Slot width b (m): a whole number of particle spacings, at least 4.
    pub width: f64,
    /// Mean exit velocity U0, into the domain (m/s).
    pub velocity: f64,
    #[serde(default)]
    pub profile: Profile,
    /// Time over which the velocity ramps up smoothly from zero at the start (s); 0: none.
    #[serde(default)]
    pub ramp: f64,
    /// Distance of the nozzle exit inside the domain from its side (m); 0: on the side.
    #[serde(default)]
    pub inset: f64,
    /// Set-point changes during the run, in time order.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub schedule: Vec<JetChange>,
}

/// A change of the nozzle's set-points at simulated time `t` (what a GUI slider does).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JetChange {
    /// When (simulated s).
    pub t: f64,
    /// New mean exit velocity (m/s).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub velocity: Option<f64>,
    /// New slot centre along the side (m).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub position: Option<f64>,
}

impl Scene {
    /// The side's extent along it (its tangential coordinate range) and what it is.
    pub fn side_of(&self, e: Edge) -> (Side, [f64; 2]) {
        let d = &self.domain;
        match e {
            Edge::Left => (d.left, d.y),
            Edge::Right => (d.right, d.y),
            Edge::Bottom => (d.bottom, d.x),
            Edge::Top => (d.top, d.x),
        }
    }

    /// The range the nozzle's centre may take: its slot inside its side, and, in a wall, at
    /// least one dx from the wall's ends so the wall closes around it.
    pub fn jet_position_range(&self) -> Option<[f64; 2]> {
        let j = self.jet.as_ref()?;
        let (side, extent) = self.side_of(j.side);
        let margin = if side.is_wall() && j.inset == 0.0 { self.resolution.dx } else { 0.0 };
        Some([extent[0] + 0.5 * j.width + margin, extent[1] - 0.5 * j.width - margin])
    }
}

/// An outflow or pressure zone on a segment of an open side. Outflow: fluid crossing the
/// segment becomes outflow particles (velocity extrapolated from the fluid, pressure imposed),
/// deleted one buffer length past it. Pressure: the same strip, kept full, also passes flow
/// into the domain (its particles that cross in become fluid and are replaced behind).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Outflow {
    /// The open side the outlet lies on.
    pub side: Edge,
    /// `[from, to]` along the side (m); default: the whole side.
    #[serde(default)]
    pub span: Option<[f64; 2]>,
    /// Pressure zones only: the strip carries the entrainment flow that the scene's jet, issuing
    /// from its wall into unbounded fluid, draws across this side (its velocity, and its
    /// pressure by Bernoulli; `open_boundary::Entrainment`), instead of copying the fluid's.
    /// The number is that jet's momentum flux K over U0^2 b. A finite box whose sides only
    /// impose the ambient pressure lets the fluid it draws in turn downstream beside the jet.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub entrainment: Option<f64>,
}

/// Velocity profile across an inlet.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Profile {
    #[default]
    Uniform,
    /// u(s) = 1.5 U (1 - (2 s / b - 1)^2) across the slot width b (mean U).
    Parabolic,
}

/// The rectangular computational domain and what each of its four sides is.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Domain {
    /// `[x_min, x_max]` in metres: the fluid side of the left and right boundaries.
    pub x: [f64; 2],
    /// `[y_min, y_max]` in metres: the fluid side of the bottom and top boundaries.
    pub y: [f64; 2],
    pub left: Side,
    pub right: Side,
    pub bottom: Side,
    pub top: Side,
    /// Dummy-particle layers of each wall; default: enough to cover the kernel support 2h.
    #[serde(default)]
    pub wall_layers: Option<usize>,
}

/// What bounds the domain on one side.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Side {
    /// A solid wall of dummy particles; the fluid sticks to it (u = 0 at the wall).
    NoSlip,
    /// A solid wall of dummy particles; the fluid slides along it (no shear stress).
    FreeSlip,
    /// Periodic: leaving through this side re-enters through the opposite one.
    Periodic,
    /// Nothing: open air above a free surface. A particle crossing it has escaped.
    None,
    /// Open: inflow and outflow zones lie on it; fluid leaving through it elsewhere is lost
    /// (counted in mass_out).
    Open,
}

impl Side {
    pub fn is_wall(self) -> bool {
        matches!(self, Side::NoSlip | Side::FreeSlip)
    }
}

/// The fluid: its properties and where it is at t = 0.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Fluid {
    /// Reference density rho0 (kg/m^3).
    #[serde(default = "default_rho0")]
    pub rho0: f64,
    /// Physical kinematic viscosity nu (m^2/s). Where set, the viscous term is Morris et al.'s
    /// laminar form with this nu and `alpha` is not used (`sph::model::Viscosity::Laminar`).
    #[serde(default)]
    pub nu: Option<f64>,
    /// Artificial viscosity coefficient alpha (dimensionless), used when `nu` is absent.
    #[serde(default = "default_alpha")]
    pub alpha: f64,
    /// Body force per unit mass (m/s^2): gravity, or the pressure gradient driving a channel.
    #[serde(default)]
    pub gravity: [f64; 2],
    /// Rectangles filled with fluid particles at t = 0, on the lattice of spacing dx.
    pub blocks: Vec<Block>,
}

/// An axis-aligned rectangle of fluid.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Block {
    /// `[x_min, x_max]` in metres.
    pub x: [f64; 2],
    /// `[y_min, y_max]` in metres.
    pub y: [f64; 2],
}

/// Switches of the numerical model.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Physics {
    /// The fluid has a free surface (the top of its blocks): the sound speed rule then includes
    /// sqrt(g H) and the initial pressure is hydrostatic.
    #[serde(default)]
    pub free_surface: bool,
    /// Density diffusion: "antuono" (renormalised, keeps hydrostatics), "molteni", or "none".
    #[serde(default)]
    pub density_diffusion: DensityDiffusion,
    /// delta, the density-diffusion coefficient (0.1 in the delta-SPH literature).
    #[serde(default = "default_delta")]
    pub delta: f64,
    /// Marrone's tensile-instability switch: where p_a < 0 use p_b - p_a.
    #[serde(default = "default_true")]
    pub tensile_switch: bool,
    /// Largest velocity the flow is expected to reach (m/s), for the sound speed rule.
    #[serde(default)]
    pub u_ref: f64,
    /// Particle shifting (Sun et al. 2017's delta+-SPH): nudges particles towards a uniform
    /// distribution once a step, which keeps the lattice from degrading where the flow
    /// stretches it (the saddle points of a Taylor-Green vortex). Applied only to particles with
    /// full kernel support, so it is meant for scenes without a free surface.
    #[serde(default)]
    pub shifting: bool,
    /// K, the strength of the shifting: the displacement per step is K times Sun et al.'s,
    /// whose CFL Ma = dt max|v| / h makes it proportional to dt (a shifting velocity), so the
    /// shifting a flow receives does not depend on the step size.
    #[serde(default = "default_one")]
    pub shifting_strength: f64,
    /// Background pressure p_b (Pa) added to the gauge pressure c0^2 (rho - rho0) in the
    /// momentum equation, so the fluid carries suction down to -p_b without tearing apart
    /// (vortex cores and the entrainment zone of a jet). Outputs keep the gauge pressure.
    /// Leave 0 under a free surface, which must stay at zero pressure. With a nozzle it is a
    /// fraction of the jet's dynamic pressure: it scales with (U / jet.velocity)^2 as the
    /// jet's set-point U changes.
    #[serde(default)]
    pub background_pressure: f64,
    /// The Mach factor of the sound-speed rule c0 = mach_factor max(u_ref, U_peak, sqrt(g H))
    /// ([`Scene::sound_speed_rule`]).
    #[serde(default = "default_mach_factor")]
    pub mach_factor: f64,
    /// Volume relaxation: the time tau, in acoustic times h / c0, over which each particle's
    /// density is drawn towards the one its neighbours' spacing implies (0 turns it off; see
    /// `sph::equations::volume_error`). The continuity equation alone lets the two drift apart
    /// over long runs: particles crowd while their density, and so their pressure, stays put.
    /// The default, 2000 h / c0, is long against the acoustic noise it must not feed and short
    /// against that drift (measurements: docs/notes/2026-12-21-tank-long-run.md).
    #[serde(default = "default_volume_relaxation")]
    pub volume_relaxation: f64,
    /// Acoustic damping gamma (1/s): the velocity's gradient part, found on a coarse grid,
    /// decays at this rate (`sph::damping`), which takes the weakly compressible fluid's
    /// low acoustic modes out of a tank and leaves the flow. 0 (the default) turns it off.
    #[serde(default)]
    pub acoustic_damping: f64,
}

impl Default for Physics {
    fn default() -> Self {
        Physics {
            free_surface: false,
            density_diffusion: DensityDiffusion::default(),
            delta: default_delta(),
            tensile_switch: true,
            shifting: false,
            shifting_strength: 1.0,
            background_pressure: 0.0,
            u_ref: 0.0,
            mach_factor: default_mach_factor(),
            volume_relaxation: default_volume_relaxation(),
            acoustic_damping: 0.0,
        }
    }
}

/// The density-diffusion term of the continuity equation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum DensityDiffusion {
    /// `psi_ab = 2 (rho_b - rho_a) - (<grad rho>_a + <grad rho>_b) . r_ba` (Antuono et al.
    /// 2010).
    #[default]
    Antuono,
    /// psi_ab = 2 (rho_b - rho_a) (Molteni & Colagrossi 2009): erodes hydrostatic gradients.
    Molteni,
    /// No density diffusion (plain WCSPH).
    None,
}

/// Particle spacing and kernel size.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Resolution {
    /// Initial particle spacing dx (m).
    pub dx: f64,
    /// Smoothing length over particle spacing, h/dx; the Wendland C2 support is 2h.
    #[serde(default = "default_h_over_dx")]
    pub h_over_dx: f64,
}

/// Run length and time stepping.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Time {
    /// Simulated time to run (s).
    pub t_end: f64,
    /// The explicit scheme.
    #[serde(default)]
    pub integrator: Integrator,
    /// Courant number of the acoustic limit dt <= cfl h / (c0 + max|v|); default per integrator.
    #[serde(default)]
    pub cfl: Option<f64>,
    /// The time by which the flow has developed (s; the jet risen and spread): the window
    /// opens a built-in scene on its state there, computed once and kept in the user's cache.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub developed: Option<f64>,
}

/// Explicit time integrators.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Integrator {
    /// Two-stage symplectic predictor-corrector (2 right-hand sides a step).
    Symplectic,
    /// Classical 4-stage Runge-Kutta (4 right-hand sides a step, larger stable step).
    Rk4,
    /// Stormer-Verlet with the density as a position-like variable (drift-kick-drift: one
    /// momentum and one continuity sum a step, at twice the symplectic scheme's step).
    #[default]
    Verlet,
    /// Dual-criteria time stepping (Zhang, Rezavand & Hu 2020): the neighbours and the kernel's
    /// values taken once an advection step (displacements within h / 4), Verlet sub-steps at
    /// the acoustic limit over them.
    Dual,
}

impl Integrator {
    /// Right-hand-side evaluations per step.
    pub fn stages(self) -> usize {
        match self {
            Integrator::Symplectic => 2,
            Integrator::Rk4 => 4,
            Integrator::Verlet | Integrator::Dual => 1,
        }
    }
    /// Default Courant number.
    pub fn default_cfl(self) -> f64 {
        match self {
            Integrator::Symplectic => 0.25,
            Integrator::Rk4 => 1.0,
            Integrator::Verlet | Integrator::Dual => 0.5,
        }
    }
}

/// What is written and how often.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Output {
    /// Interval (simulated s) between snapshots and rows of series.csv; 0: t_end / 20.
    #[serde(default)]
    pub every: f64,
    /// Write particle snapshots (CSV + VTP); series.csv and summary.json are always written.
    #[serde(default = "default_true")]
    pub snapshots: bool,
}

impl Default for Output {
    fn default() -> Self {
        Output { every: 0.0, snapshots: true }
    }
}

/// The initial flow field.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Init {
    #[serde(default)]
    pub flow: InitFlow,
    /// Velocity amplitude of the initial field (m/s), where the field has one.
    #[serde(default)]
    pub u0: f64,
}

/// Named initial fields.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum InitFlow {
    /// Fluid at rest (hydrostatic pressure under a free surface).
    #[default]
    Rest,
    /// Uniform velocity (u0, 0) (hydrostatic pressure under a free surface): a channel flow.
    Uniform,
    /// Taylor-Green vortex on the domain: u = u0 sin(kx) cos(ky), v = -u0 cos(kx) sin(ky),
    /// k = 2 pi / L, p = rho0 u0^2 / 4 (cos 2kx + cos 2ky).
    TaylorGreen,
}

fn default_rho0() -> f64 {
    1000.0
}
fn default_alpha() -> f64 {
    0.02
}
fn default_delta() -> f64 {
    0.1
}
fn default_true() -> bool {
    true
}

fn default_volume_relaxation() -> f64 {
    2000.0
}

fn default_one() -> f64 {
    1.0
}
fn default_mach_factor() -> f64 {
    10.0
}
fn default_h_over_dx() -> f64 {
    1.33
}
