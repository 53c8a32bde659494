//! The `core`-only `sin_cos` embedded into generated code, against `std`'s `sin` and `cos`.

use plantc_codegen::manipulator::sin_cos_support::sin_cos;

fn units_in_last_place(actual: f64, expected: f64) -> f64 {
    let spacing = f64::EPSILON * expected.abs().max(f64::MIN_POSITIVE);
    (actual - expected).abs() / spacing
}

#[test]
fn agrees_with_std_to_about_one_ulp_over_a_dense_sweep() {
    let mut worst: f64 = 0.0;
    let mut worst_absolute: f64 = 0.0;
    for step in -200_000..=200_000 {
        let x = step as f64 * 1.0e-4 * std::f64::consts::E;
        let (sine, cosine) = sin_cos(x);
        worst_absolute = worst_absolute
            .max((sine - x.sin()).abs())
            .max((cosine - x.cos()).abs());
        // Relative accuracy is only meaningful away from the zeros of each function.
        if x.sin().abs() > 1e-3 {
            worst = worst.max(units_in_last_place(sine, x.sin()));
        }
        if x.cos().abs() > 1e-3 {
            worst = worst.max(units_in_last_place(cosine, x.cos()));
        }
    }
    assert!(worst <= 2.0, "worst error {worst} ulp");
    assert!(
        worst_absolute <= 2.3e-16,
        "worst absolute error {worst_absolute}"
    );
}

#[test]
fn is_accurate_near_multiples_of_a_quarter_turn_and_for_large_arguments() {
    use std::f64::consts::FRAC_PI_2;
    for multiple in -2000..=2000 {
        for offset in [0.0, 1e-9, -1e-9, 1e-3] {
            let x = multiple as f64 * FRAC_PI_2 + offset;
            let (sine, cosine) = sin_cos(x);
            assert!(
                (sine - x.sin()).abs() <= 2.3e-16,
                "sin({x}) = {sine} vs {}",
                x.sin()
            );
            assert!(
                (cosine - x.cos()).abs() <= 2.3e-16,
                "cos({x}) = {cosine} vs {}",
                x.cos()
            );
        }
    }
    for x in [1.0e5, -3.3e5, 1.5e6, 12345.678] {
        let (sine, cosine) = sin_cos(x);
        assert!(
            (sine - x.sin()).abs() <= 1e-15 && (cosine - x.cos()).abs() <= 1e-15,
            "{x}"
        );
    }
}

#[test]
fn exact_and_special_values() {
    assert_eq!(sin_cos(0.0), (0.0, 1.0));
    assert!(sin_cos(-0.0).0 == 0.0);
    assert_eq!(sin_cos(1e-300), (1e-300, 1.0));
    let (sine, cosine) = sin_cos(f64::NAN);
    assert!(sine.is_nan() && cosine.is_nan());
    let (sine, cosine) = sin_cos(f64::INFINITY);
    assert!(sine.is_nan() && cosine.is_nan());
    let (sine, cosine) = sin_cos(f64::NEG_INFINITY);
    assert!(sine.is_nan() && cosine.is_nan());
}
