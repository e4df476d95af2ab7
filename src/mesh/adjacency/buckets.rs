//! The construction's one sorting step: items keyed by a welded vertex
//! (half-edges by their smaller endpoint, faces by their smallest vertex)
//! counting-sorted into one bucket per vertex, then each bucket sorted —
//! linear time, no hashing.
//!
//! The vertex range can be cut into *parts* sorted side by side (feature
//! `parallel`): each part reads every item and keeps those of its own
//! vertices — a parallel counting sort that splits the key range, as a
//! parallel MSD radix sort splits on its first digit. Buckets are
//! laid out by vertex whatever the number of parts, and the items within
//! a bucket are distinct and fully sorted, so the result is the same for
//! one part or many, bit for bit.

use std::ops::Range;

use crate::split::split_lengths;

/// Faces from which the construction splits into parts (with
/// `parallel`); below it one part, as without the feature.
#[cfg(feature = "parallel")]
const PARALLEL_FACES: usize = 1 << 16;

/// How many parts the construction of a mesh of `faces` faces uses: one
/// per worker with `parallel` on a large mesh (at most eight: every part
/// reads every item), else one.
pub(super) fn part_count(faces: usize) -> usize {
    #[cfg(feature = "parallel")]
    if faces >= PARALLEL_FACES {
        return rayon::current_num_threads().clamp(1, 8);
    }
    let _ = faces;
    1
}

/// `parts` consecutive vertex ranges of about equal length covering
/// `0..vertices` (at least one range, possibly empty ones).
pub(super) fn vertex_parts(vertices: usize, parts: usize) -> Vec<Range<u32>> {
    let parts = parts.max(1);
    let at = |p: usize| (vertices as u64 * p as u64 / parts as u64) as u32;
    (0..parts).map(|p| at(p)..at(p + 1)).collect()
}

/// A source of keyed items, visited in the same order on every call.
pub(super) trait Keyed: Sync {
    /// The item stored in a bucket; distinct items of one bucket are
    /// sorted by `Ord`.
    type Item: Copy + Ord + Default + Send + Sync;
    /// Calls `f(vertex, item)` for every item.
    fn each<F: FnMut(u32, Self::Item)>(&self, f: F);
}

/// Items sorted into buckets: `items[offsets[v]..offsets[v + 1]]` are the
/// items of vertex `v`, sorted.
pub(super) struct Buckets<T> {
    pub(super) offsets: Vec<u32>,
    pub(super) items: Vec<T>,
}

impl<T> Buckets<T> {
    /// The range of vertex `v`'s bucket in `items`.
    #[inline]
    pub(super) fn range(&self, v: usize) -> Range<usize> {
        self.offsets[v] as usize..self.offsets[v + 1] as usize
    }

    /// The range in `items` of the buckets of the vertices `part`.
    pub(super) fn range_of(&self, part: &Range<u32>) -> Range<usize> {
        self.offsets[part.start as usize] as usize..self.offsets[part.end as usize] as usize
    }
}

/// Counting sort of the items of `keyed` by vertex (`vertices` of them;
/// items of other vertices are dropped), each bucket then sorted, in the
/// parts `parts` (from [`vertex_parts`]).
pub(super) fn bucket_sort<K: Keyed>(
    keyed: &K,
    vertices: usize,
    parts: &[Range<u32>],
) -> Buckets<K::Item> {
    let mut offsets = vec![0u32; vertices + 1];
    // bucket sizes, each part counting its own vertices (an item below
    // the part's first vertex wraps around to beyond its last)
    let lens = parts.iter().map(|r| r.len());
    for_each_part(
        parts.iter().zip(split_lengths(&mut offsets[1..], lens)),
        |(r, counts)| {
            keyed.each(|v, _| {
                if let Some(c) = counts.get_mut(v.wrapping_sub(r.start) as usize) {
                    *c += 1;
                }
            });
        },
    );
    for v in 0..vertices {
        offsets[v + 1] += offsets[v];
    }
    let mut items = vec![K::Item::default(); offsets[vertices] as usize];
    let item_lens: Vec<usize> = parts
        .iter()
        .map(|r| (offsets[r.end as usize] - offsets[r.start as usize]) as usize)
        .collect();
    let offsets_ref = &offsets;
    for_each_part(
        parts.iter().zip(split_lengths(&mut items, item_lens)),
        |(r, out)| {
            let (s, e) = (r.start as usize, r.end as usize);
            let base = offsets_ref[s];
            let mut cursor: Vec<u32> = offsets_ref[s..e].iter().map(|&o| o - base).collect();
            keyed.each(|v, item| {
                if let Some(c) = cursor.get_mut(v.wrapping_sub(r.start) as usize) {
                    if let Some(slot) = out.get_mut(*c as usize) {
                        *slot = item;
                    }
                    *c += 1;
                }
            });
            drop(cursor);
            for w in offsets_ref[s..=e].windows(2) {
                small_sort(&mut out[(w[0] - base) as usize..(w[1] - base) as usize]);
            }
        },
    );
    Buckets { offsets, items }
}

