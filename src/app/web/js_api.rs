//! `window.threedflow`: a typed handle ([`ThreeFlowHandle`]) whose calls become commands
//! (the bridge), the status object and the `threedflow-status` event, and `layout()`.

use super::*;
use crate::app::status::FilterStatus;

/// Shared with the JS API closures.
#[derive(Default)]
pub(super) struct Bridge {
    /// What the JS API asked for since the last frame, in order.
    pub(super) commands: Vec<AppCommand>,
    /// The last status and the JS object made of it.
    pub(super) status: Option<(Status, JsValue)>,
    /// Where the last frame drew what `layout()` reports, and the JS object made of it
    /// when it was last read (made again only once the places change).
    pub(super) layout: Option<(Layout, Option<JsValue>)>,
    /// The embed code of the view on screen, as last written.
    pub(super) embed: Option<String>,
}

/// What `layout()` reports: named rectangles and the timeline's rows (by level).
#[derive(Clone, Debug, Default, PartialEq)]
pub(super) struct Layout {
    named: Vec<(&'static str, Rect)>,
    rows: Vec<(usize, Rect)>,
}

impl Layout {
    /// As `layout()` hands it to JavaScript. The view is also given as `{x, y, w, h}`.
    fn to_js(&self) -> JsValue {
        let layout = Object::new();
        for (name, r) in &self.named {
            let o: Object = rect_js(*r).unchecked_into();
            if *name == "view" {
                set(&o, "w", &JsValue::from_f64(r.width() as f64));
                set(&o, "h", &JsValue::from_f64(r.height() as f64));
            }
            set(&layout, name, &o);
        }
        let rows = Array::new();
        for (k, r) in &self.rows {
            let o: Object = rect_js(*r).unchecked_into();
            set(&o, "level", &JsValue::from_f64(*k as f64));
            rows.push(&o);
        }
        set(&layout, "rows", &rows);
        layout.into()
    }
}

/// Reads `threedflow.set`'s argument; an unknown key or a wrong type is an error that
/// names it.
pub(super) fn settings_of(v: &JsValue) -> Result<Vec<AppCommand>, String> {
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
        if key == "cost" {
            let cost = val
                .as_string()
                .as_deref()
                .and_then(crate::flow::CostKind::from_name);
            match cost {
                Some(c) => out.push(AppCommand::SetCost(c)),
                None => {
                    return Err(format!(
                        "threedflow.set: 'cost' takes one of {}",
                        names(crate::flow::CostKind::ALL.map(crate::flow::CostKind::name))
                    ))
                }
            }
            continue;
        }
        out.push(AppCommand::Set(match key.as_str() {
            "before" => Setting::Show(if flag()? { Show::Before } else { Show::After }),
            "show" => Setting::Show(
                val.as_string()
                    .and_then(|n| Show::from_name(&n))
                    .ok_or_else(|| {
                        format!(
                            "threedflow.set: 'show' takes one of {}",
                            names(Show::ALL.map(Show::name))
                        )
                    })?,
            ),
            "wireframe" => Setting::Wireframe(flag()?),
            // true and false as well as a mode's name (true: the default colours).
            "highlight" => Setting::Highlight(match (val.as_bool(), val.as_string()) {
                (Some(on), _) => {
                    if on {
                        Highlight::default()
                    } else {
                        Highlight::Off
                    }
                }
                (_, Some(name)) => Highlight::from_name(&name).ok_or_else(|| {
                    format!(
                        "threedflow.set: 'highlight' takes one of {}",
                        names(Highlight::ALL.map(Highlight::name))
                    )
                })?,
                _ => {
                    return Err(
                        "threedflow.set: 'highlight' takes a mode's name or true/false".into(),
                    )
                }
            }),
            "strokes" => Setting::Strokes(flag()?),
            "legend" => Setting::Legend(flag()?),
            "follow" => Setting::Follow(flag()?),
            "mirror" => Setting::Mirror(flag()?),
            "interpolate" => Setting::Interpolate(flag()?),
            "compare" => Setting::Compare(flag()?),
            "artistView" => Setting::ArtistView(flag()?),
            "warpMs" => match val.as_f64() {
                Some(ms) if ms.is_finite() && ms >= 0.0 => Setting::WarpMs(ms.min(u16::MAX as f64) as u16),
                _ => return Err(format!("threedflow.set: 'warpMs' takes a duration in milliseconds ({MIN_WARP_MS} to {MAX_WARP_MS})")),
            },
            "annotations" => match val.as_f64() {
                Some(f) if (0.0..=1.0).contains(&f) => {
                    Setting::StrokesKept((f * 100.0).round() as u8)
                }
                _ => {
                    return Err(
                        "threedflow.set: 'annotations' takes the share of strokes kept, 0 to 1"
                            .into(),
                    )
                }
            },
            "rescale" => Setting::Rescale(
                val.as_string()
                    .as_deref()
                    .and_then(Rescale::from_name)
                    .ok_or_else(|| {
                        format!(
                            "threedflow.set: 'rescale' takes one of {}",
                            names(Rescale::ALL.map(Rescale::name))
                        )
                    })?,
            ),
            other => return Err(format!("threedflow.set: unknown setting '{other}'")),
        }));
    }
    Ok(out)
}

