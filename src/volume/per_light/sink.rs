//! Where a volume goes: the sink trait the builder writes into, the
//! GPU-ready buffers, and the errors a build can end with.
//!
//! The output sink follows lyon's `GeometryBuilder` (nical/lyon): the
//! builder calls [`VolumeSink::add_vertex`] and [`VolumeSink::add_triangle`]
//! so an engine can write straight into its own vertex type;
//! [`VolumeBuffers`] covers the common case (GPU-ready `[f32; 4]` positions
//! and `u32` indices with per-part ranges), [`CountingSink`] counts without
//! storing, and [`InvertWinding`] flips every triangle.
//!
//! A sink receives vertices (`[f32; 4]`, `w = 0` at infinity) and
//! triangles tagged with their [`Part`], in the order sides, light cap,
//! dark cap (Doom 3's layout).

use std::ops::Range;

use crate::mesh::NO_INDEX;

/// Which part of the volume a triangle belongs to.
///
/// ```
/// use shadow_volume::volume::{CountingSink, Part, VolumeSink};
/// let mut c = CountingSink::default();
/// c.add_triangle(Part::DarkCap, 0, 1, 2);
/// assert_eq!(c.triangles[Part::DarkCap as usize], 1);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Part {
    /// Extruded silhouette edges.
    Sides,
    /// The faces at the caster (front cap).
    LightCap,
    /// The faces projected to infinity (back cap).
    DarkCap,
}

/// Receives the volume's vertices and triangles.
///
/// Triangles arrive grouped by part in the order sides, light cap, dark
/// cap; vertex ids are whatever [`VolumeSink::add_vertex`] returned.
///
/// ```
/// use shadow_volume::volume::{Part, VolumeSink};
/// /// Keeps only the z-pass part.
/// #[derive(Default)]
/// struct SidesOnly { vertices: Vec<[f32; 4]>, indices: Vec<u32> }
/// impl VolumeSink for SidesOnly {
///     fn add_vertex(&mut self, p: [f32; 4]) -> u32 {
///         self.vertices.push(p);
///         self.vertices.len() as u32 - 1
///     }
///     fn add_triangle(&mut self, part: Part, a: u32, b: u32, c: u32) {
///         if part == Part::Sides { self.indices.extend_from_slice(&[a, b, c]); }
///     }
/// }
/// ```
pub trait VolumeSink {
    /// Called once before anything else with upper bounds on the vertex
    /// and triangle counts.
    fn begin(&mut self, max_vertices: usize, max_triangles: usize) {
        let _ = (max_vertices, max_triangles);
    }
    /// Adds a homogeneous vertex and returns its id.
    fn add_vertex(&mut self, position: [f32; 4]) -> u32;
    /// Adds a counter-clockwise (outward) triangle.
    fn add_triangle(&mut self, part: Part, a: u32, b: u32, c: u32);
    /// Called at most once per build, inside the light cap: the light-cap
    /// triangles that follow (until the dark cap) are faces *behind* the
    /// light entered reversed — the robust scheme's flipped faces, emitted
    /// as `(a, c, b)` for the face `(a, b, c)`. Those before it keep their
    /// face's vertex order.
    ///
    /// A renderer whose light caps must get depths bit-identical to the
    /// scene's (z-fail counts a cap on its own caster as behind the
    /// surface) draws the reversed ones in the face's order `(a, b, c)`
    /// with the opposite front face instead: rasterisers need not give a
    /// triangle the same depths when its vertices come in another order
    /// (llvmpipe does not). [`VolumeBuffers`] records the range.
    fn begin_reversed_light_cap(&mut self) {}
    /// Called after the last triangle.
    fn end(&mut self) {}
    /// Called instead of `end` when the build fails; discard the output.
    fn abort(&mut self) {}
    /// The sink's own [`VolumeBuffers`], where it is one (default `None`):
    /// the builder may then write the caps straight into its vectors, each
    /// triangle at its final place — with the `parallel` feature it does
    /// so on all cores for meshes of at least
    /// `volume::PARALLEL_FACES` faces, when the rayon pool it
    /// runs in has more than one thread — and the output is the
    /// same as through [`VolumeSink::add_triangle`], bit for bit. A
    /// wrapper that changes what it receives (as [`InvertWinding`] does)
    /// keeps the default.
    ///
    /// ```
    /// use shadow_volume::volume::{CountingSink, VolumeBuffers, VolumeSink};
    /// assert!(VolumeBuffers::default().buffers_mut().is_some());
    /// assert!(CountingSink::default().buffers_mut().is_none());
    /// ```
    fn buffers_mut(&mut self) -> Option<&mut VolumeBuffers> {
        None
    }
}

