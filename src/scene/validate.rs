//! Physical and numerical sanity checks of a deserialised scene, run before any particle is
//! made, so that a bad setting fails at once with a message saying what is allowed instead of
//! blowing up (or silently misbehaving) mid-run.

use super::schema::{Scene, Side};

/// Most particles (fluid and walls) a scene may ask for: beyond this a run would exhaust memory
/// or take days, which is nearly always a typo in `resolution.dx`.
pub const MAX_PARTICLES: f64 = 20.0e6;

/// Relative slack of the "whole number of dx" and "deep enough" comparisons.
const REL_TOL: f64 = 1e-6;

type Invalid = (String, String);

fn bad(field: &str, message: String) -> Result<(), Invalid> {
    Err((field.to_string(), message))
}

/// `finite > 0`, written so that NaN fails.
fn positive(v: f64) -> bool {
    v.is_finite() && v > 0.0
}

fn side_name(s: Side) -> &'static str {
    match s {
        Side::NoSlip => "no-slip",
        Side::FreeSlip => "free-slip",
        Side::Periodic => "periodic",
        Side::None => "none",
        Side::Open => "open",
    }
}

/// A derived length for display, rounded to the nanometre and without a negative zero: sums
/// and products of the scene's lengths land a few 1e-17 m off the number a user would write
/// (0.0133, not 0.013300000000000001; a slot centred on 0 at -1.4e-17 m showed as "-0.000").
pub fn nm(v: f64) -> f64 {
    (v * 1e9).round() / 1e9 + 0.0
}

/// The smoothing lengths over particle spacing a scene may use.
pub const H_OVER_DX: [f64; 2] = [1.0, 3.0];

/// The shortest period a periodic axis takes for kernel support 2h = `support`: the neighbour
/// grid needs three cells of the interaction range 2h + skin, the skin at most h / 2
/// (sph/solver/step.rs), so 3 x 2.5 h.
pub fn min_periodic_length(support: f64) -> f64 {
    3.0 * 1.25 * support
}

/// Dummy-particle layers a wall needs to cover the kernel support 2h.
pub fn layers_needed(dx: f64, support: f64) -> usize {
    (support / dx * (1.0 - REL_TOL)).ceil().max(1.0) as usize
}

