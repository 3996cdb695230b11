//! Figures as PNG and SVG (plotters): a small declarative description of panels and series,
//! drawn the same way on both backends. Text uses DejaVu Sans, read at start-up from the
//! Debian package `fonts-dejavu-core` (or the TTF file named by `BLADE_SIM_FONT`).

use plotters::coord::Shift;
use plotters::coord::combinators::IntoLogRange;
use plotters::coord::ranged1d::ValueFormatter;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use plotters::style::FontStyle;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

/// Where the font is looked for, in order, after `$BLADE_SIM_FONT`.
const FONT_PATHS: [&str; 2] = [
    "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf",
    "/usr/share/fonts/TTF/DejaVuSans.ttf",
];

/// Why a figure was not written.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// No font could be loaded.
    #[error(
        "no font for plots: tried $BLADE_SIM_FONT and {paths}; install the Debian package \
         fonts-dejavu-core or set BLADE_SIM_FONT to a TTF file"
    )]
    NoFont {
        /// Paths tried.
        paths: String,
    },
    /// Drawing or writing failed.
    #[error("{path}: {message}")]
    Draw {
        /// File.
        path: PathBuf,
        /// What went wrong.
        message: String,
    },
}

static FONT: OnceLock<Result<(), String>> = OnceLock::new();

/// Registers the font once (plotters keeps it for the life of the process).
pub fn ensure_font() -> Result<(), PlotError> {
    let result = FONT.get_or_init(|| {
        let mut candidates: Vec<PathBuf> = Vec::new();
        if let Some(p) = std::env::var_os("BLADE_SIM_FONT") {
            candidates.push(PathBuf::from(p));
        }
        candidates.extend(FONT_PATHS.iter().map(PathBuf::from));
        for path in &candidates {
            if let Ok(bytes) = std::fs::read(path) {
                let bytes: &'static [u8] = Box::leak(bytes.into_boxed_slice());
                if plotters::style::register_font("sans-serif", FontStyle::Normal, bytes).is_ok() {
                    return Ok(());
                }
            }
        }
        Err(candidates
            .iter()
            .map(|p| p.display().to_string())
            .collect::<Vec<_>>()
            .join(", "))
    });
    result.clone().map_err(|paths| PlotError::NoFont { paths })
}

/// Okabe–Ito colours (distinguishable with colour-vision deficiencies).
pub mod colour {
    use plotters::style::RGBColor;
    /// Blue.
    pub const BLUE: RGBColor = RGBColor(0, 114, 178);
    /// Vermillion.
    pub const RED: RGBColor = RGBColor(213, 94, 0);
    /// Bluish green.
    pub const GREEN: RGBColor = RGBColor(0, 158, 115);
    /// Black.
    pub const BLACK: RGBColor = RGBColor(0, 0, 0);
    /// Grey.
    pub const GREY: RGBColor = RGBColor(120, 120, 120);
}

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Stroke {
    /// Solid line.
    Solid,
    /// Dashed line.
    Dashed,
    /// Dotted line.
    Dotted,
    /// Markers only (circles).
    Markers,
    /// Line with markers.
    LineMarkers,
    /// Vertical stems from the bottom of the axis (spectra).
    Stems,
}

/// One data series.
#[derive(Debug, Clone)]
pub struct Series {
    /// Legend text (empty: no legend entry).
    pub label: String,
    /// Points (x, y) in the axis units.
    pub points: Vec<(f64, f64)>,
    /// Colour.
    pub colour: RGBColor,
    /// Drawing style.
    pub stroke: Stroke,
    /// Line width relative to the default.
    pub weight: f64,
}

impl Series {
    /// A solid line.
    pub fn line(label: &str, points: Vec<(f64, f64)>, colour: RGBColor) -> Self {
        Self {
            label: label.to_string(),
            points,
            colour,
            stroke: Stroke::Solid,
            weight: 1.0,
        }
    }

    /// The same with another stroke.
    pub fn stroke(mut self, stroke: Stroke) -> Self {
        self.stroke = stroke;
        self
    }

    /// The same with another weight.
    pub fn weight(mut self, weight: f64) -> Self {
        self.weight = weight;
        self
    }
}

