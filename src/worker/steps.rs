//! A step drawn by the worker, for a page that does not hold the session: a big session
//! stays in the worker alone, and the page receives what it draws. The page asks for a
//! tree node of the summary the worker posted (they number the summaries alike), as the
//! row of a level shows it, with the display options; the worker draws it with the
//! page's own step cache and answers with the step's figures and its geometry as five
//! buffers of `f32`s (triangles, edges, warp starts, fading triangles, strokes). The
//! page checks every length it reads. What the page shows of the session besides
//! ([`SessionFacts`]) travels with the session's arrival.

use super::protocol::{read_items, InBuffer};
use crate::app::command::Display;
use crate::app::state::ViewState;
use crate::app::step_cache::{DrawnStep, StepCache};
use crate::flow::levels::Levels;
use crate::flow::view::ReplayIndex;
use crate::flow::Session;
use crate::io::summary_json::SummaryFile;
use crate::render::step_mesh::{StepMesh, Vertex};
use serde::{Deserialize, Serialize};

/// What the page keeps of a session, whether or not it holds the session itself: its
/// counts, its name, each edit's tool and added area (the timeline's tooltips, the
/// captions), and its normalization (exports, the API).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SessionFacts {
    /// Original deltas (snapshots).
    pub deltas: usize,
    /// Face instances.
    pub instances: usize,
    /// Distinct vertices.
    pub vertices: usize,
    /// The first snapshot's name.
    pub name: String,
    /// Each delta's tool (`describe::delta_labels`).
    pub labels: Vec<String>,
    /// The area each delta adds, in the session's units (`describe::delta_areas`).
    pub areas: Vec<f64>,
    /// Snapshots whose sidecar holds the artist's view.
    pub artist_views: usize,
    /// The normalization's minimum corner.
    pub min: [f64; 3],
    /// The normalization's extent.
    pub extent: f64,
}

impl SessionFacts {
    /// The facts of `session`.
    pub fn of(session: &Session) -> SessionFacts {
        let (min, extent) = session.normalization();
        let n = session.num_deltas();
        SessionFacts {
            deltas: n,
            instances: session.num_instances(),
            vertices: session.num_vertices(),
            name: (session.snapshots.first())
                .map(|s| s.name.clone())
                .unwrap_or_default(),
            labels: crate::app::describe::delta_labels(session),
            areas: crate::app::describe::delta_areas(session, 0..n).collect(),
            artist_views: (0..n)
                .filter(|&d| session.annotation(d).is_some_and(|a| a.view.is_some()))
                .count(),
            min: min.to_array(),
            extent,
        }
    }

    /// The session's shape, as `worker::marks` and `worker::quality` check it.
    pub fn shape(&self) -> [u64; 3] {
        [
            self.deltas as u64,
            self.instances as u64,
            self.vertices as u64,
        ]
    }

    /// The facts as read are whole: one label and one area per delta.
    pub fn check(&self) -> Result<(), String> {
        if self.labels.len() != self.deltas || self.areas.len() != self.deltas {
            return Err(format!(
                "the worker described {} snapshots with {} labels and {} areas",
                self.deltas,
                self.labels.len(),
                self.areas.len()
            ));
        }
        Ok(())
    }
}

/// The page's request: step `node` of the summary numbered `summary`, as the row of
/// level `level` (its number of steps) shows it.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DrawAsk {
    /// The summary's number (the worker's count of the summaries it posted).
    pub summary: u64,
    /// The tree node.
    pub node: u32,
    /// The level whose row shows it.
    pub level: usize,
    /// How.
    pub display: Display,
}

/// The worker's answer, beside its five buffers.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DrawnInfo {
    /// As asked.
    pub summary: u64,
    /// As asked.
    pub node: u32,
    /// Faces drawn.
    pub faces: usize,
    /// Largest |magnitude| among the step's added vertices.
    pub max_magnitude: f64,
    /// Faces the step adds over its shown span.
    pub added: usize,
    /// Faces the step deletes over its shown span.
    pub deleted: usize,
    /// The step is shown against the initial mesh.
    pub from_initial: bool,
    /// With `display.artist_view`: the artist's eye and forward direction for the step.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub artist: Option<([f32; 3], [f32; 3])>,
    /// Why the worker could not draw it (the buffers then are empty).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub error: Option<String>,
    /// Seconds the worker spent on it.
    pub seconds: f64,
}

/// The buffers a drawn step travels in.
pub const BUFFERS: usize = 5;

/// A drawn step's geometry, as the buffers it travels in.
pub type Geometry = [Vec<u8>; BUFFERS];

/// What a new session's page will show first, sent with the request to read it: the
/// worker draws that step as soon as it has summarized and posts it with the summary, so
/// that the summary and its first step arrive in one message and show in one frame
/// (no request in between). The page sends it where no address names a step.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FirstStep {
    /// The display options the page will show the step with.
    pub display: Display,
    /// The timeline offers only the default levels (`ViewState::simplify`).
    pub simplify: bool,
    /// From this many face instances the page leaves the session to the worker (a
    /// smaller session's steps the page draws itself: none is drawn here).
    pub from_instances: usize,
}

impl FirstStep {
    /// The page leaves `session` to the worker, which draws its steps.
    pub fn worker_draws(&self, session: &Session) -> bool {
        session.num_instances() >= self.from_instances
    }
}

/// The first step drawn with its summary: what it was drawn as, and the figures beside
/// its buffers.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FirstDrawn {
    /// The step as the page would have asked for it.
    pub ask: DrawAsk,
    /// Its figures.
    pub info: DrawnInfo,
}

fn bytes_of<T: bytemuck::Pod>(v: &[T]) -> Vec<u8> {
    bytemuck::cast_slice(v).to_vec()
}

