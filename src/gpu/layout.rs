//! The GPU's copy of the state: the shaders' uniform parameters, the particle record and the
//! storage buffers, laid out as solver.wgsl declares them (binding numbers in order).

use bytemuck::{Pod, Zeroable};

use crate::scene::DensityDiffusion;
use crate::scene::Side;
use crate::sph::model::{Model, Viscosity};
use crate::sph::neighbours::Axis;
use crate::sph::solver::ExternalSetup;

/// solver.wgsl's `Params`, field for field.
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable, Default)]
pub struct Params {
    pub n: u32,
    pub n_cells: u32,
    pub ncx: u32,
    pub ncy: u32,
    pub min_x: f32,
    pub min_y: f32,
    pub len_x: f32,
    pub len_y: f32,
    pub scale_x: f32,
    pub scale_y: f32,
    pub periodic_x: u32,
    pub periodic_y: u32,
    pub reach_x: i32,
    pub reach_y: i32,
    pub h: f32,
    pub inv_h: f32,
    pub w_norm: f32,
    pub f_norm: f32,
    pub rho0: f32,
    pub c0: f32,
    pub pbg: f32,
    pub gx: f32,
    pub gy: f32,
    pub wall_x0: f32,
    pub wall_x1: f32,
    pub wall_y0: f32,
    pub wall_y1: f32,
    pub visc_kind: u32,
    pub visc_coef: f32,
    pub eta2: f32,
    pub diff_kind: u32,
    pub diff_coef: f32,
    pub tensile_switch: u32,
    pub volume_rate: f32,
    pub lattice_shepard: f32,
    pub dt: f32,
    pub dt_adv: f32,
    pub half_skin: f32,
    pub dx: f32,
    pub shift_k: f32,
    pub dom_x0: f32,
    pub dom_x1: f32,
    pub dom_y0: f32,
    pub dom_y1: f32,
    pub closed: u32,
    pub n_blocks: u32,
    pub tensile_at_outflow: u32,
    pub pair_cap: u32,
}

/// A wall line's coordinate in f32: +-1e30 where the side is no wall (f64's infinity).
fn line(x: f64) -> f32 {
    x.clamp(-1e30, 1e30) as f32
}

/// Threads of a workgroup (solver.wgsl's `@workgroup_size(64)`) and of a scan block (256).
pub const WORKGROUP: u32 = 64;
pub const SCAN_BLOCK: u32 = 256;