/// A vertical or horizontal reference line with an optional label.
#[derive(Debug, Clone)]
pub struct ReferenceLine {
    /// Position in axis units.
    pub at: f64,
    /// Label drawn beside the line (empty: none).
    pub label: String,
    /// Colour.
    pub colour: RGBColor,
    /// Dashed or solid.
    pub dashed: bool,
}

impl ReferenceLine {
    /// An unlabelled line at `at`.
    pub fn line(at: f64, colour: RGBColor, dashed: bool) -> Self {
        Self {
            at,
            label: String::new(),
            colour,
            dashed,
        }
    }
}

/// Where the legend goes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Legend {
    /// The corner that hides the fewest data points.
    Auto,
    /// Lower right.
    LowerRight,
    /// The middle of the chart (for closed curves such as loops).
    Middle,
}

/// One chart.
#[derive(Debug, Clone)]
pub struct Panel {
    /// Title above the chart (empty: none).
    pub title: String,
    /// x-axis label with unit.
    pub x_label: String,
    /// y-axis label with unit.
    pub y_label: String,
    /// Series.
    pub series: Vec<Series>,
    /// x range (default: the data's).
    pub x_range: Option<(f64, f64)>,
    /// y range (default: the data's with a margin).
    pub y_range: Option<(f64, f64)>,
    /// Logarithmic y axis.
    pub log_y: bool,
    /// Vertical rules.
    pub vertical: Vec<ReferenceLine>,
    /// Horizontal rules.
    pub horizontal: Vec<ReferenceLine>,
    /// Legend position.
    pub legend: Legend,
}

impl Panel {
    /// An empty panel with axis labels.
    pub fn new(title: &str, x_label: &str, y_label: &str) -> Self {
        Self {
            title: title.to_string(),
            x_label: x_label.to_string(),
            y_label: y_label.to_string(),
            series: Vec::new(),
            x_range: None,
            y_range: None,
            log_y: false,
            vertical: Vec::new(),
            horizontal: Vec::new(),
            legend: Legend::Auto,
        }
    }

    /// Adds a series.
    pub fn with(mut self, s: Series) -> Self {
        self.series.push(s);
        self
    }

    fn data_range(&self, axis: usize) -> (f64, f64) {
        let mut lo = f64::INFINITY;
        let mut hi = f64::NEG_INFINITY;
        for s in &self.series {
            for p in &s.points {
                let v = if axis == 0 { p.0 } else { p.1 };
                if v.is_finite() && !(self.log_y && axis == 1 && v <= 0.0) {
                    lo = lo.min(v);
                    hi = hi.max(v);
                }
            }
        }
        let rules = if axis == 0 {
            &self.vertical
        } else {
            &self.horizontal
        };
        for r in rules {
            if r.at.is_finite() {
                lo = lo.min(r.at);
                hi = hi.max(r.at);
            }
        }
        if !lo.is_finite() {
            return (0.0, 1.0);
        }
        if hi <= lo {
            let d = if lo == 0.0 { 1.0 } else { lo.abs() * 0.1 };
            return (lo - d, hi + d);
        }
        (lo, hi)
    }
}

/// A figure: panels on a grid.
#[derive(Debug, Clone)]
pub struct Figure {
    /// Panels, row by row.
    pub panels: Vec<Panel>,
    /// Panels per row.
    pub columns: usize,
    /// Size of the whole figure at scale 1 (SVG pixels).
    pub size: (u32, u32),
}

impl Figure {
    /// One panel at the default size.
    pub fn single(panel: Panel) -> Self {
        Self {
            panels: vec![panel],
            columns: 1,
            size: (720, 450),
        }
    }

    /// The same at another size (SVG pixels).
    pub fn sized(mut self, size: (u32, u32)) -> Self {
        self.size = size;
        self
    }

    /// A grid of panels.
    pub fn grid(panels: Vec<Panel>, columns: usize, size: (u32, u32)) -> Self {
        Self {
            panels,
            columns,
            size,
        }
    }

