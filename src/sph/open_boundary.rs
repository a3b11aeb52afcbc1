//! Inflow and outflow zones of buffer particles (after Federico et al. 2012; physics.md
//! section 6).
//!
//! A zone lies on an open side of the domain, over a segment `span` of it, and reaches one
//! buffer length L (at least the kernel support) outside. In the zone's frame, s is the
//! distance from the side line into the domain and tau the coordinate along the side.
//!
//! - Inflow particles move at the imposed velocity; their pressure is extrapolated from the
//!   fluid (see [`extrapolate_buffers`]; new ones start hydrostatic under a free surface, else
//!   ambient) and their density follows from the equation of state. One that
//!   reaches s >= 0 becomes fluid (mass in) and is replaced at s - L, so the buffer never thins.
//! - A fluid particle that crosses an outlet (s < 0 within its span) becomes an outflow
//!   particle: velocity extrapolated from the fluid, pressure imposed (hydrostatic or
//!   ambient); it is deleted past s = -L (mass out), or turns
//!   back into fluid if it returns (s >= 0), so backflow leaves no void.
//! - A fluid particle leaving through an open side outside every outlet is deleted (mass out).
//!
//! Buffer particles take part in the fluid's sums but are not integrated by its equations.

use rayon::prelude::*;

use super::equations::density;
use super::kernel::Kernel;
use super::neighbours::CellGrid;
use super::particles::{ParticleInit, Particles};
use super::snapshot::Kind;
use crate::scene::{Edge, Profile, Scene};

/// What a zone does.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ZoneKind {
    /// Imposed velocity in; its particles are `Kind::Inflow`.
    Inflow,
    /// Imposed pressure, flow out; its particles are `Kind::Outflow`.
    Outflow,
    /// Imposed pressure, flow both ways; its particles are `Kind::Outflow`. What flows out
    /// leaves at the imposed static pressure, what flows in enters at the imposed total
    /// pressure ([`ImposedPressure::entering`]), as from still water beyond the side.
    Pressure,
}

/// One zone, in its side's frame.
#[derive(Debug, Clone, PartialEq)]
pub struct Zone {
    pub kind: ZoneKind,
    pub edge: Edge,
    /// A point of the side line, and the unit vectors into the domain (n) and along it (t).
    pub origin: [f64; 2],
    pub normal: [f64; 2],
    pub tangent: [f64; 2],
    /// `[from, to]` along the side.
    pub span: [f64; 2],
    /// Buffer length L (m).
    pub depth: f64,
    /// The mean inflow speed's set-point (m/s); reached from `from` over a blend.
    pub velocity: f64,
    pub profile: Profile,
    /// The set-point blend: from speed `from` at time `t_from` to `velocity` over `blend` s
    /// (the start-up ramp: from 0 at t = 0 over the scene's ramp).
    pub from: f64,
    pub t_from: f64,
    pub blend: f64,
    pub tracer: f64,
    /// True for the scene's nozzle (`[jet]`).
    pub nozzle: bool,
    /// Lanes of a moving nozzle that are opening or closing.
    pub ramps: Vec<LaneRamp>,
    /// A pressure zone that carries the nozzle's entrainment flow ([`Entrainment`]).
    pub entrainment: Option<EntrainmentSet>,
}

/// What a pressure zone that carries the nozzle's entrainment flow is given: the jet's
/// momentum flux over U0^2 b, and the time over which that flow takes over from the one the
/// strip copies from the fluid, 0.5 (1 - cos(pi t / T)), T = 2 L / U0 (L the domain's length
/// along the jet): the starting jet's head, at about U0 / 2, takes that long to cross the
/// box, and its entrainment flow builds up behind it. Imposed at once (over the nozzle's 0.5
/// s ramp) it set the free jet's whole box moving at up to 6 mm/s, a pressure wave rho0 c0 u
/// of 6 Pa, six times the background pressure, that pushed a particle through the nozzle
/// plate at t = 1.7 s.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EntrainmentSet {
    pub k: f64,
    pub ramp: f64,
}

/// The flow that a plane jet issuing from a slot in a plane wall draws from unbounded still
/// fluid, at leading order far from the slot (the outer flow of W. Schneider's analysis of
/// jets through walls, J. Fluid Mech. 1985): the potential flow
/// ```text
/// psi = A r^(1/3) cos(theta/3 + pi/3),   A = (36 K nu)^(1/3)
/// ```
/// (r, theta) polar about the slot, theta from the jet's axis; the wall, theta = pi/2, is a
/// streamline, and psi at the jet's edge, A r^(1/3) / 2, is half the volume flux of Bickley's
/// jet, Q = 2 (4.5 K nu x)^(1/3). In the jet's frame (xi along the axis, eta across it)
/// ```text
/// u_xi  = -(A/3) r^(-2/3) sin(pi/3 - 2 theta/3)
/// u_eta = -(A/3) r^(-2/3) cos(pi/3 - 2 theta/3) sign(eta)
/// ```
/// towards the axis, and back towards the wall beside it (along the wall, only towards the
/// slot). Its pressure is p_ambient - rho |u|^2 / 2.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Entrainment {
    pub centre: [f64; 2],
    pub direction: [f64; 2],
    /// A (m^(5/3)/s).
    pub a: f64,
    /// Its weight against the velocity the strip copies from the fluid (the start-up blend).
    pub gain: f64,
    /// The kinematic viscosity (m^2/s), for the wall's boundary layer.
    pub nu: f64,
}

impl Entrainment {
    /// The entrainment flow of a jet of momentum flux K (m^3/s^2) from `centre` along the unit
    /// vector `direction`, in a fluid of kinematic viscosity nu.
    pub fn new(centre: [f64; 2], direction: [f64; 2], k: f64, nu: f64) -> Self {
        Entrainment { centre, direction, a: (36.0 * k.max(0.0) * nu).cbrt(), gain: 1.0, nu }
    }

    /// (xi, eta) of a point: along the jet's axis from the slot, and across it.
    fn coords(&self, x: f64, y: f64) -> (f64, f64) {
        let (rx, ry) = (x - self.centre[0], y - self.centre[1]);
        let [dx, dy] = self.direction;
        (rx * dx + ry * dy, ry * dx - rx * dy)
    }

    /// The velocity a strip imposes: [`Self::velocity`] times 1 - exp(-xi / delta), the
    /// no-slip wall's boundary layer under the flow along it, delta = sqrt(nu |eta| / U) for
    /// the speed U = (A/3) |eta|^(-2/3) along the wall at the distance |eta| from the slot
    /// (5 cm where the free jet's plate meets its sides, 2.5 b). The potential flow slips
    /// along the wall at U: imposed up to the wall, it poured fluid into the corner between
    /// the plate and a side faster than the no-slip fluid there could carry it away, and a
    /// particle was squeezed through the plate at t = 8 s.
    pub fn strip_velocity(&self, x: f64, y: f64) -> [f64; 2] {
        let (xi, eta) = self.coords(x, y);
        let delta = (3.0 * self.nu * eta.abs().powf(5.0 / 3.0) / self.a).sqrt();
        let w = if delta > 0.0 { -(-xi.max(0.0) / delta).exp_m1() } else { 1.0 };
        let [u, v] = self.velocity(x, y);
        [w * u, w * v]
    }

    /// The flow's velocity at (x, y); zero at the slot itself.
    pub fn velocity(&self, x: f64, y: f64) -> [f64; 2] {
        let (xi, eta) = self.coords(x, y);
        let [dx, dy] = self.direction;
        let r = xi.hypot(eta);
        if r == 0.0 {
            return [0.0, 0.0];
        }
        let theta = eta.abs().atan2(xi);
        let (sin, cos) = (std::f64::consts::FRAC_PI_3 - 2.0 * theta / 3.0).sin_cos();
        let c = -self.a / (3.0 * r.powf(2.0 / 3.0));
        let (u_xi, u_eta) = (c * sin, c * cos * eta.signum());
        [u_xi * dx - u_eta * dy, u_xi * dy + u_eta * dx]
    }
}

