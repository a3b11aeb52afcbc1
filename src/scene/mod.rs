//! Scenes: what to simulate, read from a TOML file or a built-in, with `--set` overrides.
//!
//! [`load`] is the one entry point: it finds the text (built-in name or file path), parses it
//! into a TOML table, applies `KEY=VALUE` overrides to the table, deserialises it into a
//! [`Scene`] (unknown keys, wrong types and unknown variants are errors naming the dotted field)
//! and [`validate`](fn@validate)s it. Every failure is one [`SceneError`] whose Display is one line.

mod builtin;
mod derived;
mod error;
mod overrides;
pub mod schema;
mod validate;

pub use builtin::{BUILTIN, DEFAULT_CASE, builtin_list, builtin_names, builtin_text};
pub use derived::{JetLimits, SoundSpeedRule};
pub use error::SceneError;
pub use overrides::Override;
pub use schema::*;
pub use validate::{
    H_OVER_DX, MAX_PARTICLES, MIN_SLOT_LANES, layers_needed, min_periodic_length, nm, validate, warnings,
};

/// A scene ready to run, with where it came from and the text that defines it.
#[derive(Debug, Clone, PartialEq)]
pub struct Loaded {
    pub scene: Scene,
    /// The file path, or `built-in scene NAME`.
    pub origin: String,
    /// The final TOML text: the original text (comments kept) when there are no overrides,
    /// otherwise the table with the overrides applied, re-serialised. It parses back to `scene`.
    pub toml: String,
}

/// Whether `case` names a file rather than a built-in scene.
pub fn is_path(case: &str) -> bool {
    case.contains('/') || case.contains('\\') || case.ends_with(".toml")
}

/// Loads `case`, a built-in name or a path to a `.toml` file (anything containing '/' or ending
/// in `.toml`), applies `overrides` (`KEY=VALUE`, as given to `--set`) and validates the result.
pub fn load(case: &str, overrides: &[String]) -> Result<Loaded, SceneError> {
    if is_path(case) {
        let text = std::fs::read_to_string(case)
            .map_err(|e| SceneError::new(case, "", format!("cannot read the scene file: {e}")))?;
        parse(&text, case, overrides)
    } else if let Some(text) = builtin::builtin_text(case) {
        parse(text, &format!("built-in scene {case}"), overrides)
    } else {
        Err(SceneError::new(
            case,
            "",
            format!(
                "no such built-in scene; the built-in scenes are {} (a scene file's path must \
                 contain '/' or end in .toml)",
                builtin_names()
            ),
        ))
    }
}

/// Parses scene text; `origin` names it in errors and in [`Loaded::origin`].
pub fn parse(text: &str, origin: &str, overrides: &[String]) -> Result<Loaded, SceneError> {
    let mut table: toml::Table =
        text.parse().map_err(|e| SceneError::new(origin, "", syntax_message(text, &e)))?;
    let mut applied = Vec::with_capacity(overrides.len());
    for arg in overrides {
        let o = Override::parse(arg).map_err(|m| SceneError::new(origin, "", m))?;
        o.apply(&mut table).map_err(|m| SceneError::new(origin, o.key.clone(), m))?;
        applied.push(o);
    }
    let blame = |field: &str, message: String| match applied.iter().rev().find(|o| o.touches(field)) {
        Some(o) => SceneError::new(origin, field, format!("{message} (from --set {})", o.arg)),
        None => SceneError::new(origin, field, message),
    };

    let scene: Scene = serde_path_to_error::deserialize(table.clone()).map_err(|e| {
        let path = e.path().to_string();
        let field = if path == "." { String::new() } else { path };
        let message = first_line(e.inner().message());
        // toml's wording when an array is longer than the fixed-size one it fills.
        let message = message.replace(", expected fewer elements in array", ": too many elements");
        blame(&field, message)
    })?;
    validate(&scene).map_err(|(field, message)| blame(&field, message))?;

    let toml = if overrides.is_empty() {
        text.to_string()
    } else {
        toml::to_string(&table)
            .map_err(|e| SceneError::new(origin, "", format!("cannot re-serialise: {e}")))?
    };
    Ok(Loaded { scene, origin: origin.to_string(), toml })
}

/// `line L, column C: message` (1-based; the column counts characters) of a TOML syntax error.
fn syntax_message(text: &str, e: &toml::de::Error) -> String {
    let message = first_line(e.message());
    let Some(span) = e.span() else {
        return format!("invalid TOML: {message}");
    };
    let mut at = span.start.min(text.len());
    while !text.is_char_boundary(at) {
        at -= 1;
    }
    let before = &text[..at];
    let line = before.matches('\n').count() + 1;
    let column = before.rsplit('\n').next().unwrap_or("").chars().count() + 1;
    format!("line {line}, column {column}: {message}")
}

fn first_line(s: &str) -> String {
    s.lines().map(str::trim).find(|l| !l.is_empty()).unwrap_or("").to_string()
}

#[cfg(test)]
mod tests;
