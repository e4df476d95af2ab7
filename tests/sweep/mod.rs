//! The numerical extremes sweep (issue 10, part 1), shared by the CI-size
//! test and the full-size run in `tests/extremes_sweep.rs`.
//!
//! Each [`Case`] is a scene at one point of one axis: coordinate scale,
//! offset from the origin, near plane, light distance, the light on a
//! face's plane / edge / vertex or within 1e-6 of a tilted wall, slivers
//! and mixed huge/tiny triangles. For every precision and every
//! (caster, light) pair, [`cpu_check`] builds the volume, verifies it with
//! `shadow_volume::watertight`, and compares each face's facing with an
//! independent exact predicate (the `robust` crate's orient3d); faces
//! whose determinant is beyond the documented limit of `Fast` / `F64`
//! (see [`fast_limit`], [`f64_limit`]) must be right. Where a renderer
//! runs, the scene is also validated per pixel against the CPU truth.

#![allow(dead_code)]

use glam::{Vec3, Vec4};
use shadow_volume::mesh::shapes;
use shadow_volume::validate::{scene_for_mesh, Scene, SceneObject};
use shadow_volume::volume::compute_facing;
use shadow_volume::{watertight, Caster, Light, Mesh, Precision, VolumeBuilder, VolumeOptions};

/// The three precision modes, in table order.
pub const PRECISIONS: [Precision; 3] = [Precision::Fast, Precision::F64, Precision::Exact];

/// `Fast` is right on every face whose facing determinant exceeds
/// `FAST_K · 2⁻²⁴ · |b − a|·|c − a|·(|l| + |a|)` (point light; `|d|` for a
/// directional one): the limit stated in `Precision`'s rustdoc.
pub const FAST_K: f64 = 8.0;
/// `F64` is right beyond `F64_K · 2⁻⁵³ · |b − a|·|c − a|·|l − a|`.
pub const F64_K: f64 = 16.0;

/// How large the sweep is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Size {
    /// Fits `cargo test` in the dev profile on 2 cores.
    Ci,
    /// More points per axis, larger meshes and images.
    Full,
}

impl Size {
    fn pixels(self) -> (u32, u32) {
        match self {
            Size::Ci => (128, 96),
            Size::Full => (400, 300),
        }
    }
}

/// One point of one axis of the sweep.
#[derive(Debug, Clone)]
pub struct Case {
    /// The axis, e.g. `scale`, `light distance`.
    pub axis: &'static str,
    /// The point on it, as printed.
    pub param: String,
    /// The scene validated.
    pub scene: Scene,
    /// The renderer limit this case is known to hit although every facing
    /// value and every volume is right, with its budget; `None`: `Exact`
    /// must be clean on the GPU.
    pub known: Option<Known>,
}

/// A renderer limit of one case: why, and its budget at each size — the
/// most count + shadow mismatches outside the band `Exact` may have there,
/// about 1.5× the most measured on lavapipe's Vulkan and GL (the tables of
/// docs/accuracy.md). 0 at a size: the case must be clean there. A case
/// that is clean where it has a budget fails as well ("tighten the
/// sweep"), so the list can only shrink.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Known {
    /// Why the renderer disagrees with the truth here.
    pub why: &'static str,
    /// The budget at [`Size::Ci`].
    pub ci: usize,
    /// The budget at [`Size::Full`].
    pub full: usize,
}

impl Known {
    /// The budget at `size`.
    pub fn budget(&self, size: Size) -> usize {
        match size {
            Size::Ci => self.ci,
            Size::Full => self.full,
        }
    }
}

/// The most of the image the boundary band may cover in any case of the
/// sweep (the largest measured is the light on a cube's edge, where the
/// faces in the light's plane join the band).
pub const MAX_BAND_FRACTION: f64 = 0.2;

