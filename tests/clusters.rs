//! The clustered scan and refits give the full scan's output bit for bit,
//! and refitted volumes stay watertight.

// Property tests: they need the `proptest` feature, which the repository's
// self dev-dependency turns on (a published crate's `cargo test` skips this
// file; `cargo test --features proptest,test-hooks` runs it).
#![cfg(feature = "proptest")]

use glam::Vec3;
use proptest::prelude::*;
use shadow_volume::predicates::is_zero_area;
use shadow_volume::volume::{Caps, ClusterState, PoseError, Scan};
use shadow_volume::{
    mesh::shapes, strategies, watertight, Caster, Facing, Light, Mesh, Precision, Scheme,
    VolumeBuilder, VolumeOptions,
};

const PRECISIONS: [Precision; 3] = [Precision::Fast, Precision::Exact, Precision::F64];

/// Builds with both scans and every option; fails on the first difference.
/// Returns how many clusters one test decided (over all lights).
fn assert_scans_agree(caster: &Caster, lights: &[Light]) -> Result<usize, TestCaseError> {
    let (mut a, mut b) = (VolumeBuilder::new(), VolumeBuilder::new());
    let mut decided = 0;
    for &light in lights {
        for precision in PRECISIONS {
            for scheme in [Scheme::Auto, Scheme::Robust, Scheme::Closed] {
                for caps in [Caps::Both, Caps::None] {
                    let o = VolumeOptions::DEFAULT
                        .with_precision(precision)
                        .with_scheme(scheme)
                        .with_caps(caps);
                    let clustered = a.build_buffers(caster, light, &o.with_scan(Scan::Clusters));
                    let full = b.build_buffers(caster, light, &o.with_scan(Scan::Full));
                    prop_assert_eq!(a.facing(), b.facing(), "facing, {:?} {:?}", light, o);
                    prop_assert_eq!(a.silhouette(), b.silhouette(), "silhouette, {:?}", o);
                    prop_assert_eq!(&clustered, &full, "buffers and stats, {:?} {:?}", light, o);
                    // a cluster is Lit (Behind) exactly when all its faces are
                    let cl = caster.clusters();
                    for (c, &s) in a.cluster_states().iter().enumerate() {
                        let faces = &a.facing()[cl.faces(c)];
                        let all = |x: Facing| !faces.is_empty() && faces.iter().all(|&f| f == x);
                        let expect = if all(Facing::Lit) {
                            ClusterState::Lit
                        } else if all(Facing::Behind) {
                            ClusterState::Behind
                        } else {
                            ClusterState::Mixed
                        };
                        prop_assert_eq!(s, expect, "state of cluster {}, {:?} {:?}", c, light, o);
                    }
                    decided += a
                        .cluster_states()
                        .iter()
                        .filter(|&&s| s != ClusterState::Mixed)
                        .count();
                }
            }
        }
    }
    Ok(decided)
}

fn lights() -> impl Strategy<Value = Vec<Light>> {
    prop::collection::vec(strategies::light(), 1..4)
}

