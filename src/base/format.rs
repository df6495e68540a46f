//! Numbers as a person reads them: their significant digits, not float noise.

/// `x` to four significant digits, without float noise or trailing zeros: fixed-point from
/// 1e-3 to 1e5 (`1.468`, `0.01235`, `12346`, `0.05`), else scientific (`1.235e-5`); "0" for
/// zero and "-" for a value that is not finite.
pub fn sig(x: f64) -> String {
    if !x.is_finite() {
        return "-".into();
    }
    if x == 0.0 {
        return "0".into();
    }
    let magnitude = x.abs().log10().floor();
    if (-3.0..5.0).contains(&magnitude) {
        let decimals = (3.0 - magnitude).max(0.0) as usize;
        let s = format!("{x:.decimals$}");
        let s = if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        };
        // "-0" and the like round to zero.
        if s.trim_start_matches('-') == "0" {
            "0".into()
        } else {
            s
        }
    } else {
        let s = format!("{x:.3e}");
        match s.split_once('e') {
            Some((m, e)) if m.contains('.') => {
                format!("{}e{e}", m.trim_end_matches('0').trim_end_matches('.'))
            }
            _ => s,
        }
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn significant_digits() {
        for (x, s) in [
            (1.467741935483871, "1.468"),
            (0.012345, "0.01235"),
            (12345.6, "12346"),
            (-0.0004, "-4e-4"),
            (-0.004, "-0.004"),
            (0.05000000000000001, "0.05"),
            (2.0000000000000004, "2"),
            (-0.00001, "-1e-5"),
            (1.2345e-5, "1.234e-5"),
            (2.5e7, "2.5e7"),
            (0.0, "0"),
            (f64::NAN, "-"),
        ] {
            assert_eq!(super::sig(x), s, "{x}");
        }
    }
}
