// A caster's pose refitted on the GPU from an engine's own position
// buffer (e.g. the output of its compute skinning): positions copied and
// face planes n = (b − a) × (c − a), d = −n·a computed in f32, in the
// order volume::edge_mesh::refit_plane computes them on the CPU, each
// written where the path reads it (the edge mesh's vertices, the compute
// caster's words).

struct Params {
    // in f32 words: where the first position starts, and from one
    // position to the next
    offset: u32,
    stride: u32,
    // position targets (map[0 ..]), plane targets (map[plane_base ..]),
    // faces (map[face_base ..], three input vertices each)
    positions: u32,
    planes: u32,
    plane_base: u32,
    face_base: u32,
    pad0: u32,
    pad1: u32,
}

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var<storage, read> source: array<f32>;
// (input vertex, destination word) per position; (face, destination word)
// per plane; three input vertices per face
@group(0) @binding(2) var<storage, read> map: array<u32>;
@group(0) @binding(3) var<storage, read_write> target_words: array<u32>;

fn load(v: u32) -> vec3<f32> {
    let b = params.offset + v * params.stride;
    return vec3<f32>(source[b], source[b + 1u], source[b + 2u]);
}

@compute @workgroup_size(64)
fn cs_refit(@builtin(global_invocation_id) id: vec3<u32>) {
    let i = id.x;
    if i < params.positions {
        let p = load(map[2u * i]);
        let at = map[2u * i + 1u];
        target_words[at] = bitcast<u32>(p.x);
        target_words[at + 1u] = bitcast<u32>(p.y);
        target_words[at + 2u] = bitcast<u32>(p.z);
    }
    if i < params.planes {
        let k = params.plane_base + 2u * i;
        let f = params.face_base + 3u * map[k];
        let at = map[k + 1u];
        let a = load(map[f]);
        let b = load(map[f + 1u]);
        let c = load(map[f + 2u]);
        let e = b - a;
        let g = c - a;
        let nx = e.y * g.z - e.z * g.y;
        let ny = e.z * g.x - e.x * g.z;
        let nz = e.x * g.y - e.y * g.x;
        let d = -(nx * a.x + ny * a.y + nz * a.z);
        target_words[at] = bitcast<u32>(nx);
        target_words[at + 1u] = bitcast<u32>(ny);
        target_words[at + 2u] = bitcast<u32>(nz);
        target_words[at + 3u] = bitcast<u32>(d);
    }
}
