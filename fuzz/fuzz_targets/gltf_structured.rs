#![no_main]
//! Bytes -> a glTF of valid shape (what raw-byte fuzzing rarely reaches
//! past the JSON parser): a few positions and index arrays in one buffer
//! (a `data:` URI or a GLB BIN chunk), accessors that share buffer views
//! at other offsets, strides and counts (some out of range, some without a
//! view), meshes whose primitives share accessors in every topology mode,
//! nodes that instance them under TRS or matrix transforms (some
//! projective or non-finite) in trees, cycles and shared children,
//! scenes, and `extras` of every JSON type -> the glTF loader under small
//! limits -> adjacency, topology and a watertight volume (`common::check`).
//! A crash is a panic or a volume that is not watertight.

use libfuzzer_sys::fuzz_target;

#[path = "common.rs"]
mod common;

/// The bytes, one at a time (zeros once they run out).
struct Bytes<'a>(std::slice::Iter<'a, u8>);

impl Bytes<'_> {
    fn byte(&mut self) -> u8 {
        self.0.next().copied().unwrap_or(0)
    }
    fn below(&mut self, n: usize) -> usize {
        self.byte() as usize % n.max(1)
    }
    fn chance(&mut self, in_eight: u8) -> bool {
        self.byte() % 8 < in_eight
    }
    /// A coordinate on a coarse grid (shared vertices), rarely extreme.
    fn coordinate(&mut self) -> f32 {
        match self.byte() {
            255 => 1e30,
            254 => -0.0,
            b => (b % 9) as f32 * 0.5 - 2.0,
        }
    }
    /// `"extras": …` of any JSON type, or nothing.
    fn extras(&mut self) -> String {
        let v = match self.below(10) {
            0 => "[1, \"a\", {}]",
            1 => "\"text\"",
            2 => "-3.5e2",
            3 => "true",
            4 => "null",
            5 => "{\"k\": [null, false]}",
            _ => return String::new(),
        };
        format!(", \"extras\": {v}")
    }
}

fn base64(bytes: &[u8]) -> String {
    const A: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::new();
    for c in bytes.chunks(3) {
        let n = (c[0] as u32) << 16 | (*c.get(1).unwrap_or(&0) as u32) << 8 | *c.get(2).unwrap_or(&0) as u32;
        for k in 0..4 {
            if k <= c.len() {
                out.push(A[(n >> (18 - 6 * k) & 63) as usize] as char);
            } else {
                out.push('=');
            }
        }
    }
    out
}

fn glb(json: &str, bin: &[u8]) -> Vec<u8> {
    let mut json = json.as_bytes().to_vec();
    while json.len() % 4 != 0 {
        json.push(b' ');
    }
    let mut bin = bin.to_vec();
    while bin.len() % 4 != 0 {
        bin.push(0);
    }
    let mut out = b"glTF".to_vec();
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&((28 + json.len() + bin.len()) as u32).to_le_bytes());
    out.extend_from_slice(&(json.len() as u32).to_le_bytes());
    out.extend_from_slice(b"JSON");
    out.extend_from_slice(&json);
    out.extend_from_slice(&(bin.len() as u32).to_le_bytes());
    out.extend_from_slice(b"BIN\0");
    out.extend_from_slice(&bin);
    out
}