/// `"a", "b" or "c"`.
fn names<const N: usize>(all: [&str; N]) -> String {
    let quoted: Vec<String> = all.iter().map(|n| format!("\"{n}\"")).collect();
    match quoted.split_last() {
        Some((last, rest)) if !rest.is_empty() => format!("{} or {last}", rest.join(", ")),
        _ => quoted.join(""),
    }
}

impl ThreeFlowApp {
    fn filter_status(&self) -> FilterStatus {
        let extent = self.loaded.as_ref().map_or(1.0, |l| l.facts.extent);
        let mut f = FilterStatus {
            radius: self.filter_radius * extent,
            pick_ms: self.pick_ms,
            dimmed_steps: self.dimmed_steps,
            hover: self.hover.map(|h| h.to_array()),
            ..FilterStatus::default()
        };
        if let Some(l) = &self.loaded {
            f.regions = l.filter.regions().len();
            f.faces = l.filter.faces();
        }
        f
    }

    pub(super) fn status(&self) -> Status {
        let summary = self.loaded.as_ref().and_then(|l| l.summary.as_ref());
        let (lo, hi) = self.camera.distance_limits();
        Status {
            state: self.state,
            progress: self.progress.clamp(0.0, 1.0),
            error: self.error.clone(),
            phase: self.phase.clone(),
            job: self.job,
            mesh_version: self.mesh_version,
            drawn_version: self.drawn_version,
            framed: self.framed,
            frames: self.frames,
            edge_segments: self.shown.edge_segments,
            step_added: self.shown.added,
            step_deleted: self.shown.deleted,
            rescale: self.display.rescale.name(),
            renderer: self.renderer.clone(),
            software: self.software,
            wireframe: self.display.wireframe,
            highlight: self.display.highlight.name(),
            strokes: self.display.strokes,
            annotations: self.display.strokes_kept as f64 / 100.0,
            follow: self.display.follow,
            mirror: self.display.mirror,
            interpolate: self.display.interpolate,
            warp_ms: self.display.warp_ms,
            warp: self.warp.progress(now_ms()),
            compare: self.display.compare,
            quality: self.quality.map(Into::into),
            cost: self.cost.name(),
            artist_view: self.display.artist_view,
            artist_views: self.loaded.as_ref().map_or(0, |l| l.facts.artist_views),
            uniform: self
                .compare_shown
                .map(|(c, step)| crate::app::status::UniformStatus {
                    steps: self
                        .loaded
                        .as_ref()
                        .and_then(|l| l.compare.as_ref())
                        .map_or(0, |c| c.steps()),
                    step,
                    faces: c.faces,
                    added: c.added,
                    deleted: c.deleted,
                }),
            before: self.display.show == Show::Before,
            show: self.display.show.name(),
            legend: self.display.legend,
            drop_target: self.drop_hover,
            settings_open: self.page.side_panel || self.settings_open,
            side_panel: self.page.side_panel,
            fullscreen: self.fullscreen,
            from_initial: self.shown.from_initial,
            notice: self.notice.as_ref().map(|(t, _)| t.clone()),
            weights: self.weights.values.0,
            from_bundle: self
                .loaded
                .as_ref()
                .is_some_and(|l| l.bundle_view.is_some()),
            link: self.address.fragment.clone(),
            recording: self.recording.as_ref().map(|r| r.progress()).or_else(|| {
                (self.clip_export.as_ref())
                    .filter(|c| c.is_video())
                    .map(|c| c.progress())
            }),
            gif: (self.clip_export.as_ref())
                .filter(|c| !c.is_video())
                .map(|c| c.progress()),
            clip: self.clip,
            memory: crate::app::status::MemoryStatus {
                page: wire::memory_bytes(),
                worker: self.worker_memory,
            },
            snapshots: self.loaded.as_ref().map_or(0, |l| l.facts.deltas),
            levels: summary.map_or(0, |s| s.levels.num_levels()),
            faces: self.shown.faces,
            level: summary.map(|s| s.view.rows[s.view.row]),
            step: summary.map(|s| s.view.step),
            select_to_frame_ms: self.select_to_frame_ms,
            stroke_segments: self.shown.stroke_segments,
            camera: CameraStatus {
                yaw: self.camera.yaw,
                pitch: self.camera.pitch,
                distance: self.camera.distance,
                min_distance: lo,
                max_distance: hi,
                model_radius: self.camera.model_radius,
                target: self.camera.target.to_array(),
            },
            filter: self.filter_status(),
            mesh_build_ms: self.mesh_build_ms,
            worker_summarize_seconds: self.worker_seconds,
            worker_read_seconds: self.read_seconds,
            worker_readers: self.readers.map(|r| r.0),
            worker_warm_readers: self.readers.map(|r| r.1),
            worker_spares: self.spares,
            marks_from_worker: self.marks.from_worker,
            marks_ahead: self.marks.ahead,
            marks_seconds: self.marks.seconds,
            decode_slices: self.decoded.map(|d| d.0),
            decode_seconds: self.decoded.map(|d| d.1),
            quality_from_worker: self.worker_quality.from_worker,
            quality_before_first_step: self.worker_quality.before_first_step,
            session_on_page: self.loaded.as_ref().is_some_and(|l| l.session.is_some()),
            steps_from_worker: self.worker_steps.from_worker,
            steps_ahead: self.worker_steps.ahead,
            steps_with_summary: self.worker_steps.with_summary,
            steps_kept: self.worker_steps.kept(),
        }
    }

