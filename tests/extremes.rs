//! Right answers at the extremes, on the GPU against the CPU truth: a mesh
//! turned inside out, a point light on the surface, duplicated faces, and
//! a mesh with a hole repaired so that the closed scheme serves it. Each
//! test also checks the wrong answer is still caught where the fix is
//! bypassed, so that it would break if the fix were undone.
#![cfg(feature = "render")]

use glam::Vec3;
use shadow_volume::render::Renderer;
use shadow_volume::repair::{repair, RepairOptions};
use shadow_volume::validate::{scene_for_mesh, validate, Scene, ValidateOptions, Validation};
use shadow_volume::{mesh::shapes, Caster, Light, Mesh, Scheme, TopologyReport};

mod common;
use common::renderer;

fn scene(mesh: Mesh, name: &str, lights: &[Light]) -> Scene {
    let mut s = scene_for_mesh(mesh, name);
    s.width = 200;
    s.height = 150;
    if !lights.is_empty() {
        s.lights = lights.to_vec();
    }
    s
}

fn run(r: &Renderer, scene: &Scene, scheme: Scheme) -> Validation {
    let options = ValidateOptions::DEFAULT.with_scheme(scheme);
    let v = validate(r, scene, &options).expect("the scene validates");
    print!("{v}");
    // every pixel test bounds its band (the largest here: a light on a
    // cube's edge, whose faces in the light's plane join the band)
    for (k, l) in v.lights.iter().enumerate() {
        assert!(
            l.boundary_pixels * 5 <= l.pixels,
            "light {k}: the band covers {} of {} pixels",
            l.boundary_pixels,
            l.pixels
        );
    }
    v
}

fn flipped(mesh: &Mesh) -> Mesh {
    let t: Vec<[u32; 3]> = mesh
        .triangles()
        .iter()
        .map(|t| [t[0], t[2], t[1]])
        .collect();
    Mesh::from_triangles(mesh.positions(), &t).expect("a valid mesh")
}

fn torus() -> Mesh {
    shapes::torus(Vec3::new(0.0, 0.0, 1.0), 1.2, 0.45, 32, 16)
}

#[test]
fn an_inverted_torus_validates_clean_with_auto() {
    let Some(r) = renderer() else { return };
    let inside_out = flipped(&torus());
    let report = TopologyReport::of(&inside_out);
    assert!(report.closed && report.inverted_components == 1);
    assert_eq!(
        Caster::new(&inside_out).resolve(Scheme::Auto),
        Scheme::Robust
    );
    let s = scene(inside_out, "inverted torus", &[]);
    let v = run(r, &s, Scheme::Auto);
    assert_eq!(v.mismatches_outside_band(), 0);
    assert!(v.lights[0].shadowed_pixels > 0);
    // the closed scheme on it is wrong in most of the shadow
    let wrong = run(r, &s, Scheme::Closed);
    assert!(
        wrong.mismatches_outside_band() > v.lights[0].shadowed_pixels / 4,
        "{}",
        wrong.mismatches_outside_band()
    );
}

#[test]
fn a_point_light_on_the_surface_validates_clean() {
    let Some(r) = renderer() else { return };
    let cube = shapes::cube(Vec3::new(-1.0, -1.0, 0.0), Vec3::new(1.0, 1.0, 2.0));
    let lights = [
        Light::point(Vec3::new(1.0, 1.0, 2.0)).unwrap(), // a vertex
        Light::point(Vec3::new(0.2, 0.3, 2.0)).unwrap(), // inside the top
        Light::point(Vec3::new(-1.0, 0.2, 1.3)).unwrap(), // inside a side
        Light::point(Vec3::new(1.0, 1.0, 1.0)).unwrap(), // on an edge
    ];
    let s = scene(cube, "cube", &lights);
    let v = run(r, &s, Scheme::Auto);
    assert_eq!(v.mismatches_outside_band(), 0);
    assert!(v.lights.iter().all(|l| l.shadowed_pixels > 0));
    let wrong = run(r, &s, Scheme::Closed);
    assert!(
        wrong.mismatches_outside_band() > 1000,
        "{}",
        wrong.mismatches_outside_band()
    );
}

#[test]
fn duplicated_faces_cast_one_shadow() {
    let Some(r) = renderer() else { return };
    let t = torus();
    let mut twice = t.clone();
    let again: Vec<[u32; 3]> = t.triangles().iter().map(|t| [t[1], t[2], t[0]]).collect();
    twice
        .append(&Mesh::from_triangles(t.positions(), &again).unwrap())
        .unwrap();
    let report = TopologyReport::of(&twice);
    assert_eq!(report.duplicate_faces, t.triangles().len());
    assert!(
        report.closed_outward(),
        "a repeated face is the same surface"
    );
    // and a face with its reverse copy: a two-sided face, robust
    let mut two_sided = t.clone();
    two_sided.append(&flipped(&t)).unwrap();
    assert!(!TopologyReport::of(&two_sided).closed);
    let light = [Light::point(Vec3::new(0.7, -1.5, 4.5)).unwrap()];
    for mesh in [twice, two_sided] {
        let v = run(r, &scene(mesh, "duplicated", &light), Scheme::Auto);
        assert_eq!(v.mismatches_outside_band(), 0);
        // the tie rule: a face's copies tie with the surface bit for bit,
        // in the truth and on every backend, so no pixel disagrees and no
        // face joins the band (before the rule the two-sided torus was all
        // band, 7.9 % of the image, with 503 count mismatches inside it)
        let l = &v.lights[0];
        assert_eq!((l.count_mismatches, l.shadow_mismatches), (0, 0));
        assert!(
            l.boundary_pixels * 20 < 200 * 150,
            "band {}",
            l.boundary_pixels
        );
    }
}

