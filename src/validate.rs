//! The proof: render a scene's shadow volumes on a real rasteriser and
//! compare every pixel's stencil with a CPU ground truth.
//!
//! Follows Everitt and Kilgard, "Practical and Robust Stenciled Shadow
//! Volumes for Hardware-Accelerated Rendering" (NVIDIA, 2002) for what the
//! GPU counts (z-pass, z-fail, the infinite reverse-Z far plane, depth
//! clamping), McGuire et al., "Fast, Practical and Robust Shadows" (2003)
//! for the per-caster method choice ([`crate::select`]), and Woop, Benthin
//! and Wald, "Watertight Ray/Triangle Intersection" (JCGT 2013) for the
//! ray casting ([`crate::trace`]).
//!
//! Two truths per pixel and light, both on the CPU, both independent of the
//! rasteriser:
//!
//! - **the expected count** — the signed crossings of the light's volume
//!   triangles (as drawn) along the pixel's view ray, counted exactly as
//!   the stencil test counts them. The crossing and its sign come from the
//!   exact homogeneous test [`crate::verify::segment_crossing`] on the ray
//!   `(eye, 1) → (dir, 0)` (behind an `f64` filter with a proven error
//!   bound), a dark-cap triangle (all `w = 0`) from the cone test at
//!   infinity; the crossing's ray parameter is computed in `f64` and
//!   compared with the visible surface's:
//!   - z-pass volumes count the crossings strictly in front of the surface
//!     (the strict `Greater` depth test passes): front faces +1, back faces
//!     −1;
//!   - z-fail volumes count the crossings at or behind it, infinity
//!     included (the depth test fails): back faces +1, front faces −1;
//!   - a volume triangle with the same three positions as the visible
//!     triangle, bit for bit (a light cap on its own caster), has equal
//!     depth, fails `Greater`, and counts as behind the surface;
//!   - with unclipped depth every crossing from the eye on counts (its
//!     depth clamps to the near plane's 1); without, crossings nearer than
//!     the near plane are clipped away, and so is the scene there;
//!   - **background pixels** (no surface): the depth buffer keeps its clear
//!     value 0, the depth of infinity. A volume fragment at finite distance
//!     has depth > 0 and passes `Greater`, so z-pass counts every finite
//!     crossing; only fragments at depth exactly 0 fail — dark-cap
//!     triangles, whose vertices are all at `w = 0` — so z-fail counts the
//!     dark-cap crossings at infinity and nothing else. (A side quad's
//!     fragments are at depth 0 only on its edge at infinity, a set of no
//!     area.) Looking into a point light's shadow both give 1 there.
//!
//!   The GPU's 8-bit wrapping stencil is compared modulo 256.
//! - **the shadow truth** — whether the visible point sees the light: the
//!   segment from the point (on the hit triangle, from its barycentric
//!   coordinates) to the light, or the ray towards a directional light,
//!   hits any shadow-casting triangle other than the hit triangle itself
//!   ([`Bvh::any_hit`] with `skip`, no offset along the normal), or the hit
//!   triangle belongs to a caster and faces away from the light (exact
//!   orientation, [`crate::predicates::orient_light`]): an attached shadow,
//!   which every volume scheme puts in shadow (the closed scheme because
//!   the point is inside the solid's volume, the robust scheme through the
//!   face's own flipped cap). The stencil says "shadowed" where it is not
//!   0. Background pixels have no surface and no shadow truth.
//!
//! The primary hit is the closest front face (the scene is drawn with back
//! faces culled) in a [`Bvh`] of all scene triangles, on the ray from the
//! eye through the pixel centre `(x + 0.5, y + 0.5)` (top row first),
//! unprojected with the inverse of the very view-projection matrix the GPU
//! uses. The scene the GPU draws is every object's *welded* triangles, so
//! light caps coincide with their casters bit for bit.
//!
//! **The boundary band.** Rasterisation and ray casting may legitimately
//! disagree where the answer changes within a pixel: at silhouettes, at
//! shadow edges, where two triangles meet. A pixel is in the band when
//!
//! 1. its four corners, cast the same way, disagree with its centre in the
//!    expected count, in the hit object, or in the shadow truth (a
//!    straight boundary that crosses a pixel always separates a corner
//!    from the centre);
//! 2. a ray at its centre or a corner touches a volume triangle's edge or
//!    vertex exactly (an undecidable crossing);
//! 3. at its centre or a corner a volume crossing is in a *depth tie* with
//!    the visible surface: their distance is within 1/64 pixel's worth of
//!    their depth slopes (`|∇t|` per pixel, summed). The rasteriser snaps
//!    vertices to a sub-pixel grid (1/256 on lavapipe), which tilts each
//!    depth plane by that much, so it decides their order. This happens
//!    where a side quad grazes a surface (light at a low angle) and the
//!    shadow edge wiggles at sub-pixel scale, which the corners miss;
//! 4. at its centre or a corner the ray passes within 1/16 pixel of a side
//!    quad's silhouette edge lying on the visible surface (the plane of
//!    the side triangle meets the ray within 10⁻³ of the surface's
//!    distance): there the side quad leaves the surface at equal depth,
//!    and which of the two triangles owns the pixel is the rasteriser's
//!    tie.
//!
//! Outside the band the centre is far from every boundary compared with
//! any rounding in either pipeline. Mismatches are reported in total and
//! outside the band; the tests assert on the latter.
//!
//! **What z-pass assumes.** z-pass draws only the side quads and counts
//! the crossings in front of the visible surface, which equals the winding
//! number there only when the view ray crosses no caster surface (no light
//! cap) before it. The scene is drawn with back faces culled, so through
//! the culled inside of an *open* caster (a tube seen from above) the ray
//! does cross one, and z-pass is wrong there even with the eye in no
//! volume; the validation shows it as shadow mismatches with no count
//! mismatch (the GPU counts what the model says; the model is not the
//! shadow). z-fail has no such condition.
//!
//! Volume triangles are binned into 16 × 16-pixel screen tiles by their
//! projected bounds (clipped in homogeneous space against the four side
//! planes of the frustum, which keeps `w > 0`; a triangle through the eye
//! goes into every tile), and the pixel rows are shared among threads.
//!
//! ```no_run
//! use shadow_volume::render::Renderer;
//! use shadow_volume::validate::{default_scene, validate, ValidateOptions};
//! let renderer = Renderer::new()?;
//! let v = validate(&renderer, &default_scene(), &ValidateOptions::DEFAULT)?;
//! for (i, l) in v.lights.iter().enumerate() {
//!     println!(
//!         "light {i} ({}): {} shadowed, {} count / {} shadow mismatches outside a band of {}",
//!         l.method, l.shadowed_pixels, l.count_mismatches_outside_band,
//!         l.shadow_mismatches_outside_band, l.boundary_pixels
//!     );
//! }
//! v.write_images("validate-out".as_ref())?;
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use glam::{DMat4, DVec3, DVec4, Mat4, Vec3, Vec4};

use crate::predicates::{det3_sign, det4_sign, orient_light};
use crate::render::{
    stencil_heatmap, write_png, AdapterReport, Frame, FrameLight, Method, RenderError, Renderer,
    ShadowMapParams, VolumeDraw,
};
use crate::select::{choose_for_caster, Camera, CameraError};
use crate::trace::{Bvh, Cull};
use crate::verify::{at_infinity, collinear, segment_crossing, Crossing};
use crate::volume::{VolumeBuffers, VolumeError};
use crate::{
    shapes, Adjacency, Caster, Light, Mesh, Precision, Scheme, VolumeBuilder, VolumeOptions,
};

/// One object of a [`Scene`].
///
/// ```
/// use glam::Vec3;
/// use shadow_volume::{shapes, validate::SceneObject};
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

    /// `width / height` (1 for an empty image).
    fn aspect(&self) -> f32 {
        if self.height == 0 {
            1.0
        } else {
            self.width as f32 / self.height as f32
        }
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
/// use shadow_volume::{shapes, validate::scene_for_mesh};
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
    let centre = (lo + hi) * 0.5;
    let radius = ((hi - lo).length() * 0.5).max(1e-3);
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

/// How [`validate`] builds and draws the volumes.
///
/// ```
/// use shadow_volume::{render::Method, validate::ValidateOptions, Precision};
/// let o = ValidateOptions::DEFAULT.with_method(Some(Method::ZPass));
/// assert_eq!(o.method, Some(Method::ZPass));
/// assert_eq!(o.precision, Precision::Exact);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct ValidateOptions {
    /// Forces one method for every caster; `None` chooses per caster and
    /// light with [`crate::select::choose_for_caster`].
    pub method: Option<Method>,
    /// How facing is evaluated.
    pub precision: Precision,
    /// Which faces contribute.
    pub scheme: Scheme,
    /// Test hook: the GPU gets each light's first drawn volume with its
    /// largest (on screen) side quad removed, a crack; the CPU keeps
    /// counting the intact volume.
    #[doc(hidden)]
    pub sabotage: bool,
    /// Also render the shadow-mapping baseline with square maps of this
    /// size (default bias, see [`ShadowMapParams`]) and count its
    /// mismatches against the same shadow truth; `None`: not.
    pub shadow_map: Option<u32>,
}