    /// Writes `<stem>.png` (at 2.5× for print) and `<stem>.svg`; returns both paths.
    pub fn save(&self, stem: &Path) -> Result<[PathBuf; 2], PlotError> {
        ensure_font()?;
        let png = stem.with_extension("png");
        let svg = stem.with_extension("svg");
        let draw_err = |path: &Path| {
            let path = path.to_path_buf();
            move |e: String| PlotError::Draw {
                path: path.clone(),
                message: e,
            }
        };
        const PNG_SCALE: f64 = 2.5;
        {
            let size = (
                (self.size.0 as f64 * PNG_SCALE) as u32,
                (self.size.1 as f64 * PNG_SCALE) as u32,
            );
            let root = BitMapBackend::new(&png, size).into_drawing_area();
            self.draw(&root, PNG_SCALE).map_err(draw_err(&png))?;
            root.present().map_err(|e| draw_err(&png)(e.to_string()))?;
        }
        {
            let root = SVGBackend::new(&svg, self.size).into_drawing_area();
            self.draw(&root, 1.0).map_err(draw_err(&svg))?;
            root.present().map_err(|e| draw_err(&svg)(e.to_string()))?;
        }
        Ok([png, svg])
    }

    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        s: f64,
    ) -> Result<(), String> {
        root.fill(&WHITE).map_err(|e| e.to_string())?;
        let columns = self.columns.max(1);
        let rows = self.panels.len().div_ceil(columns);
        let areas = root.split_evenly((rows, columns));
        for (panel, area) in self.panels.iter().zip(areas.iter()) {
            draw_panel(area, panel, s)?;
        }
        Ok(())
    }
}

/// Tick labels: plain for moderate magnitudes, else scientific, without trailing zeros.
pub fn tick_label(v: f64) -> String {
    // Ticks at 0 come out of the range arithmetic as ±1e-16 or so.
    if v.abs() < 1e-12 {
        return "0".into();
    }
    let a = v.abs();
    let text = if (1e-3..1e5).contains(&a) {
        let digits = (3 - a.log10().floor() as i32).clamp(0, 6) as usize;
        let t = format!("{v:.digits$}");
        if t.contains('.') {
            t.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            t
        }
    } else {
        let e = a.log10().floor() as i32;
        let m = v / 10f64.powi(e);
        let m = format!("{m:.2}");
        let m = m.trim_end_matches('0').trim_end_matches('.');
        format!("{m}×10{}", superscript(e))
    };
    text.replace('-', "−")
}

/// Tick labels of a log axis: powers of ten as 10ⁿ.
fn log_tick_label(v: f64) -> String {
    let e = v.log10();
    if (e - e.round()).abs() < 1e-9 {
        format!("10{}", superscript(e.round() as i32))
    } else {
        tick_label(v)
    }
}

fn superscript(e: i32) -> String {
    e.to_string()
        .chars()
        .map(|c| match c {
            '-' => '⁻',
            '0' => '⁰',
            '1' => '¹',
            '2' => '²',
            '3' => '³',
            '4' => '⁴',
            '5' => '⁵',
            '6' => '⁶',
            '7' => '⁷',
            '8' => '⁸',
            _ => '⁹',
        })
        .collect()
}

fn padded((lo, hi): (f64, f64), fraction: f64) -> (f64, f64) {
    let d = (hi - lo) * fraction;
    (lo - d, hi + d)
}

fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    p: &Panel,
    s: f64,
) -> Result<(), String> {
    let pen = Pen(s);
    let x_range = p.x_range.unwrap_or_else(|| padded(p.data_range(0), 0.02));
    let mut builder = ChartBuilder::on(area);
    builder
        .margin_top(pen.px(if p.title.is_empty() { 14.0 } else { 6.0 }))
        .margin_right(pen.px(22.0))
        .margin_left(pen.px(8.0))
        .margin_bottom(pen.px(6.0))
        .x_label_area_size(pen.px(46.0))
        .y_label_area_size(pen.px(72.0));
    if !p.title.is_empty() {
        builder.caption(&p.title, pen.font(15.0));
    }
    if p.log_y {
        let (lo, hi) = p.y_range.unwrap_or_else(|| {
            let (lo, hi) = p.data_range(1);
            (lo / 2.0, hi * 2.0)
        });
        let lo = lo.max(f64::MIN_POSITIVE);
        let (lo, hi) = legend_headroom(p, x_range, (lo, hi));
        let mut chart = builder
            .build_cartesian_2d(x_range.0..x_range.1, (lo..hi).log_scale())
            .map_err(|e| e.to_string())?;
        draw_body(
            &mut chart,
            area,
            p,
            s,
            x_range,
            &|v: &f64| log_tick_label(*v),
            (lo, hi),
        )?;
    } else {
        let (lo, hi) = p.y_range.unwrap_or_else(|| padded(p.data_range(1), 0.06));
        let (lo, hi) = legend_headroom(p, x_range, (lo, hi));
        let mut chart = builder
            .build_cartesian_2d(x_range.0..x_range.1, lo..hi)
            .map_err(|e| e.to_string())?;
        draw_body(
            &mut chart,
            area,
            p,
            s,
            x_range,
            &|v: &f64| tick_label(*v),
            (lo, hi),
        )?;
    }
    Ok(())
}

