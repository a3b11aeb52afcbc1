// The dual-criteria step on the GPU: the CPU solver's scheme (src/sph/solver/dual.rs,
// src/sph/acoustic.rs, src/sph/pairs.rs, src/sph/equations.rs, src/sph/walls.rs) in f32, one
// entry point a stage, every sum a gather over the neighbours (no float atomics).
//
// An advection step: key -> scan_local, scan_top, scan_add -> scatter -> rank -> gather (a
// stable counting sort by cell, so the neighbours' order, and every sum, is the same from run
// to run) -> pass1 -> walls_apply -> finish; then per acoustic sub-step drift -> wall_pressure
// -> momentum -> kick -> continuity -> density; then speed -> shift_compute, shift_apply (with
// shifting) -> hold -> check. The sub-steps' pairs are those within 2h at the step's start
// (`pos0`), their kernel values recomputed from those frozen positions, which is what the CPU's
// pair store holds.
//
// Densities are held as departures d = rho - rho0 (f32 keeps 1e-7 of the departure, not of
// rho0), pressures as c0^2 d.

struct Params {
    n: u32,
    n_cells: u32,
    ncx: u32,
    ncy: u32,
    min_x: f32,
    min_y: f32,
    len_x: f32,
    len_y: f32,
    scale_x: f32,
    scale_y: f32,
    periodic_x: u32,
    periodic_y: u32,
    reach_x: i32,
    reach_y: i32,
    h: f32,
    inv_h: f32,
    w_norm: f32,
    f_norm: f32,
    rho0: f32,
    c0: f32,
    pbg: f32,
    gx: f32,
    gy: f32,
    // The wall lines x_min, x_max, y_min, y_max (+-1e30 where a side is no wall).
    wall_x0: f32,
    wall_x1: f32,
    wall_y0: f32,
    wall_y1: f32,
    // 0: Monaghan's artificial viscosity (coef alpha h c0), 1: Morris' laminar (coef nu).
    visc_kind: u32,
    visc_coef: f32,
    eta2: f32,
    // 0: none, 1: Molteni, 2: Antuono.
    diff_kind: u32,
    diff_coef: f32,
    tensile_switch: u32,
    volume_rate: f32,
    lattice_shepard: f32,
    // The acoustic sub-step and the advection step (s).
    dt: f32,
    dt_adv: f32,
    // Half the skin: the bound on a particle's displacement from pos0.
    half_skin: f32,
    dx: f32,
    shift_k: f32,
    // The fluid box for the escape check, and which of its sides are closed (bits l r b t).
    dom_x0: f32,
    dom_x1: f32,
    dom_y0: f32,
    dom_y1: f32,
    closed: u32,
    n_blocks: u32,
    tensile_at_outflow: u32,
    // Pairs a particle's list holds; one with more walks the cells instead.
    pair_cap: u32,
}

struct Particle {
    pos: vec2<f32>,
    vel: vec2<f32>,
    dev: f32,
    drho: f32,
    mass: f32,
    flags: u32,
    origin: u32,
    id: u32,
}

const FLUID: u32 = 0u;
const WALL: u32 = 1u;
const OUTFLOW: u32 = 3u;
const NO_SLIP: u32 = 4u;
const TENSILE: u32 = 8u;
const INTERIOR_EIGENVALUE: f32 = 0.75;
const FULL_SUPPORT_EIGENVALUE: f32 = 0.9;
const MAX_DENSITY_ERROR: f32 = 0.1;

// Result slots (atomics): largest |v|^2 before shifting, largest |a|^2, largest |v|^2 at the
// end, particles failing the check, the lowest id among them, wall contacts, fluid count.
const R_V2: u32 = 0u;
const R_A2: u32 = 1u;
const R_V2_END: u32 = 2u;
const R_BAD: u32 = 3u;
const R_BAD_ID: u32 = 4u;
const R_CONTACTS: u32 = 5u;
const R_FLUID: u32 = 6u;

@group(0) @binding(0) var<uniform> P: Params;
@group(0) @binding(1) var<storage, read_write> parts: array<Particle>;
@group(0) @binding(2) var<storage, read_write> parts_b: array<Particle>;
@group(0) @binding(3) var<storage, read_write> pos0: array<vec2<f32>>;
// (p + p_b, u, v, V) of every particle, as the neighbours' sums read it.
@group(0) @binding(4) var<storage, read_write> st: array<vec4<f32>>;
@group(0) @binding(5) var<storage, read_write> dev: array<f32>;
@group(0) @binding(6) var<storage, read_write> pflags: array<u32>;
// Pass 1: fluid [d rho/dx, d rho/dy, lambda_min, e]; walls [p, d, u, v].
@group(0) @binding(7) var<storage, read_write> aux: array<vec4<f32>>;
// [du/dt, dv/dt, drho/dt, volume relaxation's rate].
@group(0) @binding(8) var<storage, read_write> rates: array<vec4<f32>>;
@group(0) @binding(9) var<storage, read_write> cell_count: array<atomic<u32>>;
@group(0) @binding(10) var<storage, read_write> cell_start: array<u32>;
// Each particle's cell and its arrival in the cell's count.
@group(0) @binding(11) var<storage, read_write> sortkey: array<vec2<u32>>;
// [0, n): the cells' particles as scattered; [n, 2n): the sorted order (source indices).
@group(0) @binding(12) var<storage, read_write> sortbuf: array<u32>;
@group(0) @binding(13) var<storage, read_write> blocks: array<u32>;
@group(0) @binding(14) var<storage, read_write> result: array<atomic<u32>>;
@group(0) @binding(15) var<storage, read_write> shift: array<vec2<f32>>;
// The background balance of the step (open_boundary/background.rs), by slot before the sort.
@group(0) @binding(16) var<storage, read_write> balance: array<vec2<f32>>;
// The balance in the sorted order.
@group(0) @binding(17) var<storage, read_write> balance_sorted: array<vec2<f32>>;
// The step's frozen pairs: particle a's are [a * pair_cap, a * pair_cap + min(count, cap)).
@group(0) @binding(18) var<storage, read_write> pairs: array<Pair>;
@group(0) @binding(19) var<storage, read_write> pair_count: array<u32>;