/// Checks `scene`; on the first problem returns (dotted field, message saying what is allowed).
pub fn validate(scene: &Scene) -> Result<(), (String, String)> {
    if scene.name.trim().is_empty() {
        bad("name", "must not be empty".into())?;
    }
    validate_marks(scene)?;

    // Resolution: everything else is measured in dx and h.
    let res = &scene.resolution;
    let dx = res.dx;
    if !positive(dx) {
        bad("resolution.dx", format!("must be > 0 (got {dx})"))?;
    }
    if !(H_OVER_DX[0]..=H_OVER_DX[1]).contains(&res.h_over_dx) {
        bad(
            "resolution.h_over_dx",
            format!("must be in [{}, {}] (got {})", H_OVER_DX[0], H_OVER_DX[1], res.h_over_dx),
        )?;
    }
    let support = scene.support();

    // Domain.
    let d = &scene.domain;
    for (field, [lo, hi]) in [("domain.x", d.x), ("domain.y", d.y)] {
        if !(lo.is_finite() && hi.is_finite() && lo < hi) {
            bad(field, format!("must be [min, max], finite, with min < max (got [{lo}, {hi}])"))?;
        }
    }
    for (a, b, fa, fb) in
        [(d.left, d.right, "domain.left", "domain.right"), (d.bottom, d.top, "domain.bottom", "domain.top")]
    {
        if (a == Side::Periodic) != (b == Side::Periodic) {
            let (field, other, got) = if a == Side::Periodic { (fb, fa, b) } else { (fa, fb, a) };
            bad(
                field,
                format!(
                    "must be \"periodic\" because {other} is: periodic sides come in pairs \
                     (got \"{}\")",
                    side_name(got)
                ),
            )?;
        }
    }
    for (field, [lo, hi], side) in [("domain.x", d.x, d.left), ("domain.y", d.y, d.bottom)] {
        if side != Side::Periodic {
            continue;
        }
        let len = hi - lo;
        let n = len / dx;
        if (n - n.round()).abs() > REL_TOL * n.max(1.0) {
            bad(
                field,
                format!("a periodic length must be a whole number of dx = {dx} m: {len} m is {n:.4} dx"),
            )?;
        }
        let need = min_periodic_length(support);
        if len < need * (1.0 - REL_TOL) {
            bad(
                field,
                format!(
                    "a periodic length must be at least 3 neighbour ranges, 3 * 2.5h = {} m \
                     (got {len} m)",
                    nm(need)
                ),
            )?;
        }
    }
    let need = layers_needed(dx, support);
    // Wall layers are also the buffer layers of open sides.
    let any_wall = [d.left, d.right, d.bottom, d.top].into_iter().any(|s| s.is_wall() || s == Side::Open);
    if let Some(n) = d.wall_layers
        && any_wall
        && (n as f64) * dx < support * (1.0 - REL_TOL)
    {
        bad(
            "domain.wall_layers",
            format!(
                "walls and buffers must be at least the kernel support 2h = {} m deep: \
                 need >= {need} layers of dx = {dx} m (got {n})",
                nm(support)
            ),
        )?;
    }
    validate_zones(scene)?;
    validate_jet(scene)?;
    let k = scene.physics.shifting_strength;
    if !(k.is_finite() && k > 0.0 && k <= 100.0) {
        bad("physics.shifting_strength", format!("must be > 0 and <= 100 (got {k})"))?;
    }
    let tau = scene.physics.volume_relaxation;
    if !(tau.is_finite() && (tau == 0.0 || tau >= 10.0)) {
        bad(
            "physics.volume_relaxation",
            format!("must be 0 (off) or at least 10 acoustic times h / c0 (got {tau})"),
        )?;
    }
    let gamma = scene.physics.acoustic_damping;
    if !(gamma.is_finite() && (0.0..=1000.0).contains(&gamma)) {
        bad("physics.acoustic_damping", format!("must be >= 0 and <= 1000 per second (got {gamma})"))?;
    }
    let sides = [d.left, d.right, d.bottom, d.top];
    if gamma > 0.0 && sides.contains(&Side::Periodic) {
        bad(
            "physics.acoustic_damping",
            "must be 0 with a periodic side: its grid's potential holds at walls, open sides and the free surface"
                .to_string(),
        )?;
    }
    if gamma > 0.0 && !sides.iter().any(|s| matches!(s, Side::None | Side::Open)) {
        bad(
            "physics.acoustic_damping",
            "must be 0 in a closed box: its grid's potential needs a free surface or an open side"
                .to_string(),
        )?;
    }
    let pb = scene.physics.background_pressure;
    if !(pb.is_finite() && pb >= 0.0) {
        bad("physics.background_pressure", format!("must be >= 0 Pa (got {pb})"))?;
    }
    if pb > 0.0 && scene.physics.free_surface {
        bad(
            "physics.background_pressure",
            format!(
                "must be 0 with physics.free_surface = true: a free surface stays at zero pressure (got {pb})"
            ),
        )?;
    }
    if scene.physics.free_surface && d.top != Side::None {
        bad(
            "domain.top",
            format!(
                "must be \"none\" with physics.free_surface = true: a free surface needs open \
                 air above (got \"{}\")",
                side_name(d.top)
            ),
        )?;
    }

    // Particle count, walls included: catches a dx typo before allocating.
    let layers = scene.layers_depth();
    let wall = |s: Side| if s.is_wall() { layers } else { 0.0 };
    let width = d.x[1] - d.x[0] + wall(d.left) + wall(d.right);
    let height = d.y[1] - d.y[0] + wall(d.bottom) + wall(d.top);
    let count = width * height / (dx * dx);
    if count > MAX_PARTICLES {
        bad(
            "resolution.dx",
            format!(
                "dx = {dx} m gives about {count:.0} particles (domain incl. walls / dx^2); at \
                 most {MAX_PARTICLES:.0} are allowed: use a larger dx"
            ),
        )?;
    }

    // Fluid.
    let f = &scene.fluid;
    if !positive(f.rho0) {
        bad("fluid.rho0", format!("must be > 0 (got {})", f.rho0))?;
    }
    if let Some(nu) = f.nu
        && !positive(nu)
    {
        bad("fluid.nu", format!("must be > 0 when given (got {nu}); omit it to use fluid.alpha"))?;
    }
    if !(f.alpha.is_finite() && f.alpha >= 0.0) {
        bad("fluid.alpha", format!("must be >= 0 (got {})", f.alpha))?;
    }
    if !f.gravity.iter().all(|g| g.is_finite()) {
        bad("fluid.gravity", format!("must be finite (got {:?})", f.gravity))?;
    }
    if f.blocks.is_empty() {
        bad("fluid.blocks", "must hold at least one block, e.g. [{ x = [0, 1], y = [0, 0.5] }]".into())?;
    }
    let tol = 0.5 * dx;
    for (i, b) in f.blocks.iter().enumerate() {
        let field = format!("fluid.blocks[{i}]");
        for (axis, [lo, hi]) in [("x", b.x), ("y", b.y)] {
            if !(lo.is_finite() && hi.is_finite() && lo < hi) {
                bad(&field, format!("{axis} must be [min, max], finite, with min < max (got [{lo}, {hi}])"))?;
            }
        }
        let (w, h) = (b.x[1] - b.x[0], b.y[1] - b.y[0]);
        if w.min(h) < dx * (1.0 - REL_TOL) {
            bad(&field, format!("must be at least one dx = {dx} m wide and high (got {w} m x {h} m)"))?;
        }
        if b.x[0] < d.x[0] - tol || b.x[1] > d.x[1] + tol || b.y[0] < d.y[0] - tol || b.y[1] > d.y[1] + tol {
            bad(
                &field,
                format!(
                    "must lie inside the domain x = {:?}, y = {:?} (within dx/2; got x = {:?}, \
                     y = {:?})",
                    d.x, d.y, b.x, b.y
                ),
            )?;
        }
        for (j, o) in f.blocks[..i].iter().enumerate() {
            let ox = b.x[1].min(o.x[1]) - b.x[0].max(o.x[0]);
            let oy = b.y[1].min(o.y[1]) - b.y[0].max(o.y[0]);
            if ox > REL_TOL * dx && oy > REL_TOL * dx {
                bad(&field, format!("overlaps fluid.blocks[{j}]: blocks may touch but not overlap"))?;
            }
        }
    }

    // Physics.
    let p = &scene.physics;
    if !(0.0..=1.0).contains(&p.delta) {
        bad("physics.delta", format!("must be in [0, 1] (got {})", p.delta))?;
    }
    if !(p.mach_factor.is_finite() && p.mach_factor >= 1.0) {
        bad("physics.mach_factor", format!("must be >= 1 (got {})", p.mach_factor))?;
    }
    if !(p.u_ref.is_finite() && p.u_ref >= 0.0) {
        bad("physics.u_ref", format!("must be >= 0 (got {})", p.u_ref))?;
    }
    let g = scene.g();
    if !(p.u_ref > 0.0 || (p.free_surface && g > 0.0) || scene.jet.is_some()) {
        bad(
            "physics.u_ref",
            "gives no sound speed: c0 = mach_factor * max(u_ref, U_peak, sqrt(g H)) is 0; set \
             physics.u_ref > 0 (the largest expected flow speed, m/s), a [jet], or \
             physics.free_surface = true with nonzero fluid.gravity"
                .into(),
        )?;
    }

    // Time and output.
    let t = &scene.time;
    if !positive(t.t_end) {
        bad("time.t_end", format!("must be > 0 (got {})", t.t_end))?;
    }
    if let Some(cfl) = t.cfl
        && !(cfl > 0.0 && cfl <= 3.0)
    {
        bad(
            "time.cfl",
            format!(
                "must be in (0, 3] (got {cfl}); omit it for the integrator's default, {}",
                t.integrator.default_cfl()
            ),
        )?;
    }
    if let Some(td) = t.developed
        && !positive(td)
    {
        bad("time.developed", format!("must be > 0 s (got {td})"))?;
    }
    let every = scene.output.every;
    if !(every.is_finite() && every >= 0.0) {
        bad("output.every", format!("must be >= 0, 0 meaning t_end / 20 (got {every})"))?;
    }
    if !scene.init.u0.is_finite() {
        bad("init.u0", format!("must be finite (got {})", scene.init.u0))?;
    }
    Ok(())
}

