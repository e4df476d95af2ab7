//! The scene model of a validation: objects, lights and a camera, and the
//! two built-in scenes (the README's default and one framing any mesh).

use glam::{Mat4, Vec3};

use crate::light::Light;
use crate::mesh::{shapes, Mesh};
use crate::placement::RenderOrigin;
use crate::truth::TruthView;
use crate::volume::per_view::camera::{Camera, CameraError};

/// One object of a [`Scene`].
///
/// ```
/// use glam::Vec3;
/// use shadow_volume::{mesh::shapes, validate::SceneObject};
/// let ball = SceneObject { name: "ball".into(), mesh: shapes::icosphere(Vec3::Z, 0.5, 2), casts_shadow: true };
/// assert!(ball.casts_shadow);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct SceneObject {
    /// A name for reports.
    pub name: String,
    /// The triangles (counter-clockwise front faces); welded exactly
    /// before use.
    pub mesh: Mesh,
    /// Whether it casts shadows (gets volumes); receivers only receive.
    pub casts_shadow: bool,
}

/// A scene to validate: objects, lights and a camera, z-up world
/// coordinates.
///
/// ```
/// let scene = shadow_volume::validate::default_scene();
/// assert_eq!((scene.width, scene.height), (1024, 768));
/// assert_eq!(scene.lights.len(), 2);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Scene {
    /// Receivers and casters.
    pub objects: Vec<SceneObject>,
    /// The lights; each gets its own stencil image.
    pub lights: Vec<Light>,
    /// The eye.
    pub eye: Vec3,
    /// The point looked at.
    pub target: Vec3,
    /// The up direction.
    pub up: Vec3,
    /// Vertical field of view in radians.
    pub fov_y: f32,
    /// Near-plane distance (the projection has no far plane).
    pub near: f32,
    /// Image width in pixels.
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
}

impl Scene {
    /// The view-projection matrix the renderer and the ray caster share:
    /// `perspective_infinite_reverse_rh(fov_y, width / height, near) *
    /// look_at_rh(eye, target, up)`.
    ///
    /// ```
    /// let scene = shadow_volume::validate::default_scene();
    /// assert!(scene.view_proj().is_finite());
    /// ```
    #[must_use]
    pub fn view_proj(&self) -> Mat4 {
        Mat4::perspective_infinite_reverse_rh(self.fov_y, self.aspect(), self.near)
            * Mat4::look_at_rh(self.eye, self.target, self.up)
    }

    /// The view as the ground truth casts it: [`Scene::view_proj`], the
    /// eye and the image size.
    ///
    /// ```
    /// let scene = shadow_volume::validate::default_scene();
    /// assert_eq!(scene.truth_view().view_proj, scene.view_proj());
    /// ```
    #[must_use]
    pub fn truth_view(&self) -> TruthView {
        TruthView {
            view_proj: self.view_proj(),
            eye: self.eye,
            width: self.width,
            height: self.height,
        }
    }

    /// `width / height` (1 for an empty image).
    fn aspect(&self) -> f32 {
        if self.height == 0 {
            1.0
        } else {
            self.width as f32 / self.height as f32
        }
    }

    /// The origin this view is drawn relative to
    /// ([`RenderOrigin::near_eye`], the scene at the eye-to-target
    /// distance): the world's origin for a scene near it, a point near the
    /// eye far from it.
    ///
    /// ```
    /// use shadow_volume::RenderOrigin;
    /// let scene = shadow_volume::validate::default_scene();
    /// assert_eq!(scene.render_origin(), RenderOrigin::WORLD);
    /// ```
    #[must_use]
    pub fn render_origin(&self) -> RenderOrigin {
        let d = (self.eye - self.target).as_dvec3().length();
        RenderOrigin::near_eye(self.eye.as_dvec3(), d).unwrap_or(RenderOrigin::WORLD)
    }

    /// The same scene relative to `origin`: every position, point light,
    /// the eye and the target with the origin subtracted in `f64` and
    /// rounded once (exact near the origin, see [`RenderOrigin`]);
    /// directions, the up vector and the image unchanged.
    ///
    /// # Errors
    ///
    /// A message when a moved position or light leaves `f32`'s range.
    ///
    /// ```
    /// use glam::{DVec3, Vec3};
    /// use shadow_volume::RenderOrigin;
    /// let scene = shadow_volume::validate::default_scene();
    /// let moved = scene.relative_to(&RenderOrigin::new(DVec3::new(1.0, 0.0, 0.0)).unwrap()).unwrap();
    /// assert_eq!(moved.eye, scene.eye - Vec3::X);
    /// ```
    pub fn relative_to(&self, origin: &RenderOrigin) -> Result<Scene, String> {
        if *origin == RenderOrigin::WORLD {
            return Ok(self.clone());
        }
        let point = |p: Vec3| origin.point(p.as_dvec3()).as_vec3();
        let mut objects = Vec::with_capacity(self.objects.len());
        for o in &self.objects {
            let mesh = Mesh::new(
                origin.positions(o.mesh.positions()),
                o.mesh.triangles().to_vec(),
            )
            .map_err(|e| format!("{} relative to {}: {e}", o.name, origin.origin()))?;
            objects.push(SceneObject {
                name: o.name.clone(),
                mesh,
                casts_shadow: o.casts_shadow,
            });
        }
        let lights = self
            .lights
            .iter()
            .enumerate()
            .map(|(l, light)| {
                origin
                    .light(light.homogeneous().as_dvec4())
                    .map(|moved| moved.with_cone_of(light))
                    .map_err(|e| format!("light {l} relative to {}: {e}", origin.origin()))
            })
            .collect::<Result<_, _>>()?;
        Ok(Scene {
            objects,
            lights,
            eye: point(self.eye),
            target: point(self.target),
            ..*self
        })
    }

