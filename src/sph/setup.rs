//! From a scene to particles: the fluid lattice, the wall layers and the initial field.
//!
//! Fluid particles sit at cell centres of a lattice of spacing dx anchored at the domain's
//! lower-left corner; wall particles continue the same lattice outwards from each wall line
//! (the first layer dx/2 behind it), at least 2h deep, so the fluid sees full kernel support.

use std::f64::consts::PI;

use super::model::{density, pressure};
use super::open_boundary;
use super::particles::{ParticleInit, Particles};
use super::snapshot::Kind;
use crate::scene::{InitFlow, Scene, Side};

/// Cell-centre coordinates of the lattice along one axis: the interior `[min, max]` plus
/// `layers` wall layers beyond each end that is a wall. Returns (coordinate, is_interior).
fn axis_points(min: f64, max: f64, dx: f64, lo_wall: bool, hi_wall: bool, layers: usize) -> Vec<(f64, bool)> {
    let n = ((max - min) / dx).round() as usize;
    let mut pts = Vec::with_capacity(n + 2 * layers);
    if lo_wall {
        pts.extend((0..layers).rev().map(|k| (min - (k as f64 + 0.5) * dx, false)));
    }
    pts.extend((0..n).map(|i| (min + (i as f64 + 0.5) * dx, true)));
    if hi_wall {
        pts.extend((0..layers).map(|k| (max + (k as f64 + 0.5) * dx, false)));
    }
    pts
}

/// All particles of the scene at t = 0 at sound speed c0, fluid first, then walls, then the
/// buffers of its `zones` (from [`open_boundary::zones`], buffers `layers` deep) at the
/// `imposed` pressure.
pub fn build_particles(
    scene: &Scene,
    c0: f64,
    zones: &[open_boundary::Zone],
    imposed: &open_boundary::ImposedPressure,
) -> Particles {
    let d = &scene.domain;
    let dx = scene.resolution.dx;
    let rho0 = scene.fluid.rho0;
    let layers = scene.wall_layers();
    // The lattice reaches `layers` beyond walls (dummy particles) and open sides (buffers).
    let ext = |s: Side| s.is_wall() || s == Side::Open;
    let xs = axis_points(d.x[0], d.x[1], dx, ext(d.left), ext(d.right), layers);
    let ys = axis_points(d.y[0], d.y[1], dx, ext(d.bottom), ext(d.top), layers);
    let mut parts = Particles::default();

    // Fluid: lattice points inside a block (blocks snap to the lattice), except where a
    // nozzle's buffer lies inside the domain.
    let g = scene.fluid.gravity;
    for &(y, yin) in &ys {
        for &(x, xin) in &xs {
            if !(xin && yin) || zones.iter().any(|z| z.nozzle && z.holds(x, y)) {
                continue;
            }
            let Some(block) =
                scene.fluid.blocks.iter().find(|b| x > b.x[0] && x < b.x[1] && y > b.y[0] && y < b.y[1])
            else {
                continue;
            };
            let (mut u, mut v, mut p) = (0.0, 0.0, 0.0);
            match scene.init.flow {
                InitFlow::Rest => {
                    if scene.physics.free_surface {
                        // Hydrostatic under the block's top for the linear equation of state:
                        // dp/dy = -rho g with rho = rho0 + p / c0^2 gives
                        // p = rho0 c0^2 (exp(g (y_top - y) / c0^2) - 1) ~ rho0 g (y_top - y).
                        // (The linearised p = rho0 g (y_top - y) would leave the bed short
                        // of support.)
                        p = rho0 * c0 * c0 * ((-g[1]) * (block.y[1] - y) / (c0 * c0)).exp_m1();
                    }
                }
                InitFlow::Uniform => {
                    u = scene.init.u0;
                    if scene.physics.free_surface {
                        p = rho0 * c0 * c0 * ((-g[1]) * (block.y[1] - y) / (c0 * c0)).exp_m1();
                    }
                }
                InitFlow::TaylorGreen => {
                    let (lx, ly) = (d.x[1] - d.x[0], d.y[1] - d.y[0]);
                    let (kx, ky) = (2.0 * PI / lx, 2.0 * PI / ly);
                    let (sx, sy) = ((x - d.x[0]) * kx, (y - d.y[0]) * ky);
                    let u0 = scene.init.u0;
                    u = u0 * sx.sin() * sy.cos();
                    v = -u0 * sx.cos() * sy.sin();
                    p = 0.25 * rho0 * u0 * u0 * ((2.0 * sx).cos() + (2.0 * sy).cos());
                }
            }
            let rho = density(p, rho0, c0);
            parts.push(ParticleInit {
                x,
                y,
                u,
                v,
                rho,
                p: pressure(rho, rho0, c0),
                mass: rho * dx * dx,
                tracer: 0.0,
                kind: Kind::Fluid,
                no_slip: false,
            });
        }
    }

    // Walls: lattice points beyond a wall side (under or over a buffer too). A corner is
    // no-slip if either of its sides is.
    let beyond = |x: f64, y: f64| {
        [(x < d.x[0], d.left), (x > d.x[1], d.right), (y < d.y[0], d.bottom), (y > d.y[1], d.top)]
    };
    for &(y, yin) in &ys {
        for &(x, xin) in &xs {
            if xin && yin {
                continue;
            }
            let sides = beyond(x, y);
            if !sides.iter().any(|(out, s)| *out && s.is_wall()) {
                continue;
            }
            // A nozzle slot in a wall: its inflow buffer takes the wall's place.
            if zones.iter().any(|z| z.kind == open_boundary::ZoneKind::Inflow && z.holds(x, y)) {
                continue;
            }
            let no_slip = sides.iter().any(|(out, s)| *out && *s == Side::NoSlip);
            parts.push(ParticleInit::wall(x, y, rho0, dx, no_slip));
        }
    }

    // Buffers: the lattice points of each zone's strip. Inflow strips are full; an outflow
    // strip holds the continuation of the initial fluid (points whose mirror image across the
    // outlet is fluid), moving with the initial flow.
    for (iz, z) in zones.iter().enumerate() {
        let (_, _, _, extent) = open_boundary::frame(scene, z.edge);
        // A strip may reach past its side's ends into a corner (open_boundary::zones).
        let (lo, hi) = (extent[0].min(z.span[0]), extent[1].max(z.span[1]));
        let n_tau = ((hi - lo) / dx).round() as usize;
        for k in 0..layers {
            let s_k = -(k as f64 + 0.5) * dx;
            for j in 0..n_tau {
                let tau = lo + (j as f64 + 0.5) * dx;
                if !z.covers(tau) {
                    continue;
                }
                let at = |s: f64| {
                    (
                        z.origin[0] + s * z.normal[0] + tau * z.tangent[0],
                        z.origin[1] + s * z.normal[1] + tau * z.tangent[1],
                    )
                };
                let (x, y) = at(s_k);
                // The nozzle takes precedence over a zone it overlaps (it comes first).
                if zones[..iz].iter().any(|o| o.holds(x, y)) {
                    continue;
                }
                if z.kind == open_boundary::ZoneKind::Inflow {
                    parts.push(open_boundary::inflow_particle(z, x, y, 0.0, dx, imposed));
                } else {
                    // A corner strip's mirror lies beyond the next side: look at the fluid
                    // where the box ends.
                    let (mx, my) = at(-s_k);
                    let d = &scene.domain;
                    let (mx, my) = (
                        mx.clamp(d.x[0] + 0.5 * dx, d.x[1] - 0.5 * dx),
                        my.clamp(d.y[0] + 0.5 * dx, d.y[1] - 0.5 * dx),
                    );
                    let in_fluid = scene
                        .fluid
                        .blocks
                        .iter()
                        .any(|b| mx > b.x[0] && mx < b.x[1] && my > b.y[0] && my < b.y[1]);
                    if !in_fluid {
                        continue;
                    }
                    let u = if scene.init.flow == InitFlow::Uniform { scene.init.u0 } else { 0.0 };
                    let (p, rho) = imposed.at(y);
                    parts.push(ParticleInit {
                        x,
                        y,
                        u,
                        v: 0.0,
                        rho,
                        p,
                        mass: rho * dx * dx,
                        tracer: 0.0,
                        kind: Kind::Outflow,
                        no_slip: false,
                    });
                }
            }
        }
    }
    parts
}

