//! Where a caster is drawn: its model matrix ([`Placement`]), and the
//! `f64` origin a large world is drawn relative to ([`RenderOrigin`]).
//!
//! Casters are built once, in model space; an engine draws each object as
//! `clip = view_proj * (model * p)` (the crate's `CLIP_WGSL`). Facing is
//! decided in model space against the light brought there in `f64`
//! ([`Placement::light_in_model`]), so a rigid motion costs no refit and
//! every face still gets one facing value: the volume, built in model
//! space, is closed, and the same affine map that places the caster places
//! its volume (lines go to lines, so the shadow of the placed caster is the
//! placed shadow). A mirroring model matrix (negative determinant) turns
//! every triangle's winding over, so its volume counts with its faces
//! swapped ([`Placement::mirrored`]).
//!
//! Far from the origin `f32` runs out: at `1e7` its spacing is 1. The
//! engine's remedy is camera-relative rendering (Ogre's
//! `setCameraRelativeRendering`, Unreal's large world coordinates): an
//! `f64` origin near the eye is subtracted in `f64` before anything becomes
//! `f32` — from every model matrix, the lights and the view.
//! [`RenderOrigin`] is that origin, snapped to `f32` so that subtracting it
//! from `f32` positions of the same magnitude is exact.

use glam::{DMat4, DVec3, DVec4, Mat4, Vec3};

use crate::light::{Light, LightError};

/// Why a model matrix or an origin is not usable.
///
/// ```
/// use glam::DMat4;
/// use shadow_volume::{Placement, PlacementError};
/// assert_eq!(Placement::new(DMat4::ZERO).unwrap_err(), PlacementError::NotAffine);
/// ```
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum PlacementError {
    /// An entry is NaN or infinite, or becomes so in `f32`.
    #[error("the model matrix or origin has a non-finite entry (also after rounding to f32)")]
    NonFinite,
    /// The last row is not `(0, 0, 0, 1)`: a projective matrix does not
    /// place a caster (its volume would need a new extrusion).
    #[error("the model matrix is not affine: its last row must be (0, 0, 0, 1)")]
    NotAffine,
    /// The linear part has no inverse (a caster flattened to a plane, a
    /// line or a point): no light can be brought into its model space.
    #[error(
        "the model matrix is singular (determinant {0:e}); a flattened caster casts no volume"
    )]
    Singular(f64),
}

/// A caster's model matrix: model space → the frame the camera and the
/// lights are given in (the world, or the world relative to a
/// [`RenderOrigin`]). Affine and invertible; kept in `f64` with its
/// inverse.
///
/// ```
/// use glam::{DMat4, DQuat, DVec3, Vec3};
/// use shadow_volume::{Light, Placement};
/// let model = DMat4::from_rotation_translation(DQuat::from_rotation_z(1.0), DVec3::new(5.0, 0.0, 0.0));
/// let placed = Placement::new(model)?;
/// // a light at the caster's own origin, seen from its model space
/// let light = placed.light_in_model(Light::point(Vec3::new(5.0, 0.0, 2.0))?)?;
/// assert!(light.homogeneous().truncate().abs_diff_eq(Vec3::new(0.0, 0.0, 2.0), 1e-6));
/// assert!(!placed.mirrored());
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Placement {
    model: DMat4,
    inverse: DMat4,
    draw: Mat4,
    mirrored: bool,
}

impl Placement {
    /// The identity: model space is the camera's frame.
    pub const IDENTITY: Self = Self {
        model: DMat4::IDENTITY,
        inverse: DMat4::IDENTITY,
        draw: Mat4::IDENTITY,
        mirrored: false,
    };

    /// Checks `model` (finite in `f64` and `f32`, affine, invertible).
    ///
    /// # Errors
    ///
    /// [`PlacementError::NonFinite`], [`PlacementError::NotAffine`],
    /// [`PlacementError::Singular`] (a determinant that is zero or whose
    /// inverse is not finite).
    ///
    /// See [`Placement`] for an example.
    pub fn new(model: DMat4) -> Result<Self, PlacementError> {
        let draw = model.as_mat4();
        if !model.is_finite() || !draw.is_finite() {
            return Err(PlacementError::NonFinite);
        }
        if model.row(3) != DVec4::W {
            return Err(PlacementError::NotAffine);
        }
        let det = model.determinant();
        let inverse = model.inverse();
        if det == 0.0 || !inverse.is_finite() {
            return Err(PlacementError::Singular(det));
        }
        Ok(Self {
            model,
            inverse,
            draw,
            mirrored: det < 0.0,
        })
    }

    /// The model matrix, as given.
    #[must_use]
    pub fn model(&self) -> DMat4 {
        self.model
    }

    /// The model matrix in `f32`, as the GPU draws with it: pass exactly
    /// this to the scene's depth pass too, so that light caps get the
    /// scene's depths bit for bit.
    #[must_use]
    pub fn draw_matrix(&self) -> Mat4 {
        self.draw
    }

