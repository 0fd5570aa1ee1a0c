//! The worker's side: reads, diffs and summarizes, posting progress at most every 50 ms.

use crate::flow::{Control, Phase, Session, Summary, Weights};
use crate::io::{read_session, session_bin, summary_json, Source};
use js_sys::{Array, ArrayBuffer, Object, Reflect, Uint8Array};
use std::cell::RefCell;
use wasm_bindgen::prelude::*;
use wasm_bindgen::JsCast;
use web_sys::{DedicatedWorkerGlobalScope, MessageEvent};

thread_local! {
    static SESSION: RefCell<Option<Session>> = const { RefCell::new(None) };
}

fn scope() -> DedicatedWorkerGlobalScope {
    js_sys::global().unchecked_into()
}

fn set(o: &Object, k: &str, v: &JsValue) {
    let _ = Reflect::set(o, &JsValue::from_str(k), v);
}

fn get(o: &JsValue, k: &str) -> JsValue {
    Reflect::get(o, &JsValue::from_str(k)).unwrap_or(JsValue::UNDEFINED)
}

fn post(kind: &str, fields: &[(&str, JsValue)], transfer: Option<&JsValue>) {
    let o = Object::new();
    set(&o, "kind", &JsValue::from_str(kind));
    for (k, v) in fields {
        set(&o, k, v);
    }
    let r = match transfer {
        Some(t) => scope().post_message_with_transfer(&o, &Array::of1(t)),
        None => scope().post_message(&o),
    };
    if let Err(e) = r {
        web_sys::console::error_2(&JsValue::from_str("worker: postMessage failed"), &e);
    }
}

fn post_error(message: &str) {
    post("error", &[("message", JsValue::from_str(message))], None);
}

fn bytes_of(v: &JsValue) -> Vec<u8> {
    if v.is_instance_of::<ArrayBuffer>() {
        Uint8Array::new(v).to_vec()
    } else if v.is_instance_of::<Uint8Array>() {
        v.clone().unchecked_into::<Uint8Array>().to_vec()
    } else {
        Vec::new()
    }
}

fn weights_of(msg: &JsValue) -> Weights {
    let w = get(msg, "weights");
    if let Some(arr) = w.dyn_ref::<Array>() {
        let v: Vec<f64> = arr.iter().filter_map(|x| x.as_f64()).collect();
        if let Some(w) = super::weights_from(&v) {
            return w;
        }
    }
    Weights::default()
}

/// A control that posts progress at most every 50 ms.
fn control<'a>(last: &'a RefCell<f64>) -> Control<'a> {
    Control::new(
        move |p| {
            let now = js_sys::Date::now();
            let mut l = last.borrow_mut();
            if now - *l >= 50.0 || p.done == p.total {
                *l = now;
                let phase = match p.phase {
                    Phase::Reading => "reading",
                    Phase::Graph => "graph",
                    Phase::Summarizing => "summarizing",
                };
                post(
                    "progress",
                    &[
                        ("phase", JsValue::from_str(phase)),
                        ("done", JsValue::from_f64(p.done as f64)),
                        ("total", JsValue::from_f64(p.total as f64)),
                    ],
                    None,
                );
            }
        },
        None,
    )
}

fn summarize_and_post(session: &Session, weights: Weights) {
    let last = RefCell::new(0.0);
    let t0 = js_sys::Date::now();
    let mut ctl = control(&last);
    let result = Summary::compute(session, weights, &mut ctl);
    drop(ctl);
    match result {
        Ok(sum) => {
            let json = summary_json::to_json(session, &sum);
            let secs = (js_sys::Date::now() - t0) / 1000.0;
            post(
                "summary",
                &[
                    ("json", JsValue::from_str(&json)),
                    ("seconds", JsValue::from_f64(secs)),
                ],
                None,
            );
        }
        Err(e) => post_error(&e.to_string()),
    }
}

fn handle(msg: JsValue) {
    let kind = get(&msg, "kind").as_string().unwrap_or_default();
    let name = get(&msg, "name")
        .as_string()
        .unwrap_or_else(|| "session".into());
    let weights = weights_of(&msg);
    match kind.as_str() {
        "open" | "files" => {
            let source = if kind == "open" {
                Source::zip_bytes(&name, bytes_of(&get(&msg, "data")))
            } else {
                let files: Vec<(String, Vec<u8>)> = get(&msg, "files")
                    .dyn_into::<Array>()
                    .map(|a| {
                        a.iter()
                            .map(|f| {
                                (
                                    get(&f, "name").as_string().unwrap_or_default(),
                                    bytes_of(&get(&f, "data")),
                                )
                            })
                            .collect()
                    })
                    .unwrap_or_default();
                Ok(Source::files(&name, files))
            };
            let mut source = match source {
                Ok(s) => s,
                Err(e) => return post_error(&e.to_string()),
            };
            let last = RefCell::new(0.0);
            let t0 = js_sys::Date::now();
            let mut ctl = control(&last);
            let read = read_session(&mut source, &mut ctl);
            drop(ctl);
            let (session, import) = match read {
                Ok(r) => r,
                Err(e) => return post_error(&e.to_string()),
            };
            drop(source);
            let read_secs = (js_sys::Date::now() - t0) / 1000.0;
            let bin = session_bin::encode(&session);
            let buf = Uint8Array::from(bin.as_slice()).buffer();
            let info = serde_json::json!({
                "skipped": import.skipped,
                "seconds": read_secs,
                "snapshots": session.num_deltas(),
            })
            .to_string();
            post(
                "session",
                &[
                    ("data", buf.clone().into()),
                    ("info", JsValue::from_str(&info)),
                ],
                Some(&buf.into()),
            );
            summarize_and_post(&session, weights);
            SESSION.with(|s| *s.borrow_mut() = Some(session));
        }
        // A fresh worker (after a cancel) takes over the page's session.
        "adopt" => match session_bin::decode(&bytes_of(&get(&msg, "data"))) {
            Ok(session) => SESSION.with(|s| *s.borrow_mut() = Some(session)),
            Err(e) => post_error(&e.to_string()),
        },
        "summarize" => SESSION.with(|s| match &*s.borrow() {
            Some(session) => summarize_and_post(session, weights),
            None => post_error("no session is loaded; open one first"),
        }),
        other => post_error(&format!("worker: unknown message '{other}'")),
    }
}

/// Installs the message handler and says "ready".
pub fn start() {
    console_error_panic_hook::set_once();
    let on_message =
        Closure::<dyn FnMut(MessageEvent)>::new(move |ev: MessageEvent| handle(ev.data()));
    scope().set_onmessage(Some(on_message.as_ref().unchecked_ref()));
    on_message.forget();
    post("ready", &[], None);
}
