//! Many lights at once (feature `parallel`): one [`VolumeBuilder`] per
//! worker ([`build_lights`]), or kept with its buffers between frames
//! ([`LightBatch`]). With at least as many lights as threads, each light's
//! caps stay on its worker. Every light's volume is bit for bit what
//! [`VolumeBuilder::build_buffers`] returns for it alone.

use rayon::prelude::*;

use crate::light::Light;
use crate::volume::per_light::builder::{ShadowVolume, VolumeBuilder, VolumeOptions, VolumeStats};
use crate::volume::per_light::sink::{VolumeBuffers, VolumeError};
use crate::volume::per_mesh::caster::Caster;

/// Builds the volume of `caster` for every light, one
/// [`VolumeBuilder`] per worker; the result for each light is what
/// [`VolumeBuilder::build_buffers`] returns for it, in the order of
/// `lights`.
///
/// ```
/// use glam::Vec3;
/// use shadow_volume::{mesh::shapes, Caster, Light, VolumeBuilder, VolumeOptions};
/// use shadow_volume::volume::build_lights;
/// let caster = Caster::new(&shapes::torus(Vec3::ZERO, 2.0, 0.5, 32, 16));
/// let lights: Vec<Light> = (0..4).map(|i| Light::point(Vec3::new(i as f32, 2.0, 6.0)).unwrap()).collect();
/// let volumes = build_lights(&caster, &lights, &VolumeOptions::DEFAULT);
/// let one = VolumeBuilder::new().build_buffers(&caster, lights[2], &VolumeOptions::DEFAULT)?;
/// assert_eq!(volumes[2].as_ref().unwrap(), &one);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[must_use]
pub fn build_lights(
    caster: &Caster,
    lights: &[Light],
    options: &VolumeOptions,
) -> Vec<Result<ShadowVolume, VolumeError>> {
    let one_core_caps = one_light_per_core(lights);
    lights
        .par_iter()
        .map_init(
            || {
                let mut b = VolumeBuilder::new();
                b.set_one_core_caps(one_core_caps);
                b
            },
            |b, &light| b.build_buffers(caster, light, options),
        )
        .collect()
}

/// Many lights per frame on all cores with no volume memory allocated once
/// the buffers have grown (only the short vector of per-light results is
/// new each frame): one [`VolumeBuilder`] and one [`VolumeBuffers`]
/// per light slot, kept between frames (an engine's per-frame path;
/// [`build_lights`] returns fresh owned volumes instead). Slot `i` holds
/// exactly what [`VolumeBuilder::build`] writes for `lights[i]`.
///
/// ```
/// use glam::Vec3;
/// use shadow_volume::{mesh::shapes, Caster, Light, VolumeBuilder, VolumeOptions};
/// use shadow_volume::volume::{LightBatch, VolumeBuffers};
/// let caster = Caster::new(&shapes::torus(Vec3::ZERO, 2.0, 0.5, 32, 16));
/// let lights: Vec<Light> = (0..4).map(|i| Light::point(Vec3::new(i as f32, 2.0, 6.0)).unwrap()).collect();
/// let mut batch = LightBatch::default();
/// for _frame in 0..2 {
///     let stats = batch.build(&caster, &lights, &VolumeOptions::DEFAULT);
///     assert!(stats.iter().all(|s| s.is_ok()));
/// }
/// let mut one = VolumeBuffers::default();
/// VolumeBuilder::new().build(&caster, lights[2], &VolumeOptions::DEFAULT, &mut one)?;
/// assert_eq!(batch.buffers(2), Some(&one));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, Default)]
pub struct LightBatch {
    slots: Vec<(VolumeBuilder, VolumeBuffers)>,
}

impl LightBatch {
    /// Builds the volume of `caster` for every light into slot `i` for
    /// `lights[i]` (slots added as needed, the rest kept), one slot per
    /// task on all cores; returns each light's stats or error (a failed
    /// light leaves its slot empty, the others are unaffected).
    pub fn build(
        &mut self,
        caster: &Caster,
        lights: &[Light],
        options: &VolumeOptions,
    ) -> Vec<Result<VolumeStats, VolumeError>> {
        if self.slots.len() < lights.len() {
            self.slots.resize_with(lights.len(), Default::default);
        }
        let one_core_caps = one_light_per_core(lights);
        for (builder, _) in &mut self.slots {
            builder.set_one_core_caps(one_core_caps);
        }
        self.slots[..lights.len()]
            .par_iter_mut()
            .zip(lights.par_iter())
            .map(|((builder, out), &light)| builder.build(caster, light, options, out))
            .collect()
    }

    /// The buffers of slot `i` (the last volume built there), if any.
    #[must_use]
    pub fn buffers(&self, i: usize) -> Option<&VolumeBuffers> {
        self.slots.get(i).map(|(_, out)| out)
    }
}

/// Whether `lights` are enough to keep every core of the pool busy one
/// light each: then each light's caps are written on its own core (more
/// passes over the faces would only add work).
fn one_light_per_core(lights: &[Light]) -> bool {
    lights.len() >= rayon::current_num_threads()
}
