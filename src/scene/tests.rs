//! Tests of loading, overrides, error messages and validation.

use super::*;

fn set(case: &str, sets: &[&str]) -> Result<Loaded, SceneError> {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    load(case, &sets)
}

/// The error, checked to display on one line and to start with its origin.
fn err(r: Result<Loaded, SceneError>) -> SceneError {
    let e = r.expect_err("expected an error");
    let shown = e.to_string();
    assert!(!shown.contains('\n') && !shown.contains('\r'), "multi-line error: {shown:?}");
    assert!(shown.starts_with(&e.origin), "{shown}");
    if !e.field.is_empty() {
        assert!(shown.contains(&format!(": {}: ", e.field)), "{shown}");
    }
    e
}

const MINIMAL: &str = r#"
name = "mini"
description = "integers for floats"
[domain]
x = [0, 1]
y = [0, 1]
left = "no-slip"
right = "no-slip"
bottom = "no-slip"
top = "none"
[fluid]
gravity = [0, -10]
blocks = [{ x = [0, 1], y = [0, 0.5] }]
[physics]
free_surface = true
[resolution]
dx = 0.05
[time]
t_end = 1
"#;

#[test]
fn every_builtin_parses_and_validates() {
    assert!(BUILTIN.iter().any(|(n, _)| *n == DEFAULT_CASE));
    for (name, text) in BUILTIN {
        let l = load(name, &[]).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(l.scene.name, *name);
        assert_eq!(l.origin, format!("built-in scene {name}"));
        assert_eq!(l.toml, *text);
        validate(&l.scene).unwrap();
    }
    let list = builtin_list();
    assert_eq!(list.len(), BUILTIN.len());
    for (name, description) in &list {
        assert!(!description.is_empty(), "{name} has no description");
    }
    assert_eq!(list[0].0, BUILTIN[0].0);
}

#[test]
fn integers_deserialise_into_floats() {
    let l = parse(MINIMAL, "mini.toml", &[]).unwrap();
    assert_eq!(l.scene.domain.x, [0.0, 1.0]);
    assert_eq!(l.scene.time.t_end, 1.0);
    assert_eq!(l.scene.fluid.rho0, 1000.0);
    assert_eq!(l.scene.resolution.h_over_dx, 1.33);
}

#[test]
fn overrides_set_nested_and_new_keys() {
    let l = set(
        "dam-break",
        &[
            "resolution.dx=0.01",
            "fluid.gravity=[0,-9.5]",
            "time.integrator=rk4",
            "time.t_end=1",
            "time.cfl=1",
            "domain.left=free-slip",
            "domain.wall_layers=4",
            "fluid.blocks=[{x=[0,0.3],y=[0,0.5]}]",
            "fluid.blocks[0].y=[0,0.4]",
            "init.u0=0",
            "output.snapshots=false",
        ],
    )
    .unwrap();
    let s = &l.scene;
    assert_eq!(s.resolution.dx, 0.01);
    assert_eq!(s.fluid.gravity, [0.0, -9.5]);
    assert_eq!(s.time.integrator, Integrator::Rk4);
    assert_eq!(s.time.t_end, 1.0);
    assert_eq!(s.time.cfl, Some(1.0));
    assert_eq!(s.domain.left, Side::FreeSlip);
    assert_eq!(s.domain.wall_layers, Some(4));
    assert_eq!(s.fluid.blocks, vec![Block { x: [0.0, 0.3], y: [0.0, 0.4] }]);
    assert!(!s.output.snapshots);
    // The final text carries the overrides and parses back to the same scene.
    assert_eq!(parse(&l.toml, "again", &[]).unwrap().scene, *s);

    // A section absent from the file is created.
    let l = set("hydrostatic", &["init.flow=taylor-green", "init.u0=0.5"]).unwrap();
    assert_eq!(l.scene.init.flow, InitFlow::TaylorGreen);
    assert_eq!(l.scene.init.u0, 0.5);
    let l = set("poiseuille", &["physics.density_diffusion=molteni"]).unwrap();
    assert_eq!(l.scene.physics.density_diffusion, DensityDiffusion::Molteni);
    let l = parse(MINIMAL, "mini.toml", &["output.every=0.5".into()]).unwrap();
    assert_eq!(l.scene.output.every, 0.5);
}

#[test]
fn bad_override_syntax() {
    let e = err(set("dam-break", &["resolution.dx"]));
    assert!(e.message.contains("--set resolution.dx") && e.message.contains("'='"), "{e}");
    let e = err(set("dam-break", &["fluid..x=1"]));
    assert!(e.message.contains("bad key"), "{e}");
    let e = err(set("dam-break", &["fluid.gravity=[0,"]));
    assert!(e.message.contains("not a valid TOML value"), "{e}");
    let e = err(set("dam-break", &["fluid.gravity.x=1"]));
    assert!(e.message.contains("not a table"), "{e}");
    let e = err(set("dam-break", &["fluid.blocks[3].x=[0,1]"]));
    assert!(e.message.contains("has 1 entries"), "{e}");
}

