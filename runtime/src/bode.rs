//! Bode figures: the magnitude (dB) and phase (degrees) of frequency responses against a
//! logarithmic frequency axis in rad/s, drawn in the style of [`crate::plot`].
//!
//! In: a [`BodeFigure`] (curves as `(ω, value)` samples, and annotations: frequencies to mark
//! across both panels, vertical spans in one panel, horizontal levels). Out: the bytes of a
//! PNG file. Layout, top to bottom: the title, the legend (every curve and every annotation,
//! its words and its unit, in rows of their own so that nothing on the charts is hidden behind
//! it), the magnitude panel and the phase panel sharing the frequency axis.
//!
//! The phase is unwrapped along the frequency axis from a first value in `(−360°, 0°]`
//! ([`bode_points`]), so a curve is continuous where its phase passes ±180°. The magnitude
//! panel spans the figure's [`BodeFigure::magnitude_range_db`] when it has one, otherwise the
//! curves' range but at most [`MAGNITUDE_SPAN_DB`] below the largest magnitude (a notch at an
//! antiresonance would otherwise flatten every other feature), and always at least
//! [`MARKED_HEADROOM_DB`] beyond every level and span it marks (a margin stays in view). A curve leaving the panel is
//! interrupted there, never drawn along its edge.
//!
//! A [`Mark::Span`] (a margin, a peak) is drawn thick, with a thin dashed guide of its colour
//! across its panel, so that it stays findable when it is only a few pixels long.
//!
//! Invariant: non-finite samples are skipped, never drawn and never a panic.

use nalgebra::Complex;
use plotters::element::DashedPathElement;
use plotters::prelude::*;

use crate::plot::{
    Area, Curve, DrawResult, PALETTE, PlotError, REFERENCE_ORANGE, Stroke, blank_figure,
    drawing_error, encode_png, extremes, legend, padded, tick_formatter,
};

/// The magnitude panel spans at most this many dB below the largest magnitude drawn.
pub const MAGNITUDE_SPAN_DB: f64 = 140.0;
/// The magnitude panel extends at least this far beyond every level and span it marks, dB.
pub const MARKED_HEADROOM_DB: f64 = 20.0;
/// Share of the charts' height the magnitude panel takes.
const MAGNITUDE_SHARE: f64 = 0.55;

/// One sample of a frequency response as drawn.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BodePoint {
    /// Frequency, rad/s.
    pub frequency_rad_s: f64,
    /// `20 log10 |G|`, dB.
    pub magnitude_db: f64,
    /// `∠G`, degrees, unwrapped along the samples.
    pub phase_deg: f64,
}

/// The samples `(ω, G(ω))`, in ascending `ω`, as magnitudes in dB and phases in degrees
/// unwrapped from a first phase in `(−360°, 0°]`.
pub fn bode_points(response: &[(f64, Complex<f64>)]) -> Vec<BodePoint> {
    let mut previous: Option<f64> = None;
    response
        .iter()
        .map(|&(frequency_rad_s, value)| {
            let principal = value.arg().to_degrees();
            let phase_deg = match previous {
                None if principal > 0.0 => principal - 360.0,
                None => principal,
                Some(last) if principal.is_finite() => {
                    principal + 360.0 * ((last - principal) / 360.0).round()
                }
                Some(_) => principal,
            };
            if phase_deg.is_finite() {
                previous = Some(phase_deg);
            }
            BodePoint {
                frequency_rad_s,
                magnitude_db: 20.0 * value.norm().log10(),
                phase_deg,
            }
        })
        .collect()
}

/// A panel of a [`BodeFigure`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Panel {
    /// The magnitude, dB.
    Magnitude,
    /// The phase, degrees.
    Phase,
}

/// One mark of an [`Annotation`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Mark {
    /// A vertical line across both panels at a frequency, rad/s.
    Frequency(f64),
    /// A vertical segment in one panel at `frequency_rad_s`, from one value to another.
    Span {
        /// The panel.
        panel: Panel,
        /// Where, rad/s.
        frequency_rad_s: f64,
        /// One end (dB or degrees).
        from: f64,
        /// The other end.
        to: f64,
    },
    /// A horizontal line across one panel at a value (dB or degrees).
    Level {
        /// The panel.
        panel: Panel,
        /// The value.
        value: f64,
    },
}

/// How an [`Annotation`] is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AnnotationStyle {
    /// Thin grey dashes: reference levels (0 dB, −180°).
    Reference,
    /// Dotted grey: the plant's modes.
    Mode,
    /// Thick orange: a margin or a peak.
    Highlight,
}

