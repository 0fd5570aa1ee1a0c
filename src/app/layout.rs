//! Where things go on the page, as plain numbers (CSS pixels), tested natively: whether
//! the settings fold away, how big touch targets are, how tall the timeline and its rows
//! are, and how far the rows scroll so that the coarse rows stay in sight.

/// Below this page width the settings panel does not fit beside the view: it folds
/// away behind a button and opens over the view.
pub const NARROW_BELOW: f32 = 760.0;
/// Width of the settings panel beside the view.
pub const SIDE_PANEL_W: f32 = 250.0;
/// Smallest touch target on a narrow (phone) page.
pub const TOUCH_TARGET: f32 = 40.0;

/// The page's arrangement for a page size.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PageLayout {
    /// The settings panel sits beside the view (else it folds behind a button).
    pub side_panel: bool,
    /// Least height (and width) of buttons and other controls.
    pub target: f32,
    /// Default height of the timeline panel.
    pub timeline_h: f32,
    /// Least height of the timeline panel.
    pub timeline_min_h: f32,
}

impl PageLayout {
    /// The layout for a page of `w` × `h` CSS pixels; `embed` shows the view and the
    /// timeline only.
    pub fn for_size(w: f32, h: f32, embed: bool) -> PageLayout {
        let narrow = w < NARROW_BELOW;
        let target = if narrow { TOUCH_TARGET } else { 20.0 };
        // The timeline takes at most ~40 % of a phone, 30 % of a desktop, 25 % of an
        // embed, and never less than its controls and a few rows.
        let share = if embed {
            0.25
        } else if narrow {
            0.4
        } else {
            0.3
        };
        let min_h = if narrow { 2.0 * target + 90.0 } else { 120.0 };
        let timeline_h = (h * share).clamp(min_h.min(h * 0.6), 320.0);
        PageLayout {
            side_panel: !narrow && !embed,
            target,
            timeline_h,
            timeline_min_h: min_h.min(timeline_h),
        }
    }
}

/// How the timeline's rows are drawn in a scroll area of height `avail`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RowsLayout {
    /// Height of one row.
    pub row_h: f32,
    /// Vertical scroll offset that keeps the selected row in sight, or None to leave
    /// the scroll where the visitor put it.
    pub scroll_to: Option<f32>,
}

/// Rows as tall as fit (between 6 and 14 px) so that all of them show when they can;
/// when they cannot, the scroll offset shows the selected row with as many of the
/// coarse rows above it as fit (row 0, the whole session in one step, stays in sight
/// whenever the selected row allows it). `scroll` is true when the selection moved to
/// another row (only then is the visitor's scroll overridden).
pub fn rows_layout(
    rows: usize,
    avail: f32,
    spacing: f32,
    selected: usize,
    scroll: bool,
) -> RowsLayout {
    let rows = rows.max(1);
    let fit = (avail / rows as f32 - spacing).floor();
    let row_h = fit.clamp(6.0, 14.0);
    let pitch = row_h + spacing;
    let total = rows as f32 * pitch;
    let scroll_to = if !scroll || total <= avail {
        scroll.then_some(0.0)
    } else {
        // The least offset at which the selected row's bottom is in sight.
        let bottom = (selected.min(rows - 1) + 1) as f32 * pitch;
        Some((bottom - avail).max(0.0))
    };
    RowsLayout { row_h, scroll_to }
}

/// Which step of a row a click selects: the step whose run of the finest order holds
/// position `at` (0 ≤ at < n), given the runs `[lo, hi)` of the row's steps in order.
pub fn step_at(runs: &[(u32, u32)], at: u32) -> Option<usize> {
    runs.iter().position(|&(lo, hi)| lo <= at && at < hi)
}

/// The finest-order position under horizontal fraction `frac` (0 at the row's left edge,
/// 1 at its right) of a row drawn over `n` positions.
pub fn position_at(frac: f32, n: usize) -> u32 {
    let n = n.max(1) as f32;
    (frac * n).floor().clamp(0.0, n - 1.0) as u32
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn phone_folds_the_settings_and_enlarges_targets() {
        let phone = PageLayout::for_size(390.0, 844.0, false);
        assert!(!phone.side_panel);
        assert!(phone.target >= 40.0);
        assert!(phone.timeline_h <= 0.45 * 844.0 && phone.timeline_h >= phone.timeline_min_h);
        let desk = PageLayout::for_size(1440.0, 900.0, false);
        assert!(desk.side_panel);
        assert!(desk.timeline_h <= 0.35 * 900.0);
        let embed = PageLayout::for_size(800.0, 500.0, true);
        assert!(!embed.side_panel);
        assert!(embed.timeline_h <= 0.3 * 500.0, "{embed:?}");
    }

    #[test]
    fn rows_fit_when_they_can_and_keep_the_top_in_sight() {
        // 25 rows in 200 px: all fit, no scrolling.
        let l = rows_layout(25, 200.0, 2.0, 8, true);
        assert!(25.0 * (l.row_h + 2.0) <= 200.0);
        assert_eq!(l.scroll_to, Some(0.0));
        // 60 rows cannot fit at 6 px: the selected row 8 is in sight without scrolling.
        let l = rows_layout(60, 120.0, 2.0, 8, true);
        assert_eq!(l.row_h, 6.0);
        assert_eq!(l.scroll_to, Some(0.0), "row 8 ends at 72 px, inside 120");
        // Row 40 is not: scrolled just enough to show it at the bottom.
        let l = rows_layout(60, 120.0, 2.0, 40, true);
        let off = l.scroll_to.expect("scrolls");
        assert!(off > 0.0 && 41.0 * 8.0 - off <= 120.0 + 1e-3 && 41.0 * 8.0 - off >= 112.0);
        // Without a change of row the visitor's scroll is kept.
        assert_eq!(rows_layout(60, 120.0, 2.0, 40, false).scroll_to, None);
    }

    #[test]
    fn hit_testing_picks_the_step_under_the_pointer() {
        // A row of three steps over 10 positions.
        let runs = [(0, 1), (1, 6), (6, 10)];
        let n = 10;
        let cases = [
            (0.0, 0),
            (0.05, 0),
            (0.1, 1),
            (0.55, 1),
            (0.6, 2),
            (0.999, 2),
            (1.0, 2),
        ];
        for (frac, step) in cases {
            assert_eq!(
                step_at(&runs, position_at(frac, n)),
                Some(step),
                "at {frac}"
            );
        }
        assert_eq!(position_at(-1.0, n), 0);
        assert_eq!(step_at(&runs, 10), None);
    }
}
