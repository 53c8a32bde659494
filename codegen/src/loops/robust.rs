//! A closed loop over an uncertainty box: the nominal controller around every plant in it.
//!
//! In: the model's boxes ([`Uncertainty`]: parameter, nominal value, lower and upper end) and
//! a function analysing the loop of the *nominal* design (what is generated) around the plant
//! with the given parameter values. Out: a [`RobustReport`]: how many of the points analysed
//! are unstable, and the worst largest-pole-modulus, gain margin, phase margin and sensitivity
//! peak with the parameter values where each occurs (`docs/THEORY.md` §6.6).
//!
//! The points: every vertex of the box (`2ⁿ` for `n` parameters; vertex `m` takes the upper
//! end of parameter `i` when bit `i` of `m` is set, so vertex 0 is all lower ends), then
//! [`INTERIOR_SAMPLES`] interior points drawn uniformly and independently in every parameter
//! from a SplitMix64 stream (Steele, Lea & Flood, "Fast splittable pseudorandom number
//! generators", OOPSLA 2014) seeded with [`SAMPLE_SEED`], so every run and every machine
//! analyses the same points; integer arithmetic only, and no dependency for the crates that
//! build firmware through the generator. Vertices alone miss a loss of stability inside the box (a margin is not a
//! monotonic function of a stiffness when a mode moves past a crossover); the sample catches
//! the common cases of that without the cost of a grid.
//!
//! Margins are taken over the stable points only: an unstable loop has no margins to speak of,
//! and is counted and named by its largest pole modulus instead.

use plantc_dsl::ir::Uncertainty;
use serde::Serialize;

use super::poles::Pole;
use super::report::LoopReport;

/// Interior points analysed besides the vertices.
pub const INTERIOR_SAMPLES: usize = 64;
/// Seed of the interior points' stream.
pub const SAMPLE_SEED: u64 = 0x0b0c_5eed;

/// Whether a point is a corner of the box or inside it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum PointKind {
    /// A corner: every parameter at one end of its range.
    Vertex,
    /// A point of the seeded interior sample.
    Interior,
}

/// One plant of the box.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BoxPoint {
    /// A vertex or an interior point.
    pub kind: PointKind,
    /// The vertex number (bit `i` set: parameter `i` at its upper end) or the sample's index.
    pub index: usize,
    /// The parameters' values, SI, in the order of the model's uncertainties.
    pub values: Vec<f64>,
}

/// Every point analysed; see the module docs.
pub fn box_points(boxes: &[Uncertainty], samples: usize, seed: u64) -> Vec<BoxPoint> {
    let vertices = 1usize << boxes.len();
    let mut points: Vec<BoxPoint> = (0..vertices)
        .map(|vertex| BoxPoint {
            kind: PointKind::Vertex,
            index: vertex,
            values: boxes
                .iter()
                .enumerate()
                .map(|(bit, range)| {
                    if vertex >> bit & 1 == 1 {
                        range.upper
                    } else {
                        range.lower
                    }
                })
                .collect(),
        })
        .collect();
    let mut random = SplitMix64(seed);
    points.extend((0..samples).map(|index| {
        BoxPoint {
            kind: PointKind::Interior,
            index,
            values: boxes
                .iter()
                .map(|range| range.lower + (range.upper - range.lower) * random.unit())
                .collect(),
        }
    }));
    points
}

/// The SplitMix64 generator of the module docs.
struct SplitMix64(u64);

