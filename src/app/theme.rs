//! The page's colours as plain RGB, with their WCAG contrast checked natively: every
//! text colour against every background it is drawn on reaches 4.5 : 1 (AA).

/// An sRGB colour.
pub type Rgb = [u8; 3];

/// The page's background: the canvas is cleared to it each frame, and the 3D view and
/// the panels are drawn over it without a fill of their own (where the browser draws on
/// the CPU, a fill the size of a 1200 × 800 page costs about a quarter of a second a frame).
pub const VIEW_BG: Rgb = [28, 30, 36];
/// Body text.
pub const TEXT: Rgb = [215, 215, 215];
/// Secondary text (hints, small labels).
pub const WEAK_TEXT: Rgb = [170, 170, 170];
/// The accent: the selected step and what it covers.
pub const ACCENT: Rgb = [255, 196, 40];
/// Text drawn on the accent.
pub const ON_ACCENT: Rgb = [20, 20, 20];
/// Error banner background and text.
pub const ERROR_BG: Rgb = [90, 20, 20];
/// Error text.
pub const ERROR_TEXT: Rgb = [255, 210, 210];
/// Buttons and fields at rest, and their text.
pub const BUTTON_BG: Rgb = [60, 60, 60];
/// Text on buttons at rest.
pub const BUTTON_TEXT: Rgb = [225, 225, 225];
/// Buttons under the pointer.
pub const BUTTON_HOVER_BG: Rgb = [75, 75, 75];
/// Smallest text size on the page, CSS pixels.
pub const MIN_TEXT_PX: f32 = 12.0;

/// Relative luminance (WCAG 2).
pub fn luminance(c: Rgb) -> f64 {
    let lin = |v: u8| {
        let s = v as f64 / 255.0;
        if s <= 0.04045 {
            s / 12.92
        } else {
            ((s + 0.055) / 1.055).powf(2.4)
        }
    };
    0.2126 * lin(c[0]) + 0.7152 * lin(c[1]) + 0.0722 * lin(c[2])
}

/// Contrast ratio of two colours, 1 to 21.
pub fn contrast(a: Rgb, b: Rgb) -> f64 {
    let (la, lb) = (luminance(a), luminance(b));
    (la.max(lb) + 0.05) / (la.min(lb) + 0.05)
}

/// Every (text, background) pair the page draws.
pub const TEXT_ON: [(Rgb, Rgb); 7] = [
    (BUTTON_TEXT, BUTTON_BG),
    (BUTTON_TEXT, BUTTON_HOVER_BG),
    (TEXT, VIEW_BG),
    (WEAK_TEXT, VIEW_BG),
    (ON_ACCENT, ACCENT),
    (ERROR_TEXT, ERROR_BG),
    (ACCENT, VIEW_BG),
];

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_text_reaches_wcag_aa() {
        assert!((contrast([0, 0, 0], [255, 255, 255]) - 21.0).abs() < 1e-9);
        for (fg, bg) in TEXT_ON {
            let c = contrast(fg, bg);
            assert!(c >= 4.5, "{fg:?} on {bg:?}: {c:.2} : 1");
        }
        // The old strip label, light grey on gold, fails (kept as a check of the check).
        assert!(contrast([200, 200, 200], ACCENT) < 1.5);
    }
}
