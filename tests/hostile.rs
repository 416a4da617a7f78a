//! Hostile input and faults: the fuzz campaign's reproducers, each refused with one line and exit
//! code 2 (or exit 1 for a proven no-tiling) leaving the output folder exactly as it was; a
//! signal in the middle of writing; and a proptest-driven fuzz suite of structured mutations of
//! plans, tile sets, boards, images and `.npy` headers against the library's loaders (thousands
//! of cases) and the binary (a few dozen), with the same contract: no panic, one-line errors,
//! nothing written. The fuzz cases are drawn from a fixed seed, so every run tries the same ones.

mod common;

use std::io::Cursor;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::OnceLock;

use proptest::prelude::*;
use proptest::test_runner::RngSeed;
use serde_json::Value;

use common::{crc32, data};
use wangfab::brick::io::read_board;
use wangfab::density::{LoadOptions, load_field};
use wangfab::export::render_cells;
use wangfab::input::decode_image;
use wangfab::plan::{Plan, validate};
use wangfab::tileset::TileSet;

fn wangfab(args: &[&str], cwd: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_wangfab")).args(args).current_dir(cwd).output().expect("wangfab runs")
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// Every path below `dir` with its contents, sorted (`None` when `dir` does not exist).
fn snapshot(dir: &Path) -> Option<Vec<(PathBuf, Vec<u8>)>> {
    if !dir.exists() {
        return None;
    }
    let mut all = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p.clone());
                all.push((p, Vec::new()));
            } else {
                all.push((p.clone(), std::fs::read(&p).unwrap()));
            }
        }
    }
    all.sort();
    Some(all)
}

/// The contract for a refused run: exit `code`, one stderr line (mentioning `expect`), no panic,
/// and `out` (and the folder it is in) exactly as before.
fn assert_refused_with(code: i32, args: &[&str], cwd: &Path, expect: &str) {
    let before = snapshot(cwd);
    let o = wangfab(args, cwd);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(code), "{args:?}: {stderr}");
    assert_eq!(stderr.trim_end().lines().count(), 1, "{args:?}: one line, got {stderr:?}");
    assert!(!stderr.ends_with("\n\n") && !stderr.contains("panicked"), "{args:?}: {stderr:?}");
    assert!(stderr.contains(expect), "{args:?}: {stderr:?} should mention {expect:?}");
    assert!(snapshot(cwd) == before, "{args:?} changed the folder");
}

fn assert_refused(args: &[&str], cwd: &Path, expect: &str) {
    assert_refused_with(2, args, cwd, expect)
}

/// A plan, a tile set and a board written by the binary once, as text.
struct Bases {
    plan: String,
    tileset: String,
    board: String,
}

fn bases() -> &'static Bases {
    static BASES: OnceLock<Bases> = OnceLock::new();
    BASES.get_or_init(|| {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path();
        let horse = data("horse.png");
        assert!(wangfab(&["tile", s(&horse), "--cols", "12", "--out", s(out)], out).status.success());
        let set = out.join("set.json");
        assert!(wangfab(&["tileset", "--sizes", "1,2", "--out", s(&set)], out).status.success());
        let mask = data("brick/smiley-mask.png");
        assert!(wangfab(&["brick", s(&mask), "--no-images", "--out", s(out)], out).status.success());
        let read = |p: PathBuf| std::fs::read_to_string(p).unwrap();
        Bases {
            plan: read(out.join("plan.json")),
            tileset: read(set),
            board: read(out.join("smiley-mask.bricks.json")),
        }
    })
}

fn png_chunk(kind: &[u8], body: &[u8]) -> Vec<u8> {
    let mut c = kind.to_vec();
    c.extend(body);
    let mut out = (body.len() as u32).to_be_bytes().to_vec();
    out.extend(&c);
    out.extend(crc32(&c).to_be_bytes());
    out
}

/// A 1-bit grey PNG whose header claims `w x h` pixels, with an empty image stream and its IEND:
/// what is refused from the header must be refused before the stream is read.
fn png_1bit_header(w: u32, h: u32) -> Vec<u8> {
    let mut ihdr = w.to_be_bytes().to_vec();
    ihdr.extend(h.to_be_bytes());
    ihdr.extend([1, 0, 0, 0, 0]);
    let mut out = b"\x89PNG\r\n\x1a\n".to_vec();
    out.extend(png_chunk(b"IHDR", &ihdr));
    out.extend(png_chunk(b"IDAT", &[0x78, 0x9c, 0x03, 0x00, 0x00, 0x00, 0x00, 0x01]));
    out.extend(png_chunk(b"IEND", b""));
    out
}

