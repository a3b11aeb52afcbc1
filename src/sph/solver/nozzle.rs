//! The nozzle: its set-points, its lanes as it moves, the schedule, and the sound speed
//! that follows its velocity.

use rayon::prelude::*;

use super::{JetExit, Solver};
use crate::scene::{JetChange, JetLimits, Scene, Side};
use crate::sph::model;
use crate::sph::open_boundary;
use crate::sph::particles::ParticleInit;
use crate::sph::snapshot::Kind;

/// The nozzle's side, slot and schedule, read from the scene once.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, PartialEq)]
pub(super) struct JetSetup {
    /// What the nozzle's side is, and where its lattice starts along it (its extent's start).
    side: Side,
    e0: f64,
    width: f64,
    inset: f64,
    limits: JetLimits,
    schedule: Vec<JetChange>,
}

impl JetSetup {
    pub(super) fn new(scene: &Scene) -> Option<Self> {
        let j = scene.jet.as_ref()?;
        let (side, extent) = scene.side_of(j.side);
        Some(JetSetup {
            side,
            e0: extent[0],
            width: j.width,
            inset: j.inset,
            limits: scene.jet_limits()?,
            schedule: j.schedule.clone(),
        })
    }
}

impl Solver {
    /// The nozzle's side, slot and schedule (the solver has a nozzle).
    fn jet_setup(&self) -> &JetSetup {
        self.jet.as_ref().expect("a nozzle comes from the scene's jet")
    }

    /// The nozzle's zone (always zone 0), where the scene has one.
    pub(super) fn nozzle(&self) -> Option<&open_boundary::Zone> {
        self.zones.first().filter(|z| z.nozzle)
    }

    /// The jet's mean exit velocity set-point (m/s), where the scene has a nozzle.
    pub fn jet_velocity(&self) -> Option<f64> {
        self.nozzle().map(|z| z.velocity)
    }

    /// The mean exit velocity the nozzle delivers now (m/s): the set-point once ramped or
    /// blended in.
    pub fn jet_exit_speed(&self) -> Option<f64> {
        self.nozzle().map(|z| z.mean_speed(self.t))
    }

    /// The slot's centre along its side (m), as snapped to the lattice (rounded to the
    /// nanometre for the record: [`crate::scene::nm`]).
    pub fn jet_position(&self) -> Option<f64> {
        self.nozzle().map(|z| crate::scene::nm(0.5 * (z.span[0] + z.span[1])))
    }

    /// Where the jet issues: the centre of the nozzle's exit, its direction (unit vector into
    /// the domain) and the slot width.
    pub fn jet_exit(&self) -> Option<JetExit> {
        self.nozzle().map(|z| {
            let c = 0.5 * (z.span[0] + z.span[1]);
            JetExit {
                centre: [z.origin[0] + c * z.tangent[0], z.origin[1] + c * z.tangent[1]],
                direction: z.normal,
                width: z.span[1] - z.span[0],
            }
        })
    }

    /// Sets the jet's mean exit velocity (m/s), blended in over
    /// [`open_boundary::SETPOINT_BLEND`]; the sound speed follows the sound-speed rule from the
    /// next step on. Returns the velocity set.
    pub fn set_jet_velocity(&mut self, velocity: f64) -> Result<f64, String> {
        let (Some(jet), Some(_)) = (&self.jet, self.nozzle()) else {
            return Err(format!("scene {}: has no nozzle ([jet]) whose velocity could be set", self.name));
        };
        let velocity = jet.limits.check_velocity(velocity).map_err(|e| format!("jet velocity: {e}"))?;
        let t = self.t;
        self.zones[0].set_velocity(t, velocity, open_boundary::SETPOINT_BLEND);
        Ok(velocity)
    }

