//! An orbit camera: yaw/pitch/distance around a target, perspective projection.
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
        look_at_rh(self.eye(), self.target, self.up)
    }

    /// Projection × view, for a viewport aspect ratio (width / height).
    pub fn clip_from_world(&self, aspect: f32) -> Mat4 {
        let near = (self.distance * 0.01).max(1e-4);
        let far = self.distance * 20.0 + 10.0;
        perspective_rh(self.fov_y, aspect.max(1e-3), near, far) * self.view_from_world()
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

    /// Multiplies the distance (zoom in below 1).
    pub fn zoom(&mut self, factor: f32) {
        self.distance = (self.distance * factor).clamp(1e-3, 1e3);
    }

    /// Frames a bounding box, keeping the direction.
    pub fn frame(&mut self, min: Vec3, max: Vec3) {
        let c = (min + max) * 0.5;
        let r = ((max - min).length() * 0.5).max(1e-3);
        self.target = c;
        self.distance = r / (self.fov_y * 0.5).sin() * 1.1;
    }
}

/// Right-handed view matrix looking from `eye` at `target`.
pub fn look_at_rh(eye: Vec3, target: Vec3, up: Vec3) -> Mat4 {
    let f = (target - eye).normalize_or_zero();
    let s = f.cross(up).normalize_or_zero();
    let u = s.cross(f);
    Mat4::from_cols(
        glam::Vec4::new(s.x, u.x, -f.x, 0.0),
        glam::Vec4::new(s.y, u.y, -f.y, 0.0),
        glam::Vec4::new(s.z, u.z, -f.z, 0.0),
        glam::Vec4::new(-s.dot(eye), -u.dot(eye), f.dot(eye), 1.0),
    )
}

/// Right-handed perspective projection with depth in [0, 1] (wgpu's convention).
pub fn perspective_rh(fov_y: f32, aspect: f32, near: f32, far: f32) -> Mat4 {
    let h = 1.0 / (0.5 * fov_y).tan();
    let w = h / aspect;
    let r = far / (near - far);
    Mat4::from_cols(
        glam::Vec4::new(w, 0.0, 0.0, 0.0),
        glam::Vec4::new(0.0, h, 0.0, 0.0),
        glam::Vec4::new(0.0, 0.0, r, -1.0),
        glam::Vec4::new(0.0, 0.0, r * near, 0.0),
    )
}

/// Two axes orthogonal to `up`.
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
}