// One pair (a, b) within 2h at the step's start: b with its flags in the top bits (P_FLUID,
// P_VISCOUS, P_SWITCHED), r_ab, and k = F_ab for a fluid a, W_ab for a wall a.
struct Pair {
    b: u32,
    rx: f32,
    ry: f32,
    k: f32,
}

const P_FLUID: u32 = 0x80000000u;
const P_VISCOUS: u32 = 0x40000000u;
const P_SWITCHED: u32 = 0x20000000u;
const P_INDEX: u32 = 0x1fffffffu;

fn kind_of(m: u32) -> u32 {
    return m & 3u;
}

fn fluid_like(m: u32) -> bool {
    return (m & 3u) != WALL;
}

// W(r) and F(r) of the Wendland C2 kernel (grad_a W = r_ab F).
fn kernel_wf(r: f32) -> vec2<f32> {
    let q = r * P.inv_h;
    if q >= 2.0 {
        return vec2<f32>(0.0);
    }
    let t = 1.0 - 0.5 * q;
    let t3 = t * t * t;
    return vec2<f32>(P.w_norm * t3 * t * (2.0 * q + 1.0), P.f_norm * t3);
}

fn kernel_w0() -> f32 {
    return P.w_norm;
}

fn cell_axis(x: f32, lo: f32, scale: f32, cells: u32) -> i32 {
    let c = (x - lo) * scale;
    if c < 0.0 {
        return 0;
    }
    return min(i32(c), i32(cells) - 1);
}

fn cell_of(p: vec2<f32>) -> vec2<i32> {
    return vec2<i32>(cell_axis(p.x, P.min_x, P.scale_x, P.ncx), cell_axis(p.y, P.min_y, P.scale_y, P.ncy));
}

// The offsets [lo, hi] from cell c of the cells that can hold a point within r of x.
fn span(c: i32, x: f32, r: f32, lo: f32, scale: f32, reach: i32) -> vec2<i32> {
    let a = i32(floor((x - r - lo) * scale)) - c;
    let b = i32(floor((x + r - lo) * scale)) - c;
    return vec2<i32>(clamp(a, -reach, reach), clamp(b, -reach, reach));
}

// A cell index along an axis, wrapped where periodic; -1 where it does not exist.
fn wrap_cell(c: i32, cells: u32, periodic: u32) -> i32 {
    let n = i32(cells);
    if c < 0 {
        if periodic == 0u {
            return -1;
        }
        return c + n;
    }
    if c >= n {
        if periodic == 0u {
            return -1;
        }
        return c - n;
    }
    return c;
}

// Minimum-image difference a - b.
fn delta(a: vec2<f32>, b: vec2<f32>) -> vec2<f32> {
    var d = a - b;
    if P.periodic_x != 0u {
        d.x -= P.len_x * round(d.x / P.len_x);
    }
    if P.periodic_y != 0u {
        d.y -= P.len_y * round(d.y / P.len_y);
    }
    return d;
}

// The cells to visit around point x (its cell c) within r, as [lo_x, hi_x, lo_y, hi_y].
fn cells_near(c: vec2<i32>, x: vec2<f32>, r: f32) -> vec4<i32> {
    let sx = span(c.x, x.x, r, P.min_x, P.scale_x, P.reach_x);
    let sy = span(c.y, x.y, r, P.min_y, P.scale_y, P.reach_y);
    return vec4<i32>(sx.x, sx.y, sy.x, sy.y);
}

// The slots [s0, s1) of cell (cx, cy) offset by (ox, oy) from c; empty where none.
fn cell_range(c: vec2<i32>, ox: i32, oy: i32) -> vec2<u32> {
    let cx = wrap_cell(c.x + ox, P.ncx, P.periodic_x);
    let cy = wrap_cell(c.y + oy, P.ncy, P.periodic_y);
    if cx < 0 || cy < 0 {
        return vec2<u32>(0u, 0u);
    }
    let k = u32(cy) * P.ncx + u32(cx);
    return vec2<u32>(cell_start[k], cell_start[k + 1u]);
}