impl ValidateOptions {
    /// Per-caster method choice, exact facing, automatic scheme.
    ///
    /// ```
    /// use shadow_volume::validate::ValidateOptions;
    /// assert_eq!(ValidateOptions::DEFAULT.method, None);
    /// assert_eq!(ValidateOptions::default(), ValidateOptions::DEFAULT);
    /// ```
    pub const DEFAULT: Self = Self {
        method: None,
        precision: Precision::Exact,
        scheme: Scheme::Auto,
        sabotage: false,
        shadow_map: None,
    };

    /// Sets (or with `None` clears) the forced method.
    ///
    /// ```
    /// use shadow_volume::{render::Method, validate::ValidateOptions};
    /// assert_eq!(ValidateOptions::DEFAULT.with_method(Some(Method::ZFail)).method, Some(Method::ZFail));
    /// ```
    #[must_use]
    pub const fn with_method(mut self, method: Option<Method>) -> Self {
        self.method = method;
        self
    }

    /// Sets the precision.
    ///
    /// ```
    /// use shadow_volume::{validate::ValidateOptions, Precision};
    /// assert_eq!(ValidateOptions::DEFAULT.with_precision(Precision::F64).precision, Precision::F64);
    /// ```
    #[must_use]
    pub const fn with_precision(mut self, precision: Precision) -> Self {
        self.precision = precision;
        self
    }

    /// Sets the scheme.
    ///
    /// ```
    /// use shadow_volume::{validate::ValidateOptions, Scheme};
    /// assert_eq!(ValidateOptions::DEFAULT.with_scheme(Scheme::Robust).scheme, Scheme::Robust);
    /// ```
    #[must_use]
    pub const fn with_scheme(mut self, scheme: Scheme) -> Self {
        self.scheme = scheme;
        self
    }

    /// Sets the crack-one-volume test hook.
    ///
    /// ```
    /// use shadow_volume::validate::ValidateOptions;
    /// assert!(ValidateOptions::DEFAULT.with_sabotage(true).sabotage);
    /// ```
    /// Sets (or with `None` clears) the shadow-map baseline's size.
    ///
    /// ```
    /// use shadow_volume::validate::ValidateOptions;
    /// assert_eq!(ValidateOptions::DEFAULT.with_shadow_map(Some(512)).shadow_map, Some(512));
    /// assert_eq!(ValidateOptions::DEFAULT.shadow_map, None);
    /// ```
    #[must_use]
    pub const fn with_shadow_map(mut self, size: Option<u32>) -> Self {
        self.shadow_map = size;
        self
    }

    #[doc(hidden)]
    #[must_use]
    pub const fn with_sabotage(mut self, sabotage: bool) -> Self {
        self.sabotage = sabotage;
        self
    }
}

