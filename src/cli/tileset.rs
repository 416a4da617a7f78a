//! `wangfab tileset`: the RES as a table and a JSON file; shared tile-set options.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Context;

use super::stages::stage;
use wangfab::export::Staged;
use wangfab::tile::Rule;
use wangfab::tileset::{TileSet, TileSetParams};

/// The paper's edge widths for densities 0.1, 0.5 and 0.9 (section 4.2).
const PAPER_WIDTHS: [f64; 3] = [0.034, 0.26, 0.627];

/// Options that choose the tile set, shared by the subcommands that need one.
#[derive(clap::Args, Default)]
pub struct TileSetOpts {
    /// Reuse a tile set written by `wangfab tileset` instead of building one.
    #[arg(long, conflicts_with_all = ["colors", "min_feature"])]
    pub tileset: Option<PathBuf>,
    /// Edge colours (segment widths) [default: 3].
    #[arg(long)]
    pub colors: Option<usize>,
    /// Thinnest black band / smallest hole, in tile sides [default: 0.03].
    #[arg(long)]
    pub min_feature: Option<f64>,
}

impl TileSetOpts {
    pub fn params(&self) -> anyhow::Result<TileSetParams> {
        let mut p = TileSetParams::default();
        if let Some(c) = self.colors {
            p.colors = c;
        }
        if let Some(m) = self.min_feature {
            if !(m.is_finite() && m > 0.0 && m < 0.2) {
                anyhow::bail!("--min-feature {m} must be a number in (0, 0.2)");
            }
            p.min_feature = m;
        }
        Ok(p)
    }

    pub fn load_or_build(&self) -> anyhow::Result<TileSet> {
        match &self.tileset {
            Some(path) => {
                let text = std::fs::read_to_string(path).with_context(|| format!("{}: cannot read", path.display()))?;
                Ok(TileSet::from_json(path, &text)?)
            }
            None => Ok(TileSet::build(self.params()?)?),
        }
    }
}

#[derive(clap::Args)]
pub struct TilesetArgs {
    #[command(flatten)]
    pub opts: TileSetOpts,
    /// Where to write the tile set.
    #[arg(long, default_value = "out/tileset.json")]
    pub out: PathBuf,
}

fn colour_name(c: u8, n: usize) -> char {
    if n == 3 { ['L', 'M', 'H'][c as usize] } else { (b'0' + c) as char }
}

pub fn run(args: TilesetArgs) -> anyhow::Result<ExitCode> {
    let mut times = Vec::new();
    let set = stage(&mut times, "tile set", || args.opts.load_or_build())?;
    let n = set.colors();
    let widths: Vec<String> = set.edge_widths.iter().map(|w| format!("{w:.3}")).collect();
    println!("edge widths  {}  (for densities {:?})", widths.join(" "), density_targets(&set));
    if n == 3 {
        println!("paper        {}", PAPER_WIDTHS.map(|w| format!("{w:.3}")).join(" "));
    }
    println!(
        "{:>5}  {:>5}  {:<5}  {:>8}  {:>6}  {:>7}  {:>7}  {:>7}",
        "class", "edges", "rule", "exponent", "hole", "density", "target", "error"
    );
    for t in &set.elementary {
        let edges: String = t.edges.iter().map(|&c| colour_name(c, n)).collect();
        let s = t.geometry.shape;
        let rule = match s.rule {
            Rule::Cross => "cross",
            Rule::Ring => "ring",
        };
        println!(
            "{:>5}  {:>5}  {:<5}  {:>8.3}  {:>6.3}  {:>7.4}  {:>7.4}  {:>7.4}",
            t.id,
            edges,
            rule,
            s.exponent,
            s.hole_radius,
            t.density,
            t.target,
            (t.density - t.target).abs()
        );
    }
    let mean: f64 =
        set.elementary.iter().map(|t| (t.density - t.target).abs()).sum::<f64>() / set.elementary.len() as f64;
    println!("mean |density - target| {mean:.5}; built in {:.0} ms", times[0].1.as_secs_f64() * 1e3);
    if let Some(dir) = args.out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).with_context(|| format!("{}: cannot create the output folder", dir.display()))?;
    }
    let mut staged = Staged::new();
    staged.write(&args.out, set.to_json().as_bytes())?;
    staged.commit()?;
    println!("wrote {}", args.out.display());
    Ok(ExitCode::SUCCESS)
}

fn density_targets(set: &TileSet) -> Vec<f64> {
    let (lo, hi) = set.params.density_range;
    let n = set.colors();
    (0..n).map(|i| lo + (hi - lo) * i as f64 / (n - 1) as f64).collect()
}
