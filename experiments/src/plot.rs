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

fn draw_panel<DB: DrawingBackend>(
    panel: &Panel,
    area: &DrawingArea<DB, Shift>,
) -> std::result::Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let xr =
        finite_range(panel.series.iter().flat_map(|s| s.x.iter().copied())).unwrap_or((0.0, 1.0));
    let yr =
        finite_range(panel.series.iter().flat_map(|s| s.y.iter().copied())).unwrap_or((-1.0, 1.0));
    let (x0, x1) = if xr.1 > xr.0 { xr } else { padded(xr) };
    let (y0, y1) = padded(yr);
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
        .label_style((FONT_FAMILY, 12).into_font())
        .axis_desc_style((FONT_FAMILY, 13).into_font())
        .light_line_style(RGBColor(235, 235, 235))
        .draw()?;
    for (i, s) in panel.series.iter().enumerate() {
        let color = PALETTE[i % PALETTE.len()];
        let points: Vec<(f64, f64)> =
            s.x.iter()
                .zip(&s.y)
                .filter(|(x, y)| x.is_finite() && y.is_finite())
                .map(|(&x, &y)| (x, y))
                .collect();
        let style =
            ShapeStyle::from(color).stroke_width(if s.style == LineStyle::Solid { 2 } else { 1 });
        let anno = match s.style {
            LineStyle::Solid => chart.draw_series(LineSeries::new(points, style))?,
            LineStyle::Dashed => chart.draw_series(DashedLineSeries::new(points, 6, 4, style))?,
        };
        anno.label(s.label.as_str())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], style));
    }
    if panel.series.iter().any(|s| !s.label.is_empty()) {
        chart
            .configure_series_labels()
            .label_font((FONT_FAMILY, 12).into_font())
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .position(SeriesLabelPosition::UpperRight)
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
