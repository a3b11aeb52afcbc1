//! A sweep's table (`study.csv`, `sweep.csv`): one row per run. The columns before `status` are the run's settings (its
//! identity: a rerun skips a planned run whose settings match a row's exactly); `status` and
//! the columns after it are what was measured. Rows are appended and flushed as runs finish,
//! so a study stopped midway keeps every finished row.

use std::collections::HashMap;
use std::fs::{File, OpenOptions};
use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};

/// A row by column name.
pub type Row = HashMap<String, String>;

/// The column that separates settings (before) from measurements (from it on).
pub const STATUS: &str = "status";

/// The rows of an existing `study.csv` with its setting and measurement columns; empty when
/// there is no file.
pub fn read(path: &Path) -> Result<(Vec<String>, Vec<String>, Vec<Row>)> {
    if !path.exists() {
        return Ok((vec![], vec![], vec![]));
    }
    let mut rd = csv::Reader::from_path(path).with_context(|| format!("{}", path.display()))?;
    let header: Vec<String> = rd.headers()?.iter().map(str::to_string).collect();
    let Some(at) = header.iter().position(|c| c == STATUS) else {
        bail!(
            "{}: not a sweep's table (no `{STATUS}` column); move it away or pick another --out",
            path.display()
        );
    };
    let mut rows = Vec::new();
    for rec in rd.records() {
        let rec = rec.with_context(|| format!("{}", path.display()))?;
        rows.push(header.iter().cloned().zip(rec.iter().map(str::to_string)).collect());
    }
    Ok((header[..at].to_vec(), header[at..].to_vec(), rows))
}

/// Whether `row` has exactly the settings `settings` (all of its setting columns `columns`
/// agree; a column missing on either side counts as empty, the scene's own value).
pub fn same_settings(row: &Row, columns: &[String], settings: &[(String, String)]) -> bool {
    let want: HashMap<&str, &str> = settings.iter().map(|(k, v)| (k.as_str(), v.as_str())).collect();
    let keys = columns.iter().map(String::as_str).chain(want.keys().copied());
    keys.into_iter().all(|k| {
        let have = row.get(k).map_or("", String::as_str);
        have == want.get(k).copied().unwrap_or("")
    })
}

/// Columns of `a` then those of `b` not in `a`.
pub fn union(a: &[String], b: &[String]) -> Vec<String> {
    let mut out = a.to_vec();
    out.extend(b.iter().filter(|c| !a.contains(c)).cloned());
    out
}

/// An open `study.csv`, rewritten with its kept rows and appended to run by run.
pub struct Table {
    path: PathBuf,
    header: Vec<String>,
    writer: csv::Writer<File>,
}

impl Table {
    /// Writes `header` and `rows` to `path` (through a temporary file, so an interrupted
    /// rewrite never loses the old rows), then keeps it open for appending.
    pub fn create(path: &Path, header: Vec<String>, rows: &[Row]) -> Result<Table> {
        let tmp = path.with_extension("csv.tmp");
        {
            let mut w = csv::Writer::from_path(&tmp).with_context(|| format!("{}", tmp.display()))?;
            w.write_record(&header)?;
            for r in rows {
                w.write_record(header.iter().map(|c| r.get(c).map_or("", String::as_str)))?;
            }
            w.flush()?;
        }
        std::fs::rename(&tmp, path).with_context(|| format!("{}", path.display()))?;
        let file =
            OpenOptions::new().append(true).open(path).with_context(|| format!("{}", path.display()))?;
        Ok(Table { path: path.to_path_buf(), header, writer: csv::Writer::from_writer(file) })
    }

    /// The columns.
    pub fn header(&self) -> &[String] {
        &self.header
    }

    /// Appends one row (columns it lacks are left empty) and flushes it to disk.
    pub fn append(&mut self, row: &Row) -> Result<()> {
        let rec: Vec<&str> = self.header.iter().map(|c| row.get(c).map_or("", String::as_str)).collect();
        self.writer.write_record(&rec).with_context(|| format!("{}", self.path.display()))?;
        self.writer.flush().with_context(|| format!("{}", self.path.display()))?;
        Ok(())
    }
}

/// A sweep's table opened to resume it: the rows kept from an earlier attempt (all but
/// `failed` ones, which are tried again; unstable runs are results and are kept), which
/// planned runs are still to run, and the table rewritten with the kept rows, open to append.
pub struct Resumed {
    pub table: Table,
    /// Per planned run, its row once known.
    pub rows: Vec<Option<Row>>,
    /// Planned runs without a row.
    pub pending: Vec<usize>,
}

impl Resumed {
    /// Appends planned run i's row to the table (flushed) and keeps it.
    pub fn record(&mut self, i: usize, row: Row) -> Result<()> {
        self.table.append(&row)?;
        self.rows[i] = Some(row);
        Ok(())
    }
}

/// Opens the table at `path` for runs with `settings` columns and `measured` columns: a
/// planned run is done where a kept row has exactly its settings.
pub fn resume(
    path: &Path,
    runs: &[crate::sweep::plan::PlannedRun],
    settings: &[String],
    measured: &[String],
) -> Result<Resumed> {
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).with_context(|| format!("--out {}", dir.display()))?;
    }
    let (old_settings, old_measured, mut old_rows) = read(path)?;
    old_rows.retain(|r| r.get(STATUS).map(String::as_str) != Some("failed"));
    let header = [union(&old_settings, settings), union(measured, &old_measured)].concat();
    let rows: Vec<Option<Row>> = runs
        .iter()
        .map(|r| old_rows.iter().find(|row| same_settings(row, &old_settings, &r.settings)).cloned())
        .collect();
    let pending = (0..runs.len()).filter(|&i| rows[i].is_none()).collect();
    let table = Table::create(path, header, &old_rows)?;
    Ok(Resumed { table, rows, pending })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn s(v: &[&str]) -> Vec<String> {
        v.iter().map(|s| s.to_string()).collect()
    }

    #[test]
    fn rows_round_trip_and_match_by_settings() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("study.csv");
        let header = s(&["scene", "dx", "fluid.gravity", "status", "error"]);
        let row: Row = [("scene", "a"), ("dx", "0.01"), ("fluid.gravity", "[0.0, -9.81]"), ("status", "ok")]
            .iter()
            .map(|(k, v)| (k.to_string(), v.to_string()))
            .collect();
        let mut t = Table::create(&path, header, &[]).unwrap();
        t.append(&row).unwrap();
        drop(t);
        let (settings, measured, rows) = read(&path).unwrap();
        assert_eq!(settings, s(&["scene", "dx", "fluid.gravity"]));
        assert_eq!(measured, s(&["status", "error"]));
        assert_eq!(rows[0]["fluid.gravity"], "[0.0, -9.81]");
        let want = |g: &str| {
            vec![
                ("scene".into(), "a".into()),
                ("dx".into(), "0.01".into()),
                ("fluid.gravity".into(), g.into()),
            ]
        };
        assert!(same_settings(&rows[0], &settings, &want("[0.0, -9.81]")));
        assert!(!same_settings(&rows[0], &settings, &want("[0.0, -4.9]")));
        // A setting the row lacks must be empty in the run; one the run lacks, empty in the row.
        let mut more = want("[0.0, -9.81]");
        more.push(("fluid.alpha".into(), "0.1".into()));
        assert!(!same_settings(&rows[0], &settings, &more));
        assert!(!same_settings(&rows[0], &settings, &want("[0.0, -9.81]")[..2]));
    }
}