/// Each zone's entrainment flow at time t, for the nozzle as it is then (its mean speed U,
/// ramp and set-point changes included, its place and width): K = k U^2 b for a zone's k,
/// weighted by the zone's start-up blend ([`EntrainmentSet`]).
pub fn entrainment_flows(zones: &[Zone], t: f64, nu: f64) -> Vec<Option<Entrainment>> {
    let nozzle = zones.iter().find(|z| z.nozzle);
    zones
        .iter()
        .map(|z| {
            let (set, jet) = (z.entrainment?, nozzle?);
            let c = 0.5 * (jet.span[0] + jet.span[1]);
            let centre = [jet.origin[0] + c * jet.tangent[0], jet.origin[1] + c * jet.tangent[1]];
            let u = jet.mean_speed(t);
            let mut flow =
                Entrainment::new(centre, jet.normal, set.k * u * u * (jet.span[1] - jet.span[0]), nu);
            let a = (t / set.ramp).clamp(0.0, 1.0);
            flow.gain = 0.5 * (1.0 - (std::f64::consts::PI * a).cos());
            Some(flow)
        })
        .collect()
}

/// One lattice lane of a moving nozzle, opening or closing: its inflow speed's gain goes from
/// `g0` to `g1` over [`LANE_BLEND`] from `t0`. A slot that jumped at once shut off the fluid
/// leaving its old lanes (a suction of rho0 c0 U, 20 times the jet's dynamic pressure, that
/// drew the fluid back through the wall) and started the new ones impulsively (a density
/// jump U / c0 = 10 %, the stability bound).
#[derive(Debug, Clone, PartialEq)]
pub struct LaneRamp {
    pub span: [f64; 2],
    pub t0: f64,
    pub g0: f64,
    pub g1: f64,
}

/// Time over which a moving nozzle's lanes open and close (s): the fluid column ahead of a
/// closing lane, a slot width b long, is stopped with a pressure of about rho0 U b / T, below
/// the jet's dynamic pressure rho0 U^2 / 2 for T > 2 b / U (0.4 s for the free jet).
pub const LANE_BLEND: f64 = 0.5;

impl LaneRamp {
    /// The gain at time t: g0 + (g1 - g0) 0.5 (1 - cos(pi (t - t0) / T)).
    pub fn gain(&self, t: f64) -> f64 {
        let a = ((t - self.t0) / LANE_BLEND).clamp(0.0, 1.0);
        self.g0 + (self.g1 - self.g0) * 0.5 * (1.0 - (std::f64::consts::PI * a).cos())
    }
    pub fn done(&self, t: f64) -> bool {
        t >= self.t0 + LANE_BLEND
    }
    pub fn contains(&self, tau: f64) -> bool {
        tau >= self.span[0] && tau < self.span[1]
    }
}

/// Time over which a change of the jet's velocity set-point is blended in (s): an impulsive
/// change sends a pressure wave rho0 c0 dU through the tank; blended over many acoustic times
/// it is a smooth acceleration instead.
pub const SETPOINT_BLEND: f64 = 0.5;

/// The nozzle's slot `[from, to]` along its side for a centre `position`: `lanes` lattice
/// lanes of width dx (the lattice starts at `extent0`), the slot's edges on lattice lines.
pub fn slot_span(extent0: f64, dx: f64, lanes: usize, position: f64) -> [f64; 2] {
    let width = lanes as f64 * dx;
    // (Ties, a centre half-way between two lattice positions, go down, whatever the rounding.)
    let lo = extent0 + ((position - 0.5 * width - extent0) / dx - 1e-6).round() * dx;
    [lo, lo + width]
}

/// Lattice lanes across a nozzle of width `width` (validation makes it a whole number of dx).
pub fn slot_lanes(width: f64, dx: f64) -> usize {
    (width / dx).round() as usize
}

/// The frame of a side: origin, inward normal, tangent, and the side's extent along it.
pub fn frame(scene: &Scene, edge: Edge) -> ([f64; 2], [f64; 2], [f64; 2], [f64; 2]) {
    let d = &scene.domain;
    match edge {
        Edge::Left => ([d.x[0], 0.0], [1.0, 0.0], [0.0, 1.0], d.y),
        Edge::Right => ([d.x[1], 0.0], [-1.0, 0.0], [0.0, 1.0], d.y),
        Edge::Bottom => ([0.0, d.y[0]], [0.0, 1.0], [1.0, 0.0], d.x),
        Edge::Top => ([0.0, d.y[1]], [0.0, -1.0], [1.0, 0.0], d.x),
    }
}

/// The zones of a scene, buffers `depth` long: the nozzle first (it takes precedence over an
/// inflow it overlaps), then inflows, outflows and pressure zones.
pub fn zones(scene: &Scene, depth: f64) -> Vec<Zone> {
    let mut out = Vec::new();
    if let Some(j) = &scene.jet {
        let (origin, normal, tangent, extent) = frame(scene, j.side);
        let dx = scene.resolution.dx;
        out.push(Zone {
            kind: ZoneKind::Inflow,
            edge: j.side,
            origin: [origin[0] + j.inset * normal[0], origin[1] + j.inset * normal[1]],
            normal,
            tangent,
            span: slot_span(extent[0], dx, slot_lanes(j.width, dx), j.position),
            depth,
            velocity: j.velocity,
            profile: j.profile,
            from: 0.0,
            t_from: 0.0,
            blend: j.ramp,
            tracer: 1.0,
            nozzle: true,
            ramps: Vec::new(),
            entrainment: None,
        });
    }
    for z in &scene.inflow {
        let (origin, normal, tangent, _) = frame(scene, z.side);
        out.push(Zone {
            kind: ZoneKind::Inflow,
            edge: z.side,
            origin,
            normal,
            tangent,
            span: z.span,
            depth,
            velocity: z.velocity,
            profile: z.profile,
            from: 0.0,
            t_from: 0.0,
            blend: z.ramp,
            tracer: z.tracer,
            nozzle: false,
            ramps: Vec::new(),
            entrainment: None,
        });
    }
    // The entraining zones' start-up blend, 2 L / U0 (see `EntrainmentSet`).
    let ramp = scene.jet.as_ref().map_or(0.0, |j| {
        let d = &scene.domain;
        let along =
            if matches!(j.side, Edge::Left | Edge::Right) { d.x[1] - d.x[0] } else { d.y[1] - d.y[0] };
        2.0 * along / j.velocity
    });
    let others = scene
        .outflow
        .iter()
        .map(|z| (ZoneKind::Outflow, z))
        .chain(scene.pressure.iter().map(|z| (ZoneKind::Pressure, z)));
    // (Validation keeps `entrainment` to pressure zones.)
    for (kind, z) in others {
        let (origin, normal, tangent, extent) = frame(scene, z.side);
        out.push(Zone {
            kind,
            edge: z.side,
            origin,
            normal,
            tangent,
            span: z.span.unwrap_or_else(|| corner_span(scene, z.side, extent, depth)),
            depth,
            velocity: 0.0,
            profile: Profile::Uniform,
            from: 0.0,
            t_from: 0.0,
            blend: 0.0,
            tracer: 0.0,
            nozzle: false,
            ramps: Vec::new(),
            entrainment: z.entrainment.map(|k| EntrainmentSet { k, ramp }),
        });
    }
    out
}

/// A whole top or bottom side's strip reaches one buffer length past each end where the side
/// beside it is open too, so the corner square between two strips is filled. Left empty, it
/// truncated the kernels of the fluid in the corner, and the background pressure pushed that
/// fluid out through it: in a still free-jet box (U0 = 1 mm/s, p_b = 5 Pa) the corners ran
/// at 12 mm/s rms after 5 s, the box's fluid at 4 mm/s, and its pressure sank to -0.24 Pa
/// (with p_b = 1 Pa: 4 mm/s and -0.05 Pa; p_b = 0: still, -0.006 Pa).
fn corner_span(scene: &Scene, edge: Edge, extent: [f64; 2], depth: f64) -> [f64; 2] {
    use crate::scene::Side;
    let d = &scene.domain;
    if !matches!(edge, Edge::Top | Edge::Bottom) {
        return extent;
    }
    let open = |s: Side| s == Side::Open;
    [extent[0] - if open(d.left) { depth } else { 0.0 }, extent[1] + if open(d.right) { depth } else { 0.0 }]
}

