//! The `core`-only `sin_cos_each` routines embedded into generated code: within one unit in
//! the last place of the reference over their accurate range (dense sweeps, random samples,
//! and the hard cases of range reduction next to multiples of π/4 and π/2), and the
//! documented behaviour outside it.
//!
//! References: `f64::sin_cos` (the platform's `sin` and `cos`) for double precision; the same
//! evaluated at `x as f64` and rounded once to `f32` for single precision (the correctly
//! rounded single-precision value, but for double-rounding cases rarer than 1 in 10⁸).

use plantc_codegen::manipulator::trigonometry::{sin_cos_f32, sin_cos_f64};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::f64::consts::FRAC_PI_4;

/// Largest `|x|` (rad) the double-precision routine is exact to one ulp for (2¹⁰ · π/2).
const ACCURATE_F64: f64 = 1608.4;
/// Largest `|x|` (rad) the single-precision routine is exact to one ulp for (2¹² · π/2).
const ACCURATE_F32: f32 = 6433.98;

/// The precision-generic helpers, written once for `f64` and `f32`: `$ulps(a, b)`, the
/// distance in representable values (`+0` and `−0` count as one value), and
/// `$neighbourhood(x, count)`, `x` and its `count` neighbours on either side.
macro_rules! float_helpers {
    ($float:ty, $signed:ty, $unsigned:ty, $ulps:ident, $neighbourhood:ident) => {
        fn $ulps(a: $float, b: $float) -> $unsigned {
            let ordered = |x: $float| {
                let bits = x.to_bits() as $signed;
                if bits < 0 {
                    <$signed>::MIN - bits
                } else {
                    bits
                }
            };
            ordered(a).abs_diff(ordered(b))
        }

        fn $neighbourhood(x: $float, count: usize) -> impl Iterator<Item = $float> {
            // The next value above a finite one (`next_up` needs Rust 1.86, above the MSRV).
            let next_up = |value: $float| match value {
                0.0 => <$float>::from_bits(1),
                value if value > 0.0 => <$float>::from_bits(value.to_bits() + 1),
                value => <$float>::from_bits(value.to_bits() - 1),
            };
            let mut below = x;
            let mut above = x;
            std::iter::once(x).chain((0..count).flat_map(move |_| {
                below = -next_up(-below);
                above = next_up(above);
                [below, above]
            }))
        }
    };
}

float_helpers!(f64, i64, u64, ulps_f64, neighbourhood_f64);
float_helpers!(f32, i32, u32, ulps_f32, neighbourhood_f32);

/// The worst distance over `angles` from `f64::sin_cos`, with the angle where it occurs.
fn worst_f64(angles: &[f64]) -> (u64, f64) {
    let mut worst = (0, 0.0);
    for chunk in angles.chunks(7) {
        // Uneven chunks: every array length from 1 to 7 goes through the routine.
        let mut batch = [0.0; 7];
        batch[..chunk.len()].copy_from_slice(chunk);
        let (sines, cosines) = sin_cos_f64::sin_cos_each(batch);
        for (k, &x) in chunk.iter().enumerate() {
            let (sine, cosine) = x.sin_cos();
            let error = ulps_f64(sines[k], sine).max(ulps_f64(cosines[k], cosine));
            if error > worst.0 {
                worst = (error, x);
            }
        }
    }
    worst
}

fn reference_f32(x: f32) -> (f32, f32) {
    let (sine, cosine) = f64::from(x).sin_cos();
    (sine as f32, cosine as f32)
}

/// The worst distance over `angles` from the correctly rounded values.
fn worst_f32(angles: &[f32]) -> (u32, f32) {
    let mut worst = (0, 0.0);
    for chunk in angles.chunks(5) {
        let mut batch = [0.0; 5];
        batch[..chunk.len()].copy_from_slice(chunk);
        let (sines, cosines) = sin_cos_f32::sin_cos_each(batch);
        for (k, &x) in chunk.iter().enumerate() {
            let (sine, cosine) = reference_f32(x);
            let error = ulps_f32(sines[k], sine).max(ulps_f32(cosines[k], cosine));
            if error > worst.0 {
                worst = (error, x);
            }
        }
    }
    worst
}

