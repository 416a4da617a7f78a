// The halftone raster of a plan (section 6: what is cut is what was counted): packed 1-bit lines,
// black = 0, most significant bit first, exactly the bytes of `CpuHalftone::strip`. Each
// (geometry, rotation) is given as the black runs of each of its pixel rows, taken on the host
// from the same `tile::rasterize` raster the CPU renderer blits; each invocation packs 4 bytes.
// Host side: src/gpu/render.rs.

const NONE: u32 = 0xffffffffu;

// Mirrors `RenderParams` in src/gpu/render.rs.
struct Params {
    // Cells per row, pixels per cell, bytes per packed line, image width in pixels.
    cols: u32,
    px: u32,
    stride: u32,
    width: u32,
    // First image line of this batch, its number of lines, and the first cell row uploaded.
    line0: u32,
    lines: u32,
    row0: u32,
    // Workgroups per row of the dispatch grid.
    groups_x: u32,
}

@group(0) @binding(0) var<uniform> params: Params;
// Per cell of the uploaded rows: geometry * 4 + rotation, or NONE (white).
@group(0) @binding(1) var<storage, read> cells: array<u32>;
// Per (geometry * 4 + rotation) * px + pixel row: index of its first run; one more at the end.
@group(0) @binding(2) var<storage, read> row_start: array<u32>;
// Black runs: first pixel | one past the last << 16.
@group(0) @binding(3) var<storage, read> runs: array<u32>;
@group(0) @binding(4) var<storage, read_write> out: array<u32>;

// Whether pixel x of image line `line` is black.
fn black(line: u32, x: u32) -> bool {
    if (x >= params.width) {
        return false;
    }
    let row = line / params.px;
    let cell = cells[(row - params.row0) * params.cols + x / params.px];
    if (cell == NONE) {
        return false;
    }
    let r = cell * params.px + line % params.px;
    let lx = x % params.px;
    for (var i = row_start[r]; i < row_start[r + 1u]; i++) {
        let run = runs[i];
        if (lx >= (run & 0xffffu) && lx < (run >> 16u)) {
            return true;
        }
    }
    return false;
}

@compute @workgroup_size(64)
fn strip(@builtin(workgroup_id) wg: vec3<u32>, @builtin(local_invocation_index) lid: u32) {
    let word = (wg.y * params.groups_x + wg.x) * 64u + lid;
    let total = params.lines * params.stride;
    if (word * 4u >= total) {
        return;
    }
    var packed = 0u;
    for (var j = 0u; j < 4u; j++) {
        let b = word * 4u + j;
        var byte = 0xffu;
        if (b < total) {
            let line = params.line0 + b / params.stride;
            let x0 = (b % params.stride) * 8u;
            for (var bit = 0u; bit < 8u; bit++) {
                if (black(line, x0 + bit)) {
                    byte &= ~(0x80u >> bit);
                }
            }
        }
        packed |= byte << (8u * j);
    }
    out[word] = packed;
}