    /// Moves the nozzle so its slot is centred at `position` along its side (m), clamped to the
    /// allowed range and snapped to the lattice. The lanes the slot leaves close and those it
    /// reaches open over [`open_boundary::LANE_BLEND`]: in a wall, the wall opens in front at
    /// once (the new lanes' buffer starts at rest) and closes behind once the old lanes have
    /// stopped; an inset nozzle takes the place of the fluid where it arrives (booked as mass
    /// out) and leaves fluid at rest where it left (mass in). Returns the position applied.
    pub fn set_jet_position(&mut self, position: f64) -> Result<f64, String> {
        let (Some(jet), Some(old)) = (&self.jet, self.nozzle().cloned()) else {
            return Err(format!("scene {}: has no nozzle ([jet]) that could be moved", self.name));
        };
        let position = jet.limits.check_position(position).map_err(|e| format!("jet position: {e}"))?;
        let [lo, hi] = jet.limits.position;
        let dx = self.dx;
        let lanes = open_boundary::slot_lanes(jet.width, dx);
        let mut span = open_boundary::slot_span(jet.e0, dx, lanes, position);
        // Snapping may push a slot at the end of its range a fraction of dx past it.
        if span[0] < lo - 0.5 * jet.width - 1e-9 {
            span = [span[0] + dx, span[1] + dx];
        } else if span[1] > hi + 0.5 * jet.width + 1e-9 {
            span = [span[0] - dx, span[1] - dx];
        }
        let applied = crate::scene::nm(0.5 * (span[0] + span[1]));
        if span == old.span {
            return Ok(applied);
        }
        let t = self.t;
        let old_lanes = self.lanes_of(old.span);
        let new_lanes = self.lanes_of(span);
        let mut z = old;
        // Lanes leaving the slot start closing, from the gain they have.
        for l in old_lanes.clone().filter(|l| !new_lanes.contains(l)) {
            let (sp, mid) = self.lane(l);
            let g0 = z.gain(t, mid);
            z.ramps.retain(|r| !r.contains(mid));
            z.ramps.push(open_boundary::LaneRamp { span: sp, t0: t, g0, g1: 0.0 });
        }
        // Lanes entering it: a closing one turns round, a shut one opens from rest.
        let mut shut = Vec::new();
        for l in new_lanes.clone().filter(|l| !old_lanes.contains(l)) {
            let (sp, mid) = self.lane(l);
            let ramp = |g0| open_boundary::LaneRamp { span: sp, t0: t, g0, g1: 1.0 };
            match z.ramps.iter().position(|r| r.contains(mid)) {
                Some(k) => z.ramps[k] = ramp(z.ramps[k].gain(t)),
                None => {
                    z.ramps.push(ramp(0.0));
                    shut.push(l);
                }
            }
        }
        z.span = span;
        self.zones[0] = z;
        self.open_lanes(&shut);
        Ok(applied)
    }

    /// The lattice lanes of a slot `span` on the nozzle's side.
    fn lanes_of(&self, span: [f64; 2]) -> std::ops::Range<i64> {
        let e0 = self.jet_setup().e0;
        let first = ((span[0] - e0) / self.dx).round() as i64;
        first..first + ((span[1] - span[0]) / self.dx).round() as i64
    }

    /// Lane `l` of the nozzle's side: its span and centre.
    fn lane(&self, l: i64) -> ([f64; 2], f64) {
        let e0 = self.jet_setup().e0;
        let a = e0 + l as f64 * self.dx;
        ([a, a + self.dx], a + 0.5 * self.dx)
    }

    /// The lattice points of lane `l` of the nozzle's strip, from the exit line back.
    fn lane_points(&self, l: i64) -> Vec<(f64, f64)> {
        let z = &self.zones[0];
        let (_, tau) = self.lane(l);
        (0..self.wall_layers)
            .map(|k| {
                let s = -(k as f64 + 0.5) * self.dx;
                (
                    z.origin[0] + s * z.normal[0] + tau * z.tangent[0],
                    z.origin[1] + s * z.normal[1] + tau * z.tangent[1],
                )
            })
            .collect()
    }

    /// Opens shut lanes of the nozzle: the wall (or, for an inset nozzle, the fluid) in their
    /// strip goes, and buffer particles fill them where no other zone's are.
    fn open_lanes(&mut self, lanes: &[i64]) {
        if lanes.is_empty() {
            return;
        }
        let z = self.zones[0].clone();
        let e0 = self.jet_setup().e0;
        let dx = self.dx;
        let in_lanes = |x: f64, y: f64| {
            let (s, tau) = z.coords(x, y);
            (-z.depth..0.0).contains(&s) && lanes.contains(&(((tau - e0) / dx).floor() as i64))
        };
        let p = &self.parts;
        let mut keep = vec![true; p.len()];
        let mut filled = std::collections::HashSet::new();
        let mut mass_out = 0.0;
        for (i, k) in keep.iter_mut().enumerate() {
            if !in_lanes(p.x[i], p.y[i]) {
                continue;
            }
            match p.kind[i] {
                Kind::Wall => *k = false,
                Kind::Fluid => {
                    mass_out += p.mass[i];
                    *k = false;
                }
                Kind::Inflow => {
                    filled.insert(((z.coords(p.x[i], p.y[i]).1 - e0) / dx).floor() as i64);
                }
                Kind::Outflow => {}
            }
        }
        self.mass_out += mass_out;
        self.deleted += keep.iter().filter(|k| !**k).count() as u64;
        self.parts.retain(&keep);
        for &l in lanes.iter().filter(|l| !filled.contains(l)) {
            for (x, y) in self.lane_points(l) {
                self.parts.push(open_boundary::inflow_particle(&z, x, y, self.t, self.dx, &self.imposed));
                self.created += 1;
            }
        }
    }

