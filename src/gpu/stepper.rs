//! The GPU backend's host side: uploads a solver's state, runs its advection steps on the
//! device (solver.wgsl's stages, one dispatch each, a step in one submission) and writes the
//! state back, at the advance's end (resident) or after every step where the solver's open
//! boundaries act between steps (round trip; see src/sph/solver/external.rs). The solver
//! plans each step (its own rule for dt and the sub-steps) from the largest |v| and |a| that
//! the step before read back: 32 bytes a step.

use std::time::Instant;

use super::device::Compute;
use super::layout::{self, Buffers, Params, Particle, RESULT_SLOTS, WORKGROUP};
use crate::sph::snapshot::Kind;
use crate::sph::solver::{ExternalSetup, ExternalState, ExternalStep};
use crate::sph::{Instability, Solver};

/// The stages of solver.wgsl, in the order an advection step runs them.
const SORT: [&str; 7] = ["key", "scan_local", "scan_top", "scan_add", "scatter", "rank", "gather"];
const START: [&str; 4] = ["pairs_build", "pass1", "walls_apply", "finish"];
const SUBSTEP: [&str; 6] = ["drift", "wall_pressure", "momentum", "kick", "continuity", "density"];
const END: [&str; 5] = ["speed", "shift_compute", "shift_apply", "hold", "check"];

