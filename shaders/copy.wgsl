// A copy of one storage buffer into another, 16 bytes an invocation: the memory bandwidth that a
// kernel itself sees, the bound of the limit column of `wangfab bench` on the GPU (its CPU twin
// is a memcpy). Host side: src/gpu/bandwidth.rs.

const WG: u32 = 256u;

// Mirrors `CopyParams` in src/gpu/bandwidth.rs.
struct Params {
    // 16-byte words to copy, and workgroups per row of the dispatch grid.
    words: u32,
    groups_x: u32,
    pad0: u32,
    pad1: u32,
}

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var<storage, read> src: array<vec4<u32>>;
@group(0) @binding(2) var<storage, read_write> dst: array<vec4<u32>>;

@compute @workgroup_size(WG)
fn copy(@builtin(workgroup_id) group: vec3<u32>, @builtin(local_invocation_index) lid: u32) {
    let i = (group.y * params.groups_x + group.x) * WG + lid;
    if (i < params.words) {
        dst[i] = src[i];
    }
}