    /// Ends the nozzle's lane ramps that are done: a closed lane's buffer goes (unless another
    /// inflow claims it: a coflow's current), a wall closes it, or fluid at rest fills an inset
    /// nozzle's; fluid on the exit line is stepped half a spacing off the new wall.
    pub(super) fn finish_lane_ramps(&mut self) {
        let t = self.t;
        let Some(z) = self.nozzle() else { return };
        if !z.ramps.iter().any(|r| r.done(t)) {
            return;
        }
        let closed: Vec<i64> = z
            .ramps
            .iter()
            .filter(|r| r.done(t) && r.g1 == 0.0)
            .map(|r| self.lanes_of(r.span).start)
            .collect();
        self.zones[0].ramps.retain(|r| !r.done(t));
        if closed.is_empty() {
            return;
        }
        let z = self.zones[0].clone();
        let (side, inset) = (self.jet_setup().side, self.jet_setup().inset);
        let wall_side = side.is_wall() && inset == 0.0;
        let dx = self.dx;
        let e0 = self.jet_setup().e0;
        let lane_of = |tau: f64| ((tau - e0) / dx).floor() as i64;
        let zones = &self.zones;
        let p = &mut self.parts;
        let keep: Vec<bool> = (0..p.len())
            .map(|i| {
                p.kind[i] != Kind::Inflow
                    || zones
                        .iter()
                        .any(|q| q.kind == open_boundary::ZoneKind::Inflow && q.near(p.x[i], p.y[i]))
            })
            .collect();
        self.deleted += keep.iter().filter(|k| !**k).count() as u64;
        p.retain(&keep);
        for &l in &closed {
            let points = self.lane_points(l);
            let rho0 = self.model.rho0;
            for (x, y) in points {
                let p = &mut self.parts;
                if wall_side {
                    p.push(ParticleInit::wall(x, y, rho0, dx, side == Side::NoSlip));
                    self.created += 1;
                } else if inset > 0.0
                    && self.blocks.iter().any(|b| x > b.x[0] && x < b.x[1] && y > b.y[0] && y < b.y[1])
                {
                    let (pr, rho) = self.imposed.at(y);
                    self.mass_in += rho * dx * dx;
                    p.push(ParticleInit::at_rest(x, y, pr, rho, dx, Kind::Fluid));
                    self.created += 1;
                }
            }
        }
        if wall_side {
            let p = &mut self.parts;
            for i in 0..p.len() {
                if p.kind[i] != Kind::Fluid {
                    continue;
                }
                let (s, tau) = z.coords(p.x[i], p.y[i]);
                if s < 0.5 * dx && closed.contains(&lane_of(tau)) {
                    p.x[i] += (0.5 * dx - s) * z.normal[0];
                    p.y[i] += (0.5 * dx - s) * z.normal[1];
                }
            }
        }
    }

    /// Applies the schedule's changes due by now, and returns the time of the next one.
    pub(super) fn apply_schedule(&mut self) -> Option<f64> {
        while let Some(c) = self.jet.as_ref().and_then(|j| j.schedule.get(self.next_change)).copied() {
            if c.t > self.t + 1e-12 {
                return Some(c.t);
            }
            if let Some(v) = c.velocity {
                let _ = self.set_jet_velocity(v);
            }
            if let Some(pos) = c.position {
                let _ = self.set_jet_position(pos);
            }
            self.next_change += 1;
        }
        None
    }

    /// Keeps the sound speed on the scene's rule for the jet's speed (the faster of a blend's
    /// two ends), re-deriving each particle's density from its pressure so the pressure field
    /// carries over unchanged.
    pub(super) fn follow_sound_speed(&mut self) {
        let Some(z) = self.nozzle() else { return };
        let u = if self.t < z.t_from + z.blend { z.velocity.max(z.from) } else { z.velocity };
        let c0 = self.rule.sound.c0(Some(u));
        if c0 == self.model.c0 {
            return;
        }
        self.notes.push(format!(
            "t = {:.4} s: sound speed c0 = {c0:.4} m/s (was {:.4}) for the jet's {u} m/s, by the rule c0 = {} max|u|",
            self.t, self.model.c0, self.rule.sound.mach_factor
        ));
        self.model = self.rule.model(c0, Some(u));
        self.imposed.c0 = c0;
        let rho0 = self.model.rho0;
        let p = &mut self.parts;
        (&mut p.rho, &p.p).into_par_iter().with_min_len(4096).for_each(|(rho, pr)| {
            *rho = model::density(*pr, rho0, c0);
        });
    }
}
