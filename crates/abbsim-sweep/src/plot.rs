//! PNG output: a stability map with labelled axes, a legend and its boundary, and line plots of
//! time responses.
//!
//! Drawing is done by `plotters` into an RGB buffer and encoded by `png`. Text uses DejaVu Sans,
//! embedded in the binary (`assets/DejaVuSans.ttf`, Bitstream Vera licence in
//! `assets/DejaVuSans-LICENSE.txt`), so the output does not depend on the fonts installed.
//! Logarithmic axes are drawn in log10 of the value and labelled so.

use std::path::Path;
use std::sync::OnceLock;

use plotters::prelude::*;
use plotters::style::FontStyle;

/// The colour type of the plots (plotters'), re-exported for callers that pick colours.
pub use plotters::style::RGBColor;

use crate::base::{AxisKey, MapBase};
use crate::boundary::Boundary;
use crate::fill::{CellVerdict, StabilityMap};
use crate::grid::{Axis, Scale};
use crate::write::{WriteError, io_err};

static FONT: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");
static FONT_OK: OnceLock<bool> = OnceLock::new();

fn font_ready() -> bool {
    *FONT_OK.get_or_init(|| {
        [
            FontStyle::Normal,
            FontStyle::Bold,
            FontStyle::Italic,
            FontStyle::Oblique,
        ]
        .iter()
        .all(|s| plotters::style::register_font("sans-serif", *s, FONT).is_ok())
    })
}

/// Smallest size, pixels (width, height), of a map or category PNG.
pub const MIN_PNG_SIZE: (u32, u32) = (200, 150);

/// Largest size, pixels (width, height), of a map or category PNG.
pub const MAX_PNG_SIZE: (u32, u32) = (8000, 8000);

/// `true` if a map or category PNG of `(width, height)` pixels can be drawn: within
/// [`MIN_PNG_SIZE`] .. [`MAX_PNG_SIZE`] (callers check it before any work or any file).
pub fn png_size_ok((width, height): (u32, u32)) -> bool {
    (MIN_PNG_SIZE.0..=MAX_PNG_SIZE.0).contains(&width)
        && (MIN_PNG_SIZE.1..=MAX_PNG_SIZE.1).contains(&height)
}

/// Colour of each verdict on the maps.
pub fn verdict_colour(v: CellVerdict) -> RGBColor {
    match v {
        CellVerdict::Stable => RGBColor(120, 190, 120),
        CellVerdict::Unstable => RGBColor(235, 235, 235),
        CellVerdict::Marginal => RGBColor(240, 200, 80),
        CellVerdict::NoEquilibrium => RGBColor(150, 150, 175),
        CellVerdict::Failed => RGBColor(220, 60, 60),
    }
}

/// Legend label of each verdict on the maps.
pub fn verdict_label(v: CellVerdict) -> &'static str {
    match v {
        CellVerdict::Stable => "stable (balancing)",
        CellVerdict::Unstable => "unstable",
        CellVerdict::Marginal => "marginal",
        CellVerdict::NoEquilibrium => "no balanced equilibrium",
        CellVerdict::Failed => "failed",
    }
}

fn encode_png(path: &Path, buf: &[u8], w: u32, h: u32) -> Result<(), WriteError> {
    let file = std::fs::File::create(path).map_err(io_err(path))?;
    let mut enc = png::Encoder::new(std::io::BufWriter::new(file), w, h);
    enc.set_color(png::ColorType::Rgb);
    enc.set_depth(png::BitDepth::Eight);
    let plot_err = |e: png::EncodingError| WriteError::Plot {
        path: path.to_path_buf(),
        message: e.to_string(),
    };
    let mut writer = enc.write_header().map_err(plot_err)?;
    writer.write_image_data(buf).map_err(plot_err)?;
    writer.finish().map_err(plot_err)
}

fn pe<E: std::fmt::Display>(path: &Path, e: E) -> WriteError {
    WriteError::Plot {
        path: path.to_path_buf(),
        message: e.to_string(),
    }
}

/// Plot coordinate of an axis value (log10 on log axes).
fn coord<K: AxisKey>(a: &Axis<K>, v: f64) -> f64 {
    if a.scale() == Scale::Log {
        v.log10()
    } else {
        v
    }
}

/// Cell edges of an axis in plot coordinates: midpoints between neighbours, half a step beyond
/// the ends (a one-point axis gets a unit-wide cell).
fn edges<K: AxisKey>(a: &Axis<K>) -> Vec<f64> {
    let c: Vec<f64> = a.values().iter().map(|&v| coord(a, v)).collect();
    let n = c.len();
    if n == 1 {
        let w = if c[0] == 0.0 { 0.5 } else { 0.5 * c[0].abs() };
        return vec![c[0] - w, c[0] + w];
    }
    let mut e = Vec::with_capacity(n + 1);
    e.push(c[0] - 0.5 * (c[1] - c[0]));
    for i in 0..n - 1 {
        e.push(0.5 * (c[i] + c[i + 1]));
    }
    e.push(c[n - 1] + 0.5 * (c[n - 1] - c[n - 2]));
    e
}

