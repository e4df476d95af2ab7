//! The independent count: what the stencil must hold at a visible point,
//! from the casters' faces and the light alone — no volume buffer, no
//! builder. A shadow volume is the sum of one prism per cap face (the
//! region behind the face from the light), so the count at a point is the
//! number of cap faces the segment from the point to the light crosses
//! (the ray towards a directional light): the lit faces in the closed
//! scheme, every face not in the light's plane in the robust one. z-pass
//! counts that number less the eye's (it counts from the eye). The
//! builder's volumes must give the same count at every pixel outside the
//! band; where they do not, the volume is wrong, whatever the rasteriser
//! does with it.
//!
//! Faces are counted as the volume stage counts them: a face on the same
//! welded vertices and winding as an earlier one is that face again
//! (`Adjacency::is_duplicate`), degenerate faces bound nothing. A face the
//! point lies on — any face with the same three positions as the visible
//! triangle — is the tie rule's case: its cap counts as behind the
//! surface, i.e. the point is taken a step towards the eye, so the segment
//! crosses that face exactly when the face's plane has the eye and the
//! light on opposite sides (a face turned away from the light, seen from
//! its front: the point is in that face's own shadow). The crossings come from the BVH's
//! watertight test, whose tie-break gives a segment through an edge to
//! exactly one of the faces sharing it; the facing from the exact
//! predicate. The segment starts at the visible point rounded to `f32`,
//! which can move a crossing across a face's edge: at such a pixel the two
//! counts may differ with the volume right (libigl's `face.obj`: one pixel
//! of 786,432 for two of its three lights), so `validate` reports the
//! disagreements and the tests assert them on their scenes.

use std::collections::HashMap;

use glam::Vec3;

use crate::light::Light;
use crate::mesh::weld::position_key;
use crate::predicates::{coplanar, orient_light};
use crate::vocabulary::Method;

use super::bvh::Bvh;
use super::error::TruthError;
use super::surface::{segment_start, OnSurface};

/// How one caster's volume is counted for one light: the independent
/// count's input (see `GroundTruth::with_model`).
///
/// ```
/// use shadow_volume::{truth::ModelCaster, Method};
/// let c = ModelCaster { object: 1, robust: true, method: Method::ZFail };
/// assert!(c.robust);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ModelCaster {
    /// The caster's object index (as in `triangle_object`).
    pub object: u32,
    /// Robust scheme (every face counts) or closed (lit faces only).
    pub robust: bool,
    /// How its volume is drawn: z-fail counts from infinity, z-pass from
    /// the eye; [`Method::None`] counts nothing.
    pub method: Method,
}

/// The faces the independent count crosses, shared by every light.
#[derive(Debug, Clone)]
pub(super) struct ModelFaces {
    /// Over the counted faces; hit ids index `ids`.
    bvh: Bvh,
    /// BVH triangle → scene triangle.
    ids: Vec<u32>,
    /// Per scene triangle: counted.
    counted: Vec<bool>,
    /// Scene triangle → the first scene triangle on the same three
    /// positions in any order (the faces a point on it lies on).
    set_class: Vec<u32>,
    /// The classes with more than one member: `(class, start, end)` into
    /// `shared`, sorted by class (a class of one is its triangle alone).
    ranges: Vec<(u32, u32, u32)>,
    shared: Vec<u32>,
}

/// One light's part of the model.
#[derive(Debug, Clone)]
pub(super) struct ModelLight {
    /// Per object: `Some((robust, zpass))` where its volume is drawn.
    objects: Vec<Option<(bool, bool)>>,
    /// Per object: the eye's own count (subtracted for z-pass volumes).
    eye: Vec<i32>,
}

impl ModelFaces {
    /// Over the scene triangles' positions (`tri_positions`, three a
    /// triangle), `counted` one flag each.
    pub(super) fn new(tri_positions: &[[Vec3; 3]], counted: &[bool]) -> Result<Self, TruthError> {
        let n = tri_positions.len();
        if counted.len() != n {
            return Err(TruthError::LengthMismatch {
                what: "counted faces",
                expected: n,
                got: counted.len(),
            });
        }
        let positions: Vec<Vec3> = tri_positions.iter().flatten().copied().collect();
        let ids: Vec<u32> = (0..n as u32).filter(|&t| counted[t as usize]).collect();
        let tris: Vec<[u32; 3]> = ids.iter().map(|&t| [3 * t, 3 * t + 1, 3 * t + 2]).collect();
        let mut by_set: HashMap<[[u32; 3]; 3], u32> = HashMap::with_capacity(n);
        let set_class: Vec<u32> = tri_positions
            .iter()
            .enumerate()
            .map(|(i, p)| {
                let mut key = p.map(|q| position_key(q.to_array()));
                key.sort_unstable();
                *by_set.entry(key).or_insert(i as u32)
            })
            .collect();
        drop(by_set);
        // the classes of more than one triangle: each later member, and
        // the first (the class itself)
        let mut members: Vec<(u32, u32)> = set_class
            .iter()
            .enumerate()
            .filter(|&(t, &c)| t as u32 != c)
            .flat_map(|(t, &c)| [(c, c), (c, t as u32)])
            .collect();
        members.sort_unstable();
        members.dedup();
        let (mut ranges, mut shared) = (Vec::new(), Vec::with_capacity(members.len()));
        for run in members.chunk_by(|a, b| a.0 == b.0) {
            let start = shared.len() as u32;
            shared.extend(run.iter().map(|m| m.1));
            ranges.push((run[0].0, start, shared.len() as u32));
        }
        Ok(Self {
            bvh: Bvh::new(&positions, &tris),
            ids,
            counted: counted.to_vec(),
            set_class,
            ranges,
            shared,
        })
    }