/// The scale of a drawing (pixels per point): lengths, fonts and line widths in points.
#[derive(Clone, Copy)]
struct Pen(f64);

impl Pen {
    /// A length of `v` points, in whole pixels (at least 1).
    fn px(self, v: f64) -> u32 {
        (v * self.0).round().max(1.0) as u32
    }
    /// The font of `size` points.
    fn font(self, size: f64) -> FontDesc<'static> {
        ("sans-serif", size * self.0).into_font()
    }
    /// The width of a series line of weight `w`.
    fn line_width(self, w: f64) -> u32 {
        self.px(1.6 * w)
    }
}

/// A panel's y axis: linear or logarithmic, over f64.
trait YAxis: Ranged<ValueType = f64> + ValueFormatter<f64> {}
impl<T: Ranged<ValueType = f64> + ValueFormatter<f64>> YAxis for T {}

/// The chart of one panel: its x axis linear, its y axis `Y` (linear or logarithmic).
type Chart<'a, DB, Y> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, Y>>;

/// What `draw_panel` draws inside the axes of `chart`, the same for a linear and a logarithmic
/// y axis (`Y`, the coordinate type): the mesh, the rules, the series with their legend
/// entries, the rules' labels and the legend. `s` is the scale (pixels per point), `y_fmt`
/// the y tick labels, `y_box` the y axis' range (low, high).
fn draw_body<'a, DB: DrawingBackend + 'a, Y: YAxis>(
    chart: &mut Chart<'a, DB, Y>,
    area: &DrawingArea<DB, Shift>,
    p: &Panel,
    s: f64,
    x_range: (f64, f64),
    y_fmt: &dyn Fn(&f64) -> String,
    y_box: (f64, f64),
) -> Result<(), String> {
    let pen = Pen(s);
    chart
        .configure_mesh()
        .x_desc(p.x_label.as_str())
        .y_desc(p.y_label.as_str())
        .axis_desc_style(pen.font(14.0))
        .label_style(pen.font(12.5))
        .x_label_formatter(&|v: &f64| tick_label(*v))
        .y_label_formatter(y_fmt)
        .x_labels(7)
        .y_labels(7)
        .bold_line_style(RGBColor(225, 225, 225).stroke_width(pen.px(0.8)))
        .light_line_style(RGBColor(245, 245, 245).stroke_width(pen.px(0.5)))
        .axis_style(BLACK.stroke_width(pen.px(1.0)))
        .set_all_tick_mark_size(pen.px(4.0))
        .draw()
        .map_err(|e| e.to_string())?;
    for r in p
        .horizontal
        .iter()
        .filter(|r| r.at >= y_box.0 && r.at <= y_box.1)
    {
        let style = r.colour.stroke_width(pen.px(1.2));
        rule(
            chart,
            pen,
            vec![(x_range.0, r.at), (x_range.1, r.at)],
            style,
            r.dashed,
        )?;
    }
    for series in &p.series {
        draw_series(chart, p, series, pen, x_range, y_box)?;
        if !series.label.is_empty() {
            legend_entry(chart, series, pen)?;
        }
    }
    rule_labels(chart, area, p, pen, x_range)?;
    let position = match p.legend {
        Legend::Auto => Some(auto_corner(p, x_range, y_box).0),
        Legend::LowerRight => Some(SeriesLabelPosition::LowerRight),
        Legend::Middle => Some(SeriesLabelPosition::MiddleMiddle),
    };
    if let Some(position) = position
        && p.series.iter().any(|s| !s.label.is_empty())
    {
        chart
            .configure_series_labels()
            .position(position)
            .margin(pen.px(8.0))
            .legend_area_size(pen.px(30.0))
            .label_font(pen.font(12.5))
            .background_style(WHITE.mix(0.9))
            .border_style(RGBColor(160, 160, 160).stroke_width(pen.px(0.8)))
            .draw()
            .map_err(|e| e.to_string())?;
    }
    Ok(())
}

