//! The page: eframe/egui on wgpu (WebGPU, else WebGL2), the worker link, opening sessions
//! (drop, picker, `?url=`, the bundled demo), the 3D view, the timeline, settings, and the
//! `window.threedflow` JS API. UI functions read state and push [`Command`]s; the
//! engine never runs on this thread except to build the mesh of the selected step.

use super::layout::{self, PageLayout};
use super::state::{Command, Moment, ViewState};
use super::theme;
use super::weights::{self, WeightFields};
use crate::flow::levels::Levels;
use crate::flow::view::{shown_span, span_delta, Mark, ReplayIndex, StepDelta};
use crate::flow::Session;
use crate::io::session_bin;
use crate::render::camera::OrbitCamera;
use crate::render::mesh_renderer::{self, MeshCallback, MeshUniforms, PendingMesh};
use crate::render::step_mesh::{self, StepView};
use crate::words::count;
use eframe::egui::{self, Color32, Pos2, Rect, Sense, Stroke, StrokeKind, Vec2};
use eframe::egui_wgpu::{self, wgpu};
use js_sys::{Array, Object, Reflect, Uint8Array};
use std::cell::RefCell;
use std::collections::{HashMap, VecDeque};
use std::rc::Rc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use wasm_bindgen::prelude::*;
use wasm_bindgen::JsCast;

/// The bundled demo session.
const DEMO: &str = "static/demo.zip";

/// Set once the user has clicked into the canvas: until then the page leaves wheel
/// events to the host page (embedding).
static ENGAGED: AtomicBool = AtomicBool::new(false);

/// Messages arriving from the worker, downloads and the file picker.
enum Msg {
    Ready,
    Progress {
        phase: String,
        done: f64,
        total: f64,
    },
    Session {
        data: Vec<u8>,
        info: String,
    },
    Summary {
        json: String,
        seconds: f64,
    },
    Error(String),
    /// Bytes to open: (name, files); one `.zip` is opened as an archive.
    Open(String, Vec<(String, Vec<u8>)>),
    /// Download progress (bytes so far, total if known).
    Download(f64, Option<f64>),
    /// A finished download for load number `token` (ignored if cancelled since).
    Downloaded(u64, String, Vec<(String, Vec<u8>)>),
    /// Something to tell the visitor for a few seconds (e.g. "saved 3dflow.png").
    Notice(String),
}

type Inbox = Rc<RefCell<VecDeque<Msg>>>;

fn set(o: &Object, k: &str, v: &JsValue) {
    let _ = Reflect::set(o, &JsValue::from_str(k), v);
}

fn get(o: &JsValue, k: &str) -> JsValue {
    Reflect::get(o, &JsValue::from_str(k)).unwrap_or(JsValue::UNDEFINED)
}

fn window() -> web_sys::Window {
    web_sys::window().expect("a window")
}

fn base_url(rel: &str) -> String {
    let doc = window().document();
    let base = doc
        .and_then(|d| d.base_uri().ok().flatten())
        .unwrap_or_default();
    web_sys::Url::new_with_base(rel, &base)
        .map(|u| u.href())
        .unwrap_or_else(|_| rel.to_string())
}

/// The worker and its message queue. Cancel terminates it and starts a fresh one; a
/// message the old one posted before it was stopped is dropped (each worker has its own
/// number, `epoch`).
struct WorkerLink {
    worker: web_sys::Worker,
    epoch: Rc<std::cell::Cell<u64>>,
    ready: bool,
    queued: Vec<(JsValue, Option<Array>)>,
    inbox: Inbox,
    ctx: egui::Context,
    _on_message: Closure<dyn FnMut(web_sys::MessageEvent)>,
    _on_error: Closure<dyn FnMut(web_sys::ErrorEvent)>,
}

impl WorkerLink {
    fn spawn(
        inbox: Inbox,
        ctx: egui::Context,
        epoch: Rc<std::cell::Cell<u64>>,
    ) -> Result<WorkerLink, String> {
        let worker = web_sys::Worker::new(&base_url("worker_loader.js"))
            .map_err(|e| format!("could not start the worker: {e:?}"))?;
        let mine = epoch.get();
        let (ib, c, current) = (inbox.clone(), ctx.clone(), epoch.clone());
        let on_message =
            Closure::<dyn FnMut(web_sys::MessageEvent)>::new(move |ev: web_sys::MessageEvent| {
                if current.get() != mine {
                    return; // from a worker stopped since
                }
                let d = ev.data();
                let kind = get(&d, "kind").as_string().unwrap_or_default();
                let msg = match kind.as_str() {
                    "ready" => Msg::Ready,
                    "progress" => Msg::Progress {
                        phase: get(&d, "phase").as_string().unwrap_or_default(),
                        done: get(&d, "done").as_f64().unwrap_or(0.0),
                        total: get(&d, "total").as_f64().unwrap_or(1.0),
                    },
                    "session" => Msg::Session {
                        data: Uint8Array::new(&get(&d, "data")).to_vec(),
                        info: get(&d, "info").as_string().unwrap_or_default(),
                    },
                    "summary" => Msg::Summary {
                        json: get(&d, "json").as_string().unwrap_or_default(),
                        seconds: get(&d, "seconds").as_f64().unwrap_or(0.0),
                    },
                    _ => Msg::Error(
                        get(&d, "message")
                            .as_string()
                            .unwrap_or_else(|| "the worker failed".into()),
                    ),
                };
                // Progress repaints at most 5 times a second: where the page renders on
                // the CPU, every repaint competes with the worker.
                let progress = matches!(msg, Msg::Progress { .. });
                ib.borrow_mut().push_back(msg);
                if progress {
                    c.request_repaint_after(std::time::Duration::from_millis(200));
                } else {
                    c.request_repaint();
                }
            });
        let (ib, c, current) = (inbox.clone(), ctx.clone(), epoch.clone());
        let on_error =
            Closure::<dyn FnMut(web_sys::ErrorEvent)>::new(move |ev: web_sys::ErrorEvent| {
                if current.get() != mine {
                    return;
                }
                ib.borrow_mut().push_back(Msg::Error(format!(
                    "the summarizing worker crashed: {}",
                    ev.message()
                )));
                c.request_repaint();
            });
        worker.set_onmessage(Some(on_message.as_ref().unchecked_ref()));
        worker.set_onerror(Some(on_error.as_ref().unchecked_ref()));
        Ok(WorkerLink {
            worker,
            epoch,
            ready: false,
            queued: Vec::new(),
            inbox,
            ctx,
            _on_message: on_message,
            _on_error: on_error,
        })
    }

    /// Posts `msg`, moving (not copying) the buffers in `transfer`.
    fn send(&mut self, msg: JsValue, transfer: Option<Array>) {
        if !self.ready {
            self.queued.push((msg, transfer));
            return;
        }
        let r = match transfer {
            Some(t) => self.worker.post_message_with_transfer(&msg, &t),
            None => self.worker.post_message(&msg),
        };
        if let Err(e) = r {
            self.inbox
                .borrow_mut()
                .push_back(Msg::Error(format!("could not reach the worker: {e:?}")));
        }
    }

    fn on_ready(&mut self) {
        self.ready = true;
        for (m, t) in std::mem::take(&mut self.queued) {
            self.send(m, t);
        }
    }

    fn restart(&mut self) -> Result<(), String> {
        self.worker.terminate();
        self.epoch.set(self.epoch.get() + 1);
        // What the old worker said and the page has not read yet is void too.
        self.inbox.borrow_mut().retain(|m| {
            !matches!(
                m,
                Msg::Ready
                    | Msg::Progress { .. }
                    | Msg::Session { .. }
                    | Msg::Summary { .. }
                    | Msg::Error(_)
            )
        });
        *self = WorkerLink::spawn(self.inbox.clone(), self.ctx.clone(), self.epoch.clone())?;
        Ok(())
    }
}

/// What the JS API and the status event report.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum State {
    Idle,
    Loading,
    Summarizing,
    Ready,
    Error,
}

impl State {
    fn name(self) -> &'static str {
        match self {
            State::Idle => "idle",
            State::Loading => "loading",
            State::Summarizing => "summarizing",
            State::Ready => "ready",
            State::Error => "error",
        }
    }
}

/// Shared with the JS API closures.
#[derive(Default)]
struct Bridge {
    load_requests: Vec<String>,
    select_requests: Vec<(usize, usize)>,
    cancel_requested: bool,
    frame_requested: bool,
    /// Display settings from `threedflow.set({...})`, applied in order.
    settings: Vec<Setting>,
    status: Option<JsValue>,
    layout: Option<JsValue>,
}

/// One display setting, as `threedflow.set` takes it.
#[derive(Clone, Debug, PartialEq)]
enum Setting {
    Before(bool),
    Wireframe(bool),
    Highlight(bool),
    Strokes(bool),
    Legend(bool),
    /// true: rescale by the level's largest change.
    LevelRescale(bool),
}

/// Reads `threedflow.set`'s argument; an unknown key or a wrong type is an error that
/// names it.
fn settings_of(v: &JsValue) -> Result<Vec<Setting>, String> {
    let Some(obj) = v.dyn_ref::<Object>() else {
        return Err("threedflow.set takes an object, e.g. {wireframe: true}".into());
    };
    let keys = Object::keys(obj);
    let mut out = Vec::new();
    for k in keys.iter() {
        let key = k.as_string().unwrap_or_default();
        let val = get(v, &key);
        let flag = || {
            val.as_bool()
                .ok_or_else(|| format!("threedflow.set: '{key}' takes true or false"))
        };
        out.push(match key.as_str() {
            "before" => Setting::Before(flag()?),
            "wireframe" => Setting::Wireframe(flag()?),
            "highlight" => Setting::Highlight(flag()?),
            "strokes" => Setting::Strokes(flag()?),
            "legend" => Setting::Legend(flag()?),
            "rescale" => match val.as_string().as_deref() {
                Some("local") => Setting::LevelRescale(false),
                Some("level") => Setting::LevelRescale(true),
                _ => return Err("threedflow.set: 'rescale' takes \"local\" or \"level\"".into()),
            },
            other => return Err(format!("threedflow.set: unknown setting '{other}'")),
        });
    }
    Ok(out)
}

/// A step's merged delta and the highlight marks of its added faces.
type StepMarks = (StepDelta, Vec<Vec<Mark>>);

