//! Extrusion to infinity: vertex pairs at `w = 1` and `w = 0`, and the side
//! quads of silhouette edges.
//!
//! Follows Everitt and Kilgard, "Practical and Robust Stenciled Shadow
//! Volumes" (2002): a vertex `v` extruded away from the light `(l, w_L)` is
//! the point at infinity `(w_L·v − l, 0)`, so no far plane is needed. Every
//! mesh vertex the volume uses is written once at `w = 1` and once at
//! `w = 0` and shared by sides and caps, so the parts meet in bit-identical
//! vertices (Doom 3's shadow vertex pairs). For a directional light every
//! vertex extrudes to the same point `(−l, 0)`: one shared vertex, and each
//! side quad collapses to a triangle.
//!
//! A side quad running `p → q` at the mesh is split along one diagonal,
//! from `p` to `q`'s infinite copy, and its triangles start where the
//! static edge mesh's fixed triangulation starts them for the same light
//! ([`crate::volume::edge_mesh`]): `(p, q, q∞), (p, q∞, p∞)` when the
//! multiplicity `m > 0` (the edge's `u → v` face lit), `(q∞, p∞, p),
//! (q∞, p, q)` when `m < 0`; a directional light keeps the one triangle of
//! each that is not degenerate. Rasterisers need not give a triangle the
//! same depths when its vertices come in another order, even rotated, so
//! the CPU builder, the vertex-shader extrusion and the compute path emit
//! every side triangle with the same vertices in the same order and
//! rasterise the same pixels with the same depths. The copies of one
//! edge's quad are identical; every quad's outline (its four edges) is the
//! same whatever the diagonal, so edges still match exactly (Doom 3's
//! dmap: "a perfect shadow volume will have every edge exactly matched
//! with an opposite").

use glam::{Vec3, Vec4};

use crate::mesh::NO_INDEX as UNSET;
use crate::volume::per_light::silhouette::SilhouetteEdge;
use crate::volume::per_light::sink::{Part, VolumeError, VolumeSink};

/// Output ids of each welded vertex's finite and infinite copies, reused
/// between lights (only touched entries are reset).
#[derive(Debug, Clone, Default)]
pub(crate) struct VertexPairs {
    ids: Vec<[u32; 2]>,
    touched: Vec<u32>,
    shared_infinity: u32,
    light: Vec4,
    pub(crate) emitted: usize,
}

impl VertexPairs {
    pub(crate) fn reset(&mut self, vertex_count: usize, light: Vec4) {
        for &v in &self.touched {
            self.ids[v as usize] = [UNSET; 2];
        }
        self.touched.clear();
        self.ids.resize(vertex_count, [UNSET; 2]);
        self.shared_infinity = UNSET;
        self.light = light;
        self.emitted = 0;
    }

    #[cfg(feature = "parallel")]
    /// Ids `(finite, infinite)` of welded vertex `v` if it has been
    /// emitted.
    #[inline]
    pub(crate) fn emitted_ids(&self, v: u32) -> Option<(u32, u32)> {
        let [f, i] = self.ids[v as usize];
        (f != UNSET).then_some((f, i))
    }

    #[cfg(feature = "parallel")]
    /// The vertices emitted so far, in first-use order.
    pub(crate) fn touched(&self) -> &[u32] {
        &self.touched
    }

    #[cfg(feature = "parallel")]
    /// The light of the last [`VertexPairs::reset`].
    pub(crate) fn light(&self) -> Vec4 {
        self.light
    }

    #[cfg(feature = "parallel")]
    /// The id of a directional light's one vertex at infinity, if emitted.
    pub(crate) fn shared_infinity(&self) -> Option<u32> {
        (self.shared_infinity != UNSET).then_some(self.shared_infinity)
    }

    #[cfg(feature = "parallel")]
    /// Records `count` vertices the caller wrote itself (the parallel cap
    /// writer numbers its vertices without [`VertexPairs::pair`]), `shared`
    /// being the id of the shared vertex at infinity where it wrote it.
    pub(crate) fn record_emitted(&mut self, count: usize, shared: Option<u32>) {
        self.emitted += count;
        if let Some(id) = shared {
            self.shared_infinity = id;
        }
    }

    /// The infinite copy of `p` away from the light, or why there is none.
    pub(crate) fn extrude(light: Vec4, vertex: u32, p: Vec3) -> Result<[f32; 4], VolumeError> {
        let d = if light.w == 0.0 {
            -light.truncate()
        } else {
            p - light.truncate()
        };
        if d == Vec3::ZERO {
            return Err(VolumeError::LightAtVertex { vertex });
        }
        if !d.is_finite() {
            return Err(VolumeError::NonFiniteExtrusion { vertex });
        }
        Ok([d.x, d.y, d.z, 0.0])
    }

    /// Ids `(finite, infinite)` of welded vertex `v`, emitting them on
    /// first use; an extrusion that cannot be computed is an error (the
    /// caller aborts the sink).
    #[inline]
    pub(crate) fn pair<S: VolumeSink>(
        &mut self,
        v: u32,
        positions: &[Vec3],
        sink: &mut S,
    ) -> Result<(u32, u32), VolumeError> {
        let [f, i] = self.ids[v as usize];
        if f != UNSET {
            return Ok((f, i));
        }
        self.first_use(v, positions, sink)
    }

    #[cold]
    fn first_use<S: VolumeSink>(
        &mut self,
        v: u32,
        positions: &[Vec3],
        sink: &mut S,
    ) -> Result<(u32, u32), VolumeError> {
        let p = positions[v as usize];
        let infinite = if self.light.w == 0.0 {
            None
        } else {
            Some(Self::extrude(self.light, v, p)?)
        };
        let f = sink.add_vertex([p.x, p.y, p.z, 1.0]);
        self.emitted += 1;
        let i = match infinite {
            Some(q) => {
                self.emitted += 1;
                sink.add_vertex(q)
            }
            None => {
                if self.shared_infinity == UNSET {
                    let l = self.light.truncate();
                    self.shared_infinity = sink.add_vertex([-l.x, -l.y, -l.z, 0.0]);
                    self.emitted += 1;
                }
                self.shared_infinity
            }
        };
        self.ids[v as usize] = [f, i];
        self.touched.push(v);
        Ok((f, i))
    }
}

/// Emits the side quads of `silhouette` (`|m|` per edge) into `sink`;
/// returns the number of quads.
pub(crate) fn emit_sides<S: VolumeSink>(
    silhouette: &[SilhouetteEdge],
    positions: &[Vec3],
    pairs: &mut VertexPairs,
    directional: bool,
    sink: &mut S,
) -> Result<usize, VolumeError> {
    let mut quads = 0;
    for e in silhouette {
        let [u, v] = e.vertices;
        // m > 0: the lit faces run u → v, so the side runs v → u.
        let (p, q) = if e.multiplicity > 0 { (v, u) } else { (u, v) };
        let (pf, pi) = pairs.pair(p, positions, sink)?;
        let (qf, qi) = pairs.pair(q, positions, sink)?;
        for _ in 0..e.multiplicity.unsigned_abs() {
            if e.multiplicity > 0 {
                sink.add_triangle(Part::Sides, pf, qf, qi);
                if !directional {
                    sink.add_triangle(Part::Sides, pf, qi, pi);
                }
            } else {
                if !directional {
                    sink.add_triangle(Part::Sides, qi, pi, pf);
                }
                sink.add_triangle(Part::Sides, qi, pf, qf);
            }
            quads += 1;
        }
    }
    Ok(quads)
}
