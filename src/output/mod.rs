//! Output files of a run: particle snapshots (CSV for scripts, VTK PolyData for ParaView),
//! a time series of global quantities, and a JSON summary.
//!
//! Layout of an output folder `DIR` (see [`OutputDir`]):
//! - `DIR/series.csv`: one [`SeriesRow`] per line, flushed after each row, so a run killed
//!   midway keeps the rows written so far (columns: `columns::SERIES`).
//! - `DIR/summary.json`: the [`Summary`], pretty JSON.
//! - `DIR/jet.csv` (scenes with a nozzle): one [`JetRow`] per station along the jet's axis and
//!   output interval: centreline velocity, half-widths, trajectory and momentum flux
//!   (columns: `columns::JET`).
//! - `DIR/snapshots/NNNNNN.csv` and `DIR/snapshots/NNNNNN.vtp`: one [`Snapshot`] each,
//!   numbered from `000000` in writing order.
//! - `DIR/snapshots/index.csv` (`file,t`) and `DIR/snapshots/snapshots.pvd` (a ParaView
//!   collection that opens the whole series with its times), both complete after every
//!   snapshot.
//!
//! - `DIR/states/NNNNNN.state` (with `--save-state`): the solver's state at series row
//!   NNNNNN, from which `--restart` continues the run (state.rs).
//!
//! Floats in CSV files are written in Rust's shortest round-trip form, so parsing them gives
//! back the same bits; non-finite values appear as `NaN`, `inf`, `-inf` (which Rust, Python
//! and NumPy parse).

mod columns;
mod csv;
mod state;
mod summary;
mod vtk;

use std::fs::{self, File};
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};

use crate::diagnostics::SeriesRow;
use crate::diagnostics::jet::JetRow;
use crate::sph::snapshot::Snapshot;
use columns::Columns;

pub use csv::{read_snapshot_csv, snapshot_header};
pub use state::{STATE_MAGIC, STATE_VERSION, SavedState, StateRef, read_state, write_state};
pub use summary::Summary;

/// Header line of `snapshots/index.csv`.
pub const INDEX_HEADER: &str = "file,t";

/// An output folder being written by a run. Creating it makes the folders; each method
/// writes one kind of file and leaves it complete (flushed) on return.
///
/// A headless run first [`claim`]s its folder, so it holds no other run's files.
#[derive(Debug)]
pub struct OutputDir {
    dir: PathBuf,
    /// `None` when snapshots are off.
    snapshots: Option<SnapshotSeries>,
    series: Table<SeriesRow>,
    jet: Table<JetRow>,
}

/// A CSV file of rows: created (truncated, header written) by the first append.
#[derive(Debug)]
struct Table<R: 'static> {
    path: PathBuf,
    columns: Columns<R>,
    file: Option<BufWriter<File>>,
}

/// State of the snapshot series: the folder, the open index file and what the .pvd lists.
#[derive(Debug)]
struct SnapshotSeries {
    dir: PathBuf,
    index: BufWriter<File>,
    /// (vtp file name, t) of every snapshot written, for the .pvd collection.
    entries: Vec<(String, f64)>,
}

/// What a run writes into its folder, relative to it: each is a run's output.
fn is_run_output(rel: &Path) -> bool {
    let name = |p: &Path| p.file_name().and_then(|n| n.to_str()).unwrap_or("").to_string();
    match rel.parent().map(|p| p.as_os_str().to_str().unwrap_or("")) {
        Some("") => matches!(name(rel).as_str(), "series.csv" | "summary.json" | "jet.csv"),
        Some("snapshots") => {
            let n = name(rel);
            n == "index.csv" || n == "snapshots.pvd" || numbered(&n, ".csv") || numbered(&n, ".vtp")
        }
        Some("states") => numbered(&name(rel), ".state"),
        _ => false,
    }
}

/// Whether `name` is `NNNNNN` (six digits) then `ext`.
fn numbered(name: &str, ext: &str) -> bool {
    name.strip_suffix(ext).is_some_and(|stem| stem.len() == 6 && stem.bytes().all(|b| b.is_ascii_digit()))
}

/// The number of a `NNNNNN.ext` file name.
fn number_of(name: &str) -> Option<u64> {
    name.get(..6).and_then(|n| n.parse().ok())
}

