//! Machine-independent number formatting for reports and messages.

/// Format with a fixed number of significant digits, stable across machines,
/// no exponent for 1e-4 <= |x| < 1e7, otherwise "1.23e8"-style; "-0" printed
/// as "0".
///
/// Rounding is done by the standard library's exact decimal conversion (not
/// by the platform's `printf`), so the text is the same everywhere. Trailing
/// zeros are kept because they show how many digits are significant:
/// `sig(130086.0, 3) == "130000"`, `sig(0.180012, 3) == "0.180"`. A `digits`
/// of zero is treated as one. Zero prints as "0", NaN as "NaN" and the
/// infinities as "inf" and "-inf".
pub fn sig(x: f64, digits: usize) -> String {
    if x.is_nan() {
        return "NaN".to_string();
    }
    if x.is_infinite() {
        return if x > 0.0 { "inf" } else { "-inf" }.to_string();
    }
    if x == 0.0 {
        return "0".to_string();
    }
    let digits = digits.max(1);
    let sci = format!("{:.*e}", digits - 1, x.abs());
    let Some((mantissa, exp)) = sci.split_once('e') else {
        return sci;
    };
    let Ok(exp) = exp.parse::<i32>() else {
        return sci;
    };
    let sign = if x < 0.0 { "-" } else { "" };
    // The exponent is taken after rounding so that 9999999.6 with three
    // digits becomes "1.00e7" rather than "10000000".
    if !(-4..7).contains(&exp) {
        return format!("{sign}{mantissa}e{exp}");
    }
    let ds: String = mantissa.chars().filter(char::is_ascii_digit).collect();
    let body = if exp >= 0 {
        let int_len = exp as usize + 1;
        if ds.len() <= int_len {
            format!("{ds}{}", "0".repeat(int_len - ds.len()))
        } else {
            format!("{}.{}", &ds[..int_len], &ds[int_len..])
        }
    } else {
        format!("0.{}{ds}", "0".repeat((-exp - 1) as usize))
    };
    format!("{sign}{body}")
}
