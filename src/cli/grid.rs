//! The input and the grid it is tiled on, as `tile` and `sweep` take them: the image or density
//! field, `--cols`, `--rows` (or the input's aspect), `--values` and `--max-memory`.

use std::path::PathBuf;

use super::choices::ValuesArg;
use super::memory::MemoryOpts;
use wangfab::density::{Field, LoadOptions, MAX_CELLS, load_field};
use wangfab::limits::check_grid;

#[derive(clap::Args)]
pub struct GridArgs {
    /// Image (PNG, JPEG, TIFF) or density field (16-bit PNG, .npy).
    pub image: PathBuf,
    /// Columns of elementary cells (rows follow the aspect ratio unless --rows is given).
    #[arg(long, default_value_t = 100)]
    pub cols: usize,
    #[arg(long)]
    pub rows: Option<usize>,
    /// What the input's values are.
    #[arg(long, value_enum, default_value_t = ValuesArg::Auto)]
    pub values: ValuesArg,
    #[command(flatten)]
    pub memory: MemoryOpts,
}

impl GridArgs {
    /// The grid of `image` at 100 columns, its aspect kept.
    pub fn of(image: PathBuf) -> GridArgs {
        GridArgs { image, cols: 100, rows: None, values: ValuesArg::Auto, memory: MemoryOpts::default() }
    }

    /// Loads the input and sizes the grid within the cells this build tiles: (field, rows).
    pub fn load(&self) -> anyhow::Result<(Field, usize)> {
        let (cols, max_memory) = (self.cols, self.memory.max_memory);
        if cols == 0 || self.rows == Some(0) {
            anyhow::bail!("--cols and --rows must be at least 1");
        }
        let check = |rows: usize| -> anyhow::Result<()> {
            if cols.saturating_mul(rows) > MAX_CELLS {
                anyhow::bail!("{cols} x {rows} cells is more than the {MAX_CELLS} this build tiles");
            }
            Ok(check_grid(cols, rows, max_memory)?)
        };
        check(self.rows.unwrap_or(1))?;
        let field = load_field(&self.image, LoadOptions { values: self.values.into(), max_memory })?;
        let rows = self.rows.unwrap_or_else(|| field.rows_for(cols));
        check(rows)?;
        Ok((field, rows))
    }
}
