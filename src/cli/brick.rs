//! `wangfab brick`: complete a brick Wang tiling of a board, or prove that none exists.
//!
//! Exit codes: 0 solved (with `--check`: every component can be tiled), 1 no tiling exists (the
//! message names the component and the cell where the conditions conflict; nothing is written),
//! 2 bad input. Outputs are written to temporary files next to their destinations and renamed
//! only once all of them are complete.

use std::fs::{self, File};
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{Context, Result, bail};
use wangfab::brick::io::{read_board, write_board};
use wangfab::brick::mask::{Border, board_from_mask};
use wangfab::brick::render::{min_scale, write_png, write_svg};
use wangfab::brick::{Board, Outcome, check, solve};

/// Largest rendered image side, in pixels.
const MAX_IMAGE_SIDE: u64 = 32_768;

#[derive(clap::ValueEnum, Clone, Copy, Debug)]
enum BorderArg {
    /// Random colours (see --seed).
    Random,
    /// The colours of a running-bond wall around the region.
    Pattern,
    /// Leave the legs off the board unconstrained.
    None,
}

#[derive(clap::Args)]
pub struct BrickArgs {
    /// The board: a `wangfab-brick/1` JSON file, or a mask PNG (dark pixels are cells on the board).
    input: PathBuf,
    /// Report per component whether it is always solvable (Theorem 13) and whether this boundary
    /// can be met; writes nothing.
    #[arg(long)]
    check: bool,
    /// Directory for the outputs `<name>.bricks.json`, `.png` and `.svg` (created if missing).
    #[arg(long, default_value = ".")]
    out: PathBuf,
    /// Seed for the solver's free choices and for `--border random`.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Mask input: number of colours #C (at least 3) [default: 3].
    #[arg(long)]
    colors: Option<usize>,
    /// Mask input: wrap the board round as a torus, for seamless textures.
    #[arg(long)]
    periodic: bool,
    /// Mask input: colours on the legs that lead off the board [default: random].
    #[arg(long, value_enum)]
    border: Option<BorderArg>,
    /// Mask input: PNG of hand-placed areas (dark pixels), filled with a running bond.
    #[arg(long)]
    hand: Option<PathBuf>,
    /// Pixels per tile in the PNG [default: the larger of 16 and 2 (#C + 1)].
    #[arg(long)]
    scale: Option<u32>,
    /// Write the solved board only, no PNG or SVG.
    #[arg(long)]
    no_images: bool,
}

pub fn run(args: BrickArgs) -> Result<ExitCode> {
    let board = load(&args)?;
    if args.check {
        return Ok(report(&board));
    }
    let scale = args.scale.unwrap_or(16.max(min_scale(board.colors())));
    if !args.no_images {
        check_scale(&board, scale)?;
    }
    let solved = match solve(&board, args.seed) {
        Ok(solved) => solved,
        Err(unsolved) if unsolved.proved() => {
            eprintln!("wangfab: {}: {unsolved}", args.input.display());
            return Ok(ExitCode::from(1));
        }
        Err(unsolved) => bail!("{}: {unsolved}", args.input.display()),
    };
    let stem = args.input.file_stem().and_then(|s| s.to_str()).unwrap_or("board");
    fs::create_dir_all(&args.out).with_context(|| format!("{}: cannot create directory", args.out.display()))?;
    let mut outputs = Staged::default();
    outputs.write(&args.out.join(format!("{stem}.bricks.json")), |w| write_board(&solved, w))?;
    if !args.no_images {
        outputs.write(&args.out.join(format!("{stem}.bricks.png")), |w| write_png(&solved, scale, w))?;
        outputs.write(&args.out.join(format!("{stem}.bricks.svg")), |w| write_svg(&solved, w))?;
    }
    for path in outputs.commit()? {
        println!("{}", path.display());
    }
    Ok(ExitCode::SUCCESS)
}

fn load(args: &BrickArgs) -> Result<Board> {
    let path = &args.input;
    let bytes = fs::read(path).with_context(|| format!("{}: cannot read", path.display()))?;
    if !bytes.starts_with(b"\x89PNG") {
        if args.colors.is_some() || args.periodic || args.border.is_some() || args.hand.is_some() {
            bail!("{}: --colors, --periodic, --border and --hand apply to mask PNG inputs only", path.display());
        }
        let text =
            std::str::from_utf8(&bytes).map_err(|_| anyhow::anyhow!("{}: not a board file or PNG", path.display()))?;
        return read_board(text).with_context(|| path.display().to_string());
    }
    let mask = image::load_from_memory(&bytes).with_context(|| format!("{}: cannot decode PNG", path.display()))?;
    let hand = match &args.hand {
        Some(hand) => Some(image::open(hand).with_context(|| format!("{}: cannot read image", hand.display()))?),
        None => None,
    };
    let border = match args.border.unwrap_or(BorderArg::Random) {
        BorderArg::Random => Border::Random(args.seed),
        BorderArg::Pattern => Border::Pattern,
        BorderArg::None => Border::Open,
    };
    board_from_mask(&mask, hand.as_ref(), args.colors.unwrap_or(3), args.periodic, border)
        .with_context(|| path.display().to_string())
}

/// `--check`: one line per component; exit 1 if some component cannot be tiled.
fn report(board: &Board) -> ExitCode {
    let reports = check(board);
    for r in &reports {
        println!("{r}");
    }
    let no_tiling = reports.iter().any(|r| matches!(r.outcome, Outcome::NoTiling { .. }));
    let undecided = reports.iter().any(|r| matches!(r.outcome, Outcome::Unsupported(_)));
    ExitCode::from(if no_tiling {
        1
    } else if undecided {
        2
    } else {
        0
    })
}

fn check_scale(board: &Board, scale: u32) -> Result<()> {
    let min = min_scale(board.colors());
    if scale < min {
        bail!("--scale {scale} is too small for {} colours: every brick needs --scale {min} or more", board.colors());
    }
    let side = board.cols().max(board.rows()) as u64 * scale as u64;
    if side > MAX_IMAGE_SIDE {
        bail!("the image would be {side} pixels wide; lower --scale or pass --no-images");
    }
    Ok(())
}

/// Outputs written to temporary files beside their destinations, renamed all together.
#[derive(Default)]
struct Staged {
    files: Vec<(PathBuf, PathBuf)>,
}

impl Staged {
    fn write(&mut self, dest: &Path, body: impl FnOnce(&mut BufWriter<File>) -> std::io::Result<()>) -> Result<()> {
        let name = dest.file_name().and_then(|n| n.to_str()).unwrap_or("out");
        let tmp = dest.with_file_name(format!(".{name}.{}.tmp", std::process::id()));
        let file = File::create(&tmp).with_context(|| format!("{}: cannot create", tmp.display()))?;
        self.files.push((tmp.clone(), dest.to_path_buf()));
        let mut w = BufWriter::new(file);
        body(&mut w).and_then(|()| w.flush()).with_context(|| format!("{}: cannot write", dest.display()))
    }

    fn commit(mut self) -> Result<Vec<PathBuf>> {
        let mut done = Vec::new();
        while let Some((tmp, dest)) = self.files.first().cloned() {
            fs::rename(&tmp, &dest).with_context(|| format!("{}: cannot write", dest.display()))?;
            self.files.remove(0);
            done.push(dest);
        }
        Ok(done)
    }
}

impl Drop for Staged {
    /// Removes temporary files left by a failed run.
    fn drop(&mut self) {
        for (tmp, _) in &self.files {
            let _ = fs::remove_file(tmp);
        }
    }
}