/// A summary as the page holds it.
struct Loaded {
    name: String,
    session: Session,
    summary: Option<ViewSummary>,
}

struct ViewSummary {
    levels: Levels,
    json: String,
    index: ReplayIndex,
    view: ViewState,
    marks: HashMap<u32, Rc<StepMarks>>,
    global_max: HashMap<usize, f64>,
}

#[derive(Clone, Copy, PartialEq)]
struct MeshKey {
    node: u32,
    strokes: bool,
    before: bool,
    highlight: bool,
    global: bool,
    wireframe: bool,
    generation: u64,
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
    /// Number of the latest job (load, open, re-summarize) started; `status().job`.
    job: u64,
    /// Stops the download in progress.
    abort: Option<web_sys::AbortController>,
    /// A summary from the worker, turned into levels on the next frame (the page's own
    /// phase, "building the levels of detail", which a cancel can still stop).
    arrived: Option<(String, f64)>,
    weights: WeightFields,
    /// Where the visitor was before a re-summarize (restored when it arrives).
    moment: Option<Moment>,
    /// A weight changed: re-summarize once the page is not busy.
    resummarize_pending: bool,
    /// A screenshot was asked for and is not saved yet.
    screenshot_pending: bool,
    highlight: bool,
    wireframe: bool,
    /// Frame the next mesh built (a new session arrived).
    frame_pending: bool,
    /// The 3D view's aspect ratio at the last frame.
    view_aspect: f32,
    /// The positions last drawn, for Frame.
    drawn: Arc<Vec<step_mesh::Vertex>>,
    /// Page arrangement for the current size.
    page: PageLayout,
    /// The folded settings are open over the view (narrow pages).
    settings_open: bool,
    /// The legend is unfolded.
    legend_open: bool,
    /// Only the 3D view is shown (browser fullscreen on the canvas).
    fullscreen: bool,
    /// Files are dragged over the page.
    drop_hover: bool,
    view_rect: Option<Rect>,
    notice: Option<(String, f64)>,
    /// The selected step is shown against the initial mesh (see `shown_span`).
    from_initial: bool,
    /// The mesh version whose frame has been drawn.
    drawn_version: u64,
    /// Times the camera was framed on the model (`status().framed`).
    framed: u64,
    /// Outline and wireframe segments drawn.
    edge_segments: usize,
    /// Faces the selected step adds and deletes (over its shown span).
    step_counts: (usize, usize),
    global_rescale: bool,
    before: bool,
    matcap: bool,
    embed: bool,
    renderer: String,
    camera: OrbitCamera,
    pending: PendingMesh,
    mesh_key: Option<MeshKey>,
    mesh_version: u64,
    mesh_faces: usize,
    generation: u64,
    last_status: String,
    select_started: Option<f64>,
    select_to_frame_ms: Option<f64>,
    mesh_build_ms: Option<f64>,
    worker_seconds: Option<f64>,
    read_seconds: Option<f64>,
    timeline_rect: Option<Rect>,
    timeline_rows: Vec<(usize, Rect)>,
    addon_button: Option<Rect>,
    /// Named controls reported by `layout()` (e.g. "settingsButton", "nextStep").
    controls: Vec<(&'static str, Rect)>,
    /// The selected row and the rows' height when last drawn.
    last_row: (usize, i32),
    load_token: u64,
    strokes: bool,
    stroke_segments: usize,
    _listeners: Vec<Closure<dyn FnMut(JsValue)>>,
}

fn now_ms() -> f64 {
    window().performance().map(|p| p.now()).unwrap_or(0.0)
}

fn param(name: &str) -> Option<String> {
    let search = window().location().search().ok()?;
    web_sys::UrlSearchParams::new_with_str(&search)
        .ok()?
        .get(name)
}

/// Text sizes and colours: every text at least 12 px and at WCAG AA contrast (see
/// [`theme`]); controls at least `target` px tall.
fn apply_style(ctx: &egui::Context, target: f32) {
    let c = |rgb: theme::Rgb| Color32::from_rgb(rgb[0], rgb[1], rgb[2]);
    ctx.all_styles_mut(|style| {
        use egui::{FontFamily, FontId, TextStyle};
        let px = theme::MIN_TEXT_PX;
        style.text_styles = [
            (TextStyle::Small, FontId::new(px, FontFamily::Proportional)),
            (
                TextStyle::Body,
                FontId::new(px + 1.5, FontFamily::Proportional),
            ),
            (
                TextStyle::Button,
                FontId::new(px + 1.5, FontFamily::Proportional),
            ),
            (TextStyle::Monospace, FontId::new(px, FontFamily::Monospace)),
            (
                TextStyle::Heading,
                FontId::new(px + 6.0, FontFamily::Proportional),
            ),
        ]
        .into();
        style.visuals.weak_text_color = Some(c(theme::WEAK_TEXT));
        style.visuals.widgets.noninteractive.fg_stroke.color = c(theme::TEXT);
        style.visuals.widgets.inactive.fg_stroke.color = c(theme::BUTTON_TEXT);
        style.visuals.widgets.inactive.weak_bg_fill = c(theme::BUTTON_BG);
        style.visuals.widgets.inactive.bg_fill = c(theme::BUTTON_BG);
        style.visuals.widgets.hovered.weak_bg_fill = c(theme::BUTTON_HOVER_BG);
        style.visuals.widgets.hovered.bg_fill = c(theme::BUTTON_HOVER_BG);
        style.spacing.interact_size.y = target;
        let pad_y = ((target - (px + 1.5)) / 2.0).max(2.0);
        style.spacing.button_padding = Vec2::new(if target > 30.0 { 10.0 } else { 6.0 }, pad_y);
        style.spacing.item_spacing = Vec2::new(if target > 30.0 { 10.0 } else { 8.0 }, 4.0);
    });
}

fn warn(msg: &str) {
    web_sys::console::warn_1(&JsValue::from_str(msg));
}

fn rgb(c: theme::Rgb) -> Color32 {
    Color32::from_rgb(c[0], c[1], c[2])
}

/// Whether the legend starts unfolded: on the first visit to the page itself (noted in
/// the browser's storage once shown); an embed starts with it folded (its frame is small,
/// and the Legend button is there) and does not count as the visit.
fn legend_first_visit(embed: bool) -> bool {
    if embed {
        return false;
    }
    let storage = window().local_storage().ok().flatten();
    let seen = storage
        .as_ref()
        .and_then(|s| s.get_item("threedflow-legend-seen").ok().flatten())
        .is_some();
    if let (false, Some(s)) = (seen, storage) {
        if let Err(e) = s.set_item("threedflow-legend-seen", "1") {
            warn(&format!("could not remember the legend was seen: {e:?}"));
        }
    }
    !seen
}

impl ThreeFlowApp {
    fn new(cc: &eframe::CreationContext<'_>, renderer: String) -> ThreeFlowApp {
        if let Some(rs) = &cc.wgpu_render_state {
            mesh_renderer::init(rs, egui_wgpu::depth_format_from_bits(24, 0));
        }
        cc.egui_ctx.set_theme(egui::Theme::Dark);
        let inbox: Inbox = Rc::new(RefCell::new(VecDeque::new()));
        let mut error = None;
        let epoch = Rc::new(std::cell::Cell::new(0));
        let link = match WorkerLink::spawn(inbox.clone(), cc.egui_ctx.clone(), epoch) {
            Ok(l) => Some(l),
            Err(e) => {
                error = Some(e);
                None
            }
        };
        let bridge = Rc::new(RefCell::new(Bridge::default()));
        let listeners = install_js_api(&bridge, &cc.egui_ctx);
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
            job: 0,
            abort: None,
            arrived: None,
            weights: WeightFields::default(),
            moment: None,
            resummarize_pending: false,
            screenshot_pending: false,
            highlight: true,
            wireframe: false,
            frame_pending: false,
            view_aspect: 1.6,
            drawn: Arc::new(Vec::new()),
            page,
            settings_open: false,
            legend_open: legend_first_visit(embed),
            fullscreen: false,
            drop_hover: false,
            view_rect: None,
            notice: None,
            from_initial: false,
            drawn_version: 0,
            framed: 0,
            edge_segments: 0,
            step_counts: (0, 0),
            global_rescale: false,
            before: false,
            matcap: false,
            embed,
            renderer,
            camera: OrbitCamera::default(),
            pending: Arc::new(Mutex::new(None)),
            mesh_key: None,
            mesh_version: 0,
            mesh_faces: 0,
            generation: 0,
            last_status: String::new(),
            select_started: None,
            select_to_frame_ms: None,
            mesh_build_ms: None,
            worker_seconds: None,
            read_seconds: None,
            timeline_rect: None,
            timeline_rows: Vec::new(),
            addon_button: None,
            controls: Vec::new(),
            last_row: (usize::MAX, 0),
            load_token: 0,
            strokes: true,
            stroke_segments: 0,
            _listeners: listeners,
        };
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
    }

