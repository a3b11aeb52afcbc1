//! The sweep's chart, `sweep.svg` and `sweep.png`: each jet measure against each varied
//! field, one panel a (measure, field) pair, one line a combination of the other fields'
//! values, the measure's definition written over its panels. A field whose values are not
//! all numbers is drawn at evenly spaced positions labelled with its values.

use std::path::Path;

use anyhow::{Result, anyhow};
use plotters::coord::Shift;
use plotters::prelude::*;

use super::chart::{both_sized, colour, dashes, marker, tick_label};
use super::plan::Vary;
use super::short;
use super::table::Row;
use crate::diagnostics::jet::{MEASURES, MeasureDef};

/// Measures drawn (those with a value in some run); the others are in sweep.csv only.
const LEFT_OUT: &[&str] = &["penetration_at_boundary", "samples", "jet_velocity_m_s"];

const PANEL: (u32, u32) = (520, 330);
const TITLE_H: u32 = 40;
/// Panels a row: (measure, field) pairs in reading order, a measure's fields side by side.
const GRID_COLUMNS: usize = 3;

/// One panel's lines: (name, points (x, y)).
type Lines = Vec<(String, Vec<(f64, f64)>)>;

/// Draws `dir/sweep.svg/png` from the rows (runs with status `ok`).
pub fn sweep_chart(dir: &Path, title: &str, vary: &[Vary], rows: &[&Row]) -> Result<()> {
    let ok: Vec<&Row> =
        rows.iter().copied().filter(|r| r.get("status").map(String::as_str) == Some("ok")).collect();
    let num = |r: &Row, k: &str| r.get(k).and_then(|v| v.parse::<f64>().ok()).filter(|v| v.is_finite());
    let measures: Vec<&MeasureDef> = MEASURES
        .iter()
        .filter(|m| !LEFT_OUT.contains(&m.column))
        .filter(|m| ok.iter().any(|r| num(r, m.column).is_some()))
        .collect();
    let n = (measures.len() * vary.len()).max(1);
    let (cols, nrows) = (GRID_COLUMNS.min(n), n.div_ceil(GRID_COLUMNS));
    let size = (PANEL.0 * cols as u32, TITLE_H + PANEL.1 * nrows as u32);
    struct Draw<'a> {
        title: &'a str,
        vary: &'a [Vary],
        ok: &'a [&'a Row],
        measures: &'a [&'a MeasureDef],
    }
    impl Draw<'_> {
        fn on<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<()> {
            let e = |e: DrawingAreaErrorKind<DB::ErrorType>| anyhow!("chart: {e}");
            root.fill(&WHITE).map_err(e)?;
            let (top, body) = root.split_vertically(TITLE_H);
            top.titled(self.title, ("sans-serif", 18)).map_err(e)?;
            if self.measures.is_empty() {
                body.draw_text("no run measured a jet", &("sans-serif", 20).into_text_style(&body), (20, 20))
                    .map_err(e)?;
                return Ok(());
            }
            let pairs: Vec<(&MeasureDef, &Vary)> =
                self.measures.iter().flat_map(|&m| self.vary.iter().map(move |v| (m, v))).collect();
            let cols = GRID_COLUMNS.min(pairs.len());
            let cells = body.split_evenly((pairs.len().div_ceil(cols), cols));
            for (cell, (m, v)) in cells.iter().zip(pairs) {
                panel(cell, m, v, self.vary, self.ok)?;
            }
            Ok(())
        }
    }
    let d = Draw { title, vary, ok: &ok, measures: &measures };
    both_sized(dir, "sweep", size, |r| d.on(r), |r| d.on(r))
}

/// The x position of a row's value of `v`: the number, or the value's index among `v`'s
/// values where they are not all numbers.
fn x_of(v: &Vary, value: &str) -> Option<f64> {
    if v.values.iter().all(|s| s.parse::<f64>().is_ok()) {
        value.parse().ok()
    } else {
        v.values.iter().position(|s| s == value).map(|k| k as f64)
    }
}

