//! `wangfab tileset`: the RES as a table and a JSON file; shared tile-set options.

use std::path::PathBuf;
use std::process::ExitCode;

use super::choices::GeneratorArg;
use super::export::ProfileOpts;
use super::stages::stage;
use wangfab::export::Staged;
use wangfab::input::read_document;
use wangfab::limits::number;
use wangfab::matching::error::MAX_K;
use wangfab::tile::Rule;
use wangfab::tileset::cost::check_build;
use wangfab::tileset::{TileSet, TileSetParams};

/// The paper's edge widths for densities 0.1, 0.5 and 0.9 (section 4.2).
const PAPER_WIDTHS: [f64; 3] = [0.034, 0.26, 0.627];

/// Options that choose the tile set, shared by the subcommands that need one.
#[derive(clap::Args)]
pub struct TileSetOpts {
    /// Reuse a tile set written by `wangfab tileset` instead of building one.
    #[arg(long, conflicts_with_all = ["colors", "min_feature", "variants"])]
    pub tileset: Option<PathBuf>,
    /// Edge colours (segment widths) [default: 3].
    #[arg(long)]
    pub colors: Option<usize>,
    /// Thinnest black band / smallest hole, in tile sides [default: 0.03].
    #[arg(long, allow_negative_numbers = true)]
    pub min_feature: Option<f64>,
    /// Interior variants per boundary class (same edges, other densities; 1 = the paper's RES)
    /// [default: 1].
    #[arg(long)]
    pub variants: Option<usize>,
    /// Tile sizes: 1 (elementary) and combined k x k sizes (section 4.3).
    #[arg(long, value_delimiter = ',', default_value = "1,2,4")]
    pub sizes: Vec<usize>,
    /// Generator of combined tiles.
    #[arg(long, value_enum, default_value_t = GeneratorArg::Exact)]
    pub generator: GeneratorArg,
    /// Seed of the randomised stages (the paper's generator, dynamic generation's clustering).
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    #[command(flatten)]
    pub fab: ProfileOpts,
}

impl Default for TileSetOpts {
    fn default() -> Self {
        TileSetOpts {
            tileset: None,
            colors: None,
            min_feature: None,
            variants: None,
            sizes: vec![1, 2, 4],
            generator: GeneratorArg::Exact,
            seed: 0,
            fab: ProfileOpts::default(),
        }
    }
}

impl TileSetOpts {
    pub fn params(&self) -> anyhow::Result<TileSetParams> {
        let mut p = TileSetParams::default();
        if let Some(c) = self.colors {
            p.colors = c;
        }
        if let Some(m) = self.min_feature {
            if !(m.is_finite() && m > 0.0 && m < 0.2) {
                anyhow::bail!("--min-feature {} must be a number in (0, 0.2)", number(m));
            }
            p.min_feature = m;
        }
        if let Some(v) = self.variants {
            p.variants = v;
        }
        p.fab = self.fab.profile()?;
        Ok(p)
    }

    /// The sizes, checked: 1 must be among them (level 1 always completes a tiling).
    pub fn sizes(&self) -> anyhow::Result<Vec<usize>> {
        let mut sizes = self.sizes.clone();
        sizes.sort_unstable_by(|a, b| b.cmp(a));
        sizes.dedup();
        if sizes.last() != Some(&1) || sizes.iter().any(|&k| k > MAX_K) {
            anyhow::bail!("--sizes {:?} must include 1 and stay within 1..={MAX_K}", self.sizes);
        }
        Ok(sizes)
    }

    pub fn load_or_build(&self) -> anyhow::Result<TileSet> {
        match &self.tileset {
            Some(path) => self.with_rcs(TileSet::from_json(path, &read_document(path)?)?),
            None => self.build_with(self.params()?),
        }
    }

    /// The set of `params` with the combined tiles of `--sizes` (combinations whose build would
    /// take too long refused before the elementary set is built).
    pub fn build_with(&self, params: TileSetParams) -> anyhow::Result<TileSet> {
        if !(2..=6).contains(&params.colors) {
            anyhow::bail!("--colors {} must be 2 to 6", params.colors);
        }
        self.sizes()?.iter().try_for_each(|&k| check_build(params.colors, k, self.generator.into()))?;
        self.with_rcs(TileSet::build(params)?)
    }

    fn with_rcs(&self, mut set: TileSet) -> anyhow::Result<TileSet> {
        let sizes = self.sizes()?;
        for &k in sizes.iter().filter(|&&k| !set.combined.iter().any(|t| t.k == k)) {
            check_build(set.colors(), k, self.generator.into())?;
        }
        set.add_rcs(&sizes, self.generator.into(), self.seed);
        Ok(set)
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
    println!("mean |density - target| {mean:.5}");
    for k in args.opts.sizes()?.into_iter().filter(|&k| k > 1) {
        print_combined(&set, k);
    }
    println!("built in {:.0} ms", times[0].1.as_secs_f64() * 1e3);
    let mut staged = Staged::new();
    staged.write(&args.out, set.to_json().as_bytes())?;
    staged.commit()?;
    println!("wrote {}", args.out.display());
    Ok(ExitCode::SUCCESS)
}

/// One line per k x k tile: id, sides, its patch's mean, Eq. 1 error, and its cell densities.
fn print_combined(set: &TileSet, k: usize) {
    let n = set.colors();
    let tiles: Vec<_> = set.combined_of(k).collect();
    let mean_err = tiles.iter().map(|t| t.error).sum::<f64>() / tiles.len().max(1) as f64;
    println!("{k}x{k} tiles: {} (mean Eq. 1 error {mean_err:.4})", tiles.len());
    for t in tiles {
        let sides: String = t.sides.iter().map(|&c| colour_name(c, n)).collect();
        let patch = t.patch.iter().sum::<f64>() / t.patch.len() as f64;
        let cells: Vec<String> = t.density.iter().map(|d| format!("{d:.2}")).collect();
        println!("{:>8}  {sides}  patch {patch:.2}  error {:.4}  [{}]", t.id, t.error, cells.join(" "));
    }
}

fn density_targets(set: &TileSet) -> Vec<f64> {
    let (lo, hi) = set.params.density_range;
    let n = set.colors();
    (0..n).map(|i| lo + (hi - lo) * i as f64 / (n - 1) as f64).collect()
}