impl Params {
    /// The parameters of `setup` for `n` particles over the grid of cells `axes` (rebuilt
    /// for the GPU: cells at least half of 2h plus the widest skin, 5 x 5 blocks).
    pub fn new(setup: &ExternalSetup, n: usize) -> Params {
        let m: &Model = &setup.model;
        let h = m.kernel.h();
        // The widest skin of dual-criteria stepping is h: cells for a range of 3h.
        let [ax, ay] = setup.axes.map(|a| Axis::new(a.min, a.min + a.len, 3.0 * h, a.periodic));
        let ((dx0, dx1), (dy0, dy1)) =
            ((setup.domain.0[0], setup.domain.0[1]), (setup.domain.1[0], setup.domain.1[1]));
        let closed = |s: Side| !matches!(s, Side::Periodic | Side::Open) as u32;
        let [l, r, b, t] = setup.sides;
        let (visc_kind, visc_coef) = match m.viscosity {
            Viscosity::Artificial { alpha_h_c0 } => (0, alpha_h_c0),
            Viscosity::Laminar { nu } => (1, nu),
        };
        let diff_kind = match m.diffusion {
            DensityDiffusion::None => 0,
            DensityDiffusion::Molteni => 1,
            DensityDiffusion::Antuono => 2,
        };
        let w_norm = m.kernel.w(0.0);
        let n_cells = (ax.cells * ay.cells) as u32;
        Params {
            n: n as u32,
            n_cells,
            ncx: ax.cells as u32,
            ncy: ay.cells as u32,
            min_x: ax.min as f32,
            min_y: ay.min as f32,
            len_x: ax.len as f32,
            len_y: ay.len as f32,
            scale_x: (ax.cells as f64 / ax.len) as f32,
            scale_y: (ay.cells as f64 / ay.len) as f32,
            periodic_x: ax.periodic as u32,
            periodic_y: ay.periodic as u32,
            reach_x: ax.reach as i32,
            reach_y: ay.reach as i32,
            h: h as f32,
            inv_h: (1.0 / h) as f32,
            w_norm: w_norm as f32,
            // F(0) = -5 W(0) / h^2 (kernel.rs).
            f_norm: (-5.0 * w_norm / (h * h)) as f32,
            rho0: m.rho0 as f32,
            c0: m.c0 as f32,
            pbg: m.p_background as f32,
            gx: m.gravity[0] as f32,
            gy: m.gravity[1] as f32,
            wall_x0: line(m.walls[0]),
            wall_x1: line(m.walls[1]),
            wall_y0: line(m.walls[2]),
            wall_y1: line(m.walls[3]),
            visc_kind,
            visc_coef: visc_coef as f32,
            eta2: m.eta2() as f32,
            diff_kind,
            diff_coef: m.diffusion_coef as f32,
            tensile_switch: m.tensile_switch as u32,
            volume_rate: m.volume_rate as f32,
            lattice_shepard: m.lattice_shepard as f32,
            dt: 0.0,
            dt_adv: 0.0,
            half_skin: 0.0,
            dx: setup.dx as f32,
            shift_k: setup.shifting_strength as f32,
            dom_x0: dx0 as f32,
            dom_x1: dx1 as f32,
            dom_y0: dy0 as f32,
            dom_y1: dy1 as f32,
            closed: closed(l) | closed(r) << 1 | closed(b) << 2 | closed(t) << 3,
            n_blocks: (n_cells + 1).div_ceil(SCAN_BLOCK),
            tensile_at_outflow: m.tensile_at_outflow as u32,
            pair_cap: pair_capacity(h / setup.dx),
        }
    }
}

/// Pairs a particle's list holds: half as many again as a lattice has within 2h at h/dx
/// (22 at 1.33, so 40), in eights. A particle with more (crowded) walks its cells instead.
pub fn pair_capacity(h_over_dx: f64) -> u32 {
    let lattice = std::f64::consts::PI * (2.0 * h_over_dx).powi(2);
    ((1.5 * lattice / 8.0).ceil() as u32) * 8
}

/// solver.wgsl's `Particle`: 40 bytes.
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable, Default)]
pub struct Particle {
    pub pos: [f32; 2],
    pub vel: [f32; 2],
    /// rho - rho0.
    pub dev: f32,
    pub drho: f32,
    pub mass: f32,
    /// Kind (bits 0-1), no-slip wall (bit 2), the tensile switch (bit 3).
    pub flags: u32,
    /// The particle's index in the solver's order at the upload.
    pub origin: u32,
    pub id: u32,
}

/// Result slots of solver.wgsl (`R_*`).
pub const R_A2: usize = 1;
pub const R_V2_END: usize = 2;
pub const R_BAD: usize = 3;
pub const R_BAD_ID: usize = 4;
pub const R_CONTACTS: usize = 5;
pub const R_FLUID: usize = 6;
pub const RESULT_SLOTS: usize = 8;

/// The storage buffers, in binding order 1..=19, for `n` particles (the capacity).
pub struct Buffers {
    pub params: wgpu::Buffer,
    pub parts: wgpu::Buffer,
    pub parts_b: wgpu::Buffer,
    pub pos0: wgpu::Buffer,
    pub cell_count: wgpu::Buffer,
    pub result: wgpu::Buffer,
    pub balance: wgpu::Buffer,
    /// Host-readable copies: the result, the particles and pos0.
    pub result_read: wgpu::Buffer,
    pub parts_read: wgpu::Buffer,
    pub pos0_read: wgpu::Buffer,
    /// Every binding, for the bind group.
    pub all: Vec<wgpu::Buffer>,
    /// Pairs a particle's list holds here (at most the asked-for capacity).
    pub pair_cap: u32,
}