#[test]
fn double_precision_is_within_one_ulp_over_joint_angles() {
    // Every 1e-5 rad over ±4 turns, offset so that no sample is a round number.
    let angles: Vec<f64> = (-2_600_000..=2_600_000)
        .map(|step| f64::from(step) * 0.97e-5 + 1.234e-7)
        .collect();
    let (error, at) = worst_f64(&angles);
    assert!(error <= 1, "{error} ulp at {at}");
}

#[test]
fn double_precision_is_within_one_ulp_over_the_accurate_range() {
    let mut rng = ChaCha8Rng::seed_from_u64(14);
    // Log-uniform magnitudes from 1e-12 rad to the end of the accurate range, both signs.
    let angles: Vec<f64> = (0..1_000_000)
        .map(|_| {
            let magnitude = 10f64.powf(rng.random_range(-12.0..ACCURATE_F64.log10()));
            if rng.random_bool(0.5) {
                magnitude
            } else {
                -magnitude
            }
        })
        .collect();
    let (error, at) = worst_f64(&angles);
    assert!(error <= 1, "{error} ulp at {at}");
}

#[test]
fn double_precision_is_within_one_ulp_uniformly_over_the_accurate_range() {
    // Uniform, so that the large angles (many quadrants, the largest products n·P) weigh as
    // much as the small ones.
    let mut rng = ChaCha8Rng::seed_from_u64(17);
    let angles: Vec<f64> = (0..1_000_000)
        .map(|_| rng.random_range(-ACCURATE_F64..=ACCURATE_F64))
        .collect();
    let (error, at) = worst_f64(&angles);
    assert!(error <= 1, "{error} ulp at {at}");
}

#[test]
fn double_precision_is_within_one_ulp_at_the_reduction_boundaries() {
    // Next to every k·π/4 of the accurate range: odd k switch quadrant (the rounding of x·2/π
    // changes), even k are the zeros of sine or cosine, where the reduced argument cancels to
    // a few bits of x.
    let mut angles = Vec::new();
    for k in -2048_i64..=2048 {
        let centre = k as f64 * FRAC_PI_4;
        if centre.abs() <= ACCURATE_F64 {
            angles.extend(neighbourhood_f64(centre, 32));
        }
    }
    let (error, at) = worst_f64(&angles);
    assert!(error <= 1, "{error} ulp at {at}");
}

#[test]
fn double_precision_at_the_hardest_reduction_of_its_range() {
    // The double nearest a multiple of π/2 below 2¹⁰ quarter turns (found with 400-bit
    // arithmetic over every multiple): 45.553093477052 is 6.19e-19 = 2^-60.5 above 29·π/2,
    // 2^-13.5 of its own unit in the last place, so the reduction cancels 66 bits, and the
    // cosine there, −sin(6.19e-19), is exact to one ulp only if the reduction is good to
    // about 2^-113. The last line checks against the correctly rounded value (computed with
    // the same 400 bits), independently of the platform's `cos`.
    let x = 45.553093477052_f64;
    let ([sine], [cosine]) = sin_cos_f64::sin_cos_each([x]);
    assert!(ulps_f64(sine, x.sin()) <= 1, "{sine} vs {}", x.sin());
    assert!(ulps_f64(cosine, x.cos()) <= 1, "{cosine} vs {}", x.cos());
    assert!(ulps_f64(cosine, -6.189806365883577e-19) <= 1, "{cosine}");
}