/// Marks sharing one legend entry.
#[derive(Debug, Clone, PartialEq)]
pub struct Annotation {
    /// Legend entry, with its value and unit ("phase margin 45.0° at 12.1 rad/s").
    pub legend: String,
    /// How it is drawn.
    pub style: AnnotationStyle,
    /// What is drawn.
    pub marks: Vec<Mark>,
}

/// One frequency response of a [`BodeFigure`].
#[derive(Debug, Clone, PartialEq)]
pub struct BodeCurve {
    /// Legend entry.
    pub name: String,
    /// The samples, ascending in frequency ([`bode_points`]).
    pub points: Vec<BodePoint>,
}

/// A Bode figure; see the module documentation.
#[derive(Debug, Clone, PartialEq)]
pub struct BodeFigure {
    /// File name inside the output directory.
    pub file_name: String,
    /// Figure title.
    pub title: String,
    /// Magnitude axis label ("|L| [dB]").
    pub magnitude_label: String,
    /// The magnitude panel's range, dB; `None`: the curves' (see the module documentation).
    pub magnitude_range_db: Option<(f64, f64)>,
    /// Phase axis label ("∠L [°]").
    pub phase_label: String,
    /// The curves; the first is drawn black when there is one, each in its colour otherwise.
    pub curves: Vec<BodeCurve>,
    /// Drawn under the curves.
    pub annotations: Vec<Annotation>,
}

/// Draws `figure`; returns the PNG file's bytes.
pub fn render_bode_png(figure: &BodeFigure) -> Result<Vec<u8>, PlotError> {
    encode_png(&figure.file_name, |pixels| draw(figure, pixels))
}

fn curve_stroke(figure: &BodeFigure, index: usize) -> Stroke {
    let colour = if figure.curves.len() == 1 {
        BLACK
    } else {
        PALETTE[index % PALETTE.len()]
    };
    Stroke {
        colour,
        width: 2,
        dash: None,
    }
}

fn annotation_stroke(style: AnnotationStyle) -> Stroke {
    match style {
        AnnotationStyle::Reference => Stroke {
            colour: RGBColor(150, 150, 150),
            width: 1,
            dash: Some((6, 4)),
        },
        AnnotationStyle::Mode => Stroke {
            colour: RGBColor(110, 110, 110),
            width: 1,
            dash: Some((2, 4)),
        },
        AnnotationStyle::Highlight => Stroke {
            colour: REFERENCE_ORANGE,
            width: 3,
            dash: None,
        },
    }
}

/// The axes the two panels share, and each panel's value range.
struct Axes {
    frequency: (f64, f64),
    magnitude: (f64, f64),
    phase: (f64, f64),
}

fn axes(figure: &BodeFigure) -> Axes {
    let points = || figure.curves.iter().flat_map(|curve| curve.points.iter());
    let frequency = extremes(
        points()
            .map(|point| point.frequency_rad_s)
            .filter(|omega| *omega > 0.0),
    );
    let frequency = if frequency.0 > 0.0 && frequency.1 > frequency.0 {
        frequency
    } else {
        (1.0, 10.0)
    };
    let levels = |panel: Panel| {
        figure
            .annotations
            .iter()
            .flat_map(|annotation| annotation.marks.iter())
            .flat_map(move |mark| match *mark {
                Mark::Level { panel: p, value } if p == panel => vec![value],
                Mark::Span {
                    panel: p, from, to, ..
                } if p == panel => vec![from, to],
                _ => Vec::new(),
            })
    };
    let (low, high) = extremes(points().map(|point| point.magnitude_db));
    let (marked_low, marked_high) = extremes(levels(Panel::Magnitude));
    let magnitude = figure.magnitude_range_db.unwrap_or_else(|| {
        padded((
            low.max(high - MAGNITUDE_SPAN_DB)
                .min(marked_low - MARKED_HEADROOM_DB),
            high.max(marked_high + MARKED_HEADROOM_DB),
        ))
    });
    let phase = padded(extremes(
        points()
            .map(|point| point.phase_deg)
            .chain(levels(Panel::Phase)),
    ));
    Axes {
        frequency,
        magnitude,
        phase,
    }
}

