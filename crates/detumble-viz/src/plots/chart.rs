//! Chart machinery shared by every plot: one figure of stacked panels (linear or log y, event
//! markers, legend) rendered to PNG and SVG at [`SIZE`] with the embedded DejaVu Sans, curves
//! decimated by bucket min/max so spikes survive. Knows nothing of runs or their columns.

use crate::{VizError, staged};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::{Path, PathBuf};

/// Pixel size of every plot.
pub const SIZE: (u32, u32) = (1200, 800);
const FONT: &str = "sans-serif";
const PALETTE: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(255, 127, 14),
    RGBColor(23, 190, 207),
];

static FONT_ONCE: std::sync::Once = std::sync::Once::new();

/// Registers the embedded font with plotters (once per process).
pub fn register_font() {
    FONT_ONCE.call_once(|| {
        // The bytes are a valid TTF shipped in the repository; failure would be a build defect.
        let _ = plotters::style::register_font(FONT, FontStyle::Normal, crate::DEJAVU_SANS);
    });
}

/// One curve.
#[derive(Debug, Clone)]
pub struct Line {
    /// Legend text.
    pub label: String,
    /// x values.
    pub x: Vec<f64>,
    /// y values (NaN = gap).
    pub y: Vec<f64>,
}

/// At most ~`2 * buckets` points, keeping each bucket's min and max (spikes survive).
fn decimate(x: &[f64], y: &[f64], buckets: usize) -> Vec<(f64, f64)> {
    let n = x.len().min(y.len());
    if n <= 2 * buckets {
        return x
            .iter()
            .zip(y)
            .filter(|(_, v)| v.is_finite())
            .map(|(a, b)| (*a, *b))
            .collect();
    }
    let k = n.div_ceil(buckets);
    let mut out = Vec::with_capacity(2 * buckets + 2);
    for start in (0..n).step_by(k) {
        let end = (start + k).min(n);
        let (mut lo, mut hi) = (None::<usize>, None::<usize>);
        for i in start..end {
            if !y[i].is_finite() {
                continue;
            }
            if lo.is_none_or(|j| y[i] < y[j]) {
                lo = Some(i);
            }
            if hi.is_none_or(|j| y[i] > y[j]) {
                hi = Some(i);
            }
        }
        if let (Some(a), Some(b)) = (lo, hi) {
            let (a, b) = (a.min(b), a.max(b));
            out.push((x[a], y[a]));
            if b != a {
                out.push((x[b], y[b]));
            }
        }
    }
    out
}

fn y_range(lines: &[Line], log: bool) -> (f64, f64) {
    let vals = lines
        .iter()
        .flat_map(|l| l.y.iter().copied())
        .filter(|v| v.is_finite() && (!log || *v > 0.0));
    let (lo, hi) = vals.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
        (a.min(v), b.max(v))
    });
    if !lo.is_finite() {
        return if log { (1e-16, 1.0) } else { (-1.0, 1.0) };
    }
    if log {
        let lo = lo.max(1e-18);
        (lo / 3.0, (hi * 3.0).max(lo * 10.0))
    } else {
        let pad = ((hi - lo) * 0.08).max(1e-12 * hi.abs().max(1.0)).max(1e-9);
        (lo - pad, hi + pad)
    }
}

fn err<E: std::fmt::Debug>(e: E) -> VizError {
    VizError::Draw(format!("{e:?}"))
}

