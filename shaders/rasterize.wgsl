// Black coverage of candidate tiles by supersampling (section 4.1: a tile's density is its black
// area), per k x k sub-cell: the rule of `tile::rasterize`, a sample (x + 0.5, y + 0.5) / size is
// black when an odd number of outline crossings of its row lie at or left of it (even-odd).
// Host side: src/gpu/rasterize.rs. One workgroup per tile; each invocation fills sample rows.

const WG: u32 = 64u;
// Samples per side at most 32 MAX_WORDS; sub-cells at most 8 x 8.
const MAX_WORDS: u32 = 32u;
const MAX_CELLS: u32 = 64u;

// Mirrors `RasterParams` in src/gpu/rasterize.rs.
struct Params {
    n_tiles: u32,
    // Samples per side of the unit tile, a multiple of k.
    size: u32,
    k: u32,
    // Words of one sample row: ceil(size / 32).
    words: u32,
}

@group(0) @binding(0) var<uniform> params: Params;
// Outline segments (a.x, a.y, b.x, b.y) of every ring of every tile of this chunk.
@group(0) @binding(1) var<storage, read> segs: array<vec4<f32>>;
// Per tile: (first segment, segment count).
@group(0) @binding(2) var<storage, read> tiles: array<vec2<u32>>;
// Per tile: black samples of each sub-cell, row-major.
@group(0) @binding(3) var<storage, read_write> counts: array<u32>;

var<workgroup> acc: array<atomic<u32>, MAX_CELLS>;

// Black samples among bits lo .. hi of a row.
fn count_bits(bits: ptr<function, array<u32, MAX_WORDS>>, lo: u32, hi: u32) -> u32 {
    var n = 0u;
    for (var w = lo >> 5u; w * 32u < hi; w++) {
        var mask = 0xffffffffu;
        let first = w * 32u;
        if (lo > first) {
            mask &= 0xffffffffu << (lo - first);
        }
        if (hi < first + 32u) {
            mask &= 0xffffffffu >> (first + 32u - hi);
        }
        n += countOneBits((*bits)[w] & mask);
    }
    return n;
}

@compute @workgroup_size(64)
fn coverage(
    @builtin(workgroup_id) wg: vec3<u32>,
    @builtin(num_workgroups) groups: vec3<u32>,
    @builtin(local_invocation_index) lid: u32,
) {
    let size = params.size;
    let k = params.k;
    let sub = size / k;
    let fsize = f32(size);
    for (var t = wg.x; t < params.n_tiles; t += groups.x) {
        if (lid < MAX_CELLS) {
            atomicStore(&acc[lid], 0u);
        }
        workgroupBarrier();
        let first = tiles[t].x;
        let n = tiles[t].y;
        for (var y = lid; y < size; y += WG) {
            let sy = (f32(y) + 0.5) / fsize;
            // Toggle the first sample at or right of each crossing, then prefix-XOR the row.
            var bits: array<u32, MAX_WORDS>;
            for (var s = first; s < first + n; s++) {
                let g = segs[s];
                if ((g.y <= sy) != (g.w <= sy)) {
                    let x = g.x + (sy - g.y) / (g.w - g.y) * (g.z - g.x);
                    let at = ceil(x * fsize - 0.5);
                    if (at < fsize) {
                        let i = u32(max(at, 0.0));
                        bits[i >> 5u] ^= 1u << (i & 31u);
                    }
                }
            }
            var carry = 0u;
            for (var w = 0u; w < params.words; w++) {
                var v = bits[w];
                v ^= v << 1u;
                v ^= v << 2u;
                v ^= v << 4u;
                v ^= v << 8u;
                v ^= v << 16u;
                v ^= carry;
                carry = select(0u, 0xffffffffu, (v >> 31u) != 0u);
                bits[w] = v;
            }
            let row = (y / sub) * k;
            for (var cx = 0u; cx < k; cx++) {
                let black = count_bits(&bits, cx * sub, cx * sub + sub);
                if (black != 0u) {
                    atomicAdd(&acc[row + cx], black);
                }
            }
        }
        workgroupBarrier();
        if (lid < k * k) {
            counts[t * k * k + lid] = atomicLoad(&acc[lid]);
        }
        workgroupBarrier();
    }
}