/// A rule (a horizontal or vertical reference line) through `pts`, dashed or solid.
fn rule<'a, DB: DrawingBackend + 'a, Y: YAxis>(
    chart: &mut Chart<'a, DB, Y>,
    pen: Pen,
    pts: Vec<(f64, f64)>,
    style: ShapeStyle,
    dashed: bool,
) -> Result<(), String> {
    if dashed {
        chart
            .draw_series(DashedLineSeries::new(pts, pen.px(6.0), pen.px(4.0), style))
            .map_err(|e| e.to_string())?;
    } else {
        chart
            .draw_series(LineSeries::new(pts, style))
            .map_err(|e| e.to_string())?;
    }
    Ok(())
}

/// The vertical rules with their labels, and the horizontal rules' labels.
fn rule_labels<'a, DB: DrawingBackend + 'a, Y: YAxis>(
    chart: &mut Chart<'a, DB, Y>,
    area: &DrawingArea<DB, Shift>,
    p: &Panel,
    pen: Pen,
    x_range: (f64, f64),
) -> Result<(), String> {
    for r in p
        .vertical
        .iter()
        .filter(|r| r.at >= x_range.0 && r.at <= x_range.1)
    {
        let style = r.colour.stroke_width(pen.px(1.2));
        let yr = chart.plotting_area().get_y_range();
        let (ylo, yhi) = (yr.start, yr.end);
        rule(chart, pen, vec![(r.at, ylo), (r.at, yhi)], style, r.dashed)?;
        if !r.label.is_empty() {
            let pos = chart.backend_coord(&(r.at, yhi));
            area.draw(&Text::new(
                r.label.clone(),
                (pos.0 + pen.px(4.0) as i32, pos.1 + pen.px(4.0) as i32),
                pen.font(12.0).color(&r.colour),
            ))
            .map_err(|e| e.to_string())?;
        }
    }
    for r in &p.horizontal {
        if !r.label.is_empty() {
            let pos = chart.backend_coord(&(x_range.0, r.at));
            area.draw(&Text::new(
                r.label.clone(),
                (pos.0 + pen.px(6.0) as i32, pos.1 - pen.px(16.0) as i32),
                pen.font(12.0).color(&r.colour),
            ))
            .map_err(|e| e.to_string())?;
        }
    }
    Ok(())
}

