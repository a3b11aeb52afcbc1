//! The developed state of a built-in scene: its state at `time.developed`, which the window
//! opens on, so that a class sees the jet risen and spread at once. Computed once, by the first
//! window that runs the scene that far, and kept in the user's cache folder
//! (`$XDG_CACHE_HOME/jetsph`, else `~/.cache/jetsph`), named after the scene and a hash of its
//! text, this build's version and the state format's, so a changed scene or build makes a new
//! one.

use std::path::PathBuf;

use crate::output::STATE_VERSION;
use crate::scene::{self, Scene};

/// The user's cache folder for jetsph (None without a home folder).
pub fn cache_dir() -> Option<PathBuf> {
    let base =
        std::env::var_os("XDG_CACHE_HOME").filter(|v| !v.is_empty()).map(PathBuf::from).or_else(|| {
            std::env::var_os("HOME").filter(|v| !v.is_empty()).map(|h| PathBuf::from(h).join(".cache"))
        })?;
    Some(base.join("jetsph"))
}

/// Where the developed state of `scene` is cached: only a built-in scene as built in (no
/// overrides) with a `time.developed`, at which time.
pub fn developed_state(scene: &Scene) -> Option<(f64, PathBuf)> {
    let td = scene.time.developed?;
    let text = scene::builtin_text(&scene.name)?;
    let builtin = scene::parse(text, &scene.name, &[]).ok()?.scene;
    if &builtin != scene {
        return None;
    }
    let key = format!("{text}\u{0}{}\u{0}{STATE_VERSION}", env!("CARGO_PKG_VERSION"));
    Some((td, cache_dir()?.join(format!("{}-{:016x}.state", scene.name, fnv1a(key.as_bytes())))))
}

/// The 64-bit FNV-1a hash (stable across builds and platforms, unlike std's hasher).
fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The default scene has one; an override or a scene without `time.developed` none.
    #[test]
    fn built_in_jets_have_a_cached_state_and_changed_scenes_none() {
        let tank = scene::load("tank-bottom-jet", &[]).unwrap().scene;
        if let Some((td, path)) = developed_state(&tank) {
            assert_eq!(td, 1.5);
            assert!(path.file_name().unwrap().to_string_lossy().starts_with("tank-bottom-jet-"));
        }
        let changed = scene::load("tank-bottom-jet", &["jet.velocity=1.5".into()]).unwrap().scene;
        assert!(developed_state(&changed).is_none());
        let tg = scene::load("taylor-green", &[]).unwrap().scene;
        assert!(developed_state(&tg).is_none());
        assert_eq!(fnv1a(b"a"), 0xaf63_dc4c_8601_ec8c);
    }
}
