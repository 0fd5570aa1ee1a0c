//! An orbit camera: yaw/pitch/distance around a target, perspective projection (glam's
//! right-handed `look_at_mat4` and `directx::perspective`: depth in [0, 1], y up, as wgpu
//! expects).
//! Matrices are named `clip_from_world`-style (the space they map to, from the one they
//! read).

use glam::{Mat4, Vec3};

/// Orbit camera state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OrbitCamera {
    /// Point orbited around.
    pub target: Vec3,
    /// Rotation about the up axis, radians.
    pub yaw: f32,
    /// Elevation, radians (clamped short of the poles).
    pub pitch: f32,
    /// Distance from the target.
    pub distance: f32,
    /// Vertical field of view, radians.
    pub fov_y: f32,
    /// Up axis of the session (Z for Blender exports).
    pub up: Vec3,
    /// Radius of the model shown, which bounds the zoom (see [`OrbitCamera::zoom`]).
    pub model_radius: f32,
}

impl Default for OrbitCamera {
    fn default() -> Self {
        OrbitCamera {
            target: Vec3::splat(0.5),
            yaw: 0.6,
            pitch: 0.45,
            distance: 2.2,
            fov_y: 0.7,
            up: Vec3::Z,
            model_radius: 0.5,
        }
    }
}

impl OrbitCamera {
    /// Eye position.
    pub fn eye(&self) -> Vec3 {
        let (sy, cy) = self.yaw.sin_cos();
        let (sp, cp) = self.pitch.sin_cos();
        let (a, b) = basis(self.up);
        self.target + (a * (cp * cy) + b * (cp * sy) + self.up * sp) * self.distance
    }

    /// View matrix.
    pub fn view_from_world(&self) -> Mat4 {
        glam::camera::rh::view::look_at_mat4(self.eye(), self.target, self.up)
    }

    /// Projection × view, for a viewport aspect ratio (width / height); depth in [0, 1]
    /// (wgpu's convention).
    pub fn clip_from_world(&self, aspect: f32) -> Mat4 {
        let near = (self.distance * 0.01).max(1e-4);
        let far = self.distance * 20.0 + 10.0;
        let proj =
            glam::camera::rh::proj::directx::perspective(self.fov_y, aspect.max(1e-3), near, far);
        proj * self.view_from_world()
    }

    /// The ray from the eye through a point of the view given in normalized device
    /// coordinates (x right, y up, both -1..1): its origin (on the near plane) and
    /// direction (towards the far plane, not unit).
    pub fn ray(&self, aspect: f32, ndc_x: f32, ndc_y: f32) -> (Vec3, Vec3) {
        let inv = self.clip_from_world(aspect).inverse();
        let near = inv.project_point3(Vec3::new(ndc_x, ndc_y, 0.0));
        let far = inv.project_point3(Vec3::new(ndc_x, ndc_y, 1.0));
        (near, far - near)
    }

    /// The closest and farthest the camera may be from its target: from a tenth of the
    /// model's radius (closer is inside the model) to twelve radii (farther loses it).
    pub fn distance_limits(&self) -> (f32, f32) {
        let r = self.model_radius.max(1e-4);
        (0.1 * r, 12.0 * r)
    }

    /// Rotates by a drag of `dx`, `dy` radians.
    pub fn orbit(&mut self, dx: f32, dy: f32) {
        self.yaw -= dx;
        self.pitch = (self.pitch + dy).clamp(-1.55, 1.55);
    }

    /// Moves the target in the view plane by a fraction of the view height.
    pub fn pan(&mut self, dx: f32, dy: f32) {
        let view = self.view_from_world().inverse();
        let right = view.transform_vector3(Vec3::X);
        let up = view.transform_vector3(Vec3::Y);
        let scale = self.distance * (self.fov_y * 0.5).tan() * 2.0;
        self.target += (-right * dx + up * dy) * scale;
    }

    /// Multiplies the distance (zoom in below 1), within [`OrbitCamera::distance_limits`].
    pub fn zoom(&mut self, factor: f32) {
        let (lo, hi) = self.distance_limits();
        self.distance = (self.distance * factor).clamp(lo, hi);
    }

    /// Frames a bounding box, keeping the direction: its bounding sphere fits the view.
    pub fn frame(&mut self, min: Vec3, max: Vec3) {
        let c = (min + max) * 0.5;
        let r = ((max - min).length() * 0.5).max(1e-3);
        self.target = c;
        self.model_radius = r;
        self.distance = r / (self.fov_y * 0.5).sin() * 1.1;
    }