/// One series of panel `p`, clipped to the axes (`x_range`, `y_box`) in the axis' own space,
/// in its stroke.
fn draw_series<'a, DB: DrawingBackend + 'a, Y: YAxis>(
    chart: &mut Chart<'a, DB, Y>,
    p: &Panel,
    s_: &Series,
    pen: Pen,
    x_range: (f64, f64),
    y_box: (f64, f64),
) -> Result<(), String> {
    let (s, y_lo) = (pen.0, y_box.0);
    let px = |v: f64| pen.px(v);
    let line_width = |w: f64| pen.line_width(w);
    let style = s_.colour.stroke_width(line_width(s_.weight));
    // Clip in the axis' own space (log10 for a log axis).
    let to_axis = |v: f64| if p.log_y { v.log10() } else { v };
    let from_axis = |v: f64| if p.log_y { 10f64.powf(v) } else { v };
    let box_y = (to_axis(y_box.0), to_axis(y_box.1));
    let pts: Vec<(f64, f64)> = s_
        .points
        .iter()
        .copied()
        .filter(|(x, y)| x.is_finite() && y.is_finite() && !(p.log_y && *y <= 0.0))
        .map(|(x, y)| (x, to_axis(y)))
        .collect();
    let back = |v: Vec<(f64, f64)>| -> Vec<(f64, f64)> {
        v.into_iter().map(|(x, y)| (x, from_axis(y))).collect()
    };
    let inside =
        |q: &(f64, f64)| q.0 >= x_range.0 && q.0 <= x_range.1 && q.1 >= box_y.0 && q.1 <= box_y.1;
    let pieces: Vec<Vec<(f64, f64)>> = match s_.stroke {
        Stroke::Solid | Stroke::Dashed | Stroke::Dotted | Stroke::LineMarkers => {
            clip_polyline(&pts, x_range, box_y)
                .into_iter()
                .map(back)
                .collect()
        }
        Stroke::Markers => vec![back(pts.iter().copied().filter(inside).collect())],
        Stroke::Stems => vec![back(
            pts.iter()
                .copied()
                .filter(|q| q.0 >= x_range.0 && q.0 <= x_range.1 && q.1 > box_y.0)
                .map(|(x, y)| (x, y.min(box_y.1)))
                .collect(),
        )],
    };
    let markers_of = |v: &[(f64, f64)]| -> Vec<(f64, f64)> {
        v.iter()
            .copied()
            .map(|(x, y)| (x, to_axis(y)))
            .filter(inside)
            .map(|(x, y)| (x, from_axis(y)))
            .collect()
    };
    let marker_points = markers_of(&s_.points);
    for piece in pieces.iter() {
        // Consecutive points on one pixel make zero-length segments, which the
        // bitmap backend's wide-line code turns into spikes across the image.
        let mut last_px = None;
        let piece: Vec<(f64, f64)> = if matches!(
            s_.stroke,
            Stroke::Solid | Stroke::Dashed | Stroke::Dotted | Stroke::LineMarkers
        ) {
            piece
                .iter()
                .copied()
                .filter(|q| {
                    let px_q = chart.backend_coord(q);
                    let keep = last_px != Some(px_q);
                    last_px = Some(px_q);
                    keep
                })
                .collect()
        } else {
            piece.clone()
        };
        if piece.len() < 2 && !matches!(s_.stroke, Stroke::Markers | Stroke::Stems) {
            continue;
        }
        match s_.stroke {
            // The bitmap backend joins wide polyline segments by mitres that
            // shoot off at sharp turns (an envelope's zigzag); separate segments
            // have no joins.
            Stroke::Solid | Stroke::LineMarkers if s > 1.0 => chart
                .draw_series(
                    piece
                        .windows(2)
                        .map(|w| PathElement::new(vec![w[0], w[1]], style)),
                )
                .map_err(|e| e.to_string())?,
            Stroke::Solid | Stroke::LineMarkers => chart
                .draw_series(LineSeries::new(piece.clone(), style))
                .map_err(|e| e.to_string())?,
            Stroke::Dashed | Stroke::Dotted => {
                // Dash and gap lengths (px).
                let (dash, gap) = if matches!(s_.stroke, Stroke::Dashed) {
                    (7.0, 4.0)
                } else {
                    (2.0, 3.0)
                };
                chart
                    .draw_series(DashedLineSeries::new(
                        piece.clone(),
                        px(dash),
                        px(gap),
                        style,
                    ))
                    .map_err(|e| e.to_string())?
            }
            Stroke::Markers => chart
                .draw_series(
                    piece
                        .iter()
                        .map(|&q| Circle::new(q, px(2.6 * s_.weight), style.filled())),
                )
                .map_err(|e| e.to_string())?,
            Stroke::Stems => chart
                .draw_series(
                    piece
                        .iter()
                        .map(|&(x, y)| PathElement::new(vec![(x, y_lo), (x, y)], style)),
                )
                .map_err(|e| e.to_string())?,
        };
    }
    if s_.stroke == Stroke::LineMarkers {
        chart
            .draw_series(
                marker_points
                    .iter()
                    .map(|&q| Circle::new(q, px(2.6 * s_.weight), style.filled())),
            )
            .map_err(|e| e.to_string())?;
    }
    Ok(())
}

