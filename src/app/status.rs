//! What `window.threedflow.status()` returns and the `threedflow-status` event carries:
//! one serializable struct, built by the page each frame and handed to JavaScript as
//! JSON, so that its field names are fixed here and tested natively.

use serde::Serialize;

/// Where the page is with its job.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum State {
    /// Nothing on screen, nothing running.
    Idle,
    /// Downloading or reading a session.
    Loading,
    /// Building the graph, contracting, building the levels.
    Summarizing,
    /// A summary on screen, nothing running.
    Ready,
    /// The last job failed (`error` says why).
    Error,
}

/// How often the page redraws to show the progress of a job that has run `running_ms`.
/// Where it is drawn on the CPU (a software renderer such as SwiftShader or llvmpipe: no
/// GPU, or one the browser blocks), one frame of the page costs a core for most of a
/// second (0.7–1.1 s of the renderer's CPU time a frame, measured on the build machine),
/// taken from the workers reading the session: progress shows every 2 s there, and every
/// 5 s once the job has run 20 s (a session read for minutes). With a GPU, 5 times a
/// second.
pub fn progress_every(software: bool, running_ms: f64) -> std::time::Duration {
    let ms = match (software, running_ms < 20_000.0) {
        (false, _) => 200,
        (true, true) => 2000,
        (true, false) => 5000,
    };
    std::time::Duration::from_millis(ms)
}

impl State {
    /// Its name, as the status spells it.
    pub fn name(self) -> &'static str {
        match self {
            State::Idle => "idle",
            State::Loading => "loading",
            State::Summarizing => "summarizing",
            State::Ready => "ready",
            State::Error => "error",
        }
    }

    /// A job is running.
    pub fn busy(self) -> bool {
        matches!(self, State::Loading | State::Summarizing)
    }
}

/// The camera, as the status reports it.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct CameraStatus {
    /// Yaw (radians).
    pub yaw: f32,
    /// Pitch (radians).
    pub pitch: f32,
    /// Distance to the target.
    pub distance: f32,
    /// The closest zoom.
    pub min_distance: f32,
    /// The farthest zoom.
    pub max_distance: f32,
    /// The radius of the model framed.
    pub model_radius: f32,
    /// The point looked at.
    pub target: [f32; 3],
}

/// The spatial filter, as the status reports it.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct FilterStatus {
    /// Regions picked (0: no filter).
    pub regions: usize,
    /// The radius of the next region, in the session's units.
    pub radius: f64,
    /// Faces of the whole session selected.
    pub faces: usize,
    /// Steps of the level on screen that the filter leaves out (darkened, skipped).
    pub dimmed_steps: usize,
    /// The last pick, from the click to the filter set (ms).
    pub pick_ms: Option<f64>,
    /// The point under the pointer where the hover ring (the region a click would
    /// select) is drawn, in normalized units; null when none is.
    pub hover: Option<[f32; 3]>,
}

/// The uniform run shown beside the summary's step (Compare).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct UniformStatus {
    /// Runs the recording is cut into (the level's steps, or the edits when fewer).
    pub steps: usize,
    /// The run shown (0-based, as `step`).
    pub step: usize,
    /// Faces drawn.
    pub faces: usize,
    /// Faces the run adds.
    pub added: usize,
    /// Faces the run deletes.
    pub deleted: usize,
}

/// One side of the quality measure.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct MeasureStatus {
    /// Mean distance of an edit's centre from its step's mean centre.
    pub dispersion: f64,
    /// Mean diagonal of a step's changed faces' box.
    pub spread: f64,
    /// Mean area a step adds.
    pub area: f64,
}

/// The level on screen against uniform runs (docs/QUALITY.md).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct QualityStatus {
    /// Steps of edits compared (the level's steps but the initial mesh).
    pub steps: usize,
    /// The summary's level.
    pub summary: MeasureStatus,
    /// As many uniform runs.
    pub uniform: MeasureStatus,
}

impl From<crate::flow::quality::Quality> for QualityStatus {
    fn from(q: crate::flow::quality::Quality) -> QualityStatus {
        let m = |m: crate::flow::quality::Measure| MeasureStatus {
            dispersion: m.dispersion,
            spread: m.spread,
            area: m.area,
        };
        QualityStatus {
            steps: q.k,
            summary: m(q.summary),
            uniform: m(q.uniform),
        }
    }
}