/// The run outputs already in `dir` (paths relative to it), sorted.
fn run_outputs_in(dir: &Path) -> Vec<PathBuf> {
    let mut found = Vec::new();
    for sub in ["", "snapshots", "states"] {
        let Ok(entries) = fs::read_dir(dir.join(sub)) else { continue };
        for e in entries.flatten() {
            let rel = Path::new(sub).join(e.file_name());
            if e.file_type().is_ok_and(|t| t.is_file()) && is_run_output(&rel) {
                found.push(rel);
            }
        }
    }
    found.sort();
    found
}

/// Makes `dir` ready for a new run: a folder that holds another run's outputs is refused (one
/// line naming it and what it holds), unless `overwrite`, which removes those outputs, and only
/// them (other files stay), so that the folder ends holding one run.
pub fn claim(dir: &Path, overwrite: bool) -> Result<()> {
    let found = run_outputs_in(dir);
    if found.is_empty() {
        return Ok(());
    }
    if !overwrite {
        let first: Vec<String> = found.iter().take(3).map(|p| p.display().to_string()).collect();
        bail!(
            "--out {}: holds another run's outputs ({}{}); add --overwrite to replace them, or choose another folder",
            dir.display(),
            first.join(", "),
            if found.len() > 3 { format!(" and {} more", found.len() - 3) } else { String::new() }
        );
    }
    for rel in &found {
        let path = dir.join(rel);
        fs::remove_file(&path).with_context(|| format!("--overwrite: removing {}", path.display()))?;
    }
    Ok(())
}

impl OutputDir {
    /// Creates `dir` (and parents) and, if `write_snapshots`, `dir/snapshots` with an empty
    /// `index.csv` and `snapshots.pvd`.
    pub fn create(dir: &Path, write_snapshots: bool) -> Result<Self> {
        Self::create_dirs(dir, write_snapshots)
    }

    fn create_dirs(dir: &Path, write_snapshots: bool) -> Result<Self> {
        fs::create_dir_all(dir).with_context(|| format!("creating output folder {}", dir.display()))?;
        let snapshots = if write_snapshots {
            let sdir = dir.join("snapshots");
            fs::create_dir_all(&sdir)
                .with_context(|| format!("creating snapshot folder {}", sdir.display()))?;
            let index_path = sdir.join("index.csv");
            let mut index = File::create(&index_path)
                .map(BufWriter::new)
                .with_context(|| format!("creating {}", index_path.display()))?;
            writeln!(index, "{INDEX_HEADER}")
                .and_then(|()| index.flush())
                .with_context(|| format!("writing {}", index_path.display()))?;
            let series = SnapshotSeries { dir: sdir, index, entries: Vec::new() };
            series.write_pvd()?;
            Some(series)
        } else {
            None
        };
        Ok(Self {
            dir: dir.to_path_buf(),
            snapshots,
            series: Table::new(dir.join("series.csv"), columns::SERIES),
            jet: Table::new(dir.join("jet.csv"), columns::JET),
        })
    }

    /// Opens the folder of a run to continue it from its series row `row` (time `t`): drops
    /// every output written after that row (series and jet rows, snapshots, states), so
    /// that the continued run's outputs follow on as the uninterrupted run's would.
    pub fn resume(dir: &Path, row: u64, t: f64, write_snapshots: bool) -> Result<Self> {
        let keep_lines =
            |path: &Path, keep: &dyn Fn(usize, &str) -> bool| -> Result<Option<BufWriter<File>>> {
                let Ok(text) = fs::read_to_string(path) else { return Ok(None) };
                let kept: Vec<&str> = text
                    .lines()
                    .enumerate()
                    .filter(|(i, l)| *i == 0 || keep(*i - 1, l))
                    .map(|(_, l)| l)
                    .collect();
                write_file(path, |w| kept.iter().try_for_each(|l| writeln!(w, "{l}")))?;
                let f = fs::OpenOptions::new()
                    .append(true)
                    .open(path)
                    .with_context(|| format!("{}", path.display()))?;
                Ok(Some(BufWriter::new(f)))
            };
        let t_of = |line: &str| line.split(',').next().and_then(|v| v.parse::<f64>().ok());
        let mut out = Self::create_dirs(dir, false)?;
        out.series.file = keep_lines(&dir.join("series.csv"), &|i, _| (i as u64) <= row)?;
        out.jet.file = keep_lines(&dir.join("jet.csv"), &|_, l| t_of(l).is_some_and(|tl| tl <= t))?;
        if write_snapshots {
            let sdir = dir.join("snapshots");
            // A restart may write into a new folder.
            fs::create_dir_all(&sdir)
                .with_context(|| format!("creating snapshot folder {}", sdir.display()))?;
            let index = fs::read_to_string(sdir.join("index.csv")).unwrap_or_default();
            let entries: Vec<(String, f64)> = index
                .lines()
                .skip(1)
                .filter_map(|l| {
                    let (file, tl) = l.split_once(',')?;
                    let tl: f64 = tl.parse().ok()?;
                    (tl <= t).then(|| (file.replace(".csv", ".vtp"), tl))
                })
                .collect();
            remove_numbered(&sdir, entries.len() as u64, &[".csv", ".vtp"])?;
            out.snapshots = Some(SnapshotSeries::reopen(sdir, entries)?);
        }
        remove_numbered(&dir.join("states"), row + 1, &[".state"])?;
        Ok(out)
    }

