//! The vertex shader on the CPU, and the canonical triangle set that
//! compares its output with the CPU builder's.
//!
//! [`extrude_vertex`] is the shader's arithmetic in the same `f32`
//! operations in the same order (Rust never contracts them into FMAs):
//! `s = plane.x·l.x + plane.y·l.y + plane.z·l.z + plane.w·l.w`, left to
//! right, lit iff `s > 0`, behind iff `s < 0` — the
//! [`Precision::Fast`](crate::Precision::Fast) formula of
//! [`crate::volume::per_light::facing`] — and the extruded position
//! `(l.w·p − l.xyz, 0)` of Everitt and Kilgard (2002).
//!
//! [`TriangleSet`] is what a stencil count can tell apart: a signed
//! multiset of cyclic polygons over exact positions (−0 = +0). Quads are
//! polygons (the diagonal does not matter), consecutive coincident vertices
//! are merged and what has fewer than three left is dropped (zero area), a
//! polygon cancels its exact reverse, and each polygon is rotated to start
//! at its smallest vertex.

use std::collections::BTreeMap;

use glam::Vec4;

use crate::light::Light;
use crate::mesh::weld::position_key;
use crate::volume::edge_mesh::quads::{
    EdgeMesh, EdgeMeshVertex, ROLE_FINITE_WHEN_BEHIND, ROLE_FINITE_WHEN_LIT,
};
use crate::volume::per_light::sink::{Part, VolumeBuffers, VolumeSink};

/// The vertex shader: where `v` goes for the homogeneous light `l`
/// ([`Light::homogeneous`]), `(p, 1)` or `(l.w·p − l.xyz, 0)`.
///
/// ```
/// use glam::Vec4;
/// use shadow_volume::volume::edge_mesh::{extrude_vertex, EdgeMeshVertex, ROLE_FINITE_WHEN_LIT};
/// let v = EdgeMeshVertex { position: [1.0, 2.0, 3.0], role: ROLE_FINITE_WHEN_LIT, plane: [0.0, 0.0, 1.0, -3.0] };
/// assert_eq!(extrude_vertex(&v, Vec4::new(0.0, 0.0, 9.0, 1.0)), [1.0, 2.0, 3.0, 1.0]); // lit
/// assert_eq!(extrude_vertex(&v, Vec4::new(0.0, 0.0, 1.0, 1.0)), [1.0, 2.0, 2.0, 0.0]); // behind
/// ```
#[inline]
#[must_use]
pub fn extrude_vertex(v: &EdgeMeshVertex, l: Vec4) -> [f32; 4] {
    let [px, py, pz] = v.position;
    let n = v.plane;
    let s = n[0] * l.x + n[1] * l.y + n[2] * l.z + n[3] * l.w;
    let finite = match v.role {
        ROLE_FINITE_WHEN_LIT => s > 0.0,
        ROLE_FINITE_WHEN_BEHIND => s < 0.0,
        _ => false,
    };
    if finite {
        [px, py, pz, 1.0]
    } else {
        [l.w * px - l.x, l.w * py - l.y, l.w * pz - l.z, 0.0]
    }
}

/// The output of the vertex shader over a whole [`EdgeMesh`] for one light
/// (see [`emulate`]).
#[derive(Debug, Clone)]
pub struct Emulation<'a> {
    mesh: &'a EdgeMesh,
    /// One homogeneous position per vertex of the mesh, as the shader
    /// outputs it (before the camera).
    pub positions: Vec<[f32; 4]>,
}

/// Runs the vertex shader ([`extrude_vertex`]) on every vertex of `mesh`
/// for `light`.
///
/// ```
/// use glam::Vec3;
/// use shadow_volume::{mesh::shapes, watertight, Caster, Light, Scheme};
/// use shadow_volume::volume::edge_mesh::{emulate, EdgeMesh};
/// let caster = Caster::new(&shapes::torus(Vec3::ZERO, 2.0, 0.5, 16, 8));
/// let mesh = EdgeMesh::new(&caster, Scheme::Closed)?;
/// let out = emulate(&mesh, Light::point(Vec3::new(1.0, 2.0, 6.0))?).buffers();
/// assert!(watertight::check_closed(&out.positions, &out.indices).is_watertight());
/// assert!(!out.sides.is_empty() && !out.light_cap.is_empty() && !out.dark_cap.is_empty());
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[must_use]
pub fn emulate(mesh: &EdgeMesh, light: Light) -> Emulation<'_> {
    let l = light.homogeneous();
    Emulation {
        mesh,
        positions: mesh.vertices.iter().map(|v| extrude_vertex(v, l)).collect(),
    }
}