fn pressure(d: f32) -> f32 {
    return P.c0 * P.c0 * d;
}

fn volume(mass: f32, d: f32, m: u32) -> f32 {
    if kind_of(m) == WALL {
        return mass / P.rho0;
    }
    return mass / (P.rho0 + d);
}

fn normal(x: vec2<f32>) -> vec2<f32> {
    let mi = mirror(x);
    let n = mi - x;
    let n2 = dot(n, n);
    if n2 > 0.0 {
        return n * inverseSqrt(n2);
    }
    return vec2<f32>(0.0);
}

fn mirror(x: vec2<f32>) -> vec2<f32> {
    var m = x;
    if x.x < P.wall_x0 {
        m.x = 2.0 * P.wall_x0 - x.x;
    } else if x.x > P.wall_x1 {
        m.x = 2.0 * P.wall_x1 - x.x;
    }
    if x.y < P.wall_y0 {
        m.y = 2.0 * P.wall_y0 - x.y;
    } else if x.y > P.wall_y1 {
        m.y = 2.0 * P.wall_y1 - x.y;
    }
    return m;
}

// ---- The sort by cell ----------------------------------------------------------------------

@compute @workgroup_size(64)
fn key(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if i >= P.n {
        return;
    }
    var p = parts[i].pos;
    // Periodic axes: positions back into the period.
    if P.periodic_x != 0u {
        if p.x < P.min_x {
            p.x += P.len_x;
        } else if p.x >= P.min_x + P.len_x {
            p.x -= P.len_x;
        }
    }
    if P.periodic_y != 0u {
        if p.y < P.min_y {
            p.y += P.len_y;
        } else if p.y >= P.min_y + P.len_y {
            p.y -= P.len_y;
        }
    }
    parts[i].pos = p;
    let c = cell_of(p);
    let k = u32(c.y) * P.ncx + u32(c.x);
    sortkey[i] = vec2<u32>(k, atomicAdd(&cell_count[k], 1u));
}

var<workgroup> scan_tmp: array<u32, 256>;

// In-place inclusive scan of scan_tmp by the workgroup (Hillis-Steele).
fn scan_workgroup(t: u32) {
    for (var off = 1u; off < 256u; off *= 2u) {
        workgroupBarrier();
        var v = 0u;
        if t >= off {
            v = scan_tmp[t - off];
        }
        workgroupBarrier();
        scan_tmp[t] += v;
    }
    workgroupBarrier();
}

// cell_start[i] = the exclusive scan of the counts within each block of 256; blocks[w] its total.
@compute @workgroup_size(256)
fn scan_local(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(local_invocation_id) lid: vec3<u32>, @builtin(workgroup_id) wid: vec3<u32>) {
    let i = gid.x;
    let t = lid.x;
    var v = 0u;
    if i <= P.n_cells {
        v = atomicLoad(&cell_count[i]);
    }
    scan_tmp[t] = v;
    scan_workgroup(t);
    if i <= P.n_cells {
        cell_start[i] = scan_tmp[t] - v;
    }
    if t == 255u {
        blocks[wid.x] = scan_tmp[255];
    }
}

// The blocks' totals into their exclusive scan, in one workgroup (each thread a run of them).
@compute @workgroup_size(256)
fn scan_top(@builtin(local_invocation_id) lid: vec3<u32>) {
    let t = lid.x;
    let per = (P.n_blocks + 255u) / 256u;
    let b0 = t * per;
    let b1 = min(b0 + per, P.n_blocks);
    var sum = 0u;
    for (var b = b0; b < b1; b++) {
        sum += blocks[b];
    }
    scan_tmp[t] = sum;
    scan_workgroup(t);
    var run = scan_tmp[t] - sum;
    for (var b = b0; b < b1; b++) {
        let v = blocks[b];
        blocks[b] = run;
        run += v;
    }
}

@compute @workgroup_size(256)
fn scan_add(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(workgroup_id) wid: vec3<u32>) {
    let i = gid.x;
    if i <= P.n_cells {
        cell_start[i] += blocks[wid.x];
    }
}

@compute @workgroup_size(64)
fn scatter(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if i >= P.n {
        return;
    }
    let k = sortkey[i];
    sortbuf[cell_start[k.x] + k.y] = i;
}

// Each particle's place: its cell's start plus the particles of the cell before it in the
// present order (the scatter's order within a cell depends on the atomics; this does not).
@compute @workgroup_size(64)
fn rank(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if i >= P.n {
        return;
    }
    let c = sortkey[i].x;
    let s0 = cell_start[c];
    let s1 = cell_start[c + 1u];
    var before = 0u;
    for (var s = s0; s < s1; s++) {
        if sortbuf[s] < i {
            before += 1u;
        }
    }
    sortbuf[P.n + s0 + before] = i;
}

@compute @workgroup_size(64)
fn gather(@builtin(global_invocation_id) gid: vec3<u32>) {
    let k = gid.x;
    if k >= P.n {
        return;
    }
    let src = sortbuf[P.n + k];
    let q = parts[src];
    parts_b[k] = q;
    balance_sorted[k] = balance[src];
    pos0[k] = q.pos;
    pflags[k] = q.flags & ~TENSILE;
    dev[k] = q.dev;
    st[k] = vec4<f32>(pressure(q.dev) + P.pbg, q.vel, volume(q.mass, q.dev, q.flags));
}