    /// The output folder.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// Whether [`OutputDir::write_snapshot`] writes anything.
    pub fn snapshots_enabled(&self) -> bool {
        self.snapshots.is_some()
    }

    /// Number of snapshots written so far (the number the next one gets).
    pub fn snapshot_count(&self) -> usize {
        self.snapshots.as_ref().map_or(0, |s| s.entries.len())
    }

    /// Writes `snapshots/NNNNNN.csv` and `snapshots/NNNNNN.vtp` for `s`, then appends it to
    /// `index.csv` and rewrites `snapshots.pvd`. A no-op when snapshots are off.
    /// Fails (writing nothing) if the arrays of `s` differ in length.
    pub fn write_snapshot(&mut self, s: &Snapshot) -> Result<()> {
        let Some(series) = self.snapshots.as_mut() else {
            return Ok(());
        };
        check_lengths(s)?;
        let stem = format!("{:06}", series.entries.len());
        let csv_name = format!("{stem}.csv");
        let vtp_name = format!("{stem}.vtp");

        write_file(&series.dir.join(&csv_name), |w| csv::write_snapshot(w, s))?;
        write_file(&series.dir.join(&vtp_name), |w| vtk::write_vtp(w, s))?;

        let index_path = series.dir.join("index.csv");
        (|| {
            write!(series.index, "{csv_name},")?;
            write_f64(&mut series.index, s.t)?;
            writeln!(series.index)?;
            series.index.flush()
        })()
        .with_context(|| format!("writing {}", index_path.display()))?;

        series.entries.push((vtp_name, s.t));
        series.write_pvd()
    }

    /// Appends `r` to `series.csv` (created with its header on the first call), flushed.
    pub fn write_series_row(&mut self, r: &SeriesRow) -> Result<()> {
        self.series.append(std::slice::from_ref(r))
    }

    /// Appends rows to `jet.csv` (created with its header on the first call), flushed.
    pub fn write_jet_rows(&mut self, rows: &[JetRow]) -> Result<()> {
        self.jet.append(rows)
    }

    /// Writes the state at series row `row` as `states/NNNNNN.state`.
    pub fn write_state(&self, row: u64, state: &StateRef) -> Result<()> {
        let sdir = self.dir.join("states");
        fs::create_dir_all(&sdir).with_context(|| format!("creating {}", sdir.display()))?;
        write_state(&sdir.join(format!("{row:06}.state")), state)
    }

    /// Writes `summary.json` (pretty JSON; non-finite floats become `null`). The file is
    /// written aside and renamed, so a reader never sees half of it.
    pub fn write_summary(&self, s: &Summary) -> Result<()> {
        let path = self.dir.join("summary.json");
        write_file_atomic(&path, |w| {
            serde_json::to_writer_pretty(&mut *w, s).map_err(io::Error::other)?;
            writeln!(w)
        })
    }
}

impl<R> Table<R> {
    fn new(path: PathBuf, columns: Columns<R>) -> Self {
        Table { path, columns, file: None }
    }

    /// Appends `rows`, creating the file with its header first if this is the first call.
    fn append(&mut self, rows: &[R]) -> Result<()> {
        let path = &self.path;
        if self.file.is_none() {
            let mut w = File::create(path)
                .map(BufWriter::new)
                .with_context(|| format!("creating {}", path.display()))?;
            writeln!(w, "{}", columns::header(self.columns))
                .with_context(|| format!("writing {}", path.display()))?;
            self.file = Some(w);
        }
        let w = self.file.as_mut().expect("opened above");
        rows.iter()
            .try_for_each(|r| columns::write_row(w, self.columns, r))
            .and_then(|()| w.flush())
            .with_context(|| format!("writing {}", path.display()))
    }
}

