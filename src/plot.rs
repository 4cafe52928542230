//! Colour maps of sweep results (PNG and SVG), like the paper's blpc maps: one cell per point,
//! coloured by z (viridis), with markers for the regimes and the maximum annotated.
use crate::io::atomic::write_atomic;
use crate::io::csv::column;
use anyhow::{Context, Result, bail};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::colors::colormaps::ViridisRGB;
use std::path::{Path, PathBuf};
use std::sync::Once;

/// The points of a map: (x, y, z, status) per row of a results CSV.
#[derive(Debug, Clone)]
pub struct MapData {
    pub x: String,
    pub y: String,
    pub z: String,
    pub points: Vec<(f64, f64, f64, String)>,
    /// Polylines drawn over the cells (streamlines), in plot coordinates.
    pub lines: Vec<Vec<(f64, f64)>>,
}

/// Reads columns `x`, `y`, `z` (and `status`, if present) of a results CSV. Rows whose x or y
/// is not a number are skipped; a z that is not a number is NaN (drawn grey).
pub fn read_map(path: &Path, x: &str, y: &str, z: &str) -> Result<MapData> {
    let mut r =
        csv::Reader::from_path(path).with_context(|| format!("reading {}", path.display()))?;
    let header: Vec<String> = r.headers()?.iter().map(str::to_string).collect();
    let (ix, iy, iz) = (
        column(&header, x, "--x")?,
        column(&header, y, "--y")?,
        column(&header, z, "--z")?,
    );
    let is = header.iter().position(|h| h == "status");
    let mut points = Vec::new();
    for row in r.records() {
        let row = row?;
        let num = |i: usize| row.get(i).and_then(|v| v.parse::<f64>().ok());
        if let (Some(px), Some(py)) = (num(ix), num(iy)) {
            let status = is.and_then(|i| row.get(i)).unwrap_or("").to_string();
            points.push((px, py, num(iz).unwrap_or(f64::NAN), status));
        }
    }
    if points.is_empty() {
        bail!("{}: no rows with numeric {x} and {y}", path.display());
    }
    Ok(MapData {
        x: x.into(),
        y: y.into(),
        z: z.into(),
        points,
        lines: Vec::new(),
    })
}

/// Cell edges around sorted distinct values (equal to 1e-9 relative): midpoints, the ends
/// extended by half a spacing.
fn edges(values: &mut Vec<f64>) -> Vec<f64> {
    values.sort_by(f64::total_cmp);
    let scale = values
        .iter()
        .fold(0.0f64, |m, v| m.max(v.abs()))
        .max(1e-300);
    values.dedup_by(|a, b| (*a - *b).abs() <= 1e-9 * scale);
    if values.len() == 1 {
        let h = 0.5f64.max(0.05 * values[0].abs());
        return vec![values[0] - h, values[0] + h];
    }
    let mut e = vec![values[0] - 0.5 * (values[1] - values[0])];
    e.extend(values.windows(2).map(|w| 0.5 * (w[0] + w[1])));
    let n = values.len();
    e.push(values[n - 1] + 0.5 * (values[n - 1] - values[n - 2]));
    e
}

/// Edges of the cell of the distinct value nearest to `v`.
fn cell(values: &[f64], edges: &[f64], v: f64) -> (f64, f64) {
    let k = (0..values.len())
        .min_by(|&i, &j| (values[i] - v).abs().total_cmp(&(values[j] - v).abs()))
        .unwrap_or(0);
    (edges[k], edges[k + 1])
}

/// A number with at most four decimals, trailing zeros dropped.
pub fn short(v: f64) -> String {
    let t = format!("{v:.4}");
    let t = t.trim_end_matches('0').trim_end_matches('.');
    if t == "-0" { "0".into() } else { t.into() }
}

fn register_font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        let font: &'static [u8] = include_bytes!("../assets/fonts/DejaVuSans.ttf");
        plotters::style::register_font("sans-serif", FontStyle::Normal, font)
            .unwrap_or_else(|_| panic!("bundled font is a valid TTF"));
    });
}

/// The point with the largest finite z among runs that completed (not stopped by self-contact,
/// divergence or an error).
pub fn maximum(d: &MapData) -> Option<&(f64, f64, f64, String)> {
    d.points
        .iter()
        .filter(|p| {
            p.2.is_finite() && !matches!(p.3.as_str(), "self_contact" | "diverged" | "error")
        })
        .max_by(|a, b| a.2.total_cmp(&b.2))
}