fn jpeg(w: u32, h: u32) -> Vec<u8> {
    let img = image::RgbImage::from_fn(w, h, |x, y| image::Rgb([(x * 7) as u8, (y * 5) as u8, 90]));
    let mut bytes = Vec::new();
    img.write_to(&mut Cursor::new(&mut bytes), image::ImageFormat::Jpeg).unwrap();
    bytes
}

fn png(w: u32, h: u32) -> Vec<u8> {
    let img = image::GrayImage::from_fn(w, h, |x, y| image::Luma([((x * 31 + y * 17) % 256) as u8]));
    let mut bytes = Vec::new();
    img.write_to(&mut Cursor::new(&mut bytes), image::ImageFormat::Png).unwrap();
    bytes
}

/// A folder to run in, with an output folder `o` that already holds a file, so that "exactly as
/// it was" is tested on something.
fn workdir() -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir(dir.path().join("o")).unwrap();
    std::fs::write(dir.path().join("o/keep.txt"), "mine").unwrap();
    dir
}

fn edit_plan(f: impl FnOnce(&mut Value)) -> String {
    let mut v: Value = serde_json::from_str(&bases().plan).unwrap();
    f(&mut v);
    v.to_string()
}

#[test]
fn plans_with_overflowing_sizes_are_refused() {
    let dir = workdir();
    let w = |name: &str, text: String| {
        let p = dir.path().join(name);
        std::fs::write(&p, text).unwrap();
        p.to_str().unwrap().to_string()
    };
    let wrap = w(
        "wrap.json",
        edit_plan(|v| {
            v["grid"] = serde_json::json!({"cols": 1u64 << 32, "rows": 1u64 << 32});
            v["target"]["cols"] = (1u64 << 32).into();
            v["target"]["rows"] = (1u64 << 32).into();
            v["target"]["density"] = serde_json::json!([]);
        }),
    );
    let row = w("row.json", edit_plan(|v| v["placements"][0]["row"] = u64::MAX.into()));
    let dens = w("dens.json", edit_plan(|v| v["target"]["density"][3] = 1.5.into()));
    let range = w("range.json", edit_plan(|v| v["target"]["mapping"]["range"] = serde_json::json!([0.9, 0.1])));
    let hole = w(
        "hole.json",
        edit_plan(|v| {
            let ty = v["tile_types"].as_array_mut().unwrap().iter_mut().find(|t| t.get("parts").is_some()).unwrap();
            ty["parts"][0]["shape"]["hole_radius"] = 0.1.into();
        }),
    );
    for cmd in ["render", "export"] {
        assert_refused(&[cmd, &wrap, "--out", "o"], dir.path(), "target is 4294967296 x 4294967296 with 0 values");
        assert_refused(&[cmd, &row, "--out", "o"], dir.path(), "leaves the grid");
    }
    assert_refused(&["render", &dens, "--out", "o"], dir.path(), "target.density[3] = 1.5");
    assert_refused(&["render", &range, "--out", "o"], dir.path(), "target.mapping.range [0.9, 0.1]");
    assert_refused(&["render", &hole, "--out", "o"], dir.path(), "a cross tile has no hole");
}

