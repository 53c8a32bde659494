//! PNG figures of a trace, drawn in pure Rust (plotters' bitmap backend, no system library).
//!
//! In: a [`Trace`] and a [`PlotSpec`] (which columns, title, axis label). Out: the bytes of a
//! PNG file, drawn in memory so the caller decides where and how they are written.
//!
//! Style, after the papers' figures: white background, black frame and ticks, light grid,
//! time in seconds on the x axis. Layout, top to bottom: the title, the legend (one entry per
//! curve, its words and its unit, in rows of their own so that no curve is ever hidden behind
//! it), the chart, and — when the figure holds an estimate of a plotted truth — a panel of the
//! estimation error `estimate − truth`.
//!
//! Each curve is drawn according to its [`Role`]: truths solid, first; sensor readings thin
//! and light over them; references and commands dashed orange over those; estimates dashed in
//! colour, last, each estimate of one truth with its own dash pattern, so that an estimate
//! stays visible where it lies on the truth. With one truth the truth is black and each
//! estimate has its own colour; with several (the positions of every mass) each truth has a
//! colour and its estimates share it.
//!
//! The error panel's vertical range covers the central 99 % of the error samples (and zero):
//! an observer's start-up transient, which would flatten the rest of the panel, may leave it.
//!
//! Text needs a font: the bundled DejaVu Sans (`runtime/assets/DejaVuSans.ttf`, Bitstream Vera
//! licence, see `assets/DejaVuSans-LICENSE.txt`) is compiled in with `include_bytes!` and
//! registered once under the family name `sans-serif`.
//!
//! Long traces are reduced before drawing: each series keeps the minimum and the maximum of
//! every bucket of samples ([`MAX_POINTS`] in all), so peaks survive the reduction.
//!
//! [`render_xy_png`] draws one quantity against another (friction against velocity, torque
//! against angle) in the same style, each series as a line or as markers.
//!
//! Invariant: a missing column is an error value, never a panic.

use std::sync::OnceLock;

use plotters::backend::RGBPixel;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::FontStyle;

use crate::scenario::{PlotSpec, Role, Series};
use crate::trace::Trace;

/// The bundled font.
static FONT: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");
/// Figure size in pixels.
pub const FIGURE_SIZE: (u32, u32) = (1000, 720);
/// Most points drawn per series.
pub const MAX_POINTS: usize = 4000;

/// Why a figure could not be drawn.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct PlotError(pub String);

impl std::fmt::Display for PlotError {
    fn fmt(&self, formatter: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        formatter.write_str(&self.0)
    }
}

impl std::error::Error for PlotError {}

fn register_font() -> Result<(), PlotError> {
    static REGISTERED: OnceLock<Result<(), PlotError>> = OnceLock::new();
    REGISTERED
        .get_or_init(|| {
            plotters::style::register_font("sans-serif", FontStyle::Normal, FONT)
                .map_err(|_| PlotError("the bundled font could not be loaded".into()))
        })
        .clone()
}

/// Colours of estimates (after a black truth) and of several truths.
pub(crate) const PALETTE: [RGBColor; 5] = [
    RGBColor(200, 30, 30),
    RGBColor(30, 90, 200),
    RGBColor(20, 140, 60),
    RGBColor(0, 150, 150),
    RGBColor(120, 40, 160),
];

/// Reduces `(x, y)` to at most about `MAX_POINTS` points keeping each bucket's extremes.
fn reduce(time: &[f64], values: &[f64]) -> Vec<(f64, f64)> {
    let count = time.len().min(values.len());
    let bucket = count.div_ceil(MAX_POINTS / 2).max(1);
    if bucket == 1 {
        return time.iter().copied().zip(values.iter().copied()).collect();
    }
    let mut points = Vec::with_capacity(MAX_POINTS + 2);
    for start in (0..count).step_by(bucket) {
        let end = (start + bucket).min(count);
        let (mut low, mut high) = (start, start);
        for index in start..end {
            if values[index] < values[low] {
                low = index;
            }
            if values[index] > values[high] {
                high = index;
            }
        }
        let (first, second) = if low <= high {
            (low, high)
        } else {
            (high, low)
        };
        points.push((time[first], values[first]));
        if second != first {
            points.push((time[second], values[second]));
        }
    }
    points
}