impl Buffers {
    /// Buffers for `n` particles in `n_cells` cells; refused with the limit's name where one
    /// exceeds the device's.
    pub fn new(device: &wgpu::Device, n: u64, n_cells: u64, pair_cap: u32) -> Result<Buffers, String> {
        let limits = device.limits();
        let most = limits.max_storage_buffer_binding_size;
        // Shorter lists where the device's largest binding cannot hold them (none below 8:
        // every particle then walks its cells).
        let fit = (most / (16 * n.max(1))) as u32 / 8 * 8;
        let pair_cap = pair_cap.min(if fit < 8 { 0 } else { fit });
        let sizes: [(&str, u64); 19] = [
            ("parts", 40 * n),
            ("parts_b", 40 * n),
            ("pos0", 8 * n),
            ("st", 16 * n),
            ("dev", 4 * n),
            ("pflags", 4 * n),
            ("aux", 16 * n),
            ("rates", 16 * n),
            ("cell_count", 4 * (n_cells + 1)),
            ("cell_start", 4 * (n_cells + 1)),
            ("sortkey", 8 * n),
            ("sortbuf", 8 * n),
            ("blocks", 4 * (n_cells + 1).div_ceil(SCAN_BLOCK as u64)),
            ("result", 4 * RESULT_SLOTS as u64),
            ("shift", 8 * n),
            ("balance", 8 * n),
            ("balance_sorted", 8 * n),
            ("pairs", 16 * pair_cap as u64 * n),
            ("pair_count", 4 * n),
        ];
        for (name, size) in sizes {
            if size > most {
                return Err(format!(
                    "the scene's {n} particles need a {size}-byte buffer ({name}), more than the \
                     adapter's max_storage_buffer_binding_size of {most} bytes"
                ));
            }
        }
        let groups = (n as u32).div_ceil(WORKGROUP);
        if groups > limits.max_compute_workgroups_per_dimension {
            return Err(format!(
                "the scene's {n} particles need {groups} workgroups, more than the adapter's \
                 max_compute_workgroups_per_dimension of {}",
                limits.max_compute_workgroups_per_dimension
            ));
        }
        let storage =
            wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::COPY_SRC;
        let make = |label: &str, size: u64, usage| {
            device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size: size.max(4),
                usage,
                mapped_at_creation: false,
            })
        };
        let all: Vec<wgpu::Buffer> = sizes.iter().map(|&(name, size)| make(name, size, storage)).collect();
        let read = wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST;
        Ok(Buffers {
            params: make(
                "params",
                std::mem::size_of::<Params>() as u64,
                wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            ),
            parts: all[0].clone(),
            parts_b: all[1].clone(),
            pos0: all[2].clone(),
            cell_count: all[8].clone(),
            result: all[13].clone(),
            balance: all[15].clone(),
            result_read: make("result_read", 4 * RESULT_SLOTS as u64, read),
            parts_read: make("parts_read", 40 * n, read),
            pos0_read: make("pos0_read", 8 * n, read),
            all,
            pair_cap,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A scene whose particles' record outgrows the device's largest binding is refused
    /// before anything is allocated, naming the buffer and the limit.
    #[test]
    fn a_scene_too_large_for_the_device_is_refused_naming_the_limit() {
        let required = std::env::var("JETSPH_REQUIRE_ADAPTER").as_deref() == Ok("1")
            || std::env::var("CI").as_deref() == Ok("true");
        let compute = match super::super::Compute::open(false) {
            Ok(c) => c,
            Err(e) if required => panic!("an adapter is required here and {e}"),
            Err(e) => return eprintln!("skipped: {e}"),
        };
        let most = compute.device.limits().max_storage_buffer_binding_size;
        let n = most / 40 + 1;
        let Err(e) = Buffers::new(&compute.device, n, 1000, 40) else { panic!("{n} particles accepted") };
        assert!(e.contains("(parts)") && e.contains("max_storage_buffer_binding_size"), "{e}");
    }
}
