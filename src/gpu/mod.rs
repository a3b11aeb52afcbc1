//! The GPU backend (wgpu compute, WGSL): the CPU solver's dual-criteria scheme on the device,
//! the solver ([`crate::sph::Solver`]) keeping the books, the outputs and the checks.
//!
//! `device.rs` the adapter and device, `layout.rs` the buffers and the shaders' parameters,
//! `solver.wgsl` the stages, `stepper.rs` the host loop.

pub mod device;
mod layout;
mod stepper;

pub use device::Compute;
pub use stepper::GpuStepper;