#[test]
fn unknown_fields_name_their_path() {
    let text = BUILTIN[0].1.replace("[time]", "[time]\nt_stop = 3");
    let e = err(parse(&text, "tank.toml", &[]));
    assert_eq!(e.origin, "tank.toml");
    assert!(e.field.starts_with("time"), "{e}");
    assert!(e.message.contains("t_stop") && e.message.contains("t_end"), "{e}");

    let e = err(set("dam-break", &["time.t_stop=3"]));
    assert!(e.field.starts_with("time"), "{e}");
    assert!(e.message.contains("t_stop") && e.message.contains("--set time.t_stop=3"), "{e}");

    let e = err(set("dam-break", &["fluid.blocks[0].z=[0,1]"]));
    assert!(e.field.starts_with("fluid.blocks[0]"), "{e}");
    let e = err(set("dam-break", &["colour=1"]));
    assert!(e.message.contains("colour"), "{e}");
}

#[test]
fn wrong_types_and_variants() {
    let e = err(set("dam-break", &["time.integrator=rk5"]));
    assert_eq!(e.field, "time.integrator");
    assert!(e.message.contains("symplectic") && e.message.contains("rk4"), "{e}");
    let e = err(set("dam-break", &["domain.top=opne"]));
    assert_eq!(e.field, "domain.top");
    for v in ["no-slip", "free-slip", "periodic", "none", "open"] {
        assert!(e.message.contains(v), "{e}");
    }
    let e = err(set("dam-break", &["resolution.dx=fine"]));
    assert_eq!(e.field, "resolution.dx");
    assert!(e.message.contains("--set resolution.dx=fine"), "{e}");
    let e = err(set("dam-break", &["domain.wall_layers=2.5"]));
    assert_eq!(e.field, "domain.wall_layers");
    let e = err(set("dam-break", &["fluid.gravity=[0,1,2]"]));
    assert_eq!(e.field, "fluid.gravity");
    let e = err(parse(&MINIMAL.replace("dx = 0.05", ""), "mini.toml", &[]));
    assert!(e.message.contains("dx"), "{e}");
}

#[test]
fn malformed_toml_gives_line_and_column() {
    let text = "name = \"x\"\n[domain]\nx = [0.0, 1.0\ny = 2\n";
    let e = err(parse(text, "broken.toml", &[]));
    assert!(e.field.is_empty());
    assert!(e.to_string().starts_with("broken.toml: line "), "{e}");
    assert!(e.message.contains(", column "), "{e}");
    let e = err(parse("name = = 1\n", "b.toml", &[]));
    assert!(e.message.starts_with("line 1, column 8: "), "{e}");
}