/// The hard cases, from the mesh under test and not left to chance (random
/// lights rarely land on a face's plane, where a cluster's bound must
/// leave the cluster undecided): for faces spread over the mesh, point
/// lights on a vertex, on an edge's midpoint, inside the face, and in its
/// plane beyond it.
fn hard_lights(mesh: &Mesh) -> Vec<Light> {
    let (p, t) = (mesh.positions(), mesh.triangles());
    let mut out = Vec::new();
    for k in [0, t.len() / 3, 2 * t.len() / 3] {
        let Some(&[a, b, c]) = t.get(k) else { continue };
        let [a, b, c] = [a, b, c].map(|i| p[i as usize]);
        let centre = (a + b + c) / 3.0;
        for l in [a, (a + b) * 0.5, centre, a + (a - centre) * 2.0] {
            out.extend(Light::point(l));
        }
    }
    out
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    #[test]
    fn clustered_scan_is_the_full_scan(mesh in strategies::clustered_mesh(), mut lights in lights()) {
        let caster = Caster::new(&mesh);
        lights.extend(hard_lights(&mesh));
        assert_scans_agree(&caster, &lights)?;
    }

    #[test]
    fn clustered_scan_is_the_full_scan_on_small_soups(mesh in strategies::any_shape(), mut lights in lights()) {
        lights.extend(hard_lights(&mesh));
        assert_scans_agree(&Caster::new(&mesh), &lights)?;
    }

    #[test]
    fn refitted_volumes_are_the_full_scan_and_watertight(
        (mesh, pose) in strategies::clustered_mesh().prop_flat_map(|m| {
            let p = strategies::pose(&m, 0.02);
            (Just(m), p)
        }),
        lights in lights(),
    ) {
        let mut caster = Caster::new(&mesh);
        caster.set_positions(&pose).unwrap();
        assert_scans_agree(&caster, &lights)?;
        // zero-area faces of the pose face every light InPlane
        let adj = caster.adjacency();
        let pos = adj.positions();
        let mut b = VolumeBuilder::new();
        for &light in &lights {
            for precision in PRECISIONS {
                let o = VolumeOptions::DEFAULT.with_precision(precision);
                b.classify(&caster, light, precision, Scheme::Auto);
                for (f, t) in adj.triangles().iter().enumerate() {
                    if is_zero_area(pos[t[0] as usize], pos[t[1] as usize], pos[t[2] as usize]) {
                        prop_assert_eq!(b.facing()[f], Facing::InPlane, "face {}", f);
                    }
                }
                if let Ok(v) = b.build_buffers(&caster, light, &o) {
                    let report = watertight::check_closed(&v.positions, &v.indices);
                    prop_assert!(report.is_watertight(), "{:?} {:?}: {:?}", light, o, report);
                }
            }
        }
    }

    #[test]
    fn refit_to_a_pose_is_a_fresh_caster_of_that_pose(
        mesh in strategies::clustered_mesh(),
        light in strategies::light(),
    ) {
        // a smooth, injective pose keeps the weld, so both casters have
        // the same topology: the same volume as a set of triangles
        let posed: Vec<Vec3> = mesh
            .positions()
            .iter()
            .map(|p| Vec3::new(p.x * 1.25, p.y + 0.125 * p.x, p.z * 0.75 + 0.5))
            .collect();
        let mut refit = Caster::new(&mesh);
        refit.set_positions(&posed).unwrap();
        let fresh = Caster::new(&Mesh::new(posed, mesh.triangles().to_vec()).unwrap());
        prop_assume!(fresh.adjacency().vertex_count() == refit.adjacency().vertex_count());
        let o = VolumeOptions::DEFAULT;
        let a = VolumeBuilder::new().build_buffers(&refit, light, &o);
        let b = VolumeBuilder::new().build_buffers(&fresh, light, &o);
        match (a, b) {
            (Ok(a), Ok(b)) => {
                prop_assert_eq!(canonical(&a.positions, &a.indices), canonical(&b.positions, &b.indices));
                prop_assert_eq!(a.stats, b.stats);
            }
            (a, b) => prop_assert_eq!(a.is_err(), b.is_err()),
        }
    }
}

/// The volume as a sorted list of triangles of coordinates, each rotated
/// to start at its smallest vertex (order- and numbering-free).
fn canonical(positions: &[[f32; 4]], indices: &[u32]) -> Vec<[[u32; 4]; 3]> {
    let key = |i: u32| positions[i as usize].map(f32::to_bits);
    let mut t: Vec<[[u32; 4]; 3]> = indices
        .chunks_exact(3)
        .map(|c| {
            let v = [key(c[0]), key(c[1]), key(c[2])];
            let m = (0..3).min_by_key(|&k| v[k]).unwrap_or(0);
            [v[m], v[(m + 1) % 3], v[(m + 2) % 3]]
        })
        .collect();
    t.sort_unstable();
    t
}

#[test]
fn clusters_decide_most_of_a_large_torus() {
    let caster = Caster::new(&shapes::wavy_torus(Vec3::ZERO, 2.0, 0.6, 128, 64, 0.1, 4));
    let light = Light::point(Vec3::new(3.0, 4.0, 8.0)).unwrap();
    let decided = assert_scans_agree(&caster, &[light]).unwrap();
    // 3 precisions (F64 decides none) × 3 schemes × 2 caps
    let per_build = decided / 12;
    assert!(
        per_build * 2 > caster.clusters().len(),
        "{per_build} of {} clusters decided",
        caster.clusters().len()
    );
}