    /// The selection's camera for this view.
    ///
    /// # Errors
    ///
    /// [`CameraError`] for an unusable view (eye on the target, up along
    /// the view, bad field of view or near plane).
    ///
    /// ```
    /// let scene = shadow_volume::validate::default_scene();
    /// assert!(scene.camera().is_ok());
    /// ```
    pub fn camera(&self) -> Result<Camera, CameraError> {
        Camera::look_at(
            self.eye,
            self.target,
            self.up,
            self.fov_y,
            self.aspect(),
            self.near,
        )
    }
}

/// The built-in scene, z up, 1024 × 768: a ground plane (receiver only),
/// a torus (closed, genus 1), an icosphere (closed), an open cylinder (a
/// tube without caps), a point light high above and a directional light.
/// The eye stands low, under the torus's tube and inside the point
/// light's shadow of it, looking across the scene: z-pass alone fails
/// there (see `tests/validate.rs`), per-caster selection picks z-fail for
/// the torus.
///
/// ```
/// let scene = shadow_volume::validate::default_scene();
/// let names: Vec<&str> = scene.objects.iter().map(|o| o.name.as_str()).collect();
/// assert_eq!(names, ["ground", "torus", "sphere", "open cylinder"]);
/// assert!(!scene.objects[0].casts_shadow);
/// ```
#[must_use]
pub fn default_scene() -> Scene {
    let ground = shapes::grid(
        Vec3::new(-8.0, -8.0, 0.0),
        Vec3::new(16.0, 0.0, 0.0),
        Vec3::new(0.0, 16.0, 0.0),
        16,
        16,
    );
    let object = |name: &str, mesh: Mesh, casts_shadow: bool| SceneObject {
        name: name.into(),
        mesh,
        casts_shadow,
    };
    let lights = [
        Light::point(Vec3::new(0.9, -1.2, 7.0)),
        Light::directional(Vec3::new(-0.45, -0.6, 1.0)),
    ]
    .into_iter()
    .flatten()
    .collect();
    Scene {
        objects: vec![
            object("ground", ground, false),
            object(
                "torus",
                shapes::torus(Vec3::new(0.0, 0.0, 1.6), 1.3, 0.4, 48, 24),
                true,
            ),
            object(
                "sphere",
                shapes::icosphere(Vec3::new(2.6, 2.4, 1.1), 0.8, 3),
                true,
            ),
            object(
                "open cylinder",
                shapes::open_cylinder(Vec3::new(-2.4, 2.2, 0.0), 0.7, 0.3, 2.3, 32, 4),
                true,
            ),
        ],
        lights,
        eye: Vec3::new(0.65, -1.13, 0.5),
        target: Vec3::new(0.0, 4.0, 1.1),
        up: Vec3::Z,
        fov_y: 75f32.to_radians(),
        near: 0.05,
        width: 1024,
        height: 768,
    }
}

/// A scene for one mesh (z up): the mesh as a shadow caster, a ground
/// plane just below its bounds (receiver only), a camera in front of and
/// above it framing its bounds, and one point light above and in front.
/// 1024 × 768.
///
/// ```
/// use glam::Vec3;
/// use shadow_volume::{mesh::shapes, validate::scene_for_mesh};
/// let scene = scene_for_mesh(shapes::icosphere(Vec3::ZERO, 1.0, 2), "ball");
/// assert_eq!(scene.objects.len(), 2);
/// assert_eq!(scene.objects[1].name, "ball");
/// assert_eq!(scene.lights.len(), 1);
/// ```
#[must_use]
pub fn scene_for_mesh(mesh: Mesh, name: &str) -> Scene {
    let (lo, hi) = mesh
        .bounds()
        .filter(|(lo, hi)| lo.is_finite() && hi.is_finite())
        .unwrap_or((Vec3::ZERO, Vec3::ONE));
    let centre = lo * 0.5 + hi * 0.5;
    // in f64: |hi − lo|² overflows f32 for meshes beyond about 1e19
    let radius = ((hi.as_dvec3() - lo.as_dvec3()).length() * 0.5).max(1e-3) as f32;
    let fov_y = 50f32.to_radians();
    let distance = radius / (fov_y * 0.5).sin() * 1.1;
    let eye = centre + Vec3::new(0.45, -1.4, 0.85).normalize() * distance;
    let gap = 0.02 * radius;
    let half = 5.0 * radius;
    let ground = shapes::grid(
        Vec3::new(centre.x - half, centre.y - half, lo.z - gap),
        Vec3::new(2.0 * half, 0.0, 0.0),
        Vec3::new(0.0, 2.0 * half, 0.0),
        8,
        8,
    );
    let light = centre + Vec3::new(0.7, -1.5, 3.2) * radius;
    Scene {
        objects: vec![
            SceneObject {
                name: "ground".into(),
                mesh: ground,
                casts_shadow: false,
            },
            SceneObject {
                name: name.into(),
                mesh,
                casts_shadow: true,
            },
        ],
        lights: Light::point(light).into_iter().collect(),
        eye,
        target: centre,
        up: Vec3::Z,
        fov_y,
        near: distance * 0.01,
        width: 1024,
        height: 768,
    }
}