/// What one precision made of one case.
#[derive(Debug, Clone, Default)]
pub struct Outcome {
    /// Faces × lights checked.
    pub faces: usize,
    /// Facing values that differ from the exact predicate.
    pub wrong: usize,
    /// Of those, faces beyond the documented limit of the mode (must be 0).
    pub wrong_beyond_limit: usize,
    /// Volumes built.
    pub volumes: usize,
    /// Volumes `watertight::check_closed` rejected (must be 0).
    pub not_watertight: usize,
    /// The smallest `|det| / limit` of a wrong face (how far inside the
    /// limit the worst failure was); `None` without failures.
    pub worst: Option<f64>,
    /// Count + shadow mismatches outside the band per light, from the GPU;
    /// `None` where it did not run.
    pub gpu_outside: Option<usize>,
    /// Shadowed pixels (all lights) from the GPU run.
    pub gpu_shadowed: Option<usize>,
}

fn scaled(mesh: &Mesh, s: f32, offset: Vec3) -> Mesh {
    let p: Vec<Vec3> = mesh.positions().iter().map(|&p| p * s + offset).collect();
    Mesh::new(p, mesh.triangles().to_vec()).expect("a scaled mesh")
}

/// A torus and a sphere, about 2 units across, sitting on z = 0.
fn pair(size: Size) -> Mesh {
    let (nu, nv) = match size {
        Size::Ci => (24, 12),
        Size::Full => (64, 32),
    };
    let mut m = shapes::torus(Vec3::new(0.0, 0.0, 0.45), 1.0, 0.4, nu, nv);
    m.append(&shapes::icosphere(Vec3::new(1.3, 1.1, 0.5), 0.45, 2))
        .expect("two meshes");
    m
}

fn with_size(mut s: Scene, size: Size) -> Scene {
    (s.width, s.height) = size.pixels();
    s
}

fn directional() -> Light {
    Light::directional(Vec3::new(-0.45, -0.6, 1.0)).expect("a direction")
}

fn case(axis: &'static str, param: String, scene: Scene) -> Case {
    Case {
        axis,
        param,
        scene,
        known: None,
    }
}

/// Why a light within an ulp of a large face disagrees on the GPU.
pub const GRAZING: &str = "light 1 ulp above a face: sides within 1e-7 rad of it";
/// A light one ulp above the graded boxes' top face: [`GRAZING`] (CI size
/// 4 and 343 pixels on both backends; full size 111 and 3,433).
fn grazing_budget(name: &str) -> Known {
    let (ci, full) = if name.starts_with("slivers") {
        (8, 170)
    } else {
        (520, 5_200)
    };
    Known {
        why: GRAZING,
        ci,
        full,
    }
}

/// Coordinate scale 1e-4 … 1e7: the scene of [`pair`] scaled about the
/// origin, a point light and a directional one.
fn scale_cases(size: Size) -> Vec<Case> {
    let scales: &[f32] = match size {
        Size::Ci => &[1e-4, 1.0, 1e4, 1e7],
        Size::Full => &[
            1e-4, 1e-3, 1e-2, 0.1, 1.0, 10.0, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7,
        ],
    };
    scales
        .iter()
        .map(|&s| {
            let mut scene = with_size(
                scene_for_mesh(scaled(&pair(size), s, Vec3::ZERO), "pair"),
                size,
            );
            scene.lights.push(directional());
            case("scale", format!("{s:e}"), scene)
        })
        .collect()
}

/// Offsets up to 1e7: the size-2 pair moved to `k · (1, −2, 1)`, drawn
/// and checked relative to the scene's origin as `validate` does by
/// default (`Scene::render_origin`): clean at every offset.
fn offset_cases(size: Size) -> Vec<Case> {
    let ks: &[f32] = match size {
        Size::Ci => &[1e3, 1e4, 1e6, 5e6, 1e7],
        Size::Full => &[0.0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 2e6, 5e6, 1e7],
    };
    ks.iter()
        .map(|&k| {
            let o = Vec3::new(1.0, -2.0, 1.0) * k;
            let mut scene = with_size(scene_for_mesh(scaled(&pair(size), 1.0, o), "pair"), size);
            scene.lights.push(directional());
            let name = format!("({}, {}, {})", o.x, o.y, o.z);
            case("offset", name, scene)
        })
        .collect()
}