#[test]
fn set_positions_rejects_bad_poses_and_changes_nothing() {
    let mesh = shapes::torus(Vec3::ZERO, 2.0, 0.5, 16, 8);
    let mut caster = Caster::new(&mesh);
    let before = caster.planes().planes().to_vec();
    assert_eq!(
        caster.set_positions(&mesh.positions()[1..]),
        Err(PoseError::WrongLength {
            expected: 128,
            found: 127
        })
    );
    let mut bad = mesh.positions().to_vec();
    bad[77].y = f32::NAN;
    assert_eq!(
        caster.set_positions(&bad),
        Err(PoseError::NonFinite { vertex: 77 })
    );
    bad[77].y = f32::INFINITY;
    assert_eq!(
        caster.set_welded_positions(&bad),
        Err(PoseError::NonFinite { vertex: 77 })
    );
    assert_eq!(caster.planes().planes(), &before[..]);
    // the bind pose again: the same planes as at construction
    caster.set_positions(mesh.positions()).unwrap();
    assert_eq!(caster.planes().planes(), &before[..]);
}

#[test]
fn a_pose_that_collapses_everything_casts_nothing() {
    let mesh = shapes::icosphere(Vec3::ZERO, 1.0, 2);
    let mut caster = Caster::new(&mesh);
    caster
        .set_positions(&vec![Vec3::ONE; mesh.positions().len()])
        .unwrap();
    assert_eq!(caster.bounds(), None);
    let light = Light::point(Vec3::new(0.0, 0.0, 5.0)).unwrap();
    for precision in PRECISIONS {
        let v = VolumeBuilder::new()
            .build_buffers(
                &caster,
                light,
                &VolumeOptions::DEFAULT.with_precision(precision),
            )
            .unwrap();
        assert_eq!(v.stats.triangles, 0, "{precision:?}");
    }
}

#[test]
fn face_order_maps_caster_faces_to_input_faces() {
    let mesh = shapes::wavy_torus(Vec3::ZERO, 2.0, 0.6, 32, 16, 0.2, 3);
    let caster = Caster::new(&mesh);
    let adj = caster.adjacency();
    let remap = &adj.weld().remap;
    for (i, &f) in caster.face_order().iter().enumerate() {
        let t = mesh.triangles()[f as usize].map(|v| remap[v as usize]);
        assert_eq!(adj.triangles()[i], t);
    }
}

/// With `parallel`, a mesh above the threshold runs the per-light pass on
/// all cores: the output is the single-threaded full scan's, bit for bit.
#[cfg(feature = "parallel")]
#[test]
fn parallel_pass_and_many_lights_are_the_single_threaded_output() {
    use shadow_volume::volume::{build_lights, LightBatch, PARALLEL_FACES};
    let mesh = shapes::wavy_torus(Vec3::ZERO, 2.0, 0.6, 288, 240, 0.1, 6);
    assert!(mesh.triangles().len() >= PARALLEL_FACES);
    let mut caster = Caster::new(&mesh);
    let mut batch = LightBatch::default();
    let lights: Vec<Light> = [
        Light::point(Vec3::new(3.0, 4.0, 8.0)),
        Light::point(Vec3::ZERO),
        Light::directional(Vec3::new(0.2, -0.4, 1.0)),
    ]
    .into_iter()
    .map(Result::unwrap)
    .collect();
    for pose in [false, true] {
        if pose {
            let bent: Vec<Vec3> = mesh
                .positions()
                .iter()
                .map(|p| *p + Vec3::Z * 0.1 * p.x * p.x)
                .collect();
            caster.set_positions(&bent).unwrap();
        }
        assert_scans_agree(&caster, &lights).unwrap();
        let many = build_lights(&caster, &lights, &VolumeOptions::DEFAULT);
        // a batch kept from the last pose: its slots are rebuilt in place
        let stats = batch.build(&caster, &lights, &VolumeOptions::DEFAULT);
        for (i, (l, v)) in lights.iter().zip(many).enumerate() {
            let one = VolumeBuilder::new().build_buffers(
                &caster,
                *l,
                &VolumeOptions::DEFAULT.with_scan(Scan::Full),
            );
            assert_eq!(v, one);
            let one = one.unwrap();
            assert_eq!(stats[i].as_ref().ok(), Some(&one.stats));
            assert_eq!(batch.buffers(i), Some(&one.buffers));
        }
    }
}