/// Draws `spec` from `trace`; returns the PNG file's bytes.
pub fn render_png(trace: &Trace, spec: &PlotSpec) -> Result<Vec<u8>, PlotError> {
    encode_png(&spec.file_name, |pixels| draw(trace, spec, pixels))
}

/// Runs `draw` on a white RGB canvas of [`FIGURE_SIZE`] and encodes it as PNG (`name` is for
/// error messages).
pub(crate) fn encode_png(
    name: &str,
    draw: impl FnOnce(&mut [u8]) -> Result<(), PlotError>,
) -> Result<Vec<u8>, PlotError> {
    let (width, height) = FIGURE_SIZE;
    let mut pixels = vec![255_u8; width as usize * height as usize * 3];
    draw(&mut pixels)?;
    let mut png = Vec::new();
    let mut encoder = png::Encoder::new(&mut png, width, height);
    encoder.set_color(png::ColorType::Rgb);
    encoder.set_depth(png::BitDepth::Eight);
    encoder
        .write_header()
        .and_then(|mut writer| {
            writer.write_image_data(&pixels)?;
            writer.finish()
        })
        .map_err(|error| PlotError(format!("encoding {name}: {error}")))?;
    Ok(png)
}

/// The RGB pixels of a PNG this module wrote: `(width, height, row-major RGB bytes)`.
#[cfg(test)]
pub(crate) fn decode_png(bytes: &[u8]) -> (u32, u32, Vec<u8>) {
    let mut reader = png::Decoder::new(std::io::Cursor::new(bytes))
        .read_info()
        .expect("a valid PNG");
    let mut pixels = vec![0; reader.output_buffer_size().expect("a buffer size")];
    let frame = reader.next_frame(&mut pixels).expect("a frame");
    assert_eq!(frame.color_type, png::ColorType::Rgb, "an RGB image");
    pixels.truncate(frame.buffer_size());
    (frame.width, frame.height, pixels)
}

/// How one curve is drawn.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Stroke {
    pub(crate) colour: RGBColor,
    pub(crate) width: u32,
    /// Dash length and gap in pixels; solid when `None`.
    pub(crate) dash: Option<(u32, u32)>,
}

/// Dash patterns of the estimates of one truth, in order.
const ESTIMATE_DASHES: [(u32, u32); 3] = [(12, 6), (4, 4), (20, 4)];
/// Colour of references and commands, not one of [`PALETTE`]'s.
pub(crate) const REFERENCE_ORANGE: RGBColor = RGBColor(235, 140, 0);
/// Height of one legend row, px.
const LEGEND_ROW: u32 = 24;
/// Share of the figure's height the error panel takes.
const ERROR_PANEL_SHARE: f64 = 0.32;

/// A curve ready to draw: its legend text, stroke and points.
pub(crate) struct Curve {
    pub(crate) legend: String,
    pub(crate) stroke: Stroke,
    pub(crate) points: Vec<(f64, f64)>,
}

/// The strokes of `series`, by role (see the module documentation).
fn strokes(series: &[Series]) -> Vec<Stroke> {
    let truths: Vec<&str> = series
        .iter()
        .filter(|one| one.role == Role::Truth)
        .map(|one| one.column.as_str())
        .collect();
    let truth_colour = |column: &str| {
        let position = truths.iter().position(|truth| *truth == column);
        match (truths.len(), position) {
            (1, Some(_)) => BLACK,
            (_, Some(index)) => PALETTE[index % PALETTE.len()],
            (_, None) => BLACK,
        }
    };
    let mut estimates_of: Vec<(&str, usize)> = Vec::new();
    let mut estimate_count = 0;
    series
        .iter()
        .map(|one| match &one.role {
            Role::Truth => Stroke {
                colour: truth_colour(&one.column),
                width: 2,
                dash: None,
            },
            Role::Measured => Stroke {
                colour: RGBColor(120, 170, 230),
                width: 1,
                dash: None,
            },
            Role::Reference => Stroke {
                colour: REFERENCE_ORANGE,
                width: 2,
                dash: Some((8, 5)),
            },
            Role::Estimate { truth } => {
                let seen = match estimates_of.iter_mut().find(|(of, _)| of == truth) {
                    Some((_, count)) => {
                        *count += 1;
                        *count - 1
                    }
                    None => {
                        estimates_of.push((truth.as_str(), 1));
                        0
                    }
                };
                let colour = if truths.len() > 1 {
                    truth_colour(truth)
                } else {
                    estimate_count += 1;
                    PALETTE[(estimate_count - 1) % PALETTE.len()]
                };
                Stroke {
                    colour,
                    width: 2,
                    dash: Some(ESTIMATE_DASHES[seen % ESTIMATE_DASHES.len()]),
                }
            }
        })
        .collect()
}

