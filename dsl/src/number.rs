//! Human-readable formatting of numbers for diagnostics and reports.

/// Formats `value` with `significant_digits` significant digits (at least 2) and no trailing
/// zeros: positional notation from `10^-(digits-2)` to `10^9`, scientific (`2.09e-5`) outside.
pub fn format_significant(value: f64, significant_digits: usize) -> String {
    if value == 0.0 || !value.is_finite() {
        return format!("{value}");
    }
    let digits = significant_digits.max(2);
    let magnitude = value.abs().log10().floor();
    let smallest_positional = -(digits as f64 - 2.0);
    if !(smallest_positional..=9.0).contains(&magnitude) {
        let text = format!("{value:.precision$e}", precision = digits - 1);
        let (mantissa, exponent) = text.split_once('e').unwrap_or((&text, "0"));
        return format!("{}e{exponent}", trim_fraction(mantissa));
    }
    // `magnitude` is within the positional range, so the precision is at most digits + 7.
    let decimals = ((digits - 1) as f64 - magnitude).max(0.0) as usize;
    trim_fraction(&format!("{value:.decimals$}")).to_owned()
}

/// Drops trailing zeros of a fractional part, and the point if nothing is left after it.
fn trim_fraction(text: &str) -> &str {
    if text.contains('.') {
        text.trim_end_matches('0').trim_end_matches('.')
    } else {
        text
    }
}

#[cfg(test)]
mod tests {
    use super::format_significant;

    #[test]
    fn five_and_six_significant_digits() {
        assert_eq!(format_significant(628.3185307, 5), "628.32");
        assert_eq!(format_significant(628.3185307, 6), "628.319");
        assert_eq!(format_significant(0.001, 5), "0.001");
        assert_eq!(format_significant(100.0, 5), "100");
        assert_eq!(format_significant(-2.5, 5), "-2.5");
        assert_eq!(format_significant(1e-9, 5), "1e-9");
        assert_eq!(format_significant(-2.09e-12, 5), "-2.09e-12");
        assert_eq!(format_significant(2.09e-5, 6), "2.09e-5");
        assert_eq!(format_significant(123456.0, 5), "123456");
        assert_eq!(format_significant(f64::INFINITY, 5), "inf");
    }
}
