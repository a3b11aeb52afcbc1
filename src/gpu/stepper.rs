//! The GPU backend's host side: uploads a solver's state, runs its advection steps on the
//! device (solver.wgsl's stages, one dispatch each, a step in one submission) and writes the
//! state back at the advance's end. The solver plans each step (its own rule for dt and the
//! sub-steps) from the largest |v| and |a| that the step before read back: 32 bytes a step.

use std::time::Instant;

use super::device::Compute;
use super::layout::{self, Buffers, Params, Particle, RESULT_SLOTS, SCAN_BLOCK, WORKGROUP};
use crate::sph::snapshot::Kind;
use crate::sph::solver::{ExternalSetup, ExternalState, ExternalStep};
use crate::sph::{Instability, Solver};

/// The stages of solver.wgsl, in the order an advection step runs them.
const SORT: [&str; 8] = ["key", "scan_local", "scan_top", "scan_add", "scatter", "rank", "gather", ""];
const START: [&str; 3] = ["pass1", "walls_apply", "finish"];
const SUBSTEP: [&str; 6] = ["drift", "wall_pressure", "momentum", "kick", "continuity", "density"];
const END: [&str; 5] = ["speed", "shift_compute", "shift_apply", "hold", "check"];

/// A solver's state on the GPU, and the pipelines that step it.
pub struct GpuStepper {
    compute: Compute,
    bufs: Buffers,
    bind: wgpu::BindGroup,
    pipelines: std::collections::HashMap<&'static str, wgpu::ComputePipeline>,
    params: Params,
    setup: ExternalSetup,
}