#[test]
fn double_precision_outside_its_range() {
    // Exact where the answer is exact.
    assert_eq!(sin_cos_f64::sin_cos_each([0.0]), ([0.0], [1.0]));
    assert_eq!(sin_cos_f64::sin_cos_each([1e-300]), ([1e-300], [1.0]));
    assert_eq!(
        sin_cos_f64::sin_cos_each([f64::MIN_POSITIVE / 4.0]).0,
        [f64::MIN_POSITIVE / 4.0]
    );
    // Beyond the accurate range the absolute error stays near the spacing of the input.
    let mut rng = ChaCha8Rng::seed_from_u64(15);
    for _ in 0..10_000 {
        let x = 10f64.powf(rng.random_range(ACCURATE_F64.log10()..15.0));
        let ([sine], [cosine]) = sin_cos_f64::sin_cos_each([x]);
        let bound = 2.0 * x * f64::EPSILON;
        assert!(
            (sine - x.sin()).abs() <= bound && (cosine - x.cos()).abs() <= bound,
            "{x}: ({sine}, {cosine}) vs ({}, {})",
            x.sin(),
            x.cos()
        );
    }
    // 2⁵⁰ is the last finite input; beyond it and for non-finite inputs, not-a-number.
    let limit = 2f64.powi(50);
    let ([sine], [cosine]) = sin_cos_f64::sin_cos_each([limit]);
    assert!(sine.abs() <= 1.0 && cosine.abs() <= 1.0);
    for x in [
        limit.next_up(),
        -limit.next_up(),
        1e300,
        f64::MAX,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::NAN,
    ] {
        let ([sine], [cosine]) = sin_cos_f64::sin_cos_each([x]);
        assert!(sine.is_nan() && cosine.is_nan(), "{x}: ({sine}, {cosine})");
    }
}

#[test]
fn single_precision_is_within_one_ulp_over_the_accurate_range() {
    // Every 613th single-precision number from 0 to the end of the range, both signs: every
    // binade, and about 1.9 million angles.
    let end = ACCURATE_F32.to_bits();
    let angles: Vec<f32> = (0..=end)
        .step_by(613)
        .map(f32::from_bits)
        .flat_map(|x| [x, -x])
        .collect();
    let (error, at) = worst_f32(&angles);
    assert!(error <= 1, "{error} ulp at {at}");
}

#[test]
fn single_precision_is_within_one_ulp_at_the_reduction_boundaries() {
    let mut angles = Vec::new();
    for k in -8192_i32..=8192 {
        let centre = (f64::from(k) * FRAC_PI_4) as f32;
        if centre.abs() <= ACCURATE_F32 {
            angles.extend(neighbourhood_f32(centre, 16));
        }
    }
    let (error, at) = worst_f32(&angles);
    assert!(error <= 1, "{error} ulp at {at}");
}

#[test]
fn single_precision_outside_its_range() {
    assert_eq!(sin_cos_f32::sin_cos_each([0.0]), ([0.0], [1.0]));
    assert_eq!(sin_cos_f32::sin_cos_each([1e-30]), ([1e-30], [1.0]));
    let mut rng = ChaCha8Rng::seed_from_u64(16);
    for _ in 0..10_000 {
        let x = 10f32.powf(rng.random_range(ACCURATE_F32.log10()..6.3));
        let ([sine], [cosine]) = sin_cos_f32::sin_cos_each([x]);
        let (reference_sine, reference_cosine) = reference_f32(x);
        let bound = 2.0 * x * f32::EPSILON;
        assert!(
            (sine - reference_sine).abs() <= bound && (cosine - reference_cosine).abs() <= bound,
            "{x}: ({sine}, {cosine}) vs ({reference_sine}, {reference_cosine})"
        );
    }
    let limit = 2f32.powi(21);
    let ([sine], [cosine]) = sin_cos_f32::sin_cos_each([limit]);
    assert!(sine.abs() <= 1.0 && cosine.abs() <= 1.0);
    for x in [
        limit.next_up(),
        -limit.next_up(),
        f32::MAX,
        f32::INFINITY,
        f32::NEG_INFINITY,
        f32::NAN,
    ] {
        let ([sine], [cosine]) = sin_cos_f32::sin_cos_each([x]);
        assert!(sine.is_nan() && cosine.is_nan(), "{x}: ({sine}, {cosine})");
    }
}
