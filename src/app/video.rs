//! "Record video": the level on screen played step by step, each step held a set time,
//! then the last one held once more; what the page records while it plays (native, so
//! that the timing is tested without a browser).

/// How long each step is held, in milliseconds.
pub const HOLD_MS: f64 = 600.0;

/// A recording's plan: which step is on screen at each moment.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VideoPlan {
    /// Steps of the level.
    pub steps: usize,
    /// Milliseconds a step is held.
    pub hold_ms: f64,
}

impl VideoPlan {
    /// The plan for a level of `steps` steps.
    pub fn new(steps: usize) -> VideoPlan {
        VideoPlan {
            steps: steps.max(1),
            hold_ms: HOLD_MS,
        }
    }

    /// The whole video's length, ms: every step held, and the last once more.
    pub fn length_ms(&self) -> f64 {
        (self.steps + 1) as f64 * self.hold_ms
    }

    /// The step on screen `elapsed` ms into the recording, or `None` once it is over.
    pub fn step_at(&self, elapsed: f64) -> Option<usize> {
        if elapsed.is_nan() || elapsed < 0.0 || elapsed >= self.length_ms() {
            return None;
        }
        Some(((elapsed / self.hold_ms) as usize).min(self.steps - 1))
    }

    /// How far the recording is, 0..1.
    pub fn progress(&self, elapsed: f64) -> f64 {
        (elapsed / self.length_ms()).clamp(0.0, 1.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_step_is_held_and_the_last_twice() {
        let p = VideoPlan::new(3);
        let at = |ms: f64| p.step_at(ms);
        assert_eq!(at(0.0), Some(0));
        assert_eq!(at(599.0), Some(0));
        assert_eq!(at(600.0), Some(1));
        assert_eq!(at(1300.0), Some(2));
        assert_eq!(at(2399.0), Some(2), "the last step, held once more");
        assert_eq!(at(2400.0), None);
        assert_eq!(at(f64::NAN), None);
        assert_eq!(p.length_ms(), 2400.0);
        assert_eq!(p.progress(1200.0), 0.5);
        // Each step shows for at least a hold, in order.
        let mut last = 0;
        for ms in (0..2400).step_by(7) {
            let s = at(ms as f64).expect("within");
            assert!(s == last || s == last + 1);
            last = s;
        }
        assert_eq!(VideoPlan::new(0).steps, 1);
    }
}