    fn has_summary(&self) -> bool {
        self.loaded.as_ref().is_some_and(|l| l.summary.is_some())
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

    fn load_url(&mut self, url: String, ctx: &egui::Context) {
        self.start_job(State::Loading, format!("downloading {url}"));
        self.load_token += 1;
        let token = self.load_token;
        let inbox = self.inbox.clone();
        let ctx = ctx.clone();
        // Cancel (or a newer load) stops the download itself, not just its result.
        self.abort = web_sys::AbortController::new().ok();
        let signal = self.abort.as_ref().map(|a| a.signal());
        wasm_bindgen_futures::spawn_local(async move {
            let msg = match download(&url, signal, &inbox, &ctx).await {
                Ok(bytes) => {
                    let name = url
                        .rsplit('/')
                        .next()
                        .unwrap_or("session.zip")
                        .split('?')
                        .next()
                        .unwrap_or("session.zip")
                        .to_string();
                    Msg::Downloaded(token, name.clone(), vec![(name, bytes)])
                }
                // A cancelled download's failure is not news.
                Err(e) => Msg::Downloaded(token, e, Vec::new()),
            };
            inbox.borrow_mut().push_back(msg);
            ctx.request_repaint();
        });
    }

    fn open(&mut self, name: String, files: Vec<(String, Vec<u8>)>) {
        if self.link.is_none() {
            return self.set_error("the summarizing worker is not running; reload the page".into());
        }
        self.start_job(State::Loading, format!("reading {name}"));
        let Some(link) = &mut self.link else { return };
        let msg = Object::new();
        let weights = Array::new();
        for w in self.weights.values.0 {
            weights.push(&JsValue::from_f64(w));
        }
        set(&msg, "weights", &weights);
        set(&msg, "name", &JsValue::from_str(&name));
        let is_zip = files.len() == 1 && files[0].0.to_ascii_lowercase().ends_with(".zip");
        if is_zip {
            let buf = Uint8Array::from(files[0].1.as_slice()).buffer();
            set(&msg, "kind", &JsValue::from_str("open"));
            set(&msg, "data", &buf);
            link.send(msg.into(), Some(Array::of1(&buf)));
        } else {
            let arr = Array::new();
            let transfer = Array::new();
            for (n, b) in &files {
                let f = Object::new();
                let buf = Uint8Array::from(b.as_slice()).buffer();
                set(&f, "name", &JsValue::from_str(n));
                set(&f, "data", &buf);
                transfer.push(&buf);
                arr.push(&f);
            }
            set(&msg, "kind", &JsValue::from_str("files"));
            set(&msg, "files", &arr);
            link.send(msg.into(), Some(transfer));
        }
        // The previous session stays on screen (and comes back on cancel) until the new
        // one's summary arrives.
    }

    fn resummarize(&mut self) {
        if !self.has_summary() || self.link.is_none() {
            return;
        }
        self.moment = self
            .loaded
            .as_mut()
            .and_then(|l| l.summary.as_mut())
            .map(|s| s.view.moment(&s.levels));
        let msg = Object::new();
        set(&msg, "kind", &JsValue::from_str("summarize"));
        let weights = Array::new();
        for w in self.weights.values.0 {
            weights.push(&JsValue::from_f64(w));
        }
        set(&msg, "weights", &weights);
        if let Some(link) = &mut self.link {
            link.send(msg.into(), None);
        }
        self.start_job(State::Summarizing, "summarizing".into());
    }

    fn cancel(&mut self) {
        self.load_token += 1; // a download still running is dropped when it ends
        if let Some(a) = self.abort.take() {
            a.abort();
        }
        self.incoming = None;
        self.arrived = None;
        if let Some(link) = &mut self.link {
            if let Err(e) = link.restart() {
                return self.set_error(e);
            }
            // The new worker has no session: hand it the one the page shows, so that
            // re-summarizing still works after a cancel.
            if let Some(l) = self.loaded.as_ref().filter(|l| l.summary.is_some()) {
                let buf = Uint8Array::from(session_bin::encode(&l.session).as_slice()).buffer();
                let msg = Object::new();
                set(&msg, "kind", &JsValue::from_str("adopt"));
                set(&msg, "data", &buf);
                link.send(msg.into(), Some(Array::of1(&buf)));
            }
        }
        // A cancel goes back to the summary on screen, if any; else the page is idle.
        self.state = if self.has_summary() {
            State::Ready
        } else {
            self.loaded = None;
            State::Idle
        };
        self.moment = None;
        self.phase = "cancelled".into();
    }

    fn handle(&mut self, msg: Msg) {
        match msg {
            Msg::Ready => {
                if let Some(l) = &mut self.link {
                    l.on_ready();
                }
            }
            Msg::Download(done, total) => {
                if self.state == State::Loading {
                    self.progress = total.map_or(0.0, |t| if t > 0.0 { done / t } else { 0.0 });
                }
            }
            Msg::Progress { phase, done, total } => {
                let label = match phase.as_str() {
                    "reading" => "reading snapshots",
                    "graph" => "building the dependency graph",
                    _ => "summarizing",
                };
                if label != self.phase {
                    self.phase = label.to_string();
                    self.phase_started = now_ms();
                }
                self.state = if phase == "reading" {
                    State::Loading
                } else {
                    State::Summarizing
                };
                self.progress = if total > 0.0 { done / total } else { 0.0 };
                // Each phase is announced as it starts, even one shorter than a frame.
                self.publish_status();
            }
            Msg::Session { data, info } => match session_bin::decode(&data) {
                Ok(session) => {
                    let v: serde_json::Value = serde_json::from_str(&info).unwrap_or_default();
                    self.read_seconds = v["seconds"].as_f64();
                    let name = session
                        .snapshots
                        .first()
                        .map(|s| s.name.clone())
                        .unwrap_or_default();
                    self.incoming = Some(Loaded {
                        name,
                        session,
                        summary: None,
                    });
                    self.state = State::Summarizing;
                }
                Err(e) => self.set_error(e.to_string()),
            },
            Msg::Summary { json, seconds } => {
                self.arrived = Some((json, seconds));
                self.state = State::Summarizing;
                self.phase = "building the levels of detail".into();
                self.phase_started = now_ms();
                self.progress = 0.0;
                self.publish_status();
            }
            Msg::Error(e) => self.set_error(e),
            Msg::Open(name, files) => self.open(name, files),
            Msg::Downloaded(token, name, files) => {
                if token == self.load_token {
                    if files.is_empty() {
                        // `name` is the download's error.
                        self.set_error(name);
                    } else {
                        self.open(name, files);
                    }
                }
            }
            Msg::Notice(text) => self.notice = Some((text, now_ms())),
        }
    }

    /// Turns the summary that arrived into levels, and shows it: a new session replaces
    /// the one on screen only now.
    fn finish_summary(&mut self, json: String, seconds: f64) {
        self.worker_seconds = Some(seconds);
        let fresh = self.incoming.is_some();
        let keep_simplify = self
            .loaded
            .as_ref()
            .and_then(|l| l.summary.as_ref())
            .map(|s| s.view.simplify)
            .unwrap_or(true);
        let Some(loaded) = self.incoming.as_mut().or(self.loaded.as_mut()) else {
            return;
        };
        match parse_summary(&json, loaded.session.num_deltas()) {
            Ok(levels) => {
                let index = ReplayIndex::new(&loaded.session, &levels);
                let mut view = ViewState::new(&levels, keep_simplify);
                // A re-summarize keeps the level and the moment on screen.
                if let Some(m) = self.moment.take().filter(|_| !fresh) {
                    view.go_to(&levels, m);
                }
                loaded.summary = Some(ViewSummary {
                    levels,
                    json,
                    index,
                    view,
                    marks: HashMap::new(),
                    global_max: HashMap::new(),
                });
                if fresh {
                    self.loaded = self.incoming.take();
                    self.frame_pending = true;
                    self.camera = OrbitCamera::default();
                }
                self.generation += 1;
                self.state = State::Ready;
                self.phase = "ready".into();
                self.progress = 1.0;
            }
            Err(e) => self.set_error(e),
        }
    }

    /// Frames what is drawn: the model fills the view (the step's changes are on it).
    fn frame_drawn(&mut self) {
        self.framed += 1;
        let pts: Vec<glam::Vec3> = self.drawn.iter().map(|v| glam::Vec3::from(v.pos)).collect();
        self.camera.frame_points(&pts, self.view_aspect, 0.9);
    }

    fn status_object(&self) -> JsValue {
        let o = Object::new();
        set(&o, "state", &JsValue::from_str(self.state.name()));
        set(
            &o,
            "progress",
            &JsValue::from_f64(self.progress.clamp(0.0, 1.0)),
        );
        set(
            &o,
            "error",
            &self
                .error
                .as_deref()
                .map(JsValue::from_str)
                .unwrap_or(JsValue::NULL),
        );
        set(&o, "phase", &JsValue::from_str(&self.phase));
        set(&o, "job", &JsValue::from_f64(self.job as f64));
        for (k, v) in [
            ("meshVersion", self.mesh_version),
            ("drawnVersion", self.drawn_version),
            ("framed", self.framed),
            ("edgeSegments", self.edge_segments as u64),
            ("stepAdded", self.step_counts.0 as u64),
            ("stepDeleted", self.step_counts.1 as u64),
        ] {
            set(&o, k, &JsValue::from_f64(v as f64));
        }
        set(
            &o,
            "rescale",
            &JsValue::from_str(if self.global_rescale {
                "level"
            } else {
                "local"
            }),
        );
        set(&o, "renderer", &JsValue::from_str(&self.renderer));
        for (k, v) in [
            ("wireframe", self.wireframe),
            ("highlight", self.highlight),
            ("strokes", self.strokes),
            ("before", self.before),
            ("legend", self.legend_open),
            ("dropTarget", self.drop_hover),
            ("settingsOpen", self.page.side_panel || self.settings_open),
            ("sidePanel", self.page.side_panel),
            ("fullscreen", self.fullscreen),
            ("fromInitial", self.from_initial),
        ] {
            set(&o, k, &JsValue::from_bool(v));
        }
        set(
            &o,
            "notice",
            &self
                .notice
                .as_ref()
                .map(|(t, _)| JsValue::from_str(t))
                .unwrap_or(JsValue::NULL),
        );
        let w = Array::new();
        for v in self.weights.values.0 {
            w.push(&JsValue::from_f64(v));
        }
        set(&o, "weights", &w);
        let (snaps, levels) = match &self.loaded {
            Some(l) => (
                l.session.num_deltas() as f64,
                l.summary
                    .as_ref()
                    .map_or(0.0, |s| s.levels.num_levels() as f64),
            ),
            None => (0.0, 0.0),
        };
        set(&o, "snapshots", &JsValue::from_f64(snaps));
        set(&o, "levels", &JsValue::from_f64(levels));
        set(&o, "faces", &JsValue::from_f64(self.mesh_faces as f64));
        if let Some(s) = self.loaded.as_ref().and_then(|l| l.summary.as_ref()) {
            set(
                &o,
                "level",
                &JsValue::from_f64(s.view.rows[s.view.row] as f64),
            );
            set(&o, "step", &JsValue::from_f64(s.view.step as f64));
        }
        set(
            &o,
            "selectToFrameMs",
            &self
                .select_to_frame_ms
                .map(JsValue::from_f64)
                .unwrap_or(JsValue::NULL),
        );
        set(
            &o,
            "strokeSegments",
            &JsValue::from_f64(self.stroke_segments as f64),
        );
        let cam = Object::new();
        set(&cam, "yaw", &JsValue::from_f64(self.camera.yaw as f64));
        set(&cam, "pitch", &JsValue::from_f64(self.camera.pitch as f64));
        set(
            &cam,
            "distance",
            &JsValue::from_f64(self.camera.distance as f64),
        );
        let (lo, hi) = self.camera.distance_limits();
        set(&cam, "minDistance", &JsValue::from_f64(lo as f64));
        set(&cam, "maxDistance", &JsValue::from_f64(hi as f64));
        set(
            &cam,
            "modelRadius",
            &JsValue::from_f64(self.camera.model_radius as f64),
        );
        set(&o, "camera", &cam);
        set(
            &o,
            "meshBuildMs",
            &self
                .mesh_build_ms
                .map(JsValue::from_f64)
                .unwrap_or(JsValue::NULL),
        );
        set(
            &o,
            "workerSummarizeSeconds",
            &self
                .worker_seconds
                .map(JsValue::from_f64)
                .unwrap_or(JsValue::NULL),
        );
        set(
            &o,
            "workerReadSeconds",
            &self
                .read_seconds
                .map(JsValue::from_f64)
                .unwrap_or(JsValue::NULL),
        );
        o.into()
    }

    fn publish_status(&mut self) {
        let obj = self.status_object();
        let key = format!(
            "{}|{}|{:?}|{}",
            self.state.name(),
            self.phase,
            self.error,
            self.job
        );
        let mut b = self.bridge.borrow_mut();
        b.status = Some(obj.clone());
        let layout = Object::new();
        if let Some(r) = self.timeline_rect {
            set(&layout, "timeline", &rect_js(r));
        }
        if let Some(r) = self.addon_button {
            set(&layout, "addonButton", &rect_js(r));
        }
        if let Some(r) = self.view_rect {
            let v = rect_js(r);
            // Also as {x, y, w, h}.
            set(
                &v.clone().unchecked_into(),
                "w",
                &JsValue::from_f64(r.width() as f64),
            );
            set(
                &v.clone().unchecked_into(),
                "h",
                &JsValue::from_f64(r.height() as f64),
            );
            set(&layout, "view", &v);
        }
        for (name, r) in &self.controls {
            set(&layout, name, &rect_js(*r));
        }
        let rows = Array::new();
        for (k, r) in &self.timeline_rows {
            let o = rect_js(*r);
            set(
                &o.clone().unchecked_into(),
                "level",
                &JsValue::from_f64(*k as f64),
            );
            rows.push(&o);
        }
        set(&layout, "rows", &rows);
        b.layout = Some(layout.into());
        drop(b);
        if key != self.last_status {
            self.last_status = key;
            let text = match &self.error {
                Some(e) => format!("error: {e}"),
                None => format!("{}: {}", self.state.name(), self.phase),
            };
            if let Some(el) = window()
                .document()
                .and_then(|d| d.get_element_by_id("status-line"))
            {
                el.set_text_content(Some(&text));
            }
            let init = web_sys::CustomEventInit::new();
            init.set_detail(&obj);
            if let Ok(ev) =
                web_sys::CustomEvent::new_with_event_init_dict("threedflow-status", &init)
            {
                let _ = window().dispatch_event(&ev);
            }
        }
    }

    fn ensure_mesh(&mut self) {
        let Some(loaded) = &mut self.loaded else {
            return;
        };
        let Some(s) = &mut loaded.summary else { return };
        let node = s.view.selected(&s.levels);
        let key = MeshKey {
            node,
            strokes: self.strokes,
            before: self.before,
            highlight: self.highlight,
            global: self.global_rescale,
            wireframe: self.wireframe,
            generation: self.generation,
        };
        if self.mesh_key == Some(key) {
            return;
        }
        let t0 = now_ms();
        let session = &loaded.session;
        // The step's change over its shown span (a step holding the initial mesh is
        // shown against it), with its highlight marks, cached per node.
        let marks_of = |levels: &Levels, index: &ReplayIndex, t: u32| {
            let sp = shown_span(levels, t);
            let d = span_delta(session, levels, index, sp.lo, sp.hi);
            let m = step_mesh::step_marks(session, &d);
            Rc::new((d, m))
        };
        let entry = s
            .marks
            .entry(node)
            .or_insert_with(|| marks_of(&s.levels, &s.index, node))
            .clone();
        let global_max = if self.global_rescale && self.highlight {
            let row = s.view.row;
            let nodes = s.view.row_nodes(&s.levels, row).to_vec();
            let (levels, index, marks) = (&s.levels, &s.index, &mut s.marks);
            Some(*s.global_max.entry(row).or_insert_with(|| {
                nodes
                    .iter()
                    .map(|&t| {
                        let e = marks.entry(t).or_insert_with(|| marks_of(levels, index, t));
                        step_mesh::max_magnitude(&e.1)
                    })
                    .fold(0.0, f64::max)
            }))
        } else {
            None
        };
        let span = shown_span(&s.levels, node);
        self.from_initial = span.from_initial;
        let mesh = step_mesh::build(
            session,
            &s.index,
            span,
            &entry.0,
            &entry.1,
            StepView {
                before: self.before,
                highlight: self.highlight,
                global_max,
                wireframe: self.wireframe,
            },
        );
        self.mesh_faces = mesh.faces;
        self.mesh_version += 1;
        self.edge_segments = mesh.edges.len() / 2;
        self.step_counts = (entry.0.added.len(), entry.0.deleted.len());
        let lines = if self.strokes {
            step_mesh::stroke_lines(session, &s.levels, node)
        } else {
            Vec::new()
        };
        self.stroke_segments = lines.len() / 2;
        self.drawn = Arc::new(mesh.vertices);
        if let Ok(mut p) = self.pending.lock() {
            *p = Some(mesh_renderer::Upload {
                version: self.mesh_version,
                triangles: self.drawn.clone(),
                lines: Arc::new(lines),
                edges: Arc::new(mesh.edges),
            });
        }
        self.mesh_key = Some(key);
        self.mesh_build_ms = Some(now_ms() - t0);
        if self.select_started.is_none() {
            self.select_started = Some(t0);
        }
        if std::mem::take(&mut self.frame_pending) {
            self.frame_drawn();
        }
    }

    fn apply(&mut self, cmd: Command) {
        if let Some(s) = self.loaded.as_mut().and_then(|l| l.summary.as_mut()) {
            s.view.apply(&s.levels, cmd);
        }
    }
}

fn rect_js(r: Rect) -> JsValue {
    let o = Object::new();
    for (k, v) in [
        ("x", r.min.x),
        ("y", r.min.y),
        ("width", r.width()),
        ("height", r.height()),
    ] {
        set(&o, k, &JsValue::from_f64(v as f64));
    }
    o.into()
}

/// The levels of a summary file from the worker (read back with serde: a malformed field
/// is an error that reaches the page).
fn parse_summary(json: &str, n: usize) -> Result<Levels, String> {
    crate::io::summary_json::SummaryFile::parse(json)
        .and_then(|f| f.levels(n))
        .map_err(|e| format!("the summary from the worker is unusable: {e}; reload the page"))
}

async fn download(
    url: &str,
    signal: Option<web_sys::AbortSignal>,
    inbox: &Inbox,
    ctx: &egui::Context,
) -> Result<Vec<u8>, String> {
    use wasm_bindgen_futures::JsFuture;
    let fail = |e: JsValue| {
        format!(
            "could not download {url}: {} (a network error, or the server does not allow cross-origin requests: CORS)",
            e.as_string().or_else(|| get(&e, "message").as_string()).unwrap_or_default()
        )
    };
    let init = web_sys::RequestInit::new();
    init.set_signal(signal.as_ref());
    let resp: web_sys::Response = JsFuture::from(window().fetch_with_str_and_init(url, &init))
        .await
        .map_err(fail)?
        .unchecked_into();
    if !resp.ok() {
        return Err(format!(
            "could not download {url}: the server answered {} {}",
            resp.status(),
            resp.status_text()
        ));
    }
    let total = resp
        .headers()
        .get("content-length")
        .ok()
        .flatten()
        .and_then(|s| s.parse::<f64>().ok());
    let Some(body) = resp.body() else {
        let buf = JsFuture::from(resp.array_buffer().map_err(fail)?)
            .await
            .map_err(fail)?;
        return Ok(Uint8Array::new(&buf).to_vec());
    };
    let reader: web_sys::ReadableStreamDefaultReader = body.get_reader().unchecked_into();
    let mut out = Vec::new();
    loop {
        let chunk = JsFuture::from(reader.read()).await.map_err(fail)?;
        if get(&chunk, "done").as_bool().unwrap_or(true) {
            break;
        }
        let v = Uint8Array::new(&get(&chunk, "value"));
        out.extend(v.to_vec());
        inbox
            .borrow_mut()
            .push_back(Msg::Download(out.len() as f64, total));
        ctx.request_repaint_after(std::time::Duration::from_millis(200));
    }
    Ok(out)
}

fn install_js_api(
    bridge: &Rc<RefCell<Bridge>>,
    ctx: &egui::Context,
) -> Vec<Closure<dyn FnMut(JsValue)>> {
    let api = Object::new();
    let (b, c) = (bridge.clone(), ctx.clone());
    let load = Closure::<dyn FnMut(JsValue)>::new(move |url: JsValue| {
        if let Some(u) = url.as_string() {
            b.borrow_mut().load_requests.push(u);
            c.request_repaint();
        }
    });
    let b = bridge.clone();
    let status = Closure::<dyn FnMut() -> JsValue>::new(move || {
        b.borrow().status.clone().unwrap_or(JsValue::NULL)
    });
    let b = bridge.clone();
    let layout = Closure::<dyn FnMut() -> JsValue>::new(move || {
        b.borrow().layout.clone().unwrap_or(JsValue::NULL)
    });
    let (b, c) = (bridge.clone(), ctx.clone());
    let select =
        Closure::<dyn FnMut(JsValue, JsValue)>::new(move |level: JsValue, step: JsValue| {
            b.borrow_mut().select_requests.push((
                level.as_f64().unwrap_or(1.0) as usize,
                step.as_f64().unwrap_or(0.0) as usize,
            ));
            c.request_repaint();
        });
    set(&api, "load", load.as_ref());
    set(&api, "status", status.as_ref());
    set(&api, "layout", layout.as_ref());
    set(&api, "select", select.as_ref());
    let (b, c) = (bridge.clone(), ctx.clone());
    let cancel = Closure::<dyn FnMut()>::new(move || {
        b.borrow_mut().cancel_requested = true;
        c.request_repaint();
    });
    set(&api, "cancel", cancel.as_ref());
    cancel.forget();
    let (b, c) = (bridge.clone(), ctx.clone());
    let set_fn =
        Closure::<dyn FnMut(JsValue) -> JsValue>::new(move |v: JsValue| match settings_of(&v) {
            Ok(list) => {
                b.borrow_mut().settings.extend(list);
                c.request_repaint();
                JsValue::TRUE
            }
            Err(e) => {
                web_sys::console::error_1(&JsValue::from_str(&e));
                JsValue::from_str(&e)
            }
        });
    set(&api, "set", set_fn.as_ref());
    set_fn.forget();
    let (b, c) = (bridge.clone(), ctx.clone());
    let frame = Closure::<dyn FnMut()>::new(move || {
        b.borrow_mut().frame_requested = true;
        c.request_repaint();
    });
    set(&api, "frame", frame.as_ref());
    frame.forget();
    set(&window(), "threedflow", &api);
    status.forget();
    layout.forget();
    select.forget();
    // Wheel capture starts with a click into the canvas and ends when the page loses focus.
    let mut keep = vec![load];
    if let Some(canvas) = window()
        .document()
        .and_then(|d| d.get_element_by_id("threedflow_canvas"))
    {
        let down = Closure::<dyn FnMut(JsValue)>::new(|_| ENGAGED.store(true, Ordering::Relaxed));
        let _ =
            canvas.add_event_listener_with_callback("pointerdown", down.as_ref().unchecked_ref());
        keep.push(down);
    }
    let blur = Closure::<dyn FnMut(JsValue)>::new(|_| ENGAGED.store(false, Ordering::Relaxed));
    let _ = window().add_event_listener_with_callback("blur", blur.as_ref().unchecked_ref());
    keep.push(blur);
    keep
}

/// Offers `bytes` as a download named `name`; returns the name, or what went wrong.
fn save_bytes(name: &str, bytes: &[u8], mime: &str) -> Result<String, String> {
    let fail = |e: JsValue| format!("could not save {name}: {e:?}");
    let arr = Array::new();
    arr.push(&Uint8Array::from(bytes));
    let opts = web_sys::BlobPropertyBag::new();
    opts.set_type(mime);
    let blob = web_sys::Blob::new_with_u8_array_sequence_and_options(&arr, &opts).map_err(fail)?;
    let url = web_sys::Url::create_object_url_with_blob(&blob).map_err(fail)?;
    let doc = window()
        .document()
        .ok_or_else(|| format!("could not save {name}: no document"))?;
    let a: web_sys::HtmlAnchorElement = doc.create_element("a").map_err(fail)?.unchecked_into();
    a.set_href(&url);
    a.set_download(name);
    a.click();
    web_sys::Url::revoke_object_url(&url).map_err(fail)?;
    Ok(name.to_string())
}

fn pick_files(inbox: Inbox, ctx: egui::Context) {
    let Some(doc) = window().document() else {
        return;
    };
    let Ok(input) = doc.create_element("input") else {
        return;
    };
    let input: web_sys::HtmlInputElement = input.unchecked_into();
    input.set_type("file");
    input.set_multiple(true);
    input.set_accept(".zip,.obj,.gltf,.glb,.ply,.stl,.json");
    let inp = input.clone();
    let on_change = Closure::<dyn FnMut(JsValue)>::new(move |_| {
        let Some(files) = inp.files() else { return };
        let list: Vec<web_sys::File> = (0..files.length()).filter_map(|i| files.get(i)).collect();
        let (inbox, ctx) = (inbox.clone(), ctx.clone());
        wasm_bindgen_futures::spawn_local(async move {
            let mut out = Vec::new();
            for f in list {
                match wasm_bindgen_futures::JsFuture::from(f.array_buffer()).await {
                    Ok(buf) => out.push((f.name(), Uint8Array::new(&buf).to_vec())),
                    Err(_) => {
                        inbox
                            .borrow_mut()
                            .push_back(Msg::Error(format!("{}: could not be read", f.name())));
                        return;
                    }
                }
            }
            if !out.is_empty() {
                let name = if out.len() == 1 {
                    out[0].0.clone()
                } else {
                    format!("{} files", out.len())
                };
                inbox.borrow_mut().push_back(Msg::Open(name, out));
                ctx.request_repaint();
            }
        });
    });
    input.set_onchange(Some(on_change.as_ref().unchecked_ref()));
    on_change.forget();
    input.click();
}

fn encode_png(img: &egui::ColorImage) -> Result<Vec<u8>, String> {
    let fail = |e: png::EncodingError| format!("could not encode the screenshot: {e}");
    let mut out = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut out, img.size[0] as u32, img.size[1] as u32);
        enc.set_color(png::ColorType::Rgba);
        enc.set_depth(png::BitDepth::Eight);
        let mut w = enc.write_header().map_err(fail)?;
        w.write_image_data(img.as_raw()).map_err(fail)?;
    }
    Ok(out)
}

