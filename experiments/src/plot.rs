//! Figures drawn with plotters: time-series panels laid out like the thesis's figures
//! (left: position mode, right: velocity mode), written as PNG and SVG.
//!
//! No system fonts are used: DejaVu Sans is bundled (`assets/DejaVuSans.ttf`, Bitstream Vera
//! licence in `assets/DejaVuSans-LICENSE.txt`) and registered with plotters' `ab_glyph`
//! font table under the family name [`FONT_FAMILY`], so the output is the same on every
//! machine.

use std::path::Path;
use std::sync::OnceLock;

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::FontStyle;

use crate::error::{ExperimentError, Result};
use crate::output::write_atomic;

/// The family name under which the bundled font is registered.
pub const FONT_FAMILY: &str = "dejavu-sans";

static FONT_BYTES: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");
static FONT_REGISTERED: OnceLock<bool> = OnceLock::new();

/// Registers the bundled font once per process.
///
/// # Errors
/// [`ExperimentError::Plot`] if the font data is rejected (it is compiled in, so only a
/// corrupted build can fail).
pub fn register_font() -> Result<()> {
    let ok = *FONT_REGISTERED.get_or_init(|| {
        plotters::style::register_font(FONT_FAMILY, FontStyle::Normal, FONT_BYTES).is_ok()
    });
    if ok {
        Ok(())
    } else {
        Err(ExperimentError::Plot {
            figure: "<font>".into(),
            reason: "bundled font rejected".into(),
        })
    }
}

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LineStyle {
    /// A solid line (the thesis's solid lines: arm position / velocity).
    Solid,
    /// A dashed line (the thesis's dotted lines: pendulum angle / reference).
    Dashed,
    /// Vertical error bars belonging to the series before it (drawn in its colour, no
    /// legend entry): point pairs `(x[2i], y[2i])`–`(x[2i+1], y[2i+1])`, built by
    /// [`Series::error_bars`].
    ErrorBars,
    /// Values off the panel's scale (e.g. unstable runs): a triangle at the top edge at each
    /// `x`; the `y` are ignored and do not stretch the axis.
    OffScale,
}

/// One curve of a panel.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Legend text.
    pub label: String,
    /// Abscissae (usually time, s).
    pub x: Vec<f64>,
    /// Ordinates.
    pub y: Vec<f64>,
    /// Solid or dashed.
    pub style: LineStyle,
}

impl Series {
    /// A solid or dashed line.
    pub fn line(label: impl Into<String>, x: Vec<f64>, y: Vec<f64>, style: LineStyle) -> Self {
        Self { label: label.into(), x, y, style }
    }

    /// Error bars from `lo[i]` to `hi[i]` at `x[i]` (a [`LineStyle::ErrorBars`] series; put it
    /// right after the line it belongs to). Non-finite bounds leave a bar out.
    pub fn error_bars(x: &[f64], lo: &[f64], hi: &[f64]) -> Self {
        let mut xs = Vec::with_capacity(2 * x.len());
        let mut ys = Vec::with_capacity(2 * x.len());
        for ((&x, &l), &h) in x.iter().zip(lo).zip(hi) {
            if x.is_finite() && l.is_finite() && h.is_finite() {
                xs.extend([x, x]);
                ys.extend([l, h]);
            }
        }
        Self { label: String::new(), x: xs, y: ys, style: LineStyle::ErrorBars }
    }
}

/// A tick label: plotters' pretty printer, except that a value that rounds to zero prints
/// without a sign (never "-0.0").
pub fn tick_label(v: f64) -> String {
    let s = plotters::data::float::FloatPrettyPrinter {
        allow_scientific: false,
        min_decimal: 1,
        max_decimal: 5,
    }
    .print(v);
    match s.strip_prefix('-') {
        Some(rest) if rest.chars().all(|c| c == '0' || c == '.') => rest.to_owned(),
        _ => s,
    }
}

/// One set of axes.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Panel {
    /// Panel caption.
    pub title: String,
    /// x-axis label.
    pub x_label: String,
    /// y-axis label.
    pub y_label: String,
    /// The curves.
    pub series: Vec<Series>,
}

/// A figure: a caption and panels laid out on a grid of `columns` columns.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Figure {
    /// Overall caption.
    pub title: String,
    /// The panels, row by row.
    pub panels: Vec<Panel>,
    /// Number of grid columns (1 or more).
    pub columns: usize,
}

/// Pixel size of one panel.
const PANEL_SIZE: (u32, u32) = (560, 380);
const TITLE_HEIGHT: u32 = 40;