/// The legend entry of series `s_`: it rides on an empty series, so that every series gets one
/// whatever of it lies inside the axes.
fn legend_entry<'a, DB: DrawingBackend + 'a, Y: YAxis>(
    chart: &mut Chart<'a, DB, Y>,
    s_: &Series,
    pen: Pen,
) -> Result<(), String> {
    let px = |v: f64| pen.px(v);
    let line_width = |w: f64| pen.line_width(w);
    let anno = chart
        .draw_series(std::iter::empty::<Circle<(f64, f64), u32>>())
        .map_err(|e| e.to_string())?;
    let c = s_.colour;
    let w = line_width(s_.weight);
    let dashed = matches!(s_.stroke, Stroke::Dashed | Stroke::Dotted);
    let dots = s_.stroke == Stroke::Dotted;
    let markers = matches!(s_.stroke, Stroke::Markers | Stroke::LineMarkers);
    let line = s_.stroke != Stroke::Markers;
    let r = px(2.6 * s_.weight);
    let len = px(22.0) as i32;
    let style = c.stroke_width(w);
    let seg = len / 3;
    let anno = anno.label(s_.label.as_str());
    if dots {
        let d = (len / 7).max(1);
        anno.legend(move |(x, y)| {
            EmptyElement::at((x, y))
                + PathElement::new(vec![(0, 0), (d, 0)], style)
                + PathElement::new(vec![(3 * d, 0), (4 * d, 0)], style)
                + PathElement::new(vec![(6 * d, 0), (7 * d, 0)], style)
        });
    } else if dashed {
        anno.legend(move |(x, y)| {
            EmptyElement::at((x, y))
                + PathElement::new(vec![(0, 0), (seg, 0)], style)
                + PathElement::new(vec![(2 * seg, 0), (len, 0)], style)
        });
    } else if !line {
        anno.legend(move |(x, y)| Circle::new((x + len / 2, y), r, c.filled()));
    } else if markers {
        anno.legend(move |(x, y)| {
            EmptyElement::at((x, y))
                + PathElement::new(vec![(0, 0), (len, 0)], style)
                + Circle::new((len / 2, 0), r, c.filled())
        });
    } else {
        anno.legend(move |(x, y)| PathElement::new(vec![(x, y), (x + len, y)], style));
    }
    Ok(())
}

/// The legend corner that covers the fewest points (and line crossings) of the panel's series:
/// the legend box is taken as 48 % of the width and 7.5 % of the height per entry.
fn auto_corner(p: &Panel, x: (f64, f64), y: (f64, f64)) -> (SeriesLabelPosition, usize) {
    let entries = p.series.iter().filter(|s| !s.label.is_empty()).count() as f64;
    let (fw, fh) = (0.48, (0.075 * entries + 0.04).min(0.9));
    let to_axis = |v: f64| if p.log_y { v.log10() } else { v };
    let (y0, y1) = (to_axis(y.0), to_axis(y.1));
    let corners = [
        (SeriesLabelPosition::UpperRight, true, true),
        (SeriesLabelPosition::UpperLeft, false, true),
        (SeriesLabelPosition::LowerRight, true, false),
        (SeriesLabelPosition::LowerLeft, false, false),
    ];
    let mut best = (usize::MAX, SeriesLabelPosition::UpperRight);
    for (pos, right, upper) in corners {
        let covered = |px: f64, py: f64| {
            let u = (px - x.0) / (x.1 - x.0);
            let v = (to_axis(py) - y0) / (y1 - y0);
            let in_x = if right { u > 1.0 - fw } else { u < fw };
            let in_y = if upper { v > 1.0 - fh } else { v < fh };
            in_x && in_y && (0.0..=1.0).contains(&u) && (0.0..=1.0).contains(&v)
        };
        let mut count = 0;
        for s in &p.series {
            // Sample lines densely enough that a line through the box counts.
            for w in s.points.windows(2) {
                for k in 0..4 {
                    let f = k as f64 / 4.0;
                    let (px, py) = (
                        w[0].0 + f * (w[1].0 - w[0].0),
                        w[0].1 + f * (w[1].1 - w[0].1),
                    );
                    if px.is_finite()
                        && py.is_finite()
                        && !(p.log_y && py <= 0.0)
                        && covered(px, py)
                    {
                        count += 1;
                    }
                }
            }
            if let [only] = s.points.as_slice()
                && covered(only.0, only.1)
            {
                count += 1;
            }
        }
        if count < best.0 {
            best = (count, pos);
        }
    }
    (best.1, best.0)
}

