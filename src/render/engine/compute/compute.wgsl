// The compute path of GPU-built shadow volumes (public as
// `shadow_volume::render::COMPUTE_WGSL`): per light, one pass computes
// the facing of every face, one visits every edge and appends its side
// quads (with multiplicity), one appends the caps, and one thread turns
// the counters into four `DrawIndirectArgs` — sides, light cap, reversed
// light cap (drawn with the opposite front face), dark cap — drawn with
// `draw_indirect` by the `VOLUME_WGSL` pipelines (non-indexed `vec4<f32>`
// triangles, `w = 0` at infinity).
//
// Group 0:
//   binding 0 (uniform): `Params` below, 96 bytes.
//   binding 1 (storage, read): the caster, `u32` words (f32 as bits):
//     planes (4 a face) at `plane_off`, welded positions (3 a vertex) at
//     `pos_off`, triangles (3 a face) at `tri_off`, the two-face edges
//     (forward face, backward face, u, v) at `pair_off`, the other edges
//     (entry start, entry end, u, v) at `other_off`, and their packed
//     entries (`face << 1 | reversed`) at `entry_off`.
//   binding 2 (storage, read_write): facing, one `i32` a face.
//   binding 3 (storage, read_write): the output vertices, `vec4<f32>`;
//     region k (sides, light cap, reversed light cap, dark cap) starts at
//     `base[k]` and holds `capacity[k]` vertices.
//   binding 4 (storage, read_write): the counters, `u32` words: 4 ×
//     DrawIndirectArgs (words 0..16), the vertices each region asked for
//     (16..20), status bits (20: 1 = overflow, 2 = light at a vertex).
//     Cleared to 0 before each light.
//
// The rules are the CPU's (`volume::facing` Fast, `volume::silhouette`,
// `volume::extrude::emit_sides`, `volume::caps::emit_caps`): the same
// f32 facing formula, multiplicities, quad orientation and diagonal,
// directional sides as one triangle, caps and their windings.

struct Params {
    light: vec4<f32>,
    face_count: u32,
    pair_count: u32,
    other_count: u32,
    // bit 0: robust scheme; bit 1: directional light; bit 2: triangles
    // written rotated first-to-last (`render::to_draw_order`, GL)
    flags: u32,
    plane_off: u32,
    pos_off: u32,
    tri_off: u32,
    pair_off: u32,
    other_off: u32,
    entry_off: u32,
    pad0: u32,
    pad1: u32,
    capacity: vec4<u32>,
    base: vec4<u32>,
}

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var<storage, read> mesh: array<u32>;
@group(0) @binding(2) var<storage, read_write> facing: array<i32>;
@group(0) @binding(3) var<storage, read_write> out_vertices: array<vec4<f32>>;
@group(0) @binding(4) var<storage, read_write> counters: array<atomic<u32>>;

const SIDES: u32 = 0u;
const LIGHT_CAP: u32 = 1u;
const REVERSED_CAP: u32 = 2u;
const DARK_CAP: u32 = 3u;
const REQUESTED: u32 = 16u;
const STATUS: u32 = 20u;
const STATUS_OVERFLOW: u32 = 1u;
const STATUS_LIGHT_AT_VERTEX: u32 = 2u;

fn thread_index(gid: vec3<u32>, groups: vec3<u32>) -> u32 {
    return gid.x + gid.y * groups.x * 64u;
}

fn robust() -> bool {
    return (params.flags & 1u) != 0u;
}

fn directional() -> bool {
    return (params.flags & 2u) != 0u;
}

// bit 2: the backend draws triangles rotated first-to-last
// (`render::to_draw_order`: GL's provoking vertex is the last)
fn rotated() -> bool {
    return (params.flags & 4u) != 0u;
}

// One output triangle at `o`, in the backend's draw order.
fn put(o: u32, a: vec4<f32>, b: vec4<f32>, c: vec4<f32>) {
    if rotated() {
        out_vertices[o] = b;
        out_vertices[o + 1u] = c;
        out_vertices[o + 2u] = a;
    } else {
        out_vertices[o] = a;
        out_vertices[o + 1u] = b;
        out_vertices[o + 2u] = c;
    }
}

fn position(v: u32) -> vec3<f32> {
    let o = params.pos_off + 3u * v;
    return vec3<f32>(bitcast<f32>(mesh[o]), bitcast<f32>(mesh[o + 1u]), bitcast<f32>(mesh[o + 2u]));
}

fn finite(v: u32) -> vec4<f32> {
    return vec4<f32>(position(v), 1.0);
}

// `VertexPairs::extrude`: p − l for a point light, −l for a directional one.
fn infinite(v: u32) -> vec4<f32> {
    let l = params.light.xyz;
    if directional() {
        return vec4<f32>(-l, 0.0);
    }
    let d = position(v) - l;
    if all(d == vec3<f32>(0.0)) {
        atomicOr(&counters[STATUS], STATUS_LIGHT_AT_VERTEX);
    }
    return vec4<f32>(d, 0.0);
}