const PALETTE: [RGBColor; 4] =
    [RGBColor(0, 0, 0), RGBColor(200, 30, 30), RGBColor(20, 90, 200), RGBColor(20, 140, 60)];

impl Figure {
    fn grid(&self) -> (u32, u32) {
        let cols = self.columns.max(1);
        let rows = self.panels.len().div_ceil(cols).max(1);
        (cols as u32, rows as u32)
    }

    /// Total pixel size.
    pub fn size(&self) -> (u32, u32) {
        let (c, r) = self.grid();
        (c * PANEL_SIZE.0, r * PANEL_SIZE.1 + TITLE_HEIGHT)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>, stem: &str) -> Result<()> {
        let err = |e: &dyn std::fmt::Display| ExperimentError::Plot {
            figure: stem.to_owned(),
            reason: e.to_string(),
        };
        root.fill(&WHITE).map_err(|e| err(&e))?;
        let (title_area, body) = root.split_vertically(TITLE_HEIGHT);
        title_area.titled(&self.title, (FONT_FAMILY, 20).into_font()).map_err(|e| err(&e))?;
        let (c, r) = self.grid();
        let areas = body.split_evenly((r as usize, c as usize));
        for (panel, area) in self.panels.iter().zip(areas.iter()) {
            draw_panel(panel, area).map_err(|e| err(&e))?;
        }
        root.present().map_err(|e| err(&e))
    }

    /// Renders the figure as SVG text.
    ///
    /// # Errors
    /// [`ExperimentError::Plot`] if drawing fails.
    pub fn to_svg(&self, stem: &str) -> Result<String> {
        register_font()?;
        let mut text = String::new();
        {
            let root = SVGBackend::with_string(&mut text, self.size()).into_drawing_area();
            self.draw(&root, stem)?;
        }
        Ok(text)
    }

    /// Writes `<dir>/<stem>.png` and `<dir>/<stem>.svg`, each atomically.
    ///
    /// # Errors
    /// [`ExperimentError::Plot`] if drawing fails, [`ExperimentError::Io`] if writing fails.
    pub fn write(&self, dir: &Path, stem: &str) -> Result<()> {
        register_font()?;
        write_atomic(&dir.join(format!("{stem}.svg")), self.to_svg(stem)?.as_bytes())?;
        // The bitmap backend writes to a path and picks the encoder from its extension: render
        // to a temporary `.png` in the same folder, then rename it over the target.
        let target = dir.join(format!("{stem}.png"));
        let tmp = dir.join(format!(".{stem}.{}.tmp.png", std::process::id()));
        {
            let root = BitMapBackend::new(&tmp, self.size()).into_drawing_area();
            self.draw(&root, stem)?;
        }
        std::fs::rename(&tmp, &target)
            .map_err(|source| ExperimentError::Io { path: target.clone(), source })
    }
}

fn finite_range(values: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    values.filter(|v| v.is_finite()).fold(None, |acc, v| match acc {
        None => Some((v, v)),
        Some((lo, hi)) => Some((lo.min(v), hi.max(v))),
    })
}

/// Pads a range by 5 % and widens a degenerate one.
fn padded((lo, hi): (f64, f64)) -> (f64, f64) {
    let span = hi - lo;
    if span <= 1e-12 * (1.0 + lo.abs().max(hi.abs())) {
        let d = 0.5 + 0.05 * lo.abs();
        (lo - d, hi + d)
    } else {
        (lo - 0.05 * span, hi + 0.05 * span)
    }
}

/// Where the legend goes: the corner (or top/bottom middle) whose legend box covers the
/// fewest data points, sampled along the lines (ties: the first of upper right, upper left,
/// lower right, lower left, upper middle, lower middle, middle right, middle left, centre). `frac` maps data to the plotting
/// area's fractions (0..1 from the left and from the top); `box_frac` is the legend's size in
/// those fractions.
fn legend_position(
    points: &[(f64, f64)],
    box_frac: (f64, f64),
    margin_frac: (f64, f64),
) -> (SeriesLabelPosition, usize) {
    use SeriesLabelPosition::{
        LowerLeft, LowerMiddle, LowerRight, MiddleLeft, MiddleMiddle, MiddleRight, UpperLeft,
        UpperMiddle, UpperRight,
    };
    let (w, h) = box_frac;
    let (mx, my) = margin_frac;
    let candidates = [
        (UpperRight, 1.0 - mx - w, my),
        (UpperLeft, mx, my),
        (LowerRight, 1.0 - mx - w, 1.0 - my - h),
        (LowerLeft, mx, 1.0 - my - h),
        (UpperMiddle, 0.5 - w / 2.0, my),
        (LowerMiddle, 0.5 - w / 2.0, 1.0 - my - h),
        (MiddleRight, 1.0 - mx - w, 0.5 - h / 2.0),
        (MiddleLeft, mx, 0.5 - h / 2.0),
        (MiddleMiddle, 0.5 - w / 2.0, 0.5 - h / 2.0),
    ];
    let mut best = (usize::MAX, UpperRight);
    for (pos, x0, y0) in candidates {
        let n = points
            .iter()
            .filter(|(x, y)| *x >= x0 && *x <= x0 + w && *y >= y0 && *y <= y0 + h)
            .count();
        if n < best.0 {
            best = (n, pos);
        }
    }
    (best.1, best.0)
}

