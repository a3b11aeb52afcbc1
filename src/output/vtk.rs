//! VTK XML files for ParaView: one PolyData (`.vtp`) per snapshot and a `.pvd` collection
//! giving each its time, so the series opens at once with a time slider.
//!
//! Arrays are ASCII. VTK's ASCII parser rejects `nan`/`inf`, so non-finite values are
//! written as `±f64::MAX` (NaN as `+f64::MAX`) here; the CSV files keep them exactly.

use std::io::{self, Write};

use crate::sph::snapshot::Snapshot;

/// Writes `x` for VTK: shortest round-trip form, non-finite values clamped to `±f64::MAX`.
fn write_vtk_f64<W: Write>(w: &mut W, x: f64) -> io::Result<()> {
    let x = if x.is_finite() {
        x
    } else if x == f64::NEG_INFINITY {
        -f64::MAX
    } else {
        f64::MAX
    };
    super::write_f64(w, x)
}

/// Writes `s` as VTK XML PolyData: points at (x, y, 0), one vertex cell per point (so
/// ParaView draws them without a Glyph filter), the point arrays `id` (Int64), `kind`
/// (Int32: 0 fluid, 1 wall, 2 inflow, 3 outflow), `velocity` (Float64 x3, w = 0),
/// `pressure`, `density`, `tracer`, `mark` (Float64), and the time as field data `TimeValue`.
pub(super) fn write_vtp<W: Write>(w: &mut W, s: &Snapshot) -> io::Result<()> {
    let n = s.id.len();
    w.write_all(b"<?xml version=\"1.0\"?>\n")?;
    w.write_all(b"<VTKFile type=\"PolyData\" version=\"0.1\" byte_order=\"LittleEndian\">\n<PolyData>\n")?;
    w.write_all(b"<FieldData>\n")?;
    w.write_all(b"<DataArray type=\"Float64\" Name=\"TimeValue\" NumberOfTuples=\"1\" format=\"ascii\">\n")?;
    write_vtk_f64(w, s.t)?;
    w.write_all(b"\n</DataArray>\n</FieldData>\n")?;
    writeln!(
        w,
        "<Piece NumberOfPoints=\"{n}\" NumberOfVerts=\"{n}\" NumberOfLines=\"0\" \
         NumberOfStrips=\"0\" NumberOfPolys=\"0\">"
    )?;

    w.write_all(b"<PointData Scalars=\"pressure\" Vectors=\"velocity\">\n")?;
    open_array(w, "Int64", "id", 1)?;
    for id in &s.id {
        writeln!(w, "{id}")?;
    }
    close_array(w)?;
    open_array(w, "Int32", "kind", 1)?;
    for k in &s.kind {
        writeln!(w, "{}", *k as u8)?;
    }
    close_array(w)?;
    open_array(w, "Float64", "velocity", 3)?;
    for (u, v) in s.u.iter().zip(&s.v) {
        write_vtk_f64(w, *u)?;
        w.write_all(b" ")?;
        write_vtk_f64(w, *v)?;
        w.write_all(b" 0\n")?;
    }
    close_array(w)?;
    for (name, col) in [("pressure", &s.p), ("density", &s.rho), ("tracer", &s.tracer), ("mark", &s.mark)] {
        open_array(w, "Float64", name, 1)?;
        for x in col {
            write_vtk_f64(w, *x)?;
            w.write_all(b"\n")?;
        }
        close_array(w)?;
    }
    w.write_all(b"</PointData>\n")?;

    w.write_all(b"<Points>\n")?;
    open_array(w, "Float64", "Points", 3)?;
    for (x, y) in s.x.iter().zip(&s.y) {
        write_vtk_f64(w, *x)?;
        w.write_all(b" ")?;
        write_vtk_f64(w, *y)?;
        w.write_all(b" 0\n")?;
    }
    close_array(w)?;
    w.write_all(b"</Points>\n")?;

    w.write_all(b"<Verts>\n")?;
    open_array(w, "Int64", "connectivity", 1)?;
    for i in 0..n {
        writeln!(w, "{i}")?;
    }
    close_array(w)?;
    open_array(w, "Int64", "offsets", 1)?;
    for i in 1..=n {
        writeln!(w, "{i}")?;
    }
    close_array(w)?;
    w.write_all(b"</Verts>\n")?;

    w.write_all(b"</Piece>\n</PolyData>\n</VTKFile>\n")
}

fn open_array<W: Write>(w: &mut W, ty: &str, name: &str, components: usize) -> io::Result<()> {
    writeln!(
        w,
        "<DataArray type=\"{ty}\" Name=\"{name}\" NumberOfComponents=\"{components}\" \
         format=\"ascii\">"
    )
}

fn close_array<W: Write>(w: &mut W) -> io::Result<()> {
    w.write_all(b"</DataArray>\n")
}

/// Writes a ParaView collection listing each `(vtp file, t)` (file names relative to the
/// .pvd's folder).
pub(super) fn write_pvd<W: Write>(w: &mut W, entries: &[(String, f64)]) -> io::Result<()> {
    w.write_all(b"<?xml version=\"1.0\"?>\n")?;
    w.write_all(
        b"<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n\
          <Collection>\n",
    )?;
    for (file, t) in entries {
        w.write_all(b"<DataSet timestep=\"")?;
        write_vtk_f64(w, *t)?;
        writeln!(w, "\" group=\"\" part=\"0\" file=\"{file}\"/>")?;
    }
    w.write_all(b"</Collection>\n</VTKFile>\n")
}
