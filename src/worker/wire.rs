//! How a protocol message crosses `postMessage` (wasm32): `{msg, buffers, blobs}`, the
//! buffers transferred rather than copied, the blobs (files as the browser holds them)
//! passed by reference. Both ends use these functions.

use super::protocol::{decode, encode, Buffers, InBuffer};
use js_sys::{Array, ArrayBuffer, Object, Reflect, Uint8Array};
use serde::{Deserialize, Serialize};
use wasm_bindgen::{JsCast, JsValue};

/// The object to post for `msg` with its `buffers`, and the buffers to transfer.
pub fn envelope<T: Serialize>(msg: &T, buffers: &[&[u8]]) -> (JsValue, Array) {
    envelope_with_blobs(msg, buffers, &[])
}

/// The object to post for `msg` with its `buffers` and `blobs`, and the buffers to
/// transfer (a blob is not copied: the receiver reads it where it lies).
pub fn envelope_with_blobs<T: Serialize>(
    msg: &T,
    buffers: &[&[u8]],
    blobs: &[web_sys::Blob],
) -> (JsValue, Array) {
    let js: Vec<ArrayBuffer> = buffers
        .iter()
        .map(|b| Uint8Array::from(*b).buffer())
        .collect();
    envelope_js(msg, &js, blobs)
}

/// [`envelope_with_blobs`] for buffers already in JavaScript's memory (moved, not copied).
pub fn envelope_js<T: Serialize>(
    msg: &T,
    buffers: &[ArrayBuffer],
    blobs: &[web_sys::Blob],
) -> (JsValue, Array) {
    let o = Object::new();
    let b = Array::new();
    for x in blobs {
        b.push(x);
    }
    let _ = Reflect::set(&o, &"blobs".into(), &b);
    let list = Array::new();
    for b in buffers {
        list.push(b);
    }
    let _ = Reflect::set(&o, &"msg".into(), &JsValue::from_str(&encode(msg)));
    let _ = Reflect::set(&o, &"buffers".into(), &list);
    (o.into(), list)
}

/// A buffer as a message holds it, copied straight into the vector it is read into.
impl InBuffer for Uint8Array {
    fn byte_len(&self) -> usize {
        self.length() as usize
    }
    fn copy_into(&self, out: &mut [u8]) {
        Uint8Array::copy_to(self, out);
    }
}

/// A posted message, its buffers and its blobs.
pub type Opened<T> = (T, Vec<Vec<u8>>, Vec<web_sys::Blob>);

/// A posted message, its buffers where they lie (in JavaScript's memory, not yet copied
/// into this side's) and its blobs.
pub type OpenedJs<T> = (T, Vec<Uint8Array>, Vec<web_sys::Blob>);

/// Reads a posted message; `from` names the sender in errors. Its kind's count of
/// buffers is of buffers and blobs together.
pub fn open<T>(data: &JsValue, from: &str) -> Result<Opened<T>, String>
where
    T: for<'de> Deserialize<'de> + Buffers,
{
    let (msg, buffers, blobs) = open_js(data, from)?;
    Ok((msg, buffers.iter().map(Uint8Array::to_vec).collect(), blobs))
}

/// [`open`], the buffers left where they lie: the page copies a session of hundreds of
/// megabytes into its memory a slice at a time.
pub fn open_js<T>(data: &JsValue, from: &str) -> Result<OpenedJs<T>, String>
where
    T: for<'de> Deserialize<'de> + Buffers,
{
    let field = |k: &str| Reflect::get(data, &JsValue::from_str(k)).unwrap_or(JsValue::UNDEFINED);
    let Some(json) = field("msg").as_string() else {
        return Err(format!(
            "a message from {from} has no text; reload the page"
        ));
    };
    let list = field("buffers");
    let Some(list) = list.dyn_ref::<Array>() else {
        return Err(format!(
            "a message from {from} has no buffers list; reload the page"
        ));
    };
    let mut buffers = Vec::new();
    for b in list.iter() {
        if !b.is_instance_of::<ArrayBuffer>() {
            return Err(format!(
                "a message from {from} holds a buffer that is not an ArrayBuffer; reload the page"
            ));
        }
        buffers.push(Uint8Array::new(&b));
    }
    let mut blobs = Vec::new();
    if let Some(list) = field("blobs").dyn_ref::<Array>() {
        for b in list.iter() {
            match b.dyn_into::<web_sys::Blob>() {
                Ok(b) => blobs.push(b),
                Err(_) => {
                    return Err(format!(
                        "a message from {from} holds a file that is not a Blob; reload the page"
                    ))
                }
            }
        }
    }
    let msg = decode(&json, buffers.len() + blobs.len(), from)?;
    Ok((msg, buffers, blobs))
}

/// This side's wasm memory (the page's or the worker's), bytes; it only grows.
pub fn memory_bytes() -> u64 {
    wasm_bindgen::memory()
        .unchecked_into::<js_sys::WebAssembly::Memory>()
        .buffer()
        .unchecked_into::<ArrayBuffer>()
        .byte_length() as u64
}
