//! What the page can be asked to do. The panels, the keys, a dropped file and the JS API
//! all send an [`AppCommand`]; the app runs them in one place (`web::commands`), in the
//! order they were sent.

use super::state::Command;

/// The display options: what the 3D view shows and how.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Display {
    /// Colour what the selected step changed.
    pub highlight: bool,
    /// Draw every edge.
    pub wireframe: bool,
    /// Draw the brush strokes of the steps shown.
    pub strokes: bool,
    /// Colour strength relative to the level's largest change (false: the step's).
    pub level_rescale: bool,
    /// Matcap shading (false: lit).
    pub matcap: bool,
    /// Show the mesh before the selected step (false: after).
    pub before: bool,
    /// The colour legend is unfolded.
    pub legend: bool,
}

impl Default for Display {
    fn default() -> Display {
        Display {
            highlight: true,
            wireframe: false,
            strokes: true,
            level_rescale: false,
            matcap: false,
            before: false,
            legend: false,
        }
    }
}

/// One display option set to a value, as `threedflow.set({...})` and the settings send it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Setting {
    /// [`Display::before`].
    Before(bool),
    /// [`Display::wireframe`].
    Wireframe(bool),
    /// [`Display::highlight`].
    Highlight(bool),
    /// [`Display::strokes`].
    Strokes(bool),
    /// [`Display::legend`].
    Legend(bool),
    /// [`Display::level_rescale`].
    LevelRescale(bool),
    /// [`Display::matcap`].
    Matcap(bool),
}

impl Display {
    /// This display with `s` applied.
    pub fn with(mut self, s: Setting) -> Display {
        match s {
            Setting::Before(v) => self.before = v,
            Setting::Wireframe(v) => self.wireframe = v,
            Setting::Highlight(v) => self.highlight = v,
            Setting::Strokes(v) => self.strokes = v,
            Setting::Legend(v) => self.legend = v,
            Setting::LevelRescale(v) => self.level_rescale = v,
            Setting::Matcap(v) => self.matcap = v,
        }
        self
    }

    /// The settings that turn `self` into `other`, in a fixed order (what a panel sends
    /// after the visitor changed a checkbox or a radio button).
    pub fn changes_to(&self, other: &Display) -> Vec<Setting> {
        let mut out = Vec::new();
        let mut push = |a: bool, b: bool, s: fn(bool) -> Setting| {
            if a != b {
                out.push(s(b));
            }
        };
        push(self.highlight, other.highlight, Setting::Highlight);
        push(self.wireframe, other.wireframe, Setting::Wireframe);
        push(self.strokes, other.strokes, Setting::Strokes);
        push(
            self.level_rescale,
            other.level_rescale,
            Setting::LevelRescale,
        );
        push(self.matcap, other.matcap, Setting::Matcap);
        push(self.before, other.before, Setting::Before);
        push(self.legend, other.legend, Setting::Legend);
        out
    }
}

/// A camera move, in the units [`crate::render::camera::OrbitCamera`] takes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum CameraMove {
    /// Turn around the target by these angles (radians: yaw, pitch).
    Orbit(f32, f32),
    /// Move the target across the view, in view heights.
    Pan(f32, f32),
    /// Multiply the distance to the target.
    Zoom(f32),
}

impl CameraMove {
    /// Applies the move.
    pub fn apply(self, camera: &mut crate::render::camera::OrbitCamera) {
        match self {
            CameraMove::Orbit(x, y) => camera.orbit(x, y),
            CameraMove::Pan(x, y) => camera.pan(x, y),
            CameraMove::Zoom(f) => camera.zoom(f),
        }
    }
}

/// Something the visitor (or a host page, through the JS API) asked the page to do.
#[derive(Clone, Debug, PartialEq)]
pub enum AppCommand {
    /// Show the file picker (a zip of snapshots, or several snapshot files).
    Open,
    /// Download and open a session (`?url=`, `threedflow.load(url)`).
    LoadUrl(String),
    /// Open the bundled demo session.
    LoadDemo,
    /// Stop the job in progress; the session on screen stays.
    Cancel,
    /// Summarize the session again with the weights in the settings.
    Resummarize,
    /// A weight was committed: re-summarize as soon as the page is not busy.
    WeightsChanged,
    /// Save summary.json.
    ExportSummary,
    /// Save the Blender recorder add-on.
    SaveAddon,
    /// Save the 3D view as a PNG.
    Screenshot,
    /// Fit the model to the view.
    Frame,
    /// Back to the first direction of view, keeping the zoom.
    ResetCamera,
    /// Turn, move or zoom the camera (a drag, a pinch or the wheel on the 3D view).
    Camera(CameraMove),
    /// Enter or leave fullscreen.
    ToggleFullscreen,
    /// Timeline rows, selection and playback.
    View(Command),
    /// Select step `step` (0-based) of the level with `level` steps (`threedflow.select`).
    SelectLevel {
        /// The level (number of steps).
        level: usize,
        /// The step within it.
        step: usize,
    },
    /// Set a display option.
    Set(Setting),
    /// Open or close the folded settings (narrow pages).
    SetSettingsOpen(bool),
    /// Hide the error banner.
    DismissError,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn changes_to_gives_back_the_other_display() {
        // Every combination of two displays: applying the changes turns one into the other.
        let of = |bits: u32| Display {
            highlight: bits & 1 != 0,
            wireframe: bits & 2 != 0,
            strokes: bits & 4 != 0,
            level_rescale: bits & 8 != 0,
            matcap: bits & 16 != 0,
            before: bits & 32 != 0,
            legend: bits & 64 != 0,
        };
        for a in 0..128 {
            for b in [0, 1, 37, 64, 127, a ^ 5] {
                let (da, db) = (of(a), of(b));
                let ch = da.changes_to(&db);
                assert_eq!(ch.len(), (a ^ b).count_ones() as usize);
                assert_eq!(ch.iter().fold(da, |d, s| d.with(*s)), db);
            }
        }
    }
}
