//! `semskill study`: the paper's study, simulated end to end.

use crate::exit::{CmdResult, Failure};
use std::path::Path;

pub fn run(_out: &Path, _seed: u64, _teachers: usize) -> CmdResult {
    Err(Failure {
        code: crate::exit::Code::Internal,
        error: anyhow::anyhow!("the simulated study is not available in this build yet"),
    })
}