    /// The position-set class of scene triangle `t` (the tie rule's `on`).
    pub(super) fn class_of(&self, t: u32) -> u32 {
        self.set_class[t as usize]
    }

    /// Visits the scene triangles of position-set class `class`.
    fn for_each_member(&self, class: u32, mut visit: impl FnMut(u32)) {
        match self.ranges.binary_search_by_key(&class, |r| r.0) {
            Ok(k) => {
                let (_, s, e) = self.ranges[k];
                self.shared[s as usize..e as usize]
                    .iter()
                    .for_each(|&t| visit(t));
            }
            Err(_) => visit(class),
        }
    }

    /// The light's model from its casters; `objects` is the scene's
    /// object count.
    pub(super) fn light(
        &self,
        truth: &ModelScene<'_>,
        light: Light,
        casters: &[ModelCaster],
        objects: usize,
    ) -> Result<ModelLight, TruthError> {
        let mut m = ModelLight {
            objects: vec![None; objects],
            eye: Vec::new(),
        };
        for c in casters.iter().filter(|c| c.method != Method::None) {
            let slot = m
                .objects
                .get_mut(c.object as usize)
                .ok_or(TruthError::LengthMismatch {
                    what: "model casters",
                    expected: objects,
                    got: c.object as usize + 1,
                })?;
            *slot = Some((c.robust, c.method == Method::ZPass));
        }
        let mut eye = vec![0; objects];
        self.count(truth, &m, truth.eye, None, light, &mut eye);
        // (the eye's own point: no face it lies on is skipped)
        m.eye = eye;
        Ok(m)
    }

    /// Adds to `per_object` the faces the segment from `p` to `light`
    /// crosses, as `model` counts them; `on`, the visible surface, says
    /// which faces `p` lies on (the tie rule, see the module docs).
    pub(super) fn count(
        &self,
        truth: &ModelScene<'_>,
        model: &ModelLight,
        p: Vec3,
        on: Option<&OnSurface>,
        light: Light,
        per_object: &mut [i32],
    ) {
        let l = light.homogeneous();
        let (dir, t_max) = if light.is_point() {
            (l.truncate() - p, 1.0)
        } else {
            (l.truncate(), f32::INFINITY)
        };
        let counts = |t: usize, s: i32| {
            let object = truth.tri_object[t] as usize;
            match model.objects.get(object) {
                Some(Some((robust, _))) if s > 0 || (*robust && s != 0) => Some(object),
                _ => None,
            }
        };
        let lies_on = |t: usize| {
            on.is_some_and(|o| {
                self.set_class[t] == o.class || coplanar(o.plane, &truth.tri_positions[t])
            })
        };
        // the shadow ray's rounding rule: from the visible point, the
        // segment meets nothing on the far side of its face's plane or
        // within the point's rounding
        let start = on.map_or(0.0, |o| segment_start(o.plane, p, dir, l, truth.eye));
        self.bvh.for_each_hit(p, dir, start, t_max, |k, _| {
            let t = self.ids[k as usize] as usize;
            if lies_on(t) {
                return; // below, with the tie rule
            }
            let [a, b, c] = truth.tri_positions[t];
            if let Some(object) = counts(t, orient_light(a, b, c, l)) {
                per_object[object] += 1;
            }
        });
        let Some(on) = on else { return };
        let eye = truth.eye.extend(1.0);
        let mut tie = |t: u32| {
            if !self.counted[t as usize] {
                return;
            }
            let [a, b, c] = truth.tri_positions[t as usize];
            let s = orient_light(a, b, c, l);
            let e = orient_light(a, b, c, eye);
            if s * e < 0 {
                if let Some(object) = counts(t as usize, s) {
                    per_object[object] += 1;
                }
            }
        };
        self.for_each_member(on.class, &mut tie);
        // the other faces in the visible face's plane that the view ray
        // meets at the point: another object's face, an overlapping one
        let (d, t) = on.view;
        let (lo, hi) = (t * (1.0 - COPLANAR_WINDOW), t * (1.0 + COPLANAR_WINDOW));
        self.bvh.for_each_hit(truth.eye, d, lo, hi, |k, _| {
            let s = self.ids[k as usize];
            if self.set_class[s as usize] != on.class
                && coplanar(on.plane, &truth.tri_positions[s as usize])
            {
                tie(s);
            }
        });
    }
}

/// What the count reads of the scene: the eye and, per scene triangle,
/// its object and positions (a borrow of the ground truth's).
pub(super) struct ModelScene<'a> {
    pub(super) eye: Vec3,
    pub(super) tri_object: &'a [u32],
    pub(super) tri_positions: &'a [[Vec3; 3]],
}

/// How far (relative) along the view ray from the visible point a face in
/// its plane may be met and still hold the point: `f32` rounding of the
/// distance.
const COPLANAR_WINDOW: f32 = 1e-5;

impl ModelLight {
    /// The stencil count from the per-object crossings at a point: z-fail
    /// volumes count them, z-pass volumes less the eye's.
    pub(super) fn total(&self, per_object: &[i32]) -> i32 {
        self.objects
            .iter()
            .zip(per_object.iter().zip(&self.eye))
            .map(|(o, (&n, &e))| match o {
                Some((_, true)) => n - e,
                Some((_, false)) => n,
                None => 0,
            })
            .sum()
    }
}
