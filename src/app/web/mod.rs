//! The page (wasm32, `web` feature): eframe/egui on wgpu (WebGPU, else WebGL2). This file
//! holds the app's state; the rest is one file per responsibility: [`start`] (the
//! renderer chosen and the page started on its canvas),
//! [`frame`] (the frame loop, laying out the panels of `app::panels`), [`commands`] (the
//! one place that runs the `AppCommand`s they, the keys and the JS API send), [`jobs`]
//! (opening, re-summarizing, cancelling, the worker's answers), [`view3d`] (the 3D view)
//! and [`paint`] (the selected step uploaded, and the bridge to the mesh renderer), and
//! the web-only glue:
//! [`worker_link`], [`js_api`] (`window.threedflow`), [`dom`]. What needs no browser is
//! in `src/app/{command,state,status,step_cache,layout,weights,theme}.rs` and
//! `src/app/panels/`.

use super::layout::{self, PageLayout};
use super::state::{Command, Moment, ViewState};
use super::status::{CameraStatus, State, Status};
use super::step_cache::{StepCache, StepCounts};
use super::theme;
use super::weights::WeightFields;
use crate::flow::levels::Levels;
use crate::flow::view::ReplayIndex;
use crate::flow::Session;
use crate::io::session_bin;
use crate::render::camera::OrbitCamera;
use crate::render::mesh_renderer::MeshUniforms;
use crate::render::step_mesh;
use crate::words::count;
use crate::worker::protocol::{ToPage, ToWorker};
use crate::worker::wire;
use eframe::egui::{self, Color32, Rect, Stroke, StrokeKind, Vec2};
use eframe::egui_wgpu::{self, wgpu};
use js_sys::{Array, Object, Reflect, Uint8Array};
use std::cell::RefCell;
use std::collections::VecDeque;
use std::rc::Rc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use wasm_bindgen::prelude::*;
use wasm_bindgen::JsCast;

mod arrival;
mod clip;
mod commands;
mod dom;
mod frame;
mod jobs;
mod js_api;
mod paint;
mod record;
mod share;
mod start;
mod view3d;
mod webcodecs;
mod worker_link;
mod worker_marks;
mod worker_quality;
mod worker_steps;

use start::renderer_label;
pub use start::start;

use super::command::{
    AppCommand, Display, Highlight, Rescale, Setting, Show, MAX_WARP_MS, MIN_WARP_MS,
};
use super::filter::SpatialFilter;
use super::panels::style::*;
use super::panels::{self, Sent};
use dom::*;
use js_api::*;
use paint::{MeshCallback, PendingMesh};
use worker_link::*;

/// The spatial filter's first radius: a twelfth of the model's size.
const DEFAULT_FILTER_RADIUS: f64 = 1.0 / 12.0;

/// The bundled demo session.
const DEMO: &str = "static/demo.zip";

/// Set once the user has clicked into the canvas: until then the page leaves wheel
/// events to the host page (embedding).
static ENGAGED: AtomicBool = AtomicBool::new(false);

/// Messages arriving from the worker, downloads and the file picker.
enum Msg {
    /// From the worker, with the buffers it sent (where they lie: copied into the
    /// page's memory by whoever reads them).
    Worker(ToPage, Vec<js_sys::Uint8Array>),
    Error(String),
    /// Files to open, as the browser holds them: (name, files); one file that is not a
    /// snapshot is opened as an archive (a zip, or a `.3dflow` bundle).
    Open(String, Vec<(String, web_sys::Blob)>),
    /// Files the picker or a drop has posted to the worker itself (`jobs::OpenNow`): the
    /// name of what is opened.
    Opened(String),
    /// Download progress (bytes so far, total if known).
    Download(f64, Option<f64>),
    /// A finished download for load number `token` (ignored if cancelled since): the
    /// file's name and contents (a blob: browser memory, not the page's), or what went
    /// wrong.
    Downloaded(u64, Result<(String, web_sys::Blob), String>),
    /// Something to tell the visitor for a few seconds (e.g. "saved 3dflow.png").
    Notice(String),
    /// The address's fragment changed (back/forward, or edited by hand).
    Address(String),
    /// The worker's session decoded (for decoding number `token`), or why not.
    /// With the number of slices it took.
    Decoded(u64, Result<(Box<Loaded>, u64), String>),
    /// The replay index of the summary that arrived (for number `token`).
    Indexed(u64, Box<ReplayIndex>),
    /// The session the worker holds, brought to the page for a tool that needs it (for
    /// fetch number `token`), with the replay index of summary number `.1`, or why not.
    Fetched(u64, Result<(Rc<Session>, u64, Box<ReplayIndex>), String>),
}