fn draw(figure: &BodeFigure, pixels: &mut [u8]) -> Result<(), PlotError> {
    let error = |e: &dyn std::fmt::Display| drawing_error(&figure.file_name, e);
    let root = blank_figure(pixels, &figure.file_name)?;
    let below_title = root
        .margin(8, 8, 16, 16)
        .titled(&figure.title, ("sans-serif", 24).into_font())
        .map_err(|e| error(&e))?;
    let mut entries: Vec<Curve> = figure
        .curves
        .iter()
        .enumerate()
        .map(|(index, curve)| Curve {
            legend: curve.name.clone(),
            stroke: curve_stroke(figure, index),
            points: Vec::new(),
        })
        .collect();
    entries.extend(figure.annotations.iter().map(|annotation| Curve {
        legend: annotation.legend.clone(),
        stroke: annotation_stroke(annotation.style),
        points: Vec::new(),
    }));
    let legend_height = legend(&below_title, &entries).map_err(|e| error(&e))?;
    let (_, charts) = below_title.split_vertically(legend_height + 8);
    let height = f64::from(charts.dim_in_pixel().1);
    let (magnitude, phase) = charts.split_vertically((height * MAGNITUDE_SHARE) as u32);
    let axes = axes(figure);
    for (area, panel) in [(&magnitude, Panel::Magnitude), (&phase, Panel::Phase)] {
        draw_panel(area, figure, &axes, panel).map_err(|e| error(&e))?;
    }
    root.present().map_err(|e| error(&e))?;
    Ok(())
}

/// `ω` as a tick label: `0.01`, `1`, `1000`, `1e4`.
fn frequency_label(omega: &f64) -> String {
    if (1e-3..1e4).contains(omega) {
        plantc_dsl::number::format_significant(*omega, 3)
    } else {
        format!("{omega:.0e}")
    }
}

fn draw_panel(area: &Area<'_>, figure: &BodeFigure, axes: &Axes, panel: Panel) -> DrawResult<()> {
    let (low, high) = match panel {
        Panel::Magnitude => axes.magnitude,
        Panel::Phase => axes.phase,
    };
    let (f_low, f_high) = axes.frequency;
    let mut chart = ChartBuilder::on(area)
        .margin_right(16)
        .x_label_area_size(44)
        .y_label_area_size(90)
        .build_cartesian_2d((f_low..f_high).log_scale(), low..high)?;
    let format_y = tick_formatter(high - low);
    let (y_label, x_label) = match panel {
        Panel::Magnitude => (figure.magnitude_label.as_str(), ""),
        Panel::Phase => (figure.phase_label.as_str(), "frequency ω [rad/s]"),
    };
    chart
        .configure_mesh()
        .x_label_formatter(&frequency_label)
        .y_label_formatter(&format_y)
        .y_labels(if panel == Panel::Magnitude { 8 } else { 6 })
        .x_desc(x_label)
        .y_desc(y_label)
        .label_style(("sans-serif", 16))
        .axis_desc_style(("sans-serif", 18))
        .light_line_style(RGBColor(235, 235, 235))
        .bold_line_style(RGBColor(210, 210, 210))
        .draw()?;
    let clamp = |value: f64| value.clamp(low, high);
    for annotation in &figure.annotations {
        let stroke = annotation_stroke(annotation.style);
        for mark in &annotation.marks {
            let segment = match *mark {
                Mark::Frequency(omega) => [(omega, low), (omega, high)],
                Mark::Span {
                    panel: p,
                    frequency_rad_s,
                    from,
                    to,
                } if p == panel => [(frequency_rad_s, clamp(from)), (frequency_rad_s, clamp(to))],
                Mark::Level { panel: p, value } if p == panel => {
                    [(f_low, clamp(value)), (f_high, clamp(value))]
                }
                _ => continue,
            };
            if !(f_low..=f_high).contains(&segment[0].0) {
                continue;
            }
            if let Mark::Span {
                frequency_rad_s, ..
            } = *mark
            {
                let guide = [(frequency_rad_s, low), (frequency_rad_s, high)];
                chart.draw_series(std::iter::once(DashedPathElement::new(
                    guide,
                    3,
                    5,
                    stroke.colour.stroke_width(1),
                )))?;
            }
            let style = stroke.colour.stroke_width(stroke.width);
            match stroke.dash {
                None => chart.draw_series(std::iter::once(PathElement::new(segment, style)))?,
                Some((dash, gap)) => chart.draw_series(std::iter::once(DashedPathElement::new(
                    segment, dash, gap, style,
                )))?,
            };
        }
    }
    for (index, curve) in figure.curves.iter().enumerate() {
        let stroke = curve_stroke(figure, index);
        let style = stroke.colour.stroke_width(stroke.width);
        for run in visible_runs(&curve.points, panel, (low, high)) {
            chart.draw_series(LineSeries::new(run, style))?;
        }
    }
    Ok(())
}