    /// Frames `points` as seen from the current direction, for a view of `aspect`
    /// (width / height): the target is their bounding box's centre and the distance the
    /// least at which every point lies inside `fill` of the view's width and height
    /// (e.g. 0.9), as model-viewer frames a model. The model's radius (and so the zoom
    /// limits) becomes theirs. Returns false (and changes nothing) when there is no
    /// finite point.
    pub fn frame_points(&mut self, points: &[Vec3], aspect: f32, fill: f32) -> bool {
        let Some((target, distance, radius)) = self.fit(points, aspect, fill) else {
            return false;
        };
        self.target = target;
        self.model_radius = radius;
        // Never inside the model's bounding sphere.
        self.distance = distance.max(radius * 1.05);
        true
    }

    /// Where the camera would look from, and how far, to frame `points` from the current
    /// direction (see [`frame_points`](Self::frame_points)), with their bounding radius.
    pub fn fit(&self, points: &[Vec3], aspect: f32, fill: f32) -> Option<(Vec3, f32, f32)> {
        let (mut lo, mut hi) = (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY));
        for p in points.iter().filter(|p| p.is_finite()) {
            lo = lo.min(*p);
            hi = hi.max(*p);
        }
        if !lo.is_finite() {
            return None;
        }
        let c = (lo + hi) * 0.5;
        let radius = ((hi - lo).length() * 0.5).max(1e-3);
        // Eye direction (target → eye) and the view's right and up axes.
        let back = (self.eye() - self.target).normalize_or_zero();
        let right = self.up.cross(back).normalize_or_zero();
        let up = back.cross(right);
        let ty = (self.fov_y * 0.5).tan() * fill;
        let tx = ty * aspect.max(1e-3);
        // A point q (relative to the target) is at depth d − q·back; it is inside the
        // view when |q·right| ≤ tx·depth and |q·up| ≤ ty·depth.
        let mut d = 1e-3f32;
        for p in points.iter().filter(|p| p.is_finite()) {
            let q = *p - c;
            let along = q.dot(back);
            d = d
                .max(q.dot(right).abs() / tx + along)
                .max(q.dot(up).abs() / ty + along);
        }
        Some((c, d, radius))
    }

    /// Where to look to centre on an edit made of `points` (its faces' corners): its
    /// centre, from the current direction, close enough that the edit fills most of the
    /// view but never farther than now (a big edit is only centred), within the zoom
    /// limits of the whole model. `None` without a finite point.
    pub fn centre_on(&self, points: &[Vec3], aspect: f32) -> Option<(Vec3, f32)> {
        let (target, d, _) = self.fit(points, aspect, 0.7)?;
        let (lo, hi) = self.distance_limits();
        Some((target, d.min(self.distance).clamp(lo, hi)))
    }

    /// Moves the target and distance a step of `dt` seconds towards `goal`, easing out
    /// (most of the way in about a third of a second); true once there.
    pub fn fly_towards(&mut self, goal: (Vec3, f32), dt: f32) -> bool {
        let k = 1.0 - (-dt.max(0.0) / 0.12).exp();
        self.target += (goal.0 - self.target) * k;
        self.distance += (goal.1 - self.distance) * k;
        let close = (goal.0 - self.target).length() < 1e-4 * self.model_radius.max(1e-3)
            && (goal.1 - self.distance).abs() < 1e-4 * self.model_radius.max(1e-3);
        if close {
            self.target = goal.0;
            self.distance = goal.1;
        }
        close
    }
}

/// Two axes orthogonal to `up`.
/// The eye and the direction of view of a world → view matrix given row by row (a
/// sidecar's `view`, Blender's `view_matrix`: the eye looks down its view space's −Z).
/// None when its rotation part is degenerate or a number is not finite.
pub fn eye_of_view_matrix(rows: &[[f64; 4]; 4]) -> Option<(glam::DVec3, glam::DVec3)> {
    use glam::DVec3;
    let r = [0, 1, 2].map(|i| DVec3::new(rows[i][0], rows[i][1], rows[i][2]));
    let t = DVec3::new(rows[0][3], rows[1][3], rows[2][3]);
    // eye = −Rᵀ t; the view's −Z in world space is −(third row of R).
    let eye = -(r[0] * t.x + r[1] * t.y + r[2] * t.z);
    let forward = (-r[2]).normalize_or_zero();
    (eye.is_finite() && forward != DVec3::ZERO && r[0].cross(r[1]).length() > 1e-6)
        .then_some((eye, forward))
}