/// Draws the map on `root`.
fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    d: &MapData,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    root.fill(&WHITE)?;
    let (w, _) = root.dim_in_pixel();
    let (map, bar) = root.split_horizontally(w.saturating_sub(130));
    let mut xs: Vec<f64> = d.points.iter().map(|p| p.0).collect();
    let mut ys: Vec<f64> = d.points.iter().map(|p| p.1).collect();
    let (ex, ey) = (edges(&mut xs), edges(&mut ys));
    let finite: Vec<f64> = d
        .points
        .iter()
        .map(|p| p.2)
        .filter(|z| z.is_finite())
        .collect();
    let zmin = finite.iter().copied().fold(f64::INFINITY, f64::min);
    let zmax = finite.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let (zmin, zmax) = if finite.is_empty() {
        (0.0, 1.0)
    } else if zmax > zmin {
        (zmin, zmax)
    } else {
        (zmin - 0.5, zmax + 0.5)
    };
    let best = maximum(d);
    let caption = match best {
        Some(b) => format!(
            "{} over {} × {}: max {} at ({}, {})",
            d.z,
            d.x,
            d.y,
            short(b.2),
            short(b.0),
            short(b.1)
        ),
        None => format!("{} over {} × {}", d.z, d.x, d.y),
    };
    let mut chart = ChartBuilder::on(&map)
        .caption(caption, ("sans-serif", 18))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(55)
        .build_cartesian_2d(ex[0]..ex[ex.len() - 1], ey[0]..ey[ey.len() - 1])?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc(d.x.as_str())
        .y_desc(d.y.as_str())
        .label_style(("sans-serif", 13))
        .draw()?;
    chart.draw_series(d.points.iter().map(|(x, y, z, _)| {
        let (x0, x1) = cell(&xs, &ex, *x);
        let (y0, y1) = cell(&ys, &ey, *y);
        let colour = if z.is_finite() {
            ViridisRGB::get_color_normalized(*z, zmin, zmax)
        } else {
            RGBColor(200, 200, 200)
        };
        Rectangle::new([(x0, y0), (x1, y1)], colour.filled())
    }))?;
    for line in &d.lines {
        chart.draw_series(LineSeries::new(
            line.iter().copied(),
            WHITE.mix(0.8).stroke_width(1),
        ))?;
    }
    let marker = |status: &str| match status {
        "self_contact" => "×",
        "floppy" => "○",
        "unsteady" => "△",
        "diverged" | "error" => "■",
        _ => "",
    };
    chart.draw_series(d.points.iter().filter(|p| !marker(&p.3).is_empty()).map(
        |(x, y, _, s)| {
            Text::new(
                marker(s),
                (*x, *y),
                ("sans-serif", 16).into_font().color(&WHITE).pos(
                    plotters::style::text_anchor::Pos::new(
                        plotters::style::text_anchor::HPos::Center,
                        plotters::style::text_anchor::VPos::Center,
                    ),
                ),
            )
        },
    ))?;
    if let Some(b) = best {
        chart.draw_series(std::iter::once(Circle::new(
            (b.0, b.1),
            7,
            RED.stroke_width(3),
        )))?;
    }
    // Colour bar with the regime legend under it.
    let mut bar_chart = ChartBuilder::on(&bar)
        .margin_top(40)
        .margin_bottom(120)
        .margin_right(30)
        .y_label_area_size(55)
        .build_cartesian_2d(0.0..1.0, zmin..zmax)?;
    bar_chart
        .configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .label_style(("sans-serif", 12))
        .draw()?;
    let n = 100;
    bar_chart.draw_series((0..n).map(|k| {
        let (a, b) = (
            zmin + (zmax - zmin) * k as f64 / n as f64,
            zmin + (zmax - zmin) * (k + 1) as f64 / n as f64,
        );
        Rectangle::new(
            [(0.0, a), (1.0, b)],
            ViridisRGB::get_color_normalized(0.5 * (a + b), zmin, zmax).filled(),
        )
    }))?;
    let (_, bh) = bar.dim_in_pixel();
    for (k, line) in [
        "○ floppy",
        "△ unsteady",
        "× self contact",
        "■ diverged",
        "red: maximum",
    ]
    .iter()
    .enumerate()
    {
        bar.draw(&Text::new(
            *line,
            (5, bh as i32 - 110 + 20 * k as i32),
            ("sans-serif", 12),
        ))?;
    }
    root.present()?;
    Ok(())
}

/// Renders `$draw(&root)` to `$prefix.svg` and `$prefix.png` of `$size`, each written
/// atomically (the PNG through a hidden temporary file renamed into place).
macro_rules! write_svg_and_png {
    ($prefix:expr, $size:expr, $draw:expr) => {{
        register_font();
        let prefix: &Path = $prefix;
        let svg_path = prefix.with_extension("svg");
        let mut svg = String::new();
        {
            let root = SVGBackend::with_string(&mut svg, $size).into_drawing_area();
            $draw(&root).map_err(|e| anyhow::anyhow!("drawing the SVG: {e}"))?;
        }
        write_atomic(&svg_path, svg.as_bytes())?;
        let png_path = prefix.with_extension("png");
        let name = png_path
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        let tmp = png_path.with_file_name(format!(".{name}.partial.png"));
        {
            let root = BitMapBackend::new(&tmp, $size).into_drawing_area();
            $draw(&root).map_err(|e| anyhow::anyhow!("drawing the PNG: {e}"))?;
        }
        std::fs::rename(&tmp, &png_path)
            .with_context(|| format!("writing {}", png_path.display()))?;
        Ok((png_path, svg_path))
    }};
}