// ---- Pass 1 at the step's start (pairs.rs `build`, walls.rs `extrapolate`) -----------------

fn min_eigenvalue(m: vec3<f32>) -> f32 {
    let mean = 0.5 * (m.x + m.z);
    let d = sqrt(0.25 * (m.x - m.z) * (m.x - m.z) + m.y * m.y);
    return mean - d;
}

fn renormalise(m: vec3<f32>, s: vec2<f32>) -> vec2<f32> {
    let det = m.x * m.z - m.y * m.y;
    if abs(det) < 0.25 {
        return s;
    }
    let inv = 1.0 / det;
    return vec2<f32>(inv * (m.z * s.x - m.y * s.y), inv * (m.x * s.y - m.y * s.x));
}

fn gradient_sums(a: u32) -> vec4<f32> {
    let xa = pos0[a];
    let c = cell_of(xa);
    let bl = cells_near(c, xa, 2.0 * P.h);
    let da = dev[a];
    var shep = kernel_w0() * st[a].w;
    var mm = vec3<f32>(0.0);
    var s = vec2<f32>(0.0);
    for (var oy = bl.z; oy <= bl.w; oy++) {
        for (var ox = bl.x; ox <= bl.y; ox++) {
            let rg = cell_range(c, ox, oy);
            for (var b = rg.x; b < rg.y; b++) {
                if b == a {
                    continue;
                }
                let r = delta(xa, pos0[b]);
                let r2 = dot(r, r);
                if r2 >= 4.0 * P.h * P.h {
                    continue;
                }
                let wf = kernel_wf(sqrt(r2));
                let vb = st[b].w;
                let fvol = wf.y * vb;
                shep += wf.x * vb;
                mm -= vec3<f32>(r.x * r.x, r.x * r.y, r.y * r.y) * fvol;
                s += (dev[b] - da) * fvol * r;
            }
        }
    }
    var g = vec2<f32>(0.0);
    if P.diff_kind == 2u {
        g = renormalise(mm, s);
    }
    let lambda = min_eigenvalue(mm);
    var e = shep / P.lattice_shepard - 1.0;
    if lambda < FULL_SUPPORT_EIGENVALUE {
        e = max(e, 0.0);
    }
    return vec4<f32>(g, lambda, e);
}

// A wall particle's [p, d, u, v] from its fluid neighbours (walls.rs `extrapolate`).
fn extrapolate(w: u32) -> vec4<f32> {
    let xw = pos0[w];
    let c = cell_of(xw);
    let bl = cells_near(c, xw, 2.0 * P.h);
    var sw = 0.0;
    var sp = 0.0;
    var sv = vec2<f32>(0.0);
    for (var oy = bl.z; oy <= bl.w; oy++) {
        for (var ox = bl.x; ox <= bl.y; ox++) {
            let rg = cell_range(c, ox, oy);
            for (var f = rg.x; f < rg.y; f++) {
                if f == w || !fluid_like(pflags[f]) {
                    continue;
                }
                let r = delta(xw, pos0[f]);
                let r2 = dot(r, r);
                if r2 >= 4.0 * P.h * P.h {
                    continue;
                }
                let wk = kernel_wf(sqrt(r2)).x;
                let sf = st[f];
                sw += wk;
                sp += (sf.x - P.pbg + (P.rho0 + dev[f]) * (P.gx * r.x + P.gy * r.y)) * wk;
                sv += sf.yz * wk;
            }
        }
    }
    if sw <= 0.0 {
        return vec4<f32>(0.0);
    }
    let p = max(sp / sw, -P.pbg);
    var u = sv / sw;
    if (pflags[w] & NO_SLIP) != 0u {
        // The fluid's velocity at the mirror point, a weighted least-squares linear fit
        // (offsets in units of h for the f32 normal equations).
        let mp = mirror(xw);
        let cm = cell_of(mp);
        let bm = cells_near(cm, mp, 2.0 * P.h);
        var m0 = 0.0;
        var m1 = 0.0;
        var m2 = 0.0;
        var m3 = 0.0;
        var m4 = 0.0;
        var m5 = 0.0;
        var bu = vec3<f32>(0.0);
        var bv = vec3<f32>(0.0);
        for (var oy = bm.z; oy <= bm.w; oy++) {
            for (var ox = bm.x; ox <= bm.y; ox++) {
                let rg = cell_range(cm, ox, oy);
                for (var f = rg.x; f < rg.y; f++) {
                    if !fluid_like(pflags[f]) {
                        continue;
                    }
                    let r = delta(mp, pos0[f]);
                    let r2 = dot(r, r);
                    if r2 >= 4.0 * P.h * P.h {
                        continue;
                    }
                    let wt = kernel_wf(sqrt(r2)).x * st[f].w;
                    let d = -r * P.inv_h;
                    let e = vec3<f32>(1.0, d.x, d.y);
                    m0 += wt;
                    m1 += wt * d.x;
                    m2 += wt * d.y;
                    m3 += wt * d.x * d.x;
                    m4 += wt * d.x * d.y;
                    m5 += wt * d.y * d.y;
                    bu += wt * st[f].y * e;
                    bv += wt * st[f].z * e;
                }
            }
        }
        if m0 <= 0.0 {
            u = vec2<f32>(0.0);
        } else {
            let k0 = m3 * m5 - m4 * m4;
            let k1 = m2 * m4 - m1 * m5;
            let k2 = m1 * m4 - m2 * m3;
            let det = m0 * k0 + m1 * k1 + m2 * k2;
            let scale = m0 * (m3 + m5) * (m3 + m5);
            if det > 1e-3 * scale {
                u = -vec2<f32>(dot(vec3<f32>(k0, k1, k2), bu), dot(vec3<f32>(k0, k1, k2), bv)) / det;
            } else {
                u = -vec2<f32>(bu.x, bv.x) / m0;
            }
        }
    }
    return vec4<f32>(p, p / (P.c0 * P.c0), u);
}

