//! Web-only glue: DOM and browser helpers (property access, the clock, the URL's
//! parameters, downloads in and out, the file picker, PNG encoding, local storage).

use super::*;

pub(super) fn set(o: &Object, k: &str, v: &JsValue) {
    let _ = Reflect::set(o, &JsValue::from_str(k), v);
}

pub(super) fn get(o: &JsValue, k: &str) -> JsValue {
    Reflect::get(o, &JsValue::from_str(k)).unwrap_or(JsValue::UNDEFINED)
}

pub(super) fn window() -> web_sys::Window {
    web_sys::window().expect("a window")
}

pub(super) fn base_url(rel: &str) -> String {
    let doc = window().document();
    let base = doc
        .and_then(|d| d.base_uri().ok().flatten())
        .unwrap_or_default();
    web_sys::Url::new_with_base(rel, &base)
        .map(|u| u.href())
        .unwrap_or_else(|_| rel.to_string())
}

pub(super) fn now_ms() -> f64 {
    window().performance().map(|p| p.now()).unwrap_or(0.0)
}

/// One repaint, soon. `Context::request_repaint` makes two (egui repaints once more, "to
/// let things settle"), and where the page is drawn on the CPU each frame costs the
/// renderer a third of a second of a core: the page asks for the one it needs, and egui
/// asks for more where its widgets need them.
pub(super) trait RepaintOnce {
    /// The next frame, and only that one.
    fn repaint_once(&self);
}

impl RepaintOnce for egui::Context {
    fn repaint_once(&self) {
        self.request_repaint_after(std::time::Duration::from_millis(1));
    }
}

pub(super) fn param(name: &str) -> Option<String> {
    let search = window().location().search().ok()?;
    web_sys::UrlSearchParams::new_with_str(&search)
        .ok()?
        .get(name)
}

pub(super) fn warn(msg: &str) {
    web_sys::console::warn_1(&JsValue::from_str(msg));
}