impl Emulation<'_> {
    fn at(&self, i: u32) -> [f32; 4] {
        self.positions.get(i as usize).copied().unwrap_or([0.0; 4])
    }

    /// The cap triangles as drawn (reversed caps read `(a, c, b)`), each
    /// with the part it lands in: light cap when it stayed at the caster,
    /// dark cap when it went to infinity.
    fn cap_triangles(&self) -> impl Iterator<Item = (Part, bool, [u32; 3])> + '_ {
        let m = self.mesh;
        let caps = m.indices[m.caps.start as usize..m.caps.end as usize]
            .chunks_exact(3)
            .map(|t| (false, [t[0], t[1], t[2]]));
        let rev = m.indices[m.reversed_caps.start as usize..m.reversed_caps.end as usize]
            .chunks_exact(3)
            .map(|t| (true, [t[0], t[2], t[1]]));
        caps.chain(rev).map(|(r, t)| {
            let part = if self.at(t[0])[3] == 0.0 {
                Part::DarkCap
            } else {
                Part::LightCap
            };
            (part, r, t)
        })
    }

    /// The extruded volume as [`VolumeBuffers`], what a rasteriser draws:
    /// vertices welded by exact position (−0 = +0), triangles with two
    /// coincident vertices dropped, parts as the CPU builder lays them out —
    /// sides, light cap (the finite reversed caps last, in
    /// [`VolumeBuffers::reversed_light_cap`]), dark cap. The input of
    /// [`crate::watertight`]-style checks.
    ///
    /// See [`emulate`] for an example.
    #[must_use]
    pub fn buffers(&self) -> VolumeBuffers {
        let m = self.mesh;
        let mut out = VolumeBuffers::default();
        out.begin(self.positions.len(), m.triangle_count());
        let mut ids: BTreeMap<[u32; 4], u32> = BTreeMap::new();
        let mut id = |out: &mut VolumeBuffers, p: [f32; 4]| {
            let p = position_key(p).map(f32::from_bits);
            *ids.entry(position_key(p))
                .or_insert_with(|| out.add_vertex(p))
        };
        let mut emit = |out: &mut VolumeBuffers, part, t: [u32; 3]| {
            let [a, b, c] = t.map(|i| id(out, self.at(i)));
            if a != b && b != c && c != a {
                out.add_triangle(part, a, b, c);
            }
        };
        for t in m.indices[m.sides.start as usize..m.sides.end as usize].chunks_exact(3) {
            emit(&mut out, Part::Sides, [t[0], t[1], t[2]]);
        }
        let caps: Vec<_> = self.cap_triangles().collect();
        for (part, rev) in [
            (Part::LightCap, false),
            (Part::LightCap, true),
            (Part::DarkCap, false),
            (Part::DarkCap, true),
        ] {
            if part == Part::LightCap && rev {
                out.begin_reversed_light_cap();
            }
            for &(p, r, t) in &caps {
                if p == part && r == rev {
                    emit(&mut out, part, t);
                }
            }
        }
        out.end();
        out
    }

    /// The canonical set of the parts `parts`: sides as quads, caps as
    /// triangles (reversed caps read `(a, c, b)`; light cap = the cap
    /// triangles that stayed, dark cap = those extruded).
    ///
    /// ```
    /// use glam::Vec3;
    /// use shadow_volume::{mesh::shapes, Caster, Light, Precision, Scheme, VolumeBuilder, VolumeOptions};
    /// use shadow_volume::volume::{edge_mesh::{emulate, EdgeMesh, TriangleSet}, Part};
    /// let caster = Caster::new(&shapes::torus(Vec3::ZERO, 2.0, 0.5, 16, 8));
    /// let light = Light::point(Vec3::new(1.0, 2.0, 6.0))?;
    /// let mesh = EdgeMesh::new(&caster, Scheme::Robust)?;
    /// let options = VolumeOptions::DEFAULT.with_precision(Precision::Fast).with_scheme(Scheme::Robust);
    /// let cpu = VolumeBuilder::new().build_buffers(&caster, light, &options)?;
    /// let all = [Part::Sides, Part::LightCap, Part::DarkCap];
    /// assert_eq!(emulate(&mesh, light).triangle_set(&all), TriangleSet::from_buffers(&cpu, &all, light));
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    #[must_use]
    pub fn triangle_set(&self, parts: &[Part]) -> TriangleSet {
        let m = self.mesh;
        let mut set = TriangleSet::new();
        if parts.contains(&Part::Sides) {
            for q in m.indices[m.sides.start as usize..m.sides.end as usize].chunks_exact(6) {
                set.add_polygon(&[q[0], q[1], q[2], q[5]].map(|i| self.at(i)));
            }
        }
        for (part, _, t) in self.cap_triangles() {
            if parts.contains(&part) {
                set.add_polygon(&t.map(|i| self.at(i)));
            }
        }
        set
    }
}