/// GPU-ready volume buffers: `[f32; 4]` positions (`bytemuck::Pod`), `u32`
/// indices, and index ranges per part (in indices, not triangles), final
/// once [`VolumeSink::end`] has run (the builder calls it).
///
/// ```
/// use glam::Vec3;
/// use shadow_volume::{mesh::shapes, Caster, Light, VolumeBuilder, VolumeOptions};
/// let caster = Caster::new(&shapes::cube(Vec3::ZERO, Vec3::ONE));
/// let v = VolumeBuilder::new()
///     .build_buffers(&caster, Light::point(Vec3::new(0.5, 0.5, 3.0))?, &VolumeOptions::DEFAULT)?;
/// let bytes: &[u8] = bytemuck::cast_slice(&v.positions);
/// assert_eq!(bytes.len(), v.positions.len() * 16);
/// assert_eq!(v.sides.end, v.light_cap.start);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, Default, PartialEq)]
pub struct VolumeBuffers {
    /// Homogeneous positions; `w = 0` at infinity.
    pub positions: Vec<[f32; 4]>,
    /// Triangle list, counter-clockwise outward.
    pub indices: Vec<u32>,
    /// Index range of the side quads.
    pub sides: Range<u32>,
    /// Index range of the light cap.
    pub light_cap: Range<u32>,
    /// The end of [`VolumeBuffers::light_cap`] that holds faces behind the
    /// light entered reversed (robust scheme; see
    /// [`VolumeSink::begin_reversed_light_cap`]); empty, at the light
    /// cap's end, when there are none.
    pub reversed_light_cap: Range<u32>,
    /// Index range of the dark cap.
    pub dark_cap: Range<u32>,
}

impl VolumeBuffers {
    /// Clears the buffers, keeping their memory.
    ///
    /// ```
    /// # use shadow_volume::volume::VolumeBuffers;
    /// let mut b = VolumeBuffers::default();
    /// b.clear();
    /// assert!(b.indices.is_empty());
    /// ```
    pub fn clear(&mut self) {
        self.positions.clear();
        self.indices.clear();
        self.sides = 0..0;
        self.light_cap = 0..0;
        self.reversed_light_cap = 0..0;
        self.dark_cap = 0..0;
    }

    /// Marks index `at` as where the reversed light-cap triangles start;
    /// [`VolumeSink::end`] closes the range.
    pub(crate) fn mark_reversed_light_cap(&mut self, at: usize) {
        self.reversed_light_cap = at as u32..NO_INDEX;
    }

    /// The triangles as index triples.
    ///
    /// ```
    /// # use shadow_volume::volume::VolumeBuffers;
    /// assert!(VolumeBuffers::default().triangles().is_empty());
    /// ```
    #[must_use]
    pub fn triangles(&self) -> Vec<[u32; 3]> {
        self.indices
            .chunks_exact(3)
            .map(|c| [c[0], c[1], c[2]])
            .collect()
    }
}

impl VolumeSink for VolumeBuffers {
    fn begin(&mut self, max_vertices: usize, max_triangles: usize) {
        self.clear();
        self.positions.reserve(max_vertices.min(1 << 24));
        self.indices.reserve((3 * max_triangles).min(1 << 26));
    }
    #[inline]
    fn add_vertex(&mut self, position: [f32; 4]) -> u32 {
        self.positions.push(position);
        self.positions.len() as u32 - 1
    }
    #[inline]
    fn add_triangle(&mut self, part: Part, a: u32, b: u32, c: u32) {
        self.indices.extend_from_slice(&[a, b, c]);
        // Parts arrive in order: record where each one ends so far.
        let end = self.indices.len() as u32;
        match part {
            Part::Sides => self.sides.end = end,
            Part::LightCap => self.light_cap.end = end,
            Part::DarkCap => self.dark_cap.end = end,
        }
    }
    fn begin_reversed_light_cap(&mut self) {
        self.mark_reversed_light_cap(self.indices.len());
    }
    fn end(&mut self) {
        let sides = self.sides.end;
        let light = self.light_cap.end.max(sides);
        let dark = self.dark_cap.end.max(light);
        let reversed = if self.reversed_light_cap.end == NO_INDEX {
            self.reversed_light_cap.start.clamp(sides, light)
        } else {
            light
        };
        self.sides = 0..sides;
        self.light_cap = sides..light;
        self.reversed_light_cap = reversed..light;
        self.dark_cap = light..dark;
    }
    fn abort(&mut self) {
        self.clear();
    }
    fn buffers_mut(&mut self) -> Option<&mut VolumeBuffers> {
        Some(self)
    }
}

