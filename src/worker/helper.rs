//! A helper worker's side of a read on several workers (`helpers`, wasm32): it opens
//! the file it is given, then inflates and parses each snapshot it is asked for, from the
//! parts of the file handed over with the request, and sends it back (after its first,
//! as its changes from the one it sent before, `helper_protocol`). An OBJ is parsed only
//! where its text differs from the last one's (`io::obj_lines`).

use super::blob::{zip_source_expecting, Hinted};
use super::helper_protocol::{kept, parsed_message, FromHelper, ToHelper};
use super::wire;
use crate::flow::PolyMesh;
use crate::io::obj_lines::ObjLines;
use crate::io::{classify, parse_snapshot_after, EntryKind, ParsedSnapshot, KEPT_TEXT};
use std::cell::RefCell;
use wasm_bindgen::prelude::*;
use wasm_bindgen::JsCast;
use web_sys::{DedicatedWorkerGlobalScope, MessageEvent};

fn scope() -> DedicatedWorkerGlobalScope {
    js_sys::global().unchecked_into()
}

thread_local! {
    /// The zip a helper reads from, or why it could not be opened.
    static OPENED: RefCell<Option<Result<Hinted, String>>> =
        const { RefCell::new(None) };
    /// The mesh a helper sent last, where kept (`helper_protocol::kept`): its next one is
    /// sent as the changes from it. With the text it was read from, where an OBJ the
    /// fast path read (up to `io::KEPT_TEXT`): the next is parsed only where its text
    /// differs (`io::obj_lines`).
    static SENT: RefCell<Option<(PolyMesh, Option<ObjLines>)>> = const { RefCell::new(None) };
}

fn post_to_reader(msg: &FromHelper, buffers: &[&[u8]]) {
    let (v, transfer) = wire::envelope(msg, buffers);
    if let Err(e) = scope().post_message_with_transfer(&v, &transfer) {
        web_sys::console::error_2(&JsValue::from_str("helper: postMessage failed"), &e);
    }
}

/// Parses snapshot `index`, the entry `entry`, from the parts of the file handed over
/// with the request (`parts`) and, for what lies outside them, the file.
fn parse_one(
    index: usize,
    entry: &str,
    parts: Vec<(u64, Vec<u8>)>,
) -> Result<(ParsedSnapshot, Option<ObjLines>), String> {
    let EntryKind::Mesh(format) = classify(entry) else {
        return Err(format!("{entry}: not a snapshot; reload the page"));
    };
    OPENED.with(|o| match &mut *o.borrow_mut() {
        Some(Ok((source, expected, preloaded))) => {
            // Only this entry is read from the file: the entries between are the other
            // helpers'.
            expected.set(source.entry_extent(entry));
            *preloaded.borrow_mut() = parts;
            let parsed = SENT.with(|sent| {
                let sent = sent.borrow();
                let before = sent.as_ref().and_then(|(m, l)| Some((l.as_ref()?, m)));
                parse_snapshot_after(source, entry, format, before).map_err(|e| e.to_string())
            });
            preloaded.borrow_mut().clear();
            parsed
        }
        Some(Err(e)) => Err(e.clone()),
        None => Err(format!(
            "snapshot {index}: the helper was given no file; reload the page"
        )),
    })
}

fn serve_message(data: JsValue) {
    match wire::open::<ToHelper>(&data, "the reading worker") {
        Ok((ToHelper::Open { name }, _, mut blobs)) => {
            let opened = match blobs.pop() {
                Some(blob) => zip_source_expecting(&name, blob),
                None => Err(format!(
                    "{name}: the helper was given no file; reload the page"
                )),
            };
            OPENED.with(|o| *o.borrow_mut() = Some(opened));
            SENT.with(|s| s.borrow_mut().take());
        }
        Ok((
            ToHelper::Parse {
                index,
                entry,
                parts,
            },
            buffers,
            _,
        )) => match parse_one(index, &entry, parts.into_iter().zip(buffers).collect()) {
            Ok((p, lines)) => {
                let before = SENT.with(|s| s.borrow_mut().take()).map(|(m, _)| m);
                let (msg, buffers) = parsed_message(index, &p, before.as_ref());
                let refs: Vec<&[u8]> = buffers.iter().map(|b| &b[..]).collect();
                post_to_reader(&msg, &refs);
                drop(buffers);
                let lines = lines.filter(|l| l.len() <= KEPT_TEXT);
                let sent = kept(&p.mesh).then_some((p.mesh, lines));
                SENT.with(|s| *s.borrow_mut() = sent);
            }
            Err(message) => post_to_reader(&FromHelper::Failed { index, message }, &[]),
        },
        Err(message) => post_to_reader(
            &FromHelper::Failed {
                index: usize::MAX,
                message,
            },
            &[],
        ),
    }
}

/// A helper's message loop: it says it is ready, then answers each request.
pub fn serve() {
    let on_message =
        Closure::<dyn FnMut(MessageEvent)>::new(move |ev: MessageEvent| serve_message(ev.data()));
    scope().set_onmessage(Some(on_message.as_ref().unchecked_ref()));
    on_message.forget();
    post_to_reader(&FromHelper::Ready, &[]);
}