/// The axis label of a map from its parameter (`log10 ...` on a log axis).
pub fn axis_label<K: AxisKey>(a: &Axis<K>) -> String {
    if a.scale() == Scale::Log {
        format!("log10 {}", a.param().key_label())
    } else {
        a.param().key_label()
    }
}

/// Draw `map` (and its boundary, if given) to a PNG of `width × height` pixels at `path`.
///
/// Cells are coloured by verdict, the legend lists the verdicts present and the boundary; the
/// title is `title`. Without a usable font (never, with the embedded one) the text is omitted.
///
/// # Errors
/// [`WriteError`] if the file cannot be written or the size is below 200 × 150 or above
/// 8000 × 8000 pixels.
pub fn map_png<B: MapBase>(
    map: &StabilityMap<B>,
    boundary: Option<&Boundary>,
    title: &str,
    path: &Path,
    size: (u32, u32),
) -> Result<(), WriteError> {
    let labels = (axis_label(&map.grid.x), axis_label(&map.grid.y));
    map_png_labelled(map, boundary, title, (&labels.0, &labels.1), path, size)
}

/// [`map_png`] with the axis labels `(x, y)` given (e.g. a paper figure's).
///
/// # Errors
/// As [`map_png`].
pub fn map_png_labelled<B: MapBase>(
    map: &StabilityMap<B>,
    boundary: Option<&Boundary>,
    title: &str,
    (x_label, y_label): (&str, &str),
    path: &Path,
    (width, height): (u32, u32),
) -> Result<(), WriteError> {
    if !png_size_ok((width, height)) {
        return Err(WriteError::Plot {
            path: path.to_path_buf(),
            message: format!("image size {width}x{height} must be within 200x150 .. 8000x8000"),
        });
    }
    let text = font_ready();
    let mut buf = vec![255u8; width as usize * height as usize * 3];
    {
        let backend = BitMapBackend::<plotters::backend::RGBPixel>::with_buffer_and_format(
            &mut buf,
            (width, height),
        )
        .map_err(|e| pe(path, e))?;
        let root = backend.into_drawing_area();
        root.fill(&WHITE).map_err(|e| pe(path, e))?;
        let g = &map.grid;
        let (ex, ey) = (edges(&g.x), edges(&g.y));
        let (x0, x1) = (ex[0].min(ex[ex.len() - 1]), ex[0].max(ex[ex.len() - 1]));
        let (y0, y1) = (ey[0].min(ey[ey.len() - 1]), ey[0].max(ey[ey.len() - 1]));
        let mut cb = ChartBuilder::on(&root);
        cb.margin(12);
        if text {
            cb.caption(title, ("sans-serif", 20))
                .x_label_area_size(45)
                .y_label_area_size(70);
        }
        let mut chart = cb
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(|e| pe(path, e))?;
        if text {
            chart
                .configure_mesh()
                .disable_mesh()
                .x_desc(x_label)
                .y_desc(y_label)
                .axis_desc_style(("sans-serif", 16))
                .label_style(("sans-serif", 13))
                .draw()
                .map_err(|e| pe(path, e))?;
        }
        let counts = map.counts();
        let nx = g.x.len();
        for v in CellVerdict::ALL {
            if counts[v.code() as usize] == 0 {
                continue;
            }
            let colour = verdict_colour(v);
            let (ex, ey) = (&ex, &ey);
            let cells = map
                .verdict
                .iter()
                .enumerate()
                .filter(move |(_, c)| **c == v)
                .map(move |(i, _)| {
                    let (iy, ix) = (i / nx, i % nx);
                    Rectangle::new(
                        [(ex[ix], ey[iy]), (ex[ix + 1], ey[iy + 1])],
                        colour.filled(),
                    )
                });
            let s = chart.draw_series(cells).map_err(|e| pe(path, e))?;
            if text {
                s.label(verdict_label(v)).legend(move |(x, y)| {
                    Rectangle::new([(x, y - 6), (x + 14, y + 6)], colour.filled())
                });
            }
        }
        if let Some(b) = boundary {
            let mut first = true;
            for c in &b.curves {
                let pts: Vec<(f64, f64)> = c
                    .points
                    .iter()
                    .map(|&(x, y)| (coord(&g.x, x), coord(&g.y, y)))
                    .collect();
                let style = ShapeStyle::from(&BLACK).stroke_width(2);
                if pts.len() == 1 {
                    chart
                        .draw_series(std::iter::once(Circle::new(pts[0], 2, BLACK.filled())))
                        .map_err(|e| pe(path, e))?;
                    continue;
                }
                let s = chart
                    .draw_series(LineSeries::new(pts, style))
                    .map_err(|e| pe(path, e))?;
                if first && text {
                    s.label("boundary").legend(|(x, y)| {
                        PathElement::new(vec![(x, y), (x + 14, y)], BLACK.stroke_width(2))
                    });
                    first = false;
                }
            }
        }
        if text {
            chart
                .configure_series_labels()
                .position(SeriesLabelPosition::UpperRight)
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK)
                .label_font(("sans-serif", 13))
                .draw()
                .map_err(|e| pe(path, e))?;
        }
        root.present().map_err(|e| pe(path, e))?;
    }
    encode_png(path, &buf, width, height)
}

