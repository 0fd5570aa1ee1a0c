//! Deep links: the view on screen as a URL fragment (`#level=5&step=2&cam=…&show=change`),
//! and back. The page writes the fragment as the visitor moves (a new history entry for
//! each level or step, the camera and settings updating the current one), and applies a
//! fragment on load, on back/forward and from a `.3dflow` bundle.
//!
//! `level` and `step` count as `threedflow.select()` and `status()` do: the level by its
//! number of steps, the step from 0. Display options use the names of
//! `threedflow.set()`; an option at its default is left out, so a short link is the
//! default view. The fragment describes the whole view: an option it leaves out is at its
//! default. The legend is the page's own (not part of the view).

use super::command::{AppCommand, Display, Highlight, Rescale, Setting, Show};
use crate::flow::{CostKind, Weights};

/// Where the camera is, as [`crate::render::camera::OrbitCamera`] holds it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CameraView {
    /// Rotation about the up axis, radians.
    pub yaw: f32,
    /// Elevation, radians.
    pub pitch: f32,
    /// Distance from the target.
    pub distance: f32,
    /// The point orbited around.
    pub target: [f32; 3],
}

/// A view, as a link holds it.
#[derive(Clone, Debug, PartialEq)]
pub struct Link {
    /// The level (its number of steps) and the step in it (from 0).
    pub select: Option<(usize, usize)>,
    /// The camera.
    pub camera: Option<CameraView>,
    /// The display options (the legend is not part of a link).
    pub display: Display,
    /// The cost weights.
    pub weights: Weights,
    /// The cost's spatial term.
    pub cost: CostKind,
}

impl Default for Link {
    fn default() -> Link {
        Link {
            select: None,
            camera: None,
            display: Display::default(),
            weights: Weights::default(),
            cost: CostKind::Paper,
        }
    }
}

/// Four decimals, trailing zeros dropped ("0.5", "2.2", "-0.0001").
fn num(x: f32) -> String {
    let s = format!("{x:.4}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    match s {
        "-0" | "" => "0".into(),
        s => s.into(),
    }
}

fn flag(b: bool) -> &'static str {
    if b {
        "1"
    } else {
        "0"
    }
}

impl Link {
    /// The fragment (without `#`): `level`, `step`, `cam`, then each option away from
    /// its default, in a fixed order.
    pub fn to_fragment(&self) -> String {
        let mut out: Vec<(String, String)> = Vec::new();
        let mut put = |k: &str, v: String| out.push((k.to_string(), v));
        if let Some((level, step)) = self.select {
            put("level", level.to_string());
            put("step", step.to_string());
        }
        if let Some(c) = self.camera {
            let v = [
                c.yaw,
                c.pitch,
                c.distance,
                c.target[0],
                c.target[1],
                c.target[2],
            ];
            put("cam", v.map(num).join(","));
        }
        let d = &self.display;
        let z = Display::default();
        if d.show != z.show {
            put("show", d.show.name().into());
        }
        if d.highlight != z.highlight {
            put("highlight", d.highlight.name().into());
        }
        if d.rescale != z.rescale {
            put("rescale", d.rescale.name().into());
        }
        if d.strokes_kept != z.strokes_kept {
            put("annotations", num(d.strokes_kept as f32 / 100.0));
        }
        if d.warp_ms != z.warp_ms {
            put("warpMs", d.warp_ms.to_string());
        }
        for (k, a, b) in [
            ("wireframe", d.wireframe, z.wireframe),
            ("strokes", d.strokes, z.strokes),
            ("matcap", d.matcap, z.matcap),
            ("follow", d.follow, z.follow),
            ("mirror", d.mirror, z.mirror),
            ("interpolate", d.interpolate, z.interpolate),
            ("compare", d.compare, z.compare),
            ("artistView", d.artist_view, z.artist_view),
        ] {
            if a != b {
                put(k, flag(a).into());
            }
        }
        if self.weights != Weights::default() {
            // Shortest round-trip text: the same weights come back, so opening the link
            // re-summarizes only where the weights really differ.
            put("weights", self.weights.0.map(|w| w.to_string()).join(","));
        }
        if self.cost != CostKind::Paper {
            put("cost", self.cost.name().into());
        }
        out.iter()
            .map(|(k, v)| format!("{k}={v}"))
            .collect::<Vec<_>>()
            .join("&")
    }