/// A signed multiset of cyclic polygons over exact homogeneous positions:
/// the normal form in which the GPU's extruded edge mesh and the CPU
/// builder's buffers are compared (see the module docs of
/// [`crate::volume::edge_mesh`]).
///
/// ```
/// use shadow_volume::volume::edge_mesh::TriangleSet;
/// let (a, b, c, d) = ([0.0, 0.0, 0.0, 1.0], [1.0, 0.0, 0.0, 1.0], [1.0, 1.0, 0.0, 1.0], [0.0, 1.0, 0.0, 1.0]);
/// let mut quad = TriangleSet::new();
/// quad.add_polygon(&[b, c, d, a]);
/// let mut same = TriangleSet::new();
/// same.add_polygon(&[a, b, c, d]);
/// same.add_polygon(&[a, b, b]); // zero area: dropped
/// assert_eq!(quad, same);
/// same.add_polygon(&[d, c, b, a]); // the reverse cancels it
/// assert!(same.is_empty());
/// ```
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct TriangleSet {
    polygons: BTreeMap<Vec<[u32; 4]>, i64>,
}

/// The smallest rotation of `k`.
fn rotated(k: &[[u32; 4]]) -> Vec<[u32; 4]> {
    (0..k.len())
        .map(|r| k[r..].iter().chain(&k[..r]).copied().collect::<Vec<_>>())
        .min()
        .unwrap_or_default()
}

impl TriangleSet {
    /// An empty set.
    #[must_use]
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds the cyclic polygon `vertices` (counter-clockwise front): merged,
    /// dropped when fewer than three distinct consecutive vertices remain,
    /// cancelled against a reverse already present.
    ///
    /// See [`TriangleSet`] for an example.
    pub fn add_polygon(&mut self, vertices: &[[f32; 4]]) {
        let mut k: Vec<[u32; 4]> = Vec::with_capacity(vertices.len());
        for &v in vertices {
            let key = position_key(v);
            if k.last() != Some(&key) {
                k.push(key);
            }
        }
        while k.len() > 1 && k.first() == k.last() {
            k.pop();
        }
        if k.len() < 3 {
            return;
        }
        let fwd = rotated(&k);
        k.reverse();
        let rev = rotated(&k);
        let (key, sign) = match fwd.cmp(&rev) {
            std::cmp::Ordering::Less => (fwd, 1),
            std::cmp::Ordering::Greater => (rev, -1),
            std::cmp::Ordering::Equal => return,
        };
        let n = self.polygons.entry(key.clone()).or_insert(0);
        *n += sign;
        if *n == 0 {
            self.polygons.remove(&key);
        }
    }

    /// Adds the triangles `indices` (three per triangle, over `positions`;
    /// a trailing partial triangle and out-of-range indices are skipped),
    /// each read `(a, c, b)` when `reversed` — for buffers that store
    /// reversed light-cap faces in their face's order, as
    /// [`crate::volume::VolumeBatch`] does.
    ///
    /// ```
    /// use shadow_volume::volume::edge_mesh::TriangleSet;
    /// let p = [[0.0, 0.0, 0.0, 1.0], [1.0, 0.0, 0.0, 1.0], [0.0, 1.0, 0.0, 1.0]];
    /// let mut s = TriangleSet::new();
    /// s.add_triangles(&p, &[0, 1, 2], false);
    /// s.add_triangles(&p, &[0, 1, 2], true);
    /// assert!(s.is_empty());
    /// ```
    pub fn add_triangles(&mut self, positions: &[[f32; 4]], indices: &[u32], reversed: bool) {
        for t in indices.chunks_exact(3) {
            let t = if reversed {
                [t[0], t[2], t[1]]
            } else {
                [t[0], t[1], t[2]]
            };
            if let (Some(&a), Some(&b), Some(&c)) = (
                positions.get(t[0] as usize),
                positions.get(t[1] as usize),
                positions.get(t[2] as usize),
            ) {
                self.add_polygon(&[a, b, c]);
            }
        }
    }