impl Default for ValidateOptions {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// Why a validation could not run.
///
/// ```
/// use shadow_volume::validate::ValidateError;
/// let e = ValidateError::InvalidScene("no pixels".into());
/// assert_eq!(e.to_string(), "invalid scene: no pixels");
/// ```
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ValidateError {
    /// The scene cannot be rendered as given (size, camera, indices).
    #[error("invalid scene: {0}")]
    InvalidScene(String),
    /// The camera is unusable.
    #[error("camera: {0}")]
    Camera(#[from] CameraError),
    /// A volume could not be built.
    #[error("the volume of {object:?} for light {light}: {source}")]
    Volume {
        /// The caster's name.
        object: String,
        /// The light's index.
        light: usize,
        /// What went wrong.
        source: VolumeError,
    },
    /// The renderer failed.
    #[error("rendering: {0}")]
    Render(#[from] RenderError),
    /// Writing the images failed.
    #[error("writing images: {0}")]
    Io(String),
}

/// One caster's volume for one light.
///
/// ```
/// use shadow_volume::{render::Method, validate::CasterMethod};
/// let c = CasterMethod { name: "torus".into(), method: Method::ZPass, triangles: 96, triangles_saved: 1152 };
/// assert_eq!(c.method.name(), "zpass");
/// ```
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct CasterMethod {
    /// The object's name.
    pub name: String,
    /// How its volume was counted.
    pub method: Method,
    /// Triangles drawn.
    pub triangles: usize,
    /// Triangles a full z-fail volume has beyond those drawn.
    pub triangles_saved: usize,
}

/// The comparison for one light.
///
/// ```
/// use shadow_volume::validate::LightValidation;
/// let l = LightValidation {
///     light: glam::Vec4::new(0.0, 0.0, 5.0, 1.0),
///     method: "zfail".into(),
///     casters: vec![],
///     pixels: 100,
///     shadowed_pixels: 10,
///     count_mismatches: 2,
///     shadow_mismatches: 1,
///     boundary_pixels: 5,
///     count_mismatches_outside_band: 0,
///     shadow_mismatches_outside_band: 0,
///     shadow_map_mismatches: None,
///     shadow_map_mismatches_outside_band: None,
/// };
/// assert!(l.is_clean());
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct LightValidation {
    /// The light, homogeneous (`w = 1` point, `w = 0` direction towards
    /// it).
    pub light: Vec4,
    /// `zfail`, `zpass` or `none` when every caster used it, else `mixed`.
    pub method: String,
    /// Per shadow caster: its method and triangle counts.
    pub casters: Vec<CasterMethod>,
    /// Pixels compared (`width × height`).
    pub pixels: usize,
    /// Pixels whose visible surface is in shadow by the CPU truth.
    pub shadowed_pixels: usize,
    /// Pixels whose stencil differs from the expected count (mod 256).
    pub count_mismatches: usize,
    /// Surface pixels whose stencil ≠ 0 disagrees with the shadow truth.
    pub shadow_mismatches: usize,
    /// Pixels in the boundary band (see the module docs).
    pub boundary_pixels: usize,
    /// [`LightValidation::count_mismatches`] outside the band.
    pub count_mismatches_outside_band: usize,
    /// [`LightValidation::shadow_mismatches`] outside the band.
    pub shadow_mismatches_outside_band: usize,
    /// With [`ValidateOptions::shadow_map`]: surface pixels where the
    /// shadow-mapping baseline disagrees with the same shadow truth. Not
    /// part of [`LightValidation::is_clean`] (shadow maps are expected to
    /// miss: acne, peter-panning, aliasing).
    pub shadow_map_mismatches: Option<usize>,
    /// [`LightValidation::shadow_map_mismatches`] outside the band.
    pub shadow_map_mismatches_outside_band: Option<usize>,
}

impl LightValidation {
    /// No mismatch outside the band.
    ///
    /// ```
    /// use shadow_volume::validate::LightValidation;
    /// let mut l = LightValidation {
    ///     light: glam::Vec4::new(0.3, 0.2, 1.0, 0.0),
    ///     method: "zpass".into(),
    ///     casters: vec![],
    ///     pixels: 4,
    ///     shadowed_pixels: 1,
    ///     count_mismatches: 0,
    ///     shadow_mismatches: 0,
    ///     boundary_pixels: 0,
    ///     count_mismatches_outside_band: 0,
    ///     shadow_mismatches_outside_band: 0,
    ///     shadow_map_mismatches: Some(40),
    ///     shadow_map_mismatches_outside_band: Some(30),
    /// };
    /// assert!(l.is_clean());
    /// l.shadow_mismatches_outside_band = 1;
    /// assert!(!l.is_clean());
    /// ```
    #[must_use]
    pub fn is_clean(&self) -> bool {
        self.count_mismatches_outside_band == 0 && self.shadow_mismatches_outside_band == 0
    }
}

/// Everything [`validate`] found, with the images.
///
/// ```no_run
/// use shadow_volume::render::Renderer;
/// use shadow_volume::validate::{default_scene, validate, ValidateOptions};
/// let v = validate(&Renderer::new()?, &default_scene(), &ValidateOptions::DEFAULT)?;
/// assert!(v.is_clean(), "{:#?}", v.lights);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Validation {
    /// What rendered it.
    pub adapter: AdapterReport,
    /// Image width in pixels.
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
    /// Per light, in the scene's order.
    pub lights: Vec<LightValidation>,
    /// The lit image (RGBA8), top row first.
    pub color: Vec<[u8; 4]>,
    /// Per light, the stencil read back, top row first.
    pub stencils: Vec<Vec<u8>>,
    /// Per light: the lit image dimmed, the boundary band dim grey
    /// ([`BAND_COLOUR`]), count mismatches [`COUNT_MISMATCH_COLOUR`],
    /// shadow mismatches [`SHADOW_MISMATCH_COLOUR`], both
    /// [`BOTH_MISMATCH_COLOUR`] (half as bright inside the band).
    pub mismatch_maps: Vec<Vec<[u8; 4]>>,
    /// The shadow-map baseline's parameters, with
    /// [`ValidateOptions::shadow_map`].
    pub shadow_map: Option<ShadowMapParams>,
    /// Per light, with [`ValidateOptions::shadow_map`]: the shadow map's
    /// mismatch map (as [`Validation::mismatch_maps`], mismatches in
    /// [`SHADOW_MISMATCH_COLOUR`]); empty without.
    pub shadow_map_maps: Vec<Vec<[u8; 4]>>,
}

/// Mismatch-map colour of the boundary band: dim grey.
///
/// ```
/// assert_eq!(shadow_volume::validate::BAND_COLOUR, [70, 70, 70, 255]);
/// ```
pub const BAND_COLOUR: [u8; 4] = [70, 70, 70, 255];
/// Mismatch-map colour of a count mismatch: red.
///
/// ```
/// assert_eq!(shadow_volume::validate::COUNT_MISMATCH_COLOUR[0], 255);
/// ```
pub const COUNT_MISMATCH_COLOUR: [u8; 4] = [255, 30, 30, 255];
/// Mismatch-map colour of a shadow mismatch: light blue.
///
/// ```
/// assert_eq!(shadow_volume::validate::SHADOW_MISMATCH_COLOUR[2], 255);
/// ```
pub const SHADOW_MISMATCH_COLOUR: [u8; 4] = [40, 190, 255, 255];
/// Mismatch-map colour of a pixel with both mismatches: magenta.
///
/// ```
/// assert_eq!(shadow_volume::validate::BOTH_MISMATCH_COLOUR, [255, 0, 255, 255]);
/// ```
pub const BOTH_MISMATCH_COLOUR: [u8; 4] = [255, 0, 255, 255];

impl Validation {
    /// No mismatch outside the band for any light.
    ///
    /// ```no_run
    /// use shadow_volume::render::Renderer;
    /// use shadow_volume::validate::{default_scene, validate, ValidateOptions};
    /// let v = validate(&Renderer::new()?, &default_scene(), &ValidateOptions::DEFAULT)?;
    /// if !v.is_clean() {
    ///     v.write_images("mismatches".as_ref())?;
    /// }
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    #[must_use]
    pub fn is_clean(&self) -> bool {
        self.lights.iter().all(LightValidation::is_clean)
    }

    /// Writes `lit.png`, and per light `i` `stencil_light{i}.png` (a
    /// [`stencil_heatmap`]) and `mismatch_light{i}.png` (and with a shadow
    /// map `shadowmap_light{i}.png`, its mismatch map) into `dir`
    /// (created if missing); returns the paths written.
    ///
    /// # Errors
    ///
    /// [`ValidateError::Io`] when the folder cannot be created or an image
    /// cannot be written.
    ///
    /// ```no_run
    /// use shadow_volume::render::Renderer;
    /// use shadow_volume::validate::{default_scene, validate, ValidateOptions};
    /// let v = validate(&Renderer::new()?, &default_scene(), &ValidateOptions::DEFAULT)?;
    /// let files = v.write_images("out".as_ref())?;
    /// assert_eq!(files.len(), 1 + 2 * v.lights.len());
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn write_images(&self, dir: &Path) -> Result<Vec<PathBuf>, ValidateError> {
        std::fs::create_dir_all(dir)
            .map_err(|e| ValidateError::Io(format!("creating {}: {e}", dir.display())))?;
        let mut written = Vec::new();
        let mut write = |name: String, rgba: &[[u8; 4]]| -> Result<(), ValidateError> {
            let path = dir.join(name);
            write_png(&path, self.width, self.height, rgba)
                .map_err(|e| ValidateError::Io(e.to_string()))?;
            written.push(path);
            Ok(())
        };
        write("lit.png".into(), &self.color)?;
        for (i, stencil) in self.stencils.iter().enumerate() {
            write(format!("stencil_light{i}.png"), &stencil_heatmap(stencil))?;
        }
        for (i, map) in self.mismatch_maps.iter().enumerate() {
            write(format!("mismatch_light{i}.png"), map)?;
        }
        for (i, map) in self.shadow_map_maps.iter().enumerate() {
            write(format!("shadowmap_light{i}.png"), map)?;
        }
        Ok(written)
    }
}

/// Light colours of the lit image (the first light is the key light).
const LIGHT_COLOURS: [[f32; 3]; 2] = [[0.62, 0.58, 0.5], [0.3, 0.32, 0.38]];
const AMBIENT: [f32; 3] = [0.12, 0.12, 0.13];

/// Renders `scene` (every light in one [`Renderer::render`] call) and
/// compares each light's stencil with the CPU's expected count and shadow
/// truth per pixel (see the module docs).
///
/// # Errors
///
/// [`ValidateError::InvalidScene`] for an empty image or a scene the
/// renderer rejects before drawing, [`ValidateError::Camera`] for an
/// unusable view, [`ValidateError::Volume`] when a volume cannot be built
/// (a point light on a vertex), [`ValidateError::Render`] when the GPU
/// fails.
///
/// ```no_run
/// use glam::Vec3;
/// use shadow_volume::render::Renderer;
/// use shadow_volume::{shapes, validate::{scene_for_mesh, validate, ValidateOptions}};
/// let mut scene = scene_for_mesh(shapes::torus(Vec3::ZERO, 2.0, 0.6, 48, 24), "torus");
/// scene.width = 320;
/// scene.height = 240;
/// let v = validate(&Renderer::new()?, &scene, &ValidateOptions::DEFAULT)?;
/// assert_eq!(v.lights[0].count_mismatches_outside_band, 0);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn validate(
    renderer: &Renderer,
    scene: &Scene,
    options: &ValidateOptions,
) -> Result<Validation, ValidateError> {
    run(renderer, scene, options, None).map(|(v, _)| v)
}

/// [`validate`], also returning the per-light truths; `colours` overrides
/// the lights' colours.
fn run(
    renderer: &Renderer,
    scene: &Scene,
    options: &ValidateOptions,
    colours: Option<&[[f32; 3]]>,
) -> Result<(Validation, Vec<LightTruth>), ValidateError> {
    let prepared = Prepared::new(scene, options)?;
    let frame_lights: Vec<Vec<VolumeDraw<'_>>> = prepared
        .lights
        .iter()
        .map(|l| {
            l.volumes
                .iter()
                .map(|v| VolumeDraw {
                    positions: &v.buffers.positions,
                    indices: &v.gpu_indices,
                    method: v.method,
                })
                .collect()
        })
        .collect();
    let shadow_map_params = options.shadow_map.map(ShadowMapParams::with_size);
    let lights: Vec<FrameLight<'_>> = prepared
        .lights
        .iter()
        .zip(&frame_lights)
        .enumerate()
        .map(|(i, (l, volumes))| FrameLight {
            light: l.light.homogeneous(),
            color: colours
                .and_then(|c| c.get(i).copied())
                .unwrap_or(LIGHT_COLOURS[i.min(LIGHT_COLOURS.len() - 1)]),
            volumes,
            shadow_map: shadow_map_params,
        })
        .collect();
    let frame = Frame {
        width: scene.width,
        height: scene.height,
        view_proj: prepared.view_proj,
        scene_positions: &prepared.scene_positions,
        scene_indices: &prepared.scene_indices,
        ambient: AMBIENT,
        lights: &lights,
    };
    frame.validate().map_err(|e| match e {
        RenderError::InvalidFrame(m) => ValidateError::InvalidScene(m),
        e => ValidateError::Render(e),
    })?;
    let out = renderer.render(&frame)?;
    let truth = prepared.truth(renderer.adapter().unclipped_depth);
    let n = prepared.width * prepared.height;
    let mut results = Vec::with_capacity(prepared.lights.len());
    let mut maps = Vec::with_capacity(prepared.lights.len());
    let mut shadow_map_maps = Vec::new();
    for (l, (light, t)) in prepared.lights.iter().zip(&truth).enumerate() {
        let stencil = out.stencil.get(l).map_or(&[][..], |s| &s[..]);
        let mut r = LightValidation {
            light: light.light.homogeneous(),
            method: light.method_name(),
            casters: light.casters.clone(),
            pixels: n,
            shadowed_pixels: 0,
            count_mismatches: 0,
            shadow_mismatches: 0,
            boundary_pixels: 0,
            count_mismatches_outside_band: 0,
            shadow_mismatches_outside_band: 0,
            shadow_map_mismatches: None,
            shadow_map_mismatches_outside_band: None,
        };
        let mut map = Vec::with_capacity(n);
        for i in 0..n {
            let gpu = stencil.get(i).copied();
            let count_bad = gpu != Some(t.expected[i].rem_euclid(256) as u8);
            let shadow_bad = match t.shadow[i] {
                NO_SURFACE => false,
                s => gpu.is_none_or(|g| (g != 0) != (s == SHADOWED)),
            };
            let band = t.band[i];
            r.shadowed_pixels += usize::from(t.shadow[i] == SHADOWED);
            r.count_mismatches += usize::from(count_bad);
            r.shadow_mismatches += usize::from(shadow_bad);
            r.boundary_pixels += usize::from(band);
            r.count_mismatches_outside_band += usize::from(count_bad && !band);
            r.shadow_mismatches_outside_band += usize::from(shadow_bad && !band);
            let colour = match (count_bad, shadow_bad) {
                (true, true) => Some(BOTH_MISMATCH_COLOUR),
                (true, false) => Some(COUNT_MISMATCH_COLOUR),
                (false, true) => Some(SHADOW_MISMATCH_COLOUR),
                (false, false) => None,
            };
            let base = out.color.get(i).copied().unwrap_or([0, 0, 0, 255]);
            map.push(match (colour, band) {
                (Some(c), false) => c,
                (Some(c), true) => [c[0] / 2, c[1] / 2, c[2] / 2, 255],
                (None, true) => BAND_COLOUR,
                (None, false) => [base[0] / 3, base[1] / 3, base[2] / 3, 255],
            });
        }
        if let Some(Some(sm)) = out.shadow_maps.get(l) {
            let (mut all, mut outside) = (0, 0);
            let mut sm_map = Vec::with_capacity(n);
            for i in 0..n {
                let bad = match t.shadow[i] {
                    NO_SURFACE => false,
                    s => sm.get(i).is_none_or(|&g| (g != 0) != (s == SHADOWED)),
                };
                let band = t.band[i];
                all += usize::from(bad);
                outside += usize::from(bad && !band);
                let base = out.color.get(i).copied().unwrap_or([0, 0, 0, 255]);
                let c = SHADOW_MISMATCH_COLOUR;
                sm_map.push(match (bad, band) {
                    (true, false) => c,
                    (true, true) => [c[0] / 2, c[1] / 2, c[2] / 2, 255],
                    (false, true) => BAND_COLOUR,
                    (false, false) => [base[0] / 3, base[1] / 3, base[2] / 3, 255],
                });
            }
            r.shadow_map_mismatches = Some(all);
            r.shadow_map_mismatches_outside_band = Some(outside);
            shadow_map_maps.push(sm_map);
        }
        results.push(r);
        maps.push(map);
    }
    let validation = Validation {
        adapter: renderer.adapter().clone(),
        width: scene.width,
        height: scene.height,
        lights: results,
        color: out.color,
        stencils: out.stencil,
        mismatch_maps: maps,
        shadow_map: shadow_map_params,
        shadow_map_maps,
    };
    Ok((validation, truth))
}

/// Soft shadows by accumulation: what [`validate_soft`] measured.
#[derive(Debug, Clone, PartialEq)]
pub struct SoftValidation {
    /// Jittered light samples.
    pub samples: usize,
    /// Radius of the spherical light.
    pub radius: f32,
    /// Surface pixels.
    pub pixels: usize,
    /// Surface pixels whose CPU visibility is strictly between 0 and 1.
    pub penumbra_pixels: usize,
    /// Mean over surface pixels of |GPU lit fraction − CPU lit fraction|.
    pub mean_error: f64,
    /// Largest per-pixel error.
    pub max_error: f64,
    /// The same two, over pixels outside every sample's boundary band.
    pub mean_error_outside_band: f64,
    /// Largest per-pixel error outside every sample's boundary band.
    pub max_error_outside_band: f64,
    /// The accumulated (penumbra) image.
    pub color: Vec<[u8; 4]>,
    /// Per-pixel error as grey levels (white = 1).
    pub error_map: Vec<[u8; 4]>,
    /// The hard-shadow validation of every sample.
    pub hard: Validation,
}

/// Soft shadows from a spherical light: the scene's first point light
/// replaced by `samples` point lights spread over a sphere of `radius`
/// around it (a Fibonacci lattice, deterministic), each with `1/samples`
/// of the light's colour, rendered additively in one frame — the
/// accumulation the GPU does. The reference is the CPU fraction of those
/// samples each visible point sees (the shadow truth per sample); the
/// per-pixel error is |GPU fraction − CPU fraction|, where the GPU fraction
/// is the share of samples whose stencil is 0. About 1024 samples is the
/// usual reference for a converged penumbra; the error here measures the
/// volumes, not the sampling, since both sides use the same samples.
///
/// ```no_run
/// use shadow_volume::render::Renderer;
/// use shadow_volume::validate::{default_scene, validate_soft, ValidateOptions};
/// let r = Renderer::new()?;
/// let soft = validate_soft(&r, &default_scene(), &ValidateOptions::DEFAULT, 16, 0.4)?;
/// assert!(soft.max_error_outside_band < 1e-9);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn validate_soft(
    renderer: &Renderer,
    scene: &Scene,
    options: &ValidateOptions,
    samples: usize,
    radius: f32,
) -> Result<SoftValidation, ValidateError> {
    let centre = scene
        .lights
        .iter()
        .find(|l| l.is_point())
        .map(|l| l.homogeneous().truncate())
        .ok_or_else(|| ValidateError::InvalidScene("soft shadows need a point light".into()))?;
    if samples == 0 || samples > 4096 || !(radius.is_finite() && radius >= 0.0) {
        return Err(ValidateError::InvalidScene(format!(
            "soft shadows need 1..=4096 samples and a finite radius >= 0, not {samples} and {radius}"
        )));
    }
    let golden = std::f32::consts::PI * (3.0 - 5f32.sqrt());
    let mut soft = scene.clone();
    soft.lights = (0..samples)
        .map(|k| {
            let z = 1.0 - 2.0 * (k as f32 + 0.5) / samples as f32;
            let r = (1.0 - z * z).max(0.0).sqrt();
            let phi = golden * k as f32;
            let p = centre + radius * Vec3::new(r * phi.cos(), r * phi.sin(), z);
            Light::point(p).map_err(|e| ValidateError::InvalidScene(e.to_string()))
        })
        .collect::<Result<_, _>>()?;
    let share = 1.0 / samples as f32;
    let colours = vec![LIGHT_COLOURS[0].map(|c| c * 1.6 * share); samples];
    let (hard, truths) = run(renderer, &soft, options, Some(&colours))?;
    let n = (soft.width * soft.height) as usize;
    let mut result = SoftValidation {
        samples,
        radius,
        pixels: 0,
        penumbra_pixels: 0,
        mean_error: 0.0,
        max_error: 0.0,
        mean_error_outside_band: 0.0,
        max_error_outside_band: 0.0,
        color: hard.color.clone(),
        error_map: vec![[0, 0, 0, 255]; n],
        hard: hard.clone(),
    };
    let (mut sum, mut sum_out, mut count_out) = (0.0, 0.0, 0usize);
    for i in 0..n {
        if truths
            .first()
            .is_none_or(|t| t.shadow.get(i) == Some(&NO_SURFACE))
        {
            continue;
        }
        let (mut gpu_lit, mut cpu_lit, mut band) = (0usize, 0usize, false);
        for (l, t) in truths.iter().enumerate() {
            let s = hard
                .stencils
                .get(l)
                .and_then(|s| s.get(i))
                .copied()
                .unwrap_or(1);
            gpu_lit += usize::from(s == 0);
            cpu_lit += usize::from(t.shadow.get(i) == Some(&LIT));
            band |= t.band.get(i).copied().unwrap_or(true);
        }
        let e = (gpu_lit as f64 - cpu_lit as f64).abs() / samples as f64;
        result.pixels += 1;
        result.penumbra_pixels += usize::from(cpu_lit > 0 && cpu_lit < samples);
        sum += e;
        result.max_error = result.max_error.max(e);
        if !band {
            sum_out += e;
            count_out += 1;
            result.max_error_outside_band = result.max_error_outside_band.max(e);
        }
        let g = (e * 255.0).round() as u8;
        result.error_map[i] = [g, g, g, 255];
    }
    result.mean_error = sum / result.pixels.max(1) as f64;
    result.mean_error_outside_band = sum_out / count_out.max(1) as f64;
    Ok(result)
}

