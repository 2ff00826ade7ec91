//! The caption strip under the arena: the time and the deliveries of the
//! frame on the left ("t = 60.0 s · 18/54 delivered"), a scale bar on the
//! right, laid out once for the SVG and the raster to draw.

/// Height of the strip, pixels.
pub(super) const CAPTION_ROW: f64 = 22.0;
/// The scale bar's longest share of the image's width.
const BAR_SHARE: f64 = 0.2;

/// The caption's pieces, in pixels: the text (left, vertical middle), the
/// bar (from `bar.0` to `bar.1` at height `bar.2`) and its label, which
/// ends at `label.0`.
pub(super) struct CaptionLayout {
    pub text: (f64, f64, String),
    pub bar: (f64, f64, f64),
    pub label: (f64, f64, String),
}

/// The scale bar's length in metres for `k` pixels per metre in an image
/// `width` pixels wide, and its label: the longest 1, 2 or 5 x 10^n metres
/// within a fifth of the width.
pub fn scale_bar(k: f64, width: u32) -> (f64, String) {
    let most = width as f64 * BAR_SHARE / k;
    if !(most.is_finite() && most > 0.0) {
        return (0.0, String::new());
    }
    let mut e = most.log10().floor() as i32;
    // log10 may land one power off at an exact power of ten.
    if 10f64.powi(e) > most {
        e -= 1;
    }
    let unit = 10f64.powi(e);
    let mantissa = [5.0, 2.0, 1.0]
        .into_iter()
        .find(|m| m * unit <= most * (1.0 + 1e-12))
        .unwrap_or(1.0);
    let metres = mantissa * unit;
    let label = if e >= 0 {
        format!("{metres:.0} m")
    } else {
        format!("{metres:.*} m", (-e) as usize)
    };
    (metres, label)
}

/// Lays the caption out in the strip below `top`: `text` on the left, the
/// scale bar for `k` pixels per metre on the right, for text `char_w`
/// pixels a character.
pub(super) fn caption_layout(text: &str, k: f64, width: u32, top: f64, char_w: f64) -> CaptionLayout {
    let y = top + CAPTION_ROW * 0.5;
    let right = width as f64 - 10.0;
    let (metres, label) = scale_bar(k, width);
    let x0 = right - metres * k;
    CaptionLayout {
        text: (8.0, y, text.to_string()),
        bar: (x0, right, y),
        label: (x0 - 6.0 - label.len() as f64 * char_w, y, label),
    }
}

#[cfg(test)]
mod tests {
    use super::scale_bar;

    #[test]
    fn the_bar_is_a_round_length_within_a_fifth_of_the_width() {
        // 800 px over a 30 m arena: about 25 px/m, a fifth is 6.1 m -> 5 m.
        assert_eq!(scale_bar(784.0 / 31.0, 800), (5.0, "5 m".to_string()));
        assert_eq!(scale_bar(10.0, 800).1, "10 m"); // 16 m fits 10
        assert_eq!(scale_bar(8.0, 800).1, "20 m"); // exactly 20
        assert_eq!(scale_bar(1000.0, 800).1, "0.1 m"); // 0.16 m
        assert_eq!(scale_bar(400.0, 800).1, "0.2 m");
        assert_eq!(scale_bar(0.01, 800).1, "10000 m");
        for k in [0.013, 0.7, 3.3, 25.3, 77.0, 5000.0] {
            for w in [64, 480, 800, 1600] {
                let (m, _) = scale_bar(k, w);
                let px = m * k;
                // No longer than a fifth, and longer than a fifth of it.
                assert!(
                    px <= w as f64 * 0.2 + 1e-9 && px > w as f64 * 0.2 / 2.5 - 1e-9,
                    "{k} {w}: {m}"
                );
            }
        }
        assert_eq!(scale_bar(f64::INFINITY, 800).0, 0.0);
    }
}
