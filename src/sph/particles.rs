//! Particle storage as a struct of arrays: one `Vec` a field, all the same length, so the
//! hot loops stream through memory and rayon splits them without locks.

use super::snapshot::{Kind, Snapshot};

/// Every particle of a simulation, fluid and wall alike (walls take part in the fluid's sums).
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Default)]
pub struct Particles {
    pub x: Vec<f64>,
    pub y: Vec<f64>,
    /// Velocity. For a wall particle: the ghost velocity used by the viscous term.
    pub u: Vec<f64>,
    pub v: Vec<f64>,
    pub rho: Vec<f64>,
    pub p: Vec<f64>,
    /// Fluid only: Drho/Dt of the last continuity pass (the Verlet scheme's next half-drift).
    pub drho: Vec<f64>,
    pub mass: Vec<f64>,
    pub tracer: Vec<f64>,
    pub kind: Vec<Kind>,
    /// Wall particles only: true where the wall is no-slip.
    pub no_slip: Vec<bool>,
    /// Fluid marked by the user (the window's marking tool): kept for the particle's life,
    /// independent of the tracer; no physics reads it.
    pub mark: Vec<bool>,
    pub id: Vec<u64>,
    /// The id the next particle created gets (ids are never reused).
    pub next_id: u64,
}

/// One particle's initial values, for building a [`Particles`].
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Copy, PartialEq)]
pub struct ParticleInit {
    pub x: f64,
    pub y: f64,
    pub u: f64,
    pub v: f64,
    pub rho: f64,
    pub p: f64,
    pub mass: f64,
    pub tracer: f64,
    pub kind: Kind,
    pub no_slip: bool,
}

impl ParticleInit {
    /// A dummy wall particle at rest on the lattice of spacing dx.
    pub fn wall(x: f64, y: f64, rho0: f64, dx: f64, no_slip: bool) -> Self {
        let (u, v, p, tracer, kind) = (0.0, 0.0, 0.0, 0.0, Kind::Wall);
        ParticleInit { x, y, u, v, rho: rho0, p, mass: rho0 * dx * dx, tracer, kind, no_slip }
    }

    /// A particle of `kind` at rest at pressure p and density rho, of lattice volume dx^2.
    pub fn at_rest(x: f64, y: f64, p: f64, rho: f64, dx: f64, kind: Kind) -> Self {
        let (u, v, tracer, no_slip) = (0.0, 0.0, 0.0, false);
        ParticleInit { x, y, u, v, rho, p, mass: rho * dx * dx, tracer, kind, no_slip }
    }
}

impl Particles {
    pub fn len(&self) -> usize {
        self.x.len()
    }

    pub fn is_empty(&self) -> bool {
        self.x.is_empty()
    }

    /// Appends a particle with the next id.
    pub fn push(&mut self, q: ParticleInit) {
        let id = self.next_id;
        self.next_id += 1;
        self.x.push(q.x);
        self.y.push(q.y);
        self.u.push(q.u);
        self.v.push(q.v);
        self.rho.push(q.rho);
        self.p.push(q.p);
        self.drho.push(0.0);
        self.mass.push(q.mass);
        self.tracer.push(q.tracer);
        self.kind.push(q.kind);
        self.no_slip.push(q.no_slip);
        self.mark.push(false);
        self.id.push(id);
    }

    /// Keeps the particles whose `keep` flag is true, in their order.
    pub fn retain(&mut self, keep: &[bool]) {
        fn filter<T: Copy>(v: &mut Vec<T>, keep: &[bool]) {
            let mut k = keep.iter();
            v.retain(|_| *k.next().expect("one flag a particle"));
        }
        for f in [
            &mut self.x,
            &mut self.y,
            &mut self.u,
            &mut self.v,
            &mut self.rho,
            &mut self.p,
            &mut self.drho,
            &mut self.mass,
            &mut self.tracer,
        ] {
            filter(f, keep);
        }
        filter(&mut self.kind, keep);
        filter(&mut self.no_slip, keep);
        filter(&mut self.mark, keep);
        filter(&mut self.id, keep);
    }

    /// Number of fluid particles.
    pub fn n_fluid(&self) -> usize {
        self.kind.iter().filter(|&&k| k == Kind::Fluid).count()
    }

    /// Reorders every field so that new index i holds old particle `order[i]`.
    /// `scratch` is reused between calls so the step loop does not allocate.
    pub fn permute(&mut self, order: &[u32], scratch: &mut PermuteScratch) {
        debug_assert_eq!(order.len(), self.len());
        for field in [
            &mut self.x,
            &mut self.y,
            &mut self.u,
            &mut self.v,
            &mut self.rho,
            &mut self.p,
            &mut self.drho,
            &mut self.mass,
            &mut self.tracer,
        ] {
            permute_vec(field, order, &mut scratch.f64s);
        }
        permute_vec(&mut self.kind, order, &mut scratch.kinds);
        permute_vec(&mut self.no_slip, order, &mut scratch.flags);
        permute_vec(&mut self.mark, order, &mut scratch.flags);
        permute_vec(&mut self.id, order, &mut scratch.ids);
    }

    /// A copy of the state at time `t`, rows sorted by id.
    pub fn snapshot(&self, t: f64, step: u64) -> Snapshot {
        // u32 indices: the sort order is the one transient of a snapshot besides its copy.
        let mut idx: Vec<u32> = (0..self.len() as u32).collect();
        idx.sort_unstable_by_key(|&i| self.id[i as usize]);
        let pick = |f: &Vec<f64>| idx.iter().map(|&i| f[i as usize]).collect::<Vec<f64>>();
        Snapshot {
            t,
            step,
            id: idx.iter().map(|&i| self.id[i as usize]).collect(),
            kind: idx.iter().map(|&i| self.kind[i as usize]).collect(),
            x: pick(&self.x),
            y: pick(&self.y),
            u: pick(&self.u),
            v: pick(&self.v),
            p: pick(&self.p),
            rho: pick(&self.rho),
            tracer: pick(&self.tracer),
            mark: idx.iter().map(|&i| f64::from(u8::from(self.mark[i as usize]))).collect(),
        }
    }
}

/// Buffers for [`Particles::permute`], one per field type.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Default)]
pub struct PermuteScratch {
    f64s: Vec<f64>,
    kinds: Vec<Kind>,
    flags: Vec<bool>,
    ids: Vec<u64>,
}

/// `field[i] = old field[order[i]]`, through a scratch buffer.
pub fn permute_vec<T: Copy>(field: &mut Vec<T>, order: &[u32], scratch: &mut Vec<T>) {
    scratch.clear();
    scratch.extend(order.iter().map(|&o| field[o as usize]));
    std::mem::swap(field, scratch);
}