/// A sink that only counts.
///
/// ```
/// use glam::Vec3;
/// use shadow_volume::{mesh::shapes, Caster, Light, VolumeBuilder, VolumeOptions};
/// use shadow_volume::volume::CountingSink;
/// let caster = Caster::new(&shapes::cube(Vec3::ZERO, Vec3::ONE));
/// let mut count = CountingSink::default();
/// VolumeBuilder::new().build(&caster, Light::directional(Vec3::Z)?, &VolumeOptions::DEFAULT, &mut count)?;
/// assert_eq!(count.triangles, [4, 2, 0]); // 4 side triangles, 2 light-cap triangles
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct CountingSink {
    /// Vertices added.
    pub vertices: usize,
    /// Triangles per part: sides, light cap, dark cap.
    pub triangles: [usize; 3],
}

impl VolumeSink for CountingSink {
    fn add_vertex(&mut self, _: [f32; 4]) -> u32 {
        self.vertices += 1;
        self.vertices as u32 - 1
    }
    fn add_triangle(&mut self, part: Part, _: u32, _: u32, _: u32) {
        self.triangles[part as usize] += 1;
    }
}

/// Wraps a sink and reverses every triangle's winding (for engines whose
/// front faces are clockwise).
///
/// ```
/// use shadow_volume::volume::{InvertWinding, Part, VolumeBuffers, VolumeSink};
/// let mut inner = VolumeBuffers::default();
/// InvertWinding(&mut inner).add_triangle(Part::Sides, 0, 1, 2);
/// assert_eq!(inner.indices, vec![0, 2, 1]);
/// ```
#[derive(Debug)]
pub struct InvertWinding<'a, S: VolumeSink>(pub &'a mut S);

impl<S: VolumeSink> VolumeSink for InvertWinding<'_, S> {
    fn begin(&mut self, v: usize, t: usize) {
        self.0.begin(v, t);
    }
    fn add_vertex(&mut self, position: [f32; 4]) -> u32 {
        self.0.add_vertex(position)
    }
    fn add_triangle(&mut self, part: Part, a: u32, b: u32, c: u32) {
        self.0.add_triangle(part, a, c, b);
    }
    fn begin_reversed_light_cap(&mut self) {
        self.0.begin_reversed_light_cap();
    }
    fn end(&mut self) {
        self.0.end();
    }
    fn abort(&mut self) {
        self.0.abort();
    }
}

/// Why a volume cannot be built for this light.
///
/// See [`VolumeBuilder::build`](crate::VolumeBuilder::build) for an example.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum VolumeError {
    /// A point light sits exactly on a vertex the volume uses: the
    /// direction away from the light is undefined there. With `Exact`
    /// facing this cannot happen (every face through the light is in its
    /// plane and contributes nothing); `Fast` and `F64` rounding can cause
    /// it.
    #[error("the point light coincides with welded vertex {vertex}")]
    LightAtVertex {
        /// Welded vertex id.
        vertex: u32,
    },
    /// `v − l` overflows `f32` for this vertex. No [`Light`](crate::Light)
    /// makes it happen any more (point lights stay within
    /// [`MAX_POINT_COORDINATE`](crate::MAX_POINT_COORDINATE), directions
    /// are scaled into `[1, 2)`); kept so that no path can panic.
    #[error("extruding welded vertex {vertex} away from the light overflows f32")]
    NonFiniteExtrusion {
        /// Welded vertex id.
        vertex: u32,
    },
    /// The volume would need more vertices than `u32` indices address.
    #[error("the volume needs {0} vertices, more than u32 indices address")]
    TooLarge(usize),
}