/// The runs of consecutive finite samples of `points` inside `range` in `panel`.
fn visible_runs(
    points: &[BodePoint],
    panel: Panel,
    (low, high): (f64, f64),
) -> Vec<Vec<(f64, f64)>> {
    let mut runs = vec![Vec::new()];
    for point in points {
        let value = match panel {
            Panel::Magnitude => point.magnitude_db,
            Panel::Phase => point.phase_deg,
        };
        if value.is_finite() && (low..=high).contains(&value) && point.frequency_rad_s > 0.0 {
            if let Some(run) = runs.last_mut() {
                run.push((point.frequency_rad_s, value));
            }
        } else if runs.last().is_some_and(|run| !run.is_empty()) {
            runs.push(Vec::new());
        }
    }
    runs.retain(|run| !run.is_empty());
    runs
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plot::FIGURE_SIZE;

    #[test]
    fn the_phase_is_unwrapped_from_the_first_turn_below_zero() {
        // An integrator with a delay: −90° − ωT, through −180° and beyond without a jump.
        let response: Vec<(f64, Complex<f64>)> = (1..400)
            .map(|k| {
                let omega = f64::from(k) * 0.01;
                (
                    omega,
                    Complex::from_polar(1.0 / omega, -0.5 * std::f64::consts::PI - omega),
                )
            })
            .collect();
        let points = bode_points(&response);
        for (point, (omega, _)) in points.iter().zip(&response) {
            let expected = -90.0 - omega.to_degrees();
            assert!((point.phase_deg - expected).abs() < 1e-9, "{point:?}");
            assert!((point.magnitude_db + 20.0 * omega.log10()).abs() < 1e-9);
        }
        // A first phase of +170° is drawn as −190°.
        let first = bode_points(&[(1.0, Complex::from_polar(1.0, 170_f64.to_radians()))]);
        assert!((first[0].phase_deg + 190.0).abs() < 1e-9);
    }

    #[test]
    fn a_curve_leaving_the_panel_is_interrupted() {
        let points: Vec<BodePoint> = [0.0, 10.0, 50.0, f64::NAN, 5.0, -60.0, 1.0]
            .iter()
            .enumerate()
            .map(|(k, &magnitude_db)| BodePoint {
                frequency_rad_s: 1.0 + k as f64,
                magnitude_db,
                phase_deg: 0.0,
            })
            .collect();
        let runs = visible_runs(&points, Panel::Magnitude, (-40.0, 40.0));
        assert_eq!(
            runs,
            vec![
                vec![(1.0, 0.0), (2.0, 10.0)],
                vec![(5.0, 5.0)],
                vec![(7.0, 1.0)]
            ]
        );
    }

    #[test]
    fn a_figure_is_a_png_with_its_annotations_drawn() {
        let response: Vec<(f64, Complex<f64>)> = (0..200)
            .map(|k| {
                let omega = 10_f64.powf(-1.0 + f64::from(k) * 0.02);
                (omega, Complex::new(1.0, omega).inv())
            })
            .collect();
        let figure = BodeFigure {
            file_name: "lag.png".into(),
            title: "First-order lag".into(),
            magnitude_label: "|G| [dB]".into(),
            magnitude_range_db: None,
            phase_label: "∠G [°]".into(),
            curves: vec![BodeCurve {
                name: "1/(1 + s)".into(),
                points: bode_points(&response),
            }],
            annotations: vec![Annotation {
                legend: "corner 1 rad/s".into(),
                style: AnnotationStyle::Highlight,
                marks: vec![Mark::Frequency(1.0)],
            }],
        };
        let bytes = render_bode_png(&figure).expect("renders");
        let (width, height, pixels) = crate::plot::decode_png(&bytes);
        assert_eq!((width, height), FIGURE_SIZE);
        let orange = pixels
            .chunks_exact(3)
            .filter(|pixel| *pixel == [REFERENCE_ORANGE.0, REFERENCE_ORANGE.1, REFERENCE_ORANGE.2])
            .count();
        // The marker crosses both panels (hundreds of pixels high, three wide).
        assert!(orange > 900, "{orange}");
    }
}
