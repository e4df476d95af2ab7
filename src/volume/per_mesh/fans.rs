//! Per mesh: the faces on each side of every edge, packed for the
//! silhouette scan ([`EdgeFaces`]), and grouped by the clusters of their
//! faces when the caster has clusters.

use crate::mesh::Adjacency;

/// The per-edge face lists the silhouette pass reads, packed for one
/// streaming pass. Edges with exactly two faces that traverse them in
/// opposite directions — almost all edges of almost all meshes — are bare
/// pairs `[forward, backward]` of face ids (8 bytes an edge, no offsets, no
/// direction bits): `forward` runs `u → v`, so the multiplicity is
/// `value(forward) − value(backward)`. All other edges (boundary,
/// non-manifold, orientation conflicts) are in a CSR list of
/// `face << 1 | reversed` entries, where `reversed` means the face runs
/// `v → u`. Endpoints and edge ids are only read for silhouette edges,
/// and are stored beside the pairs, in their order, so that the silhouette
/// edges of one region read neighbouring cache lines (an edge-id-indexed
/// table would cost a cache miss per silhouette edge once the pairs are
/// in cluster order). Built once per mesh.
///
/// ```
/// use glam::Vec3;
/// use shadow_volume::{mesh::shapes, Adjacency, volume::EdgeFaces};
/// let fans = EdgeFaces::new(&Adjacency::new(&shapes::cube(Vec3::ZERO, Vec3::ONE)));
/// assert_eq!(fans.edge_count(), 18);
/// assert_eq!(fans.pairs().len(), 18);
/// ```
#[derive(Debug, Clone, Default)]
pub struct EdgeFaces {
    pub(in crate::volume) pairs: Vec<[u32; 2]>,
    pub(in crate::volume) pair_edge: Vec<u32>,
    /// the endpoints of each pair's edge, in pair order
    pub(in crate::volume) pair_vertices: Vec<[u32; 2]>,
    pub(in crate::volume) offsets: Vec<u32>,
    pub(in crate::volume) entries: Vec<u32>,
    pub(in crate::volume) other_edge: Vec<u32>,
    /// the endpoints of each other edge, in their order
    pub(in crate::volume) other_vertices: Vec<[u32; 2]>,
    /// With clusters: the pairs grouped by the clusters `a ≤ b` of their
    /// two faces, each group ending at `end` (empty without clusters).
    pub(in crate::volume) ranges: Vec<PairRange>,
}

/// A pair with its edge and the clusters of its faces (smaller first),
/// while [`EdgeFaces::with_clusters`] sorts.
#[derive(Debug, Clone, Copy, Default)]
struct PairRecord {
    pair: [u32; 2],
    edge: u32,
    vertices: [u32; 2],
    key: [u32; 2],
}

/// The pairs between (or, `a == b`, inside) two clusters.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub(crate) struct PairRange {
    pub(crate) a: u32,
    pub(crate) b: u32,
    pub(crate) end: u32,
}

impl EdgeFaces {
    /// Packs the fans of `adj`.
    ///
    /// ```
    /// # use shadow_volume::{Adjacency, Mesh, volume::EdgeFaces};
    /// assert_eq!(EdgeFaces::new(&Adjacency::new(&Mesh::default())).edge_count(), 0);
    /// ```
    #[must_use]
    pub fn new(adj: &Adjacency) -> Self {
        // origin of half-edge h: corner h % 3 of face h / 3
        let origin = adj.triangles().as_flattened();
        let fan_offsets = adj.fan_offsets();
        let fans = adj.fan();
        let edges = adj.edges();
        let mut out = Self {
            pairs: Vec::with_capacity(edges.len()),
            pair_edge: Vec::with_capacity(edges.len()),
            pair_vertices: Vec::with_capacity(edges.len()),
            offsets: vec![0],
            ..Self::default()
        };
        for (e, &[u, v]) in edges.iter().enumerate() {
            // a half-edge of edge `[u, v]` runs `v → u` when its origin is
            // not `u`
            let reversed = |h: u32| origin.get(h as usize).is_some_and(|&o| o != u);
            let (s, t) = (fan_offsets[e] as usize, fan_offsets[e + 1] as usize);
            match fans.get(s..t).unwrap_or(&[]) {
                &[h0, h1] if reversed(h0) != reversed(h1) => {
                    let (f0, f1) = (h0 / 3, h1 / 3);
                    out.pairs
                        .push(if reversed(h0) { [f1, f0] } else { [f0, f1] });
                    out.pair_edge.push(e as u32);
                    out.pair_vertices.push([u, v]);
                }
                fan => {
                    let pack = |h: u32| ((h / 3) << 1) | u32::from(reversed(h));
                    out.entries.extend(fan.iter().map(|&h| pack(h)));
                    out.offsets.push(out.entries.len() as u32);
                    out.other_edge.push(e as u32);
                    out.other_vertices.push([u, v]);
                }
            }
        }
        out
    }