/// One panel of a line plot: a y-axis label and named series sharing the x values.
pub struct Panel<'a> {
    /// Label of the panel's y axis (with its unit).
    pub label: &'a str,
    /// `(name, values)` per series; each has as many values as the x axis.
    pub series: Vec<(&'a str, &'a [f64])>,
}

/// Panels stacked vertically over a shared x axis (e.g. a time response), as a PNG.
///
/// # Errors
/// [`WriteError`] if the file cannot be written, a series' length differs from `x`, or there is
/// nothing to draw.
pub fn lines_png(
    title: &str,
    x_label: &str,
    x: &[f64],
    panels: &[Panel<'_>],
    path: &Path,
    width: u32,
) -> Result<(), WriteError> {
    let bad = |m: String| WriteError::Plot {
        path: path.to_path_buf(),
        message: m,
    };
    if x.len() < 2 || panels.is_empty() {
        return Err(bad("a line plot needs at least 2 points and 1 panel".into()));
    }
    for p in panels {
        for (n, s) in &p.series {
            if s.len() != x.len() {
                return Err(bad(format!(
                    "series `{n}` has {} values but the x axis has {}",
                    s.len(),
                    x.len()
                )));
            }
        }
    }
    let text = font_ready();
    let panel_h = 220u32;
    let height = 40 + panel_h * panels.len() as u32;
    let width = width.clamp(300, 4000);
    let mut buf = vec![255u8; width as usize * height as usize * 3];
    {
        let backend = BitMapBackend::<plotters::backend::RGBPixel>::with_buffer_and_format(
            &mut buf,
            (width, height),
        )
        .map_err(|e| pe(path, e))?;
        let root = backend.into_drawing_area();
        root.fill(&WHITE).map_err(|e| pe(path, e))?;
        let root = if text {
            root.titled(title, ("sans-serif", 20))
                .map_err(|e| pe(path, e))?
        } else {
            root
        };
        let areas = root.split_evenly((panels.len(), 1));
        let finite = |v: &&f64| v.is_finite();
        let (xa, xb) = x
            .iter()
            .filter(finite)
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
                (a.min(v), b.max(v))
            });
        let colours = [BLUE, RED, GREEN, MAGENTA, CYAN, BLACK];
        for (area, p) in areas.iter().zip(panels) {
            let (mut ya, mut yb) = p
                .series
                .iter()
                .flat_map(|(_, s)| s.iter())
                .filter(finite)
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
                    (a.min(v), b.max(v))
                });
            if !(ya.is_finite() && yb.is_finite()) {
                (ya, yb) = (-1.0, 1.0);
            }
            if yb - ya <= 1e-300_f64.max(1e-12 * ya.abs()) {
                let w = if ya == 0.0 { 1.0 } else { 0.05 * ya.abs() };
                (ya, yb) = (ya - w, yb + w);
            }
            let mut cb = ChartBuilder::on(area);
            cb.margin(8);
            if text {
                cb.x_label_area_size(30).y_label_area_size(80);
            }
            let mut chart = cb
                .build_cartesian_2d(xa..xb, ya..yb)
                .map_err(|e| pe(path, e))?;
            if text {
                chart
                    .configure_mesh()
                    .x_desc(x_label)
                    .y_desc(p.label)
                    .label_style(("sans-serif", 12))
                    .axis_desc_style(("sans-serif", 14))
                    .draw()
                    .map_err(|e| pe(path, e))?;
            }
            for (k, (name, s)) in p.series.iter().enumerate() {
                let c = colours[k % colours.len()];
                let pts = x
                    .iter()
                    .zip(s.iter())
                    .filter(|(a, b)| a.is_finite() && b.is_finite())
                    .map(|(&a, &b)| (a, b));
                let ser = chart
                    .draw_series(LineSeries::new(pts, c))
                    .map_err(|e| pe(path, e))?;
                if text {
                    ser.label(*name).legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 14, y)], c.stroke_width(2))
                    });
                }
            }
            if text && p.series.len() > 1 {
                chart
                    .configure_series_labels()
                    .position(SeriesLabelPosition::UpperRight)
                    .background_style(WHITE.mix(0.85))
                    .border_style(BLACK)
                    .label_font(("sans-serif", 12))
                    .draw()
                    .map_err(|e| pe(path, e))?;
            }
        }
        root.present().map_err(|e| pe(path, e))?;
    }
    encode_png(path, &buf, width, height)
}

