//! JSON stroke sidecars (SPEC §1): `{"strokes":[{"brush":…,"radius":…,"points":[[x,y,z],…]}],
//! "tool":…}`. Unknown fields are ignored; a broken sidecar is a warning, not an error, so
//! one bad annotation never blocks a session.

use crate::flow::{Annotation, Stroke};
use serde_json::Value;

/// Parses a sidecar; `Err` carries a warning for the import report.
pub fn read_sidecar(entry: &str, bytes: &[u8]) -> Result<Annotation, String> {
    let v: Value = serde_json::from_slice(bytes).map_err(|e| {
        format!(
            "{entry}, line {}: sidecar is not valid JSON ({e}); its annotation is ignored",
            e.line()
        )
    })?;
    let tool = v
        .get("tool")
        .or_else(|| v.get("op"))
        .and_then(Value::as_str)
        .map(str::to_string);
    let mut strokes = Vec::new();
    if let Some(list) = v.get("strokes").and_then(Value::as_array) {
        for s in list {
            let brush = s
                .get("brush")
                .and_then(Value::as_str)
                .unwrap_or("unknown")
                .to_string();
            let radius = s.get("radius").and_then(Value::as_f64);
            let points = s
                .get("points")
                .and_then(Value::as_array)
                .map(|pts| {
                    pts.iter()
                        .filter_map(|p| {
                            let a = p.as_array()?;
                            Some([
                                a.first()?.as_f64()?,
                                a.get(1)?.as_f64()?,
                                a.get(2)?.as_f64()?,
                            ])
                        })
                        .collect()
                })
                .unwrap_or_default();
            strokes.push(Stroke {
                brush,
                radius,
                points,
            });
        }
    }
    Ok(Annotation { tool, strokes })
}