impl Zone {
    /// (s, tau) of a point: distance into the domain from the side line, position along it.
    #[inline]
    pub fn coords(&self, x: f64, y: f64) -> (f64, f64) {
        let (rx, ry) = (x - self.origin[0], y - self.origin[1]);
        (rx * self.normal[0] + ry * self.normal[1], rx * self.tangent[0] + ry * self.tangent[1])
    }

    /// True where tau lies on the zone's segment, or on a lane of it still closing.
    #[inline]
    pub fn covers(&self, tau: f64) -> bool {
        (tau >= self.span[0] && tau < self.span[1])
            || self.ramps.iter().any(|r| r.g1 == 0.0 && r.contains(tau))
    }

    /// The gain of the lane at tau at time t: 1, or its ramp's while it opens or closes.
    pub fn gain(&self, t: f64, tau: f64) -> f64 {
        self.ramps.iter().find(|r| r.contains(tau)).map_or(1.0, |r| r.gain(t))
    }

    /// True where the point is on the zone's segment and near its strip (within a buffer
    /// length on either side of the line): where a particle of the zone can be after a step.
    #[inline]
    pub fn near(&self, x: f64, y: f64) -> bool {
        let (s, tau) = self.coords(x, y);
        s >= -2.0 * self.depth && s < self.depth && self.covers(tau)
    }

    /// True where the point lies in the zone's buffer strip (-L <= s < 0, on the segment).
    #[inline]
    pub fn holds(&self, x: f64, y: f64) -> bool {
        let (s, tau) = self.coords(x, y);
        (-self.depth..0.0).contains(&s) && self.covers(tau)
    }

    /// The particle kind of the zone's buffer.
    pub fn particle_kind(&self) -> Kind {
        if self.kind == ZoneKind::Inflow { Kind::Inflow } else { Kind::Outflow }
    }

    /// The mean inflow speed at time t: the set-point, blended in from the previous one as
    /// U = U_from + (U_set - U_from) 0.5 (1 - cos(pi (t - t_from) / blend)) while blending.
    pub fn mean_speed(&self, t: f64) -> f64 {
        let a = (t - self.t_from) / self.blend;
        if self.blend > 0.0 && a < 1.0 {
            let f = 0.5 * (1.0 - (std::f64::consts::PI * a.max(0.0)).cos());
            self.from + (self.velocity - self.from) * f
        } else {
            self.velocity
        }
    }

    /// Sets a new mean speed set-point at time t, blended in over `blend` seconds.
    pub fn set_velocity(&mut self, t: f64, velocity: f64, blend: f64) {
        self.from = self.mean_speed(t);
        self.t_from = t;
        self.blend = blend;
        self.velocity = velocity;
    }

    /// The imposed inflow speed at time t and position tau: the mean speed times the profile
    /// (uniform on a closing lane outside the slot) times the lane's gain.
    pub fn speed(&self, t: f64, tau: f64) -> f64 {
        let in_slot = tau >= self.span[0] && tau < self.span[1];
        let shape = match self.profile {
            Profile::Uniform => 1.0,
            _ if !in_slot => 1.0,
            Profile::Parabolic => {
                let b = self.span[1] - self.span[0];
                let e = 2.0 * (tau - self.span[0]) / b - 1.0;
                1.5 * (1.0 - e * e)
            }
        };
        self.mean_speed(t) * shape * self.gain(t, tau)
    }
}

/// The imposed pressure and density at height y: hydrostatic under a free surface at `level`
/// (the same exponential profile as the initial state), ambient (0) above it or without one.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ImposedPressure {
    pub rho0: f64,
    pub c0: f64,
    /// |g| and the free-surface level, where the scene has a free surface.
    pub hydrostatic: Option<(f64, f64)>,
}

impl ImposedPressure {
    pub fn at(&self, y: f64) -> (f64, f64) {
        let p = match self.hydrostatic {
            Some((g, level)) if y < level => {
                self.rho0 * self.c0 * self.c0 * (g * (level - y) / (self.c0 * self.c0)).exp_m1()
            }
            _ => 0.0,
        };
        (p, density(p, self.rho0, self.c0))
    }

    /// As [`Self::at`] for fluid entering the domain at inward normal speed `u_in` (m/s)
    /// from still surroundings at the imposed pressure: Bernoulli's static pressure
    /// ```text
    /// p = p_imposed - rho0 u_in^2 / 2   (u_in > 0; p_imposed where the flow leaves)
    /// ```
    /// (OpenFOAM's "entrainment pressure"). Fluid let in at the imposed static pressure
    /// arrives with rho0 u_in^2 / 2 more total head than the still water it comes from: the
    /// boundary becomes a source of energy. In the free jet's box (t = 40-60 s) fluid then
    /// poured in through the top and bottom 0.1 m short of the outlet at up to 86 mm/s
    /// (0.86 U0) and out through it, and the jet's J fell from 0.80-0.84 J0 at 10-20 b to
    /// 0.56 J0 at 35 b; with this pressure the inflow peaks at 30 mm/s and J holds
    /// 0.90-1.04 J0 over 10-30 b.
    pub fn entering(&self, y: f64, u_in: f64) -> (f64, f64) {
        let (p, rho) = self.at(y);
        if u_in <= 0.0 {
            return (p, rho);
        }
        let p = p - 0.5 * self.rho0 * u_in * u_in;
        (p, density(p, self.rho0, self.c0))
    }
}

/// A new inflow particle at (x, y) of zone `z` at time t.
pub fn inflow_particle(z: &Zone, x: f64, y: f64, t: f64, dx: f64, imposed: &ImposedPressure) -> ParticleInit {
    let (_, tau) = z.coords(x, y);
    let u = z.speed(t, tau);
    let (p, rho) = imposed.at(y);
    ParticleInit {
        x,
        y,
        u: u * z.normal[0],
        v: u * z.normal[1],
        rho,
        p,
        mass: rho * dx * dx,
        tracer: z.tracer,
        kind: Kind::Inflow,
        no_slip: false,
    }
}

