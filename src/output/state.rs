//! Saved solver states (`--save-state`, `--restart`): the whole solver (particles with every
//! field, the open boundaries' buffers, lanes, ramps and volume hold, the time, the step size,
//! the mass books, the neighbour lists), the scene it came from and the run's output clock, so
//! that a restored run steps on bit for bit as the saved one would have.
//!
//! File layout (little-endian):
//! ```text
//! bytes 0-7    magic "JETSPHst"
//! bytes 8-11   format version (u32), STATE_VERSION
//! bytes 12-19  payload length in bytes (u64)
//! bytes 20-23  CRC-32 (IEEE) of the payload (u32)
//! bytes 24-    payload: SavedState in postcard's serde encoding
//! ```
//! A file is refused whole (one line naming it and what is wrong) when its magic, version,
//! length or checksum do not match, before anything is decoded.

use std::path::Path;

use anyhow::{Context, Result, bail};
use serde::{Deserialize, Serialize};

use crate::sph::Solver;

/// The first bytes of a state file.
pub const STATE_MAGIC: &[u8; 8] = b"JETSPHst";
/// The layout version this build writes and reads. Raise it with any change to the fields
/// of the solver or of what it holds (the test `layout_is_that_of_this_version` fails then).
pub const STATE_VERSION: u32 = 4;
const HEADER: usize = 24;

/// A run's state at one of its output times.
#[derive(Serialize, Deserialize)]
pub struct SavedState {
    /// The scene the run came from, as TOML (it parses back to the scene).
    pub scene_toml: String,
    /// The index of the series row this state is (0: the start).
    pub row: u64,
    /// The run's next output index (its clock, see `run::output_time`).
    pub next_output: u64,
    /// The fluid mass at t = 0 (kg/m), for the summary's mass books.
    pub mass_initial: f64,
    pub solver: Solver,
}

/// [`SavedState`] by reference, for writing (the same encoding).
#[derive(Serialize)]
pub struct StateRef<'a> {
    pub scene_toml: &'a str,
    pub row: u64,
    pub next_output: u64,
    pub mass_initial: f64,
    pub solver: &'a Solver,
}

/// Writes `state` to `path` (aside, then renamed: a reader never sees half a file).
pub fn write_state(path: &Path, state: &StateRef) -> Result<()> {
    let payload = postcard::to_stdvec(state).context("encoding the solver state")?;
    let mut bytes = Vec::with_capacity(HEADER + payload.len());
    bytes.extend_from_slice(STATE_MAGIC);
    bytes.extend_from_slice(&STATE_VERSION.to_le_bytes());
    bytes.extend_from_slice(&(payload.len() as u64).to_le_bytes());
    bytes.extend_from_slice(&crc32fast::hash(&payload).to_le_bytes());
    bytes.extend_from_slice(&payload);
    let tmp = path.with_extension("state.tmp");
    std::fs::write(&tmp, &bytes).with_context(|| format!("writing {}", tmp.display()))?;
    std::fs::rename(&tmp, path).with_context(|| format!("writing {}", path.display()))
}

/// Reads a state file, refusing a foreign, truncated, corrupted or other-version one.
pub fn read_state(path: &Path) -> Result<SavedState> {
    let name = path.display();
    let bytes = std::fs::read(path).with_context(|| format!("{name}: cannot read the state file"))?;
    decode(&bytes).map_err(|e| anyhow::anyhow!("{name}: {e}"))
}

