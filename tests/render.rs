//! The offscreen renderer's pixels: background, a particle's colour on the map, the flat
//! colours of walls, inlets and marked fluid, the legend bar, and the PNG written from them. Where no adapter
//! exists the test says so in one line and passes, unless JETSPH_REQUIRE_ADAPTER=1 (set by
//! .ci/run, which installs Mesa), where it fails.
#![cfg(feature = "gui")]

use jetsph::render::VIRIDIS;
use jetsph::render::arrows::{Arrow, ArrowField};
use jetsph::render::colormap::{self, BACKGROUND, INFLOW, MARK, WALL};
use jetsph::render::gpu::{ARROW_COLOUR, Gpu, Offscreen, Scene, legend_rect};
use jetsph::render::legend::Labels;
use jetsph::render::view::View;
use jetsph::sph::{Kind, Snapshot};

fn gpu() -> Option<Gpu> {
    match Gpu::headless() {
        Ok(g) => Some(g),
        Err(e) if std::env::var("JETSPH_REQUIRE_ADAPTER").as_deref() == Ok("1") => {
            panic!("JETSPH_REQUIRE_ADAPTER=1 and {e}")
        }
        Err(e) => {
            eprintln!("skipped: {e}");
            None
        }
    }
}

fn rgb(p: [u8; 4]) -> [u8; 3] {
    [p[0], p[1], p[2]]
}

#[test]
fn offscreen_pixels() {
    let Some(gpu) = gpu() else { return };
    // A row of five fluid particles with values 0, 0.25, ..., 1, a wall and an inflow particle.
    let mut s = Snapshot::default();
    let mut values = Vec::new();
    let mut add = |kind, x: f64, y: f64, v: f32| {
        s.id.push(s.id.len() as u64);
        s.kind.push(kind);
        s.x.push(x);
        s.y.push(y);
        for f in [&mut s.u, &mut s.v, &mut s.p, &mut s.rho, &mut s.tracer] {
            f.push(0.0);
        }
        values.push(v);
    };
    for k in 0..5 {
        add(Kind::Fluid, 0.1 + 0.2 * k as f64, 0.5, 0.25 * k as f32);
    }
    add(Kind::Wall, 0.1, 0.1, 0.0);
    add(Kind::Inflow, 0.9, 0.1, 0.0);
    // A marked fluid particle: the mark's colour, whatever its value.
    add(Kind::Fluid, 0.5, 0.8, 0.5);
    s.mark = vec![0.0; s.len()];
    s.mark[7] = 1.0;
    let (w, h) = (320, 240);
    let mut off = Offscreen::new(&gpu.device, &gpu.queue, [w, h]);
    let view = View::new(([0.0, 1.0], [0.0, 1.0]));
    let viewport = [0.0, 0.0, 240.0, 240.0];
    let transform = view.transform(viewport);
    let legend = legend_rect([0.0, 0.0, w as f32, h as f32]);
    let img = off
        .render(&Scene {
            snapshot: &s,
            values: &values,
            range: (0.0, 1.0),
            transform,
            radius: 0.04,
            legend: Some(legend),
            arrows: None,
            labels: None,
        })
        .unwrap();
    assert_eq!((img.width, img.height), (w, h));
    let at = |x: f64, y: f64| {
        let p = transform.to_px([x, y]);
        rgb(img.pixel(p[0] as u32, p[1] as u32))
    };
    // Background between particles and in the corner.
    assert_eq!(rgb(img.pixel(2, 2)), BACKGROUND);
    assert_eq!(at(0.2, 0.3), BACKGROUND);
    // Each fluid particle's centre has the map's colour at its value.
    for k in 0..5 {
        let v = 0.25 * k as f64;
        assert_eq!(at(0.1 + 0.2 * k as f64, 0.5), colormap::viridis(v, 0.0, 1.0), "value {v}");
    }
    // Discs are dx/2 in radius: 0.03 m from the centre is inside, 0.05 m outside.
    assert_eq!(at(0.13, 0.5), colormap::viridis(0.0, 0.0, 1.0));
    assert_eq!(at(0.15, 0.5), BACKGROUND);
    assert_eq!(at(0.1, 0.1), WALL);
    assert_eq!(at(0.9, 0.1), INFLOW);
    assert_eq!(at(0.5, 0.8), MARK);
    // The legend: high values at the top, low at the bottom, the map in between.
    let lx = (legend[0] + 0.5 * legend[2]) as u32;
    let top = rgb(img.pixel(lx, legend[1] as u32));
    let bottom = rgb(img.pixel(lx, (legend[1] + legend[3]) as u32 - 1));
    let mid = rgb(img.pixel(lx, (legend[1] + 0.5 * legend[3]) as u32));
    assert!(VIRIDIS[250..].contains(&top), "{top:?}");
    assert!(VIRIDIS[..6].contains(&bottom), "{bottom:?}");
    assert!(VIRIDIS[120..136].contains(&mid), "{mid:?}");
    assert_eq!(rgb(img.pixel(lx, legend[1] as u32 - 3)), BACKGROUND);
    // The PNG round trip keeps the pixels: decoded, the same RGBA buffer.
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("f.png");
    img.write_png(&path).unwrap();
    let mut reader =
        png::Decoder::new(std::io::BufReader::new(std::fs::File::open(&path).unwrap())).read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buf).unwrap();
    assert_eq!((info.width, info.height), (w, h));
    assert_eq!((info.color_type, info.bit_depth), (png::ColorType::Rgba, png::BitDepth::Eight));
    assert!(buf[..info.buffer_size()] == img.rgba[..], "the decoded PNG's pixels differ from the image's");
}