#[test]
fn absurd_numbers_are_refused_before_any_work() {
    let dir = workdir();
    let plan = dir.path().join("plan.json");
    std::fs::write(&plan, &bases().plan).unwrap();
    let plan = s(&plan);
    let horse = data("horse.png");
    let horse = s(&horse);
    for (opts, expect) in [
        (&["--min-feature-mm", "1e308"][..], "--min-feature-mm 1e308 is over"),
        (&["--tile-mm", "1e6"], "--tile-mm 1000000 is over 500 mm"),
        (&["--tile-mm", "1e308"], "--tile-mm 1e308 is over"),
        (&["--sheet-mm", "1e308x1e308"], "--sheet-mm width 1e308 is over"),
        (&["--thickness-mm", "1e308"], "--thickness-mm 1e308 is over"),
        (&["--kerf-mm", "-0.1"], "--kerf-mm -0.1 must be zero or a positive number"),
        (&["--tile-mm", "NaN"], "--tile-mm NaN must be a positive number"),
    ] {
        let mut args = vec!["export", plan, "--out", "o"];
        args.extend(opts);
        assert_refused(&args, dir.path(), expect);
    }
    let tile = |extra: &[&'static str], expect: &str| {
        let mut args = vec!["tile", horse, "--out", "o"];
        args.extend(extra);
        assert_refused(&args, dir.path(), expect);
    };
    tile(&["--cols", "12", "--export", "--tile-mm", "1e308"], "--tile-mm 1e308 is over");
    tile(&["--cols", "8192", "--rows", "8192"], "a tiling of 8192 x 8192 cells needs about 8.0 GB");
    // Within the limit for the psi pipeline, not for the rate-distortion tiler (the default).
    tile(&["--cols", "3000", "--rows", "3000"], "a rate-distortion tiling of 3000 x 3000 cells needs about 4.3 GB");
    tile(&["--cols", "67108864", "--rows", "1"], "--max-memory");
    tile(&["--cols", "10", "--colors", "6"], "4x4 tiles for 6 colours would take about");
    tile(&["--cols", "10", "--sizes", "1,2,4,8"], "8x8 tiles for 3 colours would take about");
    tile(&["--cols", "10", "--max-memory", "lots"], "is not a size");
    tile(&["--cols", "10", "--psi", "-1"], "--psi -1 must be a number in [0, 1]");
    tile(&["--cols", "10", "--sigma", "1e308"], "--sigma 1e308 must be");
    tile(&["--cols", "10", "--colors", "300"], "--colors 300 must be 2 to 6");
    let mask = data("brick/smiley-mask.png");
    assert_refused(&["brick", s(&mask), "--colors", "0", "--out", "o"], dir.path(), "at least 3 colours");
}

#[test]
fn images_larger_than_the_memory_limit_are_refused_from_the_header() {
    let dir = workdir();
    let w = |name: &str, bytes: &[u8]| {
        let p = dir.path().join(name);
        std::fs::write(&p, bytes).unwrap();
        p.to_str().unwrap().to_string()
    };
    // A JPEG whose header claims 65500 x 65500 pixels (only the header and a few bytes behind it).
    let mut big = jpeg(16, 16);
    let sof = big.windows(2).position(|w| w == [0xFF, 0xC0]).unwrap();
    big[sof + 5..sof + 9].copy_from_slice(&[0xFF, 0xDC, 0xFF, 0xDC]);
    let complete = w("big.jpg", &big);
    let sos = big.windows(2).position(|w| w == [0xFF, 0xDA]).unwrap();
    let header = w("header.jpg", &big[..sos + 16]);
    let b30000 = w("b30000.png", &png_1bit_header(30000, 30000));
    let b65536 = w("b65536.png", &png_1bit_header(65536, 65536));
    let mask15000 = w("m15000.png", &png_1bit_header(15000, 15000));
    assert_refused(&["tile", &complete, "--out", "o"], dir.path(), "65500 x 65500 image needs about");
    assert_refused(&["tile", &header, "--out", "o"], dir.path(), "truncated JPEG");
    assert_refused(&["tile", &b30000, "--out", "o"], dir.path(), "30000 x 30000 image needs about");
    assert_refused(&["tile", &b65536, "--out", "o"], dir.path(), "65536 x 65536 image needs about");
    assert_refused(&["brick", &mask15000, "--out", "o"], dir.path(), "15000 x 15000 image needs about");
}