impl SoftValidation {
    /// Writes `soft.png` (the penumbra image) and `soft_error.png` into
    /// `dir`.
    ///
    /// ```no_run
    /// # use shadow_volume::render::Renderer;
    /// # use shadow_volume::validate::{default_scene, validate_soft, ValidateOptions};
    /// # let r = Renderer::new()?;
    /// let soft = validate_soft(&r, &default_scene(), &ValidateOptions::DEFAULT, 8, 0.3)?;
    /// soft.write_images(std::path::Path::new("out"))?;
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn write_images(&self, dir: &Path) -> Result<Vec<PathBuf>, ValidateError> {
        std::fs::create_dir_all(dir).map_err(|e| ValidateError::Io(e.to_string()))?;
        let (w, h) = (self.hard.width, self.hard.height);
        let mut written = Vec::new();
        for (name, img) in [
            ("soft.png", &self.color),
            ("soft_error.png", &self.error_map),
        ] {
            let p = dir.join(name);
            crate::render::write_png(&p, w, h, img)?;
            written.push(p);
        }
        Ok(written)
    }
}

// ---------------------------------------------------------------------------
// Preparation: casters, volumes, the scene's triangles, the BVHs, the bins.

const NONE: u32 = u32::MAX;
const TILE: usize = 16;

/// Shadow truth values per pixel.
const LIT: u8 = 0;
const SHADOWED: u8 = 1;
const NO_SURFACE: u8 = 2;

/// One drawn volume.
struct PreparedVolume {
    buffers: VolumeBuffers,
    method: Method,
    /// What the GPU draws (the intact draw unless sabotaged).
    gpu_indices: Vec<u32>,
}

/// One volume triangle as the CPU counts it.
#[derive(Debug, Clone, Copy)]
struct VolTri {
    a: [f32; 4],
    b: [f32; 4],
    c: [f32; 4],
    zfail: bool,
    /// All three vertices at infinity: crossed at infinity (cone test).
    infinite: bool,
    /// The scene triangle with the same three positions, or [`NONE`].
    coincident: u32,
    /// The sign every coefficient of a crossing has (see `classify`).
    want: i32,
    /// `n · (eye, 1)` for the triangle's plane `n` (finite triangles): the
    /// crossing is at `t = −nx / (n · (d, 0))`.
    nx: f64,
    /// Linear forms in the ray direction whose signs decide the crossing
    /// (λ, α, β, γ for finite triangles; the three cone minors at
    /// infinity, the fourth unused), with their permanents for the filter.
    forms: [DVec3; 4],
    perms: [DVec3; 4],
    nforms: usize,
    /// Each form's change per pixel (its gradient's length in pixel
    /// coordinates: the ray direction is affine in them).
    grads: [f64; 4],
    /// For side triangles (finite and infinite vertices), which forms
    /// belong to their finite–finite edges: the silhouette edge, where the
    /// side quad leaves the caster's surface at equal depth.
    rim: [bool; 4],
}