impl SplitMix64 {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut mixed = self.0;
        mixed = (mixed ^ (mixed >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        mixed = (mixed ^ (mixed >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        mixed ^ (mixed >> 31)
    }

    /// Uniform in `[0, 1)`: the top 53 bits as a fraction.
    fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// An extreme value over the box and where it occurs.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct WorstCase {
    /// The value (dB, degrees, a modulus or a peak).
    pub value: f64,
    /// Where.
    pub point: BoxPoint,
}

/// One parameter's box, as reported.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BoxRange {
    /// The parameter path.
    pub path: String,
    /// Its SI unit.
    pub unit: String,
    /// Nominal value, SI.
    pub nominal: f64,
    /// Lower end, SI.
    pub lower: f64,
    /// Upper end, SI.
    pub upper: f64,
}

/// The loop over the box; see the module docs.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RobustReport {
    /// The parameters, in the order of every point's values.
    pub parameters: Vec<BoxRange>,
    /// Vertices analysed (`2ⁿ`).
    pub vertices: usize,
    /// Interior points analysed.
    pub interior_samples: usize,
    /// Seed of the interior points.
    pub seed: u64,
    /// Points whose loop has a pole on or outside the unit circle.
    pub unstable_points: usize,
    /// True when every point analysed is stable.
    pub stable_everywhere: bool,
    /// The largest pole modulus over the box (`None` only when no point was analysed).
    pub largest_spectral_radius: Option<WorstCase>,
    /// The fastest-growing pole where the modulus is largest, when that point is unstable.
    pub unstable_pole: Option<Pole>,
    /// The smallest gain margin over the stable points, dB.
    pub smallest_gain_margin_db: Option<WorstCase>,
    /// The smallest phase margin over the stable points, degrees.
    pub smallest_phase_margin_deg: Option<WorstCase>,
    /// The largest sensitivity peak over the stable points.
    pub largest_sensitivity_peak: Option<WorstCase>,
    /// Stable points that miss a warning threshold of [`super::report`].
    pub points_below_thresholds: usize,
}

impl RobustReport {
    /// `vertex 2: m3.inertia = 0.00074 kg*m^2 (upper end), coupling.uniform.stiffness = 1.2
    /// N*m/rad (lower end)`: the values of `point`, each with the end of its range a vertex
    /// takes.
    pub fn describe_point(&self, point: &BoxPoint) -> String {
        let values: Vec<String> = self
            .parameters
            .iter()
            .zip(&point.values)
            .enumerate()
            .map(|(bit, (range, value))| {
                let end = match point.kind {
                    PointKind::Vertex if point.index >> bit & 1 == 1 => " (upper end)",
                    PointKind::Vertex => " (lower end)",
                    PointKind::Interior => "",
                };
                format!(
                    "{} = {} {}{end}",
                    range.path,
                    plantc_dsl::number::format_significant(*value, 5),
                    range.unit
                )
            })
            .collect();
        let kind = match point.kind {
            PointKind::Vertex => format!("vertex {}", point.index),
            PointKind::Interior => format!("interior point {}", point.index),
        };
        format!("{kind}: {}", values.join(", "))
    }
}

/// Analyses the loop at every point of `boxes` with `analyse` (the nominal design around the
/// plant with the given values); see the module docs. Errors are `analyse`'s.
pub fn analyse_box<E>(
    boxes: &[Uncertainty],
    samples: usize,
    seed: u64,
    mut analyse: impl FnMut(&[f64]) -> Result<LoopReport, E>,
) -> Result<RobustReport, E> {
    let points = box_points(boxes, samples, seed);
    let mut unstable_points = 0;
    let mut points_below_thresholds = 0;
    let mut largest_radius: Option<(WorstCase, Option<Pole>)> = None;
    let mut gain: Option<WorstCase> = None;
    let mut phase: Option<WorstCase> = None;
    let mut sensitivity: Option<WorstCase> = None;
    // Keeps the first point reaching an extreme, so ties go to the lower vertex number.
    let keep = |slot: &mut Option<WorstCase>, value: Option<f64>, point: &BoxPoint, low: bool| {
        if let Some(value) = value {
            let better = slot.as_ref().is_none_or(|worst| {
                if low {
                    value < worst.value
                } else {
                    value > worst.value
                }
            });
            if better {
                *slot = Some(WorstCase {
                    value,
                    point: point.clone(),
                });
            }
        }
    };
    for point in &points {
        let report = analyse(&point.values)?;
        if largest_radius
            .as_ref()
            .is_none_or(|(worst, _)| report.spectral_radius > worst.value)
        {
            largest_radius = Some((
                WorstCase {
                    value: report.spectral_radius,
                    point: point.clone(),
                },
                report.unstable_pole().copied(),
            ));
        }
        if !report.stable {
            unstable_points += 1;
            continue;
        }
        if !report.shortfalls().is_empty() {
            points_below_thresholds += 1;
        }
        keep(&mut gain, report.worst_gain_margin_db(), point, true);
        keep(&mut phase, report.worst_phase_margin_deg(), point, true);
        keep(
            &mut sensitivity,
            Some(report.worst_sensitivity_peak()),
            point,
            false,
        );
    }
    let (largest_spectral_radius, unstable_pole) = match largest_radius {
        Some((worst, pole)) => (Some(worst), pole),
        None => (None, None),
    };
    Ok(RobustReport {
        parameters: boxes
            .iter()
            .map(|range| BoxRange {
                path: range.path.clone(),
                unit: range.unit.clone(),
                nominal: range.nominal,
                lower: range.lower,
                upper: range.upper,
            })
            .collect(),
        vertices: 1usize << boxes.len(),
        interior_samples: samples,
        seed,
        unstable_points,
        stable_everywhere: unstable_points == 0,
        largest_spectral_radius,
        unstable_pole,
        smallest_gain_margin_db: gain,
        smallest_phase_margin_deg: phase,
        largest_sensitivity_peak: sensitivity,
        points_below_thresholds,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use plantc_dsl::ir::{MassId, UncertainParameter};

    fn range(lower: f64, upper: f64) -> Uncertainty {
        Uncertainty {
            path: "m1.inertia".into(),
            parameter: UncertainParameter::MassInertia(MassId(0)),
            unit: "kg*m^2".into(),
            nominal: 0.5 * (lower + upper),
            lower,
            upper,
        }
    }

    #[test]
    fn vertices_come_first_in_binary_order_then_the_seeded_sample_inside_the_box() {
        let boxes = [range(1.0, 2.0), range(10.0, 30.0)];
        let points = box_points(&boxes, 5, SAMPLE_SEED);
        assert_eq!(points.len(), 4 + 5);
        let corners: Vec<&[f64]> = points[..4].iter().map(|p| p.values.as_slice()).collect();
        assert_eq!(
            corners,
            [[1.0, 10.0], [2.0, 10.0], [1.0, 30.0], [2.0, 30.0]]
        );
        for point in &points[4..] {
            assert_eq!(point.kind, PointKind::Interior);
            assert!((1.0..2.0).contains(&point.values[0]), "{point:?}");
            assert!((10.0..30.0).contains(&point.values[1]), "{point:?}");
        }
        // Deterministic for one seed, different for another.
        assert_eq!(points, box_points(&boxes, 5, SAMPLE_SEED));
        assert_ne!(points[4..], box_points(&boxes, 5, SAMPLE_SEED + 1)[4..]);
    }

    #[test]
    fn the_generator_is_splitmix64() {
        // The first outputs for seed 0 of the reference implementation (Vigna's splitmix64.c).
        let mut random = SplitMix64(0);
        assert_eq!(random.next(), 0xe220_a839_7b1d_cdaf);
        assert_eq!(random.next(), 0x6e78_9e6a_a1b9_65f4);
        let unit = SplitMix64(SAMPLE_SEED).unit();
        assert!((0.0..1.0).contains(&unit));
    }
}
