//! The study's two charts, each as SVG and PNG: error against the runs' cost, wall or CPU time (log-log, one series
//! per combination of the varied settings, the Pareto front marked) and error against dx
//! (log-log, each series' observed order of convergence in the legend).

use std::path::Path;
use std::sync::Once;

use anyhow::{Result, anyhow};
use plotters::coord::Shift;
use plotters::prelude::*;

/// One finished run as the charts see it.
#[derive(Debug, Clone, PartialEq)]
pub struct Point {
    /// The varied settings other than dx, `key=value, ...` (the series it belongs to).
    pub series: String,
    /// Particle spacing (m).
    pub dx: f64,
    /// Cost of the run (s): its wall time, or its CPU time (see [`Labels::cost`]).
    pub cost: f64,
    /// The scene's error (dimensionless).
    pub error: f64,
}

/// What the charts say about themselves.
#[derive(Debug, Clone)]
pub struct Labels {
    /// The scene and the run length, for the caption.
    pub title: String,
    /// What the error is.
    pub measure: String,
    /// What the cost axis is, with its unit.
    pub cost: String,
}

/// Indices of the Pareto-optimal points, by increasing cost: no other point is both
/// faster and more accurate. Points with a non-finite or non-positive error are left out.
pub fn pareto_front(points: &[Point]) -> Vec<usize> {
    let mut idx: Vec<usize> = (0..points.len()).filter(|&i| plottable(&points[i])).collect();
    idx.sort_by(|&a, &b| {
        points[a].cost.total_cmp(&points[b].cost).then(points[a].error.total_cmp(&points[b].error))
    });
    let mut best = f64::INFINITY;
    idx.retain(|&i| {
        let keep = points[i].error < best;
        best = best.min(points[i].error);
        keep
    });
    idx
}

/// Observed order of convergence: the least-squares slope of ln(error) against ln(dx) over
/// the points (p in error ~ dx^p); None with fewer than two distinct spacings.
pub fn observed_order(points: &[&Point]) -> Option<f64> {
    let pts: Vec<(f64, f64)> =
        points.iter().filter(|p| plottable(p)).map(|p| (p.dx.ln(), p.error.ln())).collect();
    let n = pts.len() as f64;
    let (mx, my) = (pts.iter().map(|p| p.0).sum::<f64>() / n, pts.iter().map(|p| p.1).sum::<f64>() / n);
    let var: f64 = pts.iter().map(|p| (p.0 - mx).powi(2)).sum();
    if pts.len() < 2 || var < 1e-12 {
        return None;
    }
    Some(pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum::<f64>() / var)
}

fn plottable(p: &Point) -> bool {
    p.error.is_finite() && p.error > 0.0 && p.cost.is_finite() && p.cost > 0.0 && p.dx > 0.0
}

/// Series names in order of first appearance, each with its points sorted by dx descending.
fn series(points: &[Point]) -> Vec<(String, Vec<&Point>)> {
    let mut out: Vec<(String, Vec<&Point>)> = Vec::new();
    for p in points.iter().filter(|p| plottable(p)) {
        match out.iter_mut().find(|s| s.0 == p.series) {
            Some(s) => s.1.push(p),
            None => out.push((p.series.clone(), vec![p])),
        }
    }
    for s in &mut out {
        s.1.sort_by(|a, b| b.dx.total_cmp(&a.dx));
    }
    out
}

/// A log axis range covering `v` with a margin of a fifth of a decade each side.
fn log_range(v: impl Iterator<Item = f64>) -> std::ops::Range<f64> {
    let (lo, hi) = v.fold((f64::INFINITY, 0.0f64), |(l, h), x| (l.min(x), h.max(x)));
    let (lo, hi) = if lo.is_finite() { (lo, hi) } else { (0.1, 1.0) };
    let pad = 10f64.powf(0.2);
    lo / pad..(hi * pad).max(lo * 2.0)
}

/// Tick values 1, 2, 5 times powers of ten inside `r` (all of 1..9 times them when `dense`).
fn ticks(r: &std::ops::Range<f64>, dense: bool) -> Vec<f64> {
    let steps: &[f64] = if dense { &[1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0] } else { &[1.0, 2.0, 5.0] };
    let (d0, d1) = (r.start.log10().floor() as i32, r.end.log10().ceil() as i32);
    (d0..=d1).flat_map(|d| steps.iter().map(move |m| m * 10f64.powi(d))).filter(|v| r.contains(v)).collect()
}

/// A tick label: plain for 0.001 to 9999, else `2e-5`.
pub(super) fn tick_label(v: &f64) -> String {
    if (1e-3..1e4).contains(&v.abs()) {
        let s = format!("{v:.4}");
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        format!("{v:.0e}")
    }
}