/// How close (in pixels) a pixel centre may come to a side quad's
/// silhouette edge before the depth test there is a tie the rasteriser
/// decides (its vertices snap to a 1/256-pixel grid on lavapipe, and the
/// depths of side and surface differ by less than `f32` resolves within
/// about 10⁻³ pixels of the edge): such pixels join the band.
const RIM_PIXELS: f64 = 1.0 / 16.0;
/// A depth tie: a crossing whose distance from the visible surface is
/// within this many pixels' worth of both depth slopes (`|∇t_crossing| +
/// |∇t_surface|` per pixel). The rasteriser snaps every vertex to a
/// 1/256-pixel grid (lavapipe), which tilts each triangle's depth plane by
/// up to about that much slope, so their order there is the rasteriser's
/// call and the pixel joins the band. Matters where a
/// side quad grazes a surface (near-tangent light) or meets it at its own
/// silhouette.
const TIE_PIXELS: f64 = 1.0 / 64.0;
/// And a relative depth difference below this is a tie at any slope
/// (`f32` clip coordinates and depth).
const TIE_RELATIVE: f64 = 1e-6;
/// A rim edge counts only where the side triangle's plane meets the view
/// ray within this relative distance of the visible surface (the edge lies
/// on the surface, not behind it).
const RIM_DEPTH: f64 = 1e-3;

/// 32 units in the last place of `f64`: covers the error of a 3×3 minor of
/// `f32` entries evaluated in `f64` and of its dot product with an `f32`
/// direction (about 9 ε × permanent).
const FILTER: f64 = 32.0 * f64::EPSILON * 0.5;

impl VolTri {
    /// `None` for a triangle of zero area (projectively collinear
    /// vertices): it covers no pixel.
    fn new(
        a: [f32; 4],
        b: [f32; 4],
        c: [f32; 4],
        eye: [f32; 4],
        steps: (DVec3, DVec3),
        zfail: bool,
    ) -> Option<Self> {
        if collinear(a, b, c) {
            return None;
        }
        let infinite = a[3] == 0.0 && b[3] == 0.0 && c[3] == 0.0;
        let mut t = Self {
            a,
            b,
            c,
            zfail,
            infinite,
            coincident: NONE,
            want: 0,
            nx: 0.0,
            forms: [DVec3::ZERO; 4],
            perms: [DVec3::ZERO; 4],
            nforms: 0,
            grads: [0.0; 4],
            rim: [false; 4],
        };
        if infinite {
            let (p, q, r) = (xyz(a), xyz(b), xyz(c));
            t.want = det3_sign(p, q, r);
            let cross = |u: Vec3, v: Vec3| {
                let (u, v) = (u.as_dvec3(), v.as_dvec3());
                (
                    u.cross(v),
                    DVec3::new(
                        (u.y * v.z).abs() + (u.z * v.y).abs(),
                        (u.z * v.x).abs() + (u.x * v.z).abs(),
                        (u.x * v.y).abs() + (u.y * v.x).abs(),
                    ),
                )
            };
            // det(d, b, c) = d · (b × c), det(a, d, c) = d · (c × a),
            // det(a, b, d) = d · (a × b)
            for (k, (f, m)) in [cross(q, r), cross(r, p), cross(p, q)]
                .into_iter()
                .enumerate()
            {
                t.forms[k] = f;
                t.perms[k] = m;
            }
            t.nforms = 3;
        } else {
            // λ = cof(a, b, c)·y, μ = −cof(a, b, c)·x, α = cof(x, b, c)·y,
            // β = −cof(x, a, c)·y, γ = cof(x, a, b)·y, where
            // det[Y, p, q, r] = cof(p, q, r)·Y.
            let (n, np) = cofactors(a, b, c);
            let (fa, pa) = cofactors(eye, b, c);
            let (fb, pb) = cofactors(eye, a, c);
            let (fc, pc) = cofactors(eye, a, b);
            t.want = -det4_sign(&[eye, a, b, c]);
            t.nx = n.dot(DVec4::from_array(eye.map(f64::from)));
            t.forms = [n.truncate(), fa.truncate(), -fb.truncate(), fc.truncate()];
            t.perms = [np.truncate(), pa.truncate(), pb.truncate(), pc.truncate()];
            t.nforms = 4;
            // form 1 vanishes on edge b–c, form 2 on a–c, form 3 on a–b
            let finite = [a[3] != 0.0, b[3] != 0.0, c[3] != 0.0];
            if finite.contains(&false) {
                for (k, (p, q)) in [(1, 2), (0, 2), (0, 1)].into_iter().enumerate() {
                    t.rim[k + 1] = finite[p] && finite[q];
                }
            }
        }
        let (dx, dy) = steps;
        for k in 0..t.nforms {
            t.grads[k] = t.forms[k].dot(dx).hypot(t.forms[k].dot(dy));
        }
        Some(t)
    }

    /// Whether the triangle may cover part of tile `(tx, ty)` grown by a
    /// pixel on every side: false when one of its forms (affine in the
    /// pixel coordinates, as the ray direction is) has the wrong sign at
    /// all four corners of the grown tile.
    fn may_cover(&self, view: &View, tx: usize, ty: usize) -> bool {
        if self.want == 0 {
            return true;
        }
        let (x0, y0) = ((tx * TILE) as f64 - 1.0, (ty * TILE) as f64 - 1.0);
        let (x1, y1) = (x0 + TILE as f64 + 2.0, y0 + TILE as f64 + 2.0);
        let corners = [
            view.ray64(x0, y0),
            view.ray64(x1, y0),
            view.ray64(x0, y1),
            view.ray64(x1, y1),
        ];
        let want = f64::from(self.want);
        !(0..self.nforms).any(|k| corners.iter().all(|&d| self.forms[k].dot(d) * want < 0.0))
    }

    /// Whether the ray along `d` passes within [`RIM_PIXELS`] of one of the
    /// triangle's rim edges (within the edge's extent).
    fn near_rim(&self, d: DVec3) -> bool {
        if self.want == 0 {
            return false;
        }
        let want = f64::from(self.want);
        for k in 1..4 {
            if !self.rim[k] || self.forms[k].dot(d).abs() > RIM_PIXELS * self.grads[k] {
                continue;
            }
            let inside = (1..4)
                .filter(|&j| j != k)
                .all(|j| self.forms[j].dot(d) * want >= -RIM_PIXELS * self.grads[j]);
            if inside {
                return true;
            }
        }
        false
    }

    /// How the ray from the eye along `d` meets the triangle, with `λ`
    /// (for the crossing's distance) where known.
    fn classify(&self, d: Vec3, eye: [f32; 4]) -> (Crossing, f64) {
        let dd = d.as_dvec3();
        let da = dd.abs();
        let mut uncertain = self.want == 0;
        let mut lambda = 0.0;
        if !uncertain {
            for k in 0..self.nforms {
                let v = self.forms[k].dot(dd);
                if k == 0 {
                    lambda = v;
                }
                let bound = FILTER * self.perms[k].dot(da);
                if v > bound || v < -bound {
                    let s = if v > 0.0 { 1 } else { -1 };
                    if s != self.want {
                        return (Crossing::Miss, lambda);
                    }
                } else {
                    uncertain = true;
                }
            }
        }
        if !uncertain {
            return (Crossing::Cross(self.want), lambda);
        }
        let crossing = if self.infinite {
            at_infinity(d, self.a, self.b, self.c)
        } else {
            segment_crossing(eye, [d.x, d.y, d.z, 0.0], self.a, self.b, self.c)
        };
        if !self.infinite && lambda == 0.0 {
            lambda = self.forms[0].dot(dd);
        }
        (crossing, lambda)
    }
}

fn xyz(p: [f32; 4]) -> Vec3 {
    Vec3::new(p[0], p[1], p[2])
}

/// The cofactor vector of rows `p, q, r` (`det[Y, p, q, r] = cof · Y`) in
/// `f64`, and the permanents bounding each entry's rounding error.
fn cofactors(p: [f32; 4], q: [f32; 4], r: [f32; 4]) -> (DVec4, DVec4) {
    let mut cof = [0.0; 4];
    let mut perm = [0.0; 4];
    for i in 0..4 {
        let cols: Vec<usize> = (0..4).filter(|&c| c != i).collect();
        let (j, k, l) = (cols[0], cols[1], cols[2]);
        let m = |row: &[f32; 4], c: usize| f64::from(row[c]);
        let terms = [
            m(&p, j) * m(&q, k) * m(&r, l),
            -(m(&p, j) * m(&q, l) * m(&r, k)),
            -(m(&p, k) * m(&q, j) * m(&r, l)),
            m(&p, k) * m(&q, l) * m(&r, j),
            m(&p, l) * m(&q, j) * m(&r, k),
            -(m(&p, l) * m(&q, k) * m(&r, j)),
        ];
        let sign = if i % 2 == 0 { 1.0 } else { -1.0 };
        cof[i] = sign * terms.iter().sum::<f64>();
        perm[i] = terms.iter().map(|t| t.abs()).sum();
    }
    (DVec4::from_array(cof), DVec4::from_array(perm))
}