/// The bits of a caster's face planes.
#[cfg(feature = "parallel")]
fn plane_bits(c: &Caster) -> Vec<u32> {
    c.planes()
        .planes()
        .iter()
        .flat_map(|p| p.map(f32::to_bits))
        .collect()
}

/// `f` run in a rayon pool of `threads` workers.
#[cfg(feature = "parallel")]
fn on_workers<T: Send>(threads: usize, f: impl FnOnce() -> T + Send) -> T {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
        .install(f)
}

/// `Caster::new` on four workers — the half-edge and duplicate sorts cut
/// into four vertex ranges, the planes, fans and report side by side —
/// builds the one-worker caster exactly: a torus large enough to split,
/// with repeated faces, a face drawn both ways (non-manifold edges) and a
/// degenerate face added.
#[cfg(feature = "parallel")]
#[test]
fn parallel_caster_new_is_the_one_thread_caster() {
    let mut mesh = shapes::wavy_torus(Vec3::ZERO, 2.0, 0.6, 288, 240, 0.1, 6);
    let t = mesh.triangles().to_vec();
    let extra: Vec<[u32; 3]> = vec![
        t[5],
        t[70_000],
        [t[9][0], t[9][2], t[9][1]],
        [t[3][0], t[3][0], t[3][1]],
    ];
    let mut all = t;
    all.extend(extra);
    mesh = Mesh::new(mesh.positions().to_vec(), all).unwrap();
    let build_on = |threads: usize| on_workers(threads, || Caster::new(&mesh));
    let (one, four) = (build_on(1), build_on(4));
    assert_eq!(
        format!("{:?}", one.adjacency()),
        format!("{:?}", four.adjacency())
    );
    assert_eq!(one.adjacency().duplicate_count(), 2);
    assert_eq!(one.adjacency().degenerate_count(), 1);
    assert!(one.report().nonmanifold_edges > 0);
    assert_eq!(one.report(), four.report());
    assert_eq!(one.face_order(), four.face_order());
    assert_eq!(plane_bits(&one), plane_bits(&four));
    assert_eq!(
        format!("{:?}", one.edge_faces()),
        format!("{:?}", four.edge_faces())
    );
    assert_eq!(
        format!("{:?}", one.clusters()),
        format!("{:?}", four.clusters())
    );
}

/// With `parallel`, a refit split into runs of clusters over four workers
/// computes every plane and every cluster bound exactly as one worker
/// does (a wrong split offset would move planes or bounds).
#[cfg(feature = "parallel")]
#[test]
fn parallel_refit_is_the_one_thread_refit() {
    let mesh = shapes::wavy_torus(Vec3::ZERO, 2.0, 0.6, 288, 240, 0.1, 6);
    let bent: Vec<Vec3> = mesh
        .positions()
        .iter()
        .map(|p| *p + Vec3::Z * 0.1 * p.x * p.x)
        .collect();
    let refit_on = |threads: usize| {
        on_workers(threads, || {
            let mut c = Caster::new(&mesh);
            c.set_positions(&bent).unwrap();
            c
        })
    };
    let (one, four) = (refit_on(1), refit_on(4));
    assert_eq!(plane_bits(&one), plane_bits(&four));
    assert_eq!(
        format!("{:?}", one.clusters()),
        format!("{:?}", four.clusters())
    );
    assert_eq!(one.bounds(), four.bounds());
    // and the bent pose's caster is not the bind pose's
    assert_ne!(plane_bits(&one), plane_bits(&Caster::new(&mesh)));
}