const ACCENT: Color32 = Color32::from_rgb(theme::ACCENT[0], theme::ACCENT[1], theme::ACCENT[2]);

/// The page's own address without `embed=1`, for the embed's link to the full page.
fn full_page_url() -> String {
    let loc = window().location();
    let href = loc.href().unwrap_or_default();
    match web_sys::Url::new(&href) {
        Ok(u) => {
            u.search_params().delete("embed");
            u.href()
        }
        Err(_) => href,
    }
}

fn color_of(c: [f32; 4]) -> Color32 {
    let b = |v: f32| (v.clamp(0.0, 1.0) * 255.0).round() as u8;
    Color32::from_rgb(b(c[0]), b(c[1]), b(c[2]))
}

/// What the colours mean.
fn legend_ui(ui: &mut egui::Ui) {
    ui.spacing_mut().interact_size.y = 16.0;
    ui.spacing_mut().item_spacing.y = 2.0;
    let swatch = |ui: &mut egui::Ui, c: [f32; 4], text: &str| {
        ui.horizontal(|ui| {
            let (r, _) = ui.allocate_exact_size(Vec2::splat(12.0), Sense::hover());
            ui.painter().rect_filled(r, 2.0, color_of(c));
            ui.label(text);
        });
    };
    ui.strong("What the colours mean");
    swatch(
        ui,
        step_mesh::GOLD,
        "Moved: the brighter, the farther it moved",
    );
    swatch(ui, step_mesh::OUTLINE, "Outline of the faces the step made");
    swatch(ui, step_mesh::ADDED, "Added where nothing was removed");
    swatch(
        ui,
        step_mesh::DELETED,
        "Removed (Before; outlined in After)",
    );
    ui.label("Brush strokes:");
    for (brush, text) in [
        ("draw", "draw, clay, inflate, layer"),
        ("smooth", "smooth"),
        ("crease", "crease, pinch"),
        ("grab", "grab, snake hook, thumb"),
        ("other", "other brushes"),
    ] {
        swatch(ui, step_mesh::brush_color(brush), text);
    }
}