/// The artist's view at the latest of `deltas` (recorded order) whose sidecar has one:
/// the eye in the session's normalized space and the direction of view.
pub fn artist_view(session: &crate::flow::Session, deltas: &[u32]) -> Option<(Vec3, Vec3)> {
    let rows = deltas
        .iter()
        .filter_map(|&d| Some((d, session.annotation(d as usize)?.view?)))
        .max_by_key(|&(d, _)| d)?
        .1;
    let (eye, forward) = eye_of_view_matrix(&rows)?;
    Some((session.normalize(eye).as_vec3(), forward.as_vec3()))
}

impl OrbitCamera {
    /// This camera moved to look from `eye` along `forward`, its target the point of
    /// that line nearest to `focus` (at least a tenth of the model's radius ahead); the
    /// pitch clamped short of the poles as an orbit is.
    pub fn look_along(&self, eye: Vec3, forward: Vec3, focus: Vec3) -> OrbitCamera {
        let f = forward.normalize_or_zero();
        if f == Vec3::ZERO || !eye.is_finite() {
            return *self;
        }
        let distance = (focus - eye).dot(f).max(0.1 * self.model_radius.max(1e-3));
        let dir = -f;
        let (a, b) = basis(self.up);
        OrbitCamera {
            target: eye + f * distance,
            distance,
            yaw: dir.dot(b).atan2(dir.dot(a)),
            pitch: dir.dot(self.up).clamp(-1.0, 1.0).asin().clamp(-1.55, 1.55),
            ..*self
        }
    }
}

