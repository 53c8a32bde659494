/// Sines and cosines of every element of `x` (rad), in one pass, in `core` only.
///
/// `sin_cos_each(x).0[i]` and `.1[i]` are the sine and cosine of `x[i]`. The body is one
/// branch-free loop over the elements (selections and signs are bit operations), which LLVM
/// vectorises across angles for an even `N` (two per SSE2 instruction); for an odd `N` it
/// evaluates one angle at a time, so the generated code calls it with an even number of
/// angles (an odd call gets one more, `0.0`, whose results are discarded).
///
/// Accuracy: within one unit in the last place of `f64::sin_cos` for `|x| ≤ 1608` rad
/// (2¹⁰ quarter turns, 256 turns: every revolute joint's range with room for winding). Range
/// reduction `x = n·π/2 + r` subtracts `n·π/2` in two parts of 43 bits (every product
/// `n·part` is exact there) and a rounded third, and keeps the rounding error of each
/// subtraction, so `r` is known as a head and a tail to about 2⁻¹³⁰ absolute, far below the
/// 2⁻¹¹³ that one ulp needs at the double nearest a multiple of π/2 in that range
/// (45.553093477052 rad, 2⁻⁶⁰·⁵ from 29·π/2); the fdlibm minimax kernels (the ones of musl's
/// `__sin` and `__cos`) then evaluate sine and cosine on `|r| ≤ π/4`. Beyond 1608 rad the
/// parts' products round and the error grows like `|x|·2⁻⁵²` (the spacing of the input
/// itself); beyond 2⁵⁰ rad, and for infinities and not-a-number, both results are
/// not-a-number. No panic, no table.
///
/// Always inlined: called out of line, the caller stores the angles one by one into an array
/// the routine reads two at a time, and a 16-byte load of two 8-byte stores (the padded pair)
/// cannot be forwarded from the store buffer, a stall on every call.
#[inline(always)]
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
    // π/2 = P1 + P2 + P3, the first two of 43 significant bits each (the third rounded).
    const P1: f64 = 1.5707963267948344;
    const P2: f64 = 6.223372171896261e-14;
    const P3: f64 = 3.5215598651832e-27;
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
    // Beyond the limit the top bit of `LIMIT_BITS − |x|` is set: the results then get a quiet
    // not-a-number pattern ORed in at the end (bit operations, no branch, and off the
    // critical path, which starts at x·2/π).
    let beyond = LIMIT_BITS.wrapping_sub(x.to_bits() & 0x7fff_ffff_ffff_ffff) >> 63;
    let not_a_number = beyond * 0x7ff8_0000_0000_0000;
    let shifted = x * ::core::f64::consts::FRAC_2_PI + ROUNDING;
    let n = shifted - ROUNDING;
    // The low bits of `shifted` hold n in two's complement: n mod 4 is the quadrant.
    let quadrant = shifted.to_bits() & 3;
    // x − n·π/2 = head + tail. Both products n·P1 and n·P2 are exact (|n| ≤ 2¹⁰), n·P3 rounds
    // far below the result's last place, and the first difference is exact (Sterbenz);
    // `head` subtracts the rest in sequence, and `tail` collects the exact rounding error of
    // each of those subtractions (Fast2Sum) off the critical path, since the kernels need it
    // only late.
    let first = x - n * P1;
    let (second_part, last_part) = (n * P2, n * P3);
    let second = first - second_part;
    let head = second - last_part;
    let error_second = (first - second) - second_part;
    let error_head = (second - head) - last_part;
    let tail = error_head + error_second;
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
    // Quadrant q: (sin, cos) = (s, c), (c, −s), (−s, −c), (−c, s) for q = 0, 1, 2, 3. The
    // swap for odd q and the signs are bit operations on all of s and c: an `if` here became
    // a conditional jump in the scalar loop (an odd number of angles), mispredicted for half
    // of random angles.
    let (sine, cosine) = (sine.to_bits(), cosine.to_bits());
    let swap = (quadrant & 1).wrapping_neg() & (sine ^ cosine);
    let sine_sign = (quadrant & 2) << 62;
    let cosine_sign = ((quadrant + 1) & 2) << 62;
    (
        f64::from_bits((sine ^ swap ^ sine_sign) | not_a_number),
        f64::from_bits((cosine ^ swap ^ cosine_sign) | not_a_number),
    )
}