@compute @workgroup_size(64)
fn pass1(@builtin(global_invocation_id) gid: vec3<u32>) {
    let a = gid.x;
    if a >= P.n {
        return;
    }
    if kind_of(pflags[a]) == WALL {
        aux[a] = extrapolate(a);
    } else {
        aux[a] = gradient_sums(a);
    }
}

@compute @workgroup_size(64)
fn walls_apply(@builtin(global_invocation_id) gid: vec3<u32>) {
    let w = gid.x;
    if w >= P.n || kind_of(pflags[w]) != WALL {
        return;
    }
    let x = aux[w];
    parts[w].dev = x.y;
    parts[w].vel = x.zw;
    dev[w] = x.y;
    st[w] = vec4<f32>(x.x + P.pbg, x.zw, st[w].w);
}

// The fluid's tensile switch and volume relaxation for the step (pairs.rs `finish`).
@compute @workgroup_size(64)
fn finish(@builtin(global_invocation_id) gid: vec3<u32>) {
    let a = gid.x;
    if a >= P.n || kind_of(pflags[a]) != FLUID {
        return;
    }
    let ga = aux[a];
    if P.tensile_switch != 0u && ga.z >= INTERIOR_EIGENVALUE {
        pflags[a] |= TENSILE;
    }
    var relax = 0.0;
    if P.volume_rate > 0.0 {
        let xa = pos0[a];
        let c = cell_of(xa);
        let bl = cells_near(c, xa, 2.0 * P.h);
        let w0 = kernel_w0() * st[a].w;
        var e_sum = ga.w * w0;
        var w_sum = w0;
        for (var oy = bl.z; oy <= bl.w; oy++) {
            for (var ox = bl.x; ox <= bl.y; ox++) {
                let rg = cell_range(c, ox, oy);
                for (var b = rg.x; b < rg.y; b++) {
                    if b == a || !fluid_like(pflags[b]) {
                        continue;
                    }
                    let r = delta(xa, pos0[b]);
                    let r2 = dot(r, r);
                    if r2 >= 4.0 * P.h * P.h {
                        continue;
                    }
                    let wv = kernel_wf(sqrt(r2)).x * st[b].w;
                    e_sum += aux[b].w * wv;
                    w_sum += wv;
                }
            }
        }
        relax = P.volume_rate * e_sum / w_sum;
    }
    rates[a].w = relax;
}

// ---- An acoustic sub-step (dual.rs `acoustic_substep`, acoustic.rs) -------------------------

@compute @workgroup_size(64)
fn drift(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if i >= P.n {
        return;
    }
    var q = parts[i];
    if kind_of(q.flags) == FLUID {
        q.pos += 0.5 * P.dt * q.vel;
        q.dev += 0.5 * P.dt * q.drho;
        parts[i].pos = q.pos;
        parts[i].dev = q.dev;
    }
    dev[i] = q.dev;
    st[i] = vec4<f32>(pressure(q.dev) + P.pbg, q.vel, volume(q.mass, q.dev, q.flags));
}

// b's flags as a pair carries them.
fn pair_flags(mb: u32) -> u32 {
    var f = 0u;
    if fluid_like(mb) {
        f |= P_FLUID | P_VISCOUS;
    }
    if (mb & NO_SLIP) != 0u {
        f |= P_VISCOUS;
    }
    if kind_of(mb) != OUTFLOW || P.tensile_at_outflow != 0u {
        f |= P_SWITCHED;
    }
    return f;
}

