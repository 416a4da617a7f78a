//! `wangfab brick`: complete a brick Wang tiling of a board, or prove that none exists.
//!
//! Exit codes: 0 solved (with `--check`: every component can be tiled), 1 no tiling exists (the
//! message names the component and the cell where the conditions conflict; nothing is written),
//! 2 bad input. Outputs are written all or nothing ([`Staged`]).

use std::fs;
use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{Context, Result, bail};
use wangfab::brick::io::{read_board, write_board};
use wangfab::brick::mask::{Border, board_from_mask};
use wangfab::brick::render::{min_scale, write_png, write_svg};
use wangfab::brick::{Board, Outcome, check, solve};
use wangfab::export::Staged;
use wangfab::input::decode_image;
use wangfab::limits::{check_memory, product};

use super::memory::MemoryOpts;

/// What a board of a mask keeps per cell, from the mask to the solved board (the board and the
/// solver take about 20 bytes a cell; the mask's conversions and the cell list the rest).
const BOARD_BYTES_PER_CELL: u64 = 64;

/// Walls over this many tiles get no SVG: one rectangle per brick and a mortar path take about
/// 130 bytes a tile, and SVG viewers give up long before 100 MB.
const MAX_SVG_TILES: usize = 250_000;
/// The most pixels of the PNG when `--scale` is not given (2000 x 2000 tiles at 2 pixels each).
const PNG_PIXELS: u64 = 1 << 24;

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
    #[command(flatten)]
    memory: MemoryOpts,
}

pub fn run(args: BrickArgs) -> Result<ExitCode> {
    let board = load(&args)?;
    if args.check {
        return Ok(report(&board));
    }
    let scale = match args.scale {
        Some(scale) => scale,
        None => auto_scale(&board),
    };
    if !args.no_images {
        check_scale(&board, scale, args.scale.is_some())?;
    }
    let svg = !args.no_images && board.cols() * board.rows() <= MAX_SVG_TILES;
    let solved = match solve(&board, args.seed) {
        Ok(solved) => solved,
        Err(unsolved) if unsolved.proved() => {
            eprintln!("wangfab: {}: {unsolved}", args.input.display());
            return Ok(ExitCode::from(1));
        }
        Err(unsolved) => bail!("{}: {unsolved}", args.input.display()),
    };
    let stem = args.input.file_stem().and_then(|s| s.to_str()).unwrap_or("board");
    let mut outputs = Staged::new();
    let mut written = vec![args.out.join(format!("{stem}.bricks.json"))];
    outputs.write_with(&written[0], |w| write_board(&solved, w))?;
    if !args.no_images {
        let png = args.out.join(format!("{stem}.bricks.png"));
        outputs.write_with(&png, |w| write_png(&solved, scale, w))?;
        written.push(png);
        if args.scale.is_none() && scale < default_scale(&board) {
            println!("wangfab: PNG at {scale} pixels per tile, to stay under {PNG_PIXELS} pixels (--scale sets it)");
        }
    }
    if svg {
        let svg = args.out.join(format!("{stem}.bricks.svg"));
        outputs.write_with(&svg, |w| write_svg(&solved, w))?;
        written.push(svg);
    } else if !args.no_images {
        println!(
            "wangfab: no SVG: {} x {} tiles is over the {MAX_SVG_TILES} an SVG of one rectangle per brick stays usable at",
            board.cols(),
            board.rows()
        );
    }
    outputs.commit()?;
    for path in written {
        println!("{}", path.display());
    }
    Ok(ExitCode::SUCCESS)
}

fn load(args: &BrickArgs) -> Result<Board> {
    let path = &args.input;
    let max_memory = args.memory.max_memory;
    let len = fs::metadata(path).with_context(|| format!("{}: cannot read", path.display()))?.len();
    // A board file is held as text, then parsed (about 8 times its size at most).
    check_memory(&format!("{}: a file of {len} bytes", path.display()), product(&[len, 8]), max_memory)?;
    let bytes = fs::read(path).with_context(|| format!("{}: cannot read", path.display()))?;
    if !bytes.starts_with(b"\x89PNG") {
        if args.colors.is_some() || args.periodic || args.border.is_some() || args.hand.is_some() {
            bail!("{}: --colors, --periodic, --border and --hand apply to mask PNG inputs only", path.display());
        }
        let text =
            std::str::from_utf8(&bytes).map_err(|_| anyhow::anyhow!("{}: not a board file or PNG", path.display()))?;
        return read_board(text).with_context(|| path.display().to_string());
    }
    let mask = decode_image(path, BOARD_BYTES_PER_CELL, max_memory)?;
    let hand = match &args.hand {
        Some(hand) => Some(decode_image(hand, 2, max_memory)?),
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

/// Pixels per tile without `--scale`: 16 (more when the colours need it).
fn default_scale(board: &Board) -> u32 {
    16.max(min_scale(board.colors()))
}

/// [`default_scale`], lowered (down to 1) so that the PNG stays within [`PNG_PIXELS`] and
/// [`MAX_IMAGE_SIDE`].
fn auto_scale(board: &Board) -> u32 {
    let tiles = (board.cols() * board.rows()).max(1) as u64;
    let fits = ((PNG_PIXELS / tiles) as f64).sqrt().floor() as u64;
    let side = MAX_IMAGE_SIDE / board.cols().max(board.rows()) as u64;
    default_scale(board).min(fits.min(side) as u32).max(1)
}

/// An explicit `--scale` must show every region of a tile; any scale, the image fit its side limit.
fn check_scale(board: &Board, scale: u32, explicit: bool) -> Result<()> {
    let min = min_scale(board.colors());
    if explicit && scale < min {
        bail!("--scale {scale} is too small for {} colours: every brick needs --scale {min} or more", board.colors());
    }
    let side = board.cols().max(board.rows()) as u64 * scale as u64;
    if side > MAX_IMAGE_SIDE {
        bail!("the image would be {side} pixels wide; lower --scale or pass --no-images");
    }
    Ok(())
}