fuzz_target!(init: common::init(), |data: &[u8]| {
    let mut b = Bytes(data.iter());
    // the buffer: positions, then u32 indices, then u16 indices
    let vertices = 3 + b.below(14);
    let mut bin = Vec::new();
    for _ in 0..vertices * 3 {
        bin.extend_from_slice(&b.coordinate().to_le_bytes());
    }
    let positions_len = bin.len();
    let indices = 3 * (1 + b.below(12));
    for _ in 0..indices {
        // now and then one past the last vertex
        bin.extend_from_slice(&(b.below(vertices + 1) as u32).to_le_bytes());
    }
    let u32_len = bin.len() - positions_len;
    for _ in 0..indices {
        bin.extend_from_slice(&(b.below(vertices) as u16).to_le_bytes());
    }
    let u16_len = indices * 2;
    let as_glb = b.chance(4);
    let buffer = if as_glb {
        format!("{{\"byteLength\": {}{}}}", bin.len(), b.extras())
    } else {
        format!(
            "{{\"byteLength\": {}, \"uri\": \"data:application/octet-stream;base64,{}\"{}}}",
            bin.len(),
            base64(&bin),
            b.extras()
        )
    };
    let views = format!(
        "[{{\"buffer\": 0, \"byteLength\": {positions_len}{}}},
          {{\"buffer\": 0, \"byteOffset\": {positions_len}, \"byteLength\": {u32_len}}},
          {{\"buffer\": 0, \"byteOffset\": {}, \"byteLength\": {u16_len}}}]",
        if b.chance(1) { ", \"byteStride\": 12" } else { "" },
        positions_len + u32_len
    );
    // accessor 0: positions; then index accessors sharing views 1 and 2
    let mut accessors = vec![format!(
        "{{\"bufferView\": 0, \"componentType\": 5126, \"count\": {}, \"type\": \"VEC3\"{}}}",
        if b.chance(1) { vertices + 1 } else { vertices },
        b.extras()
    )];
    for _ in 0..1 + b.below(4) {
        let wide = b.chance(4);
        let (view, size) = if wide { (1, 4) } else { (2, 2) };
        let skip = b.below(indices / 3) * 3;
        let count = (indices - skip).min(3 * (1 + b.below(indices / 3)));
        let no_view = b.chance(1) && b.chance(2);
        accessors.push(format!(
            "{{{}\"byteOffset\": {}, \"componentType\": {}, \"count\": {count}, \"type\": \"SCALAR\"{}}}",
            if no_view { String::new() } else { format!("\"bufferView\": {view}, ") },
            skip * size,
            if wide { 5125 } else { 5123 },
            b.extras()
        ));
    }
    let meshes: Vec<String> = (0..1 + b.below(3))
        .map(|_| {
            let primitives: Vec<String> = (0..1 + b.below(4))
                .map(|_| {
                    let indices = match b.below(accessors.len() + 1) {
                        0 => String::new(),
                        a => format!(", \"indices\": {}", a.min(accessors.len() - 1)),
                    };
                    format!(
                        "{{\"attributes\": {{\"POSITION\": 0}}{indices}, \"mode\": {}{}}}",
                        [4, 4, 4, 5, 6, 0, 1, 3][b.below(8)],
                        b.extras()
                    )
                })
                .collect();
            format!("{{\"primitives\": [{}]{}}}", primitives.join(","), b.extras())
        })
        .collect();
    let node_count = 1 + b.below(8);
    let nodes: Vec<String> = (0..node_count)
        .map(|i| {
            let mut fields = Vec::new();
            if b.chance(6) {
                fields.push(format!("\"mesh\": {}", b.below(meshes.len())));
            }
            // children after this node (trees), sometimes before it (cycles,
            // shared children)
            let mut children = Vec::new();
            for _ in 0..b.below(3) {
                let c = if b.chance(1) {
                    b.below(node_count)
                } else {
                    (i + 1 + b.below(node_count)).min(node_count - 1)
                };
                if c != i || b.chance(1) {
                    children.push(c.to_string());
                }
            }
            if !children.is_empty() {
                fields.push(format!("\"children\": [{}]", children.join(",")));
            }
            match b.below(6) {
                0 => fields.push(format!(
                    "\"translation\": [{}, {}, {}]",
                    b.coordinate(),
                    b.coordinate(),
                    b.coordinate()
                )),
                1 => fields.push(format!(
                    "\"scale\": [{}, {}, {}]",
                    b.coordinate(),
                    b.coordinate(),
                    b.coordinate()
                )),
                2 => fields.push(format!(
                    "\"rotation\": [{}, {}, {}, {}]",
                    b.coordinate(),
                    b.coordinate(),
                    b.coordinate(),
                    b.coordinate()
                )),
                3 => {
                    let m: Vec<String> = (0..16)
                        .map(|k| match k {
                            15 => "1".to_owned(),
                            3 | 7 | 11 if !b.chance(1) => "0".to_owned(),
                            _ => b.coordinate().to_string(),
                        })
                        .collect();
                    fields.push(format!("\"matrix\": [{}]", m.join(",")));
                }
                _ => {}
            }
            format!("{{{}{}}}", fields.join(", "), b.extras())
        })
        .collect();
    let roots: Vec<String> = (0..1 + b.below(3)).map(|_| b.below(node_count).to_string()).collect();
    let json = format!(
        "{{\"asset\": {{\"version\": \"2.0\"{}}}{},
          \"buffers\": [{buffer}], \"bufferViews\": {views},
          \"accessors\": [{}], \"meshes\": [{}], \"nodes\": [{}],
          \"scenes\": [{{\"nodes\": [{}]}}], \"scene\": 0}}",
        b.extras(),
        b.extras(),
        accessors.join(","),
        meshes.join(","),
        nodes.join(","),
        roots.join(",")
    );
    let file = if as_glb { glb(&json, &bin) } else { json.into_bytes() };
    common::check(shadow_volume::io::load::load_gltf_from_slice_with(
        &file,
        None,
        &common::LIMITS,
    ));
});
