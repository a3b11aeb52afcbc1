//! Colour maps from a field value to a display colour, and the flat colours of the
//! non-fluid particles.

use super::viridis::VIRIDIS;
use crate::sph::Kind;

/// The colour of `value` on viridis over `[lo, hi]`: the table entry nearest to the
/// normalised value, clamped at the ends (a NaN maps to the low end).
pub fn viridis(value: f64, lo: f64, hi: f64) -> [u8; 3] {
    VIRIDIS[index(value, lo, hi)]
}

/// The table index of `value` over `[lo, hi]` (0 when the range is empty or the value NaN).
pub fn index(value: f64, lo: f64, hi: f64) -> usize {
    let span = hi - lo;
    if span.is_nan() || span <= 0.0 || !value.is_finite() {
        return 0;
    }
    let f = ((value - lo) / span).clamp(0.0, 1.0);
    (f * 255.0).round() as usize
}

/// Flat colours of the particles that are not coloured by the field.
pub fn kind_colour(kind: Kind) -> Option<[u8; 3]> {
    match kind {
        Kind::Fluid => None,
        Kind::Wall => Some(WALL),
        Kind::Inflow => Some(INFLOW),
        Kind::Outflow => Some(OUTFLOW),
    }
}

/// Walls: mid grey.
pub const WALL: [u8; 3] = [128, 128, 128];
/// Inlet buffers: orange red, outside viridis.
pub const INFLOW: [u8; 3] = [230, 80, 40];
/// Outlet and pressure strips: light pink, outside viridis.
pub const OUTFLOW: [u8; 3] = [230, 160, 200];
/// Fluid the user marked: white, outside viridis and the flat colours, drawn over any field.
pub const MARK: [u8; 3] = [250, 250, 250];
/// The background: near-black, darker than viridis' low end.
pub const BACKGROUND: [u8; 3] = [20, 20, 24];

#[cfg(test)]
mod tests {
    use super::*;

    /// The table is viridis: its published ends and middle, and monotone in lightness
    /// (the sum of the channels grows from dark blue to yellow).
    #[test]
    fn viridis_table() {
        assert_eq!(VIRIDIS[0], [68, 1, 84]);
        assert_eq!(VIRIDIS[128], [33, 145, 140]);
        assert_eq!(VIRIDIS[255], [253, 231, 37]);
        let light = |c: [u8; 3]| 0.2126 * c[0] as f64 + 0.7152 * c[1] as f64 + 0.0722 * c[2] as f64;
        for w in VIRIDIS.windows(2) {
            assert!(light(w[1]) >= light(w[0]) - 0.5, "{:?} then {:?}", w[0], w[1]);
        }
    }

    #[test]
    fn mapping_clamps_and_rounds() {
        assert_eq!(viridis(-1.0, 0.0, 1.0), VIRIDIS[0]);
        assert_eq!(viridis(2.0, 0.0, 1.0), VIRIDIS[255]);
        assert_eq!(viridis(0.5, 0.0, 1.0), VIRIDIS[128]);
        assert_eq!(index(f64::NAN, 0.0, 1.0), 0);
        assert_eq!(index(3.0, 1.0, 1.0), 0);
        assert_eq!(index(0.25, -1.0, 1.0), 159);
    }

    #[test]
    fn flat_colours_are_not_on_the_map() {
        for c in [WALL, INFLOW, OUTFLOW, BACKGROUND] {
            assert!(!VIRIDIS.contains(&c), "{c:?}");
        }
    }
}