/// A solver's state on the GPU, and the pipelines that step it.
pub struct GpuStepper {
    compute: Compute,
    layout: wgpu::BindGroupLayout,
    /// The buffers, for `capacity` particles, and their bind group.
    bufs: Buffers,
    bind: wgpu::BindGroup,
    capacity: usize,
    pipelines: std::collections::HashMap<&'static str, wgpu::ComputePipeline>,
    params: Params,
    setup: ExternalSetup,
    /// Timestamp queries, where stages are timed, and the seconds they read since the last
    /// advance, in [`crate::sph::Work`]'s order of stages.
    timing: Option<Timing>,
    stage_seconds: [f64; 7],
    /// The particles and their background balance as the next upload sends them (kept so
    /// that a round trip's steps do not allocate).
    staging: Vec<Particle>,
    balance: Vec<[f32; 2]>,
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
        for b in 1..=super::device::STORAGE_BUFFERS {
            entries.push(entry(b, wgpu::BufferBindingType::Storage { read_only: false }));
        }
        let bgl = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("solver"),
            entries: &entries,
        });
        // Room for a fifth more particles than now (open boundaries create them).
        let capacity = n + n / 5 + 64;
        let (bufs, bind) = buffers(device, &bgl, capacity, params.n_cells, params.pair_cap)?;
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("solver"),
            bind_group_layouts: &[Some(&bgl)],
            immediate_size: 0,
        });
        let mut pipelines = std::collections::HashMap::new();
        for name in SORT.iter().chain(&START).chain(&SUBSTEP).chain(&END) {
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
        Ok(GpuStepper {
            compute,
            layout: bgl,
            bufs,
            bind,
            capacity,
            pipelines,
            params,
            setup,
            timing: None,
            stage_seconds: [0.0; 7],
            staging: Vec::new(),
            balance: Vec::new(),
        })
    }

    /// The adapter, for the one line that says where a run goes.
    pub fn describe(&self) -> String {
        self.compute.describe()
    }

    /// Steps `solver` towards `t_target` on the GPU for at most `steps` advection steps (or
    /// until unstable), then writes its state back.
    pub fn advance(&mut self, solver: &mut Solver, t_target: f64, steps: u64) -> Result<(), Instability> {
        if solver.external_round_trip() {
            return self.round_trip(solver, t_target, steps);
        }
        let start = Instant::now();
        let (mut v_max, mut a_max) = solver.prepare_external();
        self.balance.clear();
        self.balance.resize(solver.parts.len(), [0.0; 2]);
        self.upload(solver);
        let mut bad = false;
        let first = solver.steps();
        while solver.time() < t_target && !bad && solver.steps() - first < steps {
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
        self.book_time(solver, start);
        checked
    }

    /// [`Self::advance`] where the state goes back to the solver each advection step
    /// (open boundaries: the solver creates, deletes and re-kinds particles between steps).
    fn round_trip(&mut self, solver: &mut Solver, t_target: f64, steps: u64) -> Result<(), Instability> {
        let start = Instant::now();
        solver.prepare_external();
        let first = solver.steps();
        let mut result = Ok(());
        while solver.time() < t_target && solver.steps() - first < steps {
            let (s, balance) = solver.begin_external_step(t_target);
            self.balance.clear();
            self.balance.extend(balance.iter().map(|b| [b[0] as f32, b[1] as f32]));
            // The sound speed may have followed the jet, and the particle count changed.
            let n = solver.parts.len();
            self.params = Params::new(&solver.external_setup(), n);
            if let Err(e) = self.ensure_capacity(n) {
                // The open boundaries grew the scene past what the device holds.
                result = Err(Instability {
                    t: solver.time(),
                    step: solver.steps(),
                    what: format!("--backend gpu: {e}"),
                });
                break;
            }
            self.upload(solver);
            let r = self.step(&s);
            let mut state = self.download(solver.model().rho0);
            state.into_origin_order();
            let a_max = (f32::from_bits(r[layout::R_A2]) as f64).sqrt();
            result = solver.end_external_step(&s, &state, r[layout::R_CONTACTS] as u64, a_max);
            if result.is_err() {
                break;
            }
        }
        self.book_time(solver, start);
        result
    }

    /// Books the advance's time: each stage's device time where timed (the rest of the wall
    /// time stays unbooked), else all of it as integration.
    fn book_time(&mut self, solver: &mut Solver, start: Instant) {
        let stages = match self.timing {
            Some(_) => std::mem::take(&mut self.stage_seconds),
            None => [0.0, 0.0, 0.0, 0.0, start.elapsed().as_secs_f64(), 0.0, 0.0],
        };
        solver.book_external_time(stages);
    }

    /// Buffers for at least `n` particles (a quarter more than asked where they grow).
    fn ensure_capacity(&mut self, n: usize) -> Result<(), String> {
        if n <= self.capacity {
            return Ok(());
        }
        let capacity = n + n / 4;
        (self.bufs, self.bind) =
            buffers(&self.compute.device, &self.layout, capacity, self.params.n_cells, self.params.pair_cap)?;
        self.capacity = capacity;
        Ok(())
    }

    /// The solver's particles into the device's buffers, in the solver's order, with the
    /// background balance of each (`self.balance`).
    fn upload(&mut self, solver: &Solver) {
        let p = &solver.parts;
        let rho0 = solver.model().rho0;
        self.staging.clear();
        self.staging.extend((0..p.len()).map(|i| Particle {
            pos: [p.x[i] as f32, p.y[i] as f32],
            vel: [p.u[i] as f32, p.v[i] as f32],
            dev: (p.rho[i] - rho0) as f32,
            drho: if p.kind[i] == Kind::Fluid { p.drho[i] as f32 } else { 0.0 },
            mass: p.mass[i] as f32,
            flags: p.kind[i] as u32 | (p.no_slip[i] as u32) << 2,
            origin: i as u32,
            id: p.id[i] as u32,
        }));
        let queue = &self.compute.queue;
        queue.write_buffer(&self.bufs.parts, 0, bytemuck::cast_slice(&self.staging));
        queue.write_buffer(&self.bufs.balance, 0, bytemuck::cast_slice(&self.balance));
    }

    /// One advection step as planned; returns the result slots.
    fn step(&mut self, s: &ExternalStep) -> [u32; RESULT_SLOTS] {
        let n = self.params.n;
        self.params.pair_cap = self.bufs.pair_cap;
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
        let sort: Vec<(&str, u32)> = SORT
            .iter()
            .map(|&name| {
                let g = match name {
                    "scan_local" | "scan_add" => self.params.n_blocks,
                    "scan_top" => 1,
                    _ => groups,
                };
                (name, g)
            })
            .collect();
        let mut rest: Vec<(&str, u32)> = START.iter().map(|&name| (name, groups)).collect();
        for _ in 0..s.substeps {
            rest.extend(SUBSTEP.iter().map(|&name| (name, groups)));
        }
        let shifting = self.setup.shifting;
        rest.extend(END.iter().filter(|n| shifting || !n.starts_with("shift")).map(|&name| (name, groups)));
        let timed = self.timing.as_mut().map(|t| {
            t.ensure(device, 2 * (sort.len() + rest.len()) as u32);
            &*t
        });
        let mut k = 0;
        let mut passes = |enc: &mut wgpu::CommandEncoder, list: &[(&str, u32)]| {
            // One pass for the list, or one a dispatch where each is timed.
            let chunks: Vec<&[(&str, u32)]> =
                if timed.is_some() { list.chunks(1).collect() } else { vec![list] };
            for chunk in chunks {
                let timestamp_writes = timed.map(|t| wgpu::ComputePassTimestampWrites {
                    query_set: &t.queries,
                    beginning_of_pass_write_index: Some(2 * k),
                    end_of_pass_write_index: Some(2 * k + 1),
                });
                k += 1;
                let mut pass =
                    enc.begin_compute_pass(&wgpu::ComputePassDescriptor { label: None, timestamp_writes });
                pass.set_bind_group(0, &self.bind, &[]);
                for &(name, g) in chunk {
                    pass.set_pipeline(&self.pipelines[name]);
                    pass.dispatch_workgroups(g, 1, 1);
                }
            }
        };
        passes(&mut enc, &sort);
        enc.copy_buffer_to_buffer(&self.bufs.parts_b, 0, &self.bufs.parts, 0, None);
        passes(&mut enc, &rest);
        let bytes = 4 * RESULT_SLOTS as u64;
        enc.copy_buffer_to_buffer(&self.bufs.result, 0, &self.bufs.result_read, 0, bytes);
        if let Some(t) = timed {
            let q = 2 * (sort.len() + rest.len()) as u32;
            enc.resolve_query_set(&t.queries, 0..q, &t.resolve, 0);
            enc.copy_buffer_to_buffer(&t.resolve, 0, &t.read, 0, 8 * q as u64);
        }
        queue.submit([enc.finish()]);
        let data = read(device, &self.bufs.result_read);
        let mut r = [0u32; RESULT_SLOTS];
        r.copy_from_slice(bytemuck::cast_slice(&data));
        if let Some(t) = &self.timing {
            let ticks: Vec<u64> = bytemuck::cast_slice(&read(device, &t.read)).to_vec();
            let period = queue.get_timestamp_period() as f64 * 1e-9;
            for (i, &(name, _)) in sort.iter().chain(&rest).enumerate() {
                let dt = ticks[2 * i + 1].saturating_sub(ticks[2 * i]) as f64 * period;
                self.stage_seconds[stage_of(name)] += dt;
            }
        }
        r
    }

    /// Times each stage with timestamp queries from now on (`jetsph bench`; one pass a
    /// dispatch), where the device has them; returns whether it does.
    pub fn time_stages(&mut self) -> bool {
        if !self.compute.device.features().contains(wgpu::Features::TIMESTAMP_QUERY) {
            return false;
        }
        self.timing = Some(Timing::new(&self.compute.device, 256));
        true
    }

    /// The particles' state from the device, in its order.
    fn download(&self, rho0: f64) -> ExternalState {
        let (device, queue) = (&self.compute.device, &self.compute.queue);
        let mut enc =
            device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("download") });
        let n = self.params.n as usize;
        enc.copy_buffer_to_buffer(&self.bufs.parts, 0, &self.bufs.parts_read, 0, 40 * n as u64);
        enc.copy_buffer_to_buffer(&self.bufs.pos0, 0, &self.bufs.pos0_read, 0, 8 * n as u64);
        queue.submit([enc.finish()]);
        let parts: Vec<Particle> = bytemuck::cast_slice(&read(device, &self.bufs.parts_read))[..n].to_vec();
        let pos0: Vec<[f32; 2]> = bytemuck::cast_slice(&read(device, &self.bufs.pos0_read))[..n].to_vec();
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