/// Near plane 1e-5 … 10 under the infinite reverse-Z projection: the
/// pair seen from 30 units away (the near plane at 10 cuts the ground in
/// front), and the eye standing in a shadow with near planes down to 1e-5.
fn near_cases(size: Size) -> Vec<Case> {
    let nears: &[f32] = match size {
        Size::Ci => &[1e-5, 1e-2, 10.0],
        Size::Full => &[1e-5, 1e-4, 1e-3, 1e-2, 0.1, 1.0, 3.0, 10.0],
    };
    let mut out = Vec::new();
    for &near in nears {
        let mut far = with_size(scene_for_mesh(pair(size), "pair"), size);
        let dir = (far.eye - far.target).normalize();
        far.eye = far.target + dir * 30.0;
        far.fov_y = 12f32.to_radians();
        far.near = near;
        far.lights.push(directional());
        out.push(case("near (eye 30 away)", format!("{near:e}"), far));
        if near <= 0.01 {
            // the eye inside the torus's shadow, under its tube
            let mut inside = with_size(scene_for_mesh(pair(size), "pair"), size);
            inside.lights = vec![Light::point(Vec3::new(1.0, 0.2, 4.0)).unwrap()];
            inside.eye = Vec3::new(1.0, 0.0, 0.12);
            inside.target = Vec3::new(-3.0, 0.5, 0.3);
            inside.fov_y = 80f32.to_radians();
            inside.near = near;
            out.push(case("near (eye in shadow)", format!("{near:e}"), inside));
        }
    }
    out
}

/// Light distance 1e-6 … 1e12 from the torus's top, and directional.
fn light_distance_cases(size: Size) -> Vec<Case> {
    let ds: &[f32] = match size {
        Size::Ci => &[1e-6, 1e-3, 1.0, 1e6, 1e12],
        Size::Full => &[
            1e-6, 1e-5, 1e-4, 1e-3, 1e-2, 0.1, 1.0, 10.0, 1e2, 1e3, 1e4, 1e6, 1e8, 1e10, 1e12,
        ],
    };
    let mesh = pair(size);
    let top = Vec3::new(1.0, 0.0, 0.85); // the tube's top above +x
    let dir = Vec3::new(0.3, -0.4, 1.0).normalize();
    let mut out: Vec<Case> = ds
        .iter()
        .map(|&d| {
            let mut scene = with_size(scene_for_mesh(mesh.clone(), "pair"), size);
            scene.lights = vec![Light::point(top + dir * d).unwrap()];
            case("light distance", format!("{d:e}"), scene)
        })
        .collect();
    let mut scene = with_size(scene_for_mesh(mesh, "pair"), size);
    scene.lights = vec![directional(), Light::directional(Vec3::X).unwrap()];
    out.push(case("light distance", "directional".into(), scene));
    out
}

/// The tilted wall of docs/accuracy.md (`n × n` cells, 10 units, tilted
/// out of every axis plane) at `origin`, and the light 7 units along it
/// from its centre, `offset` off its plane.
pub fn tilted_wall(n: u32, origin: Vec3, offset: f32) -> (Mesh, Light) {
    let u = Vec3::new(1.0, 0.37, 0.21);
    let v = Vec3::new(-0.29, 1.0, 0.43);
    let wall = shapes::grid(origin, u * 10.0, v * 10.0, n, n);
    let centre = origin + u * 5.0 + v * 5.0;
    let normal = u.cross(v).normalize();
    (
        wall,
        Light::point(centre + u * 7.0 + normal * offset).unwrap(),
    )
}

/// A closed box `[0, L]³` whose six faces are gridded on `ticks` (sorted,
/// from 0 to L): slivers where two ticks are close, tiny and huge triangles
/// where the spacing varies. Shared vertices are bit-identical.
pub fn graded_box(ticks: &[f32]) -> Mesh {
    let l = *ticks.last().expect("ticks");
    let n = ticks.len();
    let mut positions = Vec::new();
    let mut triangles = Vec::new();
    for k in 0..3 {
        let (u, v) = ((k + 1) % 3, (k + 2) % 3);
        for side in [0.0, l] {
            let base = positions.len() as u32;
            for &tv in ticks {
                for &tu in ticks {
                    let mut p = [0.0f32; 3];
                    p[k] = side;
                    p[u] = tu;
                    p[v] = tv;
                    positions.push(Vec3::from(p));
                }
            }
            let at = |i: usize, j: usize| base + (j * n + i) as u32;
            for j in 0..n - 1 {
                for i in 0..n - 1 {
                    let (a, b, c, d) = (at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1));
                    if side > 0.0 {
                        triangles.extend([[a, b, c], [a, c, d]]);
                    } else {
                        triangles.extend([[a, c, b], [a, d, c]]);
                    }
                }
            }
        }
    }
    Mesh::new(positions, triangles).expect("a box")
}