#[test]
fn truncated_images_are_refused_as_inputs_and_hand_placements() {
    let dir = workdir();
    let full = jpeg(40, 30);
    let cut = dir.path().join("cut.jpg");
    std::fs::write(&cut, &full[..full.len() * 3 / 4]).unwrap();
    let horse = std::fs::read(data("horse.png")).unwrap();
    let cut_png = dir.path().join("cut.png");
    std::fs::write(&cut_png, &horse[..horse.len() - 12]).unwrap();
    let npy = dir.path().join("bad.npy");
    let header = "{'descr': '<f4', 'fortran_order': False, 'shape': (3, 3 }";
    let mut bytes = b"\x93NUMPY\x01\x00".to_vec();
    bytes.extend((header.len() as u16 + 1).to_le_bytes());
    bytes.extend(header.as_bytes());
    bytes.push(b'\n');
    bytes.extend([0u8; 36]);
    std::fs::write(&npy, bytes).unwrap();
    assert_refused(&["tile", s(&cut), "--cols", "10", "--out", "o"], dir.path(), "truncated JPEG");
    assert_refused(&["tile", s(&cut_png), "--cols", "10", "--out", "o"], dir.path(), "truncated PNG");
    assert_refused(&["tile", s(&npy), "--out", "o"], dir.path(), "bad.npy: not a .npy file");
    let mask = data("brick/smiley-mask.png");
    assert_refused(&["brick", s(&mask), "--hand", s(&cut), "--out", "o"], dir.path(), "truncated JPEG");
}

#[test]
fn tile_sets_with_bad_fields_name_the_file_and_the_field() {
    let dir = workdir();
    let horse = data("horse.png");
    for (field, value, expect) in [
        ("density_range", serde_json::json!([2, 3]), "params: density_range [2, 3]"),
        ("density_range", serde_json::json!([-1e308, 1e308]), "params: density_range [-1e308, 1e308]"),
        ("min_feature", serde_json::json!(0), "params: min_feature 0"),
        ("min_feature", serde_json::json!(-1), "params: min_feature -1"),
    ] {
        let mut v: Value = serde_json::from_str(&bases().tileset).unwrap();
        v["params"][field] = value;
        let p = dir.path().join("set.json");
        std::fs::write(&p, v.to_string()).unwrap();
        assert_refused(&["tile", s(&horse), "--cols", "10", "--tileset", s(&p), "--out", "o"], dir.path(), expect);
    }
    let mut v: Value = serde_json::from_str(&bases().tileset).unwrap();
    v["elementary"][1]["id"] = v["elementary"][0]["id"].clone();
    let p = dir.path().join("dup.json");
    std::fs::write(&p, v.to_string()).unwrap();
    assert_refused(
        &["tile", s(&horse), "--tileset", s(&p), "--out", "o"],
        dir.path(),
        "dup.json: tile id res-00 is listed twice",
    );
    let mut v: Value = serde_json::from_str(&bases().tileset).unwrap();
    v["combined"][0]["patch"] = serde_json::json!([0.5]);
    std::fs::write(&p, v.to_string()).unwrap();
    assert_refused(&["tile", s(&horse), "--tileset", s(&p), "--out", "o"], dir.path(), "patch must be 4 densities");
}

#[test]
fn a_failing_write_leaves_every_file_as_it_was() {
    let dir = workdir();
    let horse = data("horse.png");
    // A folder where error.png goes: the run fails once the other files are written.
    std::fs::create_dir_all(dir.path().join("o/error.png/k")).unwrap();
    assert_refused(
        &["tile", s(&horse), "--cols", "12", "--out", "o"],
        dir.path(),
        "error.png: cannot write: is a folder",
    );
    // With --export, a failing export keeps the plan and its renders out too; a missing output
    // folder is not created.
    std::fs::create_dir_all(dir.path().join("o2/export/bom.csv")).unwrap();
    let args = ["tile", s(&horse), "--cols", "12", "--export", "--out", "o2"];
    assert_refused(&args, dir.path(), "bom.csv: cannot write: is a folder");
    std::fs::remove_dir_all(dir.path().join("o2")).unwrap();
    std::fs::write(dir.path().join("file"), "").unwrap();
    assert_refused(&["tile", s(&horse), "--cols", "12", "--out", "file/sub"], dir.path(), "is not a folder");
}