type Inbox = Rc<RefCell<VecDeque<Msg>>>;

/// A summary as the page holds it.
struct Loaded {
    /// The file it was opened from (the zip, the bundle, or "3 files").
    file: String,
    /// Opened from a `.3dflow` bundle: the view it was saved at.
    bundle_view: Option<String>,
    /// The session, where the page holds it (else the worker draws its steps:
    /// `worker_steps`).
    session: Option<Rc<Session>>,
    /// The session's encoding as the worker sent it, in JavaScript's memory, while the
    /// page does not hold the session: for a tool that needs it, and for a fresh worker
    /// after a cancel.
    pieces: Vec<js_sys::Uint8Array>,
    /// What the page shows of the session besides its steps (counts, each edit's tool
    /// and area, its normalization).
    facts: crate::worker::steps::SessionFacts,
    summary: Option<ViewSummary>,
    /// The spatial filter (kept across a re-summarize).
    filter: SpatialFilter,
    /// The uniform cut beside the summary, while "Compare" is on (it depends on the
    /// session and the level, not on the summary).
    compare: Option<crate::app::compare::Compare>,
}

struct ViewSummary {
    levels: Levels,
    json: String,
    /// The worker's number for it (it draws the steps of that one).
    number: u64,
    /// The weights and cost it was made with.
    made_with: (crate::flow::Weights, crate::flow::CostKind),
    /// Where the page holds the session.
    index: Option<ReplayIndex>,
    view: ViewState,
    /// The selected step as drawn, cached.
    steps: StepCache,
    /// The quality measure of each level visited, against uniform runs.
    quality: std::collections::HashMap<usize, crate::flow::quality::Quality>,
}