    /// The parts `parts` of a CPU-built volume (or of buffers laid out the
    /// same way): side quads as the builder emits them — two triangles a
    /// quad for a point light, one for a directional light — and caps as
    /// triangles, the reversed light cap already in `(a, c, b)` order as
    /// [`VolumeBuffers`] holds it.
    ///
    /// See [`Emulation::triangle_set`] for an example.
    #[must_use]
    pub fn from_buffers(buffers: &VolumeBuffers, parts: &[Part], light: Light) -> Self {
        let mut set = Self::new();
        let at = |i: u32| {
            buffers
                .positions
                .get(i as usize)
                .copied()
                .unwrap_or([0.0; 4])
        };
        let range = |r: &std::ops::Range<u32>| {
            let (s, e) = (
                r.start as usize,
                (r.end as usize).min(buffers.indices.len()),
            );
            &buffers.indices[s.min(e)..e]
        };
        if parts.contains(&Part::Sides) {
            let sides = range(&buffers.sides);
            if light.is_point() {
                for q in sides.chunks(6) {
                    let quad = match q {
                        &[a, b, c, d, e, f] => merge([a, b, c], [d, e, f]),
                        _ => None,
                    };
                    match quad {
                        Some(quad) => set.add_polygon(&quad.map(at)),
                        None => {
                            for t in q.chunks_exact(3) {
                                set.add_polygon(&[t[0], t[1], t[2]].map(at));
                            }
                        }
                    }
                }
            } else {
                for t in sides.chunks_exact(3) {
                    set.add_polygon(&[t[0], t[1], t[2]].map(at));
                }
            }
        }
        for (part, r) in [
            (Part::LightCap, &buffers.light_cap),
            (Part::DarkCap, &buffers.dark_cap),
        ] {
            if parts.contains(&part) {
                for t in range(r).chunks_exact(3) {
                    set.add_polygon(&[t[0], t[1], t[2]].map(at));
                }
            }
        }
        set
    }

    /// Number of polygons, with multiplicity.
    ///
    /// ```
    /// let mut s = shadow_volume::volume::edge_mesh::TriangleSet::new();
    /// s.add_polygon(&[[0.0, 0.0, 0.0, 1.0], [1.0, 0.0, 0.0, 1.0], [0.0, 1.0, 0.0, 1.0]]);
    /// assert_eq!(s.len(), 1);
    /// ```
    #[must_use]
    pub fn len(&self) -> usize {
        self.polygons
            .values()
            .map(|n| n.unsigned_abs() as usize)
            .sum()
    }

    /// Whether every polygon cancelled.
    ///
    /// See [`TriangleSet`] for an example.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.polygons.is_empty()
    }

    /// `self − other`: empty exactly when the two sets are equal.
    ///
    /// ```
    /// use shadow_volume::volume::edge_mesh::TriangleSet;
    /// let mut a = TriangleSet::new();
    /// a.add_polygon(&[[0.0, 0.0, 0.0, 1.0], [1.0, 0.0, 0.0, 1.0], [0.0, 1.0, 0.0, 1.0]]);
    /// assert!(a.difference(&a).is_empty());
    /// assert_eq!(a.difference(&TriangleSet::new()), a);
    /// ```
    #[must_use]
    pub fn difference(&self, other: &Self) -> Self {
        let mut out = self.clone();
        for (k, &n) in &other.polygons {
            let e = out.polygons.entry(k.clone()).or_insert(0);
            *e -= n;
            if *e == 0 {
                out.polygons.remove(k);
            }
        }
        out
    }

    /// The polygons (vertices, signed multiplicity; a negative count means
    /// the reversed polygon).
    ///
    /// ```
    /// use shadow_volume::volume::edge_mesh::TriangleSet;
    /// assert_eq!(TriangleSet::new().polygons().count(), 0);
    /// ```
    pub fn polygons(&self) -> impl Iterator<Item = (Vec<[f32; 4]>, i64)> + '_ {
        self.polygons
            .iter()
            .map(|(k, &n)| (k.iter().map(|v| v.map(f32::from_bits)).collect(), n))
    }
}

/// Two triangles that share an edge (in opposite directions), as one quad.
fn merge(t1: [u32; 3], t2: [u32; 3]) -> Option<[u32; 4]> {
    for i in 0..3 {
        let (x, y, z) = (t1[i], t1[(i + 1) % 3], t1[(i + 2) % 3]);
        for j in 0..3 {
            if t2[j] == y && t2[(j + 1) % 3] == x {
                return Some([y, z, x, t2[(j + 2) % 3]]);
            }
        }
    }
    None
}