/// Settings that are allowed but break a rule of the method, each as one line naming the
/// field: printed before a run so a deliberate experiment is not mistaken for a default.
pub fn warnings(scene: &Scene) -> Vec<String> {
    let mut w = Vec::new();
    let p = &scene.physics;
    if p.mach_factor < 10.0 {
        w.push(format!(
            "physics.mach_factor = {} is below 10, so the rule c0 = mach_factor * max(u_ref, U_peak, \
             sqrt(g H)) no longer keeps c0 >= 10 max|u|: density errors of order \
             (1 / mach_factor)^2 = {:.0} % are to be expected",
            p.mach_factor,
            100.0 / (p.mach_factor * p.mach_factor)
        ));
    }
    w
}

/// Fewest particle spacings across a nozzle: with fewer the jet's velocity profile is not
/// resolved (its shear layers are a kernel wide) and its momentum flux comes out wrong.
pub const MIN_SLOT_LANES: f64 = 4.0;

/// A time `t` of a list in time order from 0, after `t_prev` (which it becomes).
fn in_time_order(field: &str, t: f64, t_prev: &mut f64) -> Result<(), Invalid> {
    if !(t.is_finite() && t >= *t_prev) {
        bad(field, format!("must be >= 0 s and in time order, >= {t_prev} (got {t})"))?;
    }
    *t_prev = t;
    Ok(())
}