/// Extrapolates from the fluid, by Shepard averages over the kernel support, what a buffer
/// leaves free: an outflow particle's velocity, sum_f v_f W V_f / sum_f W V_f, and an inflow
/// particle's pressure, sum_f (p_f + rho_f g . r_if) W V_f / sum_f W V_f (the walls' rule), with
/// its density from the equation of state. Buffer particles out of reach keep their values.
/// A strip that carries a jet's entrainment flow (`flows`, one a zone) takes that flow's
/// velocity instead.
///
/// A velocity inlet that also imposed the hydrostatic pressure over-specified the inflow
/// (subcritical in the acoustic sense, only the velocity may be given there): the fluid piled
/// up behind the inlet and the channel ran 2 % too deep. Likewise a frozen outflow velocity
/// would fix the volume flux out instead of letting the imposed pressure set the level.
#[allow(clippy::too_many_arguments)]
pub fn extrapolate_buffers(
    parts: &mut Particles,
    zones: &[Zone],
    grid: &CellGrid,
    kernel: &Kernel,
    gravity: [f64; 2],
    rho0: f64,
    c0: f64,
    flows: &[Option<Entrainment>],
) {
    let mut new = Vec::new();
    let h = kernel.h();
    for i in 0..parts.len() {
        let kind = parts.kind[i];
        if !matches!(kind, Kind::Inflow | Kind::Outflow) {
            continue;
        }
        let (xi, yi) = (parts.x[i], parts.y[i]);
        // Velocity: around the particle itself in an outflow strip (outer layers out of the
        // fluid's reach keep theirs: the open channel stays within 0.7 % of its depth, against
        // 1.5 % when the whole strip followed the fluid at the line); in a pressure strip from
        // the fluid at the particle's lane, h inside the line, so the whole strip moves with
        // the fluid next to it and can feed an inflow. Pressure: around the particle itself.
        let at = zones.iter().position(|z| z.near(xi, yi));
        let lane = at.map(|zi| &zones[zi]).filter(|z| kind == Kind::Outflow && z.kind == ZoneKind::Pressure);
        let (qx, qy) = match lane {
            Some(z) => {
                let (s, _) = z.coords(xi, yi);
                (xi + (h - s) * z.normal[0], yi + (h - s) * z.normal[1])
            }
            None => (xi, yi),
        };
        let (mut sw, mut su, mut sv) = (0.0, 0.0, 0.0);
        grid.for_each_near_point(qx, qy, &parts.x, &parts.y, kernel.support(), |b, _, _, r2| {
            if parts.kind[b] == Kind::Fluid {
                let w = kernel.w(r2.sqrt()) * parts.mass[b] / parts.rho[b];
                sw += w;
                su += w * parts.u[b];
                sv += w * parts.v[b];
            }
        });
        let (mut pw, mut sp) = (0.0, 0.0);
        grid.for_each_near_point(xi, yi, &parts.x, &parts.y, kernel.support(), |b, rx, ry, r2| {
            if parts.kind[b] == Kind::Fluid {
                let w = kernel.w(r2.sqrt()) * parts.mass[b] / parts.rho[b];
                pw += w;
                sp += w * (parts.p[b] + parts.rho[b] * (gravity[0] * rx + gravity[1] * ry));
            }
        });
        // A pressure strip's particles move along their lanes only (the normal component):
        // drifting sideways, towards a jet's nozzle, they left their segment and were lost.
        let vel = (sw > 0.0).then(|| match lane {
            Some(z) => {
                let un = (su * z.normal[0] + sv * z.normal[1]) / sw;
                (un * z.normal[0], un * z.normal[1])
            }
            None => (su / sw, sv / sw),
        });
        // An entraining strip blends into its entrainment flow.
        let flow = at.and_then(|zi| flows.get(zi).copied().flatten()).filter(|_| kind == Kind::Outflow);
        let vel = match flow {
            Some(f) => {
                let (u, v) = vel.unwrap_or((parts.u[i], parts.v[i]));
                let [fu, fv] = f.strip_velocity(xi, yi);
                Some((u + f.gain * (fu - u), v + f.gain * (fv - v)))
            }
            None => vel,
        };
        let p = (pw > 0.0).then(|| sp / pw);
        new.push((i, vel, p, flow.is_some()));
    }
    for (i, vel, p, entraining) in new {
        if parts.kind[i] == Kind::Outflow {
            if let Some((u, v)) = vel {
                parts.u[i] = u;
                parts.v[i] = v;
            }
            // An entraining strip's pressure follows the fluid, as an inlet's does
            // ([`exchange`] blends it in).
            if let (true, Some(p)) = (entraining, p) {
                parts.p[i] = p;
            }
        } else if let Some(p) = p {
            parts.p[i] = p;
            parts.rho[i] = density(p, rho0, c0);
        }
    }
}

/// Time over which a tank's open ends return its water volume to the start's (s).
pub const VOLUME_RELAXATION: f64 = 2.0;

/// Integral time of the ends' volume hold (s): the time integral of the volume excess over
/// it is added to the excess, so a steady offset goes too. With [`VOLUME_RELAXATION`] T_V the
/// volume follows s^2 + s / T_V + 1 / (T_V T_I) = 0, overdamped (roots -0.14 and -0.36 1/s).
pub const VOLUME_INTEGRAL_TIME: f64 = 10.0;

/// Sets the discharge of the pressure zones under a free surface (a tank's open ends). Each
/// strip keeps the velocity profile it copies from the fluid beside it, so a two-layer
/// exchange passes, shifted by one outward speed so that its mean outward speed is
/// ```text
/// u_b = Q_in / (n H) + (E + I / T_I) / (n H T_V),   E = V - V0,   I = int E dt
/// ```
/// Q_in the inflows' volume flux now, n the number of such zones, H the water depth, E the
/// fluid's volume over the start's (`excess`, m^2), I its time integral (`excess_integral`,
/// m^2 s), T_V = [`VOLUME_RELAXATION`] and T_I = [`VOLUME_INTEGRAL_TIME`]. The ends then pass
/// what the nozzle brings and drain any surplus, as a flume's outlet weirs do. The integral
/// part is there because the fluid's flux through an end is not quite the strip's mean speed
/// times H: on the proportional part alone tank-bottom-jet's ends drew 1.75 % of the nozzle's
/// flux too much once its recirculation reached them, and its fluid sat 0.35 % low from 5 s
/// to 50 s (0.9955-0.9980 of its start), its level down to 0.9896 H.
///
/// At the imposed level alone (radiating long waves, Flather's eta = sqrt(H / g) (u_out -
/// u_ext)), tank-bottom-jet held its volume for 20 transit times H / U0, until the jet's
/// recirculation reached the ends: from then on they exchanged fluid in two layers, out along
/// the surface and back along the bed, drawn in by the recirculation's suction, and the
/// level could not set the net. The tank's fluid went from 0.985 to 1.044 of its start over
/// 50 transit times (1.022 with a proportional-integral trim of the level). With the
/// discharge held it stays within 0.42 % (`tests/stability.rs`).
pub fn hold_discharge(
    parts: &mut Particles,
    zones: &[Zone],
    imposed: &ImposedPressure,
    depth: f64,
    t: f64,
    excess: f64,
    excess_integral: f64,
) {
    if imposed.hydrostatic.is_none() {
        return;
    }
    let open = zones.iter().filter(|z| z.kind == ZoneKind::Pressure).count();
    if open == 0 {
        return;
    }
    let q_in: f64 = zones
        .iter()
        .filter(|z| z.kind == ZoneKind::Inflow)
        .map(|z| z.mean_speed(t) * (z.span[1] - z.span[0]))
        .sum();
    let held = excess + excess_integral / VOLUME_INTEGRAL_TIME;
    let u_b = (q_in + held / VOLUME_RELAXATION) / (open as f64 * depth);
    for z in zones.iter().filter(|z| z.kind == ZoneKind::Pressure) {
        let member = |p: &Particles, i: usize| p.kind[i] == Kind::Outflow && z.holds(p.x[i], p.y[i]);
        let (mut sum, mut n) = (0.0, 0usize);
        for i in (0..parts.len()).filter(|&i| member(parts, i)) {
            sum -= parts.u[i] * z.normal[0] + parts.v[i] * z.normal[1];
            n += 1;
        }
        if n == 0 {
            continue;
        }
        let d = u_b - sum / n as f64;
        for i in 0..parts.len() {
            if member(parts, i) {
                parts.u[i] -= d * z.normal[0];
                parts.v[i] -= d * z.normal[1];
            }
        }
    }
}

/// Half-width of the window along a strip over which [`balance_background`] averages, in
/// kernel supports: short enough to follow the imbalance into a corner (where two strips
/// meet it is twice a side's), long enough to hold about ten particles of a row.
pub const BALANCE_WINDOW: f64 = 2.0;

