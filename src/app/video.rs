//! "Record video" and "Export GIF": the level on screen played step by step, each step
//! held a set time, then the last one held once more, the camera turning once around the
//! model over the clip when the turntable is on; which step is on screen when, and the
//! GIF's frames (native, so that the timing is tested without a browser).

/// How long each step is held by default, in milliseconds.
pub const HOLD_MS: f64 = 600.0;

/// The hold times the Share row offers, ms.
pub const HOLDS_MS: [u32; 3] = [300, 600, 1200];

/// The GIF widths the Share row offers, pixels (0: the 3D view's own size).
pub const GIF_WIDTHS: [u32; 4] = [320, 480, 640, 0];

/// A GIF frame's time when the clip moves between steps (a warp or the turntable), ms:
/// 10 frames a second, each delay a whole number of the GIF's hundredths.
pub const GIF_FRAME_MS: f64 = 100.0;

/// A video frame's time when the clip moves between steps, ms: 30 frames a second.
pub const VIDEO_FRAME_MS: f64 = 1000.0 / 30.0;

/// What a clip is made with: the Share row's choices.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "camelCase")]
pub struct Clip {
    /// How long each step is held, ms.
    pub hold_ms: u32,
    /// The camera turns once around the model over the clip.
    pub turntable: bool,
    /// The GIF's width in pixels (0: the 3D view's own size); its height keeps the
    /// view's aspect.
    pub gif_width: u32,
}

impl Default for Clip {
    fn default() -> Clip {
        Clip {
            hold_ms: HOLD_MS as u32,
            turntable: false,
            gif_width: 480,
        }
    }
}

/// One frame of a clip (a GIF or a video): what is on screen and for how long.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ClipFrame {
    /// The step on screen.
    pub step: usize,
    /// The clip's clock at this frame, ms from its start (a warp plays by it).
    pub at_ms: f64,
    /// The turntable's turn at this frame, radians (0 without it).
    pub turn: f32,
    /// How long the frame shows, ms.
    pub show_ms: f64,
    /// How long the frame shows in a GIF, hundredths of a second.
    pub delay_cs: u16,
}

/// A recording's plan: which step is on screen at each moment.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VideoPlan {
    /// Steps of the level.
    pub steps: usize,
    /// Milliseconds a step is held.
    pub hold_ms: f64,
}

impl VideoPlan {
    /// The plan for a level of `steps` steps, each held the default time.
    pub fn new(steps: usize) -> VideoPlan {
        VideoPlan::with_hold(steps, HOLD_MS)
    }

    /// The plan for a level of `steps` steps, each held `hold_ms` (at least 50 ms).
    pub fn with_hold(steps: usize, hold_ms: f64) -> VideoPlan {
        VideoPlan {
            steps: steps.max(1),
            hold_ms: if hold_ms.is_finite() {
                hold_ms.max(50.0)
            } else {
                HOLD_MS
            },
        }
    }

    /// The turntable's turn `elapsed` ms into the clip: once around over its length.
    pub fn turn_at(&self, elapsed: f64) -> f32 {
        (std::f64::consts::TAU * self.progress(elapsed)) as f32
    }

    /// The GIF of this plan: see [`VideoPlan::frames`]; a moving one at 10 frames a
    /// second.
    pub fn gif_frames(&self, moving: bool) -> Vec<ClipFrame> {
        self.frames(moving, GIF_FRAME_MS)
    }

    /// The video of this plan: see [`VideoPlan::frames`]; a moving one at 30 frames a
    /// second.
    pub fn video_frames(&self, moving: bool) -> Vec<ClipFrame> {
        self.frames(moving, VIDEO_FRAME_MS)
    }