#[test]
fn huge_coordinates_where_f32_planes_overflow_agree_too() {
    for scale in [1e12f32, 1e17, 1e18] {
        let mesh = shapes::wavy_torus(Vec3::ZERO, 2.0, 0.6, 48, 24, 0.1, 3);
        let big: Vec<Vec3> = mesh.positions().iter().map(|p| *p * scale).collect();
        let mesh = Mesh::new(big, mesh.triangles().to_vec()).unwrap();
        let lights = [
            Light::point(Vec3::new(3.0, 4.0, 9.0) * scale).unwrap(),
            Light::point(Vec3::new(3.0, 4.0, 9.0) * 1e20).unwrap(),
            Light::directional(Vec3::new(1e30, 2e30, -3e30)).unwrap(),
        ];
        assert_scans_agree(&Caster::new(&mesh), &lights).unwrap();
    }
}

/// An adjacency built by hand from a weld (public fields) may name
/// vertices that do not exist: those faces are degenerate. A caster from
/// it computes every other face's plane, in the bind pose and after a
/// refit, and never reads a position out of range (the planes are computed
/// four faces at a time, so such a face sits among valid ones here).
#[test]
fn out_of_range_vertex_ids_are_degenerate_faces_not_panics() {
    let positions = vec![
        Vec3::ZERO,
        Vec3::X,
        Vec3::Y,
        Vec3::new(1.0, 1.0, 0.5),
        Vec3::new(0.3, 0.2, 1.0),
    ];
    let weld = shadow_volume::mesh::Weld {
        remap: (0..5).collect(),
        positions: positions.clone(),
    };
    let tris = vec![
        [0, 1, 2],
        [1, 3, 2],
        [0, 2, 99],
        [2, 3, 4],
        [0, 4, 1],
        [7, 8, u32::MAX],
        [1, 4, 3],
    ];
    let bad = [false, false, true, false, false, true, false];
    let mut caster = Caster::from_adjacency(shadow_volume::Adjacency::from_welded(weld, tris));
    let check = |caster: &Caster| {
        for (f, &input) in caster.face_order().iter().enumerate() {
            let planes = caster.planes();
            assert_eq!(planes.is_degenerate(f), bad[input as usize], "face {input}");
            assert_eq!(
                planes.planes()[f] == [0.0; 4],
                bad[input as usize],
                "face {input}"
            );
        }
        let light = Light::point(Vec3::new(0.4, 0.3, 5.0)).unwrap();
        let mut out = shadow_volume::volume::VolumeBuffers::default();
        VolumeBuilder::new()
            .build(caster, light, &VolumeOptions::DEFAULT, &mut out)
            .unwrap();
    };
    check(&caster);
    let bent: Vec<Vec3> = positions.iter().map(|p| *p + Vec3::Z * p.x).collect();
    caster.set_positions(&bent).unwrap();
    check(&caster);
    // no vertex at all: every face degenerate, an empty volume
    let none = shadow_volume::Adjacency::from_welded(
        shadow_volume::mesh::Weld::default(),
        vec![[0, 1, 2]; 6],
    );
    let mut caster = Caster::from_adjacency(none);
    assert!((0..6).all(|f| caster.planes().is_degenerate(f)));
    caster.set_positions(&[]).unwrap();
    let light = Light::point(Vec3::new(0.4, 0.3, 5.0)).unwrap();
    let volume = VolumeBuilder::new()
        .build_buffers(&caster, light, &VolumeOptions::DEFAULT)
        .unwrap();
    assert!(volume.buffers.indices.is_empty());
}

