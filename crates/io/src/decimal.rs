//! Decimal numbers as text formats write them (`-0.0378297`, `1.5e-3`), read to the same
//! f64 that `str::parse::<f64>` gives, quicker for the short ones that fill OBJ files.
//!
//! Clinger's fast path (1990): a decimal whose digits make an integer m < 2⁵³, times
//! 10^e for |e| ≤ 22, has both m and 10^|e| exact as f64s, so one IEEE
//! multiplication or division rounds m·10^e correctly — to the f64 nearest the decimal,
//! which is what std's correctly rounded parser returns. Anything else (more digits, a
//! larger exponent, `inf`, `nan`, malformed text) goes to std, which takes this path
//! too but only after a general scan.

use std::num::ParseFloatError;

/// The powers of ten that are exact f64s (10²² = 2²² · 5²² is the last: 5²³ > 2⁵³).
const POWERS: [f64; 23] = [
    1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16,
    1e17, 1e18, 1e19, 1e20, 1e21, 1e22,
];

/// Largest integer below which every integer is an exact f64.
const EXACT_INTEGERS: u64 = 1 << 53;

/// Most digits whose value cannot overflow u64.
const MAX_DIGITS: usize = 19;

/// `token.parse::<f64>()`, bit for bit.
pub(crate) fn parse_f64(token: &str) -> Result<f64, ParseFloatError> {
    match fast_path(token.as_bytes()) {
        Some(value) => Ok(value),
        None => token.parse(),
    }
}

/// `[+-]digits[.digits][(e|E)[+-]digits]` with a digit before or after the point, at
/// most [`MAX_DIGITS`] of them with a value below 2⁵³, and a net exponent within ±22;
/// `None` for anything else.
fn fast_path(bytes: &[u8]) -> Option<f64> {
    let (negative, bytes) = match bytes {
        [b'-', rest @ ..] => (true, rest),
        [b'+', rest @ ..] => (false, rest),
        _ => (false, bytes),
    };
    let (mut mantissa, integer) = digits(bytes, 0);
    let mut at = integer;
    let mut fraction = 0;
    if bytes.get(at) == Some(&b'.') {
        (mantissa, fraction) = digits(&bytes[at + 1..], mantissa);
        at += 1 + fraction;
    }
    if integer + fraction == 0 || integer + fraction > MAX_DIGITS || mantissa >= EXACT_INTEGERS {
        return None;
    }
    // At most MAX_DIGITS digits after the point: the cast cannot wrap.
    let mut exponent = -(fraction as i64);
    if let Some(b'e' | b'E') = bytes.get(at) {
        let (negative_exponent, start) = match bytes.get(at + 1) {
            Some(b'-') => (true, at + 2),
            Some(b'+') => (false, at + 2),
            _ => (false, at + 1),
        };
        let (written, count) = digits(bytes.get(start..)?, 0);
        // Past four digits the exponent is beyond the fast range (or even wrapped).
        if count == 0 || count > 4 {
            return None;
        }
        exponent += if negative_exponent {
            -(written as i64)
        } else {
            written as i64
        };
        at = start + count;
    }
    if at != bytes.len() || exponent.unsigned_abs() as usize >= POWERS.len() {
        return None;
    }
    let power = POWERS[exponent.unsigned_abs() as usize];
    let magnitude = if exponent < 0 {
        mantissa as f64 / power
    } else {
        mantissa as f64 * power
    };
    Some(if negative { -magnitude } else { magnitude })
}

/// The digits at the start of `bytes` appended to `value`, and how many there were
/// (the value wraps past [`MAX_DIGITS`] in all, which callers refuse).
fn digits(bytes: &[u8], mut value: u64) -> (u64, usize) {
    let mut count = 0;
    while let Some(&byte) = bytes.get(count) {
        let digit = byte.wrapping_sub(b'0');
        if digit > 9 {
            break;
        }
        value = value.wrapping_mul(10).wrapping_add(u64::from(digit));
        count += 1;
    }
    (value, count)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn same_as_std(token: &str) {
        let ours = parse_f64(token).map(f64::to_bits).ok();
        let std = token.parse::<f64>().map(f64::to_bits).ok();
        assert_eq!(ours, std, "{token:?}");
    }

    #[test]
    fn written_forms_read_as_std_reads_them() {
        for token in [
            "0",
            "-0",
            "+0",
            "0.0",
            "-0.0",
            "1",
            "-1",
            "1.",
            ".5",
            "-.5",
            "+.5",
            "1.5e3",
            "1.5E3",
            "1.5e+3",
            "1.5e-3",
            "-0.0378297",
            "0.1",
            "0.2",
            "0.3",
            "123456789012345",
            "1234567890123456",
            "0.000000000000000000001",
            "00000000000000000001.5",
            "999999999999999e22",
            "999999999999999e23",
            "1e22",
            "1e23",
            "1e-22",
            "1e-23",
            "4.9406564584124654e-324",
            "1.7976931348623157e308",
            "1e0000",
            "1e00001",
            "5e-1",
            "0e999",
            "",
            "-",
            "+",
            ".",
            "e5",
            "1e",
            "1e+",
            "1.2.3",
            "1..2",
            "1e5.0",
            "0x10",
            "inf",
            "-inf",
            "infinity",
            "nan",
            "NaN",
            "1_000",
            " 1",
            "1 ",
            "١",
            "1e-0",
            "1.e5",
            ".e5",
            "-.e1",
            "+-1",
            "--1",
            "1e+-5",
            "1e5e5",
            "1E-22",
            "-9007199254740991",
            "9007199254740993",
        ] {
            same_as_std(token);
        }
    }

    #[test]
    fn every_short_decimal_reads_as_std_reads_it() {
        // A deterministic walk over mantissas of up to 16 digits, points anywhere and
        // exponents around the fast range's edges: halfway cases and all.
        let mut state = 0x9E37_79B9_7F4A_7C15u64;
        let mut next = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            state
        };
        for _ in 0..200_000 {
            let digits = 1 + next() % 16;
            let mut text: String = (0..digits)
                .map(|_| char::from(b'0' + (next() % 10) as u8))
                .collect();
            let point = next() % (digits + 2);
            if point <= digits {
                text.insert(point as usize, '.');
            }
            if next() % 2 == 0 {
                let exponent = (next() % 61) as i64 - 30;
                text.push_str(&format!("e{exponent}"));
            }
            if next() % 3 == 0 {
                text.insert(0, '-');
            }
            same_as_std(&text);
        }
    }
}