#[test]
fn type_ids_that_share_a_file_name_get_distinct_files() {
    let dir = tempfile::tempdir().unwrap();
    let plan = edit_plan(|v| {
        let ids: Vec<String> =
            v["tile_types"].as_array().unwrap()[..3].iter().map(|t| t["id"].as_str().unwrap().to_string()).collect();
        let renamed = |id: &str| match ids.iter().position(|i| i == id) {
            Some(k) => ["x/y", "x_y", "x_y-2"][k].to_string(),
            None => id.to_string(),
        };
        for t in v["tile_types"].as_array_mut().unwrap() {
            t["id"] = renamed(t["id"].as_str().unwrap()).into();
        }
        for p in v["placements"].as_array_mut().unwrap() {
            p["type"] = renamed(p["type"].as_str().unwrap()).into();
        }
    });
    let p = dir.path().join("plan.json");
    std::fs::write(&p, plan).unwrap();
    let o = wangfab(&["export", s(&p), "--out", "fab"], dir.path());
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let titles: Vec<String> = ["x_y", "x_y-2", "x_y-2-2"]
        .iter()
        .map(|stem| std::fs::read_to_string(dir.path().join(format!("fab/types/{stem}.svg"))).unwrap())
        .map(|svg| svg.split("wangfab tile ").nth(1).unwrap().split(':').next().unwrap().to_string())
        .collect();
    assert_eq!(titles, ["x/y", "x_y", "x_y-2"]);
}

#[test]
fn sigterm_while_writing_leaves_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let horse = data("horse.png");
    let mut child = Command::new(env!("CARGO_BIN_EXE_wangfab"))
        .args(["tile", s(&horse), "--cols", "2000", "--out", "o"])
        .current_dir(dir.path())
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // Wait for the staging folder to appear: the plan is being written.
    let staging = || {
        std::fs::read_dir(dir.path()).unwrap().filter_map(Result::ok).any(|e| {
            e.file_name().to_string_lossy().starts_with(".wangfab-")
                && std::fs::read_dir(e.path()).is_ok_and(|mut d| d.next().is_some())
        })
    };
    while !staging() {
        assert!(child.try_wait().unwrap().is_none(), "the run ended before it wrote anything");
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    let kill = Command::new("kill").args(["-TERM", &child.id().to_string()]).status().unwrap();
    assert!(kill.success());
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(128 + 15), "{stderr}");
    assert!(stderr.contains("interrupted: nothing was written"), "{stderr}");
    let left: Vec<_> = std::fs::read_dir(dir.path()).unwrap().map(|e| e.unwrap().file_name()).collect();
    assert!(left.is_empty(), "left {left:?}");
}

#[test]
fn a_2000_square_brick_wall_renders_within_bounds() {
    let dir = tempfile::tempdir().unwrap();
    let mask = dir.path().join("square.png");
    image::GrayImage::new(2000, 2000).save(&mask).unwrap();
    let o = wangfab(&["brick", s(&mask), "--out", "o"], dir.path());
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(stdout.contains("PNG at 2 pixels per tile"), "{stdout}");
    assert!(stdout.contains("no SVG: 2000 x 2000 tiles"), "{stdout}");
    let png = image::open(dir.path().join("o/square.bricks.png")).unwrap();
    assert_eq!((png.width(), png.height()), (4000, 4000));
    assert!(!dir.path().join("o/square.bricks.svg").exists());
}

// ---- The fuzz suite ----

/// One structured mutation of a JSON document: which node (`at`, modulo the number of nodes, in
/// document order), what to do there (`op`) and a value to do it with (`arg`).
#[derive(Clone, Debug)]
struct Mutation {
    at: u32,
    op: u8,
    arg: u8,
}

fn mutations() -> impl Strategy<Value = Vec<Mutation>> {
    prop::collection::vec((any::<u32>(), 0u8..9, any::<u8>()).prop_map(|(at, op, arg)| Mutation { at, op, arg }), 1..4)
}

/// Numbers a fuzzer tries: limits, overflows, signs, non-integers.
fn hostile_number(arg: u8) -> Value {
    let pick = [
        serde_json::json!(0),
        serde_json::json!(-1),
        serde_json::json!(1),
        serde_json::json!(2),
        serde_json::json!(0.5),
        serde_json::json!(1.5),
        serde_json::json!(-1e308),
        serde_json::json!(1e308),
        serde_json::json!(1u64 << 32),
        serde_json::json!(u64::MAX),
        serde_json::json!(i64::MIN),
        serde_json::json!(1e-300),
        serde_json::json!(255),
        serde_json::json!(256),
        serde_json::json!(4),
        serde_json::json!(8),
    ];
    pick[arg as usize % pick.len()].clone()
}

/// Pointers of every node of `v`, in document order (the document itself first).
fn pointers(v: &Value, at: String, out: &mut Vec<String>) {
    out.push(at.clone());
    match v {
        Value::Array(a) => a.iter().enumerate().for_each(|(i, x)| pointers(x, format!("{at}/{i}"), out)),
        Value::Object(o) => o.iter().for_each(|(k, x)| pointers(x, format!("{at}/{k}"), out)),
        _ => {}
    }
}