/// Drawing order of a role: truths first, estimates last.
fn layer(role: &Role) -> u8 {
    match role {
        Role::Truth => 0,
        Role::Measured => 1,
        Role::Reference => 2,
        Role::Estimate { .. } => 3,
    }
}

/// The column `name` of `trace`, or an error naming it.
fn column(trace: &Trace, name: &str) -> Result<Vec<f64>, PlotError> {
    trace
        .column(name)
        .ok_or_else(|| PlotError(format!("the trace has no column `{name}`")))
}

/// The unit of column `name`, empty when the trace has no such column.
fn unit_of(trace: &Trace, name: &str) -> String {
    trace
        .columns()
        .iter()
        .find(|column| column.name == name)
        .map(|column| column.unit.clone())
        .unwrap_or_default()
}

/// `label [unit]`, or `label` for a column without a unit.
fn with_unit(label: &str, unit: &str) -> String {
    if unit.is_empty() || unit == "1" {
        label.to_owned()
    } else {
        format!("{label} [{unit}]")
    }
}

/// The curves of the chart and of the error panel, in drawing order: by role, and among
/// the estimates the one furthest from its truth (RMS) first, so that a noisy estimate cannot
/// hide a closer one.
fn curves(
    trace: &Trace,
    spec: &PlotSpec,
    time: &[f64],
) -> Result<(Vec<Curve>, Vec<Curve>), PlotError> {
    let strokes = strokes(&spec.series);
    let mut drawn = Vec::new();
    for (series, stroke) in spec.series.iter().zip(strokes) {
        let values = column(trace, &series.column)?;
        let legend = with_unit(&series.label, &unit_of(trace, &series.column));
        let (error, rms) = match &series.role {
            Role::Estimate { truth } => {
                let error: Vec<f64> = values
                    .iter()
                    .zip(&column(trace, truth)?)
                    .map(|(estimate, truth)| estimate - truth)
                    .collect();
                let finite: Vec<f64> = error.iter().copied().filter(|e| e.is_finite()).collect();
                let rms =
                    (finite.iter().map(|e| e * e).sum::<f64>() / finite.len().max(1) as f64).sqrt();
                let curve = Curve {
                    legend: legend.clone(),
                    stroke,
                    points: reduce(time, &error),
                };
                (Some(curve), rms)
            }
            _ => (None, 0.0),
        };
        let curve = Curve {
            legend,
            stroke,
            points: reduce(time, &values),
        };
        drawn.push((layer(&series.role), rms, curve, error));
    }
    drawn.sort_by(|a, b| a.0.cmp(&b.0).then(b.1.total_cmp(&a.1)));
    let mut chart = Vec::new();
    let mut errors = Vec::new();
    for (_, _, curve, error) in drawn {
        chart.push(curve);
        errors.extend(error);
    }
    Ok((chart, errors))
}

