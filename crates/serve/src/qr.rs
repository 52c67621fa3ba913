//! A QR code drawn with Unicode half blocks, to open the LAN URL on a phone.

use qrcode::{Color, QrCode};

use crate::ServeError;

/// Modules of light margin around the symbol, as ISO/IEC 18004 asks.
const QUIET_ZONE: usize = 4;

/// `text` as a QR code, two modules per character cell, one line per two module rows.
///
/// Drawn for a dark terminal: light modules (and the margin) are printed as blocks in
/// the foreground colour, dark modules as spaces, so the code reads dark-on-light
/// like a printed one. Lines end with `\n`.
pub fn qr_code(text: &str) -> Result<String, ServeError> {
    let code = QrCode::new(text.as_bytes())?;
    let width = code.width();
    let colors = code.to_colors();
    let is_light = |x: usize, y: usize| -> bool {
        let inside = QUIET_ZONE..QUIET_ZONE + width;
        if !inside.contains(&x) || !inside.contains(&y) {
            return true;
        }
        colors[(y - QUIET_ZONE) * width + (x - QUIET_ZONE)] == Color::Light
    };
    let size = width + 2 * QUIET_ZONE;
    let mut out = String::with_capacity(size * (size / 2 + 1) * 3);
    for top in (0..size).step_by(2) {
        for x in 0..size {
            let lower_light = top + 1 < size && is_light(x, top + 1);
            out.push(half_block(is_light(x, top), lower_light));
        }
        out.push('\n');
    }
    Ok(out)
}

/// The character whose filled halves are the light modules.
fn half_block(upper_light: bool, lower_light: bool) -> char {
    match (upper_light, lower_light) {
        (true, true) => '█',
        (true, false) => '▀',
        (false, true) => '▄',
        (false, false) => ' ',
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Reads the drawing back into module rows: `true` where a module is light.
    fn read_back(drawing: &str) -> Vec<Vec<bool>> {
        let mut rows = Vec::new();
        for line in drawing.lines() {
            let (upper, lower): (Vec<bool>, Vec<bool>) = line
                .chars()
                .map(|c| match c {
                    '█' => (true, true),
                    '▀' => (true, false),
                    '▄' => (false, true),
                    ' ' => (false, false),
                    other => panic!("unexpected {other:?}"),
                })
                .unzip();
            rows.push(upper);
            rows.push(lower);
        }
        rows
    }

    #[test]
    fn drawing_matches_the_modules_with_a_light_margin() {
        let text = "http://192.168.1.23:8080/";
        let code = QrCode::new(text).unwrap();
        let width = code.width();
        let size = width + 2 * QUIET_ZONE;
        let rows = read_back(&qr_code(text).unwrap());
        // An odd size leaves the last line's lower half empty (not light).
        assert_eq!(rows.len(), size + size % 2);
        let colors = code.to_colors();
        for (y, row) in rows.iter().take(size).enumerate() {
            assert_eq!(row.len(), size);
            for (x, &light) in row.iter().enumerate() {
                let module = x.checked_sub(QUIET_ZONE).zip(y.checked_sub(QUIET_ZONE));
                let expected = match module {
                    Some((mx, my)) if mx < width && my < width => {
                        colors[my * width + mx] == Color::Light
                    }
                    _ => true,
                };
                assert_eq!(light, expected, "module ({x}, {y})");
            }
        }
    }

    #[test]
    fn overlong_text_is_an_error() {
        let text = "x".repeat(8000);
        assert!(matches!(qr_code(&text), Err(ServeError::QrCode(_))));
    }
}
