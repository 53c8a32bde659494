/// Sine and cosine of `x` (rad) together, with one argument reduction, in `core` only.
///
/// Accurate to about one unit in the last place for `|x| < 1.6e6` (Cody–Waite reduction by
/// π/2 in three parts, then the fdlibm/musl minimax kernels on `[−π/4, π/4]`); beyond that the
/// reduction loses bits gradually. Not-a-number and infinities give not-a-number. No panic,
/// no allocation, no table.
#[inline]
pub fn sin_cos(x: f64) -> (f64, f64) {
    const PIO2_1: f64 = 1.5707963267341256;
    const PIO2_1T: f64 = 6.077100506506192e-11;
    const PIO2_2: f64 = 6.077100506303966e-11;
    const PIO2_2T: f64 = 2.0222662487959506e-21;
    const PIO2_3: f64 = 2.0222662487111665e-21;
    const PIO2_3T: f64 = 8.4784276603689e-32;
    const S1: f64 = -0.16666666666666632;
    const S2: f64 = 0.00833333333332249;
    const S3: f64 = -0.0001984126982985795;
    const S4: f64 = 2.7557313707070068e-06;
    const S5: f64 = -2.5050760253406863e-08;
    const S6: f64 = 1.58969099521155e-10;
    const C1: f64 = 0.0416666666666666;
    const C2: f64 = -0.001388888888887411;
    const C3: f64 = 2.480158728947673e-05;
    const C4: f64 = -2.7557314351390663e-07;
    const C5: f64 = 2.087572321298175e-09;
    const C6: f64 = -1.1359647557788195e-11;
    // x = n·π/2 + (head + tail), |head + tail| ≤ π/4, in up to three rounds so that the
    // cancellation of the first subtraction never costs accuracy.
    let quadrant_real = {
        let scaled = x * ::core::f64::consts::FRAC_2_PI;
        // Round half away from zero without `f64::round` (not in `core` for older targets).
        let truncated = scaled as i64 as f64;
        let fraction = scaled - truncated;
        if fraction >= 0.5 {
            truncated + 1.0
        } else if fraction <= -0.5 {
            truncated - 1.0
        } else {
            truncated
        }
    };
    let mut remainder = x - quadrant_real * PIO2_1;
    let mut correction = quadrant_real * PIO2_1T;
    let mut head = remainder - correction;
    let exponent_of = |value: f64| ((value.to_bits() >> 52) & 0x7ff) as i32;
    let input_exponent = exponent_of(x);
    if input_exponent - exponent_of(head) > 16 {
        let previous = remainder;
        correction = quadrant_real * PIO2_2;
        remainder = previous - correction;
        correction = quadrant_real * PIO2_2T - ((previous - remainder) - correction);
        head = remainder - correction;
        if input_exponent - exponent_of(head) > 49 {
            let previous = remainder;
            correction = quadrant_real * PIO2_3;
            remainder = previous - correction;
            correction = quadrant_real * PIO2_3T - ((previous - remainder) - correction);
            head = remainder - correction;
        }
    }
    let tail = (remainder - head) - correction;
    // Kernels on the reduced argument head + tail.
    let z = head * head;
    let w = z * z;
    let r = S2 + z * (S3 + z * S4) + z * w * (S5 + z * S6);
    let v = z * head;
    let sine = head - ((z * (0.5 * tail - v * r) - tail) - v * S1);
    let r = z * (C1 + z * (C2 + z * C3)) + w * w * (C4 + z * (C5 + z * C6));
    let half_z = 0.5 * z;
    let one_minus = 1.0 - half_z;
    let cosine = one_minus + (((1.0 - one_minus) - half_z) + (z * r - head * tail));
    match (quadrant_real as i64) & 3 {
        0 => (sine, cosine),
        1 => (cosine, -sine),
        2 => (-sine, -cosine),
        _ => (-cosine, sine),
    }
}