/// Draws `spec` from `trace` into `pixels`, RGB rows of [`FIGURE_SIZE`].
fn draw(trace: &Trace, spec: &PlotSpec, pixels: &mut [u8]) -> Result<(), PlotError> {
    let time = column(trace, "time")?;
    let (chart_curves, error_curves) = curves(trace, spec, &time)?;
    let finite = |v: &f64| v.is_finite();
    let x_end = time.last().copied().filter(finite).unwrap_or(1.0).max(1e-9);
    let error = |e: &dyn std::fmt::Display| drawing_error(&spec.file_name, e);
    let root = blank_figure(pixels, &spec.file_name)?;
    let below_title = root
        .margin(8, 8, 16, 16)
        .titled(&spec.title, ("sans-serif", 24).into_font())
        .map_err(|e| error(&e))?;
    let legend_height = legend(&below_title, &chart_curves).map_err(|e| error(&e))?;
    let (_, charts) = below_title.split_vertically(legend_height + 8);
    let (main, panel) = if error_curves.is_empty() {
        (charts, None)
    } else {
        let height = f64::from(charts.dim_in_pixel().1);
        let (main, panel) = charts.split_vertically((height * (1.0 - ERROR_PANEL_SHARE)) as u32);
        (main, Some(panel))
    };
    let frame = Frame {
        x_end,
        y_range: padded(extremes(
            chart_curves
                .iter()
                .flat_map(|curve| curve.points.iter().map(|point| point.1)),
        )),
        y_label: &spec.y_label,
        y_ticks: 10,
        time_label: panel.is_none(),
    };
    chart_panel(&main, &frame, &chart_curves).map_err(|e| error(&e))?;
    if let Some(panel) = panel {
        let y_label = format!("estimate − truth [{}]", error_unit(trace, spec));
        let frame = Frame {
            y_range: padded(central_range(&error_curves)),
            y_label: &y_label,
            y_ticks: 5,
            time_label: true,
            ..frame
        };
        chart_panel(&panel, &frame, &error_curves).map_err(|e| error(&e))?;
    }
    root.present().map_err(|e| error(&e))?;
    Ok(())
}

/// The unit of the truths the estimates of `spec` are compared with.
fn error_unit(trace: &Trace, spec: &PlotSpec) -> String {
    spec.series
        .iter()
        .find_map(|series| match &series.role {
            Role::Estimate { truth } => Some(unit_of(trace, truth)),
            _ => None,
        })
        .unwrap_or_default()
}

/// A drawing failure of the figure `file_name`.
pub(crate) fn drawing_error(file_name: &str, error: &dyn std::fmt::Display) -> PlotError {
    PlotError(format!("drawing {file_name}: {error}"))
}

/// The font registered and a white figure of [`FIGURE_SIZE`] over `pixels` (RGB rows);
/// `file_name` names the figure in errors.
pub(crate) fn blank_figure<'b>(
    pixels: &'b mut [u8],
    file_name: &str,
) -> Result<Area<'b>, PlotError> {
    register_font()?;
    let error = |e: &dyn std::fmt::Display| drawing_error(file_name, e);
    let root = BitMapBackend::<RGBPixel>::with_buffer_and_format(pixels, FIGURE_SIZE)
        .map_err(|e| error(&e))?
        .into_drawing_area();
    root.fill(&WHITE).map_err(|e| error(&e))?;
    Ok(root)
}

pub(crate) type Area<'b> = DrawingArea<BitMapBackend<'b, RGBPixel>, plotters::coord::Shift>;
pub(crate) type DrawResult<T> = Result<
    T,
    DrawingAreaErrorKind<<BitMapBackend<'static, RGBPixel> as DrawingBackend>::ErrorType>,
>;

/// Draws the legend of `curves` at the top of `area`, entries flowing into rows; returns its
/// height in pixels.
pub(crate) fn legend(area: &Area<'_>, curves: &[Curve]) -> DrawResult<u32> {
    let font = TextStyle::from(("sans-serif", 16).into_font());
    let width = i32::try_from(area.dim_in_pixel().0).unwrap_or(i32::MAX);
    let (left, sample) = (90, 28);
    let (mut x, mut row) = (left, 0);
    for curve in curves {
        let (text_width, _) = area.estimate_text_size(&curve.legend, &font)?;
        let entry = sample + 8 + i32::try_from(text_width).unwrap_or(0) + 24;
        if x > left && x + entry > width {
            (x, row) = (left, row + 1);
        }
        let y = row * LEGEND_ROW as i32 + LEGEND_ROW as i32 / 2;
        stroke_path(area, &[(x, y), (x + sample, y)], curve.stroke)?;
        area.draw(&Text::new(
            curve.legend.as_str(),
            (x + sample + 8, y - 9),
            font.clone(),
        ))?;
        x += entry;
    }
    Ok(if curves.is_empty() {
        0
    } else {
        (row as u32 + 1) * LEGEND_ROW
    })
}