/// With `parallel`, the caps of a mesh above the threshold are written
/// straight into `VolumeBuffers` by chunks on all cores, numbering the
/// vertices by first use as one core does: the buffers, stats and errors
/// are those of the per-triangle sink path (reached here through a sink
/// that is not `VolumeBuffers`: two winding inversions), for both
/// schemes, point and directional lights, on four workers (and on one,
/// where the builder takes the sink path itself) — a vertex numbered by
/// the wrong chunk, a triple at the wrong place or a reversed run at the
/// wrong offset would show.
#[cfg(feature = "parallel")]
#[test]
fn parallel_caps_are_the_per_triangle_sink_output() {
    use shadow_volume::volume::PARALLEL_FACES;
    use shadow_volume::volume::{InvertWinding, VolumeBuffers};
    use shadow_volume::{Mesh, Scheme};
    let mesh = shapes::wavy_torus(Vec3::ZERO, 2.0, 0.6, 288, 240, 0.1, 6);
    assert!(mesh.triangles().len() >= PARALLEL_FACES);
    let caster = Caster::new(&mesh);
    let lights: Vec<Light> = [
        Light::point(Vec3::new(3.0, 4.0, 8.0)),
        Light::point(Vec3::new(2.0, 0.0, 0.0)),
        Light::directional(Vec3::new(0.2, -0.4, 1.0)),
    ]
    .into_iter()
    .map(Result::unwrap)
    .collect();
    // far out, near f32::MAX, lit from as far as a point light may be
    // (2^100: no extrusion overflows any more, so the output, not an
    // error, must be the same)
    let huge = Mesh::from_slices(
        &mesh
            .positions()
            .iter()
            .map(|p| (*p * 1.1e38).to_array())
            .collect::<Vec<_>>(),
        mesh.triangles().as_flattened(),
    )
    .unwrap();
    let huge_caster = Caster::new(&huge);
    let far_light =
        Light::point(Vec3::new(-shadow_volume::MAX_POINT_COORDINATE, 0.1, 0.2)).unwrap();
    for threads in [1, 4] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        let mut cases: Vec<(&Caster, Light, Scheme)> = Vec::new();
        for &l in &lights {
            for scheme in [Scheme::Closed, Scheme::Robust] {
                cases.push((&caster, l, scheme));
            }
        }
        cases.push((&huge_caster, far_light, Scheme::Closed));
        let mut builder = VolumeBuilder::new();
        for (c, light, scheme) in cases {
            let options = VolumeOptions::DEFAULT.with_scheme(scheme);
            let (mut direct, mut through) = (VolumeBuffers::default(), VolumeBuffers::default());
            let (a, b) = pool.install(|| {
                let a = builder.build(c, light, &options, &mut direct);
                let b = builder.build(
                    c,
                    light,
                    &options,
                    &mut InvertWinding(&mut InvertWinding(&mut through)),
                );
                (a, b)
            });
            assert_eq!(a, b, "{threads} threads, {light:?}, {scheme:?}");
            assert_eq!(direct, through, "{threads} threads, {light:?}, {scheme:?}");
            let s = a.unwrap_or_else(|e| panic!("{light:?}, {scheme:?}: {e}"));
            assert!(s.light_cap_triangles > 0);
            assert!(direct
                .positions
                .iter()
                .all(|p| p.iter().all(|c| c.is_finite())));
            if scheme == Scheme::Robust {
                assert!(!direct.reversed_light_cap.is_empty());
            }
        }
    }
}

#[cfg(feature = "parallel")]
proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// The parallel cap writer in chunks of a few faces (a test hook: on
    /// small meshes, so that vertices shared across chunks, chunks without
    /// cap faces, the robust scheme's second run, a directional light's
    /// shared vertex at infinity and `Fast`'s light-at-vertex errors all
    /// occur) on three workers: buffers, stats and errors are the
    /// per-triangle sink path's.
    #[test]
    fn parallel_caps_in_small_chunks_are_the_sink_path(
        mesh in prop_oneof![strategies::clustered_mesh(), strategies::any_shape()],
        lights in lights(),
        chunk in 1usize..40,
    ) {
        use shadow_volume::volume::{InvertWinding, VolumeBuffers};
        let caster = Caster::new(&mesh);
        let pool = rayon::ThreadPoolBuilder::new().num_threads(3).build().unwrap();
        let (mut split, mut sink) = (VolumeBuilder::new(), VolumeBuilder::new());
        split.split_caps_in_chunks_of(chunk);
        for &light in &lights {
            for precision in [Precision::Fast, Precision::Exact] {
                for scheme in [Scheme::Closed, Scheme::Robust] {
                    let o = VolumeOptions::DEFAULT.with_precision(precision).with_scheme(scheme);
                    let (mut a, mut b) = (VolumeBuffers::default(), VolumeBuffers::default());
                    let (x, y) = pool.install(|| {
                        (
                            split.build(&caster, light, &o, &mut a),
                            sink.build(&caster, light, &o, &mut InvertWinding(&mut InvertWinding(&mut b))),
                        )
                    });
                    prop_assert_eq!(&x, &y, "{:?} {:?}", light, o);
                    prop_assert_eq!(&a, &b, "{:?} {:?}", light, o);
                }
            }
        }
    }
}
