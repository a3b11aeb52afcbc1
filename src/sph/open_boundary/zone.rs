//! Zone geometry: the zones of a scene, each in its side's frame, and the open sides.

use super::{EntrainmentSet, LaneRamp};
use crate::scene::{Edge, Profile, Scene};
use crate::sph::snapshot::Kind;

/// What a zone does.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Copy, PartialEq, Eq)]
pub enum ZoneKind {
    /// Imposed velocity in; its particles are `Kind::Inflow`.
    Inflow,
    /// Imposed pressure, flow out; its particles are `Kind::Outflow`.
    Outflow,
    /// Imposed pressure, flow both ways; its particles are `Kind::Outflow`. What flows out
    /// leaves at the imposed static pressure, what flows in enters at the imposed total
    /// pressure ([`ImposedPressure::entering`](super::ImposedPressure::entering)), as from still water beyond the side.
    Pressure,
}

/// One zone, in its side's frame.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, PartialEq)]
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
    /// A pressure zone that carries the nozzle's entrainment flow ([`Entrainment`](super::Entrainment)).
    pub entrainment: Option<EntrainmentSet>,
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
}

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
    let (_, extent) = scene.side_of(edge);
    let (origin, normal, tangent) = match edge {
        Edge::Left => ([d.x[0], 0.0], [1.0, 0.0], [0.0, 1.0]),
        Edge::Right => ([d.x[1], 0.0], [-1.0, 0.0], [0.0, 1.0]),
        Edge::Bottom => ([0.0, d.y[0]], [0.0, 1.0], [1.0, 0.0]),
        Edge::Top => ([0.0, d.y[1]], [0.0, -1.0], [1.0, 0.0]),
    };
    (origin, normal, tangent, extent)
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
    let ramp = scene.jet.as_ref().map_or(0.0, |j| 2.0 * scene.length_across(j.side) / j.velocity);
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
/// beside it is open too, so the corner square between two strips is filled: left empty, it
/// truncates the kernels of the fluid in the corner, and the background pressure pushes that
/// fluid out through it (measurements: docs/notes/2026-12-21-open-boundaries.md).
fn corner_span(scene: &Scene, edge: Edge, extent: [f64; 2], depth: f64) -> [f64; 2] {
    use crate::scene::Side;
    let d = &scene.domain;
    if !matches!(edge, Edge::Top | Edge::Bottom) {
        return extent;
    }
    let open = |s: Side| s == Side::Open;
    [extent[0] - if open(d.left) { depth } else { 0.0 }, extent[1] + if open(d.right) { depth } else { 0.0 }]
}

/// An open side of the domain, in its frame.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Copy, PartialEq)]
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
