//! JSON stroke sidecars (ALGORITHM.md §1): `{"strokes":[{"brush":…,"radius":…,"points":[[x,y,z],…]}],
//! "tool":…}`. Unknown fields are ignored; a broken sidecar is a warning, not an error, so
//! one bad annotation never blocks a session.

use crate::flow::{Annotation, Stroke};
use serde::{Deserialize, Serialize};
use serde_json::Value;

/// A sidecar as written: the file's own types, so that renaming a field of the engine's
/// [`Annotation`] cannot change the format.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SidecarRecord {
    /// The tool or operator name.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tool: Option<String>,
    /// Brush strokes.
    #[serde(default)]
    pub strokes: Vec<StrokeRecord>,
}

/// One stroke of a [`SidecarRecord`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StrokeRecord {
    /// Brush name.
    pub brush: String,
    /// Brush radius, when recorded.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub radius: Option<f64>,
    /// Path points.
    pub points: Vec<[f64; 3]>,
}

impl From<&Annotation> for SidecarRecord {
    fn from(a: &Annotation) -> SidecarRecord {
        SidecarRecord {
            tool: a.tool.clone(),
            strokes: a
                .strokes
                .iter()
                .map(|s| StrokeRecord {
                    brush: s.brush.clone(),
                    radius: s.radius,
                    points: s.points.clone(),
                })
                .collect(),
        }
    }
}

impl From<SidecarRecord> for Annotation {
    fn from(r: SidecarRecord) -> Annotation {
        Annotation {
            tool: r.tool,
            strokes: r
                .strokes
                .into_iter()
                .map(|s| Stroke {
                    brush: s.brush,
                    radius: s.radius,
                    points: s.points,
                })
                .collect(),
        }
    }
}

/// Writes an annotation as sidecar JSON (what [`read_sidecar`] reads back).
pub fn write_sidecar(a: &Annotation) -> String {
    // Serializing plain strings and numbers cannot fail.
    serde_json::to_string(&SidecarRecord::from(a)).unwrap_or_default()
}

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
