//! A copy of the particle state at one instant, for writers, renderers and diagnostics.

/// What a particle is. The order is the one used in outputs (`kind` column).
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
#[repr(u8)]
pub enum Kind {
    /// Integrated by the fluid equations.
    Fluid = 0,
    /// A fixed dummy particle of a solid wall (pressure extrapolated from the fluid).
    Wall = 1,
    /// A buffer particle of an inflow zone (imposed velocity and pressure).
    Inflow = 2,
    /// A particle of an outflow zone (imposed pressure, deleted at the zone's end).
    Outflow = 3,
}

impl Kind {
    /// The lower-case name used in output files.
    pub fn name(self) -> &'static str {
        match self {
            Kind::Fluid => "fluid",
            Kind::Wall => "wall",
            Kind::Inflow => "inflow",
            Kind::Outflow => "outflow",
        }
    }
}

/// All particles at time `t`, as parallel arrays (struct of arrays), in a stable order
/// (sorted by `id`), so consecutive snapshots line up row by row.
#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, Default, PartialEq)]
pub struct Snapshot {
    /// Simulated time (s).
    pub t: f64,
    /// Steps taken so far.
    pub step: u64,
    /// Identifier, stable for a particle's whole life.
    pub id: Vec<u64>,
    pub kind: Vec<Kind>,
    pub x: Vec<f64>,
    pub y: Vec<f64>,
    pub u: Vec<f64>,
    pub v: Vec<f64>,
    /// Pressure (Pa).
    pub p: Vec<f64>,
    /// Density (kg/m^3).
    pub rho: Vec<f64>,
    /// Passive tracer C in [0, 1].
    pub tracer: Vec<f64>,
    /// 1 for fluid the user marked, else 0 (may be empty in a snapshot built by hand: none).
    pub mark: Vec<f64>,
}

impl Snapshot {
    pub fn len(&self) -> usize {
        self.id.len()
    }
    pub fn is_empty(&self) -> bool {
        self.id.is_empty()
    }

    /// Whether particle i is marked.
    pub fn marked(&self, i: usize) -> bool {
        self.mark.get(i).is_some_and(|&m| m != 0.0)
    }
}