/// The labelled ticks of a log axis over `r`: 1-2-5 per decade, or every integer multiple
/// where fewer than three 1-2-5 values fall inside (a range under a decade, as a study's dx
/// from b/4 to b/6, would otherwise carry a single label).
fn key_ticks(r: &std::ops::Range<f64>) -> Vec<f64> {
    let coarse = ticks(r, false);
    if coarse.len() >= 3 { coarse } else { ticks(r, true) }
}

/// A log axis over `r` with [`key_ticks`] labels and a light line at every integer multiple.
fn log_axis(r: std::ops::Range<f64>) -> plotters::coord::combinators::WithKeyPoints<LogCoord<f64>> {
    let (bold, light) = (key_ticks(&r), ticks(&r, true));
    r.log_scale().with_key_points(bold).with_light_points(light)
}

fn register_font() {
    static FONT: Once = Once::new();
    FONT.call_once(|| {
        // The Ubuntu face that egui ships: no system fonts are needed.
        let _ = plotters::style::register_font(
            "sans-serif",
            FontStyle::Normal,
            epaint_default_fonts::UBUNTU_LIGHT,
        );
    });
}

const SIZE: (u32, u32) = (1000, 700);

/// The error axis' description: the scene's measure.
fn y_desc(labels: &Labels) -> String {
    format!("error (-): {}", labels.measure)
}

/// Font size (px) of the axis descriptions: 17, or smaller, down to 11, so that `y_desc` fits
/// the plot's height (about 590 px of the 700; this face averages 0.4 em a character).
fn desc_size(y_desc: &str) -> u32 {
    let fit = 590.0 / (0.4 * y_desc.chars().count() as f64);
    fit.floor().clamp(11.0, 17.0) as u32
}

/// Series k's line: solid for even k, dashed for odd (a series that lies on another, as RK4 on
/// the symplectic scheme in a steady flow, stays visible). (dash, gap) in pixels.
pub(super) fn dashes(k: usize) -> (u32, u32) {
    if k.is_multiple_of(2) { (10_000, 0) } else { (9, 6) }
}

/// Series k's marker: a filled dot for even k, a ring around it for odd.
pub(super) fn marker(k: usize, color: RGBAColor) -> (u32, ShapeStyle) {
    if k.is_multiple_of(2) { (4, color.filled()) } else { (7, color.stroke_width(2)) }
}

/// Series colour k: ten well-separated hues that read on white (no pale yellow), repeating.
pub(super) fn colour(k: usize) -> RGBAColor {
    const HUES: [(u8, u8, u8); 10] = [
        (31, 119, 180),
        (214, 39, 40),
        (44, 160, 44),
        (148, 103, 189),
        (255, 127, 14),
        (140, 86, 75),
        (23, 190, 207),
        (127, 127, 127),
        (188, 189, 34),
        (227, 119, 194),
    ];
    let (r, g, b) = HUES[k % HUES.len()];
    RGBColor(r, g, b).to_rgba()
}