/// Marks: in time order from t = 0, each a box with x0 < x1 and y0 < y1 or a clear.
fn validate_marks(scene: &Scene) -> Result<(), (String, String)> {
    let mut t_prev = 0.0;
    for (i, m) in scene.marks.iter().enumerate() {
        let f = |k: &str| format!("marks[{i}].{k}");
        in_time_order(&f("t"), m.t, &mut t_prev)?;
        match (m.x, m.y, m.clear) {
            (None, None, true) => {}
            (Some(x), Some(y), false) => {
                for (k, [lo, hi]) in [("x", x), ("y", y)] {
                    if !(lo.is_finite() && hi.is_finite() && lo < hi) {
                        bad(&f(k), format!("must be [lo, hi] with lo < hi, in metres (got [{lo}, {hi}])"))?;
                    }
                }
            }
            _ => bad(&format!("marks[{i}]"), "must give both x and y (a box), or clear = true alone".into())?,
        }
    }
    Ok(())
}

/// The nozzle: a resolved slot of whole particle spacings on a side that can hold it, inside
/// its side, a schedule in time order within the allowed ranges.
fn validate_jet(scene: &Scene) -> Result<(), Invalid> {
    let Some(j) = &scene.jet else { return Ok(()) };
    let dx = scene.resolution.dx;
    let (side, extent) = scene.side_of(j.side);
    if side == Side::Periodic {
        bad(
            "jet.side",
            "a nozzle cannot be on a periodic side: use a wall, \"open\" or \"none\" side".into(),
        )?;
    }
    if !positive(j.width) {
        bad("jet.width", format!("must be > 0 m (got {})", j.width))?;
    }
    let lanes = j.width / dx;
    if lanes < MIN_SLOT_LANES * (1.0 - REL_TOL) {
        bad(
            "jet.width",
            format!(
                "{} m is {lanes:.2} particle spacings: at least {MIN_SLOT_LANES} are needed across the \
                 slot to resolve the jet (use resolution.dx <= {} m)",
                j.width,
                j.width / MIN_SLOT_LANES
            ),
        )?;
    }
    if (lanes - lanes.round()).abs() > 1e-3 * lanes {
        bad(
            "jet.width",
            format!("must be a whole number of particle spacings dx = {dx} m (got {lanes:.3} dx)"),
        )?;
    }
    let buffer = scene.layers_depth();
    let reach = scene.length_across(j.side);
    if !(j.inset.is_finite() && j.inset >= 0.0 && j.inset < reach) {
        bad(
            "jet.inset",
            format!("must be in [0, {}) m, the domain's extent across the side (got {})", nm(reach), j.inset),
        )?;
    }
    let n = j.inset / dx;
    if (n - n.round()).abs() > 1e-3 * n.max(1.0) {
        bad("jet.inset", format!("must be a whole number of particle spacings dx = {dx} m (got {n:.3} dx)"))?;
    }
    if j.inset == 0.0 && !(side.is_wall() || side == Side::Open) {
        bad(
            "jet.inset",
            format!(
                "a nozzle on a \"{}\" side must lie inside the domain: set inset >= the buffer depth {} m",
                side_name(side),
                nm(buffer)
            ),
        )?;
    }
    if j.inset > 0.0 && j.inset < buffer * (1.0 - REL_TOL) {
        bad(
            "jet.inset",
            format!(
                "an inset nozzle's buffer must lie inside the domain: need >= {} m (got {})",
                nm(buffer),
                j.inset
            ),
        )?;
    }
    let Some(limits) = scene.jet_limits() else { return Ok(()) };
    let [lo, hi] = limits.position;
    if lo > hi + 1e-9 {
        let room = nm((hi - lo) + j.width);
        bad(
            "jet.width",
            format!(
                "the slot, {} m, is wider than its side {extent:?} m can hold: at most {room} m{}",
                j.width,
                if side.is_wall() && j.inset == 0.0 { " (one dx of wall at each end)" } else { "" }
            ),
        )?;
    }
    if !limits.takes_position(j.position) {
        bad(
            "jet.position",
            format!(
                "the slot must lie on its side {extent:?} m{}: centre within [{}, {}] m (got {})",
                if side.is_wall() { " with one dx of wall at each end" } else { "" },
                nm(lo),
                nm(hi),
                j.position
            ),
        )?;
    }
    if let Err(e) = limits.check_velocity(j.velocity) {
        bad("jet.velocity", e)?;
    }
    if !(j.ramp.is_finite() && j.ramp >= 0.0) {
        bad("jet.ramp", format!("must be >= 0 s (got {})", j.ramp))?;
    }
    let mut t_prev = 0.0;
    for (i, c) in j.schedule.iter().enumerate() {
        let f = |k: &str| format!("jet.schedule[{i}].{k}");
        in_time_order(&f("t"), c.t, &mut t_prev)?;
        if let Some(v) = c.velocity
            && let Err(e) = limits.check_velocity(v)
        {
            bad(&f("velocity"), e)?;
        }
        if let Some(p) = c.position
            && !limits.takes_position(p)
        {
            bad(&f("position"), format!("must be within [{}, {}] m (got {p})", nm(lo), nm(hi)))?;
        }
        if c.velocity.is_none() && c.position.is_none() {
            bad(&format!("jet.schedule[{i}]"), "must set velocity, position or both".into())?;
        }
    }
    // An outlet or pressure zone under the slot would swallow the jet at birth.
    if j.inset == 0.0 {
        let span = [j.position - 0.5 * j.width, j.position + 0.5 * j.width];
        let hit = scene
            .outflow
            .iter()
            .map(|z| ("outflow", z))
            .chain(scene.pressure.iter().map(|z| ("pressure", z)));
        for (k, (list, z)) in hit.enumerate() {
            let s = z.span.unwrap_or(extent);
            if z.side == j.side && s[0] < span[1] && span[0] < s[1] {
                bad("jet.position", format!("the slot overlaps a {list} zone on the same side (zone {k})"))?;
            }
        }
    }
    Ok(())
}

