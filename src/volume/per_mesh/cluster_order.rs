//! The cluster order: faces sorted by the Morton code of their centroid,
//! with the dominant axis and sign of their normal inserted below a coarse
//! octree level, and cut into clusters of at most
//! [`CLUSTER_FACES`] faces that never cross a coarse
//! cell or a normal bin (the "Grouping" of the [`super`] module docs).

use glam::Vec3;

/// The most faces a cluster holds.
pub const CLUSTER_FACES: usize = 128;

/// Spreads the low 9 bits of `x` to every third bit.
fn spread3(x: u32) -> u32 {
    let mut x = x & 0x1ff;
    x = (x | (x << 16)) & 0x0300_00ff;
    x = (x | (x << 8)) & 0x0300_f00f;
    x = (x | (x << 4)) & 0x030c_30c3;
    x = (x | (x << 2)) & 0x0924_9249;
    x
}

/// The cluster order of `triangles` (ids into `positions`):
/// `(order, offsets)` where caster face `i` is input face `order[i]` and
/// cluster `c` holds caster faces `offsets[c]..offsets[c + 1]`.
///
/// An exact weld leaves the order as it is, so [`crate::Caster::new`]
/// computes it on the input mesh beside the weld: the weld changes no
/// coordinate but the sign of a zero, and a zero's sign changes neither
/// the bounds' extent, nor a non-zero sum or product, nor a quantised
/// centroid (a zero quantises to cell 0 either way), nor a normal's
/// magnitudes or its `< 0` bin — every key is the same.
pub(crate) fn cluster_order(positions: &[Vec3], triangles: &[[u32; 3]]) -> (Vec<u32>, Vec<u32>) {
    let at = |i: u32| positions.get(i as usize).copied().unwrap_or(Vec3::ZERO);
    let (mut lo, mut hi) = (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY));
    for p in positions {
        lo = lo.min(*p);
        hi = hi.max(*p);
    }
    let extent = (hi - lo).max_element();
    let scale = if extent > 0.0 && extent.is_finite() {
        511.0 / extent
    } else {
        0.0
    };
    // Coarse cells holding a few clusters' worth of faces each (a surface
    // meets about 4^level cells of an octree level), then the normal bin,
    // then the fine Morton order: clusters never cross a cell or a bin.
    let cells = (triangles.len() / (2 * CLUSTER_FACES)).max(1);
    let level = ((cells as f64).log(4.0).round() as u32).clamp(1, 8);
    let fine = 3 * (9 - level);
    let fine_mask = (1u32 << fine) - 1;
    // the centroid's division by 3 folded into the scale, the 9-bit
    // spread looked up
    let (scale3, lo3) = (scale / 3.0, lo * 3.0);
    let spread: Vec<u32> = (0..512).map(spread3).collect();
    let key = |f: usize, t: &[u32; 3]| -> u64 {
        let (a, b, c) = (at(t[0]), at(t[1]), at(t[2]));
        let n = (b - a).cross(c - a);
        let m = n.abs();
        let axis = if m.x >= m.y && m.x >= m.z {
            0
        } else if m.y >= m.z {
            1
        } else {
            2
        };
        let bin = 2 * axis as u32 + u32::from(n[axis] < 0.0);
        // NaN and out-of-range coordinates quantise into 0..=511 (`min`
        // picks the number, `as` saturates)
        let q = ((a + b + c - lo3) * scale3)
            .min(Vec3::splat(511.0))
            .as_uvec3()
            .min(glam::UVec3::splat(511));
        let sp = |x: u32| spread.get(x as usize).copied().unwrap_or(0);
        let morton = sp(q.x) | sp(q.y) << 1 | sp(q.z) << 2;
        let k = (morton >> fine) << (fine + 3) | bin << fine | (morton & fine_mask);
        (k as u64) << 32 | f as u64
    };
    let keys = crate::split::map_indexed(triangles, key);
    let sorted = radix_sort_keys(keys);
    let mut order = Vec::with_capacity(sorted.len());
    let mut offsets = vec![0u32];
    let mut bin = u64::MAX;
    for (i, k) in sorted.iter().enumerate() {
        // the cell and the bin
        let b = k >> (32 + fine);
        let len = i as u32 - offsets[offsets.len() - 1];
        if i > 0 && (b != bin || len as usize == CLUSTER_FACES) {
            offsets.push(i as u32);
        }
        bin = b;
        order.push(*k as u32);
    }
    if !order.is_empty() {
        offsets.push(order.len() as u32);
    }
    (order, offsets)
}