/// The light exactly on a face's plane, an edge and a vertex of a cube; a
/// point light within 1e-6 (and 0) of the tilted wall's plane, near the
/// origin and far from it.
fn on_surface_cases(size: Size) -> Vec<Case> {
    let cube = shapes::cube(Vec3::new(-1.0, -1.0, 0.0), Vec3::new(1.0, 1.0, 2.0));
    let mut out = Vec::new();
    for (what, l) in [
        ("on a face's plane, outside it", Vec3::new(2.5, 0.3, 2.0)),
        ("inside a face", Vec3::new(0.2, 0.3, 2.0)),
        ("on an edge", Vec3::new(1.0, 0.2, 2.0)),
        ("on a vertex", Vec3::new(1.0, 1.0, 2.0)),
    ] {
        let mut scene = with_size(scene_for_mesh(cube.clone(), "cube"), size);
        scene.lights = vec![Light::point(l).unwrap()];
        out.push(case("light on the surface", what.into(), scene));
    }
    let n = match size {
        // the per-pixel truth bins every volume triangle into screen tiles:
        // an edge-on wall's long side quads make the 200×200 wall take
        // minutes; its facing at 200×200 is the `precision` figure's
        Size::Ci => 40,
        Size::Full => 80,
    };
    let offsets: &[f32] = match size {
        Size::Ci => &[1e-2, 1e-6, 0.0],
        Size::Full => &[1e-1, 1e-2, 1e-3, 1e-4, 1e-5, 1e-6, 0.0],
    };
    for origin in [Vec3::new(3.1, -2.3, 1.7), Vec3::new(1e4, -2e4, 3e3)] {
        for &offset in offsets {
            let (wall, light) = tilted_wall(n, origin, offset);
            let mut scene = with_size(scene_for_mesh(wall, "wall"), size);
            scene.lights = vec![light];
            let name = format!("({}, {}, {}) +{offset:e}", origin.x, origin.y, origin.z);
            out.push(case("tilted wall", name, scene));
        }
    }
    out
}

/// Slivers (aspect 1e7), near-degenerate triangles (one `f32` ulp wide)
/// and tiny next to huge triangles (1e-4 next to 500) in one closed mesh.
fn sliver_cases(size: Size) -> Vec<Case> {
    let half = 0.5f32;
    let slivers = [
        0.0,
        1e-6,
        1e-3,
        half,
        half.next_up(),
        half.next_up().next_up(),
        0.999,
        1.0,
    ];
    let mixed = [0.0, 1e-4, 1e-3, 1.0, 1f32.next_up(), 10.0, 500.0, 1000.0];
    let mut out = Vec::new();
    for (name, ticks) in [("slivers, 1 ulp", &slivers), ("huge and tiny", &mixed)] {
        let b = graded_box(ticks);
        let l = ticks[ticks.len() - 1];
        let mut scene = with_size(scene_for_mesh(b, name), size);
        scene.lights.push(directional());
        // exactly on the top face's plane, beyond it
        scene
            .lights
            .push(Light::point(Vec3::new(1.6 * l, 0.3 * l, l)).unwrap());
        let mut grazing = scene.clone();
        out.push(case("slivers", name.into(), scene));
        // 1 ulp above the sliver row of the top face
        grazing.lights = vec![Light::point(Vec3::new(half * l, 0.4 * l, l.next_up())).unwrap()];
        let mut c = case("slivers, light 1 ulp above", name.into(), grazing);
        c.known = Some(grazing_budget(name));
        out.push(c);
    }
    out
}