/// `study.svg` and `study.png`: error against cost.
pub fn study_chart(dir: &Path, labels: &Labels, points: &[Point]) -> Result<()> {
    struct Draw<'a>(&'a Labels, &'a [Point]);
    impl Draw<'_> {
        fn on<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<()> {
            let (labels, points) = (self.0, self.1);
            let e = |e: DrawingAreaErrorKind<DB::ErrorType>| anyhow!("chart: {e}");
            root.fill(&WHITE).map_err(e)?;
            let good: Vec<&Point> = points.iter().filter(|p| plottable(p)).collect();
            let xr = log_range(good.iter().map(|p| p.cost));
            let desc = y_desc(labels);
            let yr = log_range(good.iter().map(|p| p.error));
            let mut chart = ChartBuilder::on(root)
                .caption(format!("{}: error against cost", labels.title), ("sans-serif", 24))
                .margin(15)
                .x_label_area_size(50)
                .y_label_area_size(80)
                .build_cartesian_2d(log_axis(xr), log_axis(yr))
                .map_err(e)?;
            chart
                .configure_mesh()
                .x_desc(labels.cost.as_str())
                .y_desc(&desc)
                .label_style(("sans-serif", 16))
                .axis_desc_style(("sans-serif", desc_size(&desc)))
                .x_label_formatter(&tick_label)
                .y_label_formatter(&tick_label)
                .draw()
                .map_err(e)?;
            for (k, (name, pts)) in series(points).iter().enumerate() {
                let color = colour(k);
                let xy: Vec<(f64, f64)> = pts.iter().map(|p| (p.cost, p.error)).collect();
                chart
                    .draw_series({
                        let (dash, gap) = dashes(k);
                        DashedLineSeries::new(xy.clone(), dash, gap, color.stroke_width(2))
                    })
                    .map_err(e)?
                    .label(name.clone())
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2)));
                let (radius, style) = marker(k, color);
                chart.draw_series(xy.iter().map(|&c| Circle::new(c, radius, style))).map_err(e)?;
            }
            let front: Vec<(f64, f64)> =
                pareto_front(points).iter().map(|&i| (points[i].cost, points[i].error)).collect();
            if !front.is_empty() {
                chart
                    .draw_series(front.iter().map(|&c| Circle::new(c, 9, BLACK.stroke_width(2))))
                    .map_err(e)?
                    .label("Pareto front (no run both faster and more accurate)")
                    .legend(|(x, y)| Circle::new((x + 10, y), 6, BLACK.stroke_width(2)));
                let dashed = DashedLineSeries::new(front, 6, 4, BLACK.stroke_width(1));
                chart.draw_series(dashed).map_err(e)?;
            }
            chart
                .configure_series_labels()
                .position(SeriesLabelPosition::UpperRight)
                .label_font(("sans-serif", 15))
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK)
                .draw()
                .map_err(e)?;
            Ok(())
        }
    }
    let d = Draw(labels, points);
    both_dyn(dir, "study", |r| d.on(r), |r| d.on(r))
}

/// `convergence.svg` and `convergence.png`: error against dx, each series' observed order
/// (least-squares slope) in its legend entry.
pub fn convergence_chart(dir: &Path, labels: &Labels, points: &[Point]) -> Result<()> {
    struct Draw<'a>(&'a Labels, &'a [Point]);
    impl Draw<'_> {
        fn on<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<()> {
            let (labels, points) = (self.0, self.1);
            let e = |e: DrawingAreaErrorKind<DB::ErrorType>| anyhow!("chart: {e}");
            root.fill(&WHITE).map_err(e)?;
            let good: Vec<&Point> = points.iter().filter(|p| plottable(p)).collect();
            let xr = log_range(good.iter().map(|p| p.dx));
            let desc = y_desc(labels);
            let yr = log_range(good.iter().map(|p| p.error));
            let mut chart = ChartBuilder::on(root)
                .caption(format!("{}: convergence in dx", labels.title), ("sans-serif", 24))
                .margin(15)
                .x_label_area_size(50)
                .y_label_area_size(80)
                .build_cartesian_2d(log_axis(xr), log_axis(yr))
                .map_err(e)?;
            chart
                .configure_mesh()
                .x_desc("particle spacing dx (m)")
                .y_desc(&desc)
                .label_style(("sans-serif", 16))
                .axis_desc_style(("sans-serif", desc_size(&desc)))
                .x_label_formatter(&tick_label)
                .y_label_formatter(&tick_label)
                .draw()
                .map_err(e)?;
            for (k, (name, pts)) in series(points).iter().enumerate() {
                let color = colour(k);
                let order =
                    observed_order(pts).map_or_else(|| "order n/a".to_string(), |p| format!("order {p:.2}"));
                let xy: Vec<(f64, f64)> = pts.iter().map(|p| (p.dx, p.error)).collect();
                chart
                    .draw_series({
                        let (dash, gap) = dashes(k);
                        DashedLineSeries::new(xy.clone(), dash, gap, color.stroke_width(2))
                    })
                    .map_err(e)?
                    .label(format!("{name}: {order}"))
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2)));
                let (radius, style) = marker(k, color);
                chart.draw_series(xy.iter().map(|&c| Circle::new(c, radius, style))).map_err(e)?;
            }
            chart
                .configure_series_labels()
                .position(SeriesLabelPosition::LowerRight)
                .label_font(("sans-serif", 15))
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK)
                .draw()
                .map_err(e)?;
            Ok(())
        }
    }
    let d = Draw(labels, points);
    both_dyn(dir, "convergence", |r| d.on(r), |r| d.on(r))
}

/// Writes `dir/NAME.svg` with `svg` and `dir/NAME.png` with `png` (the same drawing, on each
/// backend).
fn both_dyn(
    dir: &Path,
    name: &str,
    svg: impl Fn(&DrawingArea<SVGBackend, Shift>) -> Result<()>,
    png: impl Fn(&DrawingArea<BitMapBackend, Shift>) -> Result<()>,
) -> Result<()> {
    both_sized(dir, name, SIZE, svg, png)
}

