//! `wangfab brick`: placeholder until the brick solver lands.

use std::process::ExitCode;

#[derive(clap::Args)]
pub struct BrickArgs {}

pub fn run(_args: BrickArgs) -> anyhow::Result<ExitCode> {
    Ok(ExitCode::SUCCESS)
}
