//! Drawing snapshots: colour maps, the shown fields, the view transform (pure, always built)
//! and, with the `gui` feature, the wgpu particle renderer and its offscreen PNG frames.

pub mod arrows;
pub mod colormap;
pub mod field;
pub mod view;
mod viridis;

pub use viridis::VIRIDIS;
#[cfg(feature = "gui")]
pub mod frames;
#[cfg(feature = "gui")]
pub mod gpu;
#[cfg(feature = "gui")]
pub mod legend;
