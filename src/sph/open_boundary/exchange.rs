//! The buffers' motion and the particles' passage between fluid and buffers:
//!
//! - Inflow particles move at the imposed velocity, their pressure extrapolated from the fluid
//!   ([`extrapolate_buffers`](super::extrapolate_buffers)). One that reaches s >= 0 becomes
//!   fluid (mass in) and is replaced at s - L, so the buffer never thins.
//! - A fluid particle that crosses an outlet (s < 0 within its span) becomes an outflow
//!   particle: velocity extrapolated from the fluid, pressure imposed. It is deleted past
//!   s = -L (mass out), or turns back into fluid if it returns (s >= 0), so backflow leaves no
//!   void; a pressure zone then refills its strip one buffer length behind.
//! - A fluid particle leaving through an open side outside every outlet is deleted (mass out).

use super::{Entrainment, ImposedPressure, Side, Zone, ZoneKind};
use crate::sph::model::density;
use crate::sph::particles::{ParticleInit, Particles};
use crate::sph::snapshot::Kind;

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

/// What the open boundaries did in one step. Mass is booked where it enters or leaves the
/// fluid: in when a buffer particle turns fluid (an inflow particle crossing its inlet, or an
/// outflow particle flowing back), out when a fluid particle crosses an open side (into an
/// outflow strip, or lost elsewhere), so that fluid mass = initial + in - out exactly.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Copy, PartialEq, Default)]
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
/// at their extrapolated velocity), imposes their pressure, then applies the transitions of
/// the module doc. Serial, in particle order, so runs stay deterministic. A strip that carries
/// an entrainment flow (`flows`, one a zone) moves along its lanes only (the normal part of
/// its velocity), and its pressure is blended from the imposed one to the fluid's
/// ([`extrapolate_buffers`](super::extrapolate_buffers)) with the flow's gain,
/// p = p_imposed + gain (p_fluid - p_imposed): a velocity imposed together with the pressure
/// would over-specify the side.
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
                        // lanes; a refill only where there is room keeps them from stacking, as
                        // a stack crossing in as fluid blows the fluid apart.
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
    use crate::sph::open_boundary::{channel, open_sides, zones};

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
}