    pub(super) fn publish_status(&mut self) {
        let status = self.status();
        let key = status.event_key();
        let mut b = self.bridge.borrow_mut();
        // Turned into a JS object only when it changed (most frames change nothing).
        if b.status.as_ref().is_none_or(|(last, _)| *last != status) {
            let obj = js_sys::JSON::parse(&status.to_json()).unwrap_or(JsValue::NULL);
            b.status = Some((status, obj));
        }
        let obj = b.status.as_ref().map_or(JsValue::NULL, |(_, o)| o.clone());
        // The places are kept as they are; JavaScript's object of them is made when
        // `layout()` reads them (a frame made one for each of dozens of rows, and a
        // worker's message that announced a phase made it again).
        let places = [
            ("timeline", self.timeline.rect),
            ("view", self.view_rect),
            ("mirrorView", self.mirror_rect),
            ("compareView", self.compare_rect),
            ("uniformRow", self.timeline.uniform),
            ("coverage", self.timeline.coverage),
        ];
        let layout = Layout {
            named: places
                .into_iter()
                .filter_map(|(name, r)| Some((name, r?)))
                .chain(self.controls.iter().copied())
                .collect(),
            rows: self.timeline.rows.clone(),
        };
        if b.layout.as_ref().is_none_or(|(last, _)| *last != layout) {
            b.layout = Some((layout, None));
        }
        drop(b);
        if Some(&key) != self.last_status.as_ref() {
            self.last_status = Some(key);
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
}

/// `window.threedflow`, the page's JS API (README "JavaScript API"): each call is turned
/// into an [`AppCommand`] for the next frame, or reads what the last frame published.
#[wasm_bindgen]
pub struct ThreeFlowHandle {
    bridge: Rc<RefCell<Bridge>>,
    ctx: egui::Context,
}

impl ThreeFlowHandle {
    fn send(&self, commands: impl IntoIterator<Item = AppCommand>) {
        self.bridge.borrow_mut().commands.extend(commands);
        self.ctx.repaint_once();
    }
}

#[wasm_bindgen]
impl ThreeFlowHandle {
    /// Opens the session at `url` (a zip, or one snapshot file).
    pub fn load(&self, url: String) {
        self.send([AppCommand::LoadUrl(url)]);
    }

    /// Selects step `step` (from 0) of level `level` (its number of steps).
    pub fn select(&self, level: u32, step: u32) {
        self.send([AppCommand::SelectLevel {
            level: level as usize,
            step: step as usize,
        }]);
    }

    /// Stops what is running; the session on screen stays.
    pub fn cancel(&self) {
        self.send([AppCommand::Cancel]);
    }

    /// Fits the model to the view.
    pub fn frame(&self) {
        self.send([AppCommand::Frame]);
    }

    /// The spatial filter at page point (x, y), CSS pixels: what a click there does
    /// (`{add: true}`: what a shift-click does).
    pub fn pick(&self, x: f32, y: f32, options: JsValue) {
        let add = get(&options, "add").as_bool().unwrap_or(false);
        self.send([AppCommand::Pick { x, y, add }]);
    }

    /// Removes the spatial filter's regions.
    #[wasm_bindgen(js_name = clearFilter)]
    pub fn clear_filter(&self) {
        self.send([AppCommand::ClearFilter]);
    }

    /// Changes display settings, e.g. `{wireframe: true, rescale: "level"}`: true, or the
    /// message naming the key that is unknown or of the wrong type.
    pub fn set(&self, settings: JsValue) -> JsValue {
        match settings_of(&settings) {
            Ok(list) => {
                self.send(list);
                JsValue::TRUE
            }
            Err(e) => {
                web_sys::console::error_1(&JsValue::from_str(&e));
                JsValue::from_str(&e)
            }
        }
    }

    /// The page's state as of the last frame (README lists its keys), or null before it.
    pub fn status(&self) -> JsValue {
        self.bridge
            .borrow()
            .status
            .as_ref()
            .map_or(JsValue::NULL, |(_, o)| o.clone())
    }

    /// The `<iframe>` that embeds the view on screen (what "Copy embed code" copies), or
    /// null before a summary is on screen.
    #[wasm_bindgen(js_name = embedCode)]
    pub fn embed_code(&self) -> JsValue {
        self.bridge
            .borrow()
            .embed
            .as_deref()
            .map_or(JsValue::NULL, JsValue::from_str)
    }

    /// Where the 3D view, the timeline, its rows and the named controls were drawn, in
    /// CSS pixels.
    pub fn layout(&self) -> JsValue {
        let mut b = self.bridge.borrow_mut();
        let Some((layout, js)) = &mut b.layout else {
            return JsValue::NULL;
        };
        js.get_or_insert_with(|| layout.to_js()).clone()
    }
}

/// Puts the handle on `window.threedflow` and starts listening for what engages the
/// wheel.
pub(super) fn install_js_api(
    bridge: &Rc<RefCell<Bridge>>,
    ctx: &egui::Context,
) -> Vec<Closure<dyn FnMut(JsValue)>> {
    let handle = ThreeFlowHandle {
        bridge: bridge.clone(),
        ctx: ctx.clone(),
    };
    set(&window(), "threedflow", &JsValue::from(handle));
    let mut keep = Vec::new();
    // Wheel capture starts with a click into the canvas and ends when the page loses focus.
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
