//! Positions read in place from interleaved vertex buffers
//! (`mesh::StridedPositions`): a mesh built from any layout, and a caster
//! posed from one, are bit for bit what the gathered `Vec3` path gives.

#![cfg(feature = "proptest")]

use glam::Vec3;
use proptest::prelude::*;
use shadow_volume::mesh::StridedPositions;
use shadow_volume::{strategies, Caster, Mesh, MeshError, VolumeBuilder, VolumeOptions};

/// `positions` written into `stride`-byte records at `offset`, every other
/// byte `fill` (so a reader that strays from its position sees garbage).
fn interleave(positions: &[Vec3], stride: usize, offset: usize, fill: u8) -> Vec<u8> {
    let mut bytes = vec![fill; positions.len() * stride];
    for (v, p) in positions.iter().enumerate() {
        for (k, x) in p.to_array().iter().enumerate() {
            let at = v * stride + offset + 4 * k;
            bytes[at..at + 4].copy_from_slice(&x.to_le_bytes());
        }
    }
    // the last record may stop right after its position
    bytes.truncate(bytes.len().saturating_sub(stride - offset - 12));
    bytes
}

fn layout() -> impl Strategy<Value = (usize, usize, u8)> {
    (12usize..64).prop_flat_map(|stride| (Just(stride), 0..=stride - 12, any::<u8>()))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn a_strided_mesh_is_the_gathered_one(m in strategies::any_shape(), (stride, offset, fill) in layout()) {
        let bytes = interleave(m.positions(), stride, offset, fill);
        let p = StridedPositions::new(&bytes, stride, offset).unwrap();
        prop_assert_eq!(p.len(), m.positions().len());
        let flat: Vec<u32> = m.triangles().iter().flatten().copied().collect();
        let strided = Mesh::from_strided(p, &flat).unwrap();
        prop_assert_eq!(strided, m);
    }

    #[test]
    fn a_strided_pose_builds_the_gathered_volume(
        m in strategies::closed_mesh(),
        (stride, offset, fill) in layout(),
        light in strategies::light(),
        scale in 0.5f32..2.0,
    ) {
        let pose: Vec<Vec3> = m.positions().iter().map(|p| *p * scale + Vec3::X).collect();
        let bytes = interleave(&pose, stride, offset, fill);
        let mut gathered = Caster::new(&m);
        let mut strided = gathered.clone();
        gathered.set_positions(&pose).unwrap();
        strided.set_strided_positions(StridedPositions::new(&bytes, stride, offset).unwrap()).unwrap();
        let build = |c: &Caster| VolumeBuilder::new().build_buffers(c, light, &VolumeOptions::DEFAULT).map(|v| v.buffers);
        prop_assert_eq!(build(&strided), build(&gathered));
    }
}

#[test]
fn bad_layouts_and_poses_are_refused_and_change_nothing() {
    assert_eq!(
        StridedPositions::new(&[0; 64], 16, 8),
        Err(MeshError::VertexLayout {
            stride: 16,
            offset: 8
        })
    );
    assert!(StridedPositions::new(&[0; 64], usize::MAX, usize::MAX - 4).is_err());
    assert!(StridedPositions::new(&[0; 5], 12, 0).unwrap().is_empty());
    let cube = shadow_volume::mesh::shapes::cube(Vec3::ZERO, Vec3::ONE);
    let mut caster = Caster::new(&cube);
    let before = caster.bounds();
    // one vertex short
    let short = interleave(&cube.positions()[1..], 12, 0, 0);
    assert!(caster
        .set_strided_positions(StridedPositions::packed(&short))
        .is_err());
    // a NaN in vertex 3
    let mut bad: Vec<Vec3> = cube.positions().to_vec();
    bad[3].y = f32::NAN;
    let bytes = interleave(&bad, 16, 4, 0);
    assert_eq!(
        caster.set_strided_positions(StridedPositions::new(&bytes, 16, 4).unwrap()),
        Err(shadow_volume::volume::PoseError::NonFinite { vertex: 3 })
    );
    assert_eq!(caster.bounds(), before);
}