/// A chart of `lines` on `area`, with vertical markers at `events`.
macro_rules! chart_body {
    ($area:expr, $title:expr, $xlab:expr, $ylab:expr, $x:expr, $yr:expr, $lines:expr, $events:expr, $ylo:expr, $yhi:expr, $yfmt:expr) => {{
        let mut c = ChartBuilder::on($area)
            .caption($title, (FONT, 26))
            .margin(18)
            .x_label_area_size(55)
            .y_label_area_size(95)
            .build_cartesian_2d($x.0..$x.1, $yr)
            .map_err(err)?;
        c.configure_mesh()
            .x_desc($xlab)
            .y_desc($ylab)
            .y_label_formatter($yfmt)
            .label_style((FONT, 18))
            .axis_desc_style((FONT, 20))
            .light_line_style(RGBColor(235, 235, 235))
            .draw()
            .map_err(err)?;
        for (i, l) in $lines.iter().enumerate() {
            let color = PALETTE[i % PALETTE.len()];
            c.draw_series(LineSeries::new(
                decimate(&l.x, &l.y, 1500),
                color.stroke_width(2),
            ))
            .map_err(err)?
            .label(l.label.clone())
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 24, y)], color.stroke_width(3))
            });
        }
        for (k, (t, name)) in $events.iter().enumerate() {
            let color = if k == 0 {
                RGBColor(90, 90, 90)
            } else {
                RGBColor(0, 140, 70)
            };
            let style = color.stroke_width(2);
            c.draw_series(std::iter::once(PathElement::new(
                vec![(*t, $ylo), (*t, $yhi)],
                style,
            )))
            .map_err(err)?
            .label(name.to_string())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], style));
        }
        c.configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK.mix(0.4))
            .label_font((FONT, 18))
            .position(SeriesLabelPosition::UpperRight)
            .draw()
            .map_err(err)?;
    }};
}

/// One panel of a figure.
pub struct Panel<'a> {
    /// Title.
    pub title: String,
    /// y-axis label with unit.
    pub ylab: String,
    /// Curves.
    pub lines: Vec<Line>,
    /// Log scale.
    pub log: bool,
    /// Event markers.
    pub events: Vec<(f64, &'a str)>,
}

/// One panel on `area`: a linear axis with as many decimals as a tenth of the range needs (so
/// ticks neither repeat nor run long), or a log axis where values ≤ 0 are left out.
fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    p: &Panel<'_>,
    x: (f64, f64),
) -> Result<(), VizError> {
    let (lo, hi) = y_range(&p.lines, p.log);
    let (title, ylab, xlab) = (p.title.as_str(), p.ylab.as_str(), "time (s)");
    if p.log {
        let positive: Vec<Line> = p
            .lines
            .iter()
            .map(|l| Line {
                label: l.label.clone(),
                x: l.x.clone(),
                y: l.y
                    .iter()
                    .map(|v| if *v > 0.0 { *v } else { f64::NAN })
                    .collect(),
            })
            .collect();
        let fmt = |v: &f64| format!("{v:.0e}");
        chart_body!(
            area,
            title,
            xlab,
            ylab,
            x,
            (lo..hi).log_scale(),
            positive,
            p.events,
            lo,
            hi,
            &fmt
        );
    } else {
        let decimals = (-((hi - lo) / 10.0).log10().floor()).clamp(0.0, 9.0) as usize;
        let fmt = move |v: &f64| format!("{v:.decimals$}");
        chart_body!(
            area,
            title,
            xlab,
            ylab,
            x,
            lo..hi,
            p.lines,
            p.events,
            lo,
            hi,
            &fmt
        );
    }
    Ok(())
}

fn render_panels<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    panels: &[Panel<'_>],
    x: (f64, f64),
) -> Result<(), VizError> {
    root.fill(&WHITE).map_err(err)?;
    let areas = root.split_evenly((panels.len(), 1));
    for (p, a) in panels.iter().zip(areas.iter()) {
        draw_panel(a, p, x)?;
    }
    root.present().map_err(err)
}

/// Writes `dir/name.png` and `dir/name.svg` of stacked panels, atomically.
pub fn save(
    dir: &Path,
    name: &str,
    panels: &[Panel<'_>],
    x: (f64, f64),
) -> Result<Vec<PathBuf>, VizError> {
    register_font();
    let png = dir.join(format!("{name}.png"));
    let svg = dir.join(format!("{name}.svg"));
    staged(&png, |tmp| {
        render_panels(BitMapBackend::new(tmp, SIZE).into_drawing_area(), panels, x)
    })?;
    staged(&svg, |tmp| {
        render_panels(SVGBackend::new(tmp, SIZE).into_drawing_area(), panels, x)
    })?;
    Ok(vec![png, svg])
}
