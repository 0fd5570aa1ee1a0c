//! The selected step played as a warp: from the mesh before it to the mesh after it over
//! a set time, instead of a jump (the interpolation of the paper's viewer). The GPU moves
//! the vertices (`vs_warp`); this holds when the warp started and how far it has played.

use super::command::Display;

/// A warp in progress, or none.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Warp {
    /// When it started and how long it lasts (ms).
    playing: Option<(f64, f64)>,
}

/// How long the warp of a newly selected step lasts (ms): the setting's time, during
/// playback at most 90 % of a step's time, so that each step ends before the next starts.
pub fn duration_ms(display: &Display, playing: bool, steps_per_second: f64) -> f64 {
    let set = display.warp_ms as f64;
    if playing && steps_per_second > 0.0 {
        set.min(900.0 / steps_per_second)
    } else {
        set
    }
}

impl Warp {
    /// Starts a warp at `now` (ms) lasting `ms`.
    pub fn start(&mut self, now: f64, ms: f64) {
        self.playing = (ms > 0.0).then_some((now, ms));
    }

    /// Ends it: the mesh after the step is shown.
    pub fn stop(&mut self) {
        self.playing = None;
    }

    /// How far it has played at `now`: 0 at its start, 1 at its end and when none plays.
    pub fn progress(&self, now: f64) -> f32 {
        match self.playing {
            Some((t0, ms)) => ((now - t0) / ms).clamp(0.0, 1.0) as f32,
            None => 1.0,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_warp_plays_from_zero_to_one_over_its_time() {
        let mut w = Warp::default();
        assert_eq!(w.progress(5.0), 1.0, "none plays: the mesh after");
        w.start(1000.0, 500.0);
        assert_eq!(w.progress(1000.0), 0.0);
        assert_eq!(w.progress(1250.0), 0.5);
        assert!(w.progress(1499.0) < 1.0);
        assert_eq!(w.progress(1500.0), 1.0);
        assert_eq!(w.progress(1600.0), 1.0);
        w.start(2000.0, 500.0);
        w.stop();
        assert_eq!(w.progress(2100.0), 1.0);
    }

    #[test]
    fn during_playback_a_warp_ends_before_the_next_step() {
        let d = Display {
            warp_ms: 2000,
            ..Display::default()
        };
        assert_eq!(duration_ms(&d, false, 4.0), 2000.0);
        assert_eq!(duration_ms(&d, true, 4.0), 225.0);
        assert_eq!(duration_ms(&d, true, 0.25), 2000.0);
    }
}