/// Canonical bits of a position (`−0` as `+0`).
fn bits(p: Vec3) -> [u32; 3] {
    [
        (p.x + 0.0).to_bits(),
        (p.y + 0.0).to_bits(),
        (p.z + 0.0).to_bits(),
    ]
}

fn tri_key(a: Vec3, b: Vec3, c: Vec3) -> [[u32; 3]; 3] {
    let mut k = [bits(a), bits(b), bits(c)];
    k.sort_unstable();
    k
}

/// One light: its volumes, and the volume triangles binned per tile.
struct PreparedLight {
    light: Light,
    casters: Vec<CasterMethod>,
    volumes: Vec<PreparedVolume>,
    tris: Vec<VolTri>,
    bins: Vec<Vec<u32>>,
}

impl PreparedLight {
    fn method_name(&self) -> String {
        let mut names = self.casters.iter().map(|c| c.method.name());
        match names.next() {
            None => "none".into(),
            Some(first) if names.all(|n| n == first) => first.into(),
            Some(_) => "mixed".into(),
        }
    }
}

/// Everything the GPU frame and the CPU truth share.
struct Prepared {
    width: usize,
    height: usize,
    view_proj: Mat4,
    view: View,
    /// [`View::ray_steps`].
    steps: (DVec3, DVec3),
    /// `row 2 − row 3` of the view-projection matrix: the near plane is
    /// where it is 0 (clip z = w), in front where it is negative.
    near_row: DVec4,
    eye: Vec3,
    scene_positions: Vec<[f32; 3]>,
    scene_indices: Vec<u32>,
    /// Per scene triangle: its object and its three positions.
    tri_object: Vec<u32>,
    tri_positions: Vec<[Vec3; 3]>,
    /// Per object: casts shadows.
    casts: Vec<bool>,
    primary: Bvh,
    casters: Bvh,
    /// Scene triangle → its index in `casters`, or [`NONE`].
    caster_index: Vec<u32>,
    lights: Vec<PreparedLight>,
    tiles_x: usize,
    tiles_y: usize,
}

impl Prepared {
    fn new(scene: &Scene, options: &ValidateOptions) -> Result<Self, ValidateError> {
        if scene.width == 0 || scene.height == 0 {
            return Err(ValidateError::InvalidScene(format!(
                "the image is {}×{}; both sides must be at least 1",
                scene.width, scene.height
            )));
        }
        let camera = scene.camera()?;
        let view_proj = scene.view_proj();
        let inv = view_proj.as_dmat4().inverse();
        if !view_proj.is_finite() || !inv.is_finite() {
            return Err(ValidateError::Camera(CameraError::Singular));
        }
        let width = scene.width as usize;
        let height = scene.height as usize;

        // The scene: every object's welded triangles.
        let mut scene_positions: Vec<[f32; 3]> = Vec::new();
        let mut scene_indices: Vec<u32> = Vec::new();
        let mut tri_object = Vec::new();
        let mut casters: Vec<Option<Caster>> = Vec::with_capacity(scene.objects.len());
        for (o, object) in scene.objects.iter().enumerate() {
            let caster = object.casts_shadow.then(|| Caster::new(&object.mesh));
            let receiver;
            let adjacency = match &caster {
                Some(c) => c.adjacency(),
                None => {
                    receiver = Adjacency::new(&object.mesh);
                    &receiver
                }
            };
            let base = u32::try_from(scene_positions.len())
                .ok()
                .filter(|b| b.checked_add(adjacency.positions().len() as u32).is_some())
                .ok_or_else(|| ValidateError::InvalidScene("too many vertices".into()))?;
            scene_positions.extend(adjacency.positions().iter().map(|p| p.to_array()));
            for t in adjacency.triangles() {
                scene_indices.extend(t.iter().map(|&i| i + base));
                tri_object.push(o as u32);
            }
            casters.push(caster);
        }
        let positions: Vec<Vec3> = scene_positions.iter().map(|&p| Vec3::from(p)).collect();
        let triangles: Vec<[u32; 3]> = scene_indices
            .chunks_exact(3)
            .map(|c| [c[0], c[1], c[2]])
            .collect();
        let tri_positions: Vec<[Vec3; 3]> = triangles
            .iter()
            .map(|t| t.map(|i| positions[i as usize]))
            .collect();
        let casts: Vec<bool> = scene.objects.iter().map(|o| o.casts_shadow).collect();
        let primary = Bvh::new(&positions, &triangles);
        let mut caster_index = vec![NONE; triangles.len()];
        let mut caster_tris = Vec::new();
        for (i, t) in triangles.iter().enumerate() {
            if casts[tri_object[i] as usize] {
                caster_index[i] = caster_tris.len() as u32;
                caster_tris.push(*t);
            }
        }
        let caster_bvh = Bvh::new(&positions, &caster_tris);
        let mut by_key: HashMap<[[u32; 3]; 3], u32> = HashMap::with_capacity(triangles.len());
        for (i, p) in tri_positions.iter().enumerate() {
            by_key.entry(tri_key(p[0], p[1], p[2])).or_insert(i as u32);
        }

        let view = View {
            width,
            height,
            inv,
            eye: scene.eye,
        };
        let eye4 = scene.eye.extend(1.0).to_array();
        let steps = view.ray_steps();
        let tiles_x = width.div_ceil(TILE);
        let tiles_y = height.div_ceil(TILE);
        let vp64 = view_proj.as_dmat4();
        let mut builder = VolumeBuilder::new();
        let volume_options = VolumeOptions::DEFAULT
            .with_precision(options.precision)
            .with_scheme(options.scheme);
        let mut lights = Vec::with_capacity(scene.lights.len());
        for (l, &light) in scene.lights.iter().enumerate() {
            let mut prepared = PreparedLight {
                light,
                casters: Vec::new(),
                volumes: Vec::new(),
                tris: Vec::new(),
                bins: vec![Vec::new(); tiles_x * tiles_y],
            };
            for (o, caster) in casters.iter().enumerate() {
                let Some(caster) = caster else { continue };
                let name = scene.objects[o].name.clone();
                let method = options.method.unwrap_or_else(|| {
                    choose_for_caster(caster, options.scheme, light, &camera, None)
                });
                let volume = builder
                    .build_buffers(caster, light, &volume_options)
                    .map_err(|source| ValidateError::Volume {
                        object: name.clone(),
                        light: l,
                        source,
                    })?
                    .buffers;
                let draw = VolumeDraw::from_buffers(&volume, method)
                    .map_err(|e| ValidateError::InvalidScene(e.to_string()))?;
                let drawn = draw.indices.len() / 3;
                prepared.casters.push(CasterMethod {
                    name,
                    method,
                    triangles: drawn,
                    triangles_saved: volume.indices.len() / 3 - drawn,
                });
                for tri in draw.indices.chunks_exact(3) {
                    let [a, b, c] = [tri[0], tri[1], tri[2]].map(|i| {
                        volume
                            .positions
                            .get(i as usize)
                            .copied()
                            .unwrap_or([0.0; 4])
                    });
                    let Some(mut t) = VolTri::new(a, b, c, eye4, steps, method == Method::ZFail)
                    else {
                        continue;
                    };
                    if a[3] == 1.0 && b[3] == 1.0 && c[3] == 1.0 {
                        let key = tri_key(xyz(a), xyz(b), xyz(c));
                        t.coincident = by_key.get(&key).copied().unwrap_or(NONE);
                    }
                    let k = prepared.tris.len() as u32;
                    if let Some((x0, y0, x1, y1)) = tile_range(vp64, [a, b, c], width, height) {
                        for ty in y0..=y1 {
                            for tx in x0..=x1 {
                                if t.may_cover(&view, tx, ty) {
                                    prepared.bins[ty * tiles_x + tx].push(k);
                                }
                            }
                        }
                    }
                    prepared.tris.push(t);
                }
                let gpu_indices = draw.indices.to_vec();
                if method != Method::None && !draw.indices.is_empty() {
                    prepared.volumes.push(PreparedVolume {
                        buffers: volume,
                        method,
                        gpu_indices,
                    });
                }
            }
            if options.sabotage {
                sabotage(&mut prepared, light, &view, &primary);
            }
            lights.push(prepared);
        }
        let m = view_proj.as_dmat4();
        let near_row = m.row(2) - m.row(3);
        Ok(Self {
            width,
            height,
            view_proj,
            view,
            steps,
            near_row,
            eye: scene.eye,
            scene_positions,
            scene_indices,
            tri_object,
            tri_positions,
            casts,
            primary,
            casters: caster_bvh,
            caster_index,
            lights,
            tiles_x,
            tiles_y,
        })
    }
}