    /// The frames of this plan. A still clip (no warp, no turntable) is one frame a step,
    /// shown for the hold (the last for two); a moving one is sampled every `frame_ms`
    /// and its frames show that long (the last until the clip ends).
    pub fn frames(&self, moving: bool, frame_ms: f64) -> Vec<ClipFrame> {
        let cs = |ms: f64| (ms / 10.0).round().clamp(2.0, u16::MAX as f64) as u16;
        if !moving {
            return (0..self.steps)
                .map(|k| {
                    let show = if k + 1 == self.steps {
                        2.0 * self.hold_ms
                    } else {
                        self.hold_ms
                    };
                    ClipFrame {
                        step: k,
                        at_ms: k as f64 * self.hold_ms,
                        turn: 0.0,
                        show_ms: show,
                        delay_cs: cs(show),
                    }
                })
                .collect();
        }
        let n = (self.length_ms() / frame_ms).ceil() as usize;
        (0..n)
            .filter_map(|i| {
                let at = i as f64 * frame_ms;
                let show = frame_ms.min(self.length_ms() - at);
                Some(ClipFrame {
                    step: self.step_at(at)?,
                    at_ms: at,
                    turn: self.turn_at(at),
                    show_ms: show,
                    delay_cs: cs(show),
                })
            })
            .collect()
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

    #[test]
    fn a_still_gif_is_a_frame_a_step_the_last_held_twice() {
        let p = VideoPlan::with_hold(4, 600.0);
        let f = p.gif_frames(false);
        assert_eq!(f.iter().map(|f| f.step).collect::<Vec<_>>(), [0, 1, 2, 3]);
        assert_eq!(
            f.iter().map(|f| f.delay_cs).collect::<Vec<_>>(),
            [60, 60, 60, 120]
        );
        let total: u32 = f.iter().map(|f| f.delay_cs as u32 * 10).sum();
        assert_eq!(
            total as f64,
            p.length_ms(),
            "the GIF lasts as long as the video"
        );
        assert!(f.iter().all(|f| f.turn == 0.0));
    }

    #[test]
    fn a_moving_gif_samples_the_plan_and_turns_once() {
        for (steps, hold) in [(1usize, 300.0), (4, 600.0), (7, 1200.0), (3, 250.0)] {
            let p = VideoPlan::with_hold(steps, hold);
            let f = p.gif_frames(true);
            let total: f64 = f.iter().map(|f| f.delay_cs as f64 * 10.0).sum();
            assert!(
                (total - p.length_ms()).abs() < 10.0,
                "{steps} × {hold}: {total}"
            );
            // Every step shows, in order, each for its hold.
            for k in 0..steps {
                let shown: f64 = f
                    .iter()
                    .filter(|f| f.step == k)
                    .map(|f| f.delay_cs as f64 * 10.0)
                    .sum();
                let want = if k + 1 == steps { 2.0 * hold } else { hold };
                assert!((shown - want).abs() <= GIF_FRAME_MS, "step {k}: {shown} ms");
            }
            assert!(f
                .windows(2)
                .all(|w| w[1].step >= w[0].step && w[1].turn > w[0].turn));
            assert_eq!(f[0].turn, 0.0);
            let last = f.last().expect("frames").turn;
            let lo = std::f64::consts::TAU * (1.0 - GIF_FRAME_MS / p.length_ms()) - 1e-3;
            assert!(
                last < std::f32::consts::TAU && last as f64 >= lo,
                "once around, less a frame: {last}"
            );
        }
        assert_eq!(VideoPlan::with_hold(3, f64::NAN).hold_ms, HOLD_MS);
        assert_eq!(VideoPlan::with_hold(3, 1.0).hold_ms, 50.0);
    }

    #[test]
    fn a_video_lasts_its_plan_at_30_frames_a_second() {
        for (steps, hold) in [(1usize, 300.0), (4, 600.0), (7, 1200.0), (3, 250.0)] {
            let p = VideoPlan::with_hold(steps, hold);
            for moving in [false, true] {
                let f = p.video_frames(moving);
                // Back to back: each frame shows until the next, the last until the end.
                for w in f.windows(2) {
                    assert!((w[0].at_ms + w[0].show_ms - w[1].at_ms).abs() < 1e-9);
                }
                let end = f.last().map(|l| l.at_ms + l.show_ms).expect("frames");
                assert!(
                    (end - p.length_ms()).abs() < 1e-9,
                    "{steps} × {hold}: {end}"
                );
                assert_eq!(f[0].at_ms, 0.0);
                let seen: Vec<usize> = f.iter().map(|f| f.step).collect();
                assert!(seen.windows(2).all(|w| w[1] == w[0] || w[1] == w[0] + 1));
                assert_eq!(seen.last(), Some(&(steps - 1)));
                if moving {
                    assert!(f.iter().all(|f| f.show_ms <= VIDEO_FRAME_MS + 1e-9));
                    assert_eq!(f.len(), (p.length_ms() / VIDEO_FRAME_MS).ceil() as usize);
                } else {
                    assert_eq!(f.len(), steps);
                }
            }
        }
    }
}