/// The pressure imposed on buffer particles: hydrostatic under the free surface (at the
/// depth H above the floor, [`Scene::depth`]) where the scene has one, else ambient.
pub fn imposed_pressure(scene: &Scene, c0: f64) -> open_boundary::ImposedPressure {
    let g = scene.g();
    open_boundary::ImposedPressure {
        rho0: scene.fluid.rho0,
        c0,
        hydrostatic: scene.physics.free_surface.then(|| (g, scene.domain.y[0] + scene.depth())),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene;

    /// A nozzle slot in a wall: its buffer replaces the wall over the slot, the wall closes
    /// around it, and the buffer fills the slot's lattice rows to the wall's depth.
    #[test]
    fn slot_in_wall_replaces_the_wall() {
        let sc = scene::load("free-jet", &[]).unwrap().scene;
        let c0 = sc.sound_speed(sc.jet.as_ref().map(|j| j.velocity));
        let zones = open_boundary::zones(&sc, sc.layers_depth());
        let p = build_particles(&sc, c0, &zones, &imposed_pressure(&sc, c0));
        let [b0, b1] = zones[0].span;
        assert!((b1 - b0 - sc.jet.as_ref().unwrap().width).abs() < 1e-12);
        let in_slot = |i: usize| p.x[i] < sc.domain.x[0] && p.y[i] > b0 && p.y[i] < b1;
        let walls_in_slot = (0..p.len()).filter(|&i| p.kind[i] == Kind::Wall && in_slot(i)).count();
        let walls_beside =
            (0..p.len()).filter(|&i| p.kind[i] == Kind::Wall && p.x[i] < sc.domain.x[0]).count();
        let buffer = (0..p.len()).filter(|&i| p.kind[i] == Kind::Inflow).count();
        let layers = sc.wall_layers();
        let rows = ((b1 - b0) / sc.resolution.dx).round() as usize;
        assert_eq!(walls_in_slot, 0);
        assert!(walls_beside > 0);
        assert_eq!(buffer, layers * rows);
        assert!((0..p.len()).filter(|&i| p.kind[i] == Kind::Inflow).all(in_slot));
    }
}
