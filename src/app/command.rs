//! What the page can be asked to do. The panels, the keys, a dropped file and the JS API
//! all send an [`AppCommand`]; the app runs them in one place (`web::commands`), in the
//! order they were sent.

use super::state::Command;
pub use crate::render::step_mesh::{Highlight, Show};

/// What a step's colours are relative to.
#[derive(
    Clone, Copy, Debug, Default, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize,
)]
pub enum Rescale {
    /// The step's own largest change.
    #[default]
    Step,
    /// The largest change of any step of the level on screen.
    Level,
    /// The largest change of any single edit of the session.
    Session,
}

impl Rescale {
    /// Every choice, in the order the settings list them.
    pub const ALL: [Rescale; 3] = [Rescale::Step, Rescale::Level, Rescale::Session];

    /// The name `threedflow.set` and `status()` use.
    pub fn name(self) -> &'static str {
        match self {
            Rescale::Step => "local",
            Rescale::Level => "level",
            Rescale::Session => "session",
        }
    }

    /// The choice named `name`.
    pub fn from_name(name: &str) -> Option<Rescale> {
        Rescale::ALL.into_iter().find(|r| r.name() == name)
    }

    /// What the settings call it.
    pub fn label(self) -> &'static str {
        match self {
            Rescale::Step => "this step",
            Rescale::Level => "this level",
            Rescale::Session => "whole session",
        }
    }
}

/// The display options: what the 3D view shows and how (they travel to the worker,
/// which draws a step where the page does not hold the session).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Display {
    /// How what the selected step changed is coloured.
    pub highlight: Highlight,
    /// Draw every edge.
    pub wireframe: bool,
    /// Draw the brush strokes of the steps shown.
    pub strokes: bool,
    /// The share of the shown step's strokes drawn, in percent (100: all): those of the
    /// edits that change the mesh most (the paper's annotation filter).
    pub strokes_kept: u8,
    /// What the colour strength is relative to.
    pub rescale: Rescale,
    /// Matcap shading (false: lit).
    pub matcap: bool,
    /// The mesh before the selected step, after it, or its change alone.
    pub show: Show,
    /// The colour legend is unfolded.
    pub legend: bool,
    /// Centre the camera on each step's edit as the selection changes.
    pub follow: bool,
    /// A second, mirrored view beside the main one: the back of the model (Fig. 9).
    pub mirror: bool,
    /// A newly selected step plays as a warp from before to after instead of jumping.
    pub interpolate: bool,
    /// How long that warp takes, in milliseconds (during playback at most a step's time).
    pub warp_ms: u16,
    /// The camera takes the artist's own view of each step (the sidecars' `view`).
    pub artist_view: bool,
    /// Beside the summary, the same number of steps cut uniformly from the recording
    /// (Fig. 8); the mirrored view waits while it is on.
    pub compare: bool,
}

impl Default for Display {
    fn default() -> Display {
        Display {
            highlight: Highlight::Gold,
            wireframe: false,
            strokes: true,
            strokes_kept: 100,
            rescale: Rescale::Step,
            matcap: false,
            show: Show::After,
            legend: false,
            follow: false,
            mirror: false,
            interpolate: false,
            warp_ms: 700,
            compare: false,
            artist_view: false,
        }
    }
}

/// One display option set to a value, as `threedflow.set({...})` and the settings send it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Setting {
    /// [`Display::show`].
    Show(Show),
    /// [`Display::wireframe`].
    Wireframe(bool),
    /// [`Display::highlight`].
    Highlight(Highlight),
    /// [`Display::strokes`].
    Strokes(bool),
    /// [`Display::legend`].
    Legend(bool),
    /// [`Display::strokes_kept`].
    StrokesKept(u8),
    /// [`Display::follow`].
    Follow(bool),
    /// [`Display::mirror`].
    Mirror(bool),
    /// [`Display::rescale`].
    Rescale(Rescale),
    /// [`Display::interpolate`].
    Interpolate(bool),
    /// [`Display::warp_ms`].
    WarpMs(u16),
    /// [`Display::compare`].
    Compare(bool),
    /// [`Display::artist_view`].
    ArtistView(bool),
    /// [`Display::matcap`].
    Matcap(bool),
}

impl Display {
    /// This display with `s` applied.
    pub fn with(mut self, s: Setting) -> Display {
        match s {
            Setting::Show(v) => self.show = v,
            Setting::Wireframe(v) => self.wireframe = v,
            Setting::Highlight(v) => self.highlight = v,
            Setting::Strokes(v) => self.strokes = v,
            Setting::Legend(v) => self.legend = v,
            Setting::StrokesKept(v) => self.strokes_kept = v.min(100),
            Setting::Follow(v) => self.follow = v,
            Setting::Mirror(v) => self.mirror = v,
            Setting::Rescale(v) => self.rescale = v,
            Setting::Matcap(v) => self.matcap = v,
            Setting::Interpolate(v) => self.interpolate = v,
            Setting::Compare(v) => self.compare = v,
            Setting::ArtistView(v) => self.artist_view = v,
            Setting::WarpMs(v) => self.warp_ms = v.clamp(MIN_WARP_MS, MAX_WARP_MS),
        }
        self
    }