/// One panel: measure `m` against field `v`, a line per combination of the other fields.
fn panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    m: &MeasureDef,
    v: &Vary,
    vary: &[Vary],
    rows: &[&Row],
) -> Result<()> {
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| anyhow!("chart: {e}");
    let others: Vec<&Vary> = vary.iter().filter(|o| o.key != v.key).collect();
    let mut lines: Lines = Vec::new();
    for r in rows {
        let (Some(x), Some(y)) = (
            r.get(&v.key).and_then(|val| x_of(v, val)),
            r.get(m.column).and_then(|s| s.parse::<f64>().ok()).filter(|y| y.is_finite()),
        ) else {
            continue;
        };
        let name = if others.is_empty() {
            "runs".to_string()
        } else {
            others
                .iter()
                .map(|o| format!("{}={}", short(&o.key), r.get(&o.key).map_or("", String::as_str)))
                .collect::<Vec<_>>()
                .join(", ")
        };
        match lines.iter_mut().find(|l| l.0 == name) {
            Some(l) => l.1.push((x, y)),
            None => lines.push((name, vec![(x, y)])),
        }
    }
    for l in &mut lines {
        l.1.sort_by(|a, b| a.0.total_cmp(&b.0));
    }
    let pts = lines.iter().flat_map(|l| l.1.iter());
    let (mut x0, mut x1, mut y0, mut y1) =
        (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
    for &(x, y) in pts {
        (x0, x1, y0, y1) = (x0.min(x), x1.max(x), y0.min(y), y1.max(y));
    }
    if !x0.is_finite() {
        return Ok(());
    }
    let pad = |a: f64, b: f64| {
        let d = if b > a { 0.08 * (b - a) } else { 0.1 * a.abs().max(1e-6) };
        (a - d, b + d)
    };
    let ((x0, x1), (y0, y1)) = (pad(x0, x1), pad(y0, y1));
    // The definition, wrapped, over the panel.
    let words: Vec<&str> = m.definition.split_whitespace().collect();
    let mut text_lines = vec![String::new()];
    for w in words {
        let cur = text_lines.last_mut().expect("one line at least");
        if cur.len() + w.len() + 1 > 78 && !cur.is_empty() {
            text_lines.push(w.to_string());
        } else {
            if !cur.is_empty() {
                cur.push(' ');
            }
            cur.push_str(w);
        }
    }
    let text_h = 14 * text_lines.len().min(4) as u32 + 6;
    let (head, plot) = area.split_vertically(text_h);
    for (k, l) in text_lines.iter().take(4).enumerate() {
        head.draw_text(l, &("sans-serif", 12).into_text_style(&head), (8, 3 + 14 * k as i32)).map_err(e)?;
    }
    let categorical = !v.values.iter().all(|s| s.parse::<f64>().is_ok());
    let mut chart = ChartBuilder::on(&plot)
        .margin(8)
        .x_label_area_size(36)
        .y_label_area_size(62)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(e)?;
    let values = v.values.clone();
    let x_fmt = move |x: &f64| {
        if categorical {
            let k = x.round();
            if (x - k).abs() < 1e-6 && k >= 0.0 {
                values.get(k as usize).cloned().unwrap_or_default()
            } else {
                String::new()
            }
        } else {
            tick_label(x)
        }
    };
    chart
        .configure_mesh()
        .x_desc(v.key.as_str())
        .x_label_formatter(&x_fmt)
        .y_label_formatter(&tick_label)
        .x_labels(if categorical { v.values.len() * 2 + 1 } else { 6 })
        .label_style(("sans-serif", 12))
        .axis_desc_style(("sans-serif", 13))
        .draw()
        .map_err(e)?;
    for (k, (name, xy)) in lines.iter().enumerate() {
        let color = colour(k);
        let (dash, gap) = dashes(k);
        chart
            .draw_series(DashedLineSeries::new(xy.clone(), dash, gap, color.stroke_width(2)))
            .map_err(e)?
            .label(name.clone())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], color.stroke_width(2)));
        let (radius, style) = marker(k, color);
        chart.draw_series(xy.iter().map(|&c| Circle::new(c, radius, style))).map_err(e)?;
    }
    if lines.len() > 1 {
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .label_font(("sans-serif", 11))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .draw()
            .map_err(e)?;
    }
    Ok(())
}