/// The app.
pub struct ThreeFlowApp {
    inbox: Inbox,
    /// Messages from callbacks that must be `Send` (the screenshot).
    notices: Arc<Mutex<Vec<String>>>,
    link: Option<WorkerLink>,
    bridge: Rc<RefCell<Bridge>>,
    state: State,
    progress: f64,
    phase: String,
    error: Option<String>,
    started: f64,
    phase_started: f64,
    /// The session on screen (with its summary).
    loaded: Option<Loaded>,
    /// A session read by the worker whose summary has not arrived yet: it replaces
    /// `loaded` only then, so that a cancel in any phase keeps the session on screen.
    incoming: Option<Loaded>,
    /// The number of the worker's session being decoded between frames (0: none; the
    /// summary waits for it), shared with the decoding, which stops when it changes.
    decoding: Rc<std::cell::Cell<u64>>,
    /// Which half of an arrival (the session decoded, its summary) is here: the second
    /// asks for the frame that reads both.
    halves: arrival::Halves,
    /// The same for the replay index of the summary that arrived, and the summary read.
    indexing: Rc<std::cell::Cell<u64>>,
    prepared: Option<arrival::Prepared>,
    /// The number of the last decoding or replay index started.
    decode_token: u64,
    /// When the session being decoded arrived (ms), and the last one decoded: in how
    /// many slices, in how many seconds (`status().decodeSlices`, `decodeSeconds`).
    decode_started: f64,
    decoded: Option<(u64, f64)>,
    /// Number of the latest job (load, open, re-summarize) started; `status().job`.
    job: u64,
    /// Stops the download in progress.
    abort: Option<web_sys::AbortController>,
    /// A summary from the worker (with its seconds and number), turned into levels on
    /// the next frame (the page's own phase, "building the levels of detail", which a
    /// cancel can still stop).
    arrived: Option<(String, f64, u64)>,
    weights: WeightFields,
    /// The cost's spatial term the next summary is made with.
    cost: crate::flow::CostKind,
    /// Where the visitor was before a re-summarize (restored when it arrives).
    moment: Option<Moment>,
    /// A weight changed: re-summarize once the page is not busy.
    resummarize_pending: bool,
    /// A screenshot was asked for and is not saved yet.
    screenshot_pending: bool,
    /// Frame the next mesh built (a new session arrived).
    frame_pending: bool,
    /// The 3D view's aspect ratio at the last frame.
    view_aspect: f32,
    /// The step on screen in words (its snapshots and tools), made when it is drawn.
    caption: String,
    /// The faces on screen (what a pick or the hover ring may hit), for (job, node, show).
    drawn_faces: Option<((u64, u32, Show), Vec<bool>)>,
    /// The quality measure of the level on screen, as last drawn.
    quality: Option<crate::flow::quality::Quality>,
    /// The step whose artist's view the camera last took.
    artist_node: Option<u32>,
    /// Where the hover ring is (the point under the pointer), in normalized units.
    hover: Option<glam::Vec3>,
    /// The selected step's warp from before to after (interpolation).
    warp: crate::app::warp::Warp,
    /// The tree node last drawn (a new one starts a warp).
    drawn_node: Option<u32>,
    /// Where the camera is flying to (Centre on edit), target and distance.
    camera_goal: Option<(glam::Vec3, f32)>,
    /// The positions last drawn, for Frame.
    drawn: Arc<Vec<step_mesh::Vertex>>,
    /// Page arrangement for the current size.
    page: PageLayout,
    /// The folded settings are open over the view (narrow pages).
    settings_open: bool,
    /// The Share row is open under the top bar.
    share_open: bool,
    /// The spatial filter's radius for the next region (normalized units).
    filter_radius: f64,
    /// What the 3D view shows and how.
    display: Display,
    /// Only the 3D view is shown (browser fullscreen on the canvas).
    fullscreen: bool,
    /// Files are dragged over the page.
    drop_hover: bool,
    view_rect: Option<Rect>,
    /// Where the mirrored view is drawn, when it is on.
    mirror_rect: Option<Rect>,
    notice: Option<(String, f64)>,
    /// The figures of the step on screen.
    shown: StepCounts,
    /// The mesh version whose frame has been drawn.
    drawn_version: u64,
    /// Times the camera was framed on the model (`status().framed`).
    framed: u64,
    /// Frames drawn (`status().frames`).
    frames: u64,
    embed: bool,
    renderer: String,
    /// The renderer draws on the CPU: progress redraws less often ([`progress_every`]).
    software: bool,
    /// The renderer as Settings names it (and the console's start line).
    renderer_label: String,
    /// How often a job's progress is redrawn, set each frame (shared with the worker's
    /// link and downloads, whose progress asks for the redraws).
    progress_every: Rc<std::cell::Cell<std::time::Duration>>,
    camera: OrbitCamera,
    pending: PendingMesh,
    /// The compared run's geometry waiting for upload (slot 1).
    pending_compare: PendingMesh,
    /// The figures of the compared run on screen, and which run it is.
    compare_shown: Option<(StepCounts, usize)>,
    /// Where the compared view is drawn, when it is on.
    compare_rect: Option<Rect>,
    mesh_version: u64,
    last_status: Option<(State, String, Option<String>, u64)>,
    select_started: Option<f64>,
    select_to_frame_ms: Option<f64>,
    mesh_build_ms: Option<f64>,
    /// Time the last spatial-filter pick took (ms), until its view was built.
    pick_ms: Option<f64>,
    /// Steps of the row on screen the spatial filter leaves out.
    dimmed_steps: usize,
    worker_seconds: Option<f64>,
    read_seconds: Option<f64>,
    /// The workers that read the session, and how many of them were started before.
    readers: Option<(usize, usize)>,
    /// Helpers the worker holds started for the next read.
    spares: usize,
    /// Where the timeline and its rows were drawn.
    timeline: panels::timeline::Drawn,
    /// Named controls reported by `layout()` (e.g. "settingsButton", "nextStep").
    controls: Vec<(&'static str, Rect)>,
    /// What the timeline remembers between frames.
    timeline_memory: panels::timeline::Memory,
    load_token: u64,
    /// What is being opened (its file name), and its address when it was downloaded.
    opening: (String, Option<String>),
    /// The address of the session on screen, when it was downloaded (for links).
    session_url: Option<String>,
    /// What the address shows, as last written.
    address: share::Address,
    /// A deep link to show once the session's summary arrives.
    link_pending: Option<crate::app::link::Link>,
    /// A camera a deep link asked for, put in place once the model is framed.
    camera_wanted: Option<crate::app::link::CameraView>,
    /// A video being recorded live (`MediaRecorder`: a browser without WebCodecs).
    recording: Option<record::Recording>,
    /// The last recording stopped, kept until its file is made (its callbacks live on).
    stopped_recording: Option<record::Recording>,
    /// A clip being made frame by frame: a GIF, or a video with WebCodecs.
    clip_export: Option<clip::ClipExport>,
    /// The worker's wasm memory as it last said, bytes.
    worker_memory: u64,
    /// How clips (video, GIF) are made: the Share row's choices.
    clip: crate::app::video::Clip,
    /// Steps' highlights made by the worker.
    marks: worker_marks::WorkerMarks,
    /// Levels' quality measures asked of the worker.
    worker_quality: worker_quality::WorkerQuality,
    /// Steps drawn by the worker, for a session the page does not hold.
    worker_steps: worker_steps::WorkerSteps,
    _listeners: Vec<Closure<dyn FnMut(JsValue)>>,
}

impl ThreeFlowApp {
    fn new(cc: &eframe::CreationContext<'_>, renderer: String, software: bool) -> ThreeFlowApp {
        if let Some(rs) = &cc.wgpu_render_state {
            paint::init(rs);
        }
        cc.egui_ctx.set_theme(egui::Theme::Dark);
        view3d::no_long_press(&cc.egui_ctx);
        webcodecs::probe();
        let inbox: Inbox = Rc::new(RefCell::new(VecDeque::new()));
        let mut error = None;
        let epoch = Rc::new(std::cell::Cell::new(0));
        let progress_every = Rc::new(std::cell::Cell::new(crate::app::status::progress_every(
            software, 0.0,
        )));
        let halves = arrival::Halves::default();
        let link = match WorkerLink::spawn(
            inbox.clone(),
            cc.egui_ctx.clone(),
            epoch,
            progress_every.clone(),
            halves.clone(),
        ) {
            Ok(l) => Some(l),
            Err(e) => {
                error = Some(e);
                None
            }
        };
        let bridge = Rc::new(RefCell::new(Bridge::default()));
        let mut listeners = install_js_api(&bridge, &cc.egui_ctx);
        // Back and forward (and a fragment edited by hand) move the view.
        {
            let (inbox, ctx) = (inbox.clone(), cc.egui_ctx.clone());
            let pop = Closure::<dyn FnMut(JsValue)>::new(move |_| {
                inbox
                    .borrow_mut()
                    .push_back(Msg::Address(share::location_fragment()));
                ctx.repaint_once();
            });
            let _ =
                window().add_event_listener_with_callback("popstate", pop.as_ref().unchecked_ref());
            listeners.push(pop);
        }
        // A deep link in the address: its weights and cost summarize the session, and
        // the rest is shown once the summary arrives.
        let fragment = share::location_fragment();
        let first_link = (!fragment.is_empty()).then(|| {
            let (link, problems) = crate::app::link::Link::parse(&fragment);
            for p in problems {
                web_sys::console::warn_1(&JsValue::from_str(&format!("address: {p}")));
            }
            link
        });
        let embed = param("embed").as_deref() == Some("1");
        let size = cc.egui_ctx.content_rect().size();
        let page = PageLayout::for_size(size.x, size.y, embed);
        apply_style(&cc.egui_ctx, page.target);
        let mut app = ThreeFlowApp {
            inbox,
            notices: Arc::new(Mutex::new(Vec::new())),
            link,
            bridge,
            state: if error.is_some() {
                State::Error
            } else {
                State::Idle
            },
            progress: 0.0,
            phase: String::new(),
            error,
            started: now_ms(),
            phase_started: now_ms(),
            loaded: None,
            incoming: None,
            decoding: Default::default(),
            halves,
            indexing: Default::default(),
            prepared: None,
            decode_token: 0,
            decode_started: 0.0,
            decoded: None,
            job: 0,
            abort: None,
            arrived: None,
            weights: WeightFields::new(
                first_link
                    .as_ref()
                    .map_or(crate::flow::Weights::default(), |l| l.weights),
            ),
            moment: None,
            resummarize_pending: false,
            screenshot_pending: false,
            frame_pending: false,
            view_aspect: 1.6,
            drawn: Arc::new(Vec::new()),
            page,
            settings_open: false,
            share_open: false,
            filter_radius: DEFAULT_FILTER_RADIUS,
            display: Display {
                legend: legend_first_visit(embed),
                ..Display::default()
            },
            fullscreen: false,
            drop_hover: false,
            view_rect: None,
            notice: None,
            shown: StepCounts::default(),
            drawn_version: 0,
            framed: 0,
            frames: 0,
            embed,
            renderer_label: renderer_label(&renderer, software),
            renderer,
            software,
            progress_every,
            camera: OrbitCamera::default(),
            pending: Arc::new(Mutex::new(None)),
            pending_compare: Arc::new(Mutex::new(None)),
            compare_shown: None,
            compare_rect: None,
            mesh_version: 0,
            last_status: None,
            select_started: None,
            select_to_frame_ms: None,
            mesh_build_ms: None,
            pick_ms: None,
            mirror_rect: None,
            caption: String::new(),
            camera_goal: None,
            warp: Default::default(),
            drawn_node: None,
            drawn_faces: None,
            hover: None,
            artist_node: None,
            quality: None,
            cost: first_link
                .as_ref()
                .map_or(crate::flow::CostKind::Paper, |l| l.cost),
            dimmed_steps: 0,
            worker_seconds: None,
            read_seconds: None,
            readers: None,
            spares: 0,
            timeline: Default::default(),
            controls: Vec::new(),
            timeline_memory: Default::default(),
            load_token: 0,
            opening: (String::new(), None),
            session_url: None,
            address: Default::default(),
            link_pending: first_link,
            camera_wanted: None,
            recording: None,
            stopped_recording: None,
            clip_export: None,
            clip: Default::default(),
            marks: worker_marks::WorkerMarks {
                on_page: param("marks").as_deref() == Some("page"),
                ..Default::default()
            },
            worker_quality: worker_quality::WorkerQuality {
                on_page: param("quality").as_deref() == Some("page"),
                ..Default::default()
            },
            worker_steps: worker_steps::WorkerSteps::new(param("steps").as_deref()),
            worker_memory: 0,
            _listeners: listeners,
        };
        app.worker_steps.set_context(&cc.egui_ctx);
        let url = param("url").unwrap_or_else(|| DEMO.into());
        app.load_url(url, &cc.egui_ctx);
        app
    }