// The frozen pairs of the step (pairs.rs `build`): a fluid particle's neighbours within 2h,
// a wall's fluid-like ones, none for buffers; counted past the capacity.
@compute @workgroup_size(64)
fn pairs_build(@builtin(global_invocation_id) gid: vec3<u32>) {
    let a = gid.x;
    if a >= P.n {
        return;
    }
    let ka = kind_of(pflags[a]);
    var count = 0u;
    if ka == FLUID || ka == WALL {
        let xa = pos0[a];
        let c = cell_of(xa);
        let bl = cells_near(c, xa, 2.0 * P.h);
        let base = a * P.pair_cap;
        for (var oy = bl.z; oy <= bl.w; oy++) {
            for (var ox = bl.x; ox <= bl.y; ox++) {
                let rg = cell_range(c, ox, oy);
                for (var b = rg.x; b < rg.y; b++) {
                    let mb = pflags[b];
                    if b == a || (ka == WALL && !fluid_like(mb)) {
                        continue;
                    }
                    let r = delta(xa, pos0[b]);
                    let r2 = dot(r, r);
                    if r2 >= 4.0 * P.h * P.h {
                        continue;
                    }
                    if count < P.pair_cap {
                        let wf = kernel_wf(sqrt(r2));
                        var k = wf.y;
                        if ka == WALL {
                            k = wf.x;
                        }
                        pairs[base + count] = Pair(b | pair_flags(mb), r.x, r.y, k);
                    }
                    count += 1u;
                }
            }
        }
    }
    pair_count[a] = count;
}

// A wall's pressure sums over one fluid-like neighbour f at r_wf with weight w.
fn wall_pair(f: u32, r: vec2<f32>, w: f32, acc: ptr<function, vec2<f32>>) {
    (*acc).x += (st[f].x - P.pbg + (P.rho0 + dev[f]) * (P.gx * r.x + P.gy * r.y)) * w;
    (*acc).y += w;
}

@compute @workgroup_size(64)
fn wall_pressure(@builtin(global_invocation_id) gid: vec3<u32>) {
    let w = gid.x;
    if w >= P.n || kind_of(pflags[w]) != WALL {
        return;
    }
    var acc = vec2<f32>(0.0);
    let count = pair_count[w];
    if count <= P.pair_cap {
        let base = w * P.pair_cap;
        for (var i = 0u; i < count; i++) {
            let q = pairs[base + i];
            wall_pair(q.b & P_INDEX, vec2<f32>(q.rx, q.ry), q.k, &acc);
        }
    } else {
        let xw = pos0[w];
        let c = cell_of(xw);
        let bl = cells_near(c, xw, 2.0 * P.h);
        for (var oy = bl.z; oy <= bl.w; oy++) {
            for (var ox = bl.x; ox <= bl.y; ox++) {
                let rg = cell_range(c, ox, oy);
                for (var f = rg.x; f < rg.y; f++) {
                    if f == w || !fluid_like(pflags[f]) {
                        continue;
                    }
                    let r = delta(xw, pos0[f]);
                    let r2 = dot(r, r);
                    if r2 >= 4.0 * P.h * P.h {
                        continue;
                    }
                    wall_pair(f, r, kernel_wf(sqrt(r2)).x, &acc);
                }
            }
        }
    }
    var p = 0.0;
    if acc.y > 0.0 {
        p = max(acc.x / acc.y, -P.pbg);
    }
    let d = p / (P.c0 * P.c0);
    parts[w].dev = d;
    dev[w] = d;
    st[w].x = p + P.pbg;
}

// The momentum sums of fluid a (state sa, density rho_a, tensile switch on or not) over one
// neighbour b with flags fl at r_ab with F_ab = f.
fn momentum_pair(sa: vec4<f32>, rho_a: f32, tensile: bool, b: u32, fl: u32, r: vec2<f32>, f: f32, fp: ptr<function, vec2<f32>>, fv: ptr<function, vec2<f32>>) {
    let sb = st[b];
    let fvol = f * sb.w;
    var pab: f32;
    if (fl & P_FLUID) != 0u {
        if tensile && (fl & P_SWITCHED) != 0u && sa.x < 0.0 {
            pab = sb.x - sa.x;
        } else {
            pab = sa.x + sb.x;
        }
    } else {
        let nb = normal(pos0[b]);
        pab = max(max(sa.x, 0.0) + sb.x, P.rho0 * P.c0 * (-(sa.y * nb.x + sa.z * nb.y)));
    }
    *fp += pab * fvol * r;
    if (fl & P_VISCOUS) != 0u {
        if P.visc_kind == 1u {
            *fv += (rho_a + P.rho0 + dev[b]) * fvol * (sa.yz - sb.yz);
        } else {
            let k = f / (dot(r, r) + P.eta2);
            *fv += -dot(sb.yz - sa.yz, r) * k * sb.w * r;
        }
    }
}