/// Writes `<prefix>.png` (1000×700) and `<prefix>.svg`, each atomically.
pub fn write_map(d: &MapData, prefix: &Path) -> Result<(PathBuf, PathBuf)> {
    write_svg_and_png!(prefix, (1000u32, 700u32), |root| draw(root, d))
}

/// Draws a parity plot of (surrogate, full) pairs with the line y = x.
fn draw_parity<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    pairs: &[(f64, f64)],
    title: &str,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    root.fill(&WHITE)?;
    let finite: Vec<f64> = pairs
        .iter()
        .flat_map(|p| [p.0, p.1])
        .filter(|v| v.is_finite())
        .collect();
    let lo = finite.iter().copied().fold(0.0f64, f64::min);
    let hi = finite.iter().copied().fold(0.0f64, f64::max);
    let pad = 0.05 * (hi - lo).max(1e-6);
    let (lo, hi) = (lo - pad, hi + pad);
    let mut chart = ChartBuilder::on(root)
        .caption(title, ("sans-serif", 16))
        .margin(15)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(lo..hi, lo..hi)?;
    chart
        .configure_mesh()
        .x_desc("surrogate blpc")
        .y_desc("full blpc")
        .label_style(("sans-serif", 13))
        .draw()?;
    chart.draw_series(LineSeries::new([(lo, lo), (hi, hi)], BLACK.mix(0.5)))?;
    chart.draw_series(
        pairs
            .iter()
            .filter(|p| p.0.is_finite() && p.1.is_finite())
            .map(|p| Circle::new(*p, 5, BLUE.filled())),
    )?;
    root.present()?;
    Ok(())
}

/// Writes `<prefix>.png` and `<prefix>.svg` parity plots (700×700), each atomically.
pub fn write_parity(
    pairs: &[(f64, f64)],
    title: &str,
    prefix: &Path,
) -> Result<(PathBuf, PathBuf)> {
    write_svg_and_png!(prefix, (700u32, 700u32), |root| draw_parity(
        root, pairs, title
    ))
}

/// Draws the speed–versatility trade-off: every swimming point (versatility, objective), the
/// front in red and joined, and the versatility threshold x = 0.
fn draw_pareto<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    points: &[(f64, f64, bool)],
    goal: &str,
    title: &str,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    root.fill(&WHITE)?;
    let range = |f: fn(&(f64, f64, bool)) -> f64, with_zero: bool| {
        let (lo, hi) = points.iter().map(f).filter(|v| v.is_finite()).fold(
            if with_zero {
                (0.0, 0.0)
            } else {
                (f64::INFINITY, f64::NEG_INFINITY)
            },
            |(lo, hi), v| (lo.min(v), hi.max(v)),
        );
        let (lo, hi) = if lo.is_finite() { (lo, hi) } else { (0.0, 1.0) };
        let pad = 0.05 * (hi - lo).max(1e-6);
        (lo - pad)..(hi + pad)
    };
    let (xs, ys) = (range(|p| p.0, true), range(|p| p.1, true));
    let mut chart = ChartBuilder::on(root)
        .caption(title, ("sans-serif", 16))
        .margin(15)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(xs, ys.clone())?;
    chart
        .configure_mesh()
        .x_desc("versatility (smallest of the stability and reversal margins)")
        .y_desc(goal)
        .label_style(("sans-serif", 13))
        .draw()?;
    chart.draw_series(LineSeries::new(
        [(0.0, ys.start), (0.0, ys.end)],
        BLACK.mix(0.4),
    ))?;
    chart.draw_series(
        points
            .iter()
            .filter(|p| !p.2)
            .map(|p| Circle::new((p.0, p.1), 4, BLACK.mix(0.35).filled())),
    )?;
    let mut front: Vec<(f64, f64)> = points.iter().filter(|p| p.2).map(|p| (p.0, p.1)).collect();
    front.sort_by(|a, b| a.0.total_cmp(&b.0));
    chart.draw_series(LineSeries::new(front.iter().copied(), RED.stroke_width(2)))?;
    chart.draw_series(front.iter().map(|p| Circle::new(*p, 5, RED.filled())))?;
    root.present()?;
    Ok(())
}

/// Writes `<prefix>.png` and `<prefix>.svg` of the speed–versatility trade-off (800×600),
/// each atomically: (versatility, objective, on the front) per point.
pub fn write_pareto(
    points: &[(f64, f64, bool)],
    goal: &str,
    title: &str,
    prefix: &Path,
) -> Result<(PathBuf, PathBuf)> {
    write_svg_and_png!(prefix, (800u32, 600u32), |root| draw_pareto(
        root, points, goal, title
    ))
}