/// Points along the drawn lines in plotting-area fractions (for [`legend_position`]).
fn sampled_fractions(panel: &Panel, (x0, x1): (f64, f64), (y0, y1): (f64, f64)) -> Vec<(f64, f64)> {
    let to = |x: f64, y: f64| ((x - x0) / (x1 - x0), (y1 - y.clamp(y0, y1)) / (y1 - y0));
    let mut out = Vec::new();
    for s in &panel.series {
        let pts: Vec<(f64, f64)> =
            s.x.iter()
                .zip(&s.y)
                .map(|(&x, &y)| if s.style == LineStyle::OffScale { (x, y1) } else { (x, y) })
                .filter(|(x, y)| x.is_finite() && y.is_finite())
                .map(|(x, y)| to(x, y))
                .collect();
        let step = if s.style == LineStyle::ErrorBars { 2 } else { 1 };
        for (i, p) in pts.iter().enumerate() {
            out.push(*p);
            let joined = match s.style {
                LineStyle::Solid | LineStyle::Dashed => true,
                LineStyle::ErrorBars => i % step == 0,
                LineStyle::OffScale => false,
            };
            if let (true, Some(q)) = (joined, pts.get(i + 1)) {
                let n = 16;
                for k in 1..n {
                    let t = f64::from(k) / f64::from(n);
                    out.push((p.0 + t * (q.0 - p.0), p.1 + t * (q.1 - p.1)));
                }
            }
        }
    }
    out
}

/// The runs of consecutive finite points (a non-finite value breaks the line).
fn finite_runs(s: &Series) -> Vec<Vec<(f64, f64)>> {
    let mut runs = vec![Vec::new()];
    for (&x, &y) in s.x.iter().zip(&s.y) {
        if x.is_finite() && y.is_finite() {
            if let Some(last) = runs.last_mut() {
                last.push((x, y));
            }
        } else if runs.last().is_some_and(|r| !r.is_empty()) {
            runs.push(Vec::new());
        }
    }
    runs.retain(|r| !r.is_empty());
    runs
}