/// `f` of every part, in order: side by side with `parallel`.
pub(super) fn map_parts<I, R, F>(parts: I, f: F) -> Vec<R>
where
    I: Iterator,
    I::Item: Send,
    R: Send,
    F: Fn(I::Item) -> R + Sync + Send,
{
    #[cfg(feature = "parallel")]
    {
        use rayon::prelude::*;
        let parts: Vec<I::Item> = parts.collect();
        if parts.len() > 1 {
            return parts.into_par_iter().map(f).collect();
        }
        parts.into_iter().map(f).collect()
    }
    #[cfg(not(feature = "parallel"))]
    parts.map(f).collect()
}

/// Runs `f` on every part (see [`map_parts`]).
pub(super) fn for_each_part<I, F>(parts: I, f: F)
where
    I: Iterator,
    I::Item: Send,
    F: Fn(I::Item) + Sync + Send,
{
    map_parts(parts, f);
}

/// Sorts one bucket: insertion sort for the few items of a typical
/// vertex, the standard sort beyond.
fn small_sort<T: Copy + Ord>(v: &mut [T]) {
    if v.len() > 16 {
        v.sort_unstable();
        return;
    }
    for i in 1..v.len() {
        let x = v[i];
        let mut j = i;
        while j > 0 && v[j - 1] > x {
            v[j] = v[j - 1];
            j -= 1;
        }
        v[j] = x;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    struct Pairs(Vec<(u32, u64)>);
    impl Keyed for Pairs {
        type Item = u64;
        fn each<F: FnMut(u32, u64)>(&self, mut f: F) {
            for &(v, x) in &self.0 {
                f(v, x);
            }
        }
    }

    #[test]
    fn parts_give_the_same_buckets() {
        // a few hundred items over 37 vertices, one vertex with many
        let items: Vec<(u32, u64)> = (0..600u64)
            .map(|i| {
                let v = if i % 5 == 0 {
                    7
                } else {
                    (i * 2_654_435_761 % 37) as u32
                };
                (v, (i * 40_503) % 1_000)
            })
            .chain([(99, 5)]) // out of range: dropped
            .collect();
        let keyed = Pairs(items.clone());
        let one = bucket_sort(&keyed, 37, &vertex_parts(37, 1));
        for parts in [2, 3, 8, 40] {
            let many = bucket_sort(&keyed, 37, &vertex_parts(37, parts));
            assert_eq!(one.offsets, many.offsets, "{parts} parts");
            assert_eq!(one.items, many.items, "{parts} parts");
        }
        for v in 0..37 {
            let mut want: Vec<u64> = items.iter().filter(|x| x.0 == v).map(|x| x.1).collect();
            want.sort_unstable();
            assert_eq!(one.items[one.range(v as usize)], want[..], "vertex {v}");
        }
        assert_eq!(one.items.len(), 600);
    }

    #[test]
    fn vertex_parts_cover_the_range() {
        for (n, p) in [(0, 1), (5, 8), (1000, 3), (7, 0)] {
            let parts = vertex_parts(n, p);
            assert_eq!(parts.len(), p.max(1));
            assert_eq!(parts[0].start, 0);
            assert_eq!(parts[parts.len() - 1].end as usize, n);
            assert!(parts.windows(2).all(|w| w[0].end == w[1].start));
        }
    }
}