/// Whether the legend starts unfolded: on the first visit to the page itself (noted in
/// the browser's storage once shown); an embed starts with it folded (its frame is small,
/// and the Legend button is there) and does not count as the visit.
pub(super) fn legend_first_visit(embed: bool) -> bool {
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

pub(super) fn rect_js(r: Rect) -> JsValue {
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

/// Downloads `url` into a blob (browser memory, spilled to disk by the browser when
/// large; neither the page's memory nor a JavaScript copy holds it), reporting progress
/// to `inbox` (redrawn at most every `every`). `XMLHttpRequest` rather than `fetch`: it hands over the body as a blob and
/// still reports progress, where reading a `fetch` stream for progress would copy every
/// chunk once more. Aborting `signal` stops it.
pub(super) async fn download(
    url: &str,
    signal: Option<web_sys::AbortSignal>,
    inbox: &Inbox,
    ctx: &egui::Context,
    every: Rc<std::cell::Cell<std::time::Duration>>,
) -> Result<web_sys::Blob, String> {
    let network = || {
        format!(
            "could not download {url}: a network error, or the server does not allow \
             cross-origin requests (CORS)"
        )
    };
    let fail = |e: JsValue| format!("could not download {url}: {e:?}");
    let xhr = web_sys::XmlHttpRequest::new().map_err(fail)?;
    xhr.open("GET", url).map_err(fail)?;
    xhr.set_response_type(web_sys::XmlHttpRequestResponseType::Blob);
    let (ib, c) = (inbox.clone(), ctx.clone());
    let on_progress =
        Closure::<dyn FnMut(web_sys::ProgressEvent)>::new(move |e: web_sys::ProgressEvent| {
            let total = e.length_computable().then(|| e.total());
            ib.borrow_mut().push_back(Msg::Download(e.loaded(), total));
            c.request_repaint_after(every.get());
        });
    xhr.set_onprogress(Some(on_progress.as_ref().unchecked_ref()));
    // Settles with "load", "error" or "abort".
    let x2 = xhr.clone();
    let done = js_sys::Promise::new(&mut |resolve, _| {
        for ev in ["load", "error", "abort"] {
            let r = resolve.clone();
            let f = Closure::once_into_js(move |_: JsValue| {
                let _ = r.call1(&JsValue::NULL, &JsValue::from_str(ev));
            });
            let _ = x2.add_event_listener_with_callback(ev, f.unchecked_ref());
        }
    });
    let on_abort = signal.as_ref().map(|sig| {
        let x3 = xhr.clone();
        let f = Closure::<dyn FnMut(JsValue)>::new(move |_| {
            let _ = x3.abort();
        });
        let _ = sig.add_event_listener_with_callback("abort", f.as_ref().unchecked_ref());
        f
    });
    xhr.send().map_err(fail)?;
    let how = wasm_bindgen_futures::JsFuture::from(done)
        .await
        .ok()
        .and_then(|v| v.as_string())
        .unwrap_or_default();
    drop(on_progress);
    drop(on_abort);
    match how.as_str() {
        "load" => {}
        "abort" => return Err(format!("the download of {url} was cancelled")),
        _ => return Err(network()),
    }
    let status = xhr.status().unwrap_or(0);
    if !(200..300).contains(&status) {
        return Err(format!(
            "could not download {url}: the server answered {status} {}",
            xhr.status_text().unwrap_or_default()
        ));
    }
    xhr.response()
        .map_err(fail)?
        .dyn_into::<web_sys::Blob>()
        .map_err(|_| format!("could not download {url}: the answer is not a file"))
}

/// The bytes as a blob (the few paths that hold bytes: a dropped file the browser gave
/// no handle for).
pub(super) fn blob_of(bytes: &[u8]) -> Result<web_sys::Blob, String> {
    let arr = Array::new();
    arr.push(&Uint8Array::from(bytes));
    web_sys::Blob::new_with_u8_array_sequence(&arr).map_err(|e| format!("{e:?}"))
}

/// Offers `bytes` as a download named `name`; returns the name, or what went wrong.
pub(super) fn save_bytes(name: &str, bytes: &[u8], mime: &str) -> Result<String, String> {
    let arr = Array::new();
    arr.push(&Uint8Array::from(bytes));
    let opts = web_sys::BlobPropertyBag::new();
    opts.set_type(mime);
    let blob = web_sys::Blob::new_with_u8_array_sequence_and_options(&arr, &opts)
        .map_err(|e| format!("could not save {name}: {e:?}"))?;
    save_blob(name, &blob)
}

/// Offers a blob as a download named `name`.
pub(super) fn save_blob(name: &str, blob: &web_sys::Blob) -> Result<String, String> {
    let fail = |e: JsValue| format!("could not save {name}: {e:?}");
    let url = web_sys::Url::create_object_url_with_blob(blob).map_err(fail)?;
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

/// Opens the browser's file chooser; the files picked are opened by `now` at once, or
/// else by the next frame.
pub(super) fn pick_files(inbox: Inbox, ctx: egui::Context, now: Option<jobs::OpenNow>) {
    let Some(doc) = window().document() else {
        return;
    };
    let Ok(input) = doc.create_element("input") else {
        return;
    };
    let input: web_sys::HtmlInputElement = input.unchecked_into();
    input.set_type("file");
    input.set_multiple(true);
    input.set_accept(".zip,.3dflow,.obj,.gltf,.glb,.ply,.stl,.json");
    let inp = input.clone();
    let on_change = Closure::<dyn FnMut(JsValue)>::new(move |_| {
        let Some(files) = inp.files() else { return };
        let list: Vec<web_sys::File> = (0..files.length()).filter_map(|i| files.get(i)).collect();
        // The files as the browser holds them: the worker reads them where they lie.
        let out: Vec<(String, web_sys::Blob)> =
            list.into_iter().map(|f| (f.name(), f.into())).collect();
        if !out.is_empty() {
            let name = if out.len() == 1 {
                out[0].0.clone()
            } else {
                format!("{} files", out.len())
            };
            let msg = match &now {
                Some(now) if now.post(&name, &out) => Msg::Opened(name),
                _ => Msg::Open(name, out),
            };
            inbox.borrow_mut().push_back(msg);
            ctx.repaint_once();
        }
    });
    input.set_onchange(Some(on_change.as_ref().unchecked_ref()));
    on_change.forget();
    input.click();
}

pub(super) fn encode_png(img: &egui::ColorImage) -> Result<Vec<u8>, String> {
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

/// The page's own address without `embed=1`, for the embed's link to the full page.
pub(super) fn full_page_url() -> String {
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

thread_local! {
    /// The channel [`yield_to_browser`] posts to itself through (made once), and the
    /// yields waiting for their message, in order.
    static YIELDS: (Option<web_sys::MessageChannel>, RefCell<VecDeque<js_sys::Function>>) = {
        let ch = web_sys::MessageChannel::new().ok();
        if let Some(ch) = &ch {
            let on = Closure::<dyn FnMut()>::new(|| {
                if let Some(resolve) = YIELDS.with(|y| y.1.borrow_mut().pop_front()) {
                    let _ = resolve.call0(&JsValue::NULL);
                }
            });
            ch.port1().set_onmessage(Some(on.as_ref().unchecked_ref()));
            on.forget();
        }
        (ch, RefCell::new(VecDeque::new()))
    };
}

/// Lets the browser run what waits (input, a frame, the worker's messages) before going
/// on: a message posted to ourselves, which, unlike a nested timer, is not held back 4 ms.
pub(super) async fn yield_to_browser() {
    let promise = js_sys::Promise::new(&mut |resolve, _| {
        let posted = YIELDS.with(|(ch, waiting)| match ch {
            // Queued after the post: its message is handled in a later task.
            Some(ch) if ch.port2().post_message(&JsValue::NULL).is_ok() => {
                waiting.borrow_mut().push_back(resolve.clone());
                true
            }
            _ => false,
        });
        if !posted {
            let _ = window().set_timeout_with_callback(&resolve);
        }
    });
    let _ = wasm_bindgen_futures::JsFuture::from(promise).await;
}
