//! The per-light facing pass over a caster's clusters: one test per
//! cluster ([`Clusters::classify`]'s), the faces of undecided clusters
//! through the per-face kernel, and each cluster's [`ClusterState`] for
//! the clustered silhouette scan. The facing is the full pass's, face for
//! face (`per_mesh/clusters.rs` says why the test never decides wrong).

use crate::light::Light;
use crate::split::{join, PARALLEL_FACES};
use crate::vocabulary::{ClusterState, Facing};
use crate::volume::per_light::facing::{FacingKernel, FacingStats};
use crate::volume::per_mesh::clusters::{ClusterTest, Clusters};

/// Classifies every cluster into `state` (one value per cluster) and
/// computes the facing of every face into `facing`: clusters decided by
/// [`Clusters::classify`] filled, undecided ones face by face — and
/// then given the state [`tally`] finds in their faces, so that
/// `state[c]` is `Lit` (`Behind`) exactly when every face of cluster
/// `c` is, whichever way that was found.
pub(crate) fn cluster_facing(
    clusters: &Clusters,
    kernel: &FacingKernel<'_>,
    light: Light,
    state: &mut Vec<ClusterState>,
    facing: &mut Vec<Facing>,
) -> FacingStats {
    size_outputs(clusters, state, facing);
    let test = ClusterTest::new(light);
    facing_runs(clusters, kernel, &test, 0..clusters.len(), state, facing)
}

/// [`facing_range`] of `range` (states `state`, faces `out`),
/// with `parallel` on a mesh of at least [`PARALLEL_FACES`] faces in
/// chunks of [`CLUSTER_CHUNK`] clusters side by side, each computed as
/// on one core; the counts summed.
fn facing_runs(
    clusters: &Clusters,
    kernel: &FacingKernel<'_>,
    test: &ClusterTest,
    range: std::ops::Range<usize>,
    state: &mut [ClusterState],
    out: &mut [Facing],
) -> FacingStats {
    // one core gains nothing by splitting: it runs the range whole
    if cfg!(feature = "parallel")
        && range.len() > CLUSTER_CHUNK
        && clusters.face_total() >= PARALLEL_FACES
    {
        let offsets = clusters.offsets();
        let mid = range.start + range.len() / 2;
        let split = (offsets[mid] - offsets[range.start]) as usize;
        let (a, b) = out.split_at_mut(split);
        let (sa, sb) = state.split_at_mut(mid - range.start);
        let (x, y) = join(
            || facing_runs(clusters, kernel, test, range.start..mid, sa, a),
            || facing_runs(clusters, kernel, test, mid..range.end, sb, b),
        );
        return FacingStats {
            lit: x.lit + y.lit,
            exact_fallbacks: x.exact_fallbacks + y.exact_fallbacks,
        };
    }
    facing_range(clusters, kernel, test, range, state, out)
}

/// `state` and `facing` sized for one value per cluster and per face.
/// Values kept from an earlier light are not reset: the pass over all
/// clusters writes every one (the clusters' ranges start at face 0 and
/// follow each other), so a reused builder pays no fill per light.
fn size_outputs(clusters: &Clusters, state: &mut Vec<ClusterState>, facing: &mut Vec<Facing>) {
    debug_assert!(clusters.offsets().first().is_none_or(|&s| s == 0));
    state.resize(clusters.len(), ClusterState::Mixed);
    facing.resize(clusters.face_total(), Facing::InPlane);
}

/// [`cluster_facing`] of the clusters `range` only: their states
/// into `state` and their faces' facing into `out` (exactly those
/// clusters' values), the one rule shared by the one-core pass and the
/// `parallel` chunks.
fn facing_range(
    clusters: &Clusters,
    kernel: &FacingKernel<'_>,
    test: &ClusterTest,
    range: std::ops::Range<usize>,
    state: &mut [ClusterState],
    out: &mut [Facing],
) -> FacingStats {
    let offsets = clusters.offsets();
    let (c0, base) = (
        range.start,
        offsets.get(range.start).map_or(0, |&o| o as usize),
    );
    let faces = |c: usize| offsets[c] as usize - base..offsets[c + 1] as usize - base;
    let mut stats = FacingStats::default();
    // runs of undecided clusters go through the per-face test in one
    // call, and then each gets the state of its faces
    let flush = |run: std::ops::Range<usize>,
                 state: &mut [ClusterState],
                 out: &mut [Facing],
                 stats: &mut FacingStats| {
        if run.start < run.end {
            let (s, e) = (offsets[run.start] as usize, offsets[run.end] as usize);
            stats.exact_fallbacks += kernel.write(s..e, &mut out[s - base..e - base]);
            for c in run {
                let (lit, s) = tally(&out[faces(c)]);
                stats.lit += lit;
                state[c - c0] = s;
            }
        }
    };
    let mut run = c0..c0;
    for c in range {
        let s = clusters.decide(test, c);
        state[c - c0] = s;
        let Some(s) = s.uniform() else {
            run.end = c + 1;
            continue;
        };
        flush(run, state, out, &mut stats);
        run = c + 1..c + 1;
        let cluster = &mut out[faces(c)];
        cluster.fill(s);
        if s == Facing::Lit {
            stats.lit += cluster.len();
        }
    }
    flush(run, state, out, &mut stats);
    stats
}

/// The number of lit faces among `faces` (one cluster's), and the
/// cluster's state: `Lit` (`Behind`) when every face is, else `Mixed`
/// (also when every face is in the light's plane, which no
/// skipping rule needs) — in one branch-free pass. Every pair of faces in
/// two clusters with the same `Lit` or `Behind` state has multiplicity 0
/// under either scheme, which is what the clustered silhouette scan skips
/// on.
fn tally(faces: &[Facing]) -> (usize, ClusterState) {
    // u32 counts (a cluster's faces are counted in u32 offsets) pack four
    // to a SIMD register
    let (lit, behind) = faces.iter().fold((0u32, 0u32), |(l, b), &s| {
        (
            l.wrapping_add(u32::from(s == Facing::Lit)),
            b.wrapping_add(u32::from(s == Facing::Behind)),
        )
    });
    let (lit, behind) = (lit as usize, behind as usize);
    let state = match faces.len() {
        0 => ClusterState::Mixed,
        n if lit == n => ClusterState::Lit,
        n if behind == n => ClusterState::Behind,
        _ => ClusterState::Mixed,
    };
    (lit, state)
}

/// Clusters per chunk of the per-light facing pass.
const CLUSTER_CHUNK: usize = 512;
