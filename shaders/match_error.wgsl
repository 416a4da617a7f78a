// Matching error of every candidate tile against every aligned K x K superpixel (section 5.1,
// Eq. 1-4), in the exact integers of src/matching/error.rs so that the GPU and the CPU reference
// (`CpuScorer`) rank identically:
//   Error(D, T) = alpha E_avg + beta E_max + gamma E_grad, brought onto the denominator
//   2 K^2 (K-1)^2: alpha sum 2 (K-1)^2 + beta max 2 K^2 (K-1)^2 + gamma grad K^2, weights in tenths;
//   for K = 1 it is |D - T|.
// Host side: src/gpu/match_error.rs. One workgroup scores WG consecutive superpixels of one
// superpixel row: their K x (WG K) cells are loaded once, coalesced, into workgroup memory.

// Tile side, set per pipeline (1 ..= 8).
override K: u32 = 4u;

const WG: u32 = 64u;
// Most candidates `rank` keeps per superpixel; more are ranked on the host from `errors`.
const MAX_KEEP: u32 = 32u;
const NONE: u32 = 0xffffffffu;

// Mirrors `MatchParams` in src/gpu/match_error.rs.
struct Params {
    // Cells per row of the uploaded rectangle (its superpixels times K).
    cols: u32,
    // Superpixels per row and rows of superpixels in the rectangle.
    across: u32,
    down: u32,
    n_cands: u32,
    keep: u32,
    // A superpixel is uniform when the sum of its doubled gradient magnitudes is at most this
    // (`is_uniform`, precomputed exactly on the host; -1: never).
    uniform_limit: i32,
    pad0: u32,
    pad1: u32,
}

@group(0) @binding(0) var<uniform> params: Params;
// Quantised densities of the rectangle, row-major, two u16 per word (low half first).
@group(0) @binding(1) var<storage, read> cells: array<u32>;
// Per candidate: K x K densities, then the (K-1)^2 doubled gradient magnitudes (`gradients`).
@group(0) @binding(2) var<storage, read> cands: array<u32>;
// `rank`: per superpixel `keep` pairs (error, candidate); `errors`: per superpixel `n_cands` errors.
@group(0) @binding(3) var<storage, read_write> out: array<u32>;

// K rows of WG K cells.
var<workgroup> strip: array<u32, WG * K * K>;

// The superpixel of this invocation, its gradients and its Eq. 1 coefficients.
var<private> spx: array<u32, 64>;
var<private> spx_grad: array<u32, 49>;
var<private> coef: vec3<u32>;

fn cell(i: u32) -> u32 {
    return (cells[i >> 1u] >> ((i & 1u) * 16u)) & 0xffffu;
}

fn absdiff(a: u32, b: u32) -> u32 {
    return max(a, b) - min(a, b);
}

// Loads the cells of superpixels bx WG .. bx WG + WG of superpixel row j into `strip`.
fn load_strip(bx: u32, j: u32, lid: u32) {
    let width = WG * K;
    let x0 = bx * width;
    for (var e = lid; e < K * width; e += WG) {
        let r = e / width;
        let col = x0 + e % width;
        var v = 0u;
        if (col < params.cols) {
            v = cell((j * K + r) * params.cols + col);
        }
        strip[e] = v;
    }
}