/// Removes from the first drawn volume's GPU indices the side quad whose
/// removal changes the most stencil counts (point lights: two triangles
/// per quad, directional lights: one), estimated on a coarse grid of
/// pixel centres: the crossings behind the visible surface for z-fail, in
/// front of it for z-pass.
fn sabotage(light: &mut PreparedLight, l: Light, view: &View, primary: &Bvh) {
    let per_quad = if l.is_point() { 6 } else { 3 };
    let Some(volume) = light.volumes.first_mut() else {
        return;
    };
    let sides = (volume.buffers.sides.end as usize).min(volume.gpu_indices.len());
    let eye4 = view.eye.extend(1.0).to_array();
    // Rays on a coarse grid, with the distance to their visible surface.
    let rays: Vec<(Vec3, f64)> = (0..48)
        .flat_map(|j| (0..64).map(move |i| (i, j)))
        .map(|(i, j)| {
            let d = view.ray(
                (i as f64 + 0.5) * view.width as f64 / 64.0,
                (j as f64 + 0.5) * view.height as f64 / 48.0,
            );
            let hit = primary.closest_hit_culled(view.eye, d, 0.0, f32::INFINITY, Cull::Back);
            (d, hit.map_or(f64::INFINITY, |h| f64::from(h.t)))
        })
        .collect();
    let zfail = volume.method == Method::ZFail;
    let crossings = |q: usize| -> usize {
        let idx = &volume.gpu_indices[q * per_quad..(q + 1) * per_quad];
        idx.chunks_exact(3)
            .filter_map(|t| {
                let p = |k: usize| {
                    volume
                        .buffers
                        .positions
                        .get(t[k] as usize)
                        .copied()
                        .unwrap_or([0.0; 4])
                };
                VolTri::new(p(0), p(1), p(2), eye4, view.ray_steps(), false)
            })
            .map(|tri| {
                // crossings the method counts: behind the surface for
                // z-fail, in front of it for z-pass
                rays.iter()
                    .filter(|&&(d, hit)| match tri.classify(d, eye4) {
                        (Crossing::Cross(_), lambda) => {
                            let t = if tri.infinite || lambda == 0.0 {
                                f64::INFINITY
                            } else {
                                -tri.nx / lambda
                            };
                            (t > hit) == zfail
                        }
                        _ => false,
                    })
                    .count()
            })
            .sum()
    };
    let Some(best) = (0..sides / per_quad).max_by_key(|&q| crossings(q)) else {
        return;
    };
    volume
        .gpu_indices
        .drain(best * per_quad..(best + 1) * per_quad);
}

/// The inclusive tile range a volume triangle's projection may touch (a
/// pixel of margin), or `None` when it is entirely outside the view.
fn tile_range(
    vp: DMat4,
    tri: [[f32; 4]; 3],
    width: usize,
    height: usize,
) -> Option<(usize, usize, usize, usize)> {
    let mut poly: Vec<DVec4> = tri
        .iter()
        .map(|p| vp * DVec4::from_array(p.map(f64::from)))
        .collect();
    // W + X ≥ 0, W − X ≥ 0, W + Y ≥ 0, W − Y ≥ 0 (together: W ≥ |X|, |Y|)
    let planes = [
        DVec4::new(1.0, 0.0, 0.0, 1.0),
        DVec4::new(-1.0, 0.0, 0.0, 1.0),
        DVec4::new(0.0, 1.0, 0.0, 1.0),
        DVec4::new(0.0, -1.0, 0.0, 1.0),
    ];
    for plane in planes {
        let mut out = Vec::with_capacity(poly.len() + 1);
        for i in 0..poly.len() {
            let (p, q) = (poly[i], poly[(i + 1) % poly.len()]);
            let (dp, dq) = (plane.dot(p), plane.dot(q));
            if dp >= 0.0 {
                out.push(p);
            }
            if (dp >= 0.0) != (dq >= 0.0) {
                let s = dp / (dp - dq);
                out.push(p + (q - p) * s);
            }
        }
        poly = out;
        if poly.is_empty() {
            return None;
        }
    }
    let (tiles_x, tiles_y) = (width.div_ceil(TILE), height.div_ceil(TILE));
    let (w, h) = (width as f64, height as f64);
    let mut lo = DVec3::splat(f64::INFINITY);
    let mut hi = DVec3::splat(f64::NEG_INFINITY);
    for p in &poly {
        // Through (or within rounding of) the eye: anywhere on screen.
        if p.w.is_nan() || p.w <= 1e-300 * (p.x.abs() + p.y.abs()).max(1.0) {
            return Some((0, 0, tiles_x - 1, tiles_y - 1));
        }
        let s = DVec3::new(
            (p.x / p.w + 1.0) * 0.5 * w,
            (1.0 - p.y / p.w) * 0.5 * h,
            0.0,
        );
        lo = lo.min(s);
        hi = hi.max(s);
    }
    let margin = 1.5;
    let tile = |v: f64, n: usize| ((v / TILE as f64).floor().max(0.0) as usize).min(n - 1);
    Some((
        tile(lo.x - margin, tiles_x),
        tile(lo.y - margin, tiles_y),
        tile(hi.x + margin, tiles_x),
        tile(hi.y + margin, tiles_y),
    ))
}

/// The camera as the ray caster sees it.
struct View {
    width: usize,
    height: usize,
    inv: DMat4,
    eye: Vec3,
}

impl View {
    /// The ray direction through pixel coordinates `(sx, sy)` (from the
    /// top left, in pixels): from the eye to the unprojected point on the
    /// near plane.
    fn ray(&self, sx: f64, sy: f64) -> Vec3 {
        self.ray64(sx, sy).as_vec3()
    }

    fn ray64(&self, sx: f64, sy: f64) -> DVec3 {
        let ndc_x = 2.0 * sx / self.width as f64 - 1.0;
        let ndc_y = 1.0 - 2.0 * sy / self.height as f64;
        let p = self.inv * DVec4::new(ndc_x, ndc_y, 1.0, 1.0);
        let near = p.truncate() / p.w;
        near - self.eye.as_dvec3()
    }

    /// How the ray direction changes per pixel right and per pixel down
    /// (it is affine in the pixel coordinates).
    fn ray_steps(&self) -> (DVec3, DVec3) {
        let o = self.ray64(0.0, 0.0);
        (self.ray64(1.0, 0.0) - o, self.ray64(0.0, 1.0) - o)
    }
}

// ---------------------------------------------------------------------------
// The CPU truth.

/// One light's truth per pixel.
struct LightTruth {
    expected: Vec<i32>,
    /// [`LIT`], [`SHADOWED`] or [`NO_SURFACE`].
    shadow: Vec<u8>,
    band: Vec<bool>,
}

/// Samples on a grid (pixel centres or corners): per sample the hit
/// object, and per sample and light the count and the flags.
struct Grid {
    cols: usize,
    lights: usize,
    object: Vec<u32>,
    count: Vec<i32>,
    flags: Vec<u8>,
}

const F_SHADOW: u8 = 1;
const F_SURFACE: u8 = 2;
const F_DEGENERATE: u8 = 4;

impl Grid {
    fn at(&self, x: usize, y: usize, l: usize) -> (u32, i32, u8) {
        let s = y * self.cols + x;
        let k = s * self.lights + l;
        (self.object[s], self.count[k], self.flags[k])
    }
}

impl Prepared {
    /// Ray parameter of the near plane (clip z = w) along `d`.
    fn t_near(&self, d: Vec3) -> f64 {
        let r = self.near_row;
        let e = self.eye.as_dvec3();
        let at_eye = r.truncate().dot(e) + r.w;
        let slope = r.truncate().dot(d.as_dvec3());
        if slope == 0.0 {
            0.0
        } else {
            (-at_eye / slope).max(0.0)
        }
    }

    /// Evaluates one sample at pixel coordinates `(sx, sy)`: the hit object
    /// and per light `(count, flags)`.
    fn sample(&self, sx: f64, sy: f64, unclipped: bool, out: &mut [(i32, u8)]) -> u32 {
        let d = self.view.ray(sx, sy);
        let eye4 = self.eye.extend(1.0).to_array();
        let t_near = self.t_near(d);
        let t_min = if unclipped { 0.0 } else { t_near as f32 };
        let hit = self
            .primary
            .closest_hit_culled(self.eye, d, t_min, f32::INFINITY, Cull::Back);
        let (dx, dy) = self.steps;
        let mut hit_grad = 0.0;
        let (object, hit_tri, hit_t, point) = match hit {
            Some(h) => {
                let [a, b, c] = self.tri_positions[h.triangle as usize];
                let (a64, b64, c64) = (a.as_dvec3(), b.as_dvec3(), c.as_dvec3());
                let n = (b64 - a64).cross(c64 - a64);
                let denom = n.dot(d.as_dvec3());
                let t = if denom != 0.0 {
                    n.dot(a64 - self.eye.as_dvec3()) / denom
                } else {
                    f64::from(h.t)
                };
                // t = n·(a − e) / n·d, so |∇t| = t |(n·dx, n·dy)| / |n·d|
                hit_grad = (t * n.dot(dx).hypot(n.dot(dy)) / denom).abs();
                let (u, v) = (f64::from(h.u), f64::from(h.v));
                let p = a64 + (b64 - a64) * u + (c64 - a64) * v;
                (
                    self.tri_object[h.triangle as usize],
                    h.triangle,
                    t,
                    Some(p.as_vec3()),
                )
            }
            None => (NONE, NONE, f64::INFINITY, None),
        };
        let tx = ((sx / TILE as f64) as usize).min(self.tiles_x - 1);
        let ty = ((sy / TILE as f64) as usize).min(self.tiles_y - 1);
        let tile = ty * self.tiles_x + tx;
        let key = |t: f64| if unclipped { t.max(t_near) } else { t };
        let hit_key = key(hit_t);
        for (light, slot) in self.lights.iter().zip(out.iter_mut()) {
            let mut count = 0i32;
            let mut flags = 0u8;
            for &k in &light.bins[tile] {
                let tri = &light.tris[k as usize];
                if tri.rim.contains(&true) && hit_t.is_finite() && tri.near_rim(d.as_dvec3()) {
                    // a tie only where the rim lies on the visible surface
                    let lambda = tri.forms[0].dot(d.as_dvec3());
                    let t = -tri.nx / lambda;
                    if (t - hit_t).abs() <= RIM_DEPTH * hit_t {
                        flags |= F_DEGENERATE;
                    }
                }
                let (crossing, lambda) = tri.classify(d, eye4);
                let s = match crossing {
                    Crossing::Miss => continue,
                    Crossing::Degenerate => {
                        flags |= F_DEGENERATE;
                        continue;
                    }
                    Crossing::Cross(s) => s,
                };
                let beyond = if hit_tri != NONE && tri.coincident == hit_tri {
                    true
                } else {
                    let t = if tri.infinite || lambda == 0.0 {
                        f64::INFINITY
                    } else {
                        -tri.nx / lambda
                    };
                    if !unclipped && t < t_near {
                        // clipped away by the near plane
                        continue;
                    }
                    if t.is_finite() && hit_t.is_finite() {
                        // a depth tie: the order of crossing and surface
                        // would flip within TIE_PIXELS of the centre
                        let grad = (t * tri.grads[0] / lambda).abs();
                        let slack = TIE_PIXELS * (grad + hit_grad) + TIE_RELATIVE * hit_t;
                        if (t - hit_t).abs() <= slack {
                            flags |= F_DEGENERATE;
                        }
                    }
                    key(t) >= hit_key
                };
                if tri.zfail {
                    if beyond {
                        count += s;
                    }
                } else if !beyond {
                    count -= s;
                }
            }
            if let Some(p) = point {
                flags |= F_SURFACE;
                if self.shadowed(p, hit_tri, object, light.light) {
                    flags |= F_SHADOW;
                }
            }
            *slot = (count, flags);
        }
        object
    }