/// Every case of the sweep.
pub fn cases(size: Size) -> Vec<Case> {
    let mut out = scale_cases(size);
    out.extend(offset_cases(size));
    out.extend(near_cases(size));
    out.extend(light_distance_cases(size));
    out.extend(on_surface_cases(size));
    out.extend(sliver_cases(size));
    out
}

/// The exact sign of `det(b − a, c − a, l − w·a)` for `f32` inputs, from
/// the `robust` crate (independent of this crate's predicates), and the
/// `f64` magnitude with the two limits' scales `(fast, f64)`.
pub fn oracle(a: Vec3, b: Vec3, c: Vec3, l: Vec4) -> (i8, f64, f64, f64) {
    let p = |v: Vec3| robust::Coord3D {
        x: f64::from(v.x),
        y: f64::from(v.y),
        z: f64::from(v.z),
    };
    let d = |u: Vec3, v: Vec3| {
        glam::DVec3::new(
            f64::from(u.x) - f64::from(v.x),
            f64::from(u.y) - f64::from(v.y),
            f64::from(u.z) - f64::from(v.z),
        )
    };
    let (e1, e2) = (d(b, a), d(c, a));
    let area = e1.length() * e2.length();
    let (sign, to_light, fast_scale) = if l.w == 0.0 {
        // det(e1, e2, dir) = orient3d(e1, e2, dir, 0): e1, e2 are exact in
        // f64 for coordinates within 2^29 of each other
        let q = |v: glam::DVec3| robust::Coord3D {
            x: v.x,
            y: v.y,
            z: v.z,
        };
        let dir = l.truncate().as_dvec3();
        let o = robust::orient3d(q(e1), q(e2), q(dir), q(glam::DVec3::ZERO));
        (o, dir.length(), dir.length())
    } else {
        let lp = l.truncate();
        let o = robust::orient3d(p(b), p(c), p(lp), p(a));
        (
            o,
            d(lp, a).length(),
            lp.as_dvec3().length() + a.as_dvec3().length(),
        )
    };
    let det = e1.cross(e2).dot(if l.w == 0.0 {
        l.truncate().as_dvec3()
    } else {
        d(l.truncate(), a)
    });
    let s = (sign > 0.0) as i8 - (sign < 0.0) as i8;
    (
        s,
        det.abs(),
        FAST_K * 2f64.powi(-24) * area * fast_scale,
        F64_K * 2f64.powi(-53) * area * to_light,
    )
}

/// Builds every caster's volume for every light of `case` with
/// `precision`, verifies each with the watertightness checker and checks
/// every face's facing against [`oracle`].
pub fn cpu_check(case: &Case, precision: Precision) -> Outcome {
    let mut out = Outcome::default();
    let options = VolumeOptions::DEFAULT.with_precision(precision);
    let mut builder = VolumeBuilder::new();
    let mut facing = Vec::new();
    for object in case.scene.objects.iter().filter(|o| o.casts_shadow) {
        let caster = Caster::new(&object.mesh);
        let adj = caster.adjacency();
        let pos = adj.positions();
        for &light in &case.scene.lights {
            let v = builder
                .build_buffers(&caster, light, &options)
                .expect("the volume builds");
            out.volumes += 1;
            if !watertight::check_closed(&v.positions, &v.indices).is_watertight() {
                out.not_watertight += 1;
            }
            compute_facing(adj, caster.planes(), light, precision, &mut facing);
            assert_eq!(builder.facing(), &facing[..], "the cluster scan agrees");
            let l = light.homogeneous();
            for (f, t) in adj.triangles().iter().enumerate() {
                if adj.is_degenerate(f) {
                    continue;
                }
                out.faces += 1;
                let [a, b, c] = t.map(|i| pos[i as usize]);
                let (sign, det, fast, f64_limit) = oracle(a, b, c, l);
                if facing[f].value() == sign {
                    continue;
                }
                out.wrong += 1;
                let limit = match precision {
                    Precision::Fast => fast,
                    Precision::F64 => f64_limit,
                    _ => 0.0,
                };
                if det > limit {
                    out.wrong_beyond_limit += 1;
                }
                let ratio = if limit > 0.0 {
                    det / limit
                } else {
                    f64::INFINITY
                };
                out.worst = Some(out.worst.map_or(ratio, |w: f64| w.max(ratio)));
            }
        }
    }
    out
}