impl ThreeFlowApp {
    fn busy(&self) -> bool {
        matches!(self.state, State::Loading | State::Summarizing)
    }

    fn top_bar(&mut self, ui: &mut egui::Ui) {
        ui.horizontal_wrapped(|ui| {
            ui.strong("3DFlow");
            if let Some(l) = &self.loaded {
                ui.label(format!(
                    "{} · {}",
                    l.name.split('/').next().unwrap_or(""),
                    count(l.session.num_deltas(), "snapshot")
                ));
            }
            let open = ui
                .button("Open…")
                .on_hover_text("Open a zip of snapshots, or several snapshot files");
            self.controls.push(("openButton", open.rect));
            if open.clicked() {
                pick_files(self.inbox.clone(), ui.ctx().clone());
            }
            if !self.page.side_panel && !self.embed {
                let r = ui
                    .toggle_value(&mut self.settings_open, "☰ Settings")
                    .on_hover_text("Show or hide the settings");
                self.controls.push(("settingsButton", r.rect));
            }
            match self.state {
                State::Loading | State::Summarizing => {
                    let elapsed = (now_ms() - self.phase_started) / 1000.0;
                    let eta = if self.progress > 0.02 {
                        elapsed * (1.0 - self.progress) / self.progress
                    } else {
                        f64::NAN
                    };
                    let text = if eta.is_finite() {
                        format!(
                            "{} {:.0}% · {:.0} s left",
                            self.phase,
                            self.progress * 100.0,
                            eta.ceil()
                        )
                    } else {
                        format!("{} {:.0}%", self.phase, self.progress * 100.0)
                    };
                    let w = ui.available_width().clamp(120.0, 300.0);
                    ui.add(
                        egui::ProgressBar::new(self.progress as f32)
                            .desired_width(w)
                            .text(text),
                    );
                    let c = ui
                        .button("Cancel")
                        .on_hover_text("Stop; the session on screen stays");
                    self.controls.push(("cancelButton", c.rect));
                    if c.clicked() {
                        self.cancel();
                    }
                }
                State::Ready => {
                    ui.label(format!("{} on screen", count(self.mesh_faces, "face")));
                }
                _ => {}
            }
            if let Some((text, at)) = &self.notice {
                if now_ms() - at < 5000.0 {
                    ui.colored_label(ACCENT, text);
                } else {
                    self.notice = None;
                }
            }
        });
        if let Some(e) = self.error.clone() {
            egui::Frame::new()
                .fill(rgb(theme::ERROR_BG))
                .inner_margin(6.0)
                .show(ui, |ui| {
                    ui.horizontal_wrapped(|ui| {
                        ui.colored_label(rgb(theme::ERROR_TEXT), format!("⚠ {e}"));
                        if ui.button("Dismiss").clicked() {
                            self.error = None;
                            self.state = if self.has_summary() {
                                State::Ready
                            } else {
                                State::Idle
                            };
                        }
                        if !self.has_summary() {
                            let demo = ui.button("Open the demo session");
                            self.controls.push(("demoButton", demo.rect));
                            if demo.clicked() {
                                self.load_url(DEMO.into(), &ui.ctx().clone());
                            }
                        }
                    });
                });
        }
        if !self.embed && !self.busy() {
            ui.add(
                egui::Label::new(
                    egui::RichText::new(
                        "A sculpting session, summarized: pick a row of the timeline to see \
                         the session in fewer or more steps.",
                    )
                    .weak(),
                )
                .wrap(),
            );
        }
    }

