//! `--restart FILE`: a saved state (output::state) and the scene it continues, with the
//! changes a restart may make. Scene fields that leave the particle set as it is may change:
//! the jet's velocity and position (applied to the solver as a slider would, blended in over
//! the jet's ramp), `time.t_end` and the `output.*` settings; any other change is refused,
//! naming the field, since the saved particles, buffers and walls embody it.

use std::path::{Path, PathBuf};

use crate::output::{SavedState, read_state};
use crate::run::output_time;
use crate::scene::{self, Scene};

/// The fields (dotted keys, or prefixes ending in `.`) a restart may change.
pub const CHANGEABLE: &[&str] = &["jet.velocity", "jet.position", "time.t_end", "output."];

/// A state ready to continue.
pub struct Restart {
    pub scene: Scene,
    pub state: SavedState,
    /// One line per field changed from the saved scene: `KEY: OLD -> NEW`.
    pub changes: Vec<String>,
    /// The run folder the state was saved in (`DIR` of `DIR/states/NNNNNN.state`).
    pub home: Option<PathBuf>,
}

/// Reads `file` and applies `overrides` (as `--set`) to its scene; refuses changes outside
/// [`CHANGEABLE`] in one line naming the file and the field.
pub fn prepare(file: &Path, overrides: &[String]) -> Result<Restart, String> {
    let mut state = read_state(file).map_err(|e| format!("{e:#}"))?;
    let origin = format!("the scene of state {}", file.display());
    let saved = scene::parse(&state.scene_toml, &origin, &[]).map_err(|e| e.to_string())?.scene;
    let scene = scene::parse(&state.scene_toml, &origin, overrides).map_err(|e| e.to_string())?.scene;
    let changes = changed_fields(&saved, &scene)?;
    for (key, _, _) in &changes {
        if !CHANGEABLE.iter().any(|c| key == c || (c.ends_with('.') && key.starts_with(c))) {
            return Err(format!(
                "{}: {key}: a restart keeps the saved particles, so it may change only jet.velocity, \
                 jet.position, time.t_end and output.* (start a new run to change {key})",
                file.display()
            ));
        }
    }
    let solver = &mut state.solver;
    if let (Some(a), Some(b)) = (&saved.jet, &scene.jet) {
        if a.velocity != b.velocity {
            solver
                .set_jet_velocity(b.velocity)
                .map_err(|e| format!("{}: jet.velocity: {e}", file.display()))?;
        }
        if a.position != b.position {
            solver
                .set_jet_position(b.position)
                .map_err(|e| format!("{}: jet.position: {e}", file.display()))?;
        }
    }
    if crate::run::output_interval(&saved) != crate::run::output_interval(&scene) {
        // The clock's next output is the first of the new interval past the state's time.
        let every = crate::run::output_interval(&scene);
        let t = state.solver.time();
        state.next_output = (1..).find(|&k| output_time(k, every, scene.time.t_end) > t + 1e-12).unwrap_or(1);
    }
    let home = file.parent().filter(|d| d.file_name().is_some_and(|n| n == "states")).and_then(Path::parent);
    let changes = changes.into_iter().map(|(k, a, b)| format!("{k}: {a} -> {b}")).collect();
    Ok(Restart { scene, state, changes, home: home.map(Path::to_path_buf) })
}

/// The dotted keys whose values differ between two scenes, with both values as TOML.
fn changed_fields(a: &Scene, b: &Scene) -> Result<Vec<(String, String, String)>, String> {
    let table = |s: &Scene| toml::Table::try_from(s).map_err(|e| format!("cannot compare the scenes: {e}"));
    let (ta, tb) = (table(a)?, table(b)?);
    let mut out = Vec::new();
    diff("", &toml::Value::Table(ta), &toml::Value::Table(tb), &mut out);
    Ok(out)
}

fn diff(prefix: &str, a: &toml::Value, b: &toml::Value, out: &mut Vec<(String, String, String)>) {
    match (a, b) {
        (toml::Value::Table(ta), toml::Value::Table(tb)) => {
            let mut keys: Vec<&String> =
                ta.keys().chain(tb.keys().filter(|k| !ta.contains_key(*k))).collect();
            keys.sort();
            for k in keys {
                let key = if prefix.is_empty() { k.clone() } else { format!("{prefix}.{k}") };
                let none = toml::Value::String("(none)".into());
                diff(&key, ta.get(k).unwrap_or(&none), tb.get(k).unwrap_or(&none), out);
            }
        }
        _ if a != b => out.push((prefix.to_string(), a.to_string(), b.to_string())),
        _ => {}
    }
}