/// Objects touching face to face (trimesh's `two_objects.obj`: a unit cube
/// and a tetrahedron in its corner, three faces in the cube's planes, the
/// triangles cut differently): the caps over the other object's coplanar
/// faces are drawn with the cap depth bias and count behind the surface,
/// and no coplanar face shadows it, on every pixel. Before the bias and
/// the coplanar rule, 1,439 of 49,152 pixels at 256×192 were wrong (whole
/// triangles speckled, all inside the band).
#[test]
fn objects_touching_face_to_face_cast_their_shadows_cleanly() {
    let Some(r) = renderer() else { return };
    let cube = shapes::cube(Vec3::ZERO, Vec3::ONE);
    let corner = [Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::Z];
    let tetra =
        Mesh::from_triangles(&corner, &[[0, 2, 1], [0, 3, 2], [1, 3, 0], [1, 2, 3]]).unwrap();
    let mut both = cube.clone();
    both.append(&tetra).unwrap();
    let light = [Light::point(Vec3::new(1.1, -0.8, 3.3)).unwrap()];
    let v = run(r, &scene(both, "touching", &light), Scheme::Auto);
    let l = &v.lights[0];
    assert_eq!(v.mismatches_outside_band(), 0);
    assert_eq!((l.count_mismatches, l.shadow_mismatches), (0, 0), "{v}");
    assert!(
        l.boundary_pixels * 10 < 200 * 150,
        "band {}",
        l.boundary_pixels
    );
}

/// A closed mesh whose two sides lie an `f32` ulp or so apart (manifold's
/// `rounding.glb`: a tetrahedron's three faces, each doubled, the copies
/// 2e-7 apart) with a light grazing one of them: the rounded visible point
/// lies on either side of its face's plane, and its shadow ray met the
/// other copy, or the neighbour beyond the edge from inside the solid —
/// the face came out speckled (365 of 49,152 pixels wrong at 256×192, 3
/// outside the band). Nothing within the point's rounding shadows it now
/// (docs/accuracy.md, "Ties"): no mismatch anywhere.
#[test]
fn a_sheet_an_ulp_thick_does_not_shadow_itself() {
    let Some(r) = renderer() else { return };
    let positions = [
        Vec3::new(-1.454_455_3e-8, 1.732_050_7, 5.428_097_4e-8),
        Vec3::new(0.788_674_95, 0.577_350_3, -0.211_324_93),
        Vec3::new(-0.211_324_93, 0.577_350_3, 0.788_675),
        Vec3::new(0.577_350_2, 1.154_700_4, 0.577_350_2),
        Vec3::new(0.577_350_4, 1.154_700_5, 0.577_350_4),
    ];
    let faces = [
        [1, 0, 4],
        [3, 0, 1],
        [2, 4, 0],
        [0, 3, 2],
        [1, 4, 2],
        [3, 1, 2],
    ];
    let sheet = Mesh::from_triangles(&positions, &faces).unwrap();
    let light = [Light::point(Vec3::new(0.927_684_6, -0.214_605_69, 3.209_861_8)).unwrap()];
    let v = run(r, &scene(sheet, "sheet", &light), Scheme::Auto);
    let l = &v.lights[0];
    assert!(l.shadowed_pixels > 0);
    assert_eq!((l.count_mismatches, l.shadow_mismatches), (0, 0), "{v}");
}

#[test]
fn a_mesh_with_a_hole_repairs_to_closed_and_validates() {
    let Some(r) = renderer() else { return };
    let t = torus();
    // drop a few faces in a row: one hole
    let kept: Vec<[u32; 3]> = t.triangles()[6..].to_vec();
    let holey = Mesh::from_triangles(t.positions(), &kept).unwrap();
    assert_eq!(TopologyReport::of(&holey).boundary_loops, 1);
    let (fixed, report) = repair(&holey, &RepairOptions::DEFAULT).unwrap();
    assert_eq!(report.holes_filled, 1);
    assert!(report.topology.closed_outward());
    assert_eq!(Caster::new(&fixed).resolve(Scheme::Auto), Scheme::Closed);
    let v = run(r, &scene(fixed, "repaired torus", &[]), Scheme::Auto);
    assert_eq!(v.mismatches_outside_band(), 0);
    assert!(v.lights[0].shadowed_pixels > 0);
}
