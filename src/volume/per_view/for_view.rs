//! One caster's volume for one view: the method chosen (or forced), then
//! only the parts that method draws.

use crate::light::Light;
use crate::vocabulary::{Caps, Method, Scheme};
use crate::volume::per_light::builder::{VolumeBuilder, VolumeOptions, VolumeStats};
use crate::volume::per_light::caps::cap_winding;
use crate::volume::per_light::sink::{CountingSink, VolumeError, VolumeSink};
use crate::volume::per_mesh::caster::Caster;
use crate::volume::per_view::camera::Camera;
use crate::volume::per_view::method::choose_for_caster;

/// The outcome of [`build_for_view`].
///
/// See [`build_for_view`] for an example.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ViewVolume {
    /// The method used.
    pub method: Method,
    /// What was emitted (`None` for [`Method::None`]).
    pub stats: Option<VolumeStats>,
    /// Triangles a full z-fail volume would have had beyond those emitted.
    pub triangles_saved: usize,
}

/// Chooses the method for `camera` (or takes `forced`) and builds only what
/// it needs into `sink`: nothing, sides, or sides and caps. The triangles
/// saved are counted against a full z-fail volume (for `none`, by a
/// counting pass, so that report costs a facing pass).
///
/// ```
/// use glam::Vec3;
/// use shadow_volume::{mesh::shapes, Caster, Light, VolumeBuilder, VolumeOptions};
/// use shadow_volume::{Method, volume::{build_for_view, Camera}};
/// use shadow_volume::volume::VolumeBuffers;
/// let caster = Caster::new(&shapes::cube(Vec3::splat(-1.0), Vec3::ONE));
/// let cam = Camera::look_at(Vec3::new(0.0, -10.0, 1.0), Vec3::ZERO, Vec3::Z, 1.0, 1.0, 0.1)?;
/// let light = Light::point(Vec3::new(0.5, 0.5, 10.0))?;
/// let mut out = VolumeBuffers::default();
/// let v = build_for_view(&mut VolumeBuilder::new(), &caster, light, &cam, None, None, &VolumeOptions::DEFAULT, &mut out)?;
/// assert_eq!(v.method, Method::ZPass);
/// assert_eq!(v.triangles_saved, 4); // light cap 2 + dark cap 2
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[allow(clippy::too_many_arguments)]
pub fn build_for_view<S: VolumeSink>(
    builder: &mut VolumeBuilder,
    caster: &Caster,
    light: Light,
    camera: &Camera,
    range: Option<f32>,
    forced: Option<Method>,
    options: &VolumeOptions,
    sink: &mut S,
) -> Result<ViewVolume, VolumeError> {
    let method =
        forced.unwrap_or_else(|| choose_for_caster(caster, options.scheme, light, camera, range));
    let caps = options.with_caps(method.caps());
    match method {
        Method::None => {
            let mut count = CountingSink::default();
            let full = builder.build(caster, light, &options.with_caps(Caps::Both), &mut count)?;
            Ok(ViewVolume {
                method,
                stats: None,
                triangles_saved: full.triangles,
            })
        }
        Method::ZPass | Method::ZFail => {
            let stats = builder.build(caster, light, &caps, sink)?;
            let triangles_saved = if caps.caps == Caps::Both {
                0
            } else {
                let robust = stats.scheme == Scheme::Robust;
                let cap_faces = builder
                    .facing()
                    .iter()
                    .filter(|&&s| cap_winding(s, robust).is_some())
                    .count();
                cap_faces * if light.is_point() { 2 } else { 1 }
            };
            Ok(ViewVolume {
                method,
                stats: Some(stats),
                triangles_saved,
            })
        }
    }
}
