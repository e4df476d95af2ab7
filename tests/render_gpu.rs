//! The headless stencil renderer on a real rasteriser (lavapipe on CI):
//! z-pass and z-fail counts, the eye-in-shadow failure of z-pass, broken
//! volumes, directional lights, lighting, several lights, both readbacks,
//! the shadow-map baseline, and the frames `render` rejects.
//!
//! Every test here needs a `Renderer`; the ones that need none are in
//! `render_cpu.rs`. Without an adapter every test fails with the
//! renderer's message (which names `mesa-vulkan-drivers`) unless
//! `SHADOW_VOLUME_SKIP_GPU=1`. `SHADOW_VOLUME_PNG_DIR=dir` writes the images
//! there for inspection.
#![cfg(feature = "render")]

use glam::{Mat4, Vec3, Vec4};
use shadow_volume::volume::VolumeBuffers;
use shadow_volume::{
    render::{
        stencil_heatmap, write_png, BackendChoice, Frame, FrameLight, FrameOutput, RenderError,
        Renderer, RendererOptions, ShadowMapParams, StencilReadback, VolumeDraw, ALBEDO,
    },
    Method,
};
use shadow_volume::{Light, VolumeBuilder, VolumeOptions};

mod common;
use common::frames::{
    for_each_invalid_frame, good_frame, inside_camera, outside_camera, scene, Scene, AMBIENT, H, W,
};
use common::renderer;

fn volume(scene: &Scene, light: Light) -> VolumeBuffers {
    VolumeBuilder::new()
        .build_buffers(&scene.caster, light, &VolumeOptions::DEFAULT)
        .expect("the cube's volume builds")
        .buffers
}

/// The pixel that world point `p` projects to.
fn pixel(view_proj: Mat4, p: Vec3) -> (u32, u32) {
    let clip = view_proj * p.extend(1.0);
    assert!(clip.w > 0.0, "{p} is behind the camera");
    let ndc = clip.truncate() / clip.w;
    let x = (ndc.x + 1.0) * 0.5 * W as f32;
    let y = (1.0 - ndc.y) * 0.5 * H as f32;
    assert!(
        (0.0..W as f32).contains(&x) && (0.0..H as f32).contains(&y),
        "{p} projects off screen to ({x}, {y})"
    );
    (x as u32, y as u32)
}

fn point_light(p: Vec3) -> Light {
    Light::point(p).expect("a valid light")
}

