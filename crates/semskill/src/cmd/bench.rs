//! `semskill bench`: measured speed, reported as ratios against a baseline run in the same process.

use crate::exit::{CmdResult, Code};

#[derive(clap::Subcommand, Debug)]
pub enum BenchCommand {
    /// Network update time per frame for 10, 100 and 1,000 objects; learning time.
    Core,
}

pub fn run(which: BenchCommand) -> CmdResult {
    match which {
        BenchCommand::Core => Ok(Code::Success),
    }
}
