//! placeholder until the truth crate lands
use anyhow::Result;
use clap::Args;
/// Options of `protrude compare`.
#[derive(Args, Clone, Debug)]
pub struct CompareArgs {}
/// Runs the command.
pub fn run(_args: CompareArgs) -> Result<()> {
    Ok(())
}
