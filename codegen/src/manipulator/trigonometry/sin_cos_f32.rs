/// Sines and cosines of every element of `x` (rad), in one pass, in single precision only.
///
/// `sin_cos_each(x).0[i]` and `.1[i]` are the sine and cosine of `x[i]`. Every operation is
/// on `f32` (no double-precision arithmetic, so a single-precision FPU such as a Cortex-M4F's
/// runs it without software floating point), and the body is one branch-free loop over the
/// elements, which the optimiser vectorises where the target has vectors.
///
/// Accuracy: within one unit in the last place of the correctly rounded result for
/// `|x| ≤ 6434` rad (2¹² quarter turns). Range reduction `x = n·π/2 + r` subtracts `n·π/2` in
/// four parts of 12 bits (every product `n·part` is exact there) and a rounded fifth, keeping
/// the rounding error of each subtraction, so `r` is known as a head and a tail even next to a
/// multiple of π/2; Cephes' single-precision minimax polynomials (S. L. Moshier) then evaluate
/// sine and cosine on `|r| ≤ π/4`, in the compensated form of the fdlibm kernels. Beyond 6434
/// rad the parts' products round and the error grows like `|x|·2⁻²³` (the spacing of the input
/// itself); beyond 2²¹ rad, and for infinities and not-a-number, both results are
/// not-a-number. No panic, no table.
#[inline]
pub fn sin_cos_each<const N: usize>(x: [f32; N]) -> ([f32; N], [f32; N]) {
    let mut sines = [0.0_f32; N];
    let mut cosines = [0.0_f32; N];
    for ((angle, sine), cosine) in x.iter().zip(sines.iter_mut()).zip(cosines.iter_mut()) {
        (*sine, *cosine) = sin_cos_one(*angle);
    }
    (sines, cosines)
}

/// One angle of [`sin_cos_each`], without a branch.
#[inline(always)]
fn sin_cos_one(x: f32) -> (f32, f32) {
    // π/2 = P1 + P2 + P3 + P4 + P5, the first four of 12 significant bits each.
    const P1: f32 = 1.5703125_f32;
    const P2: f32 = 0.0004837513_f32;
    const P3: f32 = 7.5495336e-8_f32;
    const P4: f32 = 2.563283e-12_f32;
    const P5: f32 = 6.123234e-17_f32;
    // 1.5·2²³: adding and subtracting it rounds to the nearest integer (|value| < 2²²).
    const ROUNDING: f32 = 12582912.0_f32;
    // |x| beyond this becomes not-a-number (as bits: 2²¹).
    const LIMIT_BITS: u32 = 0x4a00_0000;
    const S1: f32 = -0.16666655_f32;
    const S2: f32 = 0.008332161_f32;
    const S3: f32 = -0.00019515296_f32;
    const C1: f32 = 0.041666646_f32;
    const C2: f32 = -0.0013887316_f32;
    const C3: f32 = 2.4433157e-5_f32;
    let x = if x.to_bits() & 0x7fff_ffff <= LIMIT_BITS {
        x
    } else {
        f32::NAN
    };
    let shifted = x * ::core::f32::consts::FRAC_2_PI + ROUNDING;
    let n = shifted - ROUNDING;
    // The low bits of `shifted` hold n in two's complement: n mod 4 is the quadrant.
    let quadrant = shifted.to_bits() & 3;
    // x − n·π/2 = head + tail. Each product but the last is exact, the first difference is
    // exact (Sterbenz); `head` subtracts the rest in sequence, and `tail` collects the exact
    // rounding error of each of those subtractions (Fast2Sum) off the critical path, since
    // the kernels need it only late.
    let first = x - n * P1;
    let (second_part, third_part, fourth_part, last_part) = (n * P2, n * P3, n * P4, n * P5);
    let second = first - second_part;
    let third = second - third_part;
    let fourth = third - fourth_part;
    let head = fourth - last_part;
    let error_second = (first - second) - second_part;
    let error_third = (second - third) - third_part;
    let error_fourth = (third - fourth) - fourth_part;
    let error_head = (fourth - head) - last_part;
    let tail = ((error_head + error_fourth) + error_third) + error_second;
    // Kernels on the reduced argument head + tail, |head| ≤ π/4.
    let z = head * head;
    let r = S2 + z * S3;
    let v = z * head;
    let sine = head - ((z * (0.5_f32 * tail - v * r) - tail) - v * S1);
    let r = z * (C1 + z * (C2 + z * C3));
    let half_z = 0.5_f32 * z;
    let one_minus = 1.0_f32 - half_z;
    let cosine = one_minus + (((1.0_f32 - one_minus) - half_z) + (z * r - head * tail));
    // Quadrant q: (sin, cos) = (s, c), (c, −s), (−s, −c), (−c, s) for q = 0, 1, 2, 3.
    let (sine, cosine) = if quadrant & 1 == 0 {
        (sine, cosine)
    } else {
        (cosine, sine)
    };
    let sine_sign = (quadrant & 2) << 30;
    let cosine_sign = ((quadrant + 1) & 2) << 30;
    (
        f32::from_bits(sine.to_bits() ^ sine_sign),
        f32::from_bits(cosine.to_bits() ^ cosine_sign),
    )
}