    /// Whether the matrix mirrors (negative determinant): the volume's
    /// triangles are then drawn with their faces swapped.
    #[must_use]
    pub fn mirrored(&self) -> bool {
        self.mirrored
    }

    /// A model-space point in the frame the matrix maps to, in `f64`,
    /// rounded once to `f32`: where the ground truth puts it (the GPU's
    /// `f32` product differs by rounding, inside the boundary band).
    #[must_use]
    pub fn place_point(&self, p: Vec3) -> Vec3 {
        self.model.transform_point3(p.as_dvec3()).as_vec3()
    }

    /// The box around a model-space box `(lo, hi)` placed: its eight
    /// corners placed in `f64`, bounded, rounded outward (a relative 1e-6),
    /// so nothing of the placed caster lies outside it. The box itself for
    /// the identity.
    ///
    /// ```
    /// use glam::{DMat4, Vec3};
    /// use shadow_volume::Placement;
    /// let turned = Placement::new(DMat4::from_rotation_z(std::f64::consts::FRAC_PI_4))?;
    /// let (lo, hi) = turned.place_box((Vec3::splat(-1.0), Vec3::splat(1.0)));
    /// assert!(hi.x > 1.414 && lo.x < -1.414);
    /// # Ok::<(), shadow_volume::PlacementError>(())
    /// ```
    #[must_use]
    pub fn place_box(&self, (lo, hi): (Vec3, Vec3)) -> (Vec3, Vec3) {
        if self.model == DMat4::IDENTITY {
            return (lo, hi);
        }
        let (mut a, mut b) = (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY));
        for i in 0..8 {
            let c = Vec3::new(
                if i & 1 != 0 { hi.x } else { lo.x },
                if i & 2 != 0 { hi.y } else { lo.y },
                if i & 4 != 0 { hi.z } else { lo.z },
            );
            let p = self.model.transform_point3(c.as_dvec3());
            (a, b) = (a.min(p), b.max(p));
        }
        let grow = 1e-6 * a.abs().max(b.abs()).max_element();
        ((a - grow).as_vec3(), (b + grow).as_vec3())
    }

    /// A model-space homogeneous position in the frame the matrix maps to:
    /// `w = 1` a point ([`Placement::place_point`]), `w = 0` a direction
    /// (the linear part alone), in `f64`, rounded once.
    #[must_use]
    pub fn place_homogeneous(&self, p: [f32; 4]) -> [f32; 4] {
        let [x, y, z, w] = p;
        let v = DVec3::new(f64::from(x), f64::from(y), f64::from(z));
        let placed = if w == 0.0 {
            self.model.transform_vector3(v)
        } else {
            self.model.transform_point3(v / f64::from(w))
        };
        let q = placed.as_vec3();
        [q.x, q.y, q.z, if w == 0.0 { 0.0 } else { 1.0 }]
    }

    /// `light` (given in the frame the matrix maps to) in model space, in
    /// `f64`, then rounded once to the light's `f32`: the light a caster's
    /// facing is decided against.
    ///
    /// # Errors
    ///
    /// What [`Light::from_homogeneous`] says of the model-space light (a
    /// point light that leaves `f32`'s range there).
    ///
    /// See [`Placement`] for an example.
    pub fn light_in_model(&self, light: Light) -> Result<Light, LightError> {
        if self.model == DMat4::IDENTITY {
            return Ok(light);
        }
        let l = self.inverse * light.homogeneous().as_dvec4();
        // affine: w stays 0 or 1 up to rounding; keep it exact
        let w = light.homogeneous().w;
        let v = if w == 0.0 {
            l.truncate().extend(0.0)
        } else {
            l.truncate().extend(1.0)
        };
        Light::from_homogeneous(v.as_vec4())
    }
}

impl Default for Placement {
    fn default() -> Self {
        Self::IDENTITY
    }
}

/// An origin subtracted in `f64` before anything becomes `f32` on the GPU:
/// camera-relative rendering for worlds far from the origin. Use one per
/// frame (the eye, or any point near it the engine picks), and give it to
/// every model matrix ([`RenderOrigin::place`]), light
/// ([`RenderOrigin::light`]) and the view ([`RenderOrigin::view_proj`]).
///
/// The origin is snapped to `f32`: subtracting it from an `f32` position
/// within a factor of two of it in every coordinate is then exact
/// (Sterbenz), so a mesh loaded in `f32` near the origin keeps every bit of
/// its geometry.
///
/// ```
/// use glam::{DMat4, DVec3, Mat4, Vec3};
/// use shadow_volume::RenderOrigin;
/// let eye = DVec3::new(1e7, -2e7, 30.0);
/// let origin = RenderOrigin::new(eye)?;
/// // a caster 1e7 from the world's origin, a few units from the eye
/// let placed = origin.place(DMat4::from_translation(DVec3::new(1e7 + 3.0, -2e7, 0.0)))?;
/// assert_eq!(placed.draw_matrix(), Mat4::from_translation(Vec3::new(3.0, 0.0, -30.0)));
/// # Ok::<(), shadow_volume::PlacementError>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RenderOrigin {
    origin: DVec3,
}