/// Draws the pixel path `points` with `stroke` (the legend's line samples).
fn stroke_path(area: &Area<'_>, points: &[(i32, i32)], stroke: Stroke) -> DrawResult<()> {
    let style = stroke.colour.stroke_width(stroke.width);
    match stroke.dash {
        None => area.draw(&PathElement::new(points.to_vec(), style)),
        Some((dash, gap)) => area.draw(&DashedPathElement::new(
            points.iter().copied(),
            dash,
            gap,
            style,
        )),
    }
}

/// The axes of one chart.
#[derive(Clone, Copy)]
struct Frame<'a> {
    /// End of the time axis, s (it starts at 0).
    x_end: f64,
    y_range: (f64, f64),
    y_label: &'a str,
    /// About how many labelled ticks the y axis gets.
    y_ticks: usize,
    /// Whether the time axis is described ("time [s]"); only the bottom chart's is.
    time_label: bool,
}

/// Draws one chart of `curves` against time into `area`.
fn chart_panel(area: &Area<'_>, frame: &Frame<'_>, curves: &[Curve]) -> DrawResult<()> {
    let (x_end, (y_low, y_high)) = (frame.x_end, frame.y_range);
    let mut chart = ChartBuilder::on(area)
        .margin_right(16)
        .x_label_area_size(44)
        .y_label_area_size(90)
        .build_cartesian_2d(0.0..x_end, y_low..y_high)?;
    let format_y = tick_formatter(y_high - y_low);
    chart
        .configure_mesh()
        .y_label_formatter(&format_y)
        .y_labels(frame.y_ticks)
        .x_desc(if frame.time_label { "time [s]" } else { "" })
        .y_desc(frame.y_label)
        .label_style(("sans-serif", 16))
        .axis_desc_style(("sans-serif", 18))
        .light_line_style(RGBColor(235, 235, 235))
        .bold_line_style(RGBColor(210, 210, 210))
        .draw()?;
    for curve in curves {
        let style = curve.stroke.colour.stroke_width(curve.stroke.width);
        let points = curve.points.iter().copied();
        match curve.stroke.dash {
            None => chart.draw_series(LineSeries::new(points, style))?,
            Some((dash, gap)) => {
                chart.draw_series(DashedLineSeries::new(points, dash, gap, style))?
            }
        };
    }
    Ok(())
}

/// A tick-label formatter resolving about a hundredth of `range`; a tick that rounds to zero
/// reads "0", never "-0.0".
pub(crate) fn tick_formatter(range: f64) -> impl Fn(&f64) -> String {
    let decimals = tick_decimals(range);
    move |value: &f64| {
        let text = format!("{value:.decimals$}");
        if text
            .trim_start_matches('-')
            .chars()
            .all(|c| c == '0' || c == '.')
        {
            "0".to_owned()
        } else {
            text
        }
    }
}

/// The smallest and largest finite value of `values`, `(-1, 1)` when there is none.
pub(crate) fn extremes(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (mut low, mut high) = (f64::INFINITY, f64::NEG_INFINITY);
    for value in values.filter(|value| value.is_finite()) {
        low = low.min(value);
        high = high.max(value);
    }
    if low.is_finite() && high.is_finite() {
        (low, high)
    } else {
        (-1.0, 1.0)
    }
}

/// `(low, high)` widened by 5 % (and by a little when it is a single value).
pub(crate) fn padded((low, high): (f64, f64)) -> (f64, f64) {
    let margin = ((high - low) * 0.05).max(1e-12 * high.abs().max(1.0));
    (low - margin, high + margin)
}

/// The range of the central 99 % of the finite error samples of `curves`, with zero.
fn central_range(curves: &[Curve]) -> (f64, f64) {
    let mut values: Vec<f64> = curves
        .iter()
        .flat_map(|curve| curve.points.iter().map(|(_, y)| *y))
        .filter(|y| y.is_finite())
        .collect();
    if values.is_empty() {
        return (-1.0, 1.0);
    }
    values.sort_by(f64::total_cmp);
    let at = |share: f64| values[((values.len() - 1) as f64 * share).round() as usize];
    (at(0.005).min(0.0), at(0.995).max(0.0))
}

/// How an [`XySeries`] is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum XyStyle {
    /// A line through the points in order.
    Line,
    /// A marker at every point.
    Markers,
}

/// One series of an [`XyFigure`].
#[derive(Debug, Clone, PartialEq)]
pub struct XySeries {
    /// Legend entry.
    pub name: String,
    /// `(x, y)` points.
    pub points: Vec<(f64, f64)>,
    /// Line or markers.
    pub style: XyStyle,
}

