//! Work split over both cores (feature `parallel`, rayon), the one place
//! for the rules the stages share: from what size a mesh's per-light pass
//! runs side by side ([`PARALLEL_FACES`]), when a map over a slice does,
//! and how a slice is cut into consecutive parts of given lengths (so that
//! parts can be written side by side without sharing).
//!
//! Every stage that splits (planes and bounds in
//! `volume/per_mesh/clusters.rs`, the facing pass in
//! `volume/per_light/cluster_facing.rs`, the silhouette scan in
//! `volume/per_light/silhouette.rs`, the caps in
//! `volume/per_light/caps/chunked.rs`, the adjacency's buckets) cuts its
//! input into contiguous chunks and concatenates their results in order
//! (rayon's fork–join: Blumofe and Leiserson's work stealing, as in Cilk),
//! so every output is bit-identical to the single-threaded one.

/// Meshes with fewer faces run the per-light pass (facing, silhouette,
/// caps) on one core: the one threshold every stage's chunked form reads.
pub const PARALLEL_FACES: usize = 1 << 17;

/// `(a(), b())`, side by side with `parallel` (rayon's `join`), one after
/// the other without: the one fork every stage splits its work with.
pub(crate) fn join<A, B, RA, RB>(a: A, b: B) -> (RA, RB)
where
    A: FnOnce() -> RA + Send,
    B: FnOnce() -> RB + Send,
    RA: Send,
    RB: Send,
{
    #[cfg(feature = "parallel")]
    return rayon::join(a, b);
    #[cfg(not(feature = "parallel"))]
    (a(), b())
}

/// Slices from which [`map_slice`] runs side by side (with `parallel`).
#[cfg(feature = "parallel")]
const PARALLEL_ITEMS: usize = 1 << 15;

/// `v` mapped by `f`, in order (side by side with `parallel` on a slice
/// of at least 32,768 items; the result is the same either way).
pub(crate) fn map_slice<T, U, F>(v: &[T], f: F) -> Vec<U>
where
    T: Sync,
    U: Send,
    F: Fn(&T) -> U + Sync + Send,
{
    map_indexed(v, |_, x| f(x))
}

/// [`map_slice`] with each item's index: `f(i, &v[i])`.
pub(crate) fn map_indexed<T, U, F>(v: &[T], f: F) -> Vec<U>
where
    T: Sync,
    U: Send,
    F: Fn(usize, &T) -> U + Sync + Send,
{
    #[cfg(feature = "parallel")]
    if v.len() >= PARALLEL_ITEMS {
        use rayon::prelude::*;
        return v
            .par_iter()
            .enumerate()
            .with_min_len(PARALLEL_ITEMS / 4)
            .map(|(i, x)| f(i, x))
            .collect();
    }
    v.iter().enumerate().map(|(i, x)| f(i, x)).collect()
}

/// `s` cut into consecutive slices of the lengths `lens` (a length beyond
/// what is left gets what is left).
pub(crate) fn split_lengths<T>(
    mut s: &mut [T],
    lens: impl IntoIterator<Item = usize>,
) -> Vec<&mut [T]> {
    lens.into_iter()
        .map(|n| {
            let n = n.min(s.len());
            let (head, tail) = std::mem::take(&mut s).split_at_mut(n);
            s = tail;
            head
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lengths_cut_in_order_and_stop_at_the_end() {
        let mut v: Vec<u32> = (0..10).collect();
        let parts = split_lengths(&mut v, [3, 0, 4, 9]);
        let got: Vec<Vec<u32>> = parts.into_iter().map(|p| p.to_vec()).collect();
        assert_eq!(
            got,
            [vec![0, 1, 2], vec![], vec![3, 4, 5, 6], vec![7, 8, 9]]
        );
    }

    #[test]
    fn map_slice_keeps_the_order() {
        let v: Vec<u64> = (0..100_000).collect();
        let doubled = map_slice(&v, |x| 2 * x);
        assert!(doubled.iter().enumerate().all(|(i, &x)| x == 2 * i as u64));
        let shifted = map_indexed(&v, |i, &x| x + i as u64);
        assert!(shifted.iter().enumerate().all(|(i, &x)| x == 2 * i as u64));
    }
}