    fn settings_ui(&mut self, ui: &mut egui::Ui) {
        let has = self.has_summary();
        let busy = self.busy();
        ui.heading("Settings");
        ui.label(weights::HEADING)
            .on_hover_text(weights::HEADING_TOOLTIP);
        for k in 0..4 {
            let info = weights::WEIGHTS[k];
            ui.horizontal(|ui| {
                let field = ui
                    .add_enabled(
                        has,
                        egui::TextEdit::singleline(&mut self.weights.text[k]).desired_width(44.0),
                    )
                    .on_hover_text(info.tooltip);
                if k == 1 {
                    self.controls.push(("weightField1", field.rect));
                }
                ui.add(egui::Label::new(info.label).wrap())
                    .on_hover_text(info.tooltip);
                // Committed on Enter or when the field loses focus; never while typing
                // or dragging across it.
                if field.lost_focus() && self.weights.commit(k).is_some() {
                    self.resummarize_pending = true;
                }
            });
            if let Some(e) = &self.weights.errors[k] {
                ui.colored_label(rgb(theme::ERROR_TEXT), e);
            }
        }
        ui.horizontal_wrapped(|ui| {
            if ui
                .add_enabled(has && !busy, egui::Button::new("Re-summarize"))
                .on_hover_text("Summarize the session again with these weights")
                .clicked()
            {
                self.resummarize();
            }
            if ui
                .add_enabled(has, egui::Button::new("Default weights"))
                .on_hover_text("The paper's weights: 2, 1, 4, 14")
                .clicked()
                && self.weights.reset().is_some()
            {
                self.resummarize_pending = true;
            }
        });
        ui.separator();
        let mut simplify = self
            .loaded
            .as_ref()
            .and_then(|l| l.summary.as_ref())
            .map(|s| s.view.simplify)
            .unwrap_or(true);
        if ui
            .add_enabled(has, egui::Checkbox::new(&mut simplify, "Fewer rows"))
            .on_hover_text(
                "Offer every level of 1–20 steps, the odd ones to 49, and every edit, half, \
                 a quarter… of them; off: every level",
            )
            .changed()
        {
            self.apply(Command::SetSimplify(simplify));
        }
        ui.checkbox(&mut self.highlight, "Highlight changes")
            .on_hover_text("Colour what the selected step changed");
        ui.checkbox(&mut self.wireframe, "Wireframe")
            .on_hover_text("Draw every edge, the step's new faces' edges in gold");
        ui.checkbox(&mut self.strokes, "Brush strokes")
            .on_hover_text("Strokes recorded in the sidecars of the steps shown");
        ui.horizontal_wrapped(|ui| {
            ui.label("Colour strength")
                .on_hover_text("How far a face moved, relative to the largest move of…");
            ui.radio_value(&mut self.global_rescale, false, "this step")
                .on_hover_text("…the selected step");
            ui.radio_value(&mut self.global_rescale, true, "this level")
                .on_hover_text("…every step of the selected level");
        });
        ui.horizontal(|ui| {
            ui.label("Shading");
            ui.radio_value(&mut self.matcap, false, "lit");
            ui.radio_value(&mut self.matcap, true, "matcap");
        });
        ui.separator();
        let json = self
            .loaded
            .as_ref()
            .and_then(|l| l.summary.as_ref())
            .map(|s| s.json.clone());
        let export = ui
            .add_enabled(json.is_some(), egui::Button::new("Export summary.json"))
            .on_hover_text("The summary as data: merges, levels, the order of every level");
        self.controls.push(("exportButton", export.rect));
        if export.clicked() {
            if let Some(j) = json {
                self.report(save_bytes("summary.json", j.as_bytes(), "application/json"));
            }
        }
        let addon = ui.button("Blender recorder add-on").on_hover_text(
            "Record your own sessions: install this zip in Blender \
             (Edit › Preferences › Add-ons › Install), then Start in the 3DFlow sidebar tab",
        );
        self.addon_button = Some(addon.rect);
        if addon.clicked() {
            self.report(save_bytes(
                "threedflow_recorder.zip",
                crate::io::addon::addon_zip(),
                "application/zip",
            ));
        }
        ui.separator();
        ui.small(format!("renderer: {}", self.renderer));
        ui.small("Files never leave this computer.");
    }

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

    fn view_ui(&mut self, ui: &mut egui::Ui) {
        let (rect, resp) = ui.allocate_exact_size(ui.available_size(), Sense::click_and_drag());
        self.view_rect = Some(rect);
        self.view_aspect = rect.width() / rect.height().max(1.0);
        if resp.clicked() || resp.drag_started() {
            ENGAGED.store(true, Ordering::Relaxed);
        }
        let (multi, scroll, shift) =
            ui.input(|i| (i.multi_touch(), i.smooth_scroll_delta, i.modifiers.shift));
        if let Some(t) = multi {
            self.camera.zoom(1.0 / t.zoom_delta.max(1e-3));
            self.camera.pan(
                t.translation_delta.x / rect.height(),
                t.translation_delta.y / rect.height(),
            );
        } else if resp.dragged_by(egui::PointerButton::Primary) && !shift {
            let d = resp.drag_delta();
            self.camera.orbit(d.x * 0.01, d.y * 0.01);
        } else if resp.dragged_by(egui::PointerButton::Secondary)
            || resp.dragged_by(egui::PointerButton::Middle)
            || (resp.dragged() && shift)
        {
            let d = resp.drag_delta();
            self.camera.pan(d.x / rect.height(), d.y / rect.height());
        }
        if resp.hovered() && ENGAGED.load(Ordering::Relaxed) && scroll.y != 0.0 {
            self.camera.zoom((-scroll.y * 0.002).exp());
        }
        let uniforms = MeshUniforms {
            clip_from_world: self
                .camera
                .clip_from_world(self.view_aspect)
                .to_cols_array_2d(),
            view_from_world: self.camera.view_from_world().to_cols_array_2d(),
            params: [if self.matcap { 1.0 } else { 0.0 }, 0.0, 0.0, 0.0],
        };
        ui.painter().rect_filled(rect, 0.0, rgb(theme::VIEW_BG));
        ui.painter().add(egui_wgpu::Callback::new_paint_callback(
            rect,
            MeshCallback {
                uniforms,
                pending: self.pending.clone(),
            },
        ));
        let has = self.has_summary();
        // Overlay buttons, wrapping on narrow views.
        let mut child = ui.new_child(
            egui::UiBuilder::new()
                .max_rect(rect.shrink(8.0))
                .layout(egui::Layout::left_to_right(egui::Align::Min).with_main_wrap(true)),
        );
        let frame = child
            .add_enabled(has, egui::Button::new("Frame"))
            .on_hover_text("Fit the model to the view");
        self.controls.push(("frameButton", frame.rect));
        if frame.clicked() {
            self.frame_drawn();
        }
        if child
            .add_enabled(has, egui::Button::new("Reset"))
            .on_hover_text("Back to the first direction of view, keeping the zoom")
            .clicked()
        {
            let d = self.camera;
            self.camera = OrbitCamera {
                target: d.target,
                distance: d.distance,
                model_radius: d.model_radius,
                ..OrbitCamera::default()
            };
        }
        child.add_enabled_ui(has, |ui| {
            ui.selectable_value(&mut self.before, false, "After")
                .on_hover_text("The mesh after the selected step");
            ui.selectable_value(&mut self.before, true, "Before")
                .on_hover_text("The mesh before the selected step, what it removes in red");
        });
        let fs = child
            .button(if self.fullscreen {
                "Exit fullscreen"
            } else {
                "Fullscreen"
            })
            .on_hover_text("Show only the 3D view, on the whole screen (Esc leaves)");
        self.controls.push(("fullscreenButton", fs.rect));
        if fs.clicked() {
            toggle_fullscreen(self.fullscreen);
        }
        let shot = child
            .add_enabled(has, egui::Button::new("Screenshot"))
            .on_hover_text("Save the 3D view as a PNG");
        self.controls.push(("screenshotButton", shot.rect));
        if shot.clicked() {
            self.screenshot(child.ctx(), rect);
        }
        let legend = child
            .toggle_value(&mut self.legend_open, "Legend")
            .on_hover_text("What the colours mean");
        self.controls.push(("legendButton", legend.rect));
        if self.legend_open {
            egui::Area::new(egui::Id::unique("legend"))
                .fixed_pos(rect.left_bottom() + Vec2::new(8.0, -8.0))
                .pivot(egui::Align2::LEFT_BOTTOM)
                .interactable(false)
                .show(ui.ctx(), |ui| {
                    egui::Frame::popup(ui.style()).show(ui, legend_ui);
                });
        }
        if self.embed {
            let link = egui::Area::new(egui::Id::unique("embed-title"))
                .fixed_pos(rect.right_top() + Vec2::new(-8.0, 8.0))
                .pivot(egui::Align2::RIGHT_TOP)
                .show(ui.ctx(), |ui| {
                    egui::Frame::popup(ui.style()).show(ui, |ui| {
                        ui.add(
                            egui::Hyperlink::from_label_and_url("3DFlow ↗", full_page_url())
                                .open_in_new_tab(true),
                        )
                        .on_hover_text("Open this summary on its own page, with the settings");
                    });
                });
            self.controls.push(("fullPageLink", link.response.rect));
            if !ENGAGED.load(Ordering::Relaxed) && has {
                ui.painter().text(
                    rect.center_bottom() - Vec2::new(0.0, 14.0),
                    egui::Align2::CENTER_BOTTOM,
                    "Click to interact: drag to orbit, wheel to zoom",
                    egui::FontId::proportional(14.0),
                    rgb(theme::TEXT),
                );
            }
        }
        if self.loaded.is_none() && matches!(self.state, State::Idle | State::Error) {
            ui.painter().text(
                rect.center(),
                egui::Align2::CENTER_CENTER,
                "Drop a zip of snapshots (or several snapshot files) here",
                egui::FontId::proportional(18.0),
                rgb(theme::TEXT),
            );
        }
    }