// Copies this invocation's superpixel out of `strip`, computes its gradients (`gradient2`) and
// picks the weight set by `is_uniform` (section 5.1.1).
fn take_patch(lid: u32) {
    let width = WG * K;
    for (var r = 0u; r < K; r++) {
        for (var c = 0u; c < K; c++) {
            spx[r * K + c] = strip[r * width + lid * K + c];
        }
    }
    var total = 0u;
    for (var r = 0u; r + 1u < K; r++) {
        for (var c = 0u; c + 1u < K; c++) {
            let a = i32(spx[r * K + c]);
            let b = i32(spx[r * K + c + 1u]);
            let d = i32(spx[(r + 1u) * K + c]);
            let e = i32(spx[(r + 1u) * K + c + 1u]);
            let g = u32(abs(b - a + e - d) + abs(d - a + e - b));
            spx_grad[r * (K - 1u) + c] = g;
            total += g;
        }
    }
    // Weights in tenths: uniform (0.2, 0.6, 0.2), otherwise (0.4, 0.2, 0.4).
    var w = vec3<u32>(4u, 2u, 4u);
    if (K == 1u || i32(total) <= params.uniform_limit) {
        w = vec3<u32>(2u, 6u, 2u);
    }
    let inner = (K - 1u) * (K - 1u);
    let cellsn = K * K;
    coef = w * vec3<u32>(2u * inner, 2u * cellsn * inner, cellsn);
}

// Eq. 1 times `error_scale(K)` for candidate c.
fn error_of(c: u32) -> u32 {
    let stride = K * K + (K - 1u) * (K - 1u);
    let base = c * stride;
    var sum = 0u;
    var mx = 0u;
    for (var t = 0u; t < K * K; t++) {
        let e = absdiff(spx[t], cands[base + t]);
        sum += e;
        mx = max(mx, e);
    }
    if (K == 1u) {
        return sum;
    }
    var gd = 0u;
    for (var t = 0u; t < (K - 1u) * (K - 1u); t++) {
        gd += absdiff(spx_grad[t], cands[base + K * K + t]);
    }
    return coef.x * sum + coef.y * mx + coef.z * gd;
}

// The `keep` best candidates per superpixel, sorted by error then candidate index, exactly like
// `insert_ranked`: candidates arrive in index order, so a newcomer only passes strictly smaller
// errors.
@compute @workgroup_size(64)
fn rank(
    @builtin(workgroup_id) wg: vec3<u32>,
    @builtin(num_workgroups) groups: vec3<u32>,
    @builtin(local_invocation_index) lid: u32,
) {
    let j = wg.y;
    for (var bx = wg.x; bx * WG < params.across; bx += groups.x) {
        load_strip(bx, j, lid);
        workgroupBarrier();
        let i = bx * WG + lid;
        if (i < params.across) {
            take_patch(lid);
            var top_e: array<u32, MAX_KEEP>;
            var top_c: array<u32, MAX_KEEP>;
            for (var s = 0u; s < params.keep; s++) {
                top_e[s] = NONE;
                top_c[s] = NONE;
            }
            let last = params.keep - 1u;
            for (var c = 0u; c < params.n_cands; c++) {
                let e = error_of(c);
                if (e < top_e[last]) {
                    var s = last;
                    while (s > 0u && top_e[s - 1u] > e) {
                        top_e[s] = top_e[s - 1u];
                        top_c[s] = top_c[s - 1u];
                        s--;
                    }
                    top_e[s] = e;
                    top_c[s] = c;
                }
            }
            let at = (j * params.across + i) * params.keep * 2u;
            for (var s = 0u; s < params.keep; s++) {
                out[at + 2u * s] = top_e[s];
                out[at + 2u * s + 1u] = top_c[s];
            }
        }
        workgroupBarrier();
    }
}

// Every candidate's error per superpixel, for rankings longer than MAX_KEEP and for checks.
@compute @workgroup_size(64)
fn errors(
    @builtin(workgroup_id) wg: vec3<u32>,
    @builtin(num_workgroups) groups: vec3<u32>,
    @builtin(local_invocation_index) lid: u32,
) {
    let j = wg.y;
    for (var bx = wg.x; bx * WG < params.across; bx += groups.x) {
        load_strip(bx, j, lid);
        workgroupBarrier();
        let i = bx * WG + lid;
        if (i < params.across) {
            take_patch(lid);
            let at = (j * params.across + i) * params.n_cands;
            for (var c = 0u; c < params.n_cands; c++) {
                out[at + c] = error_of(c);
            }
        }
        workgroupBarrier();
    }
}
