//! The spatial filter (paper §4, Fig. 6) as the viewer holds it: the regions picked on
//! the mesh (a point and a radius each, in normalized session space), the faces of the
//! whole session within them, and the original deltas that touch those faces. Picking
//! and the radius search are `flow::spatial`'s; the index is built on the first pick.

use super::step_cache::Selection;
use crate::flow::spatial::{deltas_touching, FaceIndex, Hit};
use crate::flow::Session;
use glam::DVec3;

/// A region of the filter.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Region {
    /// Its centre, a point on the surface (normalized space).
    pub center: DVec3,
    /// Its radius (normalized space).
    pub radius: f64,
}

/// The filter's regions and what they select.
#[derive(Clone, Debug, Default)]
pub struct SpatialFilter {
    index: Option<FaceIndex>,
    regions: Vec<Region>,
    /// Indexed by face id; empty while no region is set.
    selected: Vec<bool>,
    faces: usize,
    /// The original deltas that add or delete a selected face.
    touched: Vec<bool>,
    version: u64,
}

impl SpatialFilter {
    /// No filter.
    pub fn new() -> SpatialFilter {
        SpatialFilter::default()
    }

    /// True when a region is set.
    pub fn is_active(&self) -> bool {
        !self.regions.is_empty()
    }

    /// The regions.
    pub fn regions(&self) -> &[Region] {
        &self.regions
    }

    /// Faces of the whole session selected.
    pub fn faces(&self) -> usize {
        self.faces
    }

    /// The original deltas touching the selection, while a region is set.
    pub fn touched(&self) -> Option<Vec<bool>> {
        self.is_active().then(|| self.touched.clone())
    }

    /// The selection for drawing, while a region is set.
    pub fn selection(&self) -> Option<Selection<'_>> {
        self.is_active().then_some(Selection {
            faces: &self.selected,
            version: self.version,
        })
    }

    /// The face the ray `o + t·d` hits first among the `drawn` faces.
    /// ([`hit_triangles`] finds the same point among the triangles on screen, where the
    /// page does not hold the session.)
    pub fn hit(&mut self, session: &Session, drawn: &[bool], o: DVec3, d: DVec3) -> Option<Hit> {
        self.index
            .get_or_insert_with(|| FaceIndex::new(session))
            .pick(session, drawn, o, d)
    }

    /// A click on the mesh: the region of `radius` around the face the ray hits replaces
    /// the regions (or, with `add`, joins them); a click that hits nothing clears the
    /// filter. Returns what was hit.
    pub fn pick(
        &mut self,
        session: &Session,
        drawn: &[bool],
        o: DVec3,
        d: DVec3,
        radius: f64,
        add: bool,
    ) -> Option<Hit> {
        let hit = self.hit(session, drawn, o, d);
        match hit {
            Some(h) => {
                if !add {
                    self.regions.clear();
                }
                self.regions.push(Region {
                    center: h.point,
                    radius,
                });
                self.update(session);
            }
            None => self.clear(),
        }
        hit
    }

    /// Removes every region.
    pub fn clear(&mut self) {
        if self.is_active() {
            self.regions.clear();
            self.selected.clear();
            self.touched.clear();
            self.faces = 0;
            self.version += 1;
        }
    }

    fn update(&mut self, session: &Session) {
        let index = self.index.get_or_insert_with(|| FaceIndex::new(session));
        self.selected = vec![false; session.num_faces()];
        for r in &self.regions {
            for f in index.within(session, r.center, r.radius) {
                self.selected[f as usize] = true;
            }
        }
        self.faces = self.selected.iter().filter(|&&s| s).count();
        self.touched = deltas_touching(session, &self.selected);
        self.version += 1;
    }
}
/// `segments` points of the circle of `radius` around `center` in the plane across
/// `normal`: the hover preview of the region a click would select.
pub fn ring(
    center: glam::Vec3,
    normal: glam::Vec3,
    radius: f32,
    segments: usize,
) -> Vec<glam::Vec3> {
    let n = normal.normalize_or_zero();
    let n = if n == glam::Vec3::ZERO {
        glam::Vec3::Z
    } else {
        n
    };
    let (u, v) = n.any_orthonormal_pair();
    (0..segments)
        .map(|k| {
            let a = k as f32 / segments as f32 * std::f32::consts::TAU;
            center + (u * a.cos() + v * a.sin()) * radius
        })
        .collect()
}

/// Where the ray `o + t·d` first crosses `triangles` (a step mesh's, three vertices a
/// triangle, as the view draws them), and that triangle's normal: the hover ring's place
/// where the page does not hold the session (the worker drew the step). Every triangle
/// is tried; the same point as [`SpatialFilter::hit`] on the faces drawn, in f32.
pub fn hit_triangles(
    triangles: &[crate::render::step_mesh::Vertex],
    o: DVec3,
    d: DVec3,
) -> Option<(DVec3, glam::Vec3)> {
    let mut best: Option<(f64, glam::Vec3)> = None;
    for t in triangles.chunks_exact(3) {
        let tri = [0, 1, 2].map(|k| glam::Vec3::from(t[k].pos).as_dvec3());
        if let Some(at) = crate::flow::geometry::ray_triangle(o, d, &tri) {
            if best.is_none_or(|(b, _)| at < b) {
                best = Some((at, glam::Vec3::from(t[0].normal)));
            }
        }
    }
    best.map(|(t, n)| (o + t * d, n))
}

#[cfg(test)]
mod tests {
    use super::ring;
    use glam::Vec3;

    #[test]
    fn the_hover_ring_lies_in_the_plane_across_the_normal_at_the_radius() {
        for (c, n, r) in [
            (Vec3::new(0.2, 0.5, 0.1), Vec3::new(0.0, 0.0, 2.0), 0.1),
            (Vec3::ZERO, Vec3::new(1.0, -1.0, 0.3), 0.04),
            (Vec3::ONE, Vec3::ZERO, 0.2),
        ] {
            let pts = ring(c, n, r, 48);
            assert_eq!(pts.len(), 48);
            let axis = if n == Vec3::ZERO {
                Vec3::Z
            } else {
                n.normalize_or_zero()
            };
            for p in &pts {
                assert!(((*p - c).length() - r).abs() < 1e-5);
                assert!((*p - c).dot(axis).abs() < 1e-5);
            }
            // Evenly round: neighbours equally far apart.
            let d0 = pts[0].distance(pts[1]);
            assert!(pts
                .windows(2)
                .all(|w| (w[0].distance(w[1]) - d0).abs() < 1e-4));
        }
    }
}