/// A figure of one quantity against another.
#[derive(Debug, Clone, PartialEq)]
pub struct XyFigure {
    /// File name inside the output directory.
    pub file_name: String,
    /// Figure title.
    pub title: String,
    /// X-axis label with unit.
    pub x_label: String,
    /// Y-axis label with unit.
    pub y_label: String,
    /// The series; the first is drawn black.
    pub series: Vec<XySeries>,
}

/// Draws `figure`; returns the PNG file's bytes.
pub fn render_xy_png(figure: &XyFigure) -> Result<Vec<u8>, PlotError> {
    encode_png(&figure.file_name, |pixels| draw_xy(figure, pixels))
}

/// Draws `figure` into `pixels`, RGB rows of [`FIGURE_SIZE`].
fn draw_xy(figure: &XyFigure, pixels: &mut [u8]) -> Result<(), PlotError> {
    let points = || figure.series.iter().flat_map(|series| series.points.iter());
    let (x_low, x_high) = padded(extremes(points().map(|point| point.0)));
    let (y_low, y_high) = padded(extremes(points().map(|point| point.1)));
    let error = |e: &dyn std::fmt::Display| drawing_error(&figure.file_name, e);
    let root = blank_figure(pixels, &figure.file_name)?;
    let mut chart = ChartBuilder::on(&root)
        .caption(&figure.title, ("sans-serif", 24).into_font())
        .margin(16)
        .x_label_area_size(48)
        .y_label_area_size(90)
        .build_cartesian_2d(x_low..x_high, y_low..y_high)
        .map_err(|e| error(&e))?;
    let format_x = tick_formatter(x_high - x_low);
    let format_y = tick_formatter(y_high - y_low);
    chart
        .configure_mesh()
        .x_label_formatter(&format_x)
        .y_label_formatter(&format_y)
        .x_desc(figure.x_label.as_str())
        .y_desc(figure.y_label.as_str())
        .label_style(("sans-serif", 16))
        .axis_desc_style(("sans-serif", 18))
        .light_line_style(RGBColor(235, 235, 235))
        .bold_line_style(RGBColor(210, 210, 210))
        .draw()
        .map_err(|e| error(&e))?;
    for (index, series) in figure.series.iter().enumerate() {
        let colour = if index == 0 {
            BLACK
        } else {
            PALETTE[(index - 1) % PALETTE.len()]
        };
        let finite: Vec<(f64, f64)> = series
            .points
            .iter()
            .copied()
            .filter(|(x, y)| x.is_finite() && y.is_finite())
            .collect();
        let annotation = match series.style {
            XyStyle::Line => chart.draw_series(LineSeries::new(finite, colour.stroke_width(2))),
            XyStyle::Markers => chart.draw_series(
                finite
                    .into_iter()
                    .map(|point| Circle::new(point, 4, colour.filled())),
            ),
        }
        .map_err(|e| error(&e))?;
        annotation
            .label(series.name.as_str())
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 24, y)], colour.stroke_width(2))
            });
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.9))
        .border_style(BLACK)
        .label_font(("sans-serif", 16))
        .position(SeriesLabelPosition::UpperLeft)
        .draw()
        .map_err(|e| error(&e))?;
    root.present().map_err(|e| error(&e))?;
    Ok(())
}