    /// Reads a fragment (with or without `#`). What it does not understand is left at
    /// its default and named in the second value, for the console.
    pub fn parse(fragment: &str) -> (Link, Vec<String>) {
        let mut link = Link::default();
        let mut problems = Vec::new();
        let (mut level, mut step) = (None, None);
        let frag = fragment.strip_prefix('#').unwrap_or(fragment);
        for pair in frag.split('&').filter(|p| !p.is_empty()) {
            let (k, v) = pair.split_once('=').unwrap_or((pair, ""));
            let v = percent_decode(v);
            let bool_of = |v: &str| match v {
                "1" | "true" => Some(true),
                "0" | "false" => Some(false),
                _ => None,
            };
            let d = &mut link.display;
            let ok = match k {
                "level" => v.parse().ok().filter(|&l| l >= 1).map(|l| level = Some(l)),
                "step" => v.parse().ok().map(|s| step = Some(s)),
                "cam" => {
                    let f: Vec<f32> = v.split(',').filter_map(|t| t.parse().ok()).collect();
                    (f.len() == 6 && f.iter().all(|x| x.is_finite()) && f[2] > 0.0).then(|| {
                        link.camera = Some(CameraView {
                            yaw: f[0],
                            pitch: f[1],
                            distance: f[2],
                            target: [f[3], f[4], f[5]],
                        })
                    })
                }
                "show" => Show::from_name(&v).map(|s| d.show = s),
                "highlight" => Highlight::from_name(&v).map(|h| d.highlight = h),
                "rescale" => Rescale::from_name(&v).map(|r| d.rescale = r),
                "annotations" => v
                    .parse::<f64>()
                    .ok()
                    .filter(|a| (0.0..=1.0).contains(a))
                    .map(|a| *d = d.with(Setting::StrokesKept((a * 100.0).round() as u8))),
                "warpMs" => v
                    .parse::<u16>()
                    .ok()
                    .map(|ms| *d = d.with(Setting::WarpMs(ms))),
                "wireframe" => bool_of(&v).map(|b| d.wireframe = b),
                "strokes" => bool_of(&v).map(|b| d.strokes = b),
                "matcap" => bool_of(&v).map(|b| d.matcap = b),
                "follow" => bool_of(&v).map(|b| d.follow = b),
                "mirror" => bool_of(&v).map(|b| d.mirror = b),
                "interpolate" => bool_of(&v).map(|b| d.interpolate = b),
                "compare" => bool_of(&v).map(|b| d.compare = b),
                "artistView" => bool_of(&v).map(|b| d.artist_view = b),
                "weights" => {
                    let w: Vec<f64> = v.split(',').filter_map(|t| t.parse().ok()).collect();
                    <[f64; 4]>::try_from(w)
                        .ok()
                        .map(Weights)
                        .filter(|w| w.validate().is_ok())
                        .map(|w| link.weights = w)
                }
                "cost" => CostKind::from_name(&v).map(|c| link.cost = c),
                _ => {
                    problems.push(format!("unknown key '{k}'"));
                    Some(())
                }
            };
            if ok.is_none() {
                problems.push(format!("'{k}={v}' is not a value it takes"));
            }
        }
        match (level, step) {
            (Some(l), s) => link.select = Some((l, s.unwrap_or(0))),
            (None, Some(_)) => problems.push("'step' without a 'level'".into()),
            (None, None) => {}
        }
        (link, problems)
    }

    /// What the page runs to show this link from a page showing `display`: the display
    /// options that differ (the legend as it is), the weights and cost when they differ
    /// from `weights` and `cost` (a re-summarize), the selection, then the camera.
    pub fn commands(&self, display: &Display, weights: Weights, cost: CostKind) -> Vec<AppCommand> {
        let mut want = self.display;
        want.legend = display.legend;
        let mut out: Vec<AppCommand> = display
            .changes_to(&want)
            .into_iter()
            .map(AppCommand::Set)
            .collect();
        if self.weights != weights {
            out.push(AppCommand::SetWeights(self.weights));
        }
        if self.cost != cost {
            out.push(AppCommand::SetCost(self.cost));
        }
        if let Some((level, step)) = self.select {
            out.push(AppCommand::SelectLevel { level, step });
        }
        if let Some(c) = self.camera {
            out.push(AppCommand::SetCamera(c));
        }
        out
    }