/// With an automatic legend and an automatic y range, raises the top of the y range until an
/// upper corner is free for the legend, if no corner is.
fn legend_headroom(p: &Panel, x: (f64, f64), (lo, hi): (f64, f64)) -> (f64, f64) {
    if p.legend != Legend::Auto || p.y_range.is_some() {
        return (lo, hi);
    }
    let mut hi_try = hi;
    for _ in 0..12 {
        if auto_corner(p, x, (lo, hi_try)).1 == 0 {
            return (lo, hi_try);
        }
        hi_try = if p.log_y {
            10f64.powf(hi_try.log10() + 0.12 * (hi.log10() - lo.log10()))
        } else {
            hi_try + 0.12 * (hi - lo)
        };
    }
    (lo, hi)
}

/// Clips segment `a`–`b` to the box `[x0, x1] × [y0, y1]` (Liang–Barsky); None if outside.
fn clip_segment(
    a: (f64, f64),
    b: (f64, f64),
    (x0, x1): (f64, f64),
    (y0, y1): (f64, f64),
) -> Option<((f64, f64), (f64, f64))> {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let (mut t0, mut t1) = (0.0_f64, 1.0_f64);
    for (p, q) in [
        (-dx, a.0 - x0),
        (dx, x1 - a.0),
        (-dy, a.1 - y0),
        (dy, y1 - a.1),
    ] {
        if p == 0.0 {
            if q < 0.0 {
                return None;
            }
        } else {
            let r = q / p;
            if p < 0.0 {
                t0 = t0.max(r);
            } else {
                t1 = t1.min(r);
            }
        }
    }
    if t0 > t1 {
        return None;
    }
    Some((
        (a.0 + t0 * dx, a.1 + t0 * dy),
        (a.0 + t1 * dx, a.1 + t1 * dy),
    ))
}

/// The parts of a polyline inside the box, as separate polylines (plotters does not clip, and
/// far-away coordinates can wrap around in the backends).
pub fn clip_polyline(points: &[(f64, f64)], x: (f64, f64), y: (f64, f64)) -> Vec<Vec<(f64, f64)>> {
    let mut parts: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut current: Vec<(f64, f64)> = Vec::new();
    if points.len() == 1 {
        let p = points[0];
        if p.0 >= x.0 && p.0 <= x.1 && p.1 >= y.0 && p.1 <= y.1 {
            parts.push(vec![p]);
        }
        return parts;
    }
    for w in points.windows(2) {
        match clip_segment(w[0], w[1], x, y) {
            Some((a, b)) => {
                let continues = current.last().is_some_and(|l| *l == a);
                if !continues {
                    if current.len() > 1 {
                        parts.push(std::mem::take(&mut current));
                    }
                    current.clear();
                    current.push(a);
                }
                current.push(b);
            }
            None => {
                if current.len() > 1 {
                    parts.push(std::mem::take(&mut current));
                }
                current.clear();
            }
        }
    }
    if current.len() > 1 {
        parts.push(current);
    }
    parts
}

/// At most about `2 × buckets` points that keep the envelope of a long line: the minimum and
/// maximum of each of `buckets` equal slices, in time order.
pub fn decimate(points: &[(f64, f64)], buckets: usize) -> Vec<(f64, f64)> {
    if points.len() <= 2 * buckets || buckets == 0 {
        return points.to_vec();
    }
    let per = points.len().div_ceil(buckets);
    let mut out = Vec::with_capacity(2 * buckets + 2);
    for chunk in points.chunks(per) {
        let (mut lo, mut hi) = (0, 0);
        for (i, p) in chunk.iter().enumerate() {
            if p.1 < chunk[lo].1 {
                lo = i;
            }
            if p.1 > chunk[hi].1 {
                hi = i;
            }
        }
        let (a, b) = if lo <= hi { (lo, hi) } else { (hi, lo) };
        out.push(chunk[a]);
        if b != a {
            out.push(chunk[b]);
        }
    }
    out
}