// Reserves `n` vertices of region `k`; the first one's index, or
// 0xffffffff when they do not fit (the counter still records them).
fn reserve(k: u32, n: u32) -> u32 {
    let slot = atomicAdd(&counters[REQUESTED + k], n);
    if slot + n > params.capacity[k] || slot + n < slot {
        return 0xffffffffu;
    }
    return params.base[k] + slot;
}

@compute @workgroup_size(64)
fn cs_facing(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>) {
    let f = thread_index(gid, groups);
    if f >= params.face_count {
        return;
    }
    let o = params.plane_off + 4u * f;
    let p = vec4<f32>(bitcast<f32>(mesh[o]), bitcast<f32>(mesh[o + 1u]), bitcast<f32>(mesh[o + 2u]), bitcast<f32>(mesh[o + 3u]));
    let l = params.light;
    let s = p.x * l.x + p.y * l.y + p.z * l.z + p.w * l.w;
    var r = 0;
    if s > 0.0 {
        r = 1;
    } else if s < 0.0 {
        r = -1;
    }
    facing[f] = r;
}

// A face's weight: its facing (robust) or whether it is lit (closed).
fn value(f: u32) -> i32 {
    let s = facing[f];
    if robust() {
        return s;
    }
    return max(s, 0);
}

fn emit_sides(u: u32, v: u32, m: i32) {
    var p = u;
    var q = v;
    if m > 0 {
        p = v;
        q = u;
    }
    let n = u32(abs(m));
    let per = select(6u, 3u, directional());
    let at = reserve(SIDES, n * per);
    if at == 0xffffffffu {
        return;
    }
    let pf = finite(p);
    let qf = finite(q);
    let pi = infinite(p);
    let qi = infinite(q);
    for (var k = 0u; k < n; k++) {
        let o = at + k * per;
        if m > 0 {
            put(o, pf, qf, qi);
            if !directional() {
                put(o + 3u, pf, qi, pi);
            }
        } else if directional() {
            put(o, qi, pf, qf);
        } else {
            put(o, qi, pi, pf);
            put(o + 3u, qi, pf, qf);
        }
    }
}

@compute @workgroup_size(64)
fn cs_edges(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>) {
    let e = thread_index(gid, groups);
    if e < params.pair_count {
        let o = params.pair_off + 4u * e;
        let m = value(mesh[o]) - value(mesh[o + 1u]);
        if m != 0 {
            emit_sides(mesh[o + 2u], mesh[o + 3u], m);
        }
        return;
    }
    let k = e - params.pair_count;
    if k >= params.other_count {
        return;
    }
    let o = params.other_off + 4u * k;
    var m = 0;
    for (var i = mesh[o]; i < mesh[o + 1u]; i++) {
        let x = mesh[params.entry_off + i];
        let w = value(x >> 1u);
        if (x & 1u) != 0u {
            m -= w;
        } else {
            m += w;
        }
    }
    if m != 0 {
        emit_sides(mesh[o + 2u], mesh[o + 3u], m);
    }
}

fn emit_triangle(k: u32, a: vec4<f32>, b: vec4<f32>, c: vec4<f32>) {
    let at = reserve(k, 3u);
    if at == 0xffffffffu {
        return;
    }
    put(at, a, b, c);
}

@compute @workgroup_size(64)
fn cs_caps(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>) {
    let f = thread_index(gid, groups);
    if f >= params.face_count {
        return;
    }
    let s = facing[f];
    if s == 0 || (s < 0 && !robust()) {
        return;
    }
    let o = params.tri_off + 3u * f;
    let a = mesh[o];
    let b = mesh[o + 1u];
    let c = mesh[o + 2u];
    if s > 0 {
        emit_triangle(LIGHT_CAP, finite(a), finite(b), finite(c));
        if !directional() {
            emit_triangle(DARK_CAP, infinite(a), infinite(c), infinite(b));
        }
    } else {
        // stored in the face's order, drawn with the opposite front face
        emit_triangle(REVERSED_CAP, finite(a), finite(b), finite(c));
        if !directional() {
            emit_triangle(DARK_CAP, infinite(a), infinite(b), infinite(c));
        }
    }
}

@compute @workgroup_size(1)
fn cs_finish() {
    var status = atomicLoad(&counters[STATUS]);
    for (var k = 0u; k < 4u; k++) {
        if atomicLoad(&counters[REQUESTED + k]) > params.capacity[k] {
            status |= STATUS_OVERFLOW;
        }
    }
    atomicStore(&counters[STATUS], status);
    for (var k = 0u; k < 4u; k++) {
        var n = atomicLoad(&counters[REQUESTED + k]);
        if status != 0u {
            n = 0u; // nothing rather than a wrong volume
        }
        atomicStore(&counters[4u * k], n);
        atomicStore(&counters[4u * k + 1u], 1u);
        atomicStore(&counters[4u * k + 2u], params.base[k]);
        atomicStore(&counters[4u * k + 3u], 0u);
    }
}