#[test]
fn files_and_unknown_names() {
    let dir = std::env::temp_dir().join(format!("jetsph-scene-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("mini.toml");
    std::fs::write(&path, MINIMAL).unwrap();
    let p = path.to_str().unwrap();
    let l = load(p, &[]).unwrap();
    assert_eq!(l.origin, p);
    assert_eq!(l.scene.name, "mini");
    std::fs::remove_dir_all(&dir).unwrap();

    let e = err(load(p, &[]));
    assert!(e.message.contains("cannot read") && e.message.contains("os error"), "{e}");
    let e = err(load("missing.toml", &[]));
    assert_eq!(e.origin, "missing.toml");
    let e = err(load("dambreak", &[]));
    for (name, _) in BUILTIN {
        assert!(e.message.contains(name), "{e}");
    }
}

#[test]
fn validation_errors() {
    let field = |case: &str, sets: &[&str]| {
        let e = err(set(case, sets));
        (e.field.clone(), e.message.clone())
    };
    let (f, m) = field("dam-break", &["resolution.dx=-0.01"]);
    assert_eq!(f, "resolution.dx");
    assert!(m.contains("must be > 0 (got -0.01)") && m.contains("--set"), "{m}");

    let (f, m) = field("dam-break", &["domain.wall_layers=1"]);
    assert_eq!(f, "domain.wall_layers");
    assert!(m.contains("need >= 3 layers"), "{m}");
    assert!(set("dam-break", &["domain.wall_layers=3"]).is_ok());

    let (f, m) = field("dam-break", &["fluid.blocks=[{x=[0,1.5],y=[0,0.5]}]"]);
    assert_eq!(f, "fluid.blocks[0]");
    assert!(m.contains("inside the domain"), "{m}");
    let (f, m) = field("dam-break", &["fluid.blocks=[{x=[0,0.25],y=[0,0.5]},{x=[0.2,0.5],y=[0,0.1]}]"]);
    assert_eq!(f, "fluid.blocks[1]");
    assert!(m.contains("overlaps fluid.blocks[0]"), "{m}");
    assert!(set("dam-break", &["fluid.blocks=[{x=[0,0.25],y=[0,0.5]},{x=[0.25,0.5],y=[0,0.1]}]"]).is_ok());
    let (f, _) = field("dam-break", &["fluid.blocks=[]"]);
    assert_eq!(f, "fluid.blocks");
    let (f, _) = field("dam-break", &["fluid.blocks[0].x=[0.3,0.2]"]);
    assert_eq!(f, "fluid.blocks[0]");

    let (f, m) = field("taylor-green", &["domain.right=no-slip"]);
    assert_eq!(f, "domain.right");
    assert!(m.contains("pairs"), "{m}");
    let (f, _) = field("taylor-green", &["domain.bottom=free-slip"]);
    assert_eq!(f, "domain.bottom");
    let (f, m) = field("taylor-green", &["resolution.dx=0.01", "domain.x=[0,1.005]"]);
    assert_eq!(f, "domain.x");
    assert!(m.contains("100.5000 dx"), "{m}");
    let (f, m) = field("taylor-green", &["physics.shifting_strength=0"]);
    assert_eq!(f, "physics.shifting_strength");
    assert!(m.contains("> 0"), "{m}");
    let (f, m) =
        field("taylor-green", &["resolution.dx=0.01", "domain.x=[0,0.05]", "fluid.blocks[0].x=[0,0.05]"]);
    assert_eq!(f, "domain.x");
    assert!(m.contains("3 neighbour ranges"), "{m}");

    let (f, _) = field("dam-break", &["domain.top=no-slip"]);
    assert_eq!(f, "domain.top");
    let (f, m) = field("dam-break", &["physics.free_surface=false"]);
    assert_eq!(f, "physics.u_ref");
    assert!(m.contains("c0 = mach_factor * max(u_ref, U_peak, sqrt(g H))"), "{m}");
    let (f, m) = field("dam-break", &["resolution.dx=0.0001"]);
    assert_eq!(f, "resolution.dx");
    assert!(m.contains("particles"), "{m}");
    // The acoustic damping's grid needs a side where its potential vanishes, and no period.
    let (f, m) = field("taylor-green", &["physics.acoustic_damping=10"]);
    assert_eq!(f, "physics.acoustic_damping");
    assert!(m.contains("periodic"), "{m}");
    let (f, m) = field(
        "dam-break",
        &[
            "domain.top=no-slip",
            "physics.free_surface=false",
            "physics.u_ref=2",
            "physics.acoustic_damping=10",
        ],
    );
    assert_eq!(f, "physics.acoustic_damping");
    assert!(m.contains("closed box"), "{m}");
    assert!(set("dam-break", &["physics.acoustic_damping=10"]).is_ok());

    for (key, value) in [
        ("name", "\"\""),
        ("resolution.h_over_dx", "0.5"),
        ("domain.x", "[1,0]"),
        ("fluid.rho0", "0"),
        ("fluid.nu", "-1e-6"),
        ("fluid.alpha", "-0.1"),
        ("fluid.gravity", "[nan,0]"),
        ("physics.delta", "2"),
        ("physics.mach_factor", "0.5"),
        ("physics.u_ref", "-1"),
        ("physics.acoustic_damping", "-1"),
        ("physics.acoustic_damping", "2000"),
        ("time.t_end", "0"),
        ("time.cfl", "4"),
        ("output.every", "-1"),
        ("init.u0", "inf"),
    ] {
        let (f, m) = field("dam-break", &[&format!("{key}={value}")]);
        assert_eq!(f, key, "{m}");
    }
}

/// The nozzle's fields are checked: resolved and whole-lattice slot, on its side, a schedule
/// in time order.
#[test]
fn jet_fields_are_validated() {
    let e = err(set("free-jet", &["resolution.dx=0.008"]));
    assert_eq!(e.field, "jet.width");
    assert!(e.message.contains("at least 4") && e.message.contains("resolution.dx <= 0.005"), "{e}");
    assert!(!e.message.contains("  "), "{e}");
    let e = err(set("free-jet", &["jet.width=0.022"]));
    assert!(e.field == "jet.width" && e.message.contains("whole number"), "{e}");
    // Wider than the plate (0.5 m less a dx of wall at each end): the width is named, not
    // the position.
    let e = err(set("free-jet", &["jet.width=0.6"]));
    assert!(e.field == "jet.width" && e.message.contains("wider than its side"), "{e}");
    assert!(e.message.contains("at most 0.49"), "{e}");
    let e = err(set("free-jet", &["jet.position=0.245"]));
    assert!(e.field == "jet.position" && e.message.contains("one dx of wall"), "{e}");
    let e = err(set("free-jet", &["jet.velocity=0"]));
    assert_eq!(e.field, "jet.velocity");
    let e = err(set("free-jet", &["jet.schedule=[{t=2,velocity=0.2},{t=1,velocity=0.3}]"]));
    assert!(e.field == "jet.schedule[1].t" && e.message.contains("time order"), "{e}");
    let e = err(set("free-jet", &["jet.schedule=[{t=2}]"]));
    assert_eq!(e.field, "jet.schedule[0]");
    let e = err(set("free-jet", &["jet.schedule=[{t=2,position=0.3}]"]));
    assert_eq!(e.field, "jet.schedule[0].position");
    let e = err(set("free-jet", &["jet.side=\"right\""]));
    assert!(e.field == "jet.position" && e.message.contains("pressure zone"), "{e}");
}

#[test]
fn entrainment_fields_are_validated() {
    let e = err(set("free-jet", &["pressure=[{side=\"top\",entrainment=3.0}]"]));
    assert!(e.field == "pressure[0].entrainment" && e.message.contains("(0, 2]"), "{e}");
    let e =
        err(set("free-jet", &["pressure=[{side=\"top\"}]", "outflow=[{side=\"right\",entrainment=0.8}]"]));
    assert!(e.field == "outflow[0].entrainment" && e.message.contains("only a pressure zone"), "{e}");
    let e = err(set("open-channel", &["outflow=[]", "pressure=[{side=\"right\",entrainment=0.8}]"]));
    assert!(e.field == "pressure[0].entrainment" && e.message.contains("[jet]"), "{e}");
    assert!(set("free-jet", &["pressure=[{side=\"top\",entrainment=0.8},{side=\"right\"}]"]).is_ok());
}

/// Lengths shown to users are rounded to the nanometre, with no negative zero.
#[test]
fn shown_lengths_are_tidy() {
    for v in [-1.4e-17, -0.0, 0.0, 3e-12] {
        let t = crate::scene::nm(v);
        assert_eq!(t.to_bits(), 0.0f64.to_bits(), "{v} -> {t}");
        assert_eq!(format!("{t:.3}"), "0.000");
    }
    assert_eq!(crate::scene::nm(2.0 * 1.33 * 0.005).to_string(), "0.0133");
    assert_eq!(crate::scene::nm(0.123_456_789_4), 0.123_456_789);
    assert_eq!(crate::scene::nm(-0.25), -0.25);
}

/// One check of a jet set-point: a velocity finite and > 0; a position finite, clamped into
/// the slot's range, and taken as it is by a scene file only inside it.
#[test]
fn jet_set_points_are_checked_once() {
    let sc = set("free-jet", &[]).unwrap().scene;
    let limits = sc.jet_limits().unwrap();
    assert_eq!(limits.position, sc.jet_position_range().unwrap());
    let [lo, hi] = limits.position;
    assert_eq!(limits.check_velocity(0.2), Ok(0.2));
    for v in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        assert!(limits.check_velocity(v).unwrap_err().contains("> 0 m/s"), "{v}");
    }
    assert_eq!(limits.check_position(hi + 1.0), Ok(hi));
    assert_eq!(limits.check_position(lo - 1.0), Ok(lo));
    assert!(limits.check_position(f64::NAN).unwrap_err().contains("finite"));
    assert!(limits.takes_position(0.5 * (lo + hi)) && !limits.takes_position(hi + 1e-6));
    let e = err(set("free-jet", &["jet.schedule=[{t=0.1,velocity=-1}]"]));
    assert_eq!((e.field.as_str(), e.message.contains("> 0 m/s")), ("jet.schedule[0].velocity", true));
    assert!(set("hydrostatic", &[]).unwrap().scene.jet_limits().is_none());
}

/// The sound-speed rule at the scene's jet velocity is the scene's c0, and follows the jet:
/// a parabolic exit profile's peak is 1.5 U; under a free surface sqrt(g H) bounds it below.
#[test]
fn the_sound_speed_rule_follows_the_jet() {
    let sc = set("free-jet", &["jet.profile=\"parabolic\"", "physics.u_ref=0"]).unwrap().scene;
    let u = sc.jet.as_ref().unwrap().velocity;
    let m = sc.physics.mach_factor;
    assert_eq!(sc.sound_speed(Some(u)), m * (1.5 * u));
    assert_eq!(sc.sound_speed_rule().c0(Some(2.0 * u)), m * (1.5 * (2.0 * u)));
    let tank = set("hydrostatic", &[]).unwrap().scene;
    let g = tank.fluid.gravity[1].abs();
    assert!(tank.sound_speed(None) >= tank.physics.mach_factor * (g * tank.depth()).sqrt());
    assert_eq!(Profile::Parabolic.shape(0.0), 1.5);
    assert_eq!(Profile::Uniform.momentum_factor(), 1.0);
}