/// Cancels the systematic part of the background pressure's pull beside the pressure
/// strips, keeping its fluctuating part.
///
/// The background pressure p_b enters each pair's pressure term as 2 p_b, so a fluid
/// particle feels -2 p_b G / rho_a with G = sum_b grad_a W V_b. Inside the fluid G averages
/// to zero (its fluctuations are what keeps a disordered arrangement regular). On the first
/// rows beside a strip it does not: the strip's lattice supplies 3-13 % less of the sum than
/// the disordered fluid it faces, and the net pull out of the domain, about 13 mm/s^2 at
/// p_b = 1 Pa, held the free jet's box 0.1-0.2 Pa below its sides' ambient (measured by a force
/// breakdown on the rows; the difference form -sum (p_b - p_a) grad W V_b / rho_a, exact for
/// a uniform pressure, removed the offset but let a void open at the outlet's corner).
///
/// So for each fluid particle whose kernel reaches a strip's particles, and no wall's or
/// inflow's (where other terms balance G), and for each zone whose line lies within its
/// kernel's reach, the mean of G . n over its neighbours along that line (one dx deep row,
/// counted from the line, within [`BALANCE_WINDOW`] supports along it) is taken, and
/// 2 p_b mean(G . n) n / rho_a is added to its acceleration: only the local mean of the
/// normal imbalance goes. (Averaged over whole rows, the free jet's outlet corners, where the
/// top or bottom strip meets the far one, kept 0.2-0.4 Pa of suction.)
///
/// Only pressure zones: their lanes that draw fluid in are refilled on the lattice, and it
/// is against the lattice that the fluid's sum falls short. An outflow strip is made of the
/// fluid's own particles, carried across its line, and its imposed pressure only sets the
/// level of a flow whose inflow is imposed (applied there too, coflow-jet's excess momentum
/// flux at 6 b went from 0.912 to 0.880 J0, its outlet's pressure unchanged within noise).
///
/// In the free jet's box (60 s, t = 40-60 s) the box's pressure beside the strips came up from
/// -0.06 to -0.10 Pa to -0.003 to -0.021 Pa, the jet's momentum flux over 10-26 b is flat
/// (0.78-0.81 U0^2 b, where it rose from 0.78 to 0.99 before), and its speed and width are
/// Bickley's for that flux within 1 % (`tests/jets.rs`).
#[allow(clippy::too_many_arguments)]
pub fn balance_background(
    zones: &[Zone],
    parts: &Particles,
    vol: &[f64],
    grid: &CellGrid,
    kernel: Kernel,
    p_background: f64,
    dx: f64,
    rates: &mut [[f64; 3]],
) {
    if p_background == 0.0 || zones.iter().all(|z| z.kind != ZoneKind::Pressure) {
        return;
    }
    let support = kernel.support();
    let (x, y) = (&parts.x[..], &parts.y[..]);
    let beside = |z: &Zone, a: usize| {
        let (s, tau) = z.coords(x[a], y[a]);
        (z.kind == ZoneKind::Pressure && (0.0..support).contains(&s) && z.covers(tau)).then_some((s, tau))
    };
    // (zone, row, tau, G . n, particle) for each particle beside a strip and each zone it
    // is beside.
    let mut found: Vec<(usize, i64, f64, f64, usize)> = (0..parts.len())
        .into_par_iter()
        .with_min_len(1024)
        .flat_map_iter(|a| {
            let near = parts.kind[a] == Kind::Fluid && zones.iter().any(|z| beside(z, a).is_some());
            let mut g = [0.0; 2];
            let (mut strip, mut other) = (false, false);
            if near {
                grid.for_each_neighbour(a, x, y, support, |b, rx, ry, r2| {
                    let kb = parts.kind[b];
                    strip |= kb == Kind::Outflow;
                    other |= matches!(kb, Kind::Wall | Kind::Inflow);
                    let f = kernel.grad_factor(r2.sqrt()) * vol[b];
                    g[0] += f * rx;
                    g[1] += f * ry;
                });
            }
            let keep = near && strip && !other;
            zones.iter().enumerate().filter(move |_| keep).filter_map(move |(zi, z)| {
                let (s, tau) = beside(z, a)?;
                Some((zi, (s / dx).floor() as i64, tau, g[0] * z.normal[0] + g[1] * z.normal[1], a))
            })
        })
        .collect();
    found.sort_unstable_by(|p, q| (p.0, p.1).cmp(&(q.0, q.1)).then(p.2.total_cmp(&q.2)));
    let half = BALANCE_WINDOW * support;
    let mut sums = Vec::with_capacity(found.len() + 1);
    for group in found.chunk_by(|p, q| (p.0, p.1) == (q.0, q.1)) {
        // Prefix sums of G . n along the row, then each particle's window mean.
        sums.clear();
        sums.push(0.0);
        for e in group {
            sums.push(sums[sums.len() - 1] + e.3);
        }
        for &(zi, _, tau, _, a) in group {
            let lo = group.partition_point(|e| e.2 < tau - half);
            let hi = group.partition_point(|e| e.2 <= tau + half);
            let mean = (sums[hi] - sums[lo]) / (hi - lo) as f64;
            let c = 2.0 * p_background * mean / parts.rho[a];
            rates[a][0] += c * zones[zi].normal[0];
            rates[a][1] += c * zones[zi].normal[1];
        }
    }
}

/// An open side of the domain, in its frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Side {
    pub edge: Edge,
    pub origin: [f64; 2],
    pub normal: [f64; 2],
    pub tangent: [f64; 2],
}

impl Side {
    /// (s, tau), as for a zone.
    #[inline]
    pub fn coords(&self, x: f64, y: f64) -> (f64, f64) {
        let (rx, ry) = (x - self.origin[0], y - self.origin[1]);
        (rx * self.normal[0] + ry * self.normal[1], rx * self.tangent[0] + ry * self.tangent[1])
    }
}

/// The open sides of a scene.
pub fn open_sides(scene: &Scene) -> Vec<Side> {
    let d = &scene.domain;
    [(Edge::Left, d.left), (Edge::Right, d.right), (Edge::Bottom, d.bottom), (Edge::Top, d.top)]
        .into_iter()
        .filter(|(_, s)| *s == crate::scene::Side::Open)
        .map(|(edge, _)| {
            let (origin, normal, tangent, _) = frame(scene, edge);
            Side { edge, origin, normal, tangent }
        })
        .collect()
}

/// What the open boundaries did in one step. Mass is booked where it enters or leaves the
/// fluid: in when a buffer particle turns fluid (an inflow particle crossing its inlet, or an
/// outflow particle flowing back), out when a fluid particle crosses an open side (into an
/// outflow strip, or lost elsewhere), so that fluid mass = initial + in - out exactly.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Exchange {
    pub mass_in: f64,
    /// The part of `mass_in` that came through the nozzle.
    pub mass_nozzle: f64,
    pub mass_out: f64,
    pub created: u64,
    pub deleted: u64,
}

/// Positions binned in square cells of side dx, for "is anything within r < dx of here?".
struct Occupancy {
    dx: f64,
    cells: std::collections::HashMap<(i64, i64), Vec<(f64, f64)>>,
}

impl Occupancy {
    fn new(dx: f64) -> Self {
        Occupancy { dx, cells: Default::default() }
    }
    fn key(&self, x: f64, y: f64) -> (i64, i64) {
        ((x / self.dx).floor() as i64, (y / self.dx).floor() as i64)
    }
    fn insert(&mut self, x: f64, y: f64) {
        let k = self.key(x, y);
        self.cells.entry(k).or_default().push((x, y));
    }
    /// No position within r (< dx) of (x, y).
    fn free(&self, x: f64, y: f64, r: f64) -> bool {
        let (i, j) = self.key(x, y);
        !(i - 1..=i + 1).any(|a| {
            (j - 1..=j + 1).any(|b| {
                self.cells
                    .get(&(a, b))
                    .is_some_and(|v| v.iter().any(|&(px, py)| (px - x).powi(2) + (py - y).powi(2) < r * r))
            })
        })
    }
}

