//! How a protocol message crosses `postMessage` (wasm32): `{msg, buffers}`, the buffers
//! transferred rather than copied. Both ends use these two functions.

use super::protocol::{decode, encode, Buffers};
use js_sys::{Array, ArrayBuffer, Object, Reflect, Uint8Array};
use serde::{Deserialize, Serialize};
use wasm_bindgen::{JsCast, JsValue};

/// The object to post for `msg` with its `buffers`, and the buffers to transfer.
pub fn envelope<T: Serialize>(msg: &T, buffers: &[&[u8]]) -> (JsValue, Array) {
    let o = Object::new();
    let list = Array::new();
    for b in buffers {
        list.push(&Uint8Array::from(*b).buffer());
    }
    let _ = Reflect::set(&o, &"msg".into(), &JsValue::from_str(&encode(msg)));
    let _ = Reflect::set(&o, &"buffers".into(), &list);
    (o.into(), list)
}

/// Reads a posted message; `from` names the sender in errors.
pub fn open<T>(data: &JsValue, from: &str) -> Result<(T, Vec<Vec<u8>>), String>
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
        buffers.push(Uint8Array::new(&b).to_vec());
    }
    let msg = decode(&json, buffers.len(), from)?;
    Ok((msg, buffers))
}
