//! Many casters' volumes in one vertex and one index buffer, ready to
//! draw: a sink that appends instead of clearing, with one entry per
//! volume (its method and index ranges), so an engine uploads once per
//! light and frame and issues one draw per range.
//!
//! The indices are in *draw order*: the light-cap triangles of faces
//! behind the light (robust scheme), which the builder emits reversed as
//! `(a, c, b)`, are stored back in their face's order `(a, b, c)` and
//! flagged, to be drawn with the opposite front face — the same triangle
//! for the stencil count, and depths bit-identical with the face in the
//! scene on every rasteriser (see
//! [`VolumeSink::begin_reversed_light_cap`]). The batch is therefore a
//! list of draws, not an oriented surface: verify [`VolumeBuffers`], draw
//! batches.

use std::ops::Range;

use glam::Mat4;

use crate::light::{Light, LightError};
use crate::placement::Placement;
use crate::vocabulary::Method;
use crate::volume::per_light::builder::{VolumeBuilder, VolumeOptions, VolumeStats};
use crate::volume::per_light::sink::{Part, VolumeBuffers, VolumeError, VolumeSink};
use crate::volume::per_mesh::caster::Caster;

/// One index range of a batch, drawn with one stencil state.
///
/// See [`VolumeBatch`] for an example.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct BatchDraw {
    /// Index range into [`VolumeBatch::indices`].
    pub indices: Range<u32>,
    /// How it is counted (never [`Method::None`]).
    pub method: Method,
    /// The triangles are stored in their face's order but bound the volume
    /// the other way round: draw them with the opposite front face (the
    /// two-sided stencil operations swapped).
    pub reversed: bool,
    /// The triangles are light-cap faces: draw them with the cap depth
    /// bias ([`CAP_BIAS_RELATIVE`](crate::volume::CAP_BIAS_RELATIVE)).
    pub light_cap: bool,
    /// The model matrix the triangles are drawn with: an index into
    /// [`VolumeBatch::models`].
    pub model: u32,
}

/// One volume of a batch.
///
/// See [`VolumeBatch`] for an example.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct BatchEntry {
    /// How the volume is counted.
    pub method: Method,
    /// Its vertices in [`VolumeBatch::positions`].
    pub vertices: Range<u32>,
    /// Its drawn indices in [`VolumeBatch::indices`].
    pub indices: Range<u32>,
    /// The part of `indices` that is its light cap (drawn with the cap
    /// depth bias, see [`BatchDraw::light_cap`]); empty at `indices.end`
    /// when it has none.
    pub light_cap: Range<u32>,
    /// The part of `indices` that is reversed (see [`BatchDraw::reversed`]);
    /// empty at `indices.end` when none is.
    pub reversed: Range<u32>,
    /// Its model matrix, an index into [`VolumeBatch::models`].
    pub model: u32,
    /// The model matrix mirrors ([`Placement::mirrored`]): every draw is
    /// reversed the other way round.
    pub mirrored: bool,
}

impl BatchEntry {
    /// The entry's draws: its indices cut where the light cap and the
    /// reversed run start and end, each piece drawn with its own state
    /// (sides, light cap, reversed light cap, dark cap in the builder's
    /// order). Empty pieces are left out.
    ///
    /// ```
    /// use shadow_volume::{Method, volume::BatchEntry};
    /// let e = BatchEntry { method: Method::ZFail, vertices: 0..8, indices: 0..30, light_cap: 6..18, reversed: 12..18, model: 0, mirrored: false };
    /// let draws: Vec<_> = e.draws().map(|d| (d.indices, d.light_cap, d.reversed)).collect();
    /// assert_eq!(draws, [(0..6, false, false), (6..12, true, false), (12..18, true, true), (18..30, false, false)]);
    /// ```
    pub fn draws(&self) -> impl Iterator<Item = BatchDraw> + '_ {
        let clamp = |r: &Range<u32>| {
            let c = |i: u32| i.clamp(self.indices.start, self.indices.end);
            c(r.start)..c(r.end).max(c(r.start))
        };
        let (cap, rev) = (clamp(&self.light_cap), clamp(&self.reversed));
        let mut cuts = [
            self.indices.start,
            cap.start,
            cap.end,
            rev.start,
            rev.end,
            self.indices.end,
        ];
        cuts.sort_unstable();
        (0..cuts.len() - 1)
            .map(move |k| cuts[k]..cuts[k + 1])
            .filter(|piece| !piece.is_empty())
            .map(move |piece| BatchDraw {
                light_cap: cap.contains(&piece.start),
                reversed: rev.contains(&piece.start) != self.mirrored,
                indices: piece,
                method: self.method,
                model: self.model,
            })
    }
}