/// Stable LSD radix sort of `(30-bit key << 32 | payload)` values by key:
/// two counting passes of 15 bits.
fn radix_sort_keys(mut keys: Vec<u64>) -> Vec<u64> {
    let mut tmp = vec![0u64; keys.len()];
    for shift in [32u32, 47] {
        let digit = |k: u64| ((k >> shift) & 0x7fff) as usize;
        let mut count = vec![0u32; 1 << 15];
        for &k in &keys {
            count[digit(k)] += 1;
        }
        let mut sum = 0;
        for c in &mut count {
            let n = *c;
            *c = sum;
            sum += n;
        }
        for &k in &keys {
            let d = digit(k);
            tmp[count[d] as usize] = k;
            count[d] += 1;
        }
        std::mem::swap(&mut keys, &mut tmp);
    }
    keys
}

/// The cluster of each face, from cluster offsets.
pub(crate) fn face_clusters(offsets: &[u32]) -> Vec<u32> {
    let mut out = Vec::with_capacity(offsets.last().copied().unwrap_or(0) as usize);
    for (c, w) in offsets.windows(2).enumerate() {
        out.resize(w[1] as usize, c as u32);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn morton_spread_interleaves() {
        assert_eq!(spread3(0b111), 0b1001001);
        assert_eq!(spread3(0x1ff).count_ones(), 9);
    }

    #[test]
    fn radix_sort_is_stable_and_sorted() {
        let keys: Vec<u64> = (0..1000u64).map(|i| ((i * 7919) % 37) << 32 | i).collect();
        let s = radix_sort_keys(keys.clone());
        let mut expect = keys;
        expect.sort();
        assert_eq!(s, expect);
    }

    /// `Caster::new` orders the input mesh's faces: the order must be
    /// the welded mesh's. A soup around the origin whose copies of a
    /// vertex differ in the signs of their zeros (the weld keeps +0.0),
    /// with zero-area and axis-aligned faces, on every sign pattern.
    #[test]
    fn the_order_of_a_soup_is_the_order_of_its_weld() {
        let signed = |v: f32, neg: bool| if v == 0.0 && neg { -0.0 } else { v };
        let mut positions = Vec::new();
        let mut triangles = Vec::new();
        let grid = [-1.0f32, 0.0, 1.0];
        for (n, (&x, &y)) in grid
            .iter()
            .flat_map(|x| grid.iter().map(move |y| (x, y)))
            .enumerate()
        {
            for k in 0..6u32 {
                let flip = |bit: u32| (n as u32 * 7 + k) >> bit & 1 == 1;
                let p = |dx: f32, dy: f32, z: f32, b: u32| {
                    Vec3::new(
                        signed(x + dx, flip(b)),
                        signed(y + dy, flip(b + 1)),
                        signed(z, flip(b + 2)),
                    )
                };
                let base = positions.len() as u32;
                positions.extend([
                    p(0.0, 0.0, 0.0, 0),
                    p(1.0, 0.0, 0.0, 1),
                    p(0.0, 1.0, 0.0, 2),
                ]);
                // a vertical face, and a zero-area one
                positions.extend([
                    p(0.0, 0.0, 0.0, 3),
                    p(1.0, 0.0, 0.0, 1),
                    p(0.0, 0.0, 1.0, 0),
                ]);
                positions.extend([
                    p(0.0, 0.0, 0.0, 2),
                    p(0.0, 0.0, 0.0, 3),
                    p(1.0, 0.0, 0.0, 0),
                ]);
                triangles.extend([
                    [base, base + 1, base + 2],
                    [base + 3, base + 4, base + 5],
                    [base + 6, base + 7, base + 8],
                ]);
            }
        }
        assert!(positions
            .iter()
            .any(|p| p.x.to_bits() == (-0.0f32).to_bits()));
        let weld = crate::mesh::weld::weld_exact(&positions);
        assert!(weld.positions.len() < positions.len());
        let welded = weld.apply(&triangles);
        assert_eq!(
            cluster_order(&positions, &triangles),
            cluster_order(&weld.positions, &welded)
        );
    }
}
