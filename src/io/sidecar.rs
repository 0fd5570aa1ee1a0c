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
    /// The artist's view (world → view, row by row).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub view: Option<[[f64; 4]; 4]>,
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
            view: a.view,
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
            view: r.view,
        }
    }
}

/// Writes an annotation as sidecar JSON (what [`read_sidecar`] reads back).
pub fn write_sidecar(a: &Annotation) -> String {
    // Serializing plain strings and numbers cannot fail.
    serde_json::to_string(&SidecarRecord::from(a)).unwrap_or_default()
}

/// A snapshot's annotation as the binary formats store it (`session_bin`, the bundle):
/// its sidecar's JSON, or nothing when it has none.
pub fn annotation_bytes(a: Option<&Annotation>) -> Vec<u8> {
    a.map(|a| write_sidecar(a).into_bytes()).unwrap_or_default()
}

/// [`annotation_bytes`] read back: nothing is no annotation.
pub fn annotation_from_bytes(b: &[u8]) -> Result<Option<Annotation>, serde_json::Error> {
    if b.is_empty() {
        return Ok(None);
    }
    serde_json::from_slice::<SidecarRecord>(b).map(|r| Some(r.into()))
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
    // A view is kept only when it is 4 rows of 4 finite numbers.
    let view = v.get("view").and_then(Value::as_array).and_then(|rows| {
        let mut m = [[0.0; 4]; 4];
        if rows.len() != 4 {
            return None;
        }
        for (i, row) in rows.iter().enumerate() {
            let row = row.as_array().filter(|r| r.len() == 4)?;
            for (j, x) in row.iter().enumerate() {
                m[i][j] = x.as_f64().filter(|x| x.is_finite())?;
            }
        }
        Some(m)
    });
    Ok(Annotation {
        tool,
        strokes,
        view,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_view_matrix_is_read_kept_through_a_round_trip_and_a_bad_one_dropped() {
        let json = r#"{"tool":"sculpt.brush_stroke","view":[[1,0,0,0],[0,0,1,-0.5],[0,-1,0,-7],[0,0,0,1]],
            "strokes":[{"brush":"Draw","points":[[0,0,0],[1,0,0]]}]}"#;
        let a = read_sidecar("0001.json", json.as_bytes()).expect("a sidecar");
        let want = [
            [1.0, 0.0, 0.0, 0.0],
            [0.0, 0.0, 1.0, -0.5],
            [0.0, -1.0, 0.0, -7.0],
            [0.0, 0.0, 0.0, 1.0],
        ];
        assert_eq!(a.view, Some(want));
        assert_eq!(a.strokes.len(), 1);
        let back = read_sidecar("x.json", write_sidecar(&a).as_bytes()).expect("written back");
        assert_eq!(back, a);
        for bad in [
            r#"{"view":[[1,0,0],[0,1,0],[0,0,1]]}"#,
            r#"{"view":[[1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,"x"]]}"#,
            r#"{"view":"front"}"#,
        ] {
            let a = read_sidecar("bad.json", bad.as_bytes()).expect("still a sidecar");
            assert_eq!(a.view, None, "{bad}");
        }
    }
}
