//! Integration tests of plantc live in `tests/tests/`; this library holds the code that the
//! build script generated for every model in `models/`, so tests can call
//! `plantc_tests::generated::<model>::Controller` (double precision) and
//! `plantc_tests::generated_f32::<model>::…` (single precision), where `<model>` is the model's
//! name in snake_case (`three_inertia`, `two_link_arm`, …), and `plantc_tests::variants::<model>`
//! (double precision) for the chain variants of `tests/variants/`, which take the emission
//! paths the corpus does not.
//!
//! [`compare`] holds the comparisons the lockstep tests share, which fail on a non-finite
//! value instead of scoring it as no error, among them the check that two series agree to a
//! fraction of the reference's peak ([`compare::assert_agrees_to_peak_fraction`]).

include!(concat!(env!("OUT_DIR"), "/generated_modules.rs"));

/// The comparisons of the lockstep tests, in one place so that none of them can pass on a
/// non-finite value.
///
/// `f64::max` returns its other argument when one is NaN, and `NaN > worst` is false, so a
/// comparison written as a fold of maxima scores an all-NaN output as an error of zero. Here a
/// non-finite value or reference makes the error infinite, which fails every tolerance.
pub mod compare {
    /// `|value − reference| / scale`, or `+∞` when `value` or `reference` is not finite.
    pub fn relative_difference(value: f64, reference: f64, scale: f64) -> f64 {
        if value.is_finite() && reference.is_finite() {
            (value - reference).abs() / scale
        } else {
            f64::INFINITY
        }
    }

    /// The largest of `errors` (0 for none), `+∞` if any is NaN.
    pub fn worst(errors: impl IntoIterator<Item = f64>) -> f64 {
        errors.into_iter().fold(0.0, |worst: f64, error| {
            if error.is_nan() {
                f64::INFINITY
            } else {
                worst.max(error)
            }
        })
    }

    /// The largest `|value − reference|` relative to the peak `|reference|` (absolute when
    /// the reference is zero throughout); `+∞` when any entry is not finite or the lengths
    /// differ.
    pub fn normalised_error(values: &[f64], reference: &[f64]) -> f64 {
        if values.len() != reference.len() {
            return f64::INFINITY;
        }
        let peak = worst(
            reference
                .iter()
                .map(|value| relative_difference(*value, 0.0, 1.0)),
        );
        let scale = if peak > 0.0 { peak } else { 1.0 };
        worst(
            values
                .iter()
                .zip(reference)
                .map(|(value, reference)| relative_difference(*value, *reference, scale)),
        )
    }

    /// How a series agreed with its reference over a run.
    #[derive(Debug, Clone, Copy, PartialEq)]
    pub struct PeakAgreement {
        /// The largest `|value − reference|` as a fraction of [`PeakAgreement::peak`].
        pub error: f64,
        /// The largest `|reference|` over the run.
        pub peak: f64,
    }

    /// The check of every test that compares two implementations over a run: `values` must
    /// agree with `reference` to `tolerance` of the reference's peak magnitude (the outputs
    /// cross zero, so a pointwise relative error would be meaningless at the crossings).
    ///
    /// Fails, naming `what`, when the reference is zero throughout (nothing was compared),
    /// when any value or reference is not finite, when the lengths differ, and when the
    /// largest difference exceeds `tolerance`; prints the measured fraction otherwise.
    pub fn assert_agrees_to_peak_fraction(
        what: &str,
        values: &[f64],
        reference: &[f64],
        tolerance: f64,
    ) -> PeakAgreement {
        let peak = worst(
            reference
                .iter()
                .map(|value| relative_difference(*value, 0.0, 1.0)),
        );
        assert!(
            peak > 0.0 && peak.is_finite(),
            "{what}: the reference's peak magnitude is {peak} (zero throughout, or not finite)"
        );
        let error = normalised_error(values, reference);
        eprintln!("{what}: largest difference {error:.3e} of the peak {peak:.3e}");
        assert!(
            error <= tolerance,
            "{what}: differs from the reference by {error:e} of the peak {peak:e} \
             (tolerance {tolerance:e})"
        );
        PeakAgreement { error, peak }
    }

    #[cfg(test)]
    mod tests {
        use super::*;

        #[test]
        fn a_non_finite_value_is_an_infinite_error() {
            let reference = [1.0, -2.0, 0.5];
            assert_eq!(normalised_error(&[1.0, -2.0, 0.5], &reference), 0.0);
            assert_eq!(normalised_error(&[1.0, -1.0, 0.5], &reference), 0.5);
            // Infinite, so `error <= tolerance` fails for every tolerance.
            for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
                let error = normalised_error(&[1.0, bad, 0.5], &reference);
                assert_eq!(error, f64::INFINITY, "{bad}");
                assert_eq!(
                    normalised_error(&reference, &[1.0, bad, 0.5]),
                    f64::INFINITY
                );
            }
            assert_eq!(normalised_error(&[f64::NAN; 3], &reference), f64::INFINITY);
            assert_eq!(worst([0.0, f64::NAN, 1e-20]), f64::INFINITY);
            assert_eq!(
                normalised_error(&[1.0], &reference),
                f64::INFINITY,
                "a length mismatch"
            );
            // The naive fold the helper replaces would have scored NaN as no error at all.
            let naive = [f64::NAN]
                .iter()
                .fold(0.0_f64, |worst, value| worst.max(*value));
            assert_eq!(naive, 0.0);
        }

        /// Whether [`assert_agrees_to_peak_fraction`] fails on these arguments.
        fn fails(values: &[f64], reference: &[f64], tolerance: f64) -> bool {
            std::panic::catch_unwind(|| {
                assert_agrees_to_peak_fraction("case", values, reference, tolerance)
            })
            .is_err()
        }

        #[test]
        fn the_peak_check_fails_on_every_non_finite_value() {
            let reference = [1.0, -2.0, 0.5];
            assert_eq!(
                assert_agrees_to_peak_fraction("exact", &reference, &reference, 0.0),
                PeakAgreement {
                    error: 0.0,
                    peak: 2.0
                }
            );
            let off = [1.0, -1.0, 0.5];
            assert!(
                !fails(&off, &reference, 0.5),
                "a difference of half the peak"
            );
            assert!(fails(&off, &reference, 0.49), "beyond the tolerance");
            for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
                let broken = [1.0, bad, 0.5];
                // Even the largest finite tolerance: a non-finite value is never "close".
                assert!(fails(&broken, &reference, f64::MAX), "{bad} in the values");
                assert!(
                    fails(&reference, &broken, f64::MAX),
                    "{bad} in the reference"
                );
                assert!(fails(&broken, &broken, f64::MAX), "{bad} in both");
            }
            assert!(
                fails(&[0.0; 3], &[0.0; 3], f64::MAX),
                "nothing was compared"
            );
            assert!(fails(&[1.0], &reference, f64::MAX), "a length mismatch");
        }
    }
}