impl GpuStepper {
    /// The backend for `solver` on `compute`, or why it cannot run it (one line).
    pub fn new(solver: &Solver, compute: Compute) -> Result<GpuStepper, String> {
        if let Some(why) = solver.external_unsupported() {
            return Err(why);
        }
        let setup = solver.external_setup();
        let n = solver.parts.len();
        let params = Params::new(&setup, n);
        let device = &compute.device;
        let bufs = Buffers::new(device, n as u64, params.n_cells as u64)?;
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("solver.wgsl"),
            source: wgpu::ShaderSource::Wgsl(include_str!("solver.wgsl").into()),
        });
        let entry = |binding: u32, ty| wgpu::BindGroupLayoutEntry {
            binding,
            visibility: wgpu::ShaderStages::COMPUTE,
            ty: wgpu::BindingType::Buffer { ty, has_dynamic_offset: false, min_binding_size: None },
            count: None,
        };
        let mut entries = vec![entry(0, wgpu::BufferBindingType::Uniform)];
        for b in 1..=bufs.all.len() as u32 {
            entries.push(entry(b, wgpu::BufferBindingType::Storage { read_only: false }));
        }
        let bgl = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("solver"),
            entries: &entries,
        });
        let mut group = vec![wgpu::BindGroupEntry { binding: 0, resource: bufs.params.as_entire_binding() }];
        for (i, b) in bufs.all.iter().enumerate() {
            group.push(wgpu::BindGroupEntry { binding: i as u32 + 1, resource: b.as_entire_binding() });
        }
        let bind = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("solver"),
            layout: &bgl,
            entries: &group,
        });
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("solver"),
            bind_group_layouts: &[Some(&bgl)],
            immediate_size: 0,
        });
        let mut pipelines = std::collections::HashMap::new();
        for name in SORT.iter().chain(&START).chain(&SUBSTEP).chain(&END).filter(|s| !s.is_empty()) {
            let p = device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                label: Some(name),
                layout: Some(&layout),
                module: &module,
                entry_point: Some(name),
                compilation_options: Default::default(),
                cache: None,
            });
            pipelines.insert(*name, p);
        }
        Ok(GpuStepper { compute, bufs, bind, pipelines, params, setup })
    }

    /// The adapter, for the one line that says where a run goes.
    pub fn describe(&self) -> String {
        self.compute.describe()
    }

    /// Steps `solver` to `t_target` (or until unstable) on the GPU, then writes its state back.
    pub fn advance(&mut self, solver: &mut Solver, t_target: f64) -> Result<(), Instability> {
        let start = Instant::now();
        let (mut v_max, mut a_max) = solver.prepare_external();
        self.upload(solver);
        let mut bad = false;
        while solver.time() < t_target && !bad {
            let s = solver.plan_external_step(v_max, a_max, t_target);
            if s.dt <= 0.0 {
                break;
            }
            let r = self.step(&s);
            let f = |slot: usize| f32::from_bits(r[slot]) as f64;
            solver.book_external_step(
                &s,
                r[layout::R_CONTACTS] as u64,
                f(layout::R_A2).sqrt(),
                r[layout::R_FLUID] as usize,
            );
            (v_max, a_max) = (f(layout::R_V2_END).sqrt(), f(layout::R_A2).sqrt());
            bad = r[layout::R_BAD] > 0;
        }
        let state = self.download(solver.model().rho0);
        let checked = solver.take_external_state(&state);
        solver.book_external_time(start.elapsed().as_secs_f64());
        checked
    }

    /// The solver's particles into the device's buffers, in the solver's order.
    fn upload(&mut self, solver: &Solver) {
        let p = &solver.parts;
        let rho0 = solver.model().rho0;
        let parts: Vec<Particle> = (0..p.len())
            .map(|i| Particle {
                pos: [p.x[i] as f32, p.y[i] as f32],
                vel: [p.u[i] as f32, p.v[i] as f32],
                dev: (p.rho[i] - rho0) as f32,
                drho: if p.kind[i] == Kind::Fluid { p.drho[i] as f32 } else { 0.0 },
                mass: p.mass[i] as f32,
                flags: p.kind[i] as u32 | (p.no_slip[i] as u32) << 2,
                origin: i as u32,
                id: p.id[i] as u32,
            })
            .collect();
        self.compute.queue.write_buffer(&self.bufs.parts, 0, bytemuck::cast_slice(&parts));
    }

    /// One advection step as planned; returns the result slots.
    fn step(&mut self, s: &ExternalStep) -> [u32; RESULT_SLOTS] {
        let n = self.params.n;
        self.params.dt = (s.dt / s.substeps as f64) as f32;
        self.params.dt_adv = s.dt as f32;
        self.params.half_skin = (0.5 * s.skin) as f32;
        let (device, queue) = (&self.compute.device, &self.compute.queue);
        queue.write_buffer(&self.bufs.params, 0, bytemuck::bytes_of(&self.params));
        let mut enc = device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("step") });
        enc.clear_buffer(&self.bufs.cell_count, 0, None);
        enc.clear_buffer(&self.bufs.result, 0, None);
        // The lowest failing id starts at the largest.
        queue.write_buffer(&self.bufs.result, 4 * layout::R_BAD_ID as u64, bytemuck::bytes_of(&u32::MAX));
        let groups = n.div_ceil(WORKGROUP);
        let cells = self.params.n_blocks;
        {
            let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some("sort"),
                timestamp_writes: None,
            });
            pass.set_bind_group(0, &self.bind, &[]);
            for name in SORT.iter().filter(|s| !s.is_empty()) {
                let g = match *name {
                    "scan_local" | "scan_add" => cells,
                    "scan_top" => 1,
                    _ => groups,
                };
                pass.set_pipeline(&self.pipelines[name]);
                pass.dispatch_workgroups(g, 1, 1);
            }
        }
        enc.copy_buffer_to_buffer(&self.bufs.parts_b, 0, &self.bufs.parts, 0, None);
        {
            let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some("step"),
                timestamp_writes: None,
            });
            pass.set_bind_group(0, &self.bind, &[]);
            let mut run = |name: &str| {
                pass.set_pipeline(&self.pipelines[name]);
                pass.dispatch_workgroups(groups, 1, 1);
            };
            START.iter().for_each(|s| run(s));
            for _ in 0..s.substeps {
                SUBSTEP.iter().for_each(|s| run(s));
            }
            for name in END {
                if name.starts_with("shift") && !self.setup.shifting {
                    continue;
                }
                run(name);
            }
        }
        let bytes = 4 * RESULT_SLOTS as u64;
        enc.copy_buffer_to_buffer(&self.bufs.result, 0, &self.bufs.result_read, 0, bytes);
        queue.submit([enc.finish()]);
        let data = read(device, &self.bufs.result_read);
        let mut r = [0u32; RESULT_SLOTS];
        r.copy_from_slice(bytemuck::cast_slice(&data));
        r
    }

    /// The particles' state from the device, in its order.
    fn download(&self, rho0: f64) -> ExternalState {
        let (device, queue) = (&self.compute.device, &self.compute.queue);
        let mut enc =
            device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("download") });
        enc.copy_buffer_to_buffer(&self.bufs.parts, 0, &self.bufs.parts_read, 0, None);
        enc.copy_buffer_to_buffer(&self.bufs.pos0, 0, &self.bufs.pos0_read, 0, None);
        queue.submit([enc.finish()]);
        let parts: Vec<Particle> = bytemuck::cast_slice(&read(device, &self.bufs.parts_read)).to_vec();
        let pos0: Vec<[f32; 2]> = bytemuck::cast_slice(&read(device, &self.bufs.pos0_read)).to_vec();
        let mut s = ExternalState::default();
        for q in &parts {
            s.origin.push(q.origin);
            s.x.push(q.pos[0] as f64);
            s.y.push(q.pos[1] as f64);
            s.u.push(q.vel[0] as f64);
            s.v.push(q.vel[1] as f64);
            s.rho.push(rho0 + q.dev as f64);
            s.drho.push(q.drho as f64);
        }
        s.x0 = pos0.iter().map(|p| p[0] as f64).collect();
        s.y0 = pos0.iter().map(|p| p[1] as f64).collect();
        s
    }
}

/// The contents of a mappable buffer once the queue's work before is done.
fn read(device: &wgpu::Device, buf: &wgpu::Buffer) -> Vec<u8> {
    let slice = buf.slice(..);
    let (tx, rx) = std::sync::mpsc::channel();
    slice.map_async(wgpu::MapMode::Read, move |r| {
        let _ = tx.send(r);
    });
    device.poll(wgpu::PollType::wait_indefinitely()).expect("the GPU device was lost");
    rx.recv().expect("map callback").expect("mapping a readback buffer");
    let data = slice.get_mapped_range().expect("mapped").to_vec();
    buf.unmap();
    data
}

#[allow(dead_code)]
const _: () = assert!(SCAN_BLOCK == 256);