/// Decimals that resolve about a hundredth of `range` on the tick labels.
fn tick_decimals(range: f64) -> usize {
    if !(range.is_finite() && range > 0.0) {
        return 1;
    }
    (2.0 - range.log10().floor()).clamp(0.0, 12.0) as usize
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reduction_keeps_the_extremes_and_bounds_the_size() {
        let time: Vec<f64> = (0..100_000).map(|k| k as f64).collect();
        let mut values = vec![0.0; 100_000];
        values[31_337] = 5.0;
        values[77_777] = -3.0;
        let points = reduce(&time, &values);
        assert!(points.len() <= MAX_POINTS + 2, "{}", points.len());
        assert!(points.contains(&(31_337.0, 5.0)));
        assert!(points.contains(&(77_777.0, -3.0)));
    }

    /// A trace with a sine `truth`, an `estimate` identical to it, and a reference.
    fn identical_estimate() -> Trace {
        let mut trace = Trace::new([
            ("time", "s"),
            ("truth", "rad"),
            ("truth_estimate", "rad"),
            ("reference", "rad"),
        ]);
        for k in 0..500 {
            let t = k as f64 * 1e-3;
            trace.push(vec![t, (20.0 * t).sin(), (20.0 * t).sin(), 0.5]);
        }
        trace
    }

    fn spec(series: Vec<Series>) -> PlotSpec {
        PlotSpec {
            file_name: "figure.png".into(),
            title: "Estimate vs truth".into(),
            y_label: "angle [rad]".into(),
            series,
        }
    }

    /// How many pixels of `colour` the rows `rows` of the PNG `bytes` hold.
    fn count(bytes: &[u8], colour: RGBColor, rows: std::ops::Range<u32>) -> usize {
        let (width, _, pixels) = decode_png(bytes);
        let wanted = [colour.0, colour.1, colour.2];
        rows.flat_map(|y| (0..width).map(move |x| (x, y)))
            .filter(|&(x, y)| {
                let start = 3 * (y as usize * width as usize + x as usize);
                pixels[start..start + 3] == wanted
            })
            .count()
    }

    #[test]
    fn estimates_are_drawn_over_the_truth_with_an_error_panel() {
        let trace = identical_estimate();
        let with_estimate = spec(vec![
            Series::estimate("truth_estimate", "angle, estimate", "truth"),
            Series::truth("truth", "angle, true"),
        ]);
        let bytes = render_png(&trace, &with_estimate).expect("renders");
        assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
        let (width, height, _) = decode_png(&bytes);
        assert_eq!((width, height), FIGURE_SIZE);
        let height = FIGURE_SIZE.1;
        let panel_top = (f64::from(height) * (1.0 - ERROR_PANEL_SHARE * 0.9)) as u32;
        // The estimate lies on the truth; drawn last, its dashes are visible over it.
        let estimate_colour = PALETTE[0];
        assert!(count(&bytes, estimate_colour, 80..panel_top) > 500);
        // Its (zero) error is drawn in the panel below the chart.
        assert!(count(&bytes, estimate_colour, panel_top..height) > 200);
        // Without an estimate there is no error panel.
        let truth_only = spec(vec![
            Series::truth("truth", "angle, true"),
            Series::reference("reference", "reference"),
        ]);
        let bytes = render_png(&trace, &truth_only).expect("renders");
        assert_eq!(count(&bytes, estimate_colour, 0..height), 0);
        assert!(count(&bytes, REFERENCE_ORANGE, 0..height) > 100);
    }

    #[test]
    fn strokes_follow_the_roles() {
        let series = vec![
            Series::truth("a_true", "a"),
            Series::estimate("a_one", "a, one", "a_true"),
            Series::estimate("a_two", "a, two", "a_true"),
            Series::truth("b_true", "b"),
            Series::estimate("b_one", "b, one", "b_true"),
        ];
        let strokes = strokes(&series);
        // Several truths: each its colour, shared by its estimates; estimates of one truth
        // have distinct dashes, truths none.
        assert_eq!(strokes[0].colour, strokes[1].colour);
        assert_eq!(strokes[0].colour, strokes[2].colour);
        assert_ne!(strokes[0].colour, strokes[3].colour);
        assert_eq!(strokes[3].colour, strokes[4].colour);
        assert_eq!(strokes[0].dash, None);
        assert_ne!(strokes[1].dash, strokes[2].dash);
        assert!(strokes[1].dash.is_some() && strokes[2].dash.is_some());
        assert_eq!(layer(&series[0].role), 0);
        assert_eq!(layer(&series[1].role), 3);
    }

    #[test]
    fn a_missing_column_is_an_error() {
        let trace = identical_estimate();
        assert!(render_png(&trace, &spec(vec![Series::truth("nothing", "x")])).is_err());
        let dangling = Series::estimate("truth_estimate", "x", "nothing");
        assert!(render_png(&trace, &spec(vec![dangling])).is_err());
    }

    #[test]
    fn legends_carry_the_unit() {
        assert_eq!(with_unit("m3 angle, true", "rad"), "m3 angle, true [rad]");
        assert_eq!(with_unit("ratio", ""), "ratio");
    }
}
