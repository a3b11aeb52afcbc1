//! Open boundaries: inflow, outflow and pressure zones of buffer particles (after Federico et
//! al. 2012). A zone lies on an open side of the domain, over a segment `span` of it, and
//! reaches one buffer length L (at least the kernel support) outside; in its frame s is the
//! distance from the side line into the domain and tau the coordinate along the side. Buffer
//! particles take part in the fluid's sums but are not integrated by its equations; what they
//! impose and when they turn fluid is in [`exchange()`].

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