/// The known-good region of `Fast` in the light's distance from a face's
/// plane, for a well-shaped face: `FAST_K · 2⁻²⁴ · (|l| + |a|)`.
pub fn fast_limit(l: f64, a: f64) -> f64 {
    FAST_K * 2f64.powi(-24) * (l + a)
}

/// The same for `F64`: `F64_K · 2⁻⁵³ · |l − a|`.
pub fn f64_limit(to_light: f64) -> f64 {
    F64_K * 2f64.powi(-53) * to_light
}

/// Validates the case on the GPU with `precision`: count + shadow
/// mismatches outside the band summed over its lights, and shadowed
/// pixels. Panics where a light's band covers more than
/// [`MAX_BAND_FRACTION`] of the image.
#[cfg(feature = "render")]
pub fn gpu_check(
    renderer: &shadow_volume::render::Renderer,
    case: &Case,
    precision: Precision,
) -> (usize, usize) {
    use shadow_volume::validate::{validate, ValidateOptions};
    let options = ValidateOptions::DEFAULT.with_precision(precision);
    let v = validate(renderer, &case.scene, &options)
        .unwrap_or_else(|e| panic!("{} {}: {e}", case.axis, case.param));
    let outside = v.mismatches_outside_band();
    let shadowed = v.lights.iter().map(|l| l.shadowed_pixels).sum();
    // the independent count agrees wherever the renderer is not at a known
    // limit (at those — far from the origin, a light an ulp above a face —
    // the rounded visible point it starts from moves crossings: 7 … 1,513
    // pixels at CI size)
    let model: usize = v
        .lights
        .iter()
        .map(|l| l.model_count_mismatches_outside_band)
        .sum();
    assert!(
        model == 0 || precision != Precision::Exact || case.known.is_some(),
        "{} {}: the volumes' count differs from the independent count at {model} pixels",
        case.axis,
        case.param
    );
    let pixels = (case.scene.width * case.scene.height) as f64;
    for (k, l) in v.lights.iter().enumerate() {
        let band = l.boundary_pixels as f64 / pixels;
        assert!(
            band <= MAX_BAND_FRACTION,
            "{} {} light {k}: the band covers {:.1} % of the image (at most {} %)",
            case.axis,
            case.param,
            100.0 * band,
            100.0 * MAX_BAND_FRACTION
        );
    }
    if outside > 0 && precision == Precision::Exact {
        print!("{v}");
    }
    (outside, shadowed)
}

/// The sweep's markdown table: one row per case, per precision the wrong
/// facing values (of faces × lights) and the GPU's mismatches outside the
/// band (`=` where the facing equals exact's, so the volume does too).
pub fn table(rows: &[(Case, [Outcome; 3])]) -> String {
    let mut s = String::from(
        "| axis | point | faces×lights | fast wrong | fast px | f64 wrong | f64 px | exact wrong | exact px | shadowed px | known GPU limit |\n|---|---|---|---|---|---|---|---|---|---|---|\n",
    );
    let px = |o: &Outcome| match o.gpu_outside {
        Some(n) => n.to_string(),
        None if o.wrong == 0 => "=".into(),
        None => "-".into(),
    };
    for (c, o) in rows {
        s += &format!(
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |\n",
            c.axis,
            c.param,
            o[2].faces,
            o[0].wrong,
            px(&o[0]),
            o[1].wrong,
            px(&o[1]),
            o[2].wrong,
            px(&o[2]),
            o[2].gpu_shadowed.map_or("-".into(), |n| n.to_string()),
            c.known.map_or("", |k| k.why),
        );
    }
    s
}

/// Scene objects that cast, for reports.
pub fn casters(scene: &Scene) -> impl Iterator<Item = &SceneObject> {
    scene.objects.iter().filter(|o| o.casts_shadow)
}
