//! The page: eframe/egui on wgpu (WebGPU, else WebGL2), the worker link, opening sessions
//! (drop, picker, `?url=`, the bundled demo), the 3D view, the timeline, settings, and the
//! `window.threedflow` JS API. UI functions read state and push [`Command`]s; the
//! engine never runs on this thread except to build the mesh of the selected step.

use super::state::{Command, ViewState};
use crate::flow::levels::Levels;
use crate::flow::view::{step_delta, Mark, ReplayIndex, StepDelta};
use crate::flow::{Merge, Session};
use crate::io::session_bin;
use crate::render::camera::OrbitCamera;
use crate::render::mesh_renderer::{self, MeshCallback, MeshUniforms, PendingMesh};
use crate::render::step_mesh::{self, StepView};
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

/// The worker and its message queue. Cancel terminates it and starts a fresh one.
struct WorkerLink {
    worker: web_sys::Worker,
    ready: bool,
    queued: Vec<(JsValue, Option<Array>)>,
    inbox: Inbox,
    ctx: egui::Context,
    _on_message: Closure<dyn FnMut(web_sys::MessageEvent)>,
    _on_error: Closure<dyn FnMut(web_sys::ErrorEvent)>,
}

impl WorkerLink {
    fn spawn(inbox: Inbox, ctx: egui::Context) -> Result<WorkerLink, String> {
        let worker = web_sys::Worker::new(&base_url("worker_loader.js"))
            .map_err(|e| format!("could not start the worker: {e:?}"))?;
        let (ib, c) = (inbox.clone(), ctx.clone());
        let on_message =
            Closure::<dyn FnMut(web_sys::MessageEvent)>::new(move |ev: web_sys::MessageEvent| {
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
        let (ib, c) = (inbox.clone(), ctx.clone());
        let on_error =
            Closure::<dyn FnMut(web_sys::ErrorEvent)>::new(move |ev: web_sys::ErrorEvent| {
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
        *self = WorkerLink::spawn(self.inbox.clone(), self.ctx.clone())?;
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
    status: Option<JsValue>,
    layout: Option<JsValue>,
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
    merges: Vec<Merge>,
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
    generation: u64,
}

/// The app.
pub struct ThreeFlowApp {
    inbox: Inbox,
    link: Option<WorkerLink>,
    bridge: Rc<RefCell<Bridge>>,
    state: State,
    progress: f64,
    phase: String,
    error: Option<String>,
    started: f64,
    phase_started: f64,
    loaded: Option<Loaded>,
    weights: [f64; 4],
    highlight: bool,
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
    last_row: usize,
    weights_dirty: bool,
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

impl ThreeFlowApp {
    fn new(cc: &eframe::CreationContext<'_>, renderer: String) -> ThreeFlowApp {
        if let Some(rs) = &cc.wgpu_render_state {
            mesh_renderer::init(rs, egui_wgpu::depth_format_from_bits(24, 0));
        }
        cc.egui_ctx.set_theme(egui::Theme::Dark);
        let inbox: Inbox = Rc::new(RefCell::new(VecDeque::new()));
        let mut error = None;
        let link = match WorkerLink::spawn(inbox.clone(), cc.egui_ctx.clone()) {
            Ok(l) => Some(l),
            Err(e) => {
                error = Some(e);
                None
            }
        };
        let bridge = Rc::new(RefCell::new(Bridge::default()));
        let listeners = install_js_api(&bridge, &cc.egui_ctx);
        let mut app = ThreeFlowApp {
            inbox,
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
            weights: [2.0, 1.0, 4.0, 14.0],
            highlight: true,
            global_rescale: false,
            before: false,
            matcap: false,
            embed: param("embed").as_deref() == Some("1"),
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
            last_row: usize::MAX,
            weights_dirty: false,
            load_token: 0,
            strokes: true,
            stroke_segments: 0,
            _listeners: listeners,
        };
        let url = param("url").unwrap_or_else(|| "static/demo.zip".into());
        app.load_url(url, &cc.egui_ctx);
        app
    }

    fn set_error(&mut self, e: String) {
        web_sys::console::error_1(&JsValue::from_str(&e));
        self.error = Some(e);
        self.state = State::Error;
    }

    fn load_url(&mut self, url: String, ctx: &egui::Context) {
        self.state = State::Loading;
        self.error = None;
        self.phase = format!("downloading {url}");
        self.progress = 0.0;
        self.started = now_ms();
        self.phase_started = self.started;
        self.load_token += 1;
        let token = self.load_token;
        let inbox = self.inbox.clone();
        let ctx = ctx.clone();
        wasm_bindgen_futures::spawn_local(async move {
            let msg = match download(&url, &inbox, &ctx).await {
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
                Err(e) => Msg::Error(e),
            };
            inbox.borrow_mut().push_back(msg);
            ctx.request_repaint();
        });
    }

    fn open(&mut self, name: String, files: Vec<(String, Vec<u8>)>) {
        let Some(link) = &mut self.link else {
            return self.set_error("the summarizing worker is not running; reload the page".into());
        };
        self.state = State::Loading;
        self.error = None;
        self.phase = format!("reading {name}");
        self.progress = 0.0;
        self.started = now_ms();
        self.phase_started = self.started;
        let msg = Object::new();
        let weights = Array::new();
        for w in self.weights {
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
        // one arrives.
    }

    fn resummarize(&mut self) {
        let Some(link) = &mut self.link else { return };
        if self.loaded.is_none() {
            return;
        }
        let msg = Object::new();
        set(&msg, "kind", &JsValue::from_str("summarize"));
        let weights = Array::new();
        for w in self.weights {
            weights.push(&JsValue::from_f64(w));
        }
        set(&msg, "weights", &weights);
        link.send(msg.into(), None);
        self.state = State::Summarizing;
        self.progress = 0.0;
        self.phase = "summarizing".into();
        self.phase_started = now_ms();
    }

    fn cancel(&mut self) {
        self.load_token += 1; // a download still running is dropped when it ends
        if let Some(link) = &mut self.link {
            if let Err(e) = link.restart() {
                return self.set_error(e);
            }
            // The new worker has no session: hand it the one the page holds, so that
            // re-summarizing still works after a cancelled re-summarize.
            if let Some(l) = self.loaded.as_ref().filter(|l| l.summary.is_some()) {
                let buf = Uint8Array::from(session_bin::encode(&l.session).as_slice()).buffer();
                let msg = Object::new();
                set(&msg, "kind", &JsValue::from_str("adopt"));
                set(&msg, "data", &buf);
                link.send(msg.into(), Some(Array::of1(&buf)));
            }
        }
        // A cancel goes back to the summary on screen, if any; else the page is idle.
        self.state = if self.loaded.as_ref().is_some_and(|l| l.summary.is_some()) {
            State::Ready
        } else {
            self.loaded = None;
            State::Idle
        };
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
                    self.frame_session(&session);
                    self.mesh_key = None;
                    self.loaded = Some(Loaded {
                        name,
                        session,
                        summary: None,
                    });
                    self.state = State::Summarizing;
                }
                Err(e) => self.set_error(e.to_string()),
            },
            Msg::Summary { json, seconds } => {
                self.worker_seconds = Some(seconds);
                let Some(loaded) = &mut self.loaded else {
                    return;
                };
                match parse_summary(&json, loaded.session.num_deltas()) {
                    Ok((merges, levels)) => {
                        let keep = loaded
                            .summary
                            .as_ref()
                            .map(|s| s.view.simplify)
                            .unwrap_or(true);
                        let index = ReplayIndex::new(&loaded.session, &levels);
                        let view = ViewState::new(&levels, keep);
                        loaded.summary = Some(ViewSummary {
                            levels,
                            merges,
                            json,
                            index,
                            view,
                            marks: HashMap::new(),
                            global_max: HashMap::new(),
                        });
                        self.generation += 1;
                        self.state = State::Ready;
                        self.progress = 1.0;
                    }
                    Err(e) => self.set_error(e),
                }
            }
            Msg::Error(e) => self.set_error(e),
            Msg::Open(name, files) => self.open(name, files),
            Msg::Downloaded(token, name, files) => {
                if token == self.load_token {
                    self.open(name, files);
                }
            }
        }
    }

    fn frame_session(&mut self, session: &Session) {
        // Normalized space is the unit cube's corner box; frame what is there.
        let mut lo = glam::Vec3::splat(f32::INFINITY);
        let mut hi = glam::Vec3::splat(f32::NEG_INFINITY);
        for p in session.positions() {
            lo = lo.min(p.as_vec3());
            hi = hi.max(p.as_vec3());
        }
        if lo.x.is_finite() {
            self.camera = OrbitCamera::default();
            self.camera.frame(lo, hi);
        }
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
        set(&o, "renderer", &JsValue::from_str(&self.renderer));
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
        let key = format!("{}|{}|{:?}", self.state.name(), self.phase, self.error);
        let mut b = self.bridge.borrow_mut();
        b.status = Some(obj.clone());
        let layout = Object::new();
        if let Some(r) = self.timeline_rect {
            set(&layout, "timeline", &rect_js(r));
        }
        if let Some(r) = self.addon_button {
            set(&layout, "addonButton", &rect_js(r));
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
            generation: self.generation,
        };
        if self.mesh_key == Some(key) {
            return;
        }
        let t0 = now_ms();
        let session = &loaded.session;
        let entry = s
            .marks
            .entry(node)
            .or_insert_with(|| {
                let d = step_delta(session, &s.levels, &s.index, node);
                let m = if self.highlight {
                    step_mesh::step_marks(session, &d)
                } else {
                    Vec::new()
                };
                Rc::new((d, m))
            })
            .clone();
        let global_max = if self.global_rescale && self.highlight {
            let row = s.view.row;
            let nodes = s.view.row_nodes(&s.levels, row).to_vec();
            let levels = &s.levels;
            let index = &s.index;
            let marks = &mut s.marks;
            Some(*s.global_max.entry(row).or_insert_with(|| {
                nodes
                    .iter()
                    .map(|&t| {
                        let e = marks.entry(t).or_insert_with(|| {
                            let d = step_delta(session, levels, index, t);
                            let m = step_mesh::step_marks(session, &d);
                            Rc::new((d, m))
                        });
                        step_mesh::max_magnitude(&e.1)
                    })
                    .fold(0.0, f64::max)
            }))
        } else {
            None
        };
        let marks = if self.highlight && entry.1.is_empty() && !entry.0.added.is_empty() {
            let m = step_mesh::step_marks(session, &entry.0);
            s.marks.insert(node, Rc::new((entry.0.clone(), m.clone())));
            m
        } else {
            entry.1.clone()
        };
        let mesh = step_mesh::build(
            session,
            &s.levels,
            &s.index,
            node,
            &entry.0,
            &marks,
            StepView {
                before: self.before,
                highlight: self.highlight,
                global_max,
            },
        );
        self.mesh_faces = mesh.faces;
        self.mesh_version += 1;
        let lines = if self.strokes {
            step_mesh::stroke_lines(session, &s.levels, node)
        } else {
            Vec::new()
        };
        self.stroke_segments = lines.len() / 2;
        if let Ok(mut p) = self.pending.lock() {
            *p = Some(mesh_renderer::Upload {
                version: self.mesh_version,
                triangles: Arc::new(mesh.vertices),
                lines: Arc::new(lines),
            });
        }
        self.mesh_key = Some(key);
        self.mesh_build_ms = Some(now_ms() - t0);
        if self.select_started.is_none() {
            self.select_started = Some(t0);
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

/// Merges and levels from a summary file.
fn parse_summary(json: &str, n: usize) -> Result<(Vec<Merge>, Levels), String> {
    let v: serde_json::Value =
        serde_json::from_str(json).map_err(|e| format!("bad summary from the worker: {e}"))?;
    let merges: Vec<Merge> = v["merges"]
        .as_array()
        .map(|a| {
            a.iter()
                .map(|m| Merge {
                    first: m["first"].as_u64().unwrap_or(0) as u32,
                    second: m["second"].as_u64().unwrap_or(0) as u32,
                    cost: m["cost"].as_f64().unwrap_or(0.0),
                    terms: [0, 1, 2, 3].map(|k| m["terms"][k].as_f64().unwrap_or(0.0)),
                })
                .collect()
        })
        .unwrap_or_default();
    if merges.len() + 1 != n {
        return Err(format!(
            "summary has {} merges for {n} snapshots",
            merges.len()
        ));
    }
    let levels = Levels::new(n, &merges);
    Ok((merges, levels))
}

async fn download(url: &str, inbox: &Inbox, ctx: &egui::Context) -> Result<Vec<u8>, String> {
    use wasm_bindgen_futures::JsFuture;
    let fail = |e: JsValue| {
        format!(
            "could not download {url}: {} (a network error, or the server does not allow cross-origin requests: CORS)",
            e.as_string().or_else(|| get(&e, "message").as_string()).unwrap_or_default()
        )
    };
    let resp: web_sys::Response = JsFuture::from(window().fetch_with_str(url))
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

fn save_bytes(name: &str, bytes: &[u8], mime: &str) {
    let arr = Array::new();
    arr.push(&Uint8Array::from(bytes));
    let opts = web_sys::BlobPropertyBag::new();
    opts.set_type(mime);
    let Ok(blob) = web_sys::Blob::new_with_u8_array_sequence_and_options(&arr, &opts) else {
        return;
    };
    let Ok(url) = web_sys::Url::create_object_url_with_blob(&blob) else {
        return;
    };
    if let Some(doc) = window().document() {
        if let Ok(a) = doc.create_element("a") {
            let a: web_sys::HtmlAnchorElement = a.unchecked_into();
            a.set_href(&url);
            a.set_download(name);
            a.click();
        }
    }
    let _ = web_sys::Url::revoke_object_url(&url);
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

fn encode_png(img: &egui::ColorImage) -> Vec<u8> {
    let mut out = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut out, img.size[0] as u32, img.size[1] as u32);
        enc.set_color(png::ColorType::Rgba);
        enc.set_depth(png::BitDepth::Eight);
        if let Ok(mut w) = enc.write_header() {
            let _ = w.write_image_data(img.as_raw());
        }
    }
    out
}

const ACCENT: Color32 = Color32::from_rgb(255, 196, 40);

impl ThreeFlowApp {
    fn top_bar(&mut self, ui: &mut egui::Ui) {
        ui.horizontal(|ui| {
            ui.strong("3DFlow");
            if let Some(l) = &self.loaded {
                ui.label(format!(
                    "{} · {} snapshots",
                    l.name.split('/').next().unwrap_or(""),
                    l.session.num_deltas()
                ));
            }
            if ui
                .button("Open…")
                .on_hover_text("Open a zip of snapshots, or several snapshot files")
                .clicked()
            {
                pick_files(self.inbox.clone(), ui.ctx().clone());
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
                    ui.add(
                        egui::ProgressBar::new(self.progress as f32)
                            .desired_width(260.0)
                            .text(text),
                    );
                    if ui.button("Cancel").clicked() {
                        self.cancel();
                    }
                }
                State::Ready => {
                    ui.label(format!("{} faces on screen", self.mesh_faces));
                }
                _ => {}
            }
        });
        if let Some(e) = self.error.clone() {
            egui::Frame::new()
                .fill(Color32::from_rgb(90, 20, 20))
                .inner_margin(6.0)
                .show(ui, |ui| {
                    ui.horizontal_wrapped(|ui| {
                        ui.colored_label(Color32::from_rgb(255, 200, 200), format!("⚠ {e}"));
                        if ui.small_button("Dismiss").clicked() {
                            self.error = None;
                            self.state =
                                if self.loaded.as_ref().is_some_and(|l| l.summary.is_some()) {
                                    State::Ready
                                } else {
                                    State::Idle
                                };
                        }
                    });
                });
        }
    }

    fn settings_ui(&mut self, ui: &mut egui::Ui) {
        ui.heading("Settings");
        ui.label("Cost weights (St, Dt, Sx, Dx)");
        let mut editing = false;
        egui::Grid::new("weights").num_columns(2).show(ui, |ui| {
            for (k, name) in [
                "w0 · St size",
                "w1 · Dt time gap",
                "w2 · Sx balance",
                "w3 · Dx distance",
            ]
            .iter()
            .enumerate()
            {
                ui.label(*name);
                let r = ui.add(
                    egui::DragValue::new(&mut self.weights[k])
                        .speed(0.1)
                        .range(0.0..=1000.0),
                );
                self.weights_dirty |= r.changed();
                editing |= r.dragged() || r.has_focus();
                ui.end_row();
            }
        });
        let busy = matches!(self.state, State::Loading | State::Summarizing);
        // Changing a weight re-summarizes once the drag or the typing is over.
        if self.weights_dirty && !editing && !busy && self.loaded.is_some() {
            self.weights_dirty = false;
            self.resummarize();
        }
        if ui
            .add_enabled(
                !busy && self.loaded.is_some(),
                egui::Button::new("Re-summarize"),
            )
            .clicked()
        {
            self.resummarize();
        }
        if ui.small_button("Default weights").clicked() && self.weights != [2.0, 1.0, 4.0, 14.0] {
            self.weights = [2.0, 1.0, 4.0, 14.0];
            self.weights_dirty = true;
        }
        ui.separator();
        let mut simplify = self
            .loaded
            .as_ref()
            .and_then(|l| l.summary.as_ref())
            .map(|s| s.view.simplify)
            .unwrap_or(true);
        if ui
            .checkbox(&mut simplify, "Simplified levels")
            .on_hover_text("Offer a log-scale subset of the levels")
            .changed()
        {
            self.apply(Command::SetSimplify(simplify));
        }
        ui.checkbox(&mut self.highlight, "Highlight changes");
        ui.checkbox(&mut self.strokes, "Brush strokes")
            .on_hover_text("Strokes recorded in the sidecars of the steps shown");
        ui.horizontal(|ui| {
            ui.label("Rescale");
            ui.radio_value(&mut self.global_rescale, false, "local");
            ui.radio_value(&mut self.global_rescale, true, "global");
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
        if ui
            .add_enabled(json.is_some(), egui::Button::new("Export summary.json"))
            .clicked()
        {
            if let Some(j) = json {
                save_bytes("summary.json", j.as_bytes(), "application/json");
            }
        }
        let addon = ui.button("Blender recorder add-on").on_hover_text(
            "Record your own sessions: install this zip in Blender \
             (Edit › Preferences › Add-ons › Install), then Start in the 3DFlow sidebar tab",
        );
        self.addon_button = Some(addon.rect);
        if addon.clicked() {
            save_bytes(
                "threedflow_recorder.zip",
                crate::io::addon::addon_zip(),
                "application/zip",
            );
        }
        if let Some(s) = self.loaded.as_ref().and_then(|l| l.summary.as_ref()) {
            ui.separator();
            let node = s.view.rows.get(s.view.row).copied().unwrap_or(1);
            ui.label(format!(
                "level {node} of {}, step {}",
                s.levels.num_levels(),
                s.view.step + 1
            ));
            if let Some(m) = s.merges.last() {
                ui.small(format!("last merge cost {:.3}", m.cost));
            }
        }
        ui.separator();
        ui.small(format!("renderer: {}", self.renderer));
        ui.small("Files never leave this computer.");
    }

    fn view_ui(&mut self, ui: &mut egui::Ui) {
        let (rect, resp) = ui.allocate_exact_size(ui.available_size(), Sense::click_and_drag());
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
        let aspect = rect.width() / rect.height().max(1.0);
        let uniforms = MeshUniforms {
            clip_from_world: self.camera.clip_from_world(aspect).to_cols_array_2d(),
            view_from_world: self.camera.view_from_world().to_cols_array_2d(),
            params: [if self.matcap { 1.0 } else { 0.0 }, 0.0, 0.0, 0.0],
        };
        ui.painter()
            .rect_filled(rect, 0.0, Color32::from_rgb(28, 30, 36));
        ui.painter().add(egui_wgpu::Callback::new_paint_callback(
            rect,
            MeshCallback {
                uniforms,
                pending: self.pending.clone(),
            },
        ));
        // Overlay buttons.
        let mut child = ui.new_child(
            egui::UiBuilder::new()
                .max_rect(rect.shrink(8.0))
                .layout(egui::Layout::left_to_right(egui::Align::Min)),
        );
        if child.button("Frame").clicked() {
            if let Some(l) = &self.loaded {
                let s = l.session.positions();
                let (lo, hi) = s.iter().fold(
                    (
                        glam::Vec3::splat(f32::INFINITY),
                        glam::Vec3::splat(f32::NEG_INFINITY),
                    ),
                    |(a, b), p| (a.min(p.as_vec3()), b.max(p.as_vec3())),
                );
                if lo.x.is_finite() {
                    self.camera.frame(lo, hi);
                }
            }
        }
        if child.button("Reset").clicked() {
            let d = self.camera;
            self.camera = OrbitCamera::default();
            self.camera.target = d.target;
            self.camera.distance = d.distance;
        }
        child.selectable_value(&mut self.before, false, "After");
        child.selectable_value(&mut self.before, true, "Before");
        if child.button("Fullscreen").clicked() {
            if let Some(el) = window().document().and_then(|d| d.document_element()) {
                let _ = el.request_fullscreen();
            }
        }
        if child
            .button("Screenshot")
            .on_hover_text("Save a PNG screenshot")
            .clicked()
        {
            child
                .ctx()
                .send_viewport_cmd(egui::ViewportCommand::Screenshot(
                    egui::ScreenshotCallback::new(|img| {
                        save_bytes("3dflow.png", &encode_png(&img), "image/png");
                    }),
                ));
        }
        if self.loaded.is_none() && matches!(self.state, State::Idle | State::Error) {
            ui.painter().text(
                rect.center(),
                egui::Align2::CENTER_CENTER,
                "Drop a zip of snapshots (or several snapshot files) here",
                egui::FontId::proportional(18.0),
                Color32::GRAY,
            );
        }
    }

    fn timeline_ui(&mut self, ui: &mut egui::Ui) {
        let Some(loaded) = &mut self.loaded else {
            ui.label("No session yet.");
            return;
        };
        let Some(s) = &mut loaded.summary else {
            ui.label("Summarizing…");
            return;
        };
        let mut cmds: Vec<Command> = Vec::new();
        ui.horizontal(|ui| {
            if ui
                .button(if s.view.playing { "Pause" } else { "Play" })
                .clicked()
            {
                cmds.push(Command::TogglePlay);
            }
            let mut speed = s.view.speed;
            if ui
                .add(
                    egui::Slider::new(&mut speed, 0.5..=30.0)
                        .logarithmic(true)
                        .text("steps/s"),
                )
                .changed()
            {
                cmds.push(Command::SetSpeed(speed));
            }
            if ui.button("|◀").on_hover_text("First step (Home)").clicked() {
                cmds.push(Command::Home);
            }
            if ui.button("◀").on_hover_text("Previous step (←)").clicked() {
                cmds.push(Command::StepBy(-1));
            }
            if ui.button("▶").on_hover_text("Next step (→)").clicked() {
                cmds.push(Command::StepBy(1));
            }
            if ui.button("▶|").on_hover_text("Last step (End)").clicked() {
                cmds.push(Command::End);
            }
            if ui.button("▲").on_hover_text("Coarser level (↑)").clicked() {
                cmds.push(Command::LevelBy(-1));
            }
            if ui.button("▼").on_hover_text("Finer level (↓)").clicked() {
                cmds.push(Command::LevelBy(1));
            }
            ui.label(format!(
                "level {} · step {} of {}",
                s.view.rows[s.view.row],
                s.view.step + 1,
                s.view.rows[s.view.row]
            ));
            ui.small("←/→ step · ↑/↓ level · space play");
        });
        let n = s.levels.num_levels() as f32;
        let row_h = if s.view.rows.len() > 40 { 6.0 } else { 12.0 };
        let sel_node = s.view.selected(&s.levels);
        let sel = s.levels.node(sel_node);
        let width = ui.available_width();
        let strip_h = 18.0;
        let mut rows_out = Vec::new();
        let rows = s.view.rows.clone();
        let selected_row = s.view.row;
        let max_h = (ui.available_height() - strip_h - 8.0).max(40.0);
        let total_rect = ui.available_rect_before_wrap();
        let scroll_to_sel = s.view.row != self.last_row;
        self.last_row = s.view.row;
        let spacing = ui.spacing().item_spacing.y;
        let mut area = egui::ScrollArea::vertical()
            .max_height(max_h)
            .min_scrolled_height(max_h.min(170.0))
            .auto_shrink([false, true]);
        if scroll_to_sel {
            area = area.vertical_scroll_offset(
                (selected_row as f32 * (row_h + spacing) - max_h * 0.5).max(0.0),
            );
        }
        area.show_rows(ui, row_h, rows.len(), |ui, range| {
            for r in range {
                let (full, resp) = ui.allocate_exact_size(Vec2::new(width, row_h), Sense::click());
                let label_w = 30.0;
                let rect =
                    Rect::from_min_max(Pos2::new(full.left() + label_w, full.top()), full.max);
                if row_h >= 10.0 {
                    ui.painter().text(
                        Pos2::new(full.left() + label_w - 4.0, full.center().y),
                        egui::Align2::RIGHT_CENTER,
                        rows[r].to_string(),
                        egui::FontId::monospace(9.0),
                        Color32::from_gray(170),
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
                let x_of = |pos: u32| rect.left() + pos as f32 / n * rect.width();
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
                        let at = (((pos.x - rect.left()) / rect.width()) * n)
                            .floor()
                            .clamp(0.0, n - 1.0) as u32;
                        let step = nodes.iter().position(|&t| {
                            let nd = s.levels.node(t);
                            nd.lo <= at && at < nd.hi
                        });
                        if let Some(step) = step {
                            cmds.push(Command::Select { row: r, step });
                        }
                    }
                }
            }
        });
        // Snapshots in recorded order that the selected step covers.
        let (strip_full, _) = ui.allocate_exact_size(Vec2::new(width, strip_h), Sense::hover());
        let strip = Rect::from_min_max(
            Pos2::new(strip_full.left() + 30.0, strip_full.top()),
            strip_full.max,
        );
        let p = ui.painter_at(strip);
        p.rect_filled(strip, 0.0, Color32::from_gray(25));
        let covered: std::collections::HashSet<u32> =
            s.levels.deltas(sel_node).iter().copied().collect();
        for d in 0..s.levels.num_levels() as u32 {
            let x0 = strip.left() + d as f32 / n * strip.width();
            let x1 = strip.left() + (d + 1) as f32 / n * strip.width();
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
        p.text(
            strip.right_center() - Vec2::new(4.0, 0.0),
            egui::Align2::RIGHT_CENTER,
            "snapshots (recorded order)",
            egui::FontId::proportional(10.0),
            Color32::from_gray(200),
        );
        self.timeline_rect = Some(total_rect);
        self.timeline_rows = rows_out;
        // Keys, unless a text field has focus.
        let typing = ui.ctx().memory(|m| m.focused().is_some());
        if !typing {
            ui.input(|i| {
                if i.key_pressed(egui::Key::ArrowLeft) {
                    cmds.push(Command::StepBy(-1));
                }
                if i.key_pressed(egui::Key::ArrowRight) {
                    cmds.push(Command::StepBy(1));
                }
                if i.key_pressed(egui::Key::ArrowUp) {
                    cmds.push(Command::LevelBy(-1));
                }
                if i.key_pressed(egui::Key::ArrowDown) {
                    cmds.push(Command::LevelBy(1));
                }
                if i.key_pressed(egui::Key::Space) {
                    cmds.push(Command::TogglePlay);
                }
                if i.key_pressed(egui::Key::Home) {
                    cmds.push(Command::Home);
                }
                if i.key_pressed(egui::Key::End) {
                    cmds.push(Command::End);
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

impl eframe::App for ThreeFlowApp {
    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        let ctx = ui.ctx().clone();
        let msgs: Vec<Msg> = self.inbox.borrow_mut().drain(..).collect();
        for m in msgs {
            self.handle(m);
        }
        let (loads, selects, cancel) = {
            let mut b = self.bridge.borrow_mut();
            (
                std::mem::take(&mut b.load_requests),
                std::mem::take(&mut b.select_requests),
                std::mem::take(&mut b.cancel_requested),
            )
        };

        for u in loads {
            self.load_url(u, &ctx);
        }
        // After the loads, so that load() then cancel() in one go cancels that load.
        if cancel && matches!(self.state, State::Loading | State::Summarizing) {
            self.cancel();
        }
        for (level, step) in selects {
            if let Some(s) = self.loaded.as_mut().and_then(|l| l.summary.as_mut()) {
                if let Some(row) = s.view.row_of_level(level) {
                    s.view.apply(&s.levels, Command::Select { row, step });
                }
            }
        }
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
                    format!("{} files", out.len())
                };
                inbox.borrow_mut().push_back(Msg::Open(name, out));
                c.request_repaint();
            });
        }
        if !self.embed {
            egui::Panel::top("top").show(ui, |ui| self.top_bar(ui));
            egui::Panel::right("settings")
                .resizable(true)
                .default_size(230.0)
                .show(ui, |ui| {
                    egui::ScrollArea::vertical().show(ui, |ui| self.settings_ui(ui));
                });
        } else if self.error.is_some() || matches!(self.state, State::Loading | State::Summarizing)
        {
            egui::Panel::top("top").show(ui, |ui| self.top_bar(ui));
        }
        egui::Panel::bottom("timeline")
            .resizable(true)
            .min_size(210.0)
            .default_size(250.0)
            .show(ui, |ui| self.timeline_ui(ui));
        egui::CentralPanel::no_frame().show(ui, |ui| self.view_ui(ui));
        let had = self.mesh_key;
        self.ensure_mesh();
        if self.mesh_key != had {
            ctx.request_repaint();
        } else if let Some(t0) = self.select_started.take() {
            // The frame after the upload was requested has been drawn.
            self.select_to_frame_ms = Some(now_ms() - t0);
        }
        self.publish_status();
        if matches!(self.state, State::Loading | State::Summarizing) {
            ctx.request_repaint_after(std::time::Duration::from_millis(200));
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