fn mutate(doc: &mut Value, m: &Mutation) {
    let mut all = Vec::new();
    pointers(doc, String::new(), &mut all);
    let at = &all[m.at as usize % all.len()];
    let (parent, key) = at.rsplit_once('/').unwrap_or(("", ""));
    let node = doc.pointer_mut(at).unwrap();
    match m.op {
        0 | 1 => *node = hostile_number(m.arg),
        2 => {
            if let Some(x) = node.as_f64() {
                *node = serde_json::json!(-x);
            }
        }
        3 => *node = Value::String(["x/y", "", "res-00", "free", "cross", "ring", "linear"][m.arg as usize % 7].into()),
        4 => *node = Value::Null,
        5 => *node = serde_json::json!([]),
        6 => {
            if let Value::Array(a) = node
                && !a.is_empty()
            {
                let x = a[m.arg as usize % a.len()].clone();
                a.push(x);
            }
        }
        7 => {
            if let Value::Array(a) = node {
                a.truncate(m.arg as usize % (a.len() + 1));
            }
        }
        _ => match doc.pointer_mut(parent) {
            Some(Value::Object(o)) => {
                o.remove(key);
            }
            Some(Value::Array(a)) => {
                if let Ok(i) = key.parse::<usize>() {
                    a.remove(i);
                }
            }
            _ => {}
        },
    }
}

fn mutated(text: &str, ms: &[Mutation]) -> String {
    let mut doc: Value = serde_json::from_str(text).unwrap();
    ms.iter().for_each(|m| mutate(&mut doc, m));
    doc.to_string()
}

fn one_line(e: impl std::fmt::Display) -> Result<(), TestCaseError> {
    let msg = e.to_string();
    prop_assert!(!msg.trim().is_empty() && !msg.contains('\n'), "error of several lines: {msg:?}");
    Ok(())
}

/// A PNG or JPEG with a few bytes changed, a header field set to a hostile size, or cut short.
fn mutated_image(bytes: &[u8], ms: &[Mutation]) -> Vec<u8> {
    let mut b = bytes.to_vec();
    for m in ms {
        let at = m.at as usize % b.len();
        match m.op {
            0..=3 => b[at] = m.arg,
            4 => b.truncate(at.max(1)),
            5 => {
                // A size field of the header: PNG's IHDR (bytes 16-23) or JPEG's SOF.
                let field = if b.starts_with(b"\x89PNG") {
                    Some(16 + 4 * (m.arg as usize % 2))
                } else {
                    b.windows(2).position(|w| w == [0xFF, 0xC0]).map(|sof| sof + 5 + 2 * (m.arg as usize % 2))
                };
                if let Some(f) = field.filter(|f| f + 4 <= b.len() && b.len() >= 33) {
                    let v = [0u32, 1, 65500, 65535, 65536, u32::MAX][m.at as usize % 6];
                    if b.starts_with(b"\x89PNG") {
                        b[f..f + 4].copy_from_slice(&v.to_be_bytes());
                        let crc = crc32(&b[12..29]);
                        b[29..33].copy_from_slice(&crc.to_be_bytes());
                    } else {
                        b[f..f + 2].copy_from_slice(&(v as u16).to_be_bytes());
                    }
                }
            }
            _ => b.extend_from_slice(&bytes[..at % bytes.len()]),
        }
    }
    b
}

