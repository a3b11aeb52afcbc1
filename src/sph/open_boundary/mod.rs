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

mod background;
mod entrainment;
mod exchange;
mod extrapolation;
mod imposed;
mod ramps;
mod volume_hold;
mod zone;

pub use background::{BALANCE_WINDOW, balance_background};
pub use entrainment::{Entrainment, EntrainmentSet, entrainment_flows};
pub use exchange::{Exchange, exchange, inflow_particle};
pub use extrapolation::extrapolate_buffers;
pub use imposed::ImposedPressure;
pub use ramps::{LANE_BLEND, LaneRamp, SETPOINT_BLEND};
pub use volume_hold::{VOLUME_INTEGRAL_TIME, VOLUME_RELAXATION, hold_discharge};
pub use zone::{Side, Zone, ZoneKind, frame, open_sides, slot_lanes, slot_span, zones};

/// The open channel's zones (buffers 3 cm long) and open sides, for the tests.
#[cfg(test)]
fn channel() -> (crate::scene::Scene, Vec<Zone>, Vec<Side>) {
    let sc = crate::scene::load("open-channel", &[]).unwrap().scene;
    let z = zones(&sc, 0.03);
    let s = open_sides(&sc);
    (sc, z, s)
}
