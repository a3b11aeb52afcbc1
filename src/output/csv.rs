//! Snapshot CSV files (one row per particle), and their reader so tests and diagnostics can
//! load what a run wrote.

use std::fs;
use std::io::{self, Write};
use std::path::Path;

use anyhow::{Context, Result, anyhow, bail};

use super::{INDEX_HEADER, write_f64};
use crate::sph::snapshot::{Kind, Snapshot};

/// A snapshot file's float columns, after `id,kind`: (name, the array, to fill it).
type FloatColumn = (&'static str, fn(&Snapshot) -> &Vec<f64>, fn(&mut Snapshot) -> &mut Vec<f64>);

pub(super) const FLOAT_COLUMNS: [FloatColumn; 8] = [
    ("x", |s| &s.x, |s| &mut s.x),
    ("y", |s| &s.y, |s| &mut s.y),
    ("u", |s| &s.u, |s| &mut s.u),
    ("v", |s| &s.v, |s| &mut s.v),
    ("p", |s| &s.p, |s| &mut s.p),
    ("rho", |s| &s.rho, |s| &mut s.rho),
    ("tracer", |s| &s.tracer, |s| &mut s.tracer),
    ("mark", |s| &s.mark, |s| &mut s.mark),
];

/// The header line of every snapshot CSV file: `id,kind,` and the float columns.
pub fn snapshot_header() -> String {
    let floats: Vec<&str> = FLOAT_COLUMNS.iter().map(|c| c.0).collect();
    format!("id,kind,{}", floats.join(","))
}

/// Writes the header and one row per particle of `s` (lengths already checked).
pub(super) fn write_snapshot<W: Write>(w: &mut W, s: &Snapshot) -> io::Result<()> {
    writeln!(w, "{}", snapshot_header())?;
    let cols: Vec<&Vec<f64>> = FLOAT_COLUMNS.iter().map(|c| (c.1)(s)).collect();
    for i in 0..s.id.len() {
        write!(w, "{},{}", s.id[i], s.kind[i].name())?;
        for col in &cols {
            w.write_all(b",")?;
            write_f64(w, col[i])?;
        }
        w.write_all(b"\n")?;
    }
    Ok(())
}

/// Reads a snapshot CSV written by [`super::OutputDir::write_snapshot`].
///
/// The CSV holds no time or step: `t` is looked up in the `index.csv` beside the file
/// (0 if absent or not listed there) and `step` is 0. Errors name the file and line
/// (wrong header, wrong field count, unparsable number, unknown kind).
pub fn read_snapshot_csv(path: &Path) -> Result<Snapshot> {
    let text = fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    let mut lines = text.lines();
    let header = lines.next().unwrap_or("");
    let expected = snapshot_header();
    if header != expected {
        bail!("{}: header is {header:?}, expected {expected:?}", path.display());
    }
    let mut s = Snapshot { t: index_time(path).unwrap_or(0.0), ..Snapshot::default() };
    for (i, line) in lines.enumerate() {
        if line.is_empty() {
            continue;
        }
        parse_row(line, &mut s).with_context(|| format!("{}: line {}", path.display(), i + 2))?;
    }
    Ok(s)
}

/// Parses one particle row onto the arrays of `s`.
fn parse_row(line: &str, s: &mut Snapshot) -> Result<()> {
    let f: Vec<&str> = line.split(',').collect();
    let n = 2 + FLOAT_COLUMNS.len();
    if f.len() != n {
        bail!("{} fields, expected {n}", f.len());
    }
    let id = f[0].parse::<u64>().map_err(|e| anyhow!("id {:?}: {e}", f[0]))?;
    let kind = parse_kind(f[1]).ok_or_else(|| anyhow!("unknown kind {:?}", f[1]))?;
    let mut v = [0.0; FLOAT_COLUMNS.len()];
    for (k, slot) in v.iter_mut().enumerate() {
        let field = f[k + 2];
        *slot = field.parse::<f64>().map_err(|e| anyhow!("column {}: {field:?}: {e}", k + 3))?;
    }
    s.id.push(id);
    s.kind.push(kind);
    for (c, x) in FLOAT_COLUMNS.iter().zip(v) {
        (c.2)(s).push(x);
    }
    Ok(())
}

/// The [`Kind`] whose [`Kind::name`] is `name`.
fn parse_kind(name: &str) -> Option<Kind> {
    [Kind::Fluid, Kind::Wall, Kind::Inflow, Kind::Outflow].into_iter().find(|k| k.name() == name)
}

/// The time listed for `path`'s file name in the `index.csv` of its folder, if any.
fn index_time(path: &Path) -> Option<f64> {
    let name = path.file_name()?.to_str()?;
    let text = fs::read_to_string(path.with_file_name("index.csv")).ok()?;
    let mut lines = text.lines();
    if lines.next()? != INDEX_HEADER {
        return None;
    }
    lines.filter_map(|l| l.split_once(',')).find(|(file, _)| *file == name).and_then(|(_, t)| t.parse().ok())
}