    /// Whether `other` is another place in the session (level or step), which earns a
    /// history entry of its own, rather than the same place seen otherwise.
    pub fn moves_from(&self, other: &Link) -> bool {
        self.select != other.select
    }
}

/// `%XX` escapes decoded (a fragment copied from an address bar may carry them).
fn percent_decode(s: &str) -> String {
    let b = s.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        let hex = |c: u8| (c as char).to_digit(16);
        if b[i] == b'%' && i + 2 < b.len() {
            if let (Some(h), Some(l)) = (hex(b[i + 1]), hex(b[i + 2])) {
                out.push((h * 16 + l) as u8);
                i += 3;
                continue;
            }
        }
        out.push(b[i]);
        i += 1;
    }
    String::from_utf8_lossy(&out).into_owned()
}

/// The `<iframe>` that embeds the page at `page` (its address without query or
/// fragment) showing the session at `session_url` at `link`.
pub fn embed_code(page: &str, session_url: &str, link: &Link) -> String {
    let frag = link.to_fragment();
    let src = format!(
        "{page}?url={}&embed=1{}",
        url_encode(session_url),
        if frag.is_empty() {
            String::new()
        } else {
            format!("#{frag}")
        }
    );
    format!(
        "<iframe src=\"{}\" width=\"800\" height=\"600\" style=\"border:0\" \
         allow=\"fullscreen\" loading=\"lazy\" title=\"3DFlow: a modelling session, summarized\"></iframe>",
        src.replace('&', "&amp;").replace('"', "&quot;")
    )
}