    /// The settings that turn `self` into `other`, in a fixed order (what a panel sends
    /// after the visitor changed a checkbox or a radio button).
    pub fn changes_to(&self, other: &Display) -> Vec<Setting> {
        let mut out = Vec::new();
        if self.highlight != other.highlight {
            out.push(Setting::Highlight(other.highlight));
        }
        let mut push = |a: bool, b: bool, s: fn(bool) -> Setting| {
            if a != b {
                out.push(s(b));
            }
        };
        push(self.wireframe, other.wireframe, Setting::Wireframe);
        push(self.strokes, other.strokes, Setting::Strokes);
        if self.strokes_kept != other.strokes_kept {
            out.push(Setting::StrokesKept(other.strokes_kept));
        }
        if self.rescale != other.rescale {
            out.push(Setting::Rescale(other.rescale));
        }
        if self.show != other.show {
            out.push(Setting::Show(other.show));
        }
        let mut push = |a: bool, b: bool, s: fn(bool) -> Setting| {
            if a != b {
                out.push(s(b));
            }
        };
        push(self.matcap, other.matcap, Setting::Matcap);
        push(self.legend, other.legend, Setting::Legend);
        push(self.follow, other.follow, Setting::Follow);
        push(self.mirror, other.mirror, Setting::Mirror);
        push(self.interpolate, other.interpolate, Setting::Interpolate);
        push(self.compare, other.compare, Setting::Compare);
        push(self.artist_view, other.artist_view, Setting::ArtistView);
        if self.warp_ms != other.warp_ms {
            out.push(Setting::WarpMs(other.warp_ms));
        }
        out
    }

    /// The selected step is built for a warp (it plays from before to after).
    pub fn warps(&self) -> bool {
        self.interpolate && self.show != Show::Before
    }
}

/// The shortest warp the settings offer, in milliseconds.
pub const MIN_WARP_MS: u16 = 100;
/// The longest.
pub const MAX_WARP_MS: u16 = 5000;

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
    /// The cost's spatial term (the paper's, or localized): re-summarize with it as soon
    /// as the page is not busy.
    SetCost(crate::flow::CostKind),
    /// Save summary.json.
    ExportSummary,
    /// Save the session and its summary as a `.3dflow` bundle (it opens at once).
    SaveBundle,
    /// Save the selected step's mesh as GLB, its highlight as vertex colours.
    ExportStep,
    /// Record the level on screen, played step by step, as a WebM video.
    RecordVideo,
    /// Make a GIF of the level on screen, played step by step.
    ExportGif,
    /// How clips are made (hold, turntable, GIF width).
    SetClip(crate::app::video::Clip),
    /// Copy the address of the view on screen (a deep link).
    CopyLink,
    /// Copy an `<iframe>` that embeds the view on screen.
    CopyEmbed,
    /// Use these cost weights (a deep link's): re-summarize when they differ.
    SetWeights(crate::flow::Weights),
    /// Put the camera here (a deep link's), once the model is framed.
    SetCamera(super::link::CameraView),
    /// Save the Blender recorder add-on.
    SaveAddon,
    /// Save the 3D view as a PNG.
    Screenshot,
    /// Fit the model to the view.
    Frame,
    /// Fly the camera to the selected step's edit.
    CentreOnEdit,
    /// Back to the first direction of view, keeping the zoom.
    ResetCamera,
    /// Turn, move or zoom the camera (a drag, a pinch or the wheel on the 3D view).
    Camera(CameraMove),
    /// Enter or leave fullscreen.
    ToggleFullscreen,
    /// The spatial filter at a point of the page (CSS pixels): the region around the face
    /// under it replaces the filter's regions, or joins them with `add`; empty space
    /// clears the filter.
    Pick {
        /// Page x, CSS pixels.
        x: f32,
        /// Page y, CSS pixels.
        y: f32,
        /// Add a region (shift-click) instead of replacing them.
        add: bool,
    },
    /// Remove the spatial filter's regions.
    ClearFilter,
    /// The spatial filter's radius for the next region, in normalized session units
    /// (the model's largest extent is 1).
    SetFilterRadius(f64),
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
    /// Open or close the Share row under the top bar.
    SetShareOpen(bool),
    /// Hide the error banner.
    DismissError,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn changes_to_gives_back_the_other_display() {
        // Displays over every highlight, rescale and on/off option; for pairs of them,
        // applying the changes turns one into the other, one change per differing field.
        let of = |i: usize| Display {
            highlight: Highlight::ALL[i % 6],
            rescale: Rescale::ALL[(i / 6) % 3],
            wireframe: i & 32 != 0,
            strokes: i & 64 != 0,
            strokes_kept: [100, 50, 0][(i / 18) % 3],
            matcap: i & 128 != 0,
            show: Show::ALL[(i / 256) % 3],
            legend: i & 512 != 0,
            follow: i & 64 == 0,
            mirror: i & 128 == 0,
            interpolate: i & 16 != 0,
            warp_ms: [700, 100, 2500][(i / 3) % 3],
            compare: i & 8 != 0,
            artist_view: i & 4 != 0,
        };
        let fields = |a: &Display, b: &Display| {
            [
                a.highlight != b.highlight,
                a.rescale != b.rescale,
                a.wireframe != b.wireframe,
                a.strokes != b.strokes,
                a.strokes_kept != b.strokes_kept,
                a.matcap != b.matcap,
                a.show != b.show,
                a.legend != b.legend,
                a.follow != b.follow,
                a.mirror != b.mirror,
                a.interpolate != b.interpolate,
                a.warp_ms != b.warp_ms,
                a.compare != b.compare,
                a.artist_view != b.artist_view,
            ]
            .iter()
            .filter(|&&d| d)
            .count()
        };
        for a in 0..1024 {
            for b in [0, 1, 7, 37, 64, 511, 1023, a ^ 5, a ^ 300] {
                let (da, db) = (of(a), of(b % 1024));
                let ch = da.changes_to(&db);
                assert_eq!(ch.len(), fields(&da, &db));
                assert_eq!(ch.iter().fold(da, |d, s| d.with(*s)), db);
            }
        }
    }
}