fn draw_panel<DB: DrawingBackend>(
    panel: &Panel,
    area: &DrawingArea<DB, Shift>,
) -> std::result::Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let xr =
        finite_range(panel.series.iter().flat_map(|s| s.x.iter().copied())).unwrap_or((0.0, 1.0));
    let yr = finite_range(
        panel
            .series
            .iter()
            .filter(|s| s.style != LineStyle::OffScale)
            .flat_map(|s| s.y.iter().copied()),
    )
    .unwrap_or((-1.0, 1.0));
    let (x0, x1) = if xr.1 > xr.0 { xr } else { padded(xr) };
    let (y0, mut y1) = padded(yr);
    // The legend: where it covers the fewest data; if it covers some wherever it goes, the
    // y-axis is extended upwards to leave it a free band at the top.
    let labels: Vec<&str> = panel
        .series
        .iter()
        .filter(|s| !s.label.is_empty() && s.style != LineStyle::ErrorBars)
        .map(|s| s.label.as_str())
        .collect();
    let mut legend_pos = SeriesLabelPosition::UpperRight;
    if !labels.is_empty() {
        let font: TextStyle = (FONT_FAMILY, 12).into_font().into();
        let (aw, ah) = area.dim_in_pixel();
        // The plotting area: the panel less the label areas, margins and caption.
        let (pw, ph) = ((f64::from(aw) - 74.0).max(1.0), (f64::from(ah) - 76.0).max(1.0));
        let (mut tw, mut th) = (0u32, 0u32);
        for l in &labels {
            let (w, h) = area.estimate_text_size(l, &font)?;
            tw = tw.max(w);
            th = th.max(h);
        }
        // plotters' legend: text + 30 px symbol area + 10 px margins, 5 px from the edge.
        let box_px = (f64::from(tw) + 50.0, labels.len() as f64 * f64::from(th) * 1.25 + 20.0);
        let box_frac = (box_px.0 / pw, box_px.1 / ph);
        let margin = (5.0 / pw, 5.0 / ph);
        let (pos, covered) =
            legend_position(&sampled_fractions(panel, (x0, x1), (y0, y1)), box_frac, margin);
        legend_pos = pos;
        if covered > 0 {
            let f = (box_frac.1 + 2.0 * margin.1).min(0.5);
            y1 = y0 + (y1 - y0) / (1.0 - f);
            legend_pos = SeriesLabelPosition::UpperRight;
        }
    }
    let mut chart = ChartBuilder::on(area)
        .caption(&panel.title, (FONT_FAMILY, 16).into_font())
        .margin(8)
        .x_label_area_size(36)
        .y_label_area_size(58)
        .build_cartesian_2d(x0..x1, y0..y1)?;
    chart
        .configure_mesh()
        .x_desc(panel.x_label.as_str())
        .y_desc(panel.y_label.as_str())
        .x_label_formatter(&|v| tick_label(*v))
        .y_label_formatter(&|v| tick_label(*v))
        .label_style((FONT_FAMILY, 12).into_font())
        .axis_desc_style((FONT_FAMILY, 13).into_font())
        .light_line_style(RGBColor(235, 235, 235))
        .draw()?;
    let mut color_index = 0usize;
    for s in &panel.series {
        if s.style != LineStyle::ErrorBars {
            color_index += 1;
        }
        let color = PALETTE[color_index.saturating_sub(1) % PALETTE.len()];
        let style =
            ShapeStyle::from(color).stroke_width(if s.style == LineStyle::Solid { 2 } else { 1 });
        match s.style {
            LineStyle::Solid | LineStyle::Dashed => {
                let runs = finite_runs(s);
                for (i, run) in runs.into_iter().enumerate() {
                    let anno = if s.style == LineStyle::Solid {
                        chart.draw_series(LineSeries::new(run, style))?
                    } else {
                        chart.draw_series(DashedLineSeries::new(run, 6, 4, style))?
                    };
                    if i == 0 && !s.label.is_empty() {
                        anno.label(s.label.as_str()).legend(move |(x, y)| {
                            PathElement::new(vec![(x, y), (x + 18, y)], style)
                        });
                    }
                }
            }
            LineStyle::ErrorBars => {
                let bars: Vec<((f64, f64), (f64, f64))> =
                    s.x.chunks_exact(2)
                        .zip(s.y.chunks_exact(2))
                        .filter_map(|(x, y)| match (x, y) {
                            ([xa, xb], [ya, yb]) => Some(((*xa, ya.max(y0)), (*xb, yb.min(y1)))),
                            _ => None,
                        })
                        .collect();
                let dx = 0.008 * (x1 - x0);
                chart.draw_series(bars.iter().flat_map(|&((x, lo), (_, hi))| {
                    [
                        PathElement::new(vec![(x, lo), (x, hi)], style),
                        PathElement::new(vec![(x - dx, lo), (x + dx, lo)], style),
                        PathElement::new(vec![(x - dx, hi), (x + dx, hi)], style),
                    ]
                }))?;
            }
            LineStyle::OffScale => {
                let top = y1 - 0.03 * (y1 - y0);
                let filled = style.filled();
                let anno = chart.draw_series(
                    s.x.iter()
                        .filter(|x| x.is_finite())
                        .map(|&x| TriangleMarker::new((x, top), 6, filled)),
                )?;
                if !s.label.is_empty() {
                    anno.label(s.label.as_str())
                        .legend(move |(x, y)| TriangleMarker::new((x + 9, y), 5, filled));
                }
            }
        }
    }
    if !labels.is_empty() {
        chart
            .configure_series_labels()
            .label_font((FONT_FAMILY, 12).into_font())
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .position(legend_pos)
            .draw()?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample_figure() -> Figure {
        let t: Vec<f64> = (0..200).map(|k| f64::from(k) * 0.05).collect();
        let y: Vec<f64> = t.iter().map(|t| (t * 2.0).sin()).collect();
        Figure {
            title: "test figure".into(),
            columns: 2,
            panels: vec![
                Panel {
                    title: "left".into(),
                    x_label: "t (s)".into(),
                    y_label: "rad".into(),
                    series: vec![Series {
                        label: "sin".into(),
                        x: t.clone(),
                        y,
                        style: LineStyle::Solid,
                    }],
                },
                Panel {
                    title: "right (constant)".into(),
                    x_label: "t (s)".into(),
                    y_label: "rad/s".into(),
                    series: vec![Series {
                        label: "c".into(),
                        x: t.clone(),
                        y: vec![1.0; t.len()],
                        style: LineStyle::Dashed,
                    }],
                },
            ],
        }
    }

    #[test]
    fn svg_is_deterministic_and_has_text() {
        let f = sample_figure();
        let a = f.to_svg("t").unwrap();
        let b = f.to_svg("t").unwrap();
        assert_eq!(a, b);
        assert!(a.starts_with("<svg"));
        assert!(a.contains("test figure"));
        assert_eq!(f.size(), (1120, 420));
    }

    #[test]
    fn tick_labels_never_print_minus_zero() {
        assert_eq!(tick_label(-1.3e-17), "0.0");
        assert_eq!(tick_label(-0.0), "0.0");
        assert_eq!(tick_label(-0.5), "-0.5");
        assert_eq!(tick_label(2.0), "2.0");
    }

    #[test]
    fn legend_avoids_the_data() {
        // Data in the upper right corner: the legend goes elsewhere.
        let pts: Vec<(f64, f64)> =
            (0..50).map(|i| (0.7 + 0.006 * f64::from(i), 0.02 + 0.003 * f64::from(i))).collect();
        let (pos, n) = legend_position(&pts, (0.3, 0.2), (0.01, 0.01));
        assert_eq!(n, 0);
        assert!(!matches!(pos, SeriesLabelPosition::UpperRight));
        // Data along the top and the bottom: the legend goes to the middle.
        let both: Vec<(f64, f64)> = (0..100)
            .flat_map(|i| [(f64::from(i) / 100.0, 0.05), (f64::from(i) / 100.0, 0.95)])
            .collect();
        let (pos, _) = legend_position(&both, (0.3, 0.2), (0.01, 0.01));
        assert!(matches!(
            pos,
            SeriesLabelPosition::MiddleRight
                | SeriesLabelPosition::MiddleLeft
                | SeriesLabelPosition::MiddleMiddle
        ));
        // Data along the top: the legend goes to the bottom.
        let top: Vec<(f64, f64)> = (0..100).map(|i| (f64::from(i) / 100.0, 0.1)).collect();
        let (pos, _) = legend_position(&top, (0.3, 0.2), (0.01, 0.01));
        // Data everywhere: some are covered wherever it goes (the caller then makes room).
        let all: Vec<(f64, f64)> = (0..=20)
            .flat_map(|i| (0..=20).map(move |j| (f64::from(i) / 20.0, f64::from(j) / 20.0)))
            .collect();
        assert!(legend_position(&all, (0.3, 0.2), (0.01, 0.01)).1 > 0);
        assert!(matches!(
            pos,
            SeriesLabelPosition::LowerRight
                | SeriesLabelPosition::LowerLeft
                | SeriesLabelPosition::LowerMiddle
        ));
    }

    #[test]
    fn error_bars_and_off_scale_markers_draw() {
        let f = Figure {
            title: "bars".into(),
            columns: 1,
            panels: vec![Panel {
                title: "p".into(),
                x_label: "x".into(),
                y_label: "y".into(),
                series: vec![
                    Series::line(
                        "m",
                        vec![1.0, 2.0, 3.0],
                        vec![1.0, f64::NAN, 2.0],
                        LineStyle::Solid,
                    ),
                    Series::error_bars(&[1.0, 3.0], &[0.8, 1.7], &[1.2, 2.3]),
                    Series::line("unstable", vec![2.0], vec![f64::NAN], LineStyle::OffScale),
                ],
            }],
        };
        let svg = f.to_svg("bars").unwrap();
        assert!(svg.contains("unstable"));
        let bars = Series::error_bars(&[1.0, 2.0], &[0.0, f64::NAN], &[1.0, 1.0]);
        assert_eq!(bars.x, vec![1.0, 1.0]);
    }

    #[test]
    fn writes_png_and_svg() {
        let dir = std::env::temp_dir().join(format!("experiments-plot-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        sample_figure().write(&dir, "fig").unwrap();
        let png = std::fs::read(dir.join("fig.png")).unwrap();
        assert_eq!(&png[1..4], b"PNG");
        assert!(dir.join("fig.svg").exists());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