    fn set_error(&mut self, e: String) {
        web_sys::console::error_1(&JsValue::from_str(&e));
        self.error = Some(e);
        self.state = State::Error;
        // A failed load leaves the session on screen as it was.
        self.incoming = None;
        self.forget_decoding();
    }

    fn has_summary(&self) -> bool {
        self.loaded.as_ref().is_some_and(|l| l.summary.is_some())
    }

    /// The number of steps of the level on screen (1 without a summary).
    fn current_level(&self) -> usize {
        self.loaded
            .as_ref()
            .and_then(|l| l.summary.as_ref())
            .and_then(|s| s.view.rows.get(s.view.row).copied())
            .unwrap_or(1)
    }

    /// A new job (load, open, re-summarize) starts: `status().job` counts them, so that
    /// a host page or a test can wait for the end of its own.
    fn start_job(&mut self, state: State, phase: String) {
        self.job += 1;
        self.state = state;
        self.error = None;
        self.phase = phase;
        self.progress = 0.0;
        self.started = now_ms();
        self.phase_started = self.started;
    }
}

impl ThreeFlowApp {
    fn busy(&self) -> bool {
        self.state.busy()
    }
}

impl ThreeFlowApp {
    /// Tells the visitor how a save went.
    fn report(&mut self, saved: Result<String, String>) {
        let text = match saved {
            Ok(name) => format!("saved {name}"),
            Err(e) => {
                web_sys::console::error_1(&JsValue::from_str(&e));
                e
            }
        };
        self.notice = Some((text, now_ms()));
    }
}