/// The wasm memory of the page and its worker (it only grows), as `status().memory`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct MemoryStatus {
    /// The page's, bytes.
    pub page: u64,
    /// The worker's as it last said, bytes (0 before it said).
    pub worker: u64,
}

/// The page's status.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct Status {
    /// Where the page is.
    pub state: State,
    /// The phase's progress, 0..1.
    pub progress: f64,
    /// The last error, if the page shows one.
    pub error: Option<String>,
    /// What the job is doing ("reading snapshots", "cancelled", "ready"…).
    pub phase: String,
    /// Number of the latest job (load, open, re-summarize) started.
    pub job: u64,
    /// Meshes built for the view.
    pub mesh_version: u64,
    /// The mesh version whose frame has been drawn.
    pub drawn_version: u64,
    /// Times the camera was framed on the model.
    pub framed: u64,
    /// Frames the page has drawn since it started (each costs a core for most of a second
    /// where the renderer draws on the CPU).
    pub frames: u64,
    /// Outline and wireframe segments drawn.
    pub edge_segments: usize,
    /// Faces the selected step adds (over its shown span).
    pub step_added: usize,
    /// Faces the selected step deletes.
    pub step_deleted: usize,
    /// What colours are relative to: "local" (the step's largest change), "level" or
    /// "session".
    pub rescale: &'static str,
    /// "webgpu" or "webgl".
    pub renderer: String,
    /// The renderer draws on the CPU (its adapter is a software one).
    pub software: bool,
    /// Wireframe on.
    pub wireframe: bool,
    /// How changes are coloured: "gold", "gyw", "multi", "signed", "matcap" or "off".
    pub highlight: &'static str,
    /// Brush strokes on.
    pub strokes: bool,
    /// The camera follows each step's edit.
    pub follow: bool,
    /// The mirrored view is on.
    pub mirror: bool,
    /// A newly selected step plays as a warp from before to after.
    pub interpolate: bool,
    /// How long that warp takes (ms).
    pub warp_ms: u16,
    /// How far the warp on screen has played: 0 its start, 1 its end (or none plays).
    pub warp: f32,
    /// The uniform intervals are shown beside the summary.
    pub compare: bool,
    /// The camera takes the artist's view of each step.
    pub artist_view: bool,
    /// Snapshots whose sidecar holds the artist's view.
    pub artist_views: usize,
    /// The uniform run on screen, while comparing.
    pub uniform: Option<UniformStatus>,
    /// The level on screen against uniform runs (none at level 1).
    pub quality: Option<QualityStatus>,
    /// The cost's spatial term the summaries are made with: "paper" or "localized".
    pub cost: &'static str,
    /// The share of the step's strokes kept by the annotation filter, 0 to 1.
    pub annotations: f64,
    /// Showing the mesh before the step.
    pub before: bool,
    /// Which mesh of the step is shown: "before", "change" or "after".
    pub show: &'static str,
    /// The legend is unfolded.
    pub legend: bool,
    /// Files are dragged over the page.
    pub drop_target: bool,
    /// The settings are in sight (side panel, or open over the view).
    pub settings_open: bool,
    /// The page has room for the side panel.
    pub side_panel: bool,
    /// Only the 3D view is shown.
    pub fullscreen: bool,
    /// The selected step is shown against the first snapshot.
    pub from_initial: bool,
    /// A notice shown for a few seconds ("saved 3dflow.png").
    pub notice: Option<String>,
    /// The cost weights in use.
    pub weights: [f64; 4],
    /// The session on screen was opened from a `.3dflow` bundle (nothing was summarized).
    pub from_bundle: bool,
    /// The view on screen as a deep link's fragment (what the address shows after `#`).
    pub link: String,
    /// How far a video recording is, 0..1 (none records).
    pub recording: Option<f64>,
    /// How far the GIF being made is, 0..1: frames encoded of all (none is made).
    pub gif: Option<f64>,
    /// How clips are made: `holdMs`, `turntable`, `gifWidth` (0: the view's width).
    pub clip: crate::app::video::Clip,
    /// The wasm memory of the page and of the worker, bytes.
    pub memory: MemoryStatus,
    /// Snapshots of the session on screen (0: none).
    pub snapshots: usize,
    /// Levels of its summary (0: none).
    pub levels: usize,
    /// Faces on screen.
    pub faces: usize,
    /// The selected level (number of steps), with a summary.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub level: Option<usize>,
    /// The selected step (0-based), with a summary.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub step: Option<usize>,
    /// From a selection to its frame drawn (ms).
    pub select_to_frame_ms: Option<f64>,
    /// Stroke segments drawn.
    pub stroke_segments: usize,
    /// The camera.
    pub camera: CameraStatus,
    /// The spatial filter.
    pub filter: FilterStatus,
    /// Building the last step mesh (ms).
    pub mesh_build_ms: Option<f64>,
    /// The worker's summarize time (s).
    pub worker_summarize_seconds: Option<f64>,
    /// The worker's read time (s).
    pub worker_read_seconds: Option<f64>,
    /// Workers that inflated and parsed the session's snapshots (its helpers, or 1).
    pub worker_readers: Option<usize>,
    /// Of them, the helpers started before the read, while the worker was idle.
    pub worker_warm_readers: Option<usize>,
    /// Helpers the worker holds started for the next read.
    pub worker_spares: usize,
    /// Steps whose highlight the worker made (the page's thread drew them only).
    pub marks_from_worker: u64,
    /// Of them, made ahead for the step after the one on screen.
    pub marks_ahead: u64,
    /// Seconds the worker spent on the last of them.
    pub marks_seconds: Option<f64>,
    /// The last session from the worker as the page decoded it: in how many slices
    /// (each a task of the page's thread shorter than a long task).
    pub decode_slices: Option<u64>,
    /// And how long from its arrival to whole (s).
    pub decode_seconds: Option<f64>,
    /// Levels whose quality measure the worker made.
    pub quality_from_worker: u64,
    /// Of them, measures that came back before their summary's first step, which the
    /// worker draws (it answers in order: a new summary's first step is asked first).
    pub quality_before_first_step: u64,
    /// The page holds the session on screen (else the worker draws its steps).
    pub session_on_page: bool,
    /// Steps the worker drew, for a session the page does not hold.
    pub steps_from_worker: u64,
    /// Of them, shown having been drawn ahead (the step after the one on screen).
    pub steps_ahead: u64,
    /// Of them, shown having come with their summary (the first step, drawn by the
    /// worker as soon as it had summarized: no request in between).
    pub steps_with_summary: u64,
    /// Steps the worker drew that are not on screen (the next one, drawn ahead).
    pub steps_kept: usize,
}

