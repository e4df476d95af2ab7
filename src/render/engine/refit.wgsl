// The edge mesh refitted on the GPU from an engine's own position buffer
// (e.g. the output of its compute skinning): per edge-mesh vertex, its
// welded vertex's position and its face's plane n = (b − a) × (c − a),
// d = −n·a, in f32, in the order volume::edge_mesh::emulate_refit
// computes them on the CPU.

struct Params {
    // in f32 words: where the first position starts, and from one
    // position to the next
    offset: u32,
    stride: u32,
    // edge-mesh vertices
    count: u32,
    pad: u32,
}

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var<storage, read> source: array<f32>;
// per edge-mesh vertex: (source vertex, face; 0xffffffff: none)
@group(0) @binding(2) var<storage, read> sources: array<vec2<u32>>;
// per face: its three source vertices
@group(0) @binding(3) var<storage, read> faces: array<u32>;
// the edge mesh's vertex buffer, 8 words a vertex: position, role, plane
@group(0) @binding(4) var<storage, read_write> vertices: array<u32>;

fn load(v: u32) -> vec3<f32> {
    let b = params.offset + v * params.stride;
    return vec3<f32>(source[b], source[b + 1u], source[b + 2u]);
}

@compute @workgroup_size(64)
fn cs_refit(@builtin(global_invocation_id) id: vec3<u32>) {
    let i = id.x;
    if i >= params.count {
        return;
    }
    let s = sources[i];
    let p = load(s.x);
    vertices[8u * i] = bitcast<u32>(p.x);
    vertices[8u * i + 1u] = bitcast<u32>(p.y);
    vertices[8u * i + 2u] = bitcast<u32>(p.z);
    if s.y == 0xffffffffu {
        return; // always extruded: no plane
    }
    let a = load(faces[3u * s.y]);
    let b = load(faces[3u * s.y + 1u]);
    let c = load(faces[3u * s.y + 2u]);
    let e = b - a;
    let f = c - a;
    let nx = e.y * f.z - e.z * f.y;
    let ny = e.z * f.x - e.x * f.z;
    let nz = e.x * f.y - e.y * f.x;
    let d = -(nx * a.x + ny * a.y + nz * a.z);
    vertices[8u * i + 4u] = bitcast<u32>(nx);
    vertices[8u * i + 5u] = bitcast<u32>(ny);
    vertices[8u * i + 6u] = bitcast<u32>(nz);
    vertices[8u * i + 7u] = bitcast<u32>(d);
}