    /// Packs the fans of `adj` with the two-face pairs grouped by the
    /// clusters of their faces (`offsets[c]..offsets[c + 1]` are the faces
    /// of cluster `c`): ordered by the smaller cluster, then the larger,
    /// then edge id, so that the pairs inside one cluster, and those between
    /// two, are contiguous ranges the clustered scan can skip.
    pub(crate) fn with_clusters(adj: &Adjacency, offsets: &[u32]) -> Self {
        let mut out = Self::new(adj);
        let clusters = offsets.len().saturating_sub(1);
        if clusters == 0 || out.pairs.is_empty() {
            return out;
        }
        let of = crate::volume::per_mesh::cluster_order::face_clusters(offsets);
        let cl = |f: u32| of.get(f as usize).copied().unwrap_or(0) as usize;
        // Records (pair, edge, smaller cluster, larger cluster) in edge
        // order, then two stable counting passes, by the larger cluster and
        // then the smaller, each reading its input in order and scattering
        // whole records (no permutation to chase).
        let mut recs: Vec<PairRecord> = out
            .pairs
            .iter()
            .zip(&out.pair_edge)
            .zip(&out.pair_vertices)
            .map(|((&pair, &edge), &vertices)| {
                let (x, y) = (cl(pair[0]), cl(pair[1]));
                PairRecord {
                    pair,
                    edge,
                    vertices,
                    key: [x.min(y) as u32, x.max(y) as u32],
                }
            })
            .collect();
        drop(of);
        let mut tmp = vec![PairRecord::default(); recs.len()];
        for pass in [1, 0] {
            let mut count = vec![0u32; clusters + 1];
            for r in &recs {
                if let Some(c) = count.get_mut(r.key[pass] as usize + 1) {
                    *c += 1;
                }
            }
            for c in 0..clusters {
                count[c + 1] += count[c];
            }
            for r in &recs {
                if let Some(c) = count.get_mut(r.key[pass] as usize) {
                    if let Some(slot) = tmp.get_mut(*c as usize) {
                        *slot = *r;
                    }
                    *c += 1;
                }
            }
            std::mem::swap(&mut recs, &mut tmp);
        }
        drop(tmp);
        out.pairs.clear();
        out.pair_edge.clear();
        out.pair_vertices.clear();
        for (k, r) in recs.iter().enumerate() {
            out.pairs.push(r.pair);
            out.pair_edge.push(r.edge);
            out.pair_vertices.push(r.vertices);
            let [a, b] = r.key;
            match out.ranges.last_mut() {
                Some(g) if g.a == a && g.b == b => g.end = k as u32 + 1,
                _ => out.ranges.push(PairRange {
                    a,
                    b,
                    end: k as u32 + 1,
                }),
            }
        }
        out
    }

    /// Number of edges.
    ///
    /// ```
    /// # use shadow_volume::volume::EdgeFaces;
    /// assert_eq!(EdgeFaces::default().edge_count(), 0);
    /// ```
    #[must_use]
    pub fn edge_count(&self) -> usize {
        self.pairs.len() + self.other_edge.len()
    }

    /// Endpoints (`u < v`) of the edge of each pair in
    /// [`EdgeFaces::pairs`], in the pairs' order (edge `pair_edges()[k]`
    /// of the adjacency is `pair_vertices()[k]`).
    ///
    /// ```
    /// use glam::Vec3;
    /// use shadow_volume::{mesh::shapes, Adjacency, volume::EdgeFaces};
    /// let adj = Adjacency::new(&shapes::cube(Vec3::ZERO, Vec3::ONE));
    /// let fans = EdgeFaces::new(&adj);
    /// for (&e, &uv) in fans.pair_edges().iter().zip(fans.pair_vertices()) {
    ///     assert_eq!(adj.edges()[e as usize], uv);
    /// }
    /// ```
    #[must_use]
    pub fn pair_vertices(&self) -> &[[u32; 2]] {
        &self.pair_vertices
    }

    /// Endpoints (`u < v`) of each other (CSR) edge, in the order of
    /// [`EdgeFaces::other_edges`].
    ///
    /// ```
    /// # use shadow_volume::volume::EdgeFaces;
    /// assert!(EdgeFaces::default().other_vertices().is_empty());
    /// ```
    #[must_use]
    pub fn other_vertices(&self) -> &[[u32; 2]] {
        &self.other_vertices
    }

    /// `[forward, backward]` face ids of the consistently oriented two-face
    /// edges (in edge order, or, in a [`crate::Caster`], grouped by the
    /// clusters of their faces).
    ///
    /// ```
    /// # use shadow_volume::volume::EdgeFaces;
    /// assert!(EdgeFaces::default().pairs().is_empty());
    /// ```
    #[must_use]
    pub fn pairs(&self) -> &[[u32; 2]] {
        &self.pairs
    }

    /// CSR offsets into [`EdgeFaces::entries`] for the other edges (one
    /// more than their number).
    ///
    /// ```
    /// # use shadow_volume::volume::EdgeFaces;
    /// assert!(EdgeFaces::default().offsets().is_empty());
    /// ```
    #[must_use]
    pub fn offsets(&self) -> &[u32] {
        &self.offsets
    }

    /// Packed entries of the other edges.
    ///
    /// ```
    /// # use shadow_volume::volume::EdgeFaces;
    /// assert!(EdgeFaces::default().entries().is_empty());
    /// ```
    #[must_use]
    pub fn entries(&self) -> &[u32] {
        &self.entries
    }

    /// The adjacency edge id of each pair in [`EdgeFaces::pairs`] (its
    /// endpoints are [`EdgeFaces::pair_vertices`]).
    ///
    /// ```
    /// use glam::Vec3;
    /// use shadow_volume::{mesh::shapes, Adjacency, volume::EdgeFaces};
    /// let fans = EdgeFaces::new(&Adjacency::new(&shapes::cube(Vec3::ZERO, Vec3::ONE)));
    /// assert_eq!(fans.pair_edges().len(), fans.pairs().len());
    /// ```
    #[must_use]
    pub fn pair_edges(&self) -> &[u32] {
        &self.pair_edge
    }

    /// The adjacency edge id of each other (CSR) edge, one per window of
    /// [`EdgeFaces::offsets`].
    ///
    /// ```
    /// # use shadow_volume::volume::EdgeFaces;
    /// assert!(EdgeFaces::default().other_edges().is_empty());
    /// ```
    #[must_use]
    pub fn other_edges(&self) -> &[u32] {
        &self.other_edge
    }
}