fn render(
    renderer: &Renderer,
    view_proj: Mat4,
    scene: &Scene,
    lights: &[FrameLight<'_>],
) -> FrameOutput {
    let frame = Frame {
        view_proj,
        lights,
        ..good_frame(scene)
    };
    let out = renderer.render(&frame).expect("the frame renders");
    assert_eq!((out.width, out.height), (W, H));
    assert_eq!(out.stencil.len(), lights.len());
    assert!(out.stencil.iter().all(|s| s.len() == (W * H) as usize));
    assert_eq!(out.color.len(), (W * H) as usize);
    out
}

/// One light, one volume drawn with `method`; the stencil image.
fn stencil_of(
    renderer: &Renderer,
    view_proj: Mat4,
    scene: &Scene,
    light: Light,
    draw: VolumeDraw<'_>,
    name: &str,
) -> Vec<u8> {
    let volumes = [draw];
    let lights = [FrameLight {
        light: light.homogeneous(),
        color: [0.8; 3],
        volumes: &volumes,
        shadow_map: None,
        spot: None,
        scissor: None,
    }];
    let out = render(renderer, view_proj, scene, &lights);
    save(name, &out);
    out.stencil.into_iter().next().unwrap_or_default()
}

/// The stencil images of `vol` drawn with z-pass and with z-fail, saved as
/// `{name}-zpass` and `{name}-zfail`.
fn zpass_and_zfail(
    renderer: &Renderer,
    view_proj: Mat4,
    scene: &Scene,
    light: Light,
    vol: &VolumeBuffers,
    name: &str,
) -> (Vec<u8>, Vec<u8>) {
    let [zpass, zfail] = [Method::ZPass, Method::ZFail].map(|method| {
        let draw = VolumeDraw::from_buffers(vol, method).unwrap();
        let name = format!("{name}-{}", method.name());
        stencil_of(renderer, view_proj, scene, light, draw, &name)
    });
    (zpass, zfail)
}

fn at(stencil: &[u8], (x, y): (u32, u32)) -> u8 {
    stencil[(y * W + x) as usize]
}

fn differing(a: &[u8], b: &[u8]) -> usize {
    a.iter().zip(b).filter(|(x, y)| x != y).count()
}

/// Writes the lit image and the stencil heat maps where asked to.
fn save(name: &str, out: &FrameOutput) {
    let Some(dir) = std::env::var_os("SHADOW_VOLUME_PNG_DIR") else {
        return;
    };
    let dir = std::path::PathBuf::from(dir);
    write_png(dir.join(format!("{name}-color.png")), W, H, &out.color).expect("PNG written");
    for (l, s) in out.stencil.iter().enumerate() {
        write_png(
            dir.join(format!("{name}-stencil{l}.png")),
            W,
            H,
            &stencil_heatmap(s),
        )
        .expect("PNG written");
    }
}

#[test]
fn adapter_report_is_filled_in() {
    let Some(r) = renderer() else { return };
    let a = r.adapter();
    println!("{a}");
    assert!(!a.name.is_empty());
    assert!(a.backend == "Vulkan" || a.backend == "Gl", "{}", a.backend);
    assert!(
        a.depth_format == "Depth32FloatStencil8" || a.depth_format == "Depth24PlusStencil8",
        "{}",
        a.depth_format
    );
    assert!(
        a.stencil_readback == "copy" || a.stencil_readback == "colour-pass",
        "{}",
        a.stencil_readback
    );
}

/// (a) Eye outside every shadow: z-pass and z-fail agree pixel for pixel,
/// the ground under the cube counts exactly 1, lit ground 0.
#[test]
fn zpass_and_zfail_agree_with_the_eye_outside() {
    let Some(r) = renderer() else { return };
    let scene = scene();
    let light = point_light(Vec3::new(0.0, 0.0, 6.0));
    let vol = volume(&scene, light);
    let cam = outside_camera();
    let (zpass, zfail) = zpass_and_zfail(r, cam, &scene, light, &vol, "a");
    assert_eq!(
        differing(&zpass, &zfail),
        0,
        "z-pass and z-fail disagree with the eye outside the shadow"
    );
    let under = pixel(cam, Vec3::new(0.0, 0.0, 0.0));
    let in_shadow = pixel(cam, Vec3::new(0.6, -0.6, 0.0));
    // The cube's top face is lit although its light cap lies exactly on it
    // (strict depth test, invariant positions); its sides face away.
    let top = pixel(cam, Vec3::new(0.0, 0.0, 2.0));
    let side = pixel(cam, Vec3::new(0.5, 0.0, 1.5));
    for stencil in [&zpass, &zfail] {
        assert_eq!(at(stencil, under), 1, "ground under the cube");
        assert_eq!(at(stencil, in_shadow), 1, "ground at the shadow's corner");
        assert_eq!(at(stencil, top), 0, "the cube's top face");
        assert_eq!(at(stencil, side), 1, "the cube's +x face (self-shadowed)");
        for lit in [
            Vec3::new(2.5, 2.5, 0.0),
            Vec3::new(-2.5, -2.5, 0.0),
            Vec3::new(1.2, 0.0, 0.0),
        ] {
            assert_eq!(at(stencil, pixel(cam, lit)), 0, "lit ground at {lit}");
        }
        // One convex volume: nothing counts twice or negative.
        assert!(stencil.iter().all(|&s| s <= 1));
    }
    let shadowed = zfail.iter().filter(|&&s| s == 1).count();
    assert!(shadowed > 500, "only {shadowed} pixels in shadow");
}

/// (b) Eye inside the shadow volume: z-fail still counts right, z-pass
/// does not (the near plane cuts the volume).
#[test]
fn zfail_survives_the_eye_in_shadow_and_zpass_does_not() {
    let Some(r) = renderer() else { return };
    let scene = scene();
    let light = point_light(Vec3::new(0.0, 0.0, 6.0));
    let vol = volume(&scene, light);
    let cam = inside_camera();
    let (zpass, zfail) = zpass_and_zfail(r, cam, &scene, light, &vol, "b");
    let shadowed = pixel(cam, Vec3::new(0.6, 0.0, 0.0));
    let lit = pixel(cam, Vec3::new(3.0, 0.0, 0.0));
    assert_eq!(
        at(&zfail, shadowed),
        1,
        "z-fail: shadowed ground next to the eye"
    );
    assert_eq!(at(&zfail, lit), 0, "z-fail: lit ground far away");
    assert!(zfail.iter().all(|&s| s <= 1), "z-fail counts 0 or 1");
    // z-pass misses the entry face behind the near plane: the far ground
    // counts −1 (255) and the shadowed ground 0.
    assert_eq!(at(&zpass, lit), 255, "z-pass: far ground");
    assert_eq!(at(&zpass, shadowed), 0, "z-pass: shadowed ground");
    let wrong = differing(&zpass, &zfail);
    assert!(
        wrong > 0,
        "z-pass should get pixels wrong with the eye in shadow"
    );
    println!("z-pass differs from z-fail in {wrong} of {} pixels", W * H);
}

/// (c) A volume missing one side quad is not closed, and the stencil
/// shows it, for both methods.
#[test]
fn a_missing_side_quad_changes_the_stencil() {
    let Some(r) = renderer() else { return };
    let scene = scene();
    let light = point_light(Vec3::new(0.0, 0.0, 6.0));
    let vol = volume(&scene, light);
    let cam = outside_camera();
    let sides = vol.sides.start as usize..vol.sides.end as usize;
    assert!(sides.len() >= 12, "the cube has at least two side quads");
    // Drop the first quad (6 indices) of the sides.
    let mut broken = vol.indices[..sides.start].to_vec();
    broken.extend_from_slice(&vol.indices[sides.start + 6..]);
    let broken_sides = &broken[sides.start..sides.end - 6];
    let cap = vol.light_cap.clone();
    for (method, intact, damaged, cap) in [
        (
            Method::ZPass,
            &vol.indices[sides.clone()],
            broken_sides,
            0..0,
        ),
        (Method::ZFail, &vol.indices[..], &broken[..], cap),
    ] {
        let draw = |indices, light_cap| VolumeDraw {
            positions: &vol.positions,
            indices,
            method,
            light_cap,
            reversed_light_cap: 0..0,
        };
        let name = method.name();
        let good = stencil_of(
            r,
            cam,
            &scene,
            light,
            draw(intact, cap.clone()),
            &format!("c-{name}"),
        );
        // one quad fewer before the cap: it starts 6 indices earlier
        let moved = cap.start.saturating_sub(6)..cap.end.saturating_sub(6);
        let bad = stencil_of(
            r,
            cam,
            &scene,
            light,
            draw(damaged, moved),
            &format!("c-{name}-broken"),
        );
        let changed = differing(&good, &bad);
        assert!(
            changed > 0,
            "{name}: a missing side quad left the stencil unchanged"
        );
        println!("{name}: a missing side quad changes {changed} pixels");
    }
}

/// (d) A directional light: no dark cap (the sides meet at one point at
/// infinity), both methods agree, and the shadow falls where it should.
#[test]
fn a_directional_light_needs_no_dark_cap() {
    let Some(r) = renderer() else { return };
    let scene = scene();
    let towards = Vec3::new(0.3, 0.2, 1.0);
    let light = Light::directional(towards).expect("a valid direction");
    let vol = volume(&scene, light);
    assert!(vol.dark_cap.is_empty(), "dark cap {:?}", vol.dark_cap);
    assert!(!vol.light_cap.is_empty());
    let cam = outside_camera();
    let (zpass, zfail) = zpass_and_zfail(r, cam, &scene, light, &vol, "d");
    assert_eq!(differing(&zpass, &zfail), 0, "z-pass and z-fail disagree");
    // The cube's centre (0, 0, 1.5) projected along −towards onto z = 0.
    let shadow_centre = Vec3::new(0.0, 0.0, 1.5) - towards * 1.5;
    let shadowed = pixel(cam, shadow_centre);
    for stencil in [&zpass, &zfail] {
        assert_eq!(at(stencil, shadowed), 1, "ground at {shadow_centre}");
        assert_eq!(at(stencil, pixel(cam, Vec3::new(2.5, 2.5, 0.0))), 0);
        assert_eq!(at(stencil, pixel(cam, Vec3::new(1.0, 0.0, 0.0))), 0);
        assert!(stencil.iter().all(|&s| s <= 1));
    }
}

fn expected_channel(ambient: f32, lambert_colour: f32) -> f32 {
    (ambient * ALBEDO + lambert_colour * ALBEDO) * 255.0
}

/// (e) The lit image is darker in the shadow: ambient only there, ambient
/// plus Lambert outside.
#[test]
fn the_lit_image_is_darker_in_shadow() {
    let Some(r) = renderer() else { return };
    let scene = scene();
    let light_pos = Vec3::new(0.0, 0.0, 6.0);
    let light = point_light(light_pos);
    let vol = volume(&scene, light);
    let cam = outside_camera();
    let volumes = [VolumeDraw::from_buffers(&vol, Method::ZFail).unwrap()];
    let colour = [0.8, 0.6, 0.4];
    let lights = [FrameLight {
        light: light.homogeneous(),
        color: colour,
        volumes: &volumes,
        shadow_map: None,
        spot: None,
        scissor: None,
    }];
    let out = render(r, cam, &scene, &lights);
    save("e", &out);
    let (sx, sy) = pixel(cam, Vec3::new(0.0, 0.0, 0.0));
    let lit_point = Vec3::new(1.2, 0.0, 0.0);
    let (lx, ly) = pixel(cam, lit_point);
    let shadow = out.color_at(sx, sy).unwrap();
    let lit = out.color_at(lx, ly).unwrap();
    let n_dot_l = (light_pos - lit_point).normalize().z;
    for c in 0..3 {
        let ambient_only = expected_channel(AMBIENT[c], 0.0);
        let lit_expected = expected_channel(AMBIENT[c], colour[c] * n_dot_l);
        assert!(
            (f32::from(shadow[c]) - ambient_only).abs() <= 1.5,
            "shadow {shadow:?}, expected ambient {ambient_only}"
        );
        assert!(
            (f32::from(lit[c]) - lit_expected).abs() <= 3.0,
            "lit {lit:?}, expected {lit_expected}"
        );
        assert!(
            shadow[c] < lit[c],
            "shadow {shadow:?} not darker than {lit:?}"
        );
    }
    assert_eq!(shadow[3], 255);
    // The caster's top face faces the light: ambient + full Lambert.
    let (tx, ty) = pixel(cam, Vec3::new(0.0, 0.0, 2.0));
    let top = out.color_at(tx, ty).unwrap();
    for c in 0..3 {
        let expected = expected_channel(AMBIENT[c], colour[c]);
        assert!(
            (f32::from(top[c]) - expected).abs() <= 3.0,
            "top face {top:?}, expected {expected}"
        );
    }
}

/// (f) Two lights: two stencil images, each the same as alone, and the
/// colours add.
#[test]
fn two_lights_give_two_stencils_and_add_up() {
    let Some(r) = renderer() else { return };
    let scene = scene();
    let a = point_light(Vec3::new(0.0, 0.0, 6.0));
    let b = point_light(Vec3::new(2.5, 0.0, 6.0));
    let (vol_a, vol_b) = (volume(&scene, a), volume(&scene, b));
    let draws_a = [VolumeDraw::from_buffers(&vol_a, Method::ZFail).unwrap()];
    let draws_b = [VolumeDraw::from_buffers(&vol_b, Method::ZFail).unwrap()];
    let light_a = FrameLight {
        light: a.homogeneous(),
        color: [0.4, 0.2, 0.1],
        volumes: &draws_a,
        shadow_map: None,
        spot: None,
        scissor: None,
    };
    let light_b = FrameLight {
        light: b.homogeneous(),
        color: [0.1, 0.2, 0.4],
        volumes: &draws_b,
        shadow_map: None,
        spot: None,
        scissor: None,
    };
    let cam = outside_camera();
    let both = render(r, cam, &scene, &[light_a, light_b]);
    let only_a = render(r, cam, &scene, &[light_a]);
    let only_b = render(r, cam, &scene, &[light_b]);
    let none = render(r, cam, &scene, &[]);
    save("f-both", &both);
    assert_eq!(both.stencil.len(), 2);
    assert_eq!(both.stencil[0], only_a.stencil[0]);
    assert_eq!(both.stencil[1], only_b.stencil[0]);

    let a_only_shadow = pixel(cam, Vec3::new(0.6, 0.0, 0.0));
    let b_only_shadow = pixel(cam, Vec3::new(-1.5, 0.0, 0.0));
    let both_lit = pixel(cam, Vec3::new(2.5, 2.5, 0.0));
    assert_eq!(
        (
            at(&both.stencil[0], a_only_shadow),
            at(&both.stencil[1], a_only_shadow)
        ),
        (1, 0)
    );
    assert_eq!(
        (
            at(&both.stencil[0], b_only_shadow),
            at(&both.stencil[1], b_only_shadow)
        ),
        (0, 1)
    );
    assert_eq!(
        (
            at(&both.stencil[0], both_lit),
            at(&both.stencil[1], both_lit)
        ),
        (0, 0)
    );
    // colour(a + b) = colour(a) + colour(b) − ambient, to rounding.
    let mut brighter = 0;
    for i in 0..(W * H) as usize {
        for c in 0..3 {
            let sum = i32::from(only_a.color[i][c]) + i32::from(only_b.color[i][c])
                - i32::from(none.color[i][c]);
            let got = i32::from(both.color[i][c]);
            assert!(
                (got - sum.min(255)).abs() <= 2,
                "pixel {i} channel {c}: {got}, expected {sum}"
            );
        }
        if both.color[i][0] > only_a.color[i][0] && both.color[i][2] > only_b.color[i][2] {
            brighter += 1;
        }
    }
    assert!(brighter > 1000, "only {brighter} pixels lit by both lights");
    let (x, y) = both_lit;
    let px = both.color_at(x, y).unwrap();
    assert!(px[0] > only_b.color_at(x, y).unwrap()[0]);
    assert!(px[2] > only_a.color_at(x, y).unwrap()[2]);
}

/// The colour-pass readback (the GL path) gives the copy's images, all
/// eight bits included (z-pass with the eye in shadow counts −1 = 255).
#[test]
fn colour_pass_readback_matches_the_copy() {
    let Some(r) = renderer() else { return };
    let colour_pass = Renderer::with_options(
        RendererOptions::from_env()
            .expect("a valid SHADOW_VOLUME_BACKEND")
            .with_stencil_readback(StencilReadback::ColorPass),
    )
    .expect("an adapter that works for the default renderer works for this one");
    assert_eq!(colour_pass.adapter().stencil_readback, "colour-pass");
    let scene = scene();
    let light = point_light(Vec3::new(0.0, 0.0, 6.0));
    let vol = volume(&scene, light);
    // Two overlapping copies of the volume count 2 where one counts 1.
    let zfail = VolumeDraw::from_buffers(&vol, Method::ZFail).unwrap();
    let zpass = VolumeDraw::from_buffers(&vol, Method::ZPass).unwrap();
    let draws = [zfail.clone(), zfail];
    for (cam, volumes, expect_max) in [
        (inside_camera(), &[zpass][..], 255u8),
        (outside_camera(), &draws[..], 2u8),
    ] {
        let lights = [FrameLight {
            light: light.homogeneous(),
            color: [0.8; 3],
            volumes,
            shadow_map: None,
            spot: None,
            scissor: None,
        }];
        let reference = render(r, cam, &scene, &lights);
        let through_colour = render(&colour_pass, cam, &scene, &lights);
        assert_eq!(
            reference.stencil[0].iter().max(),
            Some(&expect_max),
            "the scene should exercise the readback"
        );
        assert_eq!(
            differing(&reference.stencil[0], &through_colour.stencil[0]),
            0,
            "colour-pass stencil differs from {}",
            r.adapter().stencil_readback
        );
        assert_eq!(reference.color, through_colour.color);
    }
}

/// The GL backend (llvmpipe through EGL where Mesa is installed) counts
/// like the default one. Skipped with a note where there is no GL adapter:
/// GL is the fallback, not a requirement.
#[test]
fn gl_backend_matches_the_default_backend() {
    let Some(r) = renderer() else { return };
    let gl = match Renderer::with_options(RendererOptions::DEFAULT.with_backend(BackendChoice::Gl))
    {
        Ok(gl) => gl,
        Err(e) => {
            eprintln!("note: no GL renderer, not comparing: {e}");
            return;
        }
    };
    eprintln!("GL adapter: {}", gl.adapter());
    let scene = scene();
    let light = point_light(Vec3::new(0.0, 0.0, 6.0));
    let vol = volume(&scene, light);
    for (cam, method, name) in [
        (outside_camera(), Method::ZPass, "gl-a-zpass"),
        (outside_camera(), Method::ZFail, "gl-a-zfail"),
        (inside_camera(), Method::ZFail, "gl-b-zfail"),
        (inside_camera(), Method::ZPass, "gl-b-zpass"),
    ] {
        let draw = VolumeDraw::from_buffers(&vol, method).unwrap();
        let reference = stencil_of(r, cam, &scene, light, draw.clone(), &format!("{name}-ref"));
        let on_gl = stencil_of(&gl, cam, &scene, light, draw, name);
        let changed = differing(&reference, &on_gl);
        // Two rasterisers may round a few edge pixels differently.
        assert!(
            changed <= (W * H / 1000) as usize,
            "{name}: GL differs in {changed} pixels"
        );
        if changed > 0 {
            eprintln!("{name}: GL differs in {changed} edge pixels");
        }
    }
}

#[test]
fn invalid_frames_are_errors() {
    let Some(r) = renderer() else { return };
    let scene = scene();
    assert!(r.render(&good_frame(&scene)).is_ok());
    let mut checked = 0;
    for_each_invalid_frame(&scene, |what, beyond_adapter_limits, frame| {
        match r.render(&frame) {
            Err(RenderError::InvalidFrame(message)) if !beyond_adapter_limits => {
                println!("{what}: {message}")
            }
            Err(RenderError::ExceedsLimit(message)) if beyond_adapter_limits => {
                println!("{what}: {message}")
            }
            other => panic!(
                "{what} (beyond the adapter's limits: {beyond_adapter_limits}): got {other:?}"
            ),
        }
        checked += 1;
    });
    assert_eq!(checked, 8);
}

#[test]
fn an_empty_frame_is_black() {
    let Some(r) = renderer() else { return };
    let out = r
        .render(&Frame {
            width: 17,
            height: 5,
            view_proj: outside_camera(),
            scene_positions: &[],
            scene_indices: &[],
            ambient: AMBIENT,
            lights: &[FrameLight {
                light: Vec4::new(0.0, 0.0, 1.0, 0.0),
                color: [1.0; 3],
                volumes: &[],
                shadow_map: None,
                spot: None,
                scissor: None,
            }],
        })
        .expect("an empty frame renders");
    assert_eq!(out.stencil, vec![vec![0; 17 * 5]]);
    assert!(out.color.iter().all(|&c| c == [0, 0, 0, 255]));
}

/// The shadow-mapping baseline: the ground under the cube is shadowed, a
/// far ground point lit; no map for a light that asks for none.
#[test]
fn shadow_map_marks_the_ground_under_the_cube() {
    let Some(r) = renderer() else { return };
    let scene = scene();
    let cam = outside_camera();
    for (what, light) in [
        ("point", Vec4::new(0.0, 0.0, 6.0, 1.0)),
        ("directional", Vec4::new(0.0, 0.0, 1.0, 0.0)),
    ] {
        let lights = [
            FrameLight {
                light,
                color: [0.8; 3],
                volumes: &[],
                shadow_map: Some(ShadowMapParams::with_size(512)),
                spot: None,
                scissor: None,
            },
            FrameLight {
                light,
                color: [0.1; 3],
                volumes: &[],
                shadow_map: None,
                spot: None,
                scissor: None,
            },
        ];
        let out = render(r, cam, &scene, &lights);
        assert_eq!(out.shadow_maps.len(), 2);
        assert!(out.shadow_maps[1].is_none(), "{what}");
        let map = out.shadow_maps[0].as_ref().expect("a shadow map");
        assert_eq!(map.len(), (W * H) as usize);
        let at = |p: Vec3| {
            let (x, y) = pixel(cam, p);
            map[(y * W + x) as usize]
        };
        assert_eq!(at(Vec3::new(0.0, -0.2, 0.0)), 1, "{what}: under the cube");
        assert_eq!(
            at(Vec3::new(2.5, -2.5, 0.0)),
            0,
            "{what}: far from the cube"
        );
        // (Surfaces facing the light itself, e.g. the cube's top, may show
        // shadow acne at this bias: not asserted.)
        save(&format!("shadow-map-{what}"), &out);
    }
}

/// The stencil of a torus counting its own faces, z-fail, with the eye
/// outside: each face drawn as a volume triangle in `order` over the
/// scene's face. Where the tie on the visible face counts as behind the
/// surface (as the strict `Greater` test is meant to), the front and the
/// back surface cancel and the count is 0 on every pixel.
/// Returns the stencil and the number of pixels the torus covers.
fn self_count(r: &Renderer, order: [usize; 3], near: f32) -> (Vec<u8>, usize) {
    let mesh = shadow_volume::mesh::shapes::torus(Vec3::new(0.0, 0.0, 1.0), 1.5, 0.6, 48, 24);
    let scene: Vec<[f32; 3]> = mesh.positions().iter().map(|p| p.to_array()).collect();
    let indices: Vec<u32> = mesh.triangles().iter().flatten().copied().collect();
    let positions: Vec<[f32; 4]> = scene.iter().map(|p| [p[0], p[1], p[2], 1.0]).collect();
    let volume: Vec<u32> = mesh
        .triangles()
        .iter()
        .flat_map(|t| order.map(|k| t[k]))
        .collect();
    let volumes = [VolumeDraw {
        positions: &positions,
        indices: &volume,
        method: Method::ZFail,
        // the faces drawn as they are: the tie itself, without the cap bias
        light_cap: 0..0,
        reversed_light_cap: 0..0,
    }];
    let lights = [FrameLight {
        light: Vec4::new(0.0, 0.0, 9.0, 1.0),
        color: [0.8; 3],
        volumes: &volumes,
        shadow_map: None,
        spot: None,
        scissor: None,
    }];
    let frame = Frame {
        width: 200,
        height: 150,
        view_proj: Mat4::perspective_infinite_reverse_rh(1.0, 4.0 / 3.0, near)
            * Mat4::look_at_rh(Vec3::new(4.0, -5.0, 4.0), Vec3::new(0.0, 0.0, 1.0), Vec3::Z),
        scene_positions: &scene,
        scene_indices: &indices,
        ambient: AMBIENT,
        lights: &lights,
    };
    let out = r.render(&frame).expect("the frame renders");
    let covered = out.color.iter().filter(|c| c[..3] != [0, 0, 0]).count();
    (out.stencil.into_iter().next().expect("one light"), covered)
}

/// The tie rule (`render::to_draw_order`, docs/accuracy.md "The GL
/// backend"): a face counted over itself, as is or reversed keeping its
/// first vertex (how the builders reverse a cap), ties with the scene on
/// every pixel, on every backend and down to a near plane of 1e-5 — on GL
/// only because the renderer draws every triangle rotated: without it 766
/// pixels of the reversed faces fail there. (The fragment depth, GL's other
/// rule, is what `extremes.rs`'s light on the surface and the sweep's near
/// planes need.)
#[test]
fn a_face_ties_with_itself_as_is_and_reversed_on_every_backend() {
    let Some(r) = renderer() else { return };
    for near in [0.1, 1e-5] {
        for order in [[0, 1, 2], [0, 2, 1]] {
            let (s, covered) = self_count(r, order, near);
            assert!(covered > 2000, "the torus covers {covered} pixels");
            let wrong = s.iter().filter(|&&v| v != 0).count();
            assert_eq!(
                wrong,
                0,
                "{}: order {order:?}, near {near}: {wrong} pixels where the tie did not count as behind",
                r.adapter().backend
            );
        }
    }
}

/// `GpuVolumes` stores `u16` indices while a batch's vertices fit them
/// (half the index bytes), `u32` past 65,536, and switches back; the
/// model matrices of a placed batch grow their buffer once.
#[test]
fn gpu_volumes_narrow_their_indices_while_the_batch_fits() {
    use shadow_volume::render::GpuVolumes;
    use shadow_volume::volume::VolumeBatch;
    let Some(r) = renderer() else { return };
    let (device, queue) = (r.device(), r.queue());
    let mut gpu = GpuVolumes::new(device);
    let small = |n: usize| {
        let mut b = VolumeBatch::default();
        let p = vec![[0.0, 0.0, 0.0, 1.0]; n];
        b.push(&p, &[0, 1, n as u32 - 1], Method::ZFail, 0..0, 0..0)
            .expect("a valid volume");
        b
    };
    for (n, format) in [
        (3, wgpu::IndexFormat::Uint16),
        (1 << 16, wgpu::IndexFormat::Uint16),
        ((1 << 16) + 1, wgpu::IndexFormat::Uint32),
        (8, wgpu::IndexFormat::Uint16),
    ] {
        gpu.upload(device, queue, &small(n)).expect("uploads");
        assert_eq!(gpu.index_format(), format, "{n} vertices");
    }
    // 40 placed entries: more model slots than the first buffer holds
    let mut b = VolumeBatch::default();
    let caster =
        shadow_volume::Caster::new(&shadow_volume::mesh::shapes::cube(Vec3::ZERO, Vec3::ONE));
    let light = Light::point(Vec3::new(0.5, 0.5, 9.0)).unwrap();
    for k in 0..40 {
        let placed = shadow_volume::Placement::new(glam::DMat4::from_translation(
            glam::DVec3::X * f64::from(k),
        ))
        .expect("a translation");
        b.build_placed(
            &mut VolumeBuilder::new(),
            &caster,
            &placed,
            light,
            Method::ZFail,
            &VolumeOptions::DEFAULT,
        )
        .expect("builds");
    }
    assert_eq!(b.models.len(), 40);
    let before = gpu.allocations();
    gpu.upload(device, queue, &b).expect("uploads");
    // the model buffer grew (and the index buffer, for the 40 volumes)
    let grown = gpu.allocations() - before;
    assert!((1..=2).contains(&grown), "{grown} buffers grew");
    gpu.upload(device, queue, &b).expect("uploads again");
    assert_eq!(gpu.allocations(), before + grown, "reused the second time");
    // and every draw binds a model slot inside it: no validation error
    use shadow_volume::render::{ShadowVolumePass, VolumePassConfig};
    let format = wgpu::TextureFormat::Depth24PlusStencil8;
    let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
    let pass = ShadowVolumePass::new(device, &VolumePassConfig::for_device(device, format, 1))
        .expect("the pipelines");
    let camera = pass.camera(device);
    camera.set_view_proj(queue, glam::Mat4::IDENTITY);
    let depth = device.create_texture(&wgpu::TextureDescriptor {
        label: None,
        size: wgpu::Extent3d {
            width: 16,
            height: 16,
            depth_or_array_layers: 1,
        },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format,
        usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
        view_formats: &[],
    });
    let view = depth.create_view(&Default::default());
    let mut encoder = device.create_command_encoder(&Default::default());
    pass.record(&mut encoder, &view, &camera, &gpu);
    queue.submit([encoder.finish()]);
    let error = pollster::block_on(scope.pop());
    assert!(error.is_none(), "{error:?}");
}