/// Arrows over an empty view: one along +x, one along +y, each drawn 36 px long (0.9 of a
/// 40 px spacing at the scale's speed) with its head at the arrow's tip: beside the head's
/// base the arrow's colour, beside the tail's shaft the background.
#[test]
fn arrows_point_along_the_flow() {
    let Some(gpu) = gpu() else { return };
    let s = Snapshot::default();
    let (w, h) = (240, 240);
    let mut off = Offscreen::new(&gpu.device, &gpu.queue, [w, h]);
    let transform = View::new(([0.0, 1.0], [0.0, 1.0])).transform([0.0, 0.0, 240.0, 240.0]);
    let field = ArrowField {
        arrows: vec![
            Arrow { at: [0.3, 0.5], velocity: [2.0, 0.0] },
            Arrow { at: [0.7, 0.5], velocity: [0.0, 2.0] },
        ],
        speed: 2.0,
        spacing_px: 40.0,
    };
    let img = off
        .render(&Scene {
            snapshot: &s,
            values: &[],
            range: (0.0, 1.0),
            transform,
            radius: 0.01,
            legend: None,
            arrows: Some(&field),
            labels: None,
        })
        .unwrap();
    // (along, across) pixels from an arrow's middle, along its direction (screen y is down).
    let px = |at: [f64; 2], dir: [f64; 2], along: f64, across: f64| {
        let c = transform.to_px(at);
        let (x, y) = (c[0] + along * dir[0] - across * dir[1], c[1] - along * dir[1] - across * dir[0]);
        rgb(img.pixel(x.round() as u32, y.round() as u32))
    };
    for (at, dir) in [([0.3, 0.5], [1.0, 0.0]), ([0.7, 0.5], [0.0, 1.0])] {
        for along in [-15.0, 0.0, 15.0] {
            assert_eq!(px(at, dir, along, 0.0), ARROW_COLOUR, "on the axis at {along} px, {dir:?}");
        }
        assert_eq!(px(at, dir, 5.0, 4.0), ARROW_COLOUR, "beside the head's base, {dir:?}");
        assert_eq!(px(at, dir, 5.0, -4.0), ARROW_COLOUR, "beside the head's base, {dir:?}");
        assert_eq!(px(at, dir, -8.0, 4.0), BACKGROUND, "beside the shaft, {dir:?}");
        assert_eq!(px(at, dir, 20.0, 0.0), BACKGROUND, "beyond the tip, {dir:?}");
    }
}

/// An offscreen frame carries the legend's words: the heading at the top left, the field's
/// title over the bar, the range beside it and the arrows' and marks' line at the bottom left,
/// each where the window puts it; a frame without labels has none of them.
#[test]
fn frames_carry_the_legends_words() {
    let Some(gpu) = gpu() else { return };
    let s = Snapshot::default();
    let (w, h) = (480, 320);
    let mut off = Offscreen::new(&gpu.device, &gpu.queue, [w, h]);
    let transform = View::new(([0.0, 1.0], [0.0, 1.0])).transform([0.0, 0.0, 400.0, 320.0]);
    let bar = legend_rect([0.0, 0.0, w as f32, h as f32]);
    let labels = Labels {
        title: "speed (m/s)".into(),
        range: (0.0, 1.0),
        heading: "tank-bottom-jet  t = 1.200 s".into(),
        arrows: Some(Labels::arrow_line(0.9)),
        marked: 12,
    };
    assert_eq!(
        labels.bottom_line().as_deref(),
        Some("arrows: full length 0.900 m/s, length ~ sqrt(speed)   white: marked water (12 particles)")
    );
    let mut frame = |labels: Option<&Labels>| {
        off.render(&Scene {
            snapshot: &s,
            values: &[],
            range: (0.0, 1.0),
            transform,
            radius: 0.01,
            legend: Some(bar),
            arrows: None,
            labels,
        })
        .unwrap()
    };
    let (with, without) = (frame(Some(&labels)), frame(None));
    // Pixels brighter than the background in a box (x0, y0, x1, y1).
    let lit = |img: &jetsph::render::gpu::Image, [x0, y0, x1, y1]: [u32; 4]| {
        (y0..y1)
            .flat_map(|y| (x0..x1).map(move |x| (x, y)))
            .filter(|&(x, y)| img.pixel(x, y)[0] > 100)
            .count()
    };
    let (bx, by, bw) = (bar[0] as u32, bar[1] as u32, bar[2] as u32);
    let places = [
        ("heading", [8, 6, 200, 24]),
        ("title", [bx.saturating_sub(40), by.saturating_sub(26), bx + bw + 40, by.saturating_sub(8)]),
        ("high end", [bx + bw + 4, by.saturating_sub(6), (bx + bw + 60).min(w), by + 6]),
        ("bottom line", [8, h - 22, 300, h - 4]),
    ];
    for (what, b) in places {
        assert!(lit(&with, b) > 10, "no {what} in the frame: {} lit pixels", lit(&with, b));
        assert_eq!(lit(&without, b), 0, "{what} without labels");
    }
}