/// Why a volume cannot join a batch.
///
/// ```
/// use shadow_volume::{Method, volume::{BatchError, VolumeBatch, VolumeBuffers}};
/// let mut bad = VolumeBuffers::default();
/// bad.indices = vec![0, 1, 2];
/// bad.sides = 0..3;
/// let e = VolumeBatch::default().push_buffers(&bad, Method::ZFail).unwrap_err();
/// assert_eq!(e, BatchError::IndexOutOfRange { index: 0, vertices: 0 });
/// ```
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum BatchError {
    /// The volume could not be built.
    #[error(transparent)]
    Volume(#[from] VolumeError),
    /// The light, brought into a caster's model space
    /// ([`Placement::light_in_model`]), is not usable there.
    #[error("the light in the caster's model space: {0}")]
    Light(LightError),
    /// A triangle refers to a vertex the buffers do not have.
    #[error("index {index} is beyond the volume's {vertices} vertices")]
    IndexOutOfRange {
        /// The index.
        index: u32,
        /// The buffers' vertex count.
        vertices: usize,
    },
    /// The buffers' part ranges do not lie inside their indices.
    #[error("the part ranges do not lie inside the {indices} indices")]
    BadRanges {
        /// The buffers' index count.
        indices: usize,
    },
    /// The batch would exceed what `u32` indices address.
    #[error("the batch would hold more than 2³² − 1 vertices or indices")]
    TooLarge,
}

/// Volumes of many casters (for one light) in one vertex and one index
/// buffer, in draw order, with one [`BatchEntry`] per volume. Reused from
/// frame to frame: [`VolumeBatch::clear`] keeps the memory.
///
/// ```
/// use glam::Vec3;
/// use shadow_volume::{mesh::shapes, Caster, Light, VolumeBuilder, VolumeOptions};
/// use shadow_volume::{Method, volume::VolumeBatch};
/// let cube = Caster::new(&shapes::cube(Vec3::ZERO, Vec3::ONE));
/// let ball = Caster::new(&shapes::icosphere(Vec3::new(3.0, 0.0, 0.5), 0.5, 1));
/// let light = Light::point(Vec3::new(1.0, 1.0, 6.0))?;
/// let (mut builder, mut batch) = (VolumeBuilder::new(), VolumeBatch::default());
/// batch.build(&mut builder, &cube, light, Method::ZFail, &VolumeOptions::DEFAULT)?;
/// batch.build(&mut builder, &ball, light, Method::ZPass, &VolumeOptions::DEFAULT)?;
/// assert_eq!(batch.entries.len(), 2);
/// // the second volume's indices point at its own vertices
/// let second = &batch.entries[1];
/// let idx = &batch.indices[second.indices.start as usize..second.indices.end as usize];
/// assert!(idx.iter().all(|i| second.vertices.contains(i)));
/// // the cube: sides, light cap (biased), dark cap; the ball: sides
/// assert_eq!(batch.draws().count(), 4);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, Default, PartialEq)]
pub struct VolumeBatch {
    /// Homogeneous positions of every volume; `w = 0` at infinity.
    pub positions: Vec<[f32; 4]>,
    /// Every volume's drawn triangles, in draw order.
    pub indices: Vec<u32>,
    /// One entry per volume, in the order they were added.
    pub entries: Vec<BatchEntry>,
    /// The model matrices the entries are drawn with
    /// ([`Placement::draw_matrix`]; the identity for volumes built in the
    /// camera's frame), each stored once for a run of entries that share it.
    pub models: Vec<Mat4>,
}

impl VolumeBatch {
    /// Empties the batch, keeping its memory.
    ///
    /// ```
    /// let mut b = shadow_volume::volume::VolumeBatch::default();
    /// b.clear();
    /// assert!(b.entries.is_empty());
    /// ```
    pub fn clear(&mut self) {
        self.positions.clear();
        self.indices.clear();
        self.entries.clear();
        self.models.clear();
    }

    /// The index of `model` in [`VolumeBatch::models`]: the last one when
    /// it is the same matrix, a new one otherwise.
    fn model_slot(&mut self, model: Mat4) -> u32 {
        if self.models.last() != Some(&model) {
            self.models.push(model);
        }
        (self.models.len() - 1) as u32
    }

    /// Every entry's draws, in order.
    ///
    /// See [`VolumeBatch`] for an example.
    pub fn draws(&self) -> impl Iterator<Item = BatchDraw> + '_ {
        self.entries.iter().flat_map(BatchEntry::draws)
    }

    /// Builds `caster`'s volume for `light` straight into the batch, with
    /// only the parts `method` draws ([`Method::caps`]); nothing for
    /// [`Method::None`]. On error the batch is as it was.
    ///
    /// # Errors
    ///
    /// [`BatchError::Volume`] as [`VolumeBuilder::build`];
    /// [`BatchError::TooLarge`] past `u32` indices.
    ///
    /// See [`VolumeBatch`] for an example.
    pub fn build(
        &mut self,
        builder: &mut VolumeBuilder,
        caster: &Caster,
        light: Light,
        method: Method,
        options: &VolumeOptions,
    ) -> Result<Option<VolumeStats>, BatchError> {
        self.build_placed(
            builder,
            caster,
            &Placement::IDENTITY,
            light,
            method,
            options,
        )
    }

    /// [`VolumeBatch::build`] for a caster drawn with a model matrix:
    /// `light` is given in the frame the matrix maps to, brought into the
    /// caster's model space in `f64` ([`Placement::light_in_model`]); the
    /// volume is built there and drawn with the matrix. A rigid motion of
    /// the caster needs no refit.
    ///
    /// # Errors
    ///
    /// As [`VolumeBatch::build`], and [`BatchError::Light`] when the
    /// model-space light is unusable; the batch is then as it was.
    ///
    /// ```
    /// use glam::{DMat4, DVec3, Vec3};
    /// use shadow_volume::{mesh::shapes, Caster, Light, Method, Placement, VolumeBuilder, VolumeOptions};
    /// use shadow_volume::volume::VolumeBatch;
    /// let cube = Caster::new(&shapes::cube(Vec3::ZERO, Vec3::ONE)); // once, in model space
    /// let light = Light::point(Vec3::new(10.5, 0.5, 6.0))?;
    /// let mut batch = VolumeBatch::default();
    /// for x in [0.0, 10.0] { // two instances, one caster
    ///     let placed = Placement::new(DMat4::from_translation(DVec3::new(x, 0.0, 0.0)))?;
    ///     batch.build_placed(&mut VolumeBuilder::new(), &cube, &placed, light, Method::ZFail, &VolumeOptions::DEFAULT)?;
    /// }
    /// assert_eq!(batch.models.len(), 2);
    /// assert_eq!(batch.entries[1].model, 1);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn build_placed(
        &mut self,
        builder: &mut VolumeBuilder,
        caster: &Caster,
        placement: &Placement,
        light: Light,
        method: Method,
        options: &VolumeOptions,
    ) -> Result<Option<VolumeStats>, BatchError> {
        if method == Method::None {
            return Ok(None);
        }
        let light = placement.light_in_model(light).map_err(BatchError::Light)?;
        let models = self.models.len();
        let model = self.model_slot(placement.draw_matrix());
        let mut sink = Appender::new(self, method, model, placement.mirrored());
        let stats = builder.build(caster, light, &options.with_caps(method.caps()), &mut sink);
        let failed = sink.failed;
        let drawn = sink.drawn;
        if failed || stats.is_err() || !drawn {
            self.models.truncate(models);
        }
        match stats {
            Ok(s) if !failed => Ok(Some(s)),
            Ok(_) => Err(BatchError::TooLarge),
            Err(e) => Err(e.into()),
        }
    }

    /// Appends what `method` draws of already built buffers
    /// ([`Method::drawn`]), rebased onto the batch's vertices, the
    /// reversed light cap restored to face order.
    ///
    /// # Errors
    ///
    /// [`BatchError::BadRanges`], [`BatchError::IndexOutOfRange`],
    /// [`BatchError::TooLarge`]; the batch is unchanged.
    ///
    /// ```
    /// use glam::Vec3;
    /// use shadow_volume::{mesh::shapes, Caster, Light, Scheme, VolumeBuilder, VolumeOptions};
    /// use shadow_volume::{Method, volume::VolumeBatch};
    /// let tube = Caster::new(&shapes::open_cylinder(Vec3::ZERO, 1.0, 0.0, 2.0, 12, 1));
    /// let light = Light::point(Vec3::new(3.0, 0.5, 4.0))?;
    /// let v = VolumeBuilder::new().build_buffers(&tube, light, &VolumeOptions::DEFAULT)?;
    /// assert_eq!(v.stats.scheme, Scheme::Robust);
    /// let mut batch = VolumeBatch::default();
    /// batch.push_buffers(&v.buffers, Method::ZFail)?;
    /// let reversed: u32 = batch.draws().filter(|d| d.reversed).map(|d| d.indices.len() as u32).sum();
    /// assert_eq!(reversed as usize, 3 * v.stats.reversed_light_cap_triangles);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn push_buffers(
        &mut self,
        buffers: &VolumeBuffers,
        method: Method,
    ) -> Result<(), BatchError> {
        self.push_buffers_placed(buffers, method, &Placement::IDENTITY)
    }

    /// [`VolumeBatch::push_buffers`] for buffers built in a caster's model
    /// space (against [`Placement::light_in_model`]), drawn with its model
    /// matrix.
    ///
    /// # Errors
    ///
    /// As [`VolumeBatch::push_buffers`]; the batch is unchanged.
    pub fn push_buffers_placed(
        &mut self,
        buffers: &VolumeBuffers,
        method: Method,
        placement: &Placement,
    ) -> Result<(), BatchError> {
        let bad = || BatchError::BadRanges {
            indices: buffers.indices.len(),
        };
        let drawn = method.drawn(buffers).ok_or_else(bad)?;
        self.push_placed(
            &buffers.positions,
            drawn,
            method,
            (
                method.drawn_light_cap(buffers),
                method.drawn_reversed(buffers),
            ),
            placement,
        )
    }

    /// Appends one volume given as positions, drawn indices (counter-
    /// clockwise outward, as the builder emits them), the range (into
    /// `indices`, whole triangles) of its light cap, drawn with the cap
    /// depth bias, and the range of reversed light-cap triangles, which
    /// are restored to face order. Nothing for [`Method::None`] or no
    /// indices.
    ///
    /// # Errors
    ///
    /// [`BatchError::IndexOutOfRange`], [`BatchError::BadRanges`],
    /// [`BatchError::TooLarge`]; the batch is unchanged.
    ///
    /// ```
    /// use shadow_volume::{Method, volume::VolumeBatch};
    /// let p = [[0.0, 0.0, 0.0, 1.0], [1.0, 0.0, 0.0, 1.0], [0.0, 1.0, 0.0, 1.0]];
    /// let mut batch = VolumeBatch::default();
    /// batch.push(&p, &[0, 2, 1], Method::ZFail, 0..3, 0..3)?;
    /// assert_eq!(batch.indices, [0, 1, 2]); // face order, drawn reversed
    /// assert!(batch.draws().all(|d| d.reversed && d.light_cap));
    /// # Ok::<(), shadow_volume::volume::BatchError>(())
    /// ```
    pub fn push(
        &mut self,
        positions: &[[f32; 4]],
        indices: &[u32],
        method: Method,
        light_cap: Range<u32>,
        reversed: Range<u32>,
    ) -> Result<(), BatchError> {
        self.push_placed(
            positions,
            indices,
            method,
            (light_cap, reversed),
            &Placement::IDENTITY,
        )
    }

    /// [`VolumeBatch::push`] with a model matrix; `(light_cap, reversed)`
    /// as there.
    fn push_placed(
        &mut self,
        positions: &[[f32; 4]],
        indices: &[u32],
        method: Method,
        (light_cap, reversed): (Range<u32>, Range<u32>),
        placement: &Placement,
    ) -> Result<(), BatchError> {
        if method == Method::None || indices.is_empty() {
            return Ok(());
        }
        let whole = |r: &Range<u32>| {
            r.start <= r.end
                && r.end as usize <= indices.len()
                && r.start.is_multiple_of(3)
                && r.end.is_multiple_of(3)
        };
        if !indices.len().is_multiple_of(3) || !whole(&light_cap) || !whole(&reversed) {
            return Err(BatchError::BadRanges {
                indices: indices.len(),
            });
        }
        if let Some(&index) = indices.iter().find(|&&i| i as usize >= positions.len()) {
            return Err(BatchError::IndexOutOfRange {
                index,
                vertices: positions.len(),
            });
        }
        let too_large = |n: usize| u32::try_from(n).map_err(|_| BatchError::TooLarge);
        let base = too_large(self.positions.len())?;
        let vertex_end = too_large(self.positions.len() + positions.len())?;
        let start = too_large(self.indices.len())?;
        let end = too_large(self.indices.len() + indices.len())?;
        self.positions.extend_from_slice(positions);
        self.indices.extend(indices.iter().map(|&i| i + base));
        let r = if reversed.is_empty() {
            end..end // "empty at indices.end"
        } else {
            (start + reversed.start)..(start + reversed.end)
        };
        restore_face_order(&mut self.indices[r.start as usize..r.end as usize]);
        let model = self.model_slot(placement.draw_matrix());
        self.entries.push(BatchEntry {
            method,
            vertices: base..vertex_end,
            indices: start..end,
            light_cap: if light_cap.is_empty() {
                end..end // as `reversed`: empty at `indices.end`
            } else {
                start + light_cap.start..start + light_cap.end
            },
            reversed: r,
            model,
            mirrored: placement.mirrored(),
        });
        Ok(())
    }
}