fn basis(up: Vec3) -> (Vec3, Vec3) {
    let a = if up.x.abs() < 0.9 { Vec3::X } else { Vec3::Y };
    let b = up.cross(a).normalize_or_zero();
    let a = b.cross(up).normalize_or_zero();
    (a, b)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_artists_view_matrix_becomes_the_same_eye_and_direction() {
        for (eye, target) in [
            (Vec3::new(3.0, -4.0, 2.0), Vec3::new(0.5, 0.5, 0.5)),
            (Vec3::new(-1.0, 0.2, 0.4), Vec3::new(0.6, 0.3, 0.45)),
            (Vec3::new(0.5, 0.5, -3.0), Vec3::new(0.5, 0.6, 0.5)),
        ] {
            // A world → view matrix as Blender writes it, row by row.
            let m = glam::camera::rh::view::look_at_mat4(eye, target, Vec3::Z);
            let rows: [[f64; 4]; 4] = std::array::from_fn(|i| m.row(i).as_dvec4().to_array());
            let (e, f) = eye_of_view_matrix(&rows).expect("a view");
            assert!((e.as_vec3() - eye).length() < 1e-4, "{e} vs {eye}");
            let want = (target - eye).normalize_or_zero();
            assert!(f.as_vec3().dot(want) > 0.99999, "{f} vs {want}");
            let c = OrbitCamera::default().look_along(e.as_vec3(), f.as_vec3(), Vec3::splat(0.5));
            assert!((c.eye() - eye).length() < 1e-3, "{} vs {eye}", c.eye());
            let looks = (c.target - c.eye()).normalize_or_zero();
            assert!(looks.dot(want) > 0.9999, "{looks} vs {want}");
        }
        let mut flat = [[0.0; 4]; 4];
        flat[3][3] = 1.0;
        assert!(eye_of_view_matrix(&flat).is_none(), "a degenerate matrix");
    }

    #[test]
    fn centring_on_an_edit_frames_it_and_flies_there() {
        let mut c = OrbitCamera::default();
        let model: Vec<Vec3> = [Vec3::ZERO, Vec3::ONE].to_vec();
        assert!(c.frame_points(&model, 1.5, 0.9));
        let edit = [Vec3::new(0.8, 0.8, 0.8), Vec3::new(0.9, 0.85, 0.95)];
        let (target, d) = c.centre_on(&edit, 1.5).expect("a goal");
        assert!((target - Vec3::new(0.85, 0.825, 0.875)).length() < 1e-5);
        let (lo, hi) = c.distance_limits();
        assert!(
            d >= lo && d <= hi && d < c.distance,
            "closer than the whole model: {d}"
        );
        assert!(c.centre_on(&[Vec3::NAN], 1.5).is_none());
        // The flight gets there, the model's radius (zoom limits) untouched.
        let r = c.model_radius;
        let mut done = false;
        for _ in 0..120 {
            done = c.fly_towards((target, d), 1.0 / 60.0);
            if done {
                break;
            }
        }
        assert!(done && c.target == target && c.distance == d && c.model_radius == r);
    }

    #[test]
    fn a_ray_through_a_point_of_the_view_projects_back_onto_it() {
        let c = OrbitCamera {
            target: Vec3::new(0.3, 0.4, 0.5),
            yaw: 0.7,
            pitch: 0.3,
            distance: 2.5,
            ..OrbitCamera::default()
        };
        let (o, d) = c.ray(1.5, 0.0, 0.0);
        // The centre of the view looks at the target.
        let to_target = (c.target - o).normalize_or_zero();
        assert!(
            to_target.dot(d.normalize_or_zero()) > 0.9999,
            "{to_target:?} vs {d:?}"
        );
        // Any point along a ray lands where the ray was cast.
        for (x, y) in [(0.5f32, -0.25f32), (-0.9, 0.8), (0.1, 0.95)] {
            let (o, d) = c.ray(1.5, x, y);
            let p = c.clip_from_world(1.5).project_point3(o + d * 0.37);
            assert!(
                (p.x - x).abs() < 1e-4 && (p.y - y).abs() < 1e-4,
                "{p:?} vs {x},{y}"
            );
        }
    }

    #[test]
    fn framed_box_is_in_view() {
        let mut c = OrbitCamera::default();
        c.frame(Vec3::ZERO, Vec3::ONE);
        let m = c.clip_from_world(1.0);
        for corner in [
            Vec3::ZERO,
            Vec3::ONE,
            Vec3::new(1.0, 0.0, 0.0),
            Vec3::new(0.0, 1.0, 1.0),
        ] {
            let p = m.project_point3(corner);
            assert!(
                p.x.abs() <= 1.0 && p.y.abs() <= 1.0 && (0.0..=1.0).contains(&p.z),
                "{p:?}"
            );
        }
        let e = c.eye();
        c.orbit(0.3, 0.2);
        assert!((c.eye() - c.target).length() - c.distance < 1e-4);
        assert_ne!(c.eye(), e);
    }

    /// Every point projects inside the view, and the farthest one touches its edge (the
    /// framing fills the view), from several directions and aspects.
    #[test]
    fn framed_points_fill_the_view() {
        let pts: Vec<Vec3> = (0..200)
            .map(|k| {
                let t = k as f32 * 0.37;
                Vec3::new(
                    0.3 + 0.2 * t.sin(),
                    0.5 + 0.05 * (2.0 * t).cos(),
                    0.1 + 0.3 * (t * 0.7).sin(),
                )
            })
            .collect();
        for (yaw, pitch, aspect) in [(0.6, 0.45, 1.6), (2.0, -0.3, 0.5), (-1.0, 1.2, 1.0)] {
            let mut c = OrbitCamera {
                yaw,
                pitch,
                ..OrbitCamera::default()
            };
            assert!(c.frame_points(&pts, aspect, 0.9));
            let m = c.clip_from_world(aspect);
            let mut extent = 0.0f32;
            for p in &pts {
                let q = m.project_point3(*p);
                assert!(q.x.abs() <= 0.9 + 1e-3 && q.y.abs() <= 0.9 + 1e-3, "{q:?}");
                assert!((0.0..=1.0).contains(&q.z));
                extent = extent.max(q.x.abs()).max(q.y.abs());
            }
            assert!(extent > 0.85, "the model fills the view: {extent}");
        }
        let mut c = OrbitCamera::default();
        assert!(!c.frame_points(&[Vec3::NAN], 1.0, 0.9));
        assert_eq!(c, OrbitCamera::default());
    }

    /// Zoom stays within a tenth of the model's radius and twelve radii.
    #[test]
    fn zoom_is_bounded_by_the_model_size() {
        let mut c = OrbitCamera::default();
        c.frame(Vec3::ZERO, Vec3::splat(0.2));
        let r = c.model_radius;
        for _ in 0..100 {
            c.zoom(0.5);
        }
        assert!((c.distance - 0.1 * r).abs() < 1e-6, "{} vs {r}", c.distance);
        for _ in 0..100 {
            c.zoom(2.0);
        }
        assert!((c.distance - 12.0 * r).abs() < 1e-5);
    }
}