    /// Saves the 3D view as a PNG in the frame this requests, and says so.
    fn screenshot(&mut self, ctx: &egui::Context, view: Rect) {
        self.screenshot_pending = true;
        let notices = self.notices.clone();
        let ppp = ctx.pixels_per_point();
        let repaint = ctx.clone();
        ctx.send_viewport_cmd(egui::ViewportCommand::Screenshot(
            egui::ScreenshotCallback::new(move |img| {
                let shot = img.region(&view, Some(ppp));
                let msg = encode_png(&shot)
                    .and_then(|png| save_bytes("3dflow.png", &png, "image/png"))
                    .map(|name| format!("saved {name} ({} × {})", shot.size[0], shot.size[1]))
                    .unwrap_or_else(|e| e);
                if let Ok(mut n) = notices.lock() {
                    n.push(msg);
                }
                repaint.request_repaint();
            }),
        ));
        // The screenshot is taken when the next frame is drawn, and read back once the GPU
        // is polled again (a later frame, on WebGL2): frames are asked for until it is
        // saved (see `screenshot_pending`).
        ctx.request_repaint();
    }

    fn timeline_ui(&mut self, ui: &mut egui::Ui) {
        // Fill the panel, so that it keeps its size (a panel takes its content's).
        ui.set_min_height(ui.max_rect().height());
        let Some(loaded) = &mut self.loaded else {
            ui.label(if self.busy() {
                "Opening the session…"
            } else {
                "No session yet: drop a zip of snapshots on the page, or use Open…"
            });
            return;
        };
        let Some(s) = &mut loaded.summary else {
            ui.label("Summarizing…");
            return;
        };
        let mut cmds: Vec<Command> = Vec::new();
        let mut controls: Vec<(&'static str, Rect)> = Vec::new();
        ui.horizontal_wrapped(|ui| {
            let min = Vec2::splat(self.page.target);
            let play = ui
                .add(egui::Button::new(if s.view.playing { "Pause" } else { "Play" }).min_size(min))
                .on_hover_text("Play the steps of this level (space)");
            controls.push(("playButton", play.rect));
            if play.clicked() {
                cmds.push(Command::TogglePlay);
            }
            for (name, text, tip, cmd) in [
                ("firstStep", "|◀", "First step (Home)", Command::Home),
                ("prevStep", "◀", "Previous step (←)", Command::StepBy(-1)),
                ("nextStep", "▶", "Next step (→)", Command::StepBy(1)),
                ("lastStep", "▶|", "Last step (End)", Command::End),
                (
                    "coarser",
                    "▲",
                    "Fewer steps: coarser level (↑)",
                    Command::LevelBy(-1),
                ),
                (
                    "finer",
                    "▼",
                    "More steps: finer level (↓)",
                    Command::LevelBy(1),
                ),
            ] {
                let r = ui
                    .add(egui::Button::new(text).min_size(min))
                    .on_hover_text(tip);
                controls.push((name, r.rect));
                if r.clicked() {
                    cmds.push(cmd);
                }
            }
            if !self.page.side_panel {
                // On a phone the speed goes on a line of its own.
                ui.end_row();
                ui.spacing_mut().slider_width = 140.0;
            }
            let mut speed = s.view.speed;
            if !self.embed
                && ui
                    .add(
                        egui::Slider::new(&mut speed, 0.5..=30.0)
                            .logarithmic(true)
                            .text("steps/s"),
                    )
                    .changed()
            {
                cmds.push(Command::SetSpeed(speed));
            }
            let k = s.view.rows[s.view.row];
            let mut label = format!("Level {k} · step {} of {k}", s.view.step + 1);
            if self.from_initial {
                label.push_str(" · from the first snapshot");
            }
            ui.label(label);
            if self.page.side_panel {
                ui.small("←/→ step · ↑/↓ level · space play");
            }
        });
        let n = s.levels.num_levels();
        let sel_node = s.view.selected(&s.levels);
        let sel = s.levels.node(sel_node);
        let width = ui.available_width();
        let strip_h = 18.0;
        let label_w = 36.0;
        let mut rows_out = Vec::new();
        let rows = s.view.rows.clone();
        let selected_row = s.view.row;
        let caption = !self.embed;
        let caption_h = if caption {
            ui.text_style_height(&egui::TextStyle::Small) + 4.0
        } else {
            0.0
        };
        let max_h = (ui.available_height() - strip_h - caption_h - 8.0).max(40.0);
        let total_rect = ui.available_rect_before_wrap();
        // Scroll to the selection when it moved to another row or the rows' room changed.
        let scroll_to_sel = (s.view.row, max_h.round() as i32) != self.last_row;
        self.last_row = (s.view.row, max_h.round() as i32);
        // Rows 1 px apart.
        let spacing = 1.0;
        let rl = layout::rows_layout(rows.len(), max_h, spacing, selected_row, scroll_to_sel);
        let row_h = rl.row_h;
        // Row numbers at least 12 px tall: on thin rows, every few rows.
        let label_every = ((theme::MIN_TEXT_PX + 1.0) / (row_h + spacing))
            .ceil()
            .max(1.0) as usize;
        let mut area = egui::ScrollArea::vertical()
            .max_height(max_h)
            .auto_shrink([false, true]);
        if let Some(off) = rl.scroll_to {
            area = area.vertical_scroll_offset(off);
        }
        let item_spacing = ui.spacing().item_spacing.y;
        ui.spacing_mut().item_spacing.y = spacing;
        area.show_rows(ui, row_h, rows.len(), |ui, range| {
            for r in range {
                let (full, resp) = ui.allocate_exact_size(Vec2::new(width, row_h), Sense::click());
                let rect =
                    Rect::from_min_max(Pos2::new(full.left() + label_w, full.top()), full.max);
                if r % label_every == 0 {
                    ui.painter().text(
                        Pos2::new(full.left() + label_w - 4.0, full.center().y),
                        egui::Align2::RIGHT_CENTER,
                        rows[r].to_string(),
                        egui::FontId::monospace(theme::MIN_TEXT_PX),
                        rgb(theme::WEAK_TEXT),
                    );
                }
                rows_out.push((rows[r], rect));
                let p = ui.painter_at(rect);
                let is_sel_row = r == selected_row;
                p.rect_filled(
                    rect,
                    0.0,
                    if is_sel_row {
                        Color32::from_gray(60)
                    } else {
                        Color32::from_gray(38)
                    },
                );
                let nodes = s.view.row_nodes(&s.levels, r).to_vec();
                let x_of = |pos: u32| rect.left() + pos as f32 / n as f32 * rect.width();
                for (k, &t) in nodes.iter().enumerate() {
                    let node = s.levels.node(t);
                    let nr = Rect::from_min_max(
                        Pos2::new(x_of(node.lo), rect.top() + 1.0),
                        Pos2::new(x_of(node.hi), rect.bottom() - 1.0),
                    );
                    let inside = node.lo >= sel.lo && node.hi <= sel.hi;
                    let color = if is_sel_row && k == s.view.step {
                        ACCENT
                    } else if inside {
                        Color32::from_rgb(150, 120, 40)
                    } else {
                        Color32::from_gray(90)
                    };
                    p.rect_filled(nr, 0.0, color);
                    if nr.width() >= 3.0 {
                        p.line_segment(
                            [nr.left_top(), nr.left_bottom()],
                            Stroke::new(1.0, Color32::from_gray(20)),
                        );
                    }
                }
                if resp.clicked() {
                    if let Some(pos) = resp.interact_pointer_pos() {
                        let at = layout::position_at((pos.x - rect.left()) / rect.width(), n);
                        let runs: Vec<(u32, u32)> = nodes
                            .iter()
                            .map(|&t| {
                                let nd = s.levels.node(t);
                                (nd.lo, nd.hi)
                            })
                            .collect();
                        if let Some(step) = layout::step_at(&runs, at) {
                            cmds.push(Command::Select { row: r, step });
                        }
                    }
                }
            }
        });
        ui.spacing_mut().item_spacing.y = item_spacing;
        // Snapshots in recorded order that the selected step covers.
        let strip_tip = "Snapshots in recorded order held by the selected step (gold)";
        if caption {
            ui.horizontal(|ui| {
                ui.add_space(label_w);
                ui.small(strip_tip);
            });
        }
        let (strip_full, strip_resp) =
            ui.allocate_exact_size(Vec2::new(width, strip_h), Sense::hover());
        strip_resp.on_hover_text(strip_tip);
        let strip = Rect::from_min_max(
            Pos2::new(strip_full.left() + label_w, strip_full.top()),
            strip_full.max,
        );
        let p = ui.painter_at(strip);
        p.rect_filled(strip, 0.0, Color32::from_gray(25));
        let covered: std::collections::HashSet<u32> =
            s.levels.deltas(sel_node).iter().copied().collect();
        for d in 0..n as u32 {
            let x0 = strip.left() + d as f32 / n as f32 * strip.width();
            let x1 = strip.left() + (d + 1) as f32 / n as f32 * strip.width();
            let r = Rect::from_min_max(
                Pos2::new(x0, strip.top() + 3.0),
                Pos2::new(x1.max(x0 + 1.0), strip.bottom() - 3.0),
            );
            p.rect_filled(
                r,
                0.0,
                if covered.contains(&d) {
                    ACCENT
                } else {
                    Color32::from_gray(70)
                },
            );
        }
        p.rect_stroke(
            strip,
            0.0,
            Stroke::new(1.0, Color32::from_gray(80)),
            StrokeKind::Inside,
        );
        self.timeline_rect = Some(total_rect);
        self.timeline_rows = rows_out;
        self.controls.extend(controls);
        // Keys, unless a text field has focus.
        let typing = ui.ctx().memory(|m| m.focused().is_some());
        if !typing {
            ui.input(|i| {
                for (key, cmd) in [
                    (egui::Key::ArrowLeft, Command::StepBy(-1)),
                    (egui::Key::ArrowRight, Command::StepBy(1)),
                    (egui::Key::ArrowUp, Command::LevelBy(-1)),
                    (egui::Key::ArrowDown, Command::LevelBy(1)),
                    (egui::Key::Space, Command::TogglePlay),
                    (egui::Key::Home, Command::Home),
                    (egui::Key::End, Command::End),
                ] {
                    if i.key_pressed(key) {
                        cmds.push(cmd);
                    }
                }
            });
        }
        let dt = ui.input(|i| i.stable_dt) as f64;
        if s.view.playing {
            cmds.push(Command::Tick(dt));
            ui.ctx().request_repaint();
        }
        for c in cmds {
            s.view.apply(&s.levels, c);
        }
    }
}

/// Fullscreen on the canvas (the 3D view alone is then shown), or back.
fn toggle_fullscreen(on: bool) {
    let Some(doc) = window().document() else {
        return;
    };
    if on {
        doc.exit_fullscreen();
    } else if let Some(c) = doc.get_element_by_id("threedflow_canvas") {
        if let Err(e) = c.request_fullscreen() {
            warn(&format!("fullscreen refused: {e:?}"));
        }
    }
}

impl eframe::App for ThreeFlowApp {
    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        let ctx = ui.ctx().clone();
        let size = ctx.content_rect().size();
        let page = PageLayout::for_size(size.x, size.y, self.embed);
        if page.target != self.page.target {
            apply_style(&ctx, page.target);
        }
        self.page = page;
        self.controls.clear();
        let notes: Vec<String> = self
            .notices
            .lock()
            .map(|mut n| std::mem::take(&mut *n))
            .unwrap_or_default();
        for n in notes {
            self.screenshot_pending = false;
            self.handle(Msg::Notice(n));
        }
        if self.screenshot_pending {
            ctx.request_repaint_after(std::time::Duration::from_millis(30));
        }
        let (loads, selects, cancel, settings, frame) = {
            let mut b = self.bridge.borrow_mut();
            (
                std::mem::take(&mut b.load_requests),
                std::mem::take(&mut b.select_requests),
                std::mem::take(&mut b.cancel_requested),
                std::mem::take(&mut b.settings),
                std::mem::take(&mut b.frame_requested),
            )
        };
        // Framed once the selected step's mesh is built (below).
        self.frame_pending |= frame;
        for st in settings {
            match st {
                Setting::Before(v) => self.before = v,
                Setting::Wireframe(v) => self.wireframe = v,
                Setting::Highlight(v) => self.highlight = v,
                Setting::Strokes(v) => self.strokes = v,
                Setting::Legend(v) => self.legend_open = v,
                Setting::LevelRescale(v) => self.global_rescale = v,
            }
        }
        for u in loads {
            self.load_url(u, &ctx);
        }
        // After the loads, so that load() then cancel() in one go cancels that load, and
        // before the worker's messages, so that a cancel asked for while a result was on
        // its way wins over it.
        if cancel && self.busy() {
            self.cancel();
        }
        if let Some((json, seconds)) = self.arrived.take() {
            self.finish_summary(json, seconds);
        }
        let msgs: Vec<Msg> = self.inbox.borrow_mut().drain(..).collect();
        for m in msgs {
            self.handle(m);
        }
        if self.arrived.is_some() {
            ctx.request_repaint();
        }
        for (level, step) in selects {
            if let Some(s) = self.loaded.as_mut().and_then(|l| l.summary.as_mut()) {
                if let Some(row) = s.view.row_of_level(level) {
                    s.view.apply(&s.levels, Command::Select { row, step });
                }
            }
        }
        if self.resummarize_pending && !self.busy() && self.has_summary() {
            self.resummarize_pending = false;
            self.resummarize();
        }
        self.fullscreen = window()
            .document()
            .and_then(|d| d.fullscreen_element())
            .is_some();
        self.drop_hover = ui.input(|i| !i.raw.hovered_files.is_empty());
        // Dropped files.
        let dropped: Vec<egui::DroppedFileHandle> = ui.input(|i| i.raw.dropped_files.clone());
        if !dropped.is_empty() {
            let (inbox, c) = (self.inbox.clone(), ctx.clone());
            wasm_bindgen_futures::spawn_local(async move {
                let mut out = Vec::new();
                for f in dropped {
                    let name = f.path().display().to_string();
                    match f.bytes_async().await {
                        Ok(b) => out.push((name, b)),
                        Err(e) => {
                            inbox
                                .borrow_mut()
                                .push_back(Msg::Error(format!("{name}: could not be read ({e})")));
                            return;
                        }
                    }
                }
                let name = if out.len() == 1 {
                    out[0].0.clone()
                } else {
                    count(out.len(), "file")
                };
                inbox.borrow_mut().push_back(Msg::Open(name, out));
                c.request_repaint();
            });
        }
        if self.fullscreen {
            self.timeline_rows.clear();
            self.timeline_rect = None;
        } else {
            if !self.embed {
                egui::Panel::top("top").show(ui, |ui| self.top_bar(ui));
                if self.page.side_panel {
                    egui::Panel::right("settings")
                        .resizable(true)
                        .default_size(layout::SIDE_PANEL_W)
                        .show(ui, |ui| {
                            egui::ScrollArea::vertical().show(ui, |ui| self.settings_ui(ui));
                        });
                }
            } else if self.error.is_some() || self.busy() {
                egui::Panel::top("top").show(ui, |ui| self.top_bar(ui));
            }
            // One panel per arrangement, so that a change (a phone turned) takes the
            // new default height.
            let id = if self.embed {
                "timeline-embed"
            } else if self.page.side_panel {
                "timeline"
            } else {
                "timeline-narrow"
            };
            egui::Panel::bottom(id)
                .resizable(true)
                .min_size(self.page.timeline_min_h)
                .default_size(self.page.timeline_h)
                .max_size(size.y * 0.6)
                .show(ui, |ui| self.timeline_ui(ui));
        }
        egui::CentralPanel::no_frame().show(ui, |ui| self.view_ui(ui));
        if !self.page.side_panel && !self.embed && !self.fullscreen && self.settings_open {
            let mut open = true;
            let top = self.view_rect.map_or(48.0, |r| r.top() + 8.0);
            let max_h = self.view_rect.map_or(400.0, |r| r.height() - 16.0);
            let shown = egui::Window::new("Settings")
                .open(&mut open)
                .anchor(egui::Align2::RIGHT_TOP, Vec2::new(-8.0, top))
                .collapsible(false)
                .resizable(false)
                .default_width((size.x - 32.0).min(320.0))
                .max_height(max_h)
                .show(&ctx, |ui| {
                    egui::ScrollArea::vertical().show(ui, |ui| self.settings_ui(ui));
                });
            if let Some(r) = shown {
                self.controls.push(("settingsWindow", r.response.rect));
            }
            self.settings_open &= open;
        }
        if self.drop_hover {
            let p = ctx.layer_painter(egui::LayerId::new(
                egui::Order::Foreground,
                egui::Id::unique("drop-target"),
            ));
            let r = ctx.content_rect().shrink(6.0);
            p.rect_filled(r, 8.0, Color32::from_black_alpha(150));
            p.rect_stroke(r, 8.0, Stroke::new(4.0, ACCENT), StrokeKind::Inside);
            p.text(
                r.center(),
                egui::Align2::CENTER_CENTER,
                "Drop to open: a zip of snapshots, or several snapshot files",
                egui::FontId::proportional(20.0),
                rgb(theme::TEXT),
            );
        }
        let had = self.mesh_key;
        self.ensure_mesh();
        if self.frame_pending && self.has_summary() && self.mesh_key == had {
            self.frame_pending = false;
            self.frame_drawn();
            ctx.request_repaint();
        }
        if self.mesh_key != had {
            ctx.request_repaint();
        } else if let Some(t0) = self.select_started.take() {
            // The frame after the upload was requested has been drawn.
            self.select_to_frame_ms = Some(now_ms() - t0);
            self.drawn_version = self.mesh_version;
        }
        self.publish_status();
        if self.busy() {
            ctx.request_repaint_after(std::time::Duration::from_millis(200));
        }
        if self.notice.is_some() {
            ctx.request_repaint_after(std::time::Duration::from_millis(1000));
        }
    }
}

