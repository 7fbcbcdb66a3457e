//! Search engines over the grounded task, chosen by name: `lazy-greedy` (greedy best-first with
//! deferred evaluation, preferred operators and boosting, as in lama-first), `eager-greedy`,
//! `ehc` (FF's enforced hill-climbing with helpful actions, incomplete: falls back to greedy),
//! `lama` (lazy greedy with h_FF and landmark-count h_LM in alternation: lama-first),
//! `astar` (with an admissible heuristic: optimal under unit costs).
//!
//! The clock is read only to enforce `SearchLimits`; decisions never depend on it, so a search
//! that finishes within its limits returns the same plan every time.

mod astar;
mod ehc;
mod greedy;
mod lama;
mod open;

pub use astar::{astar, astar_cheaper_than};
pub use ehc::{ehc, EhcResult};
pub use greedy::{greedy, GreedyConfig};
pub use lama::{lama, LamaConfig};

use std::time::{Duration, Instant};

use crate::ground::Explanation;
use crate::task::OpId;

/// Resource limits for one search.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct SearchLimits {
    pub time_limit: Option<Duration>,
    pub memory_limit_bytes: Option<usize>,
}

/// Which limit stopped a search.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Limit {
    Time,
    Memory,
}

impl std::fmt::Display for Limit {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Limit::Time => "time limit",
            Limit::Memory => "memory limit",
        })
    }
}

/// Search effort.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct SearchStats {
    pub expanded: u64,
    pub generated: u64,
    pub evaluated: u64,
    /// States stored in the registry at the end (= the peak: states are never freed).
    pub peak_states: u64,
    /// Approximate heap bytes of the search data at the end.
    pub approx_bytes: u64,
}

/// What a search found. Unsolvable is a value, proven by exhausting the reachable states.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Outcome {
    Plan(Vec<OpId>, SearchStats),
    Unsolvable(Explanation, SearchStats),
    LimitReached(Limit, SearchStats),
}

impl SearchStats {
    /// Adds the effort of a later search phase (peaks take the maximum).
    pub fn absorb(&mut self, other: &SearchStats) {
        self.expanded += other.expanded;
        self.generated += other.generated;
        self.evaluated += other.evaluated;
        self.peak_states = self.peak_states.max(other.peak_states);
        self.approx_bytes = self.approx_bytes.max(other.approx_bytes);
    }
}

impl Outcome {
    pub fn stats(&self) -> &SearchStats {
        match self {
            Outcome::Plan(_, s) | Outcome::Unsolvable(_, s) | Outcome::LimitReached(_, s) => s,
        }
    }
}

/// Checks limits every few hundred calls (reading the clock is not free).
pub(crate) struct LimitGuard {
    limits: SearchLimits,
    start: Option<Instant>,
    calls: u32,
}

impl LimitGuard {
    pub(crate) fn new(limits: SearchLimits) -> LimitGuard {
        LimitGuard {
            limits,
            start: limits.time_limit.map(|_| Instant::now()),
            // The first call checks, so that a limit already exceeded stops search at once.
            calls: 255,
        }
    }

    /// `bytes` is only evaluated when a memory limit is set and a check is due.
    pub(crate) fn check(&mut self, bytes: impl FnOnce() -> usize) -> Option<Limit> {
        self.calls += 1;
        if self.calls < 256 {
            return None;
        }
        self.calls = 0;
        if let (Some(limit), Some(start)) = (self.limits.time_limit, self.start) {
            if start.elapsed() >= limit {
                return Some(Limit::Time);
            }
        }
        if let Some(max) = self.limits.memory_limit_bytes {
            if bytes() >= max {
                return Some(Limit::Memory);
            }
        }
        None
    }
}

pub(crate) fn exhausted(states: usize) -> Explanation {
    Explanation {
        unreachable_goals: Vec::new(),
        text: format!(
            "no plan exists: search exhausted all {states} reachable states without reaching the goal"
        ),
    }
}