/// `(a, c, b)` back to `(a, b, c)`, triangle by triangle.
fn restore_face_order(indices: &mut [u32]) {
    for t in indices.chunks_exact_mut(3) {
        t.swap(1, 2);
    }
}

/// The sink [`VolumeBatch::build`] writes through: appends, records the
/// entry at the end, truncates back on abort.
struct Appender<'a> {
    batch: &'a mut VolumeBatch,
    method: Method,
    model: u32,
    mirrored: bool,
    /// An entry was recorded.
    drawn: bool,
    vertex_start: usize,
    index_start: usize,
    /// Where the light cap starts and ends.
    light_cap: Option<Range<usize>>,
    reversed_start: Option<usize>,
    /// Where the dark cap starts (the reversed run's end).
    reversed_end: Option<usize>,
    failed: bool,
}

impl<'a> Appender<'a> {
    fn new(batch: &'a mut VolumeBatch, method: Method, model: u32, mirrored: bool) -> Self {
        let (vertex_start, index_start) = (batch.positions.len(), batch.indices.len());
        Self {
            batch,
            method,
            model,
            mirrored,
            drawn: false,
            vertex_start,
            index_start,
            light_cap: None,
            reversed_start: None,
            reversed_end: None,
            failed: false,
        }
    }
}

impl VolumeSink for Appender<'_> {
    fn begin(&mut self, max_vertices: usize, max_triangles: usize) {
        self.batch.positions.reserve(max_vertices.min(1 << 24));
        self.batch.indices.reserve((3 * max_triangles).min(1 << 26));
    }
    fn add_vertex(&mut self, position: [f32; 4]) -> u32 {
        self.batch.positions.push(position);
        let id = self.batch.positions.len() - 1;
        self.failed |= id >= u32::MAX as usize;
        id as u32
    }
    fn add_triangle(&mut self, part: Part, a: u32, b: u32, c: u32) {
        let at = self.batch.indices.len();
        if part == Part::DarkCap && self.reversed_end.is_none() {
            self.reversed_end = Some(at);
        }
        if part == Part::LightCap {
            let cap = self.light_cap.get_or_insert(at..at);
            cap.end = at + 3;
        }
        if part == Part::LightCap && self.reversed_start.is_some() {
            self.batch.indices.extend_from_slice(&[a, c, b]); // face order
        } else {
            self.batch.indices.extend_from_slice(&[a, b, c]);
        }
    }
    fn begin_reversed_light_cap(&mut self) {
        self.reversed_start = Some(self.batch.indices.len());
    }
    fn end(&mut self) {
        let n = self.batch.indices.len();
        self.failed |= n > u32::MAX as usize || self.batch.positions.len() > u32::MAX as usize;
        if self.failed {
            self.abort();
            return;
        }
        if n == self.index_start {
            return; // nothing drawn: no entry
        }
        // the reversed run ends where the dark cap starts
        let reversed = match self.reversed_start {
            Some(s) => s as u32..self.reversed_end.unwrap_or(n) as u32,
            None => n as u32..n as u32,
        };
        let light_cap = self.light_cap.clone().unwrap_or(n..n);
        self.batch.entries.push(BatchEntry {
            method: self.method,
            vertices: self.vertex_start as u32..self.batch.positions.len() as u32,
            indices: self.index_start as u32..n as u32,
            light_cap: light_cap.start as u32..light_cap.end as u32,
            reversed,
            model: self.model,
            mirrored: self.mirrored,
        });
        self.drawn = true;
    }
    fn abort(&mut self) {
        self.batch.positions.truncate(self.vertex_start);
        self.batch.indices.truncate(self.index_start);
    }
}