impl RenderOrigin {
    /// The origin at `at`, snapped to the nearest `f32` in each coordinate.
    ///
    /// # Errors
    ///
    /// [`PlacementError::NonFinite`] when a coordinate is not finite in
    /// `f32`.
    ///
    /// See [`RenderOrigin`] for an example.
    pub fn new(at: DVec3) -> Result<Self, PlacementError> {
        let snapped = at.as_vec3();
        if !snapped.is_finite() {
            return Err(PlacementError::NonFinite);
        }
        Ok(Self {
            origin: snapped.as_dvec3(),
        })
    }

    /// The origin for a view from `eye` of a scene about `distance` away:
    /// the eye rounded to a multiple of `P`, the power of two at or above
    /// `64 · distance`, then to `f32`. Near the world's origin (every
    /// coordinate of the eye under `P / 2`) that is the world's origin
    /// itself and nothing moves, so a scene there keeps every bit; far from
    /// it, every `f32` position within `P / 2` of the eye is an exact
    /// difference of two multiples of its own spacing, so the relative
    /// scene keeps every bit too, within `P` of the origin.
    ///
    /// ```
    /// use glam::DVec3;
    /// use shadow_volume::RenderOrigin;
    /// let near = RenderOrigin::near_eye(DVec3::new(0.5, -7.5, 4.5), 9.0)?;
    /// assert_eq!(near, RenderOrigin::WORLD);
    /// let far = RenderOrigin::near_eye(DVec3::new(1e7 + 0.5, -2e7, 1e7), 9.0)?;
    /// // multiples of 1024, the power of two at or above 64 · 9
    /// assert_eq!(far.origin(), DVec3::new(10_000_384.0, -19_999_744.0, 10_000_384.0));
    /// # Ok::<(), shadow_volume::PlacementError>(())
    /// ```
    ///
    /// # Errors
    ///
    /// [`PlacementError::NonFinite`] for a non-finite eye; a distance that
    /// is not finite and positive takes the eye itself.
    pub fn near_eye(eye: DVec3, distance: f64) -> Result<Self, PlacementError> {
        if !eye.is_finite() {
            return Err(PlacementError::NonFinite);
        }
        if !(distance.is_finite() && distance > 0.0) {
            return Self::new(eye);
        }
        let grid = (64.0 * distance).log2().ceil().exp2();
        Self::new((eye / grid).round() * grid)
    }

    /// The world's origin itself (nothing subtracted).
    pub const WORLD: Self = Self {
        origin: DVec3::ZERO,
    };

    /// The origin, in world coordinates.
    #[must_use]
    pub fn origin(&self) -> DVec3 {
        self.origin
    }

    /// A caster's placement relative to this origin:
    /// `translation(−origin) · model`, in `f64`.
    ///
    /// # Errors
    ///
    /// As [`Placement::new`].
    ///
    /// See [`RenderOrigin`] for an example.
    pub fn place(&self, model: DMat4) -> Result<Placement, PlacementError> {
        Placement::new(DMat4::from_translation(-self.origin) * model)
    }

    /// `projection × view × translation(origin)` in `f64`, then `f32`: the
    /// view matrix of the relative frame, for the volumes and the scene
    /// alike.
    #[must_use]
    pub fn view_proj(&self, projection: DMat4, view: DMat4) -> Mat4 {
        (projection * view * DMat4::from_translation(self.origin)).as_mat4()
    }

    /// A world point relative to the origin, in `f64`.
    #[must_use]
    pub fn point(&self, world: DVec3) -> DVec3 {
        world - self.origin
    }

    /// `f32` world positions relative to the origin (each rounded once:
    /// exact within a factor of two of the origin).
    #[must_use]
    pub fn positions(&self, world: &[Vec3]) -> Vec<Vec3> {
        world
            .iter()
            .map(|p| (p.as_dvec3() - self.origin).as_vec3())
            .collect()
    }

    /// A world light relative to the origin: a point light moved, a
    /// directional one unchanged. A spot light keeps its cone with
    /// `.with_cone_of(&spot)` ([`Light::with_cone_of`]).
    ///
    /// # Errors
    ///
    /// As [`Light::from_homogeneous`].
    pub fn light(&self, world: DVec4) -> Result<Light, LightError> {
        if world.w.is_nan() || world.w <= 0.0 {
            // a direction, or what `from_homogeneous` refuses
            return Light::from_homogeneous(world.as_vec4());
        }
        Light::from_homogeneous(
            (world.truncate() / world.w - self.origin)
                .extend(1.0)
                .as_vec4(),
        )
    }
}

impl Default for RenderOrigin {
    fn default() -> Self {
        Self::WORLD
    }
}
