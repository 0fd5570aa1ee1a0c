//! `window.threedflow`: the JS API's closures and what they ask for (the bridge), the
//! status object and the `threedflow-status` event, and `layout()`.

use super::*;

/// Shared with the JS API closures.
#[derive(Default)]
pub(super) struct Bridge {
    /// What the JS API asked for since the last frame, in order.
    pub(super) commands: Vec<AppCommand>,
    pub(super) status: Option<JsValue>,
    pub(super) layout: Option<JsValue>,
}

/// Reads `threedflow.set`'s argument; an unknown key or a wrong type is an error that
/// names it.
pub(super) fn settings_of(v: &JsValue) -> Result<Vec<Setting>, String> {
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

impl ThreeFlowApp {
    pub(super) fn status_object(&self) -> JsValue {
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
            &JsValue::from_str(if self.display.level_rescale {
                "level"
            } else {
                "local"
            }),
        );
        set(&o, "renderer", &JsValue::from_str(&self.renderer));
        for (k, v) in [
            ("wireframe", self.display.wireframe),
            ("highlight", self.display.highlight),
            ("strokes", self.display.strokes),
            ("before", self.display.before),
            ("legend", self.display.legend),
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

    pub(super) fn publish_status(&mut self) {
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
        if let Some(r) = self.timeline.rect {
            set(&layout, "timeline", &rect_js(r));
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
        for (k, r) in &self.timeline.rows {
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
}

pub(super) fn install_js_api(
    bridge: &Rc<RefCell<Bridge>>,
    ctx: &egui::Context,
) -> Vec<Closure<dyn FnMut(JsValue)>> {
    let api = Object::new();
    let (b, c) = (bridge.clone(), ctx.clone());
    let load = Closure::<dyn FnMut(JsValue)>::new(move |url: JsValue| {
        if let Some(u) = url.as_string() {
            b.borrow_mut().commands.push(AppCommand::LoadUrl(u));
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
            b.borrow_mut().commands.push(AppCommand::SelectLevel {
                level: level.as_f64().unwrap_or(1.0) as usize,
                step: step.as_f64().unwrap_or(0.0) as usize,
            });
            c.request_repaint();
        });
    set(&api, "load", load.as_ref());
    set(&api, "status", status.as_ref());
    set(&api, "layout", layout.as_ref());
    set(&api, "select", select.as_ref());
    // Calls without arguments.
    for (name, cmd) in [("cancel", AppCommand::Cancel), ("frame", AppCommand::Frame)] {
        let (b, c) = (bridge.clone(), ctx.clone());
        let f = Closure::<dyn FnMut()>::new(move || {
            b.borrow_mut().commands.push(cmd.clone());
            c.request_repaint();
        });
        set(&api, name, f.as_ref());
        f.forget();
    }
    let (b, c) = (bridge.clone(), ctx.clone());
    let set_fn =
        Closure::<dyn FnMut(JsValue) -> JsValue>::new(move |v: JsValue| match settings_of(&v) {
            Ok(list) => {
                b.borrow_mut()
                    .commands
                    .extend(list.into_iter().map(AppCommand::Set));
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