/// Starts the page on the canvas `threedflow_canvas`.
pub fn start() {
    console_error_panic_hook::set_once();
    let forced = param("renderer");
    let backends = match forced.as_deref() {
        Some("webgl") => wgpu::Backends::GL,
        Some("webgpu") => wgpu::Backends::BROWSER_WEBGPU,
        _ => wgpu::Backends::BROWSER_WEBGPU | wgpu::Backends::GL,
    };
    let mut options = eframe::WebOptions {
        depth_buffer: 24,
        ..Default::default()
    };
    if let egui_wgpu::WgpuSetup::CreateNew(c) = &mut options.wgpu_options.wgpu_setup {
        c.instance_descriptor.backends = backends;
    }
    options.should_prevent_default = Box::new(|ev| match ev {
        egui::Event::MouseWheel { .. } | egui::Event::Zoom(_) => ENGAGED.load(Ordering::Relaxed),
        _ => true,
    });
    wasm_bindgen_futures::spawn_local(async move {
        let doc = window().document().expect("a document");
        let canvas: web_sys::HtmlCanvasElement = match doc.get_element_by_id("threedflow_canvas") {
            Some(c) => c.unchecked_into(),
            None => return,
        };
        let renderer = Rc::new(RefCell::new(String::new()));
        let r2 = renderer.clone();
        let result = eframe::WebRunner::new()
            .start(
                canvas,
                options,
                Box::new(move |cc| {
                    let name = match &cc.wgpu_render_state {
                        Some(rs) => match rs.adapter.get_info().backend {
                            wgpu::Backend::BrowserWebGpu => "webgpu",
                            wgpu::Backend::Gl => "webgl",
                            _ => "other",
                        },
                        None => "none",
                    }
                    .to_string();
                    *r2.borrow_mut() = name.clone();
                    Ok(Box::new(ThreeFlowApp::new(cc, name)))
                }),
            )
            .await;
        if let Some(el) = doc.get_element_by_id("loading") {
            match result {
                Ok(()) => el.remove(),
                Err(e) => el.set_text_content(Some(&format!(
                    "3DFlow could not start: {} — this browser may lack WebGPU and WebGL2.",
                    e.as_string().unwrap_or_else(|| format!("{e:?}"))
                ))),
            }
        }
        web_sys::console::log_1(&JsValue::from_str(&format!(
            "3DFlow started with renderer {}",
            renderer.borrow()
        )));
    });
}