/// Removes `dir/NNNNNN.ext` for every NNNNNN >= `from` and each ext.
fn remove_numbered(dir: &Path, from: u64, exts: &[&str]) -> Result<()> {
    let Ok(entries) = fs::read_dir(dir) else { return Ok(()) };
    for e in entries.flatten() {
        let name = e.file_name().to_string_lossy().to_string();
        if exts.iter().any(|x| numbered(&name, x)) && number_of(&name).is_some_and(|n| n >= from) {
            fs::remove_file(e.path()).with_context(|| format!("removing {}", e.path().display()))?;
        }
    }
    Ok(())
}

impl SnapshotSeries {
    /// The series in `dir` holding `entries` (vtp name, t) so far: index.csv and the
    /// collection rewritten to list them, index.csv open to append.
    fn reopen(dir: PathBuf, entries: Vec<(String, f64)>) -> Result<Self> {
        let index_path = dir.join("index.csv");
        write_file(&index_path, |w| {
            writeln!(w, "{INDEX_HEADER}")?;
            for (vtp, t) in &entries {
                write!(w, "{},", vtp.replace(".vtp", ".csv"))?;
                write_f64(w, *t)?;
                writeln!(w)?;
            }
            Ok(())
        })?;
        let index = fs::OpenOptions::new()
            .append(true)
            .open(&index_path)
            .map(BufWriter::new)
            .with_context(|| format!("{}", index_path.display()))?;
        let series = SnapshotSeries { dir, index, entries };
        series.write_pvd()?;
        Ok(series)
    }

    /// Rewrites `snapshots.pvd` (aside, then renamed) listing every snapshot so far.
    fn write_pvd(&self) -> Result<()> {
        write_file_atomic(&self.dir.join("snapshots.pvd"), |w| vtk::write_pvd(w, &self.entries))
    }
}

/// Errors unless every per-particle array of `s` has `s.id.len()` entries.
fn check_lengths(s: &Snapshot) -> Result<()> {
    let n = s.id.len();
    let floats = csv::FLOAT_COLUMNS.iter().map(|c| (c.0, (c.1)(s).len()));
    for (name, len) in std::iter::once(("kind", s.kind.len())).chain(floats) {
        if len != n {
            bail!("snapshot at step {}: {name} has {len} entries, id has {n}", s.step);
        }
    }
    Ok(())
}

/// Creates `path`, fills it through a 1 MiB buffer and flushes, with the path in any error.
fn write_file(path: &Path, fill: impl FnOnce(&mut BufWriter<File>) -> io::Result<()>) -> Result<()> {
    let file = File::create(path).with_context(|| format!("creating {}", path.display()))?;
    let mut w = BufWriter::with_capacity(1 << 20, file);
    fill(&mut w).and_then(|()| w.flush()).with_context(|| format!("writing {}", path.display()))
}

/// Like [`write_file`] but writes `path.tmp` and renames it over `path`, so `path` is
/// always either the old or the new complete file.
fn write_file_atomic(path: &Path, fill: impl FnOnce(&mut BufWriter<File>) -> io::Result<()>) -> Result<()> {
    let mut tmp = path.as_os_str().to_owned();
    tmp.push(".tmp");
    let tmp = PathBuf::from(tmp);
    write_file(&tmp, fill)?;
    fs::rename(&tmp, path).with_context(|| format!("renaming {} to {}", tmp.display(), path.display()))
}

/// Writes `x` in shortest round-trip form: plain decimal for moderate magnitudes, `{:e}`
/// (e.g. `1.5e-7`) for very small or large ones so no value needs hundreds of digits.
/// Non-finite values are written as `NaN`, `inf`, `-inf`.
pub(crate) fn write_f64<W: Write + ?Sized>(w: &mut W, x: f64) -> io::Result<()> {
    let a = x.abs();
    if a == 0.0 || !x.is_finite() || (1e-5..1e16).contains(&a) {
        write!(w, "{x}")
    } else {
        write!(w, "{x:e}")
    }
}

#[cfg(test)]
mod tests;