/// A `.npy` file: header dictionary fields from the fuzzer, data of `data` bytes.
fn npy_file(descr: &str, fortran: bool, shape: &[u64], data: usize, garbage: Option<(usize, u8)>) -> Vec<u8> {
    let shape: Vec<String> = shape.iter().map(|d| d.to_string()).collect();
    let mut header = format!(
        "{{'descr': '{descr}', 'fortran_order': {}, 'shape': ({}{}), }}",
        if fortran { "True" } else { "False" },
        shape.join(", "),
        if shape.len() == 1 { "," } else { "" }
    );
    if let Some((at, byte)) = garbage {
        let at = at % header.len();
        header.replace_range(at..at + 1, &char::from(byte % 128).to_string());
    }
    let mut out = b"\x93NUMPY\x01\x00".to_vec();
    out.extend((header.len() as u16 + 1).to_le_bytes());
    out.extend(header.as_bytes());
    out.push(b'\n');
    out.extend((0..data).map(|i| (i * 37 % 251) as u8));
    out
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 700, failure_persistence: None, rng_seed: RngSeed::Fixed(16), ..ProptestConfig::default() })]

    #[test]
    fn fuzzed_plans_validate_or_fail_in_one_line(ms in mutations()) {
        let text = mutated(&bases().plan, &ms);
        match serde_json::from_str::<Plan>(&text) {
            Err(e) => one_line(e)?,
            Ok(plan) => match validate(&plan) {
                Err(e) => one_line(e)?,
                Ok(()) => {
                    render_cells(&plan).map_err(|e| TestCaseError::fail(e.0))?;
                }
            },
        }
    }

    #[test]
    fn fuzzed_boards_solve_or_fail_in_one_line(ms in mutations()) {
        let text = mutated(&bases().board, &ms);
        match read_board(&text) {
            Err(e) => one_line(e)?,
            Ok(board) => {
                if let Err(e) = wangfab::brick::solve(&board, 1) {
                    one_line(e)?;
                }
            }
        }
    }

    #[test]
    fn fuzzed_images_decode_or_fail_in_one_line(ms in mutations(), jpeg_input in any::<bool>()) {
        static SOURCES: OnceLock<(Vec<u8>, Vec<u8>)> = OnceLock::new();
        let (p, j) = SOURCES.get_or_init(|| (png(9, 7), jpeg(9, 7)));
        let bytes = mutated_image(if jpeg_input { j } else { p }, &ms);
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join(if jpeg_input { "in.jpg" } else { "in.png" });
        std::fs::write(&path, bytes).unwrap();
        if let Err(e) = decode_image(&path, 8, 64 << 20) {
            one_line(e)?;
        }
    }

    #[test]
    fn fuzzed_npy_headers_load_or_fail_in_one_line(
        descr in prop::sample::select(vec!["<f4", ">f8", "<f8", "<i4", "|u1", "<f2", "f4", "<c8", "zz"]),
        fortran in any::<bool>(),
        shape in prop::collection::vec(prop::sample::select(vec![0u64, 1, 2, 3, 7, 65536, 65537, 1 << 32, u64::MAX]), 0..4),
        data in 0usize..200,
        garbage in prop::option::of((any::<usize>(), any::<u8>())),
    ) {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("field.npy");
        std::fs::write(&path, npy_file(descr, fortran, &shape, data, garbage)).unwrap();
        if let Err(e) = load_field(&path, LoadOptions::default()) {
            one_line(e)?;
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 150, failure_persistence: None, rng_seed: RngSeed::Fixed(16), ..ProptestConfig::default() })]

    #[test]
    fn fuzzed_tile_sets_load_or_fail_in_one_line(ms in mutations()) {
        let text = mutated(&bases().tileset, &ms);
        if let Err(e) = TileSet::from_json(Path::new("set.json"), &text) {
            one_line(e)?;
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 40, failure_persistence: None, rng_seed: RngSeed::Fixed(16), ..ProptestConfig::default() })]

    /// The binary on fuzzed plans: exit 0 with its outputs, or exit 2 with one line and nothing
    /// written.
    #[test]
    fn the_binary_renders_or_refuses_fuzzed_plans(ms in mutations(), export in any::<bool>()) {
        let dir = tempfile::tempdir().unwrap();
        let plan = dir.path().join("plan.json");
        std::fs::write(&plan, mutated(&bases().plan, &ms)).unwrap();
        let before = snapshot(dir.path());
        let cmd = if export { "export" } else { "render" };
        let o = wangfab(&[cmd, s(&plan), "--out", "o"], dir.path());
        let stderr = String::from_utf8_lossy(&o.stderr);
        prop_assert!(!stderr.contains("panicked"), "{stderr}");
        match o.status.code() {
            Some(0) => prop_assert!(dir.path().join("o").is_dir()),
            Some(2) => {
                prop_assert_eq!(stderr.trim_end().lines().count(), 1, "{:?}", stderr);
                prop_assert!(snapshot(dir.path()) == before, "a refused run changed the folder");
            }
            code => prop_assert!(false, "exit {code:?}: {stderr}"),
        }
    }
}