/// A drawn step's geometry as bytes: triangles, edges, warp starts, fading triangles,
/// strokes.
pub fn to_buffers(d: &DrawnStep) -> Geometry {
    [
        bytes_of(&d.mesh.vertices),
        bytes_of(&d.mesh.edges),
        bytes_of(&d.mesh.from),
        bytes_of(&d.mesh.fading),
        bytes_of(&d.strokes),
    ]
}

/// The step the worker drew, from its figures and buffers, every length checked.
pub fn from_buffers(info: &DrawnInfo, buffers: &[impl InBuffer]) -> Result<DrawnStep, String> {
    let [tri, edges, from, fading, strokes] = buffers else {
        return Err(format!(
            "the step came in {} buffers, not {BUFFERS}",
            buffers.len()
        ));
    };
    let vertices: Vec<Vertex> = read_items(tri, "the step's triangles")?;
    let edges: Vec<Vertex> = read_items(edges, "the step's edges")?;
    let from: Vec<[f32; 3]> = read_items(from, "the step's warp starts")?;
    let fading: Vec<Vertex> = read_items(fading, "the step's fading triangles")?;
    let strokes: Vec<Vertex> = read_items(strokes, "the step's strokes")?;
    if vertices.len() < 3 * info.faces {
        return Err(format!(
            "the step has {} corners for {} faces",
            vertices.len(),
            info.faces
        ));
    }
    if !(from.is_empty() || from.len() == vertices.len()) {
        return Err(format!(
            "the step has {} warp starts for {} corners",
            from.len(),
            vertices.len()
        ));
    }
    if !vertices.len().is_multiple_of(3)
        || !edges.len().is_multiple_of(2)
        || !strokes.len().is_multiple_of(2)
        || !fading.len().is_multiple_of(3)
    {
        return Err(
            "the step's triangles, edges, strokes or fading triangles are cut short".into(),
        );
    }
    Ok(DrawnStep {
        node: info.node,
        mesh: StepMesh {
            vertices,
            faces: info.faces,
            max_magnitude: info.max_magnitude,
            edges,
            from,
            fading,
        },
        strokes,
        added: info.added,
        deleted: info.deleted,
        from_initial: info.from_initial,
    })
}

/// What drawing a summary's steps needs, made on the first request.
struct Built {
    levels: Levels,
    index: ReplayIndex,
    cache: StepCache,
}

/// The summary the worker posted last, numbered, and its steps as drawn.
pub struct Drawer {
    number: u64,
    json: String,
    built: Option<Built>,
}

impl Drawer {
    /// Summary `number`, as summary.json's text.
    pub fn new(number: u64, json: String) -> Drawer {
        Drawer {
            number,
            json,
            built: None,
        }
    }

    /// Its number.
    pub fn number(&self) -> u64 {
        self.number
    }

    /// The step a page shows first of this summary, as `first` says it will show it
    /// (the row and step a new `ViewState` selects), drawn; `None` where `session` is
    /// one the page draws itself.
    pub fn draw_first(
        &mut self,
        session: &Session,
        first: &FirstStep,
    ) -> Option<Result<(FirstDrawn, Geometry), String>> {
        if !first.worker_draws(session) {
            return None;
        }
        let (node, level) = match self.build(session) {
            Ok(b) => {
                let mut view = ViewState::new(&b.levels, first.simplify);
                let node = view.selected(&b.levels);
                (node, view.rows.get(view.row).copied().unwrap_or(1))
            }
            Err(e) => return Some(Err(e)),
        };
        let ask = DrawAsk {
            summary: self.number,
            node,
            level,
            display: first.display,
        };
        Some(
            self.draw(session, &ask)
                .map(|(info, buffers)| (FirstDrawn { ask, info }, buffers)),
        )
    }

    /// The summary's levels and replay index, made on first use.
    fn build(&mut self, session: &Session) -> Result<&mut Built, String> {
        if self.built.is_none() {
            let levels = SummaryFile::parse(&self.json)?.levels(session.num_deltas())?;
            let index = ReplayIndex::new(session, &levels);
            self.built = Some(Built {
                levels,
                index,
                cache: StepCache::new(),
            });
        }
        self.built
            .as_mut()
            .ok_or_else(|| "the summary's levels were not built".into())
    }

    /// Draws what `ask` asks for in `session`: the figures and the buffers, or why not.
    pub fn draw(
        &mut self,
        session: &Session,
        ask: &DrawAsk,
    ) -> Result<(DrawnInfo, Geometry), String> {
        if ask.summary != self.number {
            return Err(format!(
                "the step asked for is of summary {}, the worker holds summary {}",
                ask.summary, self.number
            ));
        }
        let b = self.build(session)?;
        if ask.node as usize >= b.levels.num_nodes()
            || ask.level == 0
            || ask.level > b.levels.num_levels()
        {
            return Err(format!(
                "step {} at level {} is not in a summary of {} levels",
                ask.node,
                ask.level,
                b.levels.num_levels()
            ));
        }
        let d = b.cache.draw(
            session,
            &b.levels,
            &b.index,
            ask.node,
            ask.level,
            &ask.display,
            None,
        );
        let artist = ask
            .display
            .artist_view
            .then(|| crate::render::camera::artist_view(session, b.levels.deltas(ask.node)))
            .flatten()
            .map(|(eye, forward)| (eye.to_array(), forward.to_array()));
        let info = DrawnInfo {
            summary: ask.summary,
            node: ask.node,
            faces: d.mesh.faces,
            max_magnitude: d.mesh.max_magnitude,
            added: d.added,
            deleted: d.deleted,
            from_initial: d.from_initial,
            artist,
            error: None,
            seconds: 0.0,
        };
        Ok((info, to_buffers(&d)))
    }
}