/// A query value's reserved characters escaped.
fn url_encode(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for b in s.bytes() {
        match b {
            b'A'..=b'Z' | b'a'..=b'z' | b'0'..=b'9' | b'-' | b'_' | b'.' | b'~' | b'/' | b':' => {
                out.push(b as char)
            }
            _ => out.push_str(&format!("%{b:02X}")),
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn display_of(i: u64) -> Display {
        let bit = |k: u32| i >> k & 1 == 1;
        Display {
            highlight: Highlight::ALL[(i % 6) as usize],
            rescale: Rescale::ALL[((i / 6) % 3) as usize],
            show: Show::ALL[((i / 18) % 3) as usize],
            strokes_kept: [100, 50, 0, 37][((i / 54) % 4) as usize],
            warp_ms: [700, 100, 5000, 1234][((i / 216) % 4) as usize],
            wireframe: bit(10),
            strokes: bit(11),
            matcap: bit(12),
            follow: bit(13),
            mirror: bit(14),
            interpolate: bit(15),
            compare: bit(16),
            artist_view: bit(17),
            legend: false,
        }
    }

    #[test]
    fn a_link_reads_back_as_written() {
        let mut state = 0x9e37_79b9_7f4a_7c15u64;
        for _ in 0..2000 {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            let q = |x: u64| (x % 20000) as f32 / 1000.0 - 10.0;
            let link = Link {
                select: (state & 1 == 0)
                    .then(|| ((state >> 1) as usize % 300 + 1, (state >> 9) as usize % 300)),
                camera: (state & 2 == 0).then(|| CameraView {
                    yaw: q(state >> 3),
                    pitch: q(state >> 7) / 10.0,
                    distance: (state >> 11) as f32 % 50.0 / 10.0 + 0.01,
                    target: [q(state >> 13), q(state >> 17), q(state >> 19)],
                }),
                display: display_of(state >> 20),
                weights: if state & 4 == 0 {
                    Weights::default()
                } else {
                    Weights([1.0, 0.5, 1.0 / 3.0, 14.000001])
                },
                cost: CostKind::ALL[(state >> 5) as usize % 2],
            };
            let frag = link.to_fragment();
            let (back, problems) = Link::parse(&frag);
            assert!(problems.is_empty(), "{frag}: {problems:?}");
            // The camera to the link's four decimals, everything else exactly.
            match (back.camera, link.camera) {
                (Some(a), Some(b)) => {
                    let (a, b) = (
                        [
                            a.yaw,
                            a.pitch,
                            a.distance,
                            a.target[0],
                            a.target[1],
                            a.target[2],
                        ],
                        [
                            b.yaw,
                            b.pitch,
                            b.distance,
                            b.target[0],
                            b.target[1],
                            b.target[2],
                        ],
                    );
                    for (x, y) in a.iter().zip(&b) {
                        assert!((x - y).abs() <= 5.1e-5, "{frag}: {x} {y}");
                    }
                }
                (a, b) => assert_eq!(a, b, "{frag}"),
            }
            assert_eq!(
                Link {
                    camera: link.camera,
                    ..back.clone()
                },
                link,
                "{frag}"
            );
            // Written twice, the same text (a stable address for the same view).
            assert_eq!(back.to_fragment(), frag);
        }
        assert_eq!(Link::default().to_fragment(), "");
    }

    #[test]
    fn a_damaged_or_foreign_fragment_keeps_what_it_can() {
        let (l, p) = Link::parse("#level=5&step=x&show=sideways&zoom=3&wireframe=1&cam=1,2");
        assert_eq!(l.select, Some((5, 0)));
        assert!(l.display.wireframe);
        assert_eq!(l.display.show, Show::After);
        assert!(l.camera.is_none());
        assert_eq!(p.len(), 4, "{p:?}");
        assert!(p.iter().any(|m| m.contains("'zoom'")));
        let (l, p) = Link::parse("step=3&weights=-1,0,0,0&annotations=2");
        assert_eq!(l.select, None);
        assert_eq!(l.weights, Weights::default());
        assert_eq!(l.display.strokes_kept, 100);
        assert_eq!(p.len(), 3, "{p:?}");
        let (l, _) = Link::parse("level=3&show=change%20");
        assert_eq!(l.select, Some((3, 0)));
        let (l, p) = Link::parse("show=chang%65");
        assert!(p.is_empty());
        assert_eq!(l.display.show, Show::Change);
        assert_eq!(percent_decode("%4"), "%4");
        assert_eq!(percent_decode("a%2"), "a%2");
    }

    #[test]
    fn commands_take_a_page_to_the_link() {
        let link = Link::parse(
            "level=4&step=2&cam=1,0.5,3,0.5,0.5,0.5&show=before&mirror=1&cost=localized",
        )
        .0;
        let mut shown = Display {
            wireframe: true,
            legend: true,
            ..Display::default()
        };
        let cmds = link.commands(&shown, Weights::default(), CostKind::Paper);
        for c in &cmds {
            if let AppCommand::Set(s) = c {
                shown = shown.with(*s);
            }
        }
        assert_eq!(
            shown,
            Display {
                legend: true,
                ..link.display
            },
            "the legend stays as the visitor has it"
        );
        assert!(cmds.contains(&AppCommand::SetCost(CostKind::Localized)));
        assert!(cmds.contains(&AppCommand::SelectLevel { level: 4, step: 2 }));
        assert!(matches!(cmds.last(), Some(AppCommand::SetCamera(c)) if c.distance == 3.0));
        assert!(!cmds.iter().any(|c| matches!(c, AppCommand::SetWeights(_))));
        let again = Link::parse("level=4&step=3").0;
        assert!(again.moves_from(&link));
        let same_place = Link::parse("level=4&step=2&wireframe=1").0;
        assert!(!same_place.moves_from(&link));
    }

    #[test]
    fn embed_code_escapes_the_address() {
        let link = Link::parse("level=3&step=1").0;
        let code = embed_code(
            "https://example.org/3dflow/",
            "https://cdn.example.org/my session.zip",
            &link,
        );
        assert!(code.starts_with("<iframe src=\"https://example.org/3dflow/?url=https://cdn.example.org/my%20session.zip&amp;embed=1#level=3&amp;step=1\""), "{code}");
        assert!(code.ends_with("</iframe>"));
    }
}