    /// The shadow truth at `p` on scene triangle `tri` of `object`.
    fn shadowed(&self, p: Vec3, tri: u32, object: u32, light: Light) -> bool {
        let l = light.homogeneous();
        if self.casts.get(object as usize).copied().unwrap_or(false) {
            let [a, b, c] = self.tri_positions[tri as usize];
            if orient_light(a, b, c, l) < 0 {
                return true; // attached shadow
            }
        }
        let skip = self
            .caster_index
            .get(tri as usize)
            .copied()
            .filter(|&i| i != NONE);
        if light.is_point() {
            self.casters.any_hit(p, l.truncate() - p, 0.0, 1.0, skip)
        } else {
            self.casters
                .any_hit(p, l.truncate(), 0.0, f32::INFINITY, skip)
        }
    }

    /// Samples `rows × cols` points at `(x + offset, y + offset)`, the rows
    /// shared among threads.
    fn grid(&self, cols: usize, rows: usize, offset: f64, unclipped: bool) -> Grid {
        let nl = self.lights.len();
        let mut object = vec![NONE; cols * rows];
        let mut count = vec![0i32; cols * rows * nl];
        let mut flags = vec![0u8; cols * rows * nl];
        let threads = std::thread::available_parallelism()
            .map_or(1, |n| n.get())
            .clamp(1, 32);
        let rows_per = rows.div_ceil(threads).max(1);
        std::thread::scope(|scope| {
            let chunks = object
                .chunks_mut(rows_per * cols)
                .zip(count.chunks_mut((rows_per * cols * nl).max(1)))
                .zip(flags.chunks_mut((rows_per * cols * nl).max(1)))
                .enumerate();
            for (chunk, ((object, count), flags)) in chunks {
                scope.spawn(move || {
                    let mut slots = vec![(0i32, 0u8); nl];
                    for (i, obj) in object.iter_mut().enumerate() {
                        let y = chunk * rows_per + i / cols;
                        let x = i % cols;
                        *obj = self.sample(
                            x as f64 + offset,
                            y as f64 + offset,
                            unclipped,
                            &mut slots,
                        );
                        for (l, &(c, f)) in slots.iter().enumerate() {
                            if let (Some(cs), Some(fs)) =
                                (count.get_mut(i * nl + l), flags.get_mut(i * nl + l))
                            {
                                *cs = c;
                                *fs = f;
                            }
                        }
                    }
                });
            }
        });
        Grid {
            cols,
            lights: nl,
            object,
            count,
            flags,
        }
    }

    /// Per light: expected counts, shadow truth and the boundary band.
    fn truth(&self, unclipped: bool) -> Vec<LightTruth> {
        let (w, h) = (self.width, self.height);
        let centres = self.grid(w, h, 0.5, unclipped);
        let corners = self.grid(w + 1, h + 1, 0.0, unclipped);
        (0..self.lights.len())
            .map(|l| {
                let mut t = LightTruth {
                    expected: Vec::with_capacity(w * h),
                    shadow: Vec::with_capacity(w * h),
                    band: Vec::with_capacity(w * h),
                };
                for y in 0..h {
                    for x in 0..w {
                        let (obj, count, flags) = centres.at(x, y, l);
                        let surface = flags & F_SURFACE != 0;
                        t.expected.push(count);
                        t.shadow.push(match (surface, flags & F_SHADOW != 0) {
                            (false, _) => NO_SURFACE,
                            (true, true) => SHADOWED,
                            (true, false) => LIT,
                        });
                        let mut band = flags & F_DEGENERATE != 0;
                        for (cx, cy) in [(x, y), (x + 1, y), (x, y + 1), (x + 1, y + 1)] {
                            let (o, c, f) = corners.at(cx, cy, l);
                            band |= o != obj
                                || c != count
                                || f & F_DEGENERATE != 0
                                || (f & (F_SHADOW | F_SURFACE)) != (flags & (F_SHADOW | F_SURFACE));
                        }
                        t.band.push(band);
                    }
                }
                t
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn small(mut scene: Scene, w: u32, h: u32) -> Scene {
        scene.width = w;
        scene.height = h;
        scene
    }

    /// CPU only: the expected count (of the volumes as drawn) says
    /// "shadowed" exactly where the shadow truth does, outside the band.
    fn agreement(
        scene: &Scene,
        options: &ValidateOptions,
        unclipped: bool,
    ) -> (usize, usize, usize) {
        let p = Prepared::new(scene, options).unwrap();
        let truth = p.truth(unclipped);
        let mut bad = 0;
        let mut band = 0;
        let mut shadowed = 0;
        for t in &truth {
            for i in 0..t.expected.len() {
                band += usize::from(t.band[i]);
                shadowed += usize::from(t.shadow[i] == SHADOWED);
                if t.shadow[i] != NO_SURFACE
                    && !t.band[i]
                    && (t.expected[i] != 0) != (t.shadow[i] == SHADOWED)
                {
                    bad += 1;
                }
            }
        }
        (bad, band, shadowed)
    }

    #[test]
    fn cpu_counts_match_the_shadow_truth_on_the_default_scene() {
        let scene = small(default_scene(), 160, 120);
        for unclipped in [true, false] {
            let (bad, band, shadowed) = agreement(&scene, &ValidateOptions::DEFAULT, unclipped);
            assert_eq!(
                bad, 0,
                "unclipped {unclipped}: band {band}, shadowed {shadowed}"
            );
            assert!(shadowed > 0);
            assert!(band < 2 * 160 * 120 / 10, "band {band}");
        }
    }

    #[test]
    fn cpu_counts_catch_zpass_from_inside_a_volume() {
        let scene = small(default_scene(), 160, 120);
        let zpass = ValidateOptions::DEFAULT.with_method(Some(Method::ZPass));
        let (bad, _, _) = agreement(&scene, &zpass, true);
        assert!(bad > 0, "z-pass from inside the torus's shadow should fail");
        let zfail = ValidateOptions::DEFAULT.with_method(Some(Method::ZFail));
        assert_eq!(agreement(&scene, &zfail, true).0, 0);
    }

    #[test]
    fn tile_range_clips_behind_the_eye() {
        let scene = small(default_scene(), 64, 48);
        let vp = scene.view_proj().as_dmat4();
        let behind = scene.eye - (scene.target - scene.eye);
        let t = [behind.extend(1.0).to_array(); 3];
        let tri = [
            t[0],
            [t[1][0] + 0.1, t[1][1], t[1][2], 1.0],
            [t[2][0], t[2][1], t[2][2] + 0.1, 1.0],
        ];
        assert_eq!(tile_range(vp, tri, 64, 48), None);
        // one vertex behind the eye: clipped, reaching out to a screen edge
        let f = (scene.target - scene.eye).normalize();
        let side = f.cross(Vec3::Z).normalize();
        let ahead = scene.eye + f * 3.0;
        let tri = [
            (scene.eye - f + side * 0.01).extend(1.0).to_array(),
            (ahead - side * 0.2).extend(1.0).to_array(),
            (ahead + Vec3::Z * 0.2).extend(1.0).to_array(),
        ];
        let (x0, y0, x1, y1) = tile_range(vp, tri, 64, 48).expect("partly in view");
        assert!(
            x0 <= 2 && x1 >= 1 && y0 <= 1 && y1 >= 1,
            "{x0} {y0} {x1} {y1}"
        );
        assert!(
            x0 == 0 || x1 == 3 || y0 == 0 || y1 == 2,
            "{x0} {y0} {x1} {y1}"
        );
    }
}