/// Draws a chart of `size` pixels into `dir/NAME.svg` and `dir/NAME.png`.
pub(super) fn both_sized(
    dir: &Path,
    name: &str,
    size: (u32, u32),
    svg: impl Fn(&DrawingArea<SVGBackend, Shift>) -> Result<()>,
    png: impl Fn(&DrawingArea<BitMapBackend, Shift>) -> Result<()>,
) -> Result<()> {
    register_font();
    let svg_path = dir.join(format!("{name}.svg"));
    let png_path = dir.join(format!("{name}.png"));
    {
        let root = SVGBackend::new(&svg_path, size).into_drawing_area();
        svg(&root)?;
        root.present().map_err(|e| anyhow!("{}: {e}", svg_path.display()))?;
    }
    let root = BitMapBackend::new(&png_path, size).into_drawing_area();
    png(&root)?;
    root.present().map_err(|e| anyhow!("{}: {e}", png_path.display()))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn p(series: &str, dx: f64, cost: f64, error: f64) -> Point {
        Point { series: series.into(), dx, cost, error }
    }

    #[test]
    fn pareto_front_keeps_the_non_dominated_points() {
        let pts = [
            p("a", 1.0, 1.0, 0.5),
            p("a", 0.5, 4.0, 0.1),
            p("b", 1.0, 2.0, 0.6),
            p("b", 0.5, 3.0, 0.2),
            p("c", 1.0, 5.0, f64::NAN),
        ];
        assert_eq!(pareto_front(&pts), vec![0, 3, 1]);
    }

    #[test]
    fn ticks_are_one_two_five_per_decade() {
        assert_eq!(ticks(&(0.15..30.0), false), vec![0.2, 0.5, 1.0, 2.0, 5.0, 10.0, 20.0]);
        assert_eq!(tick_label(&0.025), "0.025");
        assert_eq!(tick_label(&2e-5), "2e-5");
        assert_eq!(tick_label(&20.0), "20");
        // The free jet's dx axis, b/6 to b/4 with log_range's margin: one 1-2-5 value inside.
        let dx = log_range([0.02 / 6.0, 0.005].into_iter());
        assert_eq!(ticks(&dx, false), vec![0.005]);
        let keys: Vec<String> = key_ticks(&dx).iter().map(tick_label).collect();
        assert_eq!(keys, ["0.003", "0.004", "0.005", "0.006", "0.007"]);
        assert_eq!(key_ticks(&(0.15..30.0)), ticks(&(0.15..30.0), false));
    }

    #[test]
    fn long_axis_descriptions_get_a_smaller_font() {
        assert_eq!(desc_size("error (-): relative L2 error of u(y) vs the Poiseuille parabola"), 17);
        // The dam break's measure, 123 characters: 590 / (0.4 * 123) = 11.99, floored to 11.
        let dam = "error (-): largest relative surge-front error vs Martin & Moyce (1952), T = 0.84 to the wall, \
                   after a fitted start-up delay";
        assert_eq!(desc_size(dam), 11);
    }

    #[test]
    fn observed_order_is_the_log_log_slope() {
        let pts = [p("a", 0.1, 1.0, 2e-2), p("a", 0.05, 1.0, 5e-3), p("a", 0.025, 1.0, 1.25e-3)];
        let refs: Vec<&Point> = pts.iter().collect();
        assert!((observed_order(&refs).unwrap() - 2.0).abs() < 1e-12);
        assert_eq!(observed_order(&refs[..1]), None);
    }

    #[test]
    fn charts_are_written_as_svg_and_png() {
        let dir = tempfile::tempdir().unwrap();
        let pts = [p("h=1.33", 0.02, 1.0, 0.05), p("h=1.33", 0.01, 4.0, 0.02), p("h=1.5", 0.02, 1.5, 0.03)];
        let labels =
            Labels { title: "test".into(), measure: "relative error".into(), cost: "wall time (s)".into() };
        study_chart(dir.path(), &labels, &pts).unwrap();
        convergence_chart(dir.path(), &labels, &pts).unwrap();
        for f in ["study.svg", "study.png", "convergence.svg", "convergence.png"] {
            let bytes = std::fs::read(dir.path().join(f)).unwrap();
            assert!(bytes.len() > 1000, "{f}: {} bytes", bytes.len());
        }
        let svg = std::fs::read_to_string(dir.path().join("convergence.svg")).unwrap();
        assert!(svg.contains("order 1.32"), "the order of the h=1.33 pair is in the legend");
        assert!(std::fs::read_to_string(dir.path().join("study.svg")).unwrap().contains("Pareto front"));
    }
}