@compute @workgroup_size(64)
fn momentum(@builtin(global_invocation_id) gid: vec3<u32>) {
    let a = gid.x;
    if a >= P.n {
        return;
    }
    let ma = pflags[a];
    if kind_of(ma) != FLUID {
        rates[a] = vec4<f32>(0.0, 0.0, rates[a].z, rates[a].w);
        return;
    }
    let sa = st[a];
    let rho_a = P.rho0 + dev[a];
    let tensile = (ma & TENSILE) != 0u;
    var fp = vec2<f32>(0.0);
    var fv = vec2<f32>(0.0);
    let count = pair_count[a];
    if count <= P.pair_cap {
        let base = a * P.pair_cap;
        for (var i = 0u; i < count; i++) {
            let q = pairs[base + i];
            momentum_pair(sa, rho_a, tensile, q.b & P_INDEX, q.b, vec2<f32>(q.rx, q.ry), q.k, &fp, &fv);
        }
    } else {
        let xa = pos0[a];
        let c = cell_of(xa);
        let bl = cells_near(c, xa, 2.0 * P.h);
        for (var oy = bl.z; oy <= bl.w; oy++) {
            for (var ox = bl.x; ox <= bl.y; ox++) {
                let rg = cell_range(c, ox, oy);
                for (var b = rg.x; b < rg.y; b++) {
                    if b == a {
                        continue;
                    }
                    let r = delta(xa, pos0[b]);
                    let r2 = dot(r, r);
                    if r2 >= 4.0 * P.h * P.h {
                        continue;
                    }
                    momentum_pair(sa, rho_a, tensile, b, pair_flags(pflags[b]), r, kernel_wf(sqrt(r2)).y, &fp, &fv);
                }
            }
        }
    }
    var visc: f32;
    if P.visc_kind == 1u {
        visc = P.visc_coef / rho_a;
    } else {
        visc = P.visc_coef * P.rho0 / rho_a;
    }
    let acc = -fp / rho_a + visc * fv + vec2<f32>(P.gx, P.gy) + balance_sorted[a];
    rates[a] = vec4<f32>(acc, rates[a].z, rates[a].w);
}

@compute @workgroup_size(64)
fn kick(@builtin(global_invocation_id) gid: vec3<u32>) {
    let a = gid.x;
    if a >= P.n || kind_of(pflags[a]) != FLUID {
        return;
    }
    let vel = parts[a].vel + P.dt * rates[a].xy;
    parts[a].vel = vel;
    parts[a].pos += 0.5 * P.dt * vel;
    st[a] = vec4<f32>(st[a].x, vel, st[a].w);
}

// The continuity sums of fluid a (state sa, departure da, gradient ga) over one neighbour b
// with flags fl at r_ab with F_ab = f: [div, diff].
fn continuity_pair(sa: vec4<f32>, da: f32, ga: vec2<f32>, b: u32, fl: u32, r: vec2<f32>, f: f32, acc: ptr<function, vec2<f32>>) {
    let sb = st[b];
    if (fl & P_FLUID) != 0u {
        (*acc).x += dot(sb.yz - sa.yz, r) * f * sb.w;
        if P.diff_kind != 0u {
            var cab = 0.0;
            if P.diff_kind == 2u {
                cab = dot(ga + aux[b].xy, r) * f;
            }
            (*acc).y -= (2.0 * (dev[b] - da) * f + cab) * sb.w;
        }
    } else {
        (*acc).x -= dot(sa.yz, r) * f * sb.w;
    }
}

@compute @workgroup_size(64)
fn continuity(@builtin(global_invocation_id) gid: vec3<u32>) {
    let a = gid.x;
    if a >= P.n || kind_of(pflags[a]) != FLUID {
        return;
    }
    let sa = st[a];
    let da = dev[a];
    let ga = aux[a].xy;
    var acc = vec2<f32>(0.0);
    let count = pair_count[a];
    if count <= P.pair_cap {
        let base = a * P.pair_cap;
        for (var i = 0u; i < count; i++) {
            let q = pairs[base + i];
            continuity_pair(sa, da, ga, q.b & P_INDEX, q.b, vec2<f32>(q.rx, q.ry), q.k, &acc);
        }
    } else {
        let xa = pos0[a];
        let c = cell_of(xa);
        let bl = cells_near(c, xa, 2.0 * P.h);
        for (var oy = bl.z; oy <= bl.w; oy++) {
            for (var ox = bl.x; ox <= bl.y; ox++) {
                let rg = cell_range(c, ox, oy);
                for (var b = rg.x; b < rg.y; b++) {
                    if b == a {
                        continue;
                    }
                    let r = delta(xa, pos0[b]);
                    let r2 = dot(r, r);
                    if r2 >= 4.0 * P.h * P.h {
                        continue;
                    }
                    continuity_pair(sa, da, ga, b, pair_flags(pflags[b]), r, kernel_wf(sqrt(r2)).y, &acc);
                }
            }
        }
    }
    let rho_a = P.rho0 + da;
    rates[a].z = -rho_a * acc.x + P.diff_coef * acc.y + rho_a * rates[a].w;
}

// Puts a fluid particle a step carried past a wall line back on it (step.rs `hold_off`).
fn hold_off(i: u32) {
    var q = parts[i];
    let inside = q.pos.x >= P.wall_x0 && q.pos.x <= P.wall_x1 && q.pos.y >= P.wall_y0 && q.pos.y <= P.wall_y1;
    if inside {
        return;
    }
    let cx = clamp(q.pos.x, P.wall_x0, P.wall_x1);
    let cy = clamp(q.pos.y, P.wall_y0, P.wall_y1);
    if cx != q.pos.x {
        if cx == P.wall_x0 {
            q.vel.x = max(q.vel.x, 0.0);
        } else {
            q.vel.x = min(q.vel.x, 0.0);
        }
    }
    if cy != q.pos.y {
        if cy == P.wall_y0 {
            q.vel.y = max(q.vel.y, 0.0);
        } else {
            q.vel.y = min(q.vel.y, 0.0);
        }
    }
    parts[i].pos = vec2<f32>(cx, cy);
    parts[i].vel = q.vel;
    atomicAdd(&result[R_CONTACTS], 1u);
}

