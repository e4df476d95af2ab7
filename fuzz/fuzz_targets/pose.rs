#![no_main]
//! Bytes -> a mesh (a torus of up to 1,024 faces, eight clusters, or a
//! soup on a coarse grid) and a hostile pose of it (vertices snapped onto
//! each other or onto a line, scaled by up to 2^±120, nudged by an ulp,
//! or made NaN) and a light -> `Caster::set_positions` -> volumes with the
//! clustered and the full scan in every scheme, precision and cap choice.
//! A crash is any of: a pose with a non-finite coordinate accepted, or a
//! rejected pose that changed the caster; the two scans differing in any
//! way (buffers, stats, facing, silhouette, error); a capped volume that
//! is not watertight (and, where the pose keeps coordinates moderate, not
//! geometrically closed).

use glam::{Vec3, Vec4};
use libfuzzer_sys::fuzz_target;
use shadow_volume::volume::{Caps, PoseError, Scan};
use shadow_volume::watertight::{check_closed, check_winding};
use shadow_volume::{mesh::shapes, Caster, Light, Mesh, Precision, Scheme, VolumeBuilder, VolumeOptions};

/// Off the half-unit grid the soup's vertices lie on.
const PROBES: [Vec3; 3] = [
    Vec3::new(0.13, 0.27, 0.31),
    Vec3::new(-1.21, 0.77, -0.43),
    Vec3::new(1.61, -1.37, 1.93),
];

/// The pose of vertex `i` for op byte `b`; `extreme` is set when the op
/// leaves coordinates far from the mesh's scale.
fn pose_of(bind: &[Vec3], i: usize, b: u8, extreme: &mut bool) -> Vec3 {
    let p = bind[i];
    let arg = (b & 31) as usize;
    match b >> 5 {
        0 => p,
        1 => Vec3::new(p.x * 1.25, p.y + 0.125 * p.x, p.z * 0.75 + 0.3 * p.x * p.x),
        2 => bind[arg % bind.len()],
        3 => Vec3::ZERO,
        4 => {
            *extreme = true;
            p * 2f32.powi((arg as i32 - 16) * 8)
        }
        5 => p + Vec3::splat(f32::EPSILON * arg as f32),
        6 => {
            let (a, c) = (bind[0], bind[bind.len() - 1]);
            a + (c - a) * (arg as f32 / 31.0)
        }
        _ if arg == 31 => Vec3::new(p.x, f32::NAN, p.z),
        _ if arg == 30 => Vec3::new(f32::INFINITY, p.y, p.z),
        _ => p,
    }
}

fn options() -> impl Iterator<Item = VolumeOptions> {
    [Scheme::Auto, Scheme::Closed, Scheme::Robust]
        .into_iter()
        .flat_map(|scheme| {
            [Precision::Fast, Precision::F64, Precision::Exact]
                .into_iter()
                .flat_map(move |precision| {
                    [Caps::Both, Caps::None].into_iter().map(move |caps| {
                        VolumeOptions::DEFAULT
                            .with_scheme(scheme)
                            .with_precision(precision)
                            .with_caps(caps)
                    })
                })
        })
}

fuzz_target!(|data: &[u8]| {
    if data.len() < 8 {
        return;
    }
    // Cycled, so that the short inputs libFuzzer starts with still pose
    // every vertex of a torus of several clusters.
    let mut it = data.iter().copied().cycle();
    let mut next = || it.next().unwrap_or(0);
    let head = next();
    let mesh = if head & 1 == 1 {
        let (nu, nv) = (3 + next() as u32 % 30, 3 + next() as u32 % 14);
        shapes::torus(Vec3::ZERO, 2.0, 0.5, nu, nv)
    } else {
        let n = 3 + next() as usize % 40;
        let positions: Vec<Vec3> = (0..n)
            .map(|_| {
                let mut c = || (next() % 8) as f32 * 0.5 - 2.0;
                Vec3::new(c(), c(), c())
            })
            .collect();
        let m = 1 + next() as usize * 4; // up to 1,021 triangles
        let tris: Vec<[u32; 3]> = (0..m)
            .map(|_| {
                let mut v = || next() as u32 % n as u32;
                [v(), v(), v()]
            })
            .collect();
        let Ok(mesh) = Mesh::new(positions, tris) else {
            return;
        };
        mesh
    };
    let bind = mesh.positions();
    let mut extreme = false;
    let pose: Vec<Vec3> = (0..bind.len())
        .map(|i| pose_of(bind, i, next(), &mut extreme))
        .collect();
    let l = [next(), next(), next(), next()];
    let light = if l[3] & 2 == 2 {
        // exactly on a vertex of the pose: the light-on-surface error path
        Light::from_homogeneous(pose[l[0] as usize % pose.len()].extend(1.0))
    } else {
        let c = |b: u8| b as f32 / 16.0 - 8.0;
        Light::from_homogeneous(Vec4::new(c(l[0]), c(l[1]), c(l[2]), (l[3] & 1) as f32))
    };
    let Ok(light) = light else { return };

    let mut caster = Caster::new(&mesh);
    let (mut a, mut b) = (VolumeBuilder::new(), VolumeBuilder::new());
    match pose.iter().position(|p| !p.is_finite()) {
        Some(vertex) => {
            // rejected, and the caster is as it was
            let bind_volume = a.build_buffers(&caster, light, &VolumeOptions::DEFAULT);
            assert_eq!(
                caster.set_positions(&pose),
                Err(PoseError::NonFinite { vertex })
            );
            let again = a.build_buffers(&caster, light, &VolumeOptions::DEFAULT);
            assert_eq!(bind_volume, again, "a rejected pose changed the caster");
            return;
        }
        None => caster
            .set_positions(&pose)
            .expect("a finite pose of the right length"),
    }
    for o in options() {
        let clustered = a.build_buffers(&caster, light, &o.with_scan(Scan::Clusters));
        let full = b.build_buffers(&caster, light, &o.with_scan(Scan::Full));
        assert_eq!(clustered, full, "{o:?}");
        assert_eq!(a.facing(), b.facing(), "{o:?}");
        assert_eq!(a.silhouette(), b.silhouette(), "{o:?}");
        // Sides alone (z-pass) are open where the caps would close them.
        if let (Ok(v), Caps::Both) = (full, o.caps) {
            let r = check_closed(&v.positions, &v.indices);
            assert!(r.is_watertight(), "{o:?}: {:?}", r.defects);
            if !extreme {
                let w = check_winding(&v.positions, &v.indices, &PROBES, 3);
                assert!(w.is_consistent(), "{o:?}: {:?}", w.disagreements);
            }
        }
    }
});