/// Cell edges of a list of values (midpoints between neighbours, half a step beyond the ends).
fn value_edges(c: &[f64]) -> Vec<f64> {
    let n = c.len();
    if n == 1 {
        let w = if c[0] == 0.0 { 0.5 } else { 0.5 * c[0].abs() };
        return vec![c[0] - w, c[0] + w];
    }
    let mut e = Vec::with_capacity(n + 1);
    e.push(c[0] - 0.5 * (c[1] - c[0]));
    for i in 0..n - 1 {
        e.push(0.5 * (c[i] + c[i + 1]));
    }
    e.push(c[n - 1] + 0.5 * (c[n - 1] - c[n - 2]));
    e
}

/// A map of categories (e.g. the outcomes of a basin of attraction) over the grid `x × y`
/// (strictly monotone values), `codes` row-major `(len(y), len(x))`, category `k` drawn in
/// `styles[k].1` and listed in the legend as `styles[k].0` where present.
///
/// # Errors
/// [`WriteError`] if the file cannot be written, the sizes disagree, a code has no style, or
/// the size is outside 200 × 150 .. 8000 × 8000 pixels.
pub fn category_png(
    title: &str,
    (x_label, x): (&str, &[f64]),
    (y_label, y): (&str, &[f64]),
    codes: &[u8],
    styles: &[(&str, RGBColor)],
    path: &Path,
    (width, height): (u32, u32),
) -> Result<(), WriteError> {
    if !png_size_ok((width, height)) {
        return Err(pe(
            path,
            format!("image size {width}x{height} must be within 200x150 .. 8000x8000"),
        ));
    }
    if x.is_empty() || y.is_empty() || codes.len() != x.len() * y.len() {
        return Err(pe(path, "the codes must fill the grid x × y"));
    }
    if codes.iter().any(|&c| c as usize >= styles.len()) {
        return Err(pe(path, "a code has no style"));
    }
    let text = font_ready();
    let mut buf = vec![255u8; width as usize * height as usize * 3];
    {
        let backend = BitMapBackend::<plotters::backend::RGBPixel>::with_buffer_and_format(
            &mut buf,
            (width, height),
        )
        .map_err(|e| pe(path, e))?;
        let root = backend.into_drawing_area();
        root.fill(&WHITE).map_err(|e| pe(path, e))?;
        let (ex, ey) = (value_edges(x), value_edges(y));
        let (x0, x1) = (ex[0].min(ex[ex.len() - 1]), ex[0].max(ex[ex.len() - 1]));
        let (y0, y1) = (ey[0].min(ey[ey.len() - 1]), ey[0].max(ey[ey.len() - 1]));
        let mut cb = ChartBuilder::on(&root);
        cb.margin(12);
        if text {
            cb.caption(title, ("sans-serif", 20))
                .x_label_area_size(45)
                .y_label_area_size(70);
        }
        let mut chart = cb
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(|e| pe(path, e))?;
        if text {
            chart
                .configure_mesh()
                .disable_mesh()
                .x_desc(x_label)
                .y_desc(y_label)
                .axis_desc_style(("sans-serif", 16))
                .label_style(("sans-serif", 13))
                .draw()
                .map_err(|e| pe(path, e))?;
        }
        let nx = x.len();
        for (k, &(name, colour)) in styles.iter().enumerate() {
            if !codes.iter().any(|&c| c as usize == k) {
                continue;
            }
            let (ex, ey) = (&ex, &ey);
            let cells = codes
                .iter()
                .enumerate()
                .filter(move |(_, c)| **c as usize == k)
                .map(move |(i, _)| {
                    let (iy, ix) = (i / nx, i % nx);
                    Rectangle::new(
                        [(ex[ix], ey[iy]), (ex[ix + 1], ey[iy + 1])],
                        colour.filled(),
                    )
                });
            let s = chart.draw_series(cells).map_err(|e| pe(path, e))?;
            if text {
                s.label(name).legend(move |(x, y)| {
                    Rectangle::new([(x, y - 6), (x + 14, y + 6)], colour.filled())
                });
            }
        }
        if text {
            chart
                .configure_series_labels()
                .position(SeriesLabelPosition::UpperRight)
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK)
                .label_font(("sans-serif", 13))
                .draw()
                .map_err(|e| pe(path, e))?;
        }
        root.present().map_err(|e| pe(path, e))?;
    }
    encode_png(path, &buf, width, height)
}
