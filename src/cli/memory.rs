//! `--max-memory`: the memory a run may plan for; inputs and grids over it are refused before any
//! work, from their header and the options ([`wangfab::limits`]).

use wangfab::limits::{DEFAULT_MAX_MEMORY, DEFAULT_MAX_MEMORY_ARG, parse_memory};

#[derive(clap::Args, Clone, Copy, Debug)]
pub struct MemoryOpts {
    /// Memory this run may plan for (e.g. 512M, 2G, 16G): larger inputs and grids are refused
    /// before any work.
    #[arg(long, value_parser = parse_memory, default_value = DEFAULT_MAX_MEMORY_ARG)]
    pub max_memory: u64,
}

impl Default for MemoryOpts {
    fn default() -> Self {
        MemoryOpts { max_memory: DEFAULT_MAX_MEMORY }
    }
}