impl Status {
    /// The JSON handed to JavaScript.
    pub fn to_json(&self) -> String {
        // Plain numbers, strings and booleans: serializing cannot fail (a NaN becomes null).
        serde_json::to_string(self).unwrap_or_else(|_| "null".into())
    }

    /// What changes the `threedflow-status` event is sent for: the state, phase, error
    /// and job (not every frame's numbers).
    pub fn event_key(&self) -> (State, String, Option<String>, u64) {
        (self.state, self.phase.clone(), self.error.clone(), self.job)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn progress_is_redrawn_less_often_on_a_cpu_renderer_and_in_long_jobs() {
        let ms = |software, running| progress_every(software, running).as_millis();
        assert_eq!((ms(false, 0.0), ms(false, 600_000.0)), (200, 200));
        assert_eq!((ms(true, 0.0), ms(true, 19_999.0)), (2000, 2000));
        assert_eq!((ms(true, 20_000.0), ms(true, 600_000.0)), (5000, 5000));
    }

    fn sample() -> Status {
        Status {
            state: State::Ready,
            progress: 1.0,
            error: None,
            phase: "ready".into(),
            job: 2,
            mesh_version: 1,
            drawn_version: 1,
            framed: 1,
            frames: 3,
            edge_segments: 10,
            step_added: 3,
            step_deleted: 4,
            rescale: "local",
            renderer: "webgl".into(),
            software: false,
            wireframe: false,
            highlight: "gold",
            strokes: true,
            annotations: 1.0,
            follow: false,
            mirror: false,
            interpolate: false,
            warp_ms: 700,
            warp: 1.0,
            compare: false,
            artist_view: false,
            artist_views: 0,
            uniform: None,
            quality: None,
            cost: "paper",
            before: false,
            show: "after",
            legend: true,
            drop_target: false,
            settings_open: true,
            side_panel: true,
            fullscreen: false,
            from_initial: false,
            notice: None,
            weights: [2.0, 1.0, 4.0, 14.0],
            from_bundle: false,
            link: "level=8&step=7".into(),
            recording: None,
            gif: None,
            clip: Default::default(),
            memory: MemoryStatus {
                page: 64 << 20,
                worker: 96 << 20,
            },
            snapshots: 25,
            levels: 25,
            faces: 6144,
            level: Some(8),
            step: Some(7),
            select_to_frame_ms: None,
            stroke_segments: 88,
            camera: CameraStatus::default(),
            filter: FilterStatus::default(),
            mesh_build_ms: Some(39.0),
            worker_summarize_seconds: Some(0.03),
            worker_read_seconds: Some(0.24),
            worker_readers: Some(2),
            worker_warm_readers: Some(2),
            worker_spares: 2,
            marks_from_worker: 1,
            marks_ahead: 0,
            marks_seconds: Some(0.2),
            decode_slices: Some(3),
            decode_seconds: Some(0.05),
            quality_from_worker: 1,
            quality_before_first_step: 0,
            session_on_page: true,
            steps_from_worker: 0,
            steps_ahead: 0,
            steps_with_summary: 0,
            steps_kept: 1,
        }
    }

    #[test]
    fn the_keys_are_the_documented_ones() {
        let v: serde_json::Value = serde_json::from_str(&sample().to_json()).expect("json");
        let keys: Vec<&str> = v
            .as_object()
            .expect("object")
            .keys()
            .map(|k| k.as_str())
            .collect();
        let mut want = vec![
            "state",
            "progress",
            "error",
            "phase",
            "job",
            "meshVersion",
            "drawnVersion",
            "framed",
            "frames",
            "edgeSegments",
            "stepAdded",
            "stepDeleted",
            "rescale",
            "renderer",
            "software",
            "wireframe",
            "highlight",
            "strokes",
            "annotations",
            "follow",
            "mirror",
            "interpolate",
            "warpMs",
            "warp",
            "compare",
            "artistView",
            "artistViews",
            "uniform",
            "quality",
            "cost",
            "before",
            "show",
            "legend",
            "dropTarget",
            "settingsOpen",
            "sidePanel",
            "fullscreen",
            "fromInitial",
            "notice",
            "weights",
            "fromBundle",
            "link",
            "recording",
            "gif",
            "clip",
            "memory",
            "snapshots",
            "levels",
            "faces",
            "level",
            "step",
            "selectToFrameMs",
            "strokeSegments",
            "camera",
            "filter",
            "meshBuildMs",
            "workerSummarizeSeconds",
            "workerReadSeconds",
            "workerReaders",
            "workerWarmReaders",
            "workerSpares",
            "marksFromWorker",
            "marksAhead",
            "marksSeconds",
            "decodeSlices",
            "decodeSeconds",
            "qualityFromWorker",
            "qualityBeforeFirstStep",
            "sessionOnPage",
            "stepsFromWorker",
            "stepsAhead",
            "stepsWithSummary",
            "stepsKept",
        ];
        let mut got = keys.clone();
        got.sort_unstable();
        want.sort_unstable();
        assert_eq!(got, want);
        assert_eq!(v["state"], "ready");
        assert_eq!(v["error"], serde_json::Value::Null);
        assert_eq!(v["weights"], serde_json::json!([2.0, 1.0, 4.0, 14.0]));
        let cam: Vec<&str> = v["camera"]
            .as_object()
            .expect("camera")
            .keys()
            .map(|k| k.as_str())
            .collect();
        for k in [
            "yaw",
            "pitch",
            "distance",
            "minDistance",
            "maxDistance",
            "modelRadius",
            "target",
        ] {
            assert!(cam.contains(&k), "camera.{k}");
        }
    }

    #[test]
    fn state_names_are_what_serde_writes() {
        for st in [
            State::Idle,
            State::Loading,
            State::Summarizing,
            State::Ready,
            State::Error,
        ] {
            assert_eq!(
                serde_json::to_string(&st).expect("json"),
                format!("\"{}\"", st.name())
            );
        }
    }

    #[test]
    fn without_a_summary_there_is_no_level_or_step() {
        let mut s = sample();
        s.level = None;
        s.step = None;
        s.state = State::Error;
        s.error = Some("a.zip: not a zip".into());
        let v: serde_json::Value = serde_json::from_str(&s.to_json()).expect("json");
        assert!(v.get("level").is_none() && v.get("step").is_none());
        assert_eq!(v["state"], "error");
        assert_eq!(v["error"], "a.zip: not a zip");
    }

    #[test]
    fn the_event_follows_state_phase_error_and_job_only() {
        let a = sample();
        let mut b = sample();
        b.faces = 1;
        b.camera.yaw = 2.0;
        assert_eq!(a.event_key(), b.event_key());
        b.job = 3;
        assert_ne!(a.event_key(), b.event_key());
    }
}
