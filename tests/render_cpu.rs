//! The renderer's parts that need no adapter: backend names, the stencil
//! heat map, PNG output, and the checks every frame passes before it
//! reaches the GPU (`Frame::validate`). The tests that draw are in
//! `render_gpu.rs`.
#![cfg(feature = "render")]

use shadow_volume::render::{
    stencil_heatmap, write_png, BackendChoice, RenderError, HEAT_MANY, HEAT_NEGATIVE, HEAT_ONE,
    HEAT_TWO, HEAT_ZERO,
};

mod common;
use common::frames::{for_each_invalid_frame, good_frame, scene};

#[test]
fn heatmap_colours() {
    let map = stencil_heatmap(&[0, 1, 2, 3, 127, 128, 255]);
    assert_eq!(
        map,
        vec![
            HEAT_ZERO,
            HEAT_ONE,
            HEAT_TWO,
            HEAT_MANY,
            HEAT_MANY,
            HEAT_NEGATIVE,
            HEAT_NEGATIVE
        ]
    );
    let all = [HEAT_ZERO, HEAT_ONE, HEAT_TWO, HEAT_MANY, HEAT_NEGATIVE];
    for (i, a) in all.iter().enumerate() {
        assert_eq!(a[3], 255, "opaque");
        for b in &all[i + 1..] {
            assert_ne!(a, b, "distinct colours");
        }
    }
    assert!(stencil_heatmap(&[]).is_empty());
}

#[test]
fn png_round_trip_and_size_check() {
    let dir = std::env::temp_dir().join(format!("shadow-volume-render-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("heat.png");
    let pixels = stencil_heatmap(&[0, 1, 2, 255, 3, 0]);
    write_png(&path, 3, 2, &pixels).expect("PNG written");

    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(&path).unwrap()));
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buf).unwrap();
    assert_eq!((info.width, info.height), (3, 2));
    assert_eq!(info.color_type, png::ColorType::Rgba);
    assert_eq!(
        &buf[..info.buffer_size()],
        bytemuck::cast_slice::<_, u8>(&pixels)
    );

    assert!(matches!(
        write_png(&path, 4, 2, &pixels),
        Err(RenderError::Image(_))
    ));
    assert!(matches!(
        write_png(&path, 0, 0, &[]),
        Err(RenderError::Image(_))
    ));
    assert!(matches!(
        write_png(dir.join("no/such/dir.png"), 3, 2, &pixels),
        Err(RenderError::Image(_))
    ));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn backend_names_parse() {
    assert_eq!(
        BackendChoice::parse("vulkan").unwrap(),
        BackendChoice::Vulkan
    );
    assert_eq!(BackendChoice::parse("GL").unwrap(), BackendChoice::Gl);
    assert_eq!(BackendChoice::parse("auto").unwrap(), BackendChoice::Auto);
    match BackendChoice::parse("dx12") {
        Err(RenderError::Config(message)) => assert!(message.contains("SHADOW_VOLUME_BACKEND")),
        other => panic!("{other:?}"),
    }
}

/// The frames `render` rejects are rejected by `Frame::validate` alone,
/// before any adapter is involved, except the one beyond the adapter's
/// size limits.
#[test]
fn frame_validate_rejects_invalid_frames() {
    let scene = scene();
    assert_eq!(good_frame(&scene).validate(), Ok(()));
    let mut checked = 0;
    for_each_invalid_frame(&scene, |what, beyond_adapter_limits, frame| {
        match frame.validate() {
            Ok(()) if beyond_adapter_limits => {}
            Err(RenderError::InvalidFrame(message)) if !beyond_adapter_limits => {
                println!("{what}: {message}");
            }
            other => panic!("{what}: got {other:?}"),
        }
        checked += 1;
    });
    assert_eq!(checked, 8);
}