/// The buffers for `capacity` particles in `n_cells` cells, and their bind group.
fn buffers(
    device: &wgpu::Device,
    layout: &wgpu::BindGroupLayout,
    capacity: usize,
    n_cells: u32,
    pair_cap: u32,
) -> Result<(Buffers, wgpu::BindGroup), String> {
    let bufs = Buffers::new(device, capacity as u64, n_cells as u64, pair_cap)?;
    let mut group = vec![wgpu::BindGroupEntry { binding: 0, resource: bufs.params.as_entire_binding() }];
    for (i, b) in bufs.all.iter().enumerate() {
        group.push(wgpu::BindGroupEntry { binding: i as u32 + 1, resource: b.as_entire_binding() });
    }
    let bind = device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("solver"),
        layout,
        entries: &group,
    });
    Ok((bufs, bind))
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

/// The stage (in [`crate::sph::Work`]'s order) a shader entry point's time counts to.
fn stage_of(name: &str) -> usize {
    match name {
        "pass1" | "walls_apply" | "finish" | "wall_pressure" => 1,
        "momentum" | "continuity" => 2,
        "shift_compute" | "shift_apply" => 3,
        "drift" | "kick" | "density" => 4,
        "speed" | "hold" | "check" => 6,
        _ => 0,
    }
}

/// A query set for a step's timestamps, with its resolve and readback buffers.
struct Timing {
    queries: wgpu::QuerySet,
    resolve: wgpu::Buffer,
    read: wgpu::Buffer,
    capacity: u32,
}

impl Timing {
    fn new(device: &wgpu::Device, capacity: u32) -> Timing {
        let queries = device.create_query_set(&wgpu::QuerySetDescriptor {
            label: Some("stages"),
            ty: wgpu::QueryType::Timestamp,
            count: capacity,
        });
        let buffer = |label, usage| {
            device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size: 8 * capacity as u64,
                usage,
                mapped_at_creation: false,
            })
        };
        let resolve =
            buffer("stages resolve", wgpu::BufferUsages::QUERY_RESOLVE | wgpu::BufferUsages::COPY_SRC);
        let read = buffer("stages read", wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST);
        Timing { queries, resolve, read, capacity }
    }

    /// Room for `count` timestamps (a step with more sub-steps than any before).
    fn ensure(&mut self, device: &wgpu::Device, count: u32) {
        if count > self.capacity {
            *self = Timing::new(device, count.next_power_of_two().min(wgpu::QUERY_SET_MAX_QUERIES));
        }
    }
}