/// Moves the buffer particles by dt (inflow at the imposed velocity of time t + dt, outflow
/// at their frozen velocity), imposes their pressure, then applies the transitions of the
/// module doc. Serial, in particle order, so runs stay deterministic. A strip that carries
/// an entrainment flow (`flows`, one a zone) moves along its lanes only, the normal part of
/// its velocity, and its pressure is the fluid's ([`extrapolate_buffers`]), blended in from
/// the imposed one with the flow: a velocity imposed with the pressure over-specifies the
/// side. (With p_imposed - rho0 |u|^2 / 2, the free jet's box, its fluid accelerated towards
/// the outlet by the sides' inflow, stood 1-2 Pa above its strips at t = 8 s, and a particle
/// was pushed through the plate at its corner with the bottom strip.)
#[allow(clippy::too_many_arguments)]
pub fn exchange(
    parts: &mut Particles,
    zones: &[Zone],
    open_sides: &[Side],
    t_new: f64,
    dt: f64,
    dx: f64,
    imposed: &ImposedPressure,
    flows: &[Option<Entrainment>],
) -> Exchange {
    let mut ex = Exchange::default();
    let n = parts.len();
    let mut keep = vec![true; n];
    let mut born = Vec::new();
    // The strip (outflow or pressure zone) a particle at (x, y) belongs to, and the
    // entrainment flow it carries, if any.
    let strip_of = |x: f64, y: f64| zones.iter().position(|z| z.kind != ZoneKind::Inflow && z.near(x, y));
    let flow_of = |zi: usize| flows.get(zi).copied().flatten();
    let any_flow = flows.iter().any(Option::is_some);
    for i in 0..n {
        if matches!(parts.kind[i], Kind::Inflow | Kind::Outflow) {
            let (mut u, mut v) = (parts.u[i], parts.v[i]);
            if any_flow
                && parts.kind[i] == Kind::Outflow
                && let Some(zi) = strip_of(parts.x[i], parts.y[i]).filter(|&zi| flow_of(zi).is_some())
            {
                let nrm = zones[zi].normal;
                let un = u * nrm[0] + v * nrm[1];
                (u, v) = (un * nrm[0], un * nrm[1]);
            }
            parts.x[i] += dt * u;
            parts.y[i] += dt * v;
        }
    }
    // Where the strips' particles are, so a pressure strip refills only where it has room.
    let mut strip = Occupancy::new(dx);
    if zones.iter().any(|z| z.kind == ZoneKind::Pressure) {
        for i in 0..n {
            if parts.kind[i] == Kind::Outflow {
                strip.insert(parts.x[i], parts.y[i]);
            }
        }
    }
    #[allow(clippy::needless_range_loop)] // i indexes every field of `parts`, not only `keep`
    for i in 0..n {
        let kind = parts.kind[i];
        if kind == Kind::Wall {
            continue;
        }
        let (x, y) = (parts.x[i], parts.y[i]);
        match kind {
            Kind::Inflow => {
                let Some(z) = zones.iter().find(|z| z.kind == ZoneKind::Inflow && z.near(x, y)) else {
                    keep[i] = false;
                    continue;
                };
                let (s, tau) = z.coords(x, y);
                let u = z.speed(t_new, tau);
                // A lane the nozzle moved onto (or off) carries its new zone's tracer.
                parts.tracer[i] = z.tracer;
                if s >= 0.0 {
                    parts.kind[i] = Kind::Fluid;
                    ex.mass_in += parts.mass[i];
                    if z.nozzle {
                        ex.mass_nozzle += parts.mass[i];
                    }
                    let (bx, by) = (x - z.depth * z.normal[0], y - z.depth * z.normal[1]);
                    born.push(inflow_particle(z, bx, by, t_new, dx, imposed));
                }
                // The new velocity (ramp, or a changed set-point) applies from now on.
                parts.u[i] = u * z.normal[0];
                parts.v[i] = u * z.normal[1];
            }
            Kind::Outflow => {
                let zi = strip_of(x, y);
                let zone = zi.map(|zi| &zones[zi]);
                // The speed into the domain, for a pressure zone's entering pressure.
                let u_in = zone.map_or(0.0, |z| parts.u[i] * z.normal[0] + parts.v[i] * z.normal[1]);
                let flow = zi.and_then(flow_of);
                let (p, rho) = match zone {
                    Some(z) if z.kind == ZoneKind::Pressure => {
                        let (p, rho) = imposed.entering(y, u_in);
                        match flow {
                            // The fluid's, blended in with the entrainment flow.
                            Some(f) => {
                                let p = p + f.gain * (parts.p[i] - p);
                                (p, density(p, imposed.rho0, imposed.c0))
                            }
                            None => (p, rho),
                        }
                    }
                    _ => imposed.at(y),
                };
                parts.p[i] = p;
                parts.rho[i] = rho;
                if let Some(z) = zone {
                    let (s, _) = z.coords(x, y);
                    if s >= 0.0 {
                        // Flow into the domain: it becomes fluid; a pressure zone refills its
                        // strip one buffer length behind.
                        parts.kind[i] = Kind::Fluid;
                        ex.mass_in += parts.mass[i];
                        let (bx, by) = (x - z.depth * z.normal[0], y - z.depth * z.normal[1]);
                        // Particles that left through the strip and came back sit off its
                        // lanes; a refill on top of another strip particle stacked them, and
                        // a stack crossing in as fluid blew the fluid apart (free-jet, t = 9.6 s).
                        if z.kind == ZoneKind::Pressure && strip.free(bx, by, 0.5 * dx) {
                            strip.insert(bx, by);
                            let (p, rho) = imposed.entering(by, u_in);
                            born.push(ParticleInit {
                                x: bx,
                                y: by,
                                u: parts.u[i],
                                v: parts.v[i],
                                rho,
                                p,
                                mass: rho * dx * dx,
                                tracer: 0.0,
                                kind: Kind::Outflow,
                                no_slip: false,
                            });
                        }
                    } else if s < -z.depth {
                        keep[i] = false;
                    }
                } else {
                    keep[i] = false;
                }
            }
            Kind::Fluid => {
                for side in open_sides {
                    let (s, tau) = side.coords(x, y);
                    if s >= 0.0 {
                        continue;
                    }
                    ex.mass_out += parts.mass[i];
                    if zones
                        .iter()
                        .any(|z| z.kind != ZoneKind::Inflow && z.edge == side.edge && z.covers(tau))
                    {
                        parts.kind[i] = Kind::Outflow;
                        let (p, rho) = imposed.at(y);
                        parts.p[i] = p;
                        parts.rho[i] = rho;
                    } else {
                        keep[i] = false;
                    }
                    break;
                }
            }
            Kind::Wall => {}
        }
    }
    ex.deleted = keep.iter().filter(|k| !**k).count() as u64;
    if ex.deleted > 0 {
        parts.retain(&keep);
    }
    ex.created = born.len() as u64;
    for q in born {
        parts.push(q);
    }
    ex
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene;

    /// The entrainment flow is a potential flow (no divergence, no vorticity, by central
    /// differences: below 1e-6 of |u| / r), the wall is a streamline (no flow through it), and
    /// across any half-circle about the slot it draws the volume flux of Bickley's jet at that
    /// distance, Q = 2 u_max y_half / acosh(sqrt 2) (the difference, 6e-5, is the rounding of
    /// `bickley`'s constants).
    #[test]
    fn entrainment_is_bickleys_and_potential() {
        use crate::diagnostics::jet::bickley;
        let (k, nu) = (2e-4, 6.6667e-5);
        // A slot in a left wall at (0, 0.1), blowing along +x; and the same turned to +y.
        for (centre, dir) in [([0.0, 0.1], [1.0, 0.0]), ([0.3, 0.0], [0.0, 1.0])] {
            let f = Entrainment::new(centre, dir, k, nu);
            let at = |xi: f64, eta: f64| {
                f.velocity(centre[0] + xi * dir[0] - eta * dir[1], centre[1] + xi * dir[1] + eta * dir[0])
            };
            // Back in the jet's frame.
            let frame = |u: [f64; 2]| (u[0] * dir[0] + u[1] * dir[1], u[1] * dir[0] - u[0] * dir[1]);
            for (xi, eta) in [(0.1, 0.05), (0.3, -0.2), (0.05, 0.4), (0.8, 0.1)] {
                let e = 1e-5;
                let (ux1, _) = frame(at(xi + e, eta));
                let (ux0, _) = frame(at(xi - e, eta));
                let (_, ue1) = frame(at(xi, eta + e));
                let (_, ue0) = frame(at(xi, eta - e));
                let (ue_x1, _) = frame(at(xi, eta + e));
                let (ue_x0, _) = frame(at(xi, eta - e));
                let (_, ve1) = frame(at(xi + e, eta));
                let (_, ve0) = frame(at(xi - e, eta));
                let (u, v) = frame(at(xi, eta));
                let scale = u.hypot(v) / xi.hypot(eta);
                let div = (ux1 - ux0 + ue1 - ue0) / (2.0 * e);
                let curl = (ve1 - ve0 - (ue_x1 - ue_x0)) / (2.0 * e);
                assert!(div.abs() < 1e-6 * scale && curl.abs() < 1e-6 * scale, "{div} {curl} {scale}");
                // Towards the axis, and back towards the wall.
                assert!(u < 0.0 && v * eta < 0.0, "({xi}, {eta}): ({u}, {v})");
            }
            for eta in [0.05, -0.3] {
                let (u, v) = frame(at(0.0, eta));
                assert!(u.abs() < 1e-12 && v * eta < 0.0, "{u} {v}");
            }
            for r in [0.2, 0.5, 1.0] {
                let n = 20000;
                let q: f64 = (0..n)
                    .map(|i| {
                        let th =
                            -std::f64::consts::FRAC_PI_2 + std::f64::consts::PI * (i as f64 + 0.5) / n as f64;
                        let (u, v) = frame(at(r * th.cos(), r * th.sin()));
                        -(u * th.cos() + v * th.sin()) * r * std::f64::consts::PI / n as f64
                    })
                    .sum();
                let (u_max, half) = bickley(k, nu, r);
                let q_jet = 2.0 * u_max * half / 2f64.sqrt().acosh();
                assert!((q / q_jet - 1.0).abs() < 2e-4, "r = {r}: {q} against {q_jet}");
            }
        }
    }

    fn channel() -> (Scene, Vec<Zone>, Vec<Side>) {
        let sc = scene::load("open-channel", &[]).unwrap().scene;
        let z = zones(&sc, 0.03);
        let s = open_sides(&sc);
        (sc, z, s)
    }

    /// The parabolic profile's mean over the slot is the set velocity; the ramp is smooth.
    #[test]
    fn profile_mean_and_ramp() {
        let (_, mut z, _) = channel();
        let z = &mut z[0];
        z.profile = Profile::Parabolic;
        let n = 10_000;
        let b = z.span[1] - z.span[0];
        let mean: f64 =
            (0..n).map(|i| z.speed(1.0, z.span[0] + (i as f64 + 0.5) * b / n as f64)).sum::<f64>() / n as f64;
        assert!((mean - z.velocity).abs() < 1e-6 * z.velocity, "{mean}");
        z.profile = Profile::Uniform;
        z.blend = 2.0;
        assert_eq!(z.speed(0.0, 0.05), 0.0);
        assert!((z.speed(1.0, 0.05) - 0.5 * z.velocity).abs() < 1e-12);
        assert_eq!(z.speed(3.0, 0.05), z.velocity);
    }

    /// An inflow particle crossing the inlet becomes fluid and is replaced one buffer length
    /// behind; a fluid particle crossing the outlet becomes outflow; an outflow particle past
    /// the strip is deleted. Mass in and out count exactly those.
    #[test]
    fn transitions_and_bookkeeping() {
        let (sc, z, sides) = channel();
        let imposed = ImposedPressure { rho0: 1000.0, c0: 10.0, hydrostatic: None };
        let mut p = Particles::default();
        p.push(inflow_particle(&z[0], -0.001, 0.05, 0.0, 0.01, &imposed)); // crosses in
        let mut fluid = inflow_particle(&z[0], 0.601, 0.05, 0.0, 0.01, &imposed);
        fluid.kind = Kind::Fluid; // crosses the outlet
        p.push(fluid);
        let mut out = inflow_particle(&z[0], 0.6295, 0.05, 0.0, 0.01, &imposed);
        out.kind = Kind::Outflow; // leaves the strip
        p.push(out);
        let m = p.mass[0];
        let ex = exchange(&mut p, &z, &sides, 0.01, 0.01, 0.01, &imposed, &[]);
        assert_eq!((ex.created, ex.deleted), (1, 1));
        assert_eq!(ex.mass_in, m);
        assert_eq!(ex.mass_out, m, "the fluid particle that became outflow");
        assert_eq!(p.kind, vec![Kind::Fluid, Kind::Outflow, Kind::Inflow]);
        assert!((p.x[2] - (p.x[0] - 0.03)).abs() < 1e-12, "replacement one buffer length behind");
        assert_eq!(p.id, vec![0, 1, 3]);
        let _ = sc;
    }

    /// A pressure zone passes flow both ways: a buffer particle moving into the domain
    /// becomes fluid (mass in) and the strip is refilled one buffer length behind it; a fluid
    /// particle moving out becomes a buffer particle (mass out).
    #[test]
    fn pressure_zone_passes_flow_both_ways() {
        let set = ["outflow=[]".to_string(), "pressure=[{side=\"right\"}]".to_string()];
        let sc = scene::load("open-channel", &set).unwrap().scene;
        let (z, sides) = (zones(&sc, 0.03), open_sides(&sc));
        assert_eq!(z[1].kind, ZoneKind::Pressure);
        let imposed = ImposedPressure { rho0: 1000.0, c0: 10.0, hydrostatic: None };
        let mut p = Particles::default();
        let mut inward = inflow_particle(&z[0], 0.6005, 0.05, 0.0, 0.01, &imposed);
        (inward.kind, inward.u) = (Kind::Outflow, -0.1); // in the right strip, moving left
        p.push(inward);
        let mut out = inflow_particle(&z[0], 0.601, 0.07, 0.0, 0.01, &imposed);
        out.kind = Kind::Fluid; // just past the right line
        p.push(out);
        let m = p.mass[0];
        let ex = exchange(&mut p, &z, &sides, 0.01, 0.01, 0.01, &imposed, &[]);
        assert_eq!(p.kind, vec![Kind::Fluid, Kind::Outflow, Kind::Outflow]);
        assert_eq!((ex.mass_in, ex.mass_out), (m, m));
        assert!((p.x[2] - (p.x[0] + 0.03)).abs() < 1e-12, "refilled one buffer length out");
    }

    /// A pressure strip imposes the static pressure on what leaves, and on what enters the
    /// still-water pressure less its dynamic pressure: a strip particle moving in at 0.1 m/s
    /// sits at -rho0 u^2 / 2 = -5 Pa, one moving out at the imposed 0.
    #[test]
    fn pressure_zone_lets_fluid_in_at_its_total_pressure() {
        let set = ["outflow=[]".to_string(), "pressure=[{side=\"right\"}]".to_string()];
        let sc = scene::load("open-channel", &set).unwrap().scene;
        let (z, sides) = (zones(&sc, 0.03), open_sides(&sc));
        let imposed = ImposedPressure { rho0: 1000.0, c0: 10.0, hydrostatic: None };
        let mut p = Particles::default();
        for (x, u) in [(0.61, -0.1), (0.62, 0.1)] {
            let mut q = inflow_particle(&z[0], x, 0.05, 0.0, 0.01, &imposed);
            (q.kind, q.u) = (Kind::Outflow, u);
            p.push(q);
        }
        exchange(&mut p, &z, &sides, 0.01, 1e-6, 0.01, &imposed, &[]);
        assert!((p.p[0] + 5.0).abs() < 1e-9, "entering: {}", p.p[0]);
        assert!((p.rho[0] - density(-5.0, 1000.0, 10.0)).abs() < 1e-12);
        assert_eq!(p.p[1], 0.0, "leaving");
        assert_eq!(imposed.entering(0.0, -0.3), imposed.at(0.0));
    }

    /// The tank's right pressure strip, flowing out at the nozzle's share plus 1 cm/s with a
    /// profile (faster on top), is brought to the share and keeps its profile; a volume excess
    /// adds excess / (n H T_V), its integral integral / (T_I n H T_V); without a free surface
    /// nothing changes.
    #[test]
    fn pressure_zone_passes_the_nozzles_flux() {
        let sc = scene::load("tank-bottom-jet", &[]).unwrap().scene;
        let z = zones(&sc, 0.02);
        let h = 0.2;
        let imposed = ImposedPressure { rho0: 1000.0, c0: 14.0, hydrostatic: Some((9.81, h)) };
        let u_ext = 1.0 * 0.02 / (2.0 * h); // U0 b over the two ends' depth
        let strip = |u: f64| {
            let mut p = Particles::default();
            for k in 0..10 {
                let mut q =
                    ParticleInit::at_rest(0.505, 0.01 + 0.02 * k as f64, 0.0, 1000.0, 0.005, Kind::Outflow);
                q.u = u + 0.01 * (k as f64 - 4.5); // outward on the right
                p.push(q);
            }
            p
        };
        let mean = |p: &Particles| p.u.iter().sum::<f64>() / p.len() as f64;
        let mut p = strip(u_ext + 0.01);
        hold_discharge(&mut p, &z, &imposed, h, 10.0, 0.0, 0.0);
        assert!((mean(&p) - u_ext).abs() < 1e-12, "{}", mean(&p));
        assert!((p.u[9] - p.u[0] - 0.09).abs() < 1e-12, "the profile is kept");
        let mut p = strip(u_ext);
        hold_discharge(&mut p, &z, &imposed, h, 10.0, 0.004, 0.0);
        let want = u_ext + 0.004 / (VOLUME_RELAXATION * 2.0 * h);
        assert!((mean(&p) - want).abs() < 1e-12, "{} against {want}", mean(&p));
        // An integral of the excess I adds I / (T_I n H T_V); a deficit's draws less.
        let mut p = strip(u_ext);
        hold_discharge(&mut p, &z, &imposed, h, 10.0, 0.0, -0.02);
        let want = u_ext - 0.02 / (VOLUME_INTEGRAL_TIME * VOLUME_RELAXATION * 2.0 * h);
        assert!((mean(&p) - want).abs() < 1e-12, "{} against {want}", mean(&p));
        let still = ImposedPressure { hydrostatic: None, ..imposed };
        let mut p = strip(u_ext + 0.01);
        hold_discharge(&mut p, &z, &still, h, 10.0, 0.0, 0.0);
        assert!((mean(&p) - u_ext - 0.01).abs() < 1e-12);
    }

    /// Beside a pressure strip, the correction takes out the local mean of the background
    /// pressure's normal pull along each row and nothing else: a jittered fluid under the top
    /// strip of the free jet's box, periodic along it (0.2 m), p_b = 1 Pa. Before, the first
    /// row is pulled outwards on average (measured 2.6 mm/s^2); after, each particle that
    /// reaches the strip is shifted by its window's mean pull, the row's mean pull is gone,
    /// its fluctuations stay (their spread is kept within 20 %), the tangential pull is
    /// untouched, and so is every other particle.
    #[test]
    fn background_balance_cancels_each_rows_mean_pull() {
        let sc = scene::load("free-jet", &[]).unwrap().scene;
        let (dx, rho0, pbg) = (sc.resolution.dx, 1000.0, 1.0);
        let kernel = Kernel::new(sc.resolution.h_over_dx * dx);
        let support = kernel.support();
        let z = zones(&sc, 3.0 * dx);
        let top = z.iter().find(|z| z.edge == Edge::Top).unwrap();
        let (y_line, nrm) = (top.origin[1], top.normal);
        let mut p = Particles::default();
        // A deterministic jitter of up to 0.15 dx each way.
        let mut seed = 12345u64;
        let mut jitter = || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            0.3 * dx * ((seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5)
        };
        for i in 0..40 {
            let x = 0.3 + (i as f64 + 0.5) * dx;
            for j in 0..3 {
                p.push(ParticleInit::at_rest(
                    x,
                    y_line + (j as f64 + 0.5) * dx,
                    0.0,
                    rho0,
                    dx,
                    Kind::Outflow,
                ));
            }
            for j in 0..12 {
                let (jx, jy) = (jitter(), jitter());
                let y = y_line - (j as f64 + 0.5) * dx + jy;
                p.push(ParticleInit::at_rest(x + jx, y, 0.0, rho0, dx, Kind::Fluid));
            }
        }
        let mut grid = CellGrid::new(
            super::super::neighbours::Axis::new(0.3, 0.5, support, true),
            super::super::neighbours::Axis::new(y_line - 0.1, y_line + 0.05, support, false),
        );
        grid.set_range(support);
        let order = grid.sort(&p.x, &p.y).to_vec();
        p.permute(&order, &mut Default::default());
        grid.build_lists(&p.x, &p.y);
        let vol: Vec<f64> = p.mass.iter().zip(&p.rho).map(|(m, r)| m / r).collect();
        // The background pull -2 p_b G / rho of each particle.
        let pull = |a: usize| {
            let mut g = [0.0; 2];
            grid.for_each_neighbour(a, &p.x, &p.y, support, |b, rx, ry, r2| {
                let f = kernel.grad_factor(r2.sqrt()) * vol[b];
                g[0] += f * rx;
                g[1] += f * ry;
            });
            [-2.0 * pbg * g[0] / p.rho[a], -2.0 * pbg * g[1] / p.rho[a]]
        };
        let mut rates = vec![[0.0; 3]; p.len()];
        balance_background(&z, &p, &vol, &grid, kernel, pbg, dx, &mut rates);
        // The fluid particles whose kernel reaches the strip's.
        let beside = |a: usize| {
            let mut reach = false;
            grid.for_each_neighbour(a, &p.x, &p.y, support, |b, _, _, _| reach |= p.kind[b] == Kind::Outflow);
            p.kind[a] == Kind::Fluid && reach
        };
        let (rows, half) = ((support / dx).ceil() as usize, BALANCE_WINDOW * support);
        for a in (0..p.len()).filter(|&a| !beside(a)) {
            assert_eq!(rates[a], [0.0; 3], "a particle out of the strip's reach at {}", y_line - p.y[a]);
        }
        for row in 0..rows {
            let members: Vec<usize> = (0..p.len())
                .filter(|&a| beside(a) && ((y_line - p.y[a]) / dx).floor() as usize == row)
                .collect();
            if row > 1 && members.is_empty() {
                continue; // (2h = 2.66 dx: few if any in row 2 reach the strip's first row)
            }
            let n = members.len() as f64;
            let along = |v: [f64; 2]| v[0] * nrm[0] + v[1] * nrm[1];
            let before = members.iter().map(|&a| along(pull(a))).sum::<f64>() / n;
            let after =
                members.iter().map(|&a| along(pull(a)) + along([rates[a][0], rates[a][1]])).sum::<f64>() / n;
            if row == 0 {
                assert!(before < -2e-3, "row 0 pulled {before} m/s^2 along n before (outwards < 0)");
            }
            if row == 0 {
                // The windows are one-sided at the ends of the strip (0.3 and 0.5 m) and do
                // not wrap, so the row's mean keeps a little (measured 2.5 % of it). In the
                // rows behind, the mean is within the fluctuations' noise.
                assert!(after.abs() < 0.05 * before.abs(), "row {row}: {before} -> {after}");
            }
            let spread = |f: &dyn Fn(usize) -> f64| {
                (members.iter().map(|&a| (f(a) - before).powi(2)).sum::<f64>() / n).sqrt()
            };
            let corrected = |a: usize| along(pull(a)) + along([rates[a][0], rates[a][1]]);
            let (s0, s1) = (spread(&|a| along(pull(a))), spread(&corrected));
            assert!(s1 > 0.8 * s0, "row {row}: the fluctuations went from {s0} to {s1}");
            for &a in &members {
                assert_eq!(rates[a][0], 0.0, "no tangential change");
                // Each particle's shift is its window's mean pull, sum by sum.
                let window: Vec<usize> =
                    members.iter().copied().filter(|&m| (p.x[m] - p.x[a]).abs() <= half).collect();
                let mean = window.iter().map(|&m| along(pull(m))).sum::<f64>() / window.len() as f64;
                assert!((along([rates[a][0], rates[a][1]]) + mean).abs() < 1e-12, "row {row}");
            }
        }
    }
}
