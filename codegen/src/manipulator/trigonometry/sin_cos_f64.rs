/// Sines and cosines of every element of `x` (rad), in one pass, in `core` only.
///
/// `sin_cos_each(x).0[i]` and `.1[i]` are the sine and cosine of `x[i]`. The body is one
/// branch-free loop over the elements, so the optimiser evaluates several angles per vector
/// instruction (two with SSE2, four with AVX2).
///
/// Accuracy: within one unit in the last place of `f64::sin_cos` for `|x| ≤ 1.6e6` rad
/// (2²⁰ quarter turns). Range reduction `x = n·π/2 + r` subtracts `n·π/2` in three parts of
/// 33 bits (every product `n·part` is exact there) and keeps the rounding error of each
/// subtraction, so `r` is known as a head and a tail to about 2⁻¹⁰⁵ relative even next to a
/// multiple of π/2; the fdlibm minimax kernels (the ones of musl's `__sin` and `__cos`) then
/// evaluate sine and cosine on `|r| ≤ π/4`. Beyond 1.6e6 rad the parts' products round and the
/// error grows like `|x|·2⁻⁵²` (the spacing of the input itself); beyond 2⁵⁰ rad, and for
/// infinities and not-a-number, both results are not-a-number. No panic, no table.
#[inline]
pub fn sin_cos_each<const N: usize>(x: [f64; N]) -> ([f64; N], [f64; N]) {
    let mut sines = [0.0_f64; N];
    let mut cosines = [0.0_f64; N];
    for ((angle, sine), cosine) in x.iter().zip(sines.iter_mut()).zip(cosines.iter_mut()) {
        (*sine, *cosine) = sin_cos_one(*angle);
    }
    (sines, cosines)
}

/// One angle of [`sin_cos_each`], without a branch.
#[inline(always)]
fn sin_cos_one(x: f64) -> (f64, f64) {
    // π/2 = P1 + P2 + P3 + P3T, the first three of 33 significant bits each.
    const P1: f64 = 1.5707963267341256;
    const P2: f64 = 6.077100506303966e-11;
    const P3: f64 = 2.0222662487111665e-21;
    const P3T: f64 = 8.4784276603689e-32;
    // 1.5·2⁵²: adding and subtracting it rounds to the nearest integer (|value| < 2⁵¹).
    const ROUNDING: f64 = 6755399441055744.0;
    // |x| beyond this becomes not-a-number (as bits: 2⁵⁰).
    const LIMIT_BITS: u64 = 0x4310_0000_0000_0000;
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
    let x = if x.to_bits() & 0x7fff_ffff_ffff_ffff <= LIMIT_BITS {
        x
    } else {
        f64::NAN
    };
    let shifted = x * ::core::f64::consts::FRAC_2_PI + ROUNDING;
    let n = shifted - ROUNDING;
    // The low bits of `shifted` hold n in two's complement: n mod 4 is the quadrant.
    let quadrant = shifted.to_bits() & 3;
    // x − n·π/2 = head + tail. Each product is exact (the last one's rounding is far below the
    // result's last place) and the first difference is exact (Sterbenz); `head` subtracts the
    // rest in sequence, and `tail` collects the exact rounding error of each of those
    // subtractions (Fast2Sum) off the critical path, since the kernels need it only late.
    let first = x - n * P1;
    let (second_part, third_part, last_part) = (n * P2, n * P3, n * P3T);
    let second = first - second_part;
    let third = second - third_part;
    let head = third - last_part;
    let error_second = (first - second) - second_part;
    let error_third = (second - third) - third_part;
    let error_head = (third - head) - last_part;
    let tail = (error_head + error_third) + error_second;
    // Kernels on the reduced argument head + tail, |head| ≤ π/4.
    let z = head * head;
    let w = z * z;
    let r = S2 + z * (S3 + z * S4) + z * w * (S5 + z * S6);
    let v = z * head;
    let sine = head - ((z * (0.5 * tail - v * r) - tail) - v * S1);
    let r = z * (C1 + z * (C2 + z * C3)) + w * w * (C4 + z * (C5 + z * C6));
    let half_z = 0.5 * z;
    let one_minus = 1.0 - half_z;
    let cosine = one_minus + (((1.0 - one_minus) - half_z) + (z * r - head * tail));
    // Quadrant q: (sin, cos) = (s, c), (c, −s), (−s, −c), (−c, s) for q = 0, 1, 2, 3.
    let (sine, cosine) = if quadrant & 1 == 0 {
        (sine, cosine)
    } else {
        (cosine, sine)
    };
    let sine_sign = (quadrant & 2) << 62;
    let cosine_sign = ((quadrant + 1) & 2) << 62;
    (
        f64::from_bits(sine.to_bits() ^ sine_sign),
        f64::from_bits(cosine.to_bits() ^ cosine_sign),
    )
}
