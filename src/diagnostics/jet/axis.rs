//! Where a scene's jet is measured: its stations along the axis and the current it issues into.

use crate::scene::Scene;
use crate::sph::JetExit;

/// The current a scene's jet issues into, along its axis (m/s): the speed of an inflow on the
/// nozzle's side (a coflow), else 0.
pub fn ambient_speed(scene: &Scene) -> f64 {
    let Some(j) = &scene.jet else { return 0.0 };
    scene.inflow.iter().find(|z| z.side == j.side).map_or(0.0, |z| z.velocity)
}

/// Stations along a jet's axis for its diagnostics: every slot width b from b until one b
/// short of the domain's boundary.
pub fn stations(scene: &Scene, exit: &JetExit) -> Vec<f64> {
    let d = &scene.domain;
    let [cx, cy] = exit.centre;
    let [ex, ey] = exit.direction;
    let reach = |c: f64, e: f64, lo: f64, hi: f64| {
        if e > 1e-12 {
            (hi - c) / e
        } else if e < -1e-12 {
            (lo - c) / e
        } else {
            f64::INFINITY
        }
    };
    let length = reach(cx, ex, d.x[0], d.x[1]).min(reach(cy, ey, d.y[0], d.y[1]));
    let b = exit.width;
    (1..).map(|k| k as f64 * b).take_while(|s| *s <= length - b + 1e-9).collect()
}