@compute @workgroup_size(64)
fn density(@builtin(global_invocation_id) gid: vec3<u32>) {
    let a = gid.x;
    if a >= P.n || kind_of(pflags[a]) != FLUID {
        return;
    }
    let r = rates[a].z;
    parts[a].dev += 0.5 * P.dt * r;
    parts[a].drho = r;
    hold_off(a);
}

// ---- After the sub-steps --------------------------------------------------------------------

fn max_bits(slot: u32, v: f32) {
    atomicMax(&result[slot], bitcast<u32>(max(v, 0.0)));
}

@compute @workgroup_size(64)
fn speed(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if i >= P.n || kind_of(pflags[i]) == WALL {
        return;
    }
    let v = parts[i].vel;
    let a = rates[i].xy;
    max_bits(R_V2, dot(v, v));
    max_bits(R_A2, dot(a, a));
}

// Particle shifting (equations.rs `shifting`) at the current positions.
@compute @workgroup_size(64)
fn shift_compute(@builtin(global_invocation_id) gid: vec3<u32>) {
    let a = gid.x;
    if a >= P.n {
        return;
    }
    if kind_of(pflags[a]) != FLUID {
        shift[a] = vec2<f32>(0.0);
        return;
    }
    let qa = parts[a];
    let xa = qa.pos;
    let c = cell_of(pos0[a]);
    let bl = cells_near(c, xa, 2.0 * P.h + P.half_skin);
    let inv_wdx = 1.0 / kernel_wf(P.dx).x;
    var shep = kernel_w0() * volume(qa.mass, qa.dev, qa.flags);
    var s = vec2<f32>(0.0);
    var near_buffer = false;
    for (var oy = bl.z; oy <= bl.w; oy++) {
        for (var ox = bl.x; ox <= bl.y; ox++) {
            let rg = cell_range(c, ox, oy);
            for (var b = rg.x; b < rg.y; b++) {
                if b == a {
                    continue;
                }
                let qb = parts[b];
                let r = delta(xa, qb.pos);
                let r2 = dot(r, r);
                if r2 >= 4.0 * P.h * P.h {
                    continue;
                }
                let k = kind_of(qb.flags);
                near_buffer = near_buffer || k == 2u || k == OUTFLOW;
                let wf = kernel_wf(sqrt(r2));
                let vb = volume(qb.mass, qb.dev, qb.flags);
                shep += wf.x * vb;
                let q = wf.x * inv_wdx;
                s += (1.0 + 0.2 * q * q * q * q) * wf.y * vb * r;
            }
        }
    }
    if shep < 0.95 || near_buffer {
        shift[a] = vec2<f32>(0.0);
        return;
    }
    let v_max = sqrt(bitcast<f32>(atomicLoad(&result[R_V2])));
    let coef = -P.shift_k * P.dt_adv * v_max * P.inv_h * 4.0 * P.h * P.h;
    let d = coef * s;
    let len = length(d);
    let limit = 0.05 * P.dx;
    if len > limit {
        shift[a] = d * (limit / len);
    } else {
        shift[a] = d;
    }
}

@compute @workgroup_size(64)
fn shift_apply(@builtin(global_invocation_id) gid: vec3<u32>) {
    let a = gid.x;
    if a >= P.n || kind_of(pflags[a]) != FLUID {
        return;
    }
    parts[a].pos += shift[a];
}

@compute @workgroup_size(64)
fn hold(@builtin(global_invocation_id) gid: vec3<u32>) {
    let a = gid.x;
    if a >= P.n || kind_of(pflags[a]) != FLUID {
        return;
    }
    hold_off(a);
}

fn finite(x: f32) -> bool {
    return x == x && abs(x) <= 3.0e38;
}

// The stability check (checks.rs) and the next step's largest |v|.
@compute @workgroup_size(64)
fn check(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if i >= P.n {
        return;
    }
    let q = parts[i];
    if kind_of(q.flags) == WALL {
        return;
    }
    max_bits(R_V2_END, dot(q.vel, q.vel));
    if kind_of(q.flags) != FLUID {
        return;
    }
    atomicAdd(&result[R_FLUID], 1u);
    let ok_values = finite(q.pos.x) && finite(q.pos.y) && finite(q.vel.x) && finite(q.vel.y) && finite(q.dev);
    let moved = length(delta(q.pos, pos0[i]));
    let escaped = (q.pos.x < P.dom_x0 && (P.closed & 1u) != 0u) || (q.pos.x > P.dom_x1 && (P.closed & 2u) != 0u)
        || (q.pos.y < P.dom_y0 && (P.closed & 4u) != 0u) || (q.pos.y > P.dom_y1 && (P.closed & 8u) != 0u);
    if !ok_values || abs(q.dev) > MAX_DENSITY_ERROR * P.rho0 || moved > P.half_skin || escaped {
        atomicAdd(&result[R_BAD], 1u);
        atomicMin(&result[R_BAD_ID], q.id);
    }
}