/// Inflow and outflow zones: on an open side, inside it, not overlapping, inflow into the domain.
fn validate_zones(scene: &Scene) -> Result<(), Invalid> {
    use crate::scene::Edge;
    let dx = scene.resolution.dx;
    let side_of = |e: Edge| scene.side_of(e);
    let mut segments: Vec<(Edge, [f64; 2], String)> = Vec::new();
    let others = |list: &'static str, zs: &[crate::scene::Outflow]| -> Vec<(String, Edge, [f64; 2])> {
        zs.iter()
            .enumerate()
            .map(|(i, z)| (format!("{list}[{i}]"), z.side, z.span.unwrap_or(side_of(z.side).1)))
            .collect()
    };
    let zones = scene
        .inflow
        .iter()
        .enumerate()
        .map(|(i, z)| (format!("inflow[{i}]"), z.side, z.span))
        .chain(others("outflow", &scene.outflow))
        .chain(others("pressure", &scene.pressure));
    for (name, edge, span) in zones {
        let (side, extent) = side_of(edge);
        // An inflow may also be a nozzle slot in a wall; other zones need an open side.
        let slot = name.starts_with("inflow") && side.is_wall();
        if side != Side::Open && !slot {
            let allowed = if name.starts_with("inflow") { "\"open\" or a wall" } else { "\"open\"" };
            bad(
                &format!("{name}.side"),
                format!(
                    "the {edge:?} side must be {allowed} to hold this zone (got \"{}\")",
                    side_name(side)
                )
                .to_lowercase(),
            )?;
        }
        if slot && (span[0] <= extent[0] || span[1] >= extent[1]) {
            bad(
                &format!("{name}.span"),
                format!(
                    "a nozzle slot must lie strictly inside its wall, within ({}, {}) m, so the wall closes \
                     around it (got {span:?})",
                    extent[0], extent[1]
                ),
            )?;
        }
        let tol = 0.5 * dx;
        if !(span[0].is_finite() && span[1].is_finite()) || span[1] - span[0] < dx {
            bad(
                &format!("{name}.span"),
                format!("must be [from, to] with to - from >= dx = {dx} m (got {span:?})"),
            )?;
        }
        if span[0] < extent[0] - tol || span[1] > extent[1] + tol {
            bad(
                &format!("{name}.span"),
                format!("must lie on the side, within [{}, {}] m (got {span:?})", extent[0], extent[1]),
            )?;
        }
        if let Some((_, _, other)) =
            segments.iter().find(|(e, s, _)| *e == edge && s[0] < span[1] - tol && span[0] < s[1] - tol)
        {
            bad(&format!("{name}.span"), format!("overlaps {other} on the same side"))?;
        }
        segments.push((edge, span, name));
    }
    for (i, z) in scene.outflow.iter().enumerate() {
        if z.entrainment.is_some() {
            bad(
                &format!("outflow[{i}].entrainment"),
                "only a pressure zone, which passes flow both ways, can carry a jet's entrainment flow"
                    .into(),
            )?;
        }
    }
    for (i, z) in scene.pressure.iter().enumerate() {
        let Some(k) = z.entrainment else { continue };
        let field = format!("pressure[{i}].entrainment");
        if !(k.is_finite() && k > 0.0 && k <= 2.0) {
            bad(&field, format!("must be in (0, 2], the jet's momentum flux over U0^2 b (got {k})"))?;
        }
        match &scene.jet {
            None => bad(&field, "needs a [jet] whose entrainment flow the side carries".into())?,
            Some(j) if j.side == z.side => {
                bad(&field, "the jet's own wall cannot carry its entrainment flow".into())?
            }
            Some(_) => {}
        }
        if scene.fluid.nu.is_none_or(|nu| nu <= 0.0) {
            bad(&field, "needs fluid.nu > 0: the jet's entrainment flow scales as (K nu)^(1/3)".into())?;
        }
    }
    for (i, z) in scene.inflow.iter().enumerate() {
        if !(z.velocity.is_finite() && z.velocity > 0.0) {
            bad(
                &format!("inflow[{i}].velocity"),
                format!(
                    "must be > 0 m/s: the inflow points into the domain, normal to its side (got {})",
                    z.velocity
                ),
            )?;
        }
        if !(0.0..=1.0).contains(&z.tracer) {
            bad(&format!("inflow[{i}].tracer"), format!("must be in [0, 1] (got {})", z.tracer))?;
        }
        if !(z.ramp.is_finite() && z.ramp >= 0.0) {
            bad(&format!("inflow[{i}].ramp"), format!("must be >= 0 s (got {})", z.ramp))?;
        }
    }
    Ok(())
}