fn decode(bytes: &[u8]) -> Result<SavedState> {
    if bytes.len() < HEADER || &bytes[..8] != STATE_MAGIC {
        bail!("not a jetsph state file (no JETSPHst header)");
    }
    let word = |at: usize| u32::from_le_bytes(bytes[at..at + 4].try_into().expect("4 bytes"));
    let version = word(8);
    if version != STATE_VERSION {
        bail!("state format version {version}; this jetsph reads version {STATE_VERSION}");
    }
    let len = u64::from_le_bytes(bytes[12..20].try_into().expect("8 bytes"));
    let have = (bytes.len() - HEADER) as u64;
    if have != len {
        bail!("truncated or padded: {have} bytes of payload, the header says {len}");
    }
    let payload = &bytes[HEADER..];
    if crc32fast::hash(payload) != word(20) {
        bail!("checksum mismatch: the file is corrupted");
    }
    postcard::from_bytes(payload).map_err(|e| anyhow::anyhow!("cannot decode the state: {e}"))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn state() -> SavedState {
        let scene = crate::scene::load("hydrostatic", &["time.t_end=0.01".to_string()]).unwrap();
        let solver = Solver::new(&scene.scene);
        SavedState { scene_toml: scene.toml, row: 0, next_output: 1, mass_initial: 1.0, solver }
    }

    /// The field paths of a solver with every part (zones, a nozzle, lists), as serde names
    /// them, array entries merged.
    fn field_paths(v: &serde_json::Value, at: &str, out: &mut std::collections::BTreeSet<String>) {
        match v {
            serde_json::Value::Object(m) => {
                for (k, x) in m {
                    let p = format!("{at}.{k}");
                    out.insert(p.clone());
                    field_paths(x, &p, out);
                }
            }
            serde_json::Value::Array(a) => a.iter().for_each(|x| field_paths(x, &format!("{at}[]"), out)),
            _ => {}
        }
    }

    /// The solver's fields are those this STATE_VERSION was written for: a field added,
    /// removed or renamed changes the fingerprint, and states of the old layout would be
    /// misread, so STATE_VERSION must be raised with it (and the fingerprint updated).
    #[test]
    fn layout_is_that_of_this_version() {
        let set =
            ["domain.x=[-0.1,0.1]".to_string(), "fluid.blocks=[{x=[-0.1,0.1],y=[0.0,0.2]}]".to_string()];
        let scene = crate::scene::load("tank-bottom-jet", &set).unwrap().scene;
        let solver = Solver::new(&scene);
        let mut paths = std::collections::BTreeSet::new();
        field_paths(&serde_json::to_value(&solver).unwrap(), "", &mut paths);
        let text: String = paths.iter().map(|p| format!("{p}\n")).collect();
        let fingerprint = text
            .bytes()
            .fold(0xcbf2_9ce4_8422_2325u64, |h, b| (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3));
        assert_eq!(
            (STATE_VERSION, fingerprint),
            (4, 0x03c9_08c8_d25f_1b96),
            "the solver's fields changed: raise STATE_VERSION and set the fingerprint here to {fingerprint:#x}"
        );
    }

    /// Round trip; then each kind of damage is named and nothing is decoded.
    #[test]
    fn damaged_state_files_are_refused_by_name() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("a.state");
        let s = state();
        let r = StateRef {
            scene_toml: &s.scene_toml,
            row: 0,
            next_output: 1,
            mass_initial: 1.0,
            solver: &s.solver,
        };
        write_state(&path, &r).unwrap();
        let back = read_state(&path).unwrap();
        assert_eq!(back.solver.parts.x, state().solver.parts.x);
        // Marks are part of the state.
        let mut marked = state();
        let n = marked.solver.mark_fluid_in([0.0, 0.1], [0.0, 0.1]);
        assert!(n > 0);
        write_state(&path, &StateRef { solver: &marked.solver, ..r }).unwrap();
        assert_eq!(read_state(&path).unwrap().solver.marked(), n);
        let good = std::fs::read(&path).unwrap();
        let bad = |bytes: &[u8], want: &str| {
            std::fs::write(&path, bytes).unwrap();
            let e = read_state(&path).err().expect("refused").to_string();
            assert!(e.starts_with(&path.display().to_string()) && e.contains(want), "{e}");
        };
        bad(&good[..good.len() - 10], "truncated");
        let mut flipped = good.clone();
        flipped[HEADER + 100] ^= 1;
        bad(&flipped, "checksum mismatch");
        let mut version = good.clone();
        version[8] = 9;
        bad(&version, "version 9");
        bad(b"# a scene file\nname = 'x'\n", "not a jetsph state file");
    }
}
