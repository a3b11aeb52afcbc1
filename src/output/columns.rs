//! The columns of `series.csv` and `jet.csv`: one list of (name, value) a file, which gives
//! both its header and every row.

use std::io::{self, Write};

use super::write_f64;
use crate::diagnostics::SeriesRow;
use crate::diagnostics::jet::JetRow;

/// A value in a CSV row: a float (shortest round-trip form, see [`write_f64`]) or a count.
#[derive(Debug, Clone, Copy)]
pub(crate) enum Cell {
    Float(f64),
    Count(u64),
}

/// A file's columns in order: (header name, the row's value).
pub(crate) type Columns<R> = &'static [(&'static str, fn(&R) -> Cell)];

/// `series.csv`.
pub(crate) const SERIES: Columns<SeriesRow> = &[
    ("t", |r| Cell::Float(r.t)),
    ("dt", |r| Cell::Float(r.dt)),
    ("steps", |r| Cell::Count(r.steps)),
    ("n_fluid", |r| Cell::Count(r.n_fluid as u64)),
    ("kinetic_energy", |r| Cell::Float(r.kinetic_energy)),
    ("mass_in", |r| Cell::Float(r.mass_in)),
    ("mass_out", |r| Cell::Float(r.mass_out)),
    ("max_abs_density_error", |r| Cell::Float(r.max_abs_density_error)),
    ("mass_total", |r| Cell::Float(r.mass_total)),
    ("c0", |r| Cell::Float(r.c0)),
    ("max_speed", |r| Cell::Float(r.max_speed)),
    ("created", |r| Cell::Count(r.created)),
    ("deleted", |r| Cell::Count(r.deleted)),
    ("mass_jet", |r| Cell::Float(r.mass_jet)),
    ("jet_velocity", |r| Cell::Float(r.jet_velocity)),
    ("jet_position", |r| Cell::Float(r.jet_position)),
    ("wall_contacts", |r| Cell::Count(r.wall_contacts)),
];

/// `jet.csv`.
pub(crate) const JET: Columns<JetRow> = &[
    ("t", |r| Cell::Float(r.t)),
    ("s", |r| Cell::Float(r.section.s)),
    ("u_max", |r| Cell::Float(r.section.u_max)),
    ("half_width", |r| Cell::Float(r.section.half_width)),
    ("tracer_half_width", |r| Cell::Float(r.section.tracer_half_width)),
    ("y_max", |r| Cell::Float(r.section.y_max)),
    ("tracer_centroid", |r| Cell::Float(r.section.tracer_centroid)),
    ("momentum_flux", |r| Cell::Float(r.momentum_flux)),
    ("volume_flux", |r| Cell::Float(r.section.volume_flux)),
    ("bickley_volume_flux", |r| Cell::Float(r.bickley_volume_flux)),
    ("entrainment_velocity", |r| Cell::Float(r.entrainment_velocity)),
    ("jet_velocity", |r| Cell::Float(r.jet_velocity)),
    ("jet_position", |r| Cell::Float(r.jet_position)),
];

/// The header line of a file with `columns` (without the newline).
pub(crate) fn header<R>(columns: Columns<R>) -> String {
    columns.iter().map(|c| c.0).collect::<Vec<_>>().join(",")
}

/// Writes `r` as one line of a file with `columns`.
pub(crate) fn write_row<R, W: Write + ?Sized>(w: &mut W, columns: Columns<R>, r: &R) -> io::Result<()> {
    for (k, (_, get)) in columns.iter().enumerate() {
        if k > 0 {
            w.write_all(b",")?;
        }
        match get(r) {
            Cell::Float(x) => write_f64(w, x)?,
            Cell::Count(n) => write!(w, "{n}")?,
        }
    }
    w.write_all(b"\n")
}
