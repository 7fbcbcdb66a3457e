//! The top-level API: ground, search with a configuration chosen by name, post-process, and
//! return the plan with statistics and phase timings.
//!
//! One deadline bounds a whole call: grounding, search and post-processing each get what the
//! earlier phases left. A plan found before the deadline is returned even if the deadline
//! passes during post-processing (the best plan so far; `Solution::improvement` says the pass
//! was cut short). Timings use `std::time::Instant`; they are reported, never used in decisions.

use std::fmt;
use std::time::{Duration, Instant};

use pddl::{Domain, Problem};

use crate::error::Error;
use crate::explain::{self, Cause, Explanation};
use crate::ground::{ground_by, Grounded};
use crate::heuristic::{HeuristicKind, RelaxedHeuristic, RelaxedKind};
use crate::plan::{Plan, PlanStep};
use crate::postprocess;
use crate::search::{
    self, Budget, Cheaper, Deadline, EhcResult, GreedyConfig, LamaConfig, Limit, Outcome,
    SearchLimits, SearchStats,
};

/// Bound on one breadth-first phase of enforced hill-climbing before falling back.
const EHC_PHASE_STATES: usize = 50_000;
use crate::task::{OpId, Task};

/// Tasks up to this many grounded operators get the A* improvement of satisficing plans
/// (tabletop tasks of a few objects have 30 to 100).
const IMPROVE_MAX_OPERATORS: usize = 100;
/// Heuristic evaluations the improvement may spend (milliseconds on such tasks); a budget
/// rather than a time so that plans do not depend on the machine. Where at most this many
/// states are reachable, the A* is complete and the plan optimal.
const IMPROVE_EVALUATIONS: u64 = 1_000;

/// Satisficing (default), anytime (satisficing, then cheaper plans until the deadline or a
/// proof that none is cheaper) or cost-optimal search.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub enum Engine {
    #[default]
    Satisficing,
    Optimal,
    Anytime,
}

/// The weights of the anytime mode's weighted A* passes, as LAMA's (then A* with LM-cut).
const ANYTIME_WEIGHTS: [u32; 4] = [5, 3, 2, 1];

/// Options for `solve`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Options {
    pub engine: Engine,
    pub limits: SearchLimits,
}

/// Wall time of each phase the planner runs (parsing is the caller's).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Timings {
    pub ground: Duration,
    pub search: Duration,
    pub postprocess: Duration,
}

impl Timings {
    pub fn total(&self) -> Duration {
        self.ground + self.search + self.postprocess
    }
}

/// How a task ended. The command line maps these to Fast Downward's exit codes: `Solved` → 0,
/// `Unsolvable` → 11 (explanation on stderr), `LimitReached` → 12; an `Error` from `solve` is
/// bad input → 2.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Status {
    /// A plan; its cost is `Solution::cost`.
    Solved(Plan),
    /// Proven unsolvable, by relaxed reachability at grounding or by exhaustive search.
    Unsolvable(Explanation),
    LimitReached(Limit),
}

/// The phase a limit stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Phase {
    Grounding,
    Search,
}

impl fmt::Display for Phase {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Phase::Grounding => "grounding",
            Phase::Search => "search",
        })
    }
}

/// What the post-processing of a satisficing plan did.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub enum Improvement {
    /// No plan, or a configuration without post-processing.
    #[default]
    NotRun,
    /// The search's plan of `from` steps became `to` steps.
    Done { from: usize, to: usize },
    /// `limit` (the deadline, or memory) stopped the pass: the best plan it had then is kept,
    /// `to` steps of the search's `from`.
    CutShort {
        from: usize,
        to: usize,
        limit: Limit,
    },
}

/// The result of `solve` / `Planner::solve`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Solution {
    pub status: Status,
    pub stats: SearchStats,
    pub timings: Timings,
    /// Grounded task size (0 when grounding already proved the task unsolvable).
    pub num_facts: usize,
    pub num_operators: usize,
    pub improvement: Improvement,
    /// The phase a limit stopped (`Status::LimitReached` only).
    pub stopped_in: Option<Phase>,
    /// The plan's cost (0 without a plan): its length under unit costs.
    pub cost: u64,
    /// Whether costs come from the problem's `:metric` (`; cost = N (general cost)`).
    pub general_cost: bool,
    /// Anytime mode: the cost of each plan found, in order (the last is `cost`).
    pub costs_found: Vec<u64>,
}

impl Solution {
    pub fn plan(&self) -> Option<&Plan> {
        match &self.status {
            Status::Solved(p) => Some(p),
            _ => None,
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum SearchKind {
    Greedy(GreedyConfig),
    /// Lazy greedy with h_FF and h_LM (the heuristic name is ignored).
    Lama(LamaConfig),
    /// Enforced hill-climbing, then greedy search if it fails.
    EhcThenGreedy(GreedyConfig),
    Astar,
}

/// A planner configuration: a search engine, a heuristic, post-processing.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Planner {
    name: String,
    search: SearchKind,
    heuristic: HeuristicKind,
    postprocess: bool,
    /// After the first plan, look for cheaper ones until the deadline (`lama-anytime`).
    anytime: bool,
}

/// Configuration names accepted by `Planner::from_config`.
pub const CONFIGS: &[&str] = &[
    "lama-first",
    "lama-anytime",
    "lama-first-lmpref",
    "lazy-greedy-ff-post",
    "ff-ehc",
    "lazy-greedy-ff-typed",
    "lazy-greedy-ff",
    "eager-greedy-ff",
    "gbfs-ff-nopref",
    "astar-lmcut",
    "astar-hmax",
    "astar-blind",
];

impl Planner {
    /// Builds a configuration by name (see `CONFIGS`). `lama-first` is the default satisficing
    /// planner (lazy greedy with h_FF and landmark count h_LM in alternating open lists,
    /// h_FF's preferred operators and boosting, plan post-processing; `lama-first-lmpref` also
    /// prefers operators achieving needed landmarks; `lazy-greedy-ff-post` is the same search
    /// without landmarks); `astar-lmcut` the default optimal one.
    pub fn from_config(name: &str) -> Result<Planner, Error> {
        let greedy = |lazy, preferred| {
            SearchKind::Greedy(GreedyConfig {
                lazy,
                preferred,
                boost: 1000,
                type_based: false,
            })
        };
        let typed = SearchKind::Greedy(GreedyConfig {
            type_based: true,
            ..GreedyConfig::default()
        });
        use HeuristicKind::{Blind, Ff, LmCut, Max};
        let (search, heuristic, postprocess) = match name {
            "lama-first" | "default" | "lama-anytime" => {
                (SearchKind::Lama(LamaConfig::default()), Ff, true)
            }
            "lazy-greedy-ff-post" => (greedy(true, true), Ff, true),
            "lama-first-lmpref" => (
                SearchKind::Lama(LamaConfig {
                    landmark_preferred: true,
                    ..LamaConfig::default()
                }),
                Ff,
                true,
            ),
            "lazy-greedy-ff" => (greedy(true, true), Ff, false),
            "lazy-greedy-ff-typed" => (typed, Ff, true),
            "ff-ehc" => (
                match greedy(true, true) {
                    SearchKind::Greedy(c) => SearchKind::EhcThenGreedy(c),
                    other => other,
                },
                Ff,
                true,
            ),
            "eager-greedy-ff" => (greedy(false, true), Ff, true),
            "gbfs-ff-nopref" => (greedy(false, false), Ff, true),
            "astar-lmcut" | "optimal" => (SearchKind::Astar, LmCut, false),
            "astar-hmax" => (SearchKind::Astar, Max, false),
            "astar-blind" => (SearchKind::Astar, Blind, false),
            _ => return Err(Error::UnknownConfig(name.to_string(), CONFIGS.join(", "))),
        };
        Ok(Planner {
            name: name.to_string(),
            search,
            heuristic,
            postprocess,
            anytime: name == "lama-anytime",
        })
    }

    /// The configuration for an `Engine`.
    pub fn for_engine(engine: Engine) -> Planner {
        let name = match engine {
            Engine::Satisficing => "lama-first",
            Engine::Optimal => "astar-lmcut",
            Engine::Anytime => "lama-anytime",
        };
        // Both names are in the table above.
        Planner::from_config(name).unwrap_or_else(|_| unreachable!("built-in configuration"))
    }

    pub fn name(&self) -> &str {
        &self.name
    }

    /// Whether this configuration keeps improving its plan until the deadline.
    pub fn is_anytime(&self) -> bool {
        self.anytime
    }

    /// Whether plans from this configuration are cost-optimal.
    pub fn is_optimal(&self) -> bool {
        matches!(self.search, SearchKind::Astar)
    }

    /// Searches a grounded task; plans are post-processed for satisficing configurations.
    pub fn search(&self, task: &Task, limits: SearchLimits) -> Outcome {
        let budget = Budget::new(limits, Instant::now(), Deadline::NONE);
        match self.search_by(task, budget) {
            Outcome::Plan(plan, stats) if self.postprocess => {
                Outcome::Plan(self.improve(task, &plan, budget).0, stats)
            }
            other => other,
        }
    }

    /// The post-processing of satisficing plans: redundant actions removed, then, on small
    /// tasks, an A* with LM-cut for a strictly shorter plan within a fixed evaluation budget
    /// (greedy search finds long detours on tabletop tasks: 14 steps where 8 do). The
    /// deadline stops either step with the best plan so far.
    fn improve(&self, task: &Task, plan: &[OpId], budget: Budget) -> (Vec<OpId>, Improvement) {
        let from = plan.len();
        let (plan, cut) = postprocess::improve_by(task, plan, budget.deadline);
        let done = |plan: Vec<OpId>| {
            let to = plan.len();
            (plan, Improvement::Done { from, to })
        };
        if cut {
            let to = plan.len();
            return (
                plan,
                Improvement::CutShort {
                    from,
                    to,
                    limit: Limit::Time,
                },
            );
        }
        if plan.len() < 2 || task.num_operators() > IMPROVE_MAX_OPERATORS {
            return done(plan);
        }
        let mut h = HeuristicKind::LmCut.build(task);
        let bound = u32::try_from(task.plan_cost(&plan)).unwrap_or(u32::MAX);
        match search::astar_cheaper_than(task, h.as_mut(), budget, bound, IMPROVE_EVALUATIONS) {
            Cheaper::Found(shorter) => done(shorter),
            Cheaper::NoneCheaper | Cheaper::BudgetSpent => done(plan),
            Cheaper::Stopped(limit) => {
                let to = plan.len();
                (plan, Improvement::CutShort { from, to, limit })
            }
        }
    }

    /// The anytime passes after a first plan: LAMA's lazy weighted A* (h_FF over cost + 1 and
    /// h_LM, preferred operators; weights 5, 3, 2, 1), each pruned at the best cost so far,
    /// then A* with LM-cut, until
    /// the deadline or a pass proves that no plan is cheaper. Returns the cheapest plan, the
    /// cost of each plan found after the first, and the limit that stopped it, if any.
    fn anytime(
        &self,
        task: &Task,
        first: Vec<OpId>,
        budget: Budget,
        stats: &mut SearchStats,
    ) -> (Vec<OpId>, Vec<u64>, Option<Limit>) {
        let mut best = first;
        let mut found = Vec::new();
        let mut passes = ANYTIME_WEIGHTS.iter().map(|&w| Some(w)).chain([None]);
        let mut lmcut = HeuristicKind::LmCut.build(task);
        let mut pass = passes.next();
        while let Some(weight) = pass {
            let Ok(bound) = u32::try_from(task.plan_cost(&best)) else {
                return (best, found, None);
            };
            if bound == 0 {
                return (best, found, None);
            }
            let (result, effort) = match weight {
                Some(w) => {
                    search::lama_wastar_cheaper_than(task, LamaConfig::default(), budget, bound, w)
                }
                None => search::wastar_cheaper_than(task, lmcut.as_mut(), budget, bound, 1),
            };
            stats.absorb(&effort);
            match result {
                Cheaper::Found(plan) => {
                    let (plan, cut) = postprocess::improve_by(task, &plan, budget.deadline);
                    if task.plan_cost(&plan) >= u64::from(bound) {
                        // Cannot happen (the search prunes at the bound); never loop on it.
                        return (best, found, None);
                    }
                    found.push(task.plan_cost(&plan));
                    best = plan;
                    if cut {
                        return (best, found, Some(Limit::Time));
                    }
                    // The same weight again, as LAMA repeats its last one: only a proof
                    // (or the deadline) moves on.
                    if weight.is_none() {
                        continue;
                    }
                    pass = passes.next();
                }
                Cheaper::NoneCheaper => return (best, found, None),
                Cheaper::BudgetSpent => pass = passes.next(),
                Cheaper::Stopped(limit) => return (best, found, Some(limit)),
            }
        }
        (best, found, None)
    }

    /// Searches a grounded task without post-processing the plan.
    pub fn search_raw(&self, task: &Task, limits: SearchLimits) -> Outcome {
        self.search_by(task, Budget::new(limits, Instant::now(), Deadline::NONE))
    }

    /// Searches a grounded task within `budget`, without post-processing.
    fn search_by(&self, task: &Task, budget: Budget) -> Outcome {
        let mut h = self.heuristic.build(task);
        match self.search {
            SearchKind::Greedy(config) => search::greedy(task, h.as_mut(), config, budget),
            SearchKind::Lama(config) => search::lama(task, config, budget),
            SearchKind::Astar => match task.relevant_subtask() {
                // The goal's relevant part only (Fast Downward's translator drops the rest):
                // fewer states, the same optimal cost; the plan mapped back to the task's ids.
                Some((sub, kept)) => {
                    let mut h = self.heuristic.build(&sub);
                    match search::astar(&sub, h.as_mut(), budget) {
                        Outcome::Plan(plan, stats) => Outcome::Plan(
                            plan.into_iter().map(|op| kept[op.index()]).collect(),
                            stats,
                        ),
                        other => other,
                    }
                }
                None => search::astar(task, h.as_mut(), budget),
            },
            SearchKind::EhcThenGreedy(config) => {
                let mut ff = RelaxedHeuristic::new(task, RelaxedKind::Ff);
                let mut stats = SearchStats::default();
                match search::ehc(task, &mut ff, budget, EHC_PHASE_STATES, &mut stats) {
                    EhcResult::Plan(plan) => Outcome::Plan(plan, stats),
                    EhcResult::DeadEnd => Outcome::Unsolvable(
                        Explanation {
                            causes: vec![Cause::RelaxedDeadEnd],
                        },
                        stats,
                    ),
                    EhcResult::LimitReached(l) => Outcome::LimitReached(l, stats),
                    EhcResult::Failed => {
                        // The same deadline: greedy search gets what EHC left.
                        let outcome = search::greedy(task, h.as_mut(), config, budget);
                        let mut total = stats;
                        total.absorb(outcome.stats());
                        match outcome {
                            Outcome::Plan(p, _) => Outcome::Plan(p, total),
                            Outcome::Unsolvable(e, _) => Outcome::Unsolvable(e, total),
                            Outcome::LimitReached(l, _) => Outcome::LimitReached(l, total),
                        }
                    }
                }
            }
        }
    }

    /// Grounds and solves; errors are bad input only. `limits.time_limit` counts from now.
    pub fn solve(
        &self,
        domain: &Domain,
        problem: &Problem,
        limits: SearchLimits,
    ) -> Result<Solution, Error> {
        self.solve_by(domain, problem, limits, Deadline::NONE)
    }

    /// [`Planner::solve`], also bounded by `deadline` (a command's, set when it started):
    /// every phase stops at the earlier of the two. A deadline passed during grounding or
    /// search gives `Status::LimitReached`; during post-processing, the plan found so far.
    pub fn solve_by(
        &self,
        domain: &Domain,
        problem: &Problem,
        limits: SearchLimits,
        deadline: Deadline,
    ) -> Result<Solution, Error> {
        let t0 = Instant::now();
        let budget = Budget::new(limits, t0, deadline);
        let grounded = ground_by(domain, problem, budget.deadline)?;
        let mut timings = Timings {
            ground: t0.elapsed(),
            ..Timings::default()
        };
        let unsolved = |status, stopped_in, timings| Solution {
            status,
            stats: SearchStats::default(),
            timings,
            num_facts: 0,
            num_operators: 0,
            improvement: Improvement::NotRun,
            stopped_in,
            cost: 0,
            general_cost: problem.metric,
            costs_found: Vec::new(),
        };
        let task = match grounded {
            Some(Grounded::Task(task)) => task,
            Some(Grounded::Unsolvable(explanation)) => {
                return Ok(unsolved(Status::Unsolvable(explanation), None, timings))
            }
            None => {
                return Ok(unsolved(
                    Status::LimitReached(Limit::Time),
                    Some(Phase::Grounding),
                    timings,
                ))
            }
        };
        let t1 = Instant::now();
        let outcome = self.search_by(&task, budget);
        timings.search = t1.elapsed();
        let mut improvement = Improvement::NotRun;
        let mut stopped_in = None;
        let mut cost = 0;
        let mut costs_found = Vec::new();
        let (status, stats) = match outcome {
            Outcome::Plan(ops, mut stats) => {
                let t2 = Instant::now();
                let mut ops = if self.postprocess {
                    let (ops, done) = self.improve(&task, &ops, budget);
                    improvement = done;
                    ops
                } else {
                    ops
                };
                costs_found.push(task.plan_cost(&ops));
                if self.anytime && !matches!(improvement, Improvement::CutShort { .. }) {
                    let (best, more, _) = self.anytime(&task, ops, budget, &mut stats);
                    ops = best;
                    costs_found.extend(more);
                }
                cost = task.plan_cost(&ops);
                timings.postprocess = t2.elapsed();
                (Status::Solved(to_plan(&task, &ops)), stats)
            }
            Outcome::Unsolvable(mut e, stats) => {
                // Search proved it; look for the cause a person can act on (bounded by the
                // same deadline; past it, the proof stands without the cause).
                let t2 = Instant::now();
                let consumed = explain::consumed(&task, budget);
                e.causes
                    .splice(0..0, consumed.into_iter().map(Cause::Consumed));
                timings.postprocess = t2.elapsed();
                (Status::Unsolvable(e), stats)
            }
            Outcome::LimitReached(l, stats) => {
                stopped_in = Some(Phase::Search);
                (Status::LimitReached(l), stats)
            }
        };
        Ok(Solution {
            status,
            stats,
            timings,
            num_facts: task.num_facts(),
            num_operators: task.num_operators(),
            improvement,
            stopped_in,
            cost,
            general_cost: task.metric,
            costs_found,
        })
    }
}

/// Grounds and solves `problem` with the default configuration of `options.engine`.
pub fn solve(domain: &Domain, problem: &Problem, options: &Options) -> Result<Solution, Error> {
    solve_by(domain, problem, options, Deadline::NONE)
}

/// [`solve`], also bounded by `deadline` (see [`Planner::solve_by`]).
pub fn solve_by(
    domain: &Domain,
    problem: &Problem,
    options: &Options,
    deadline: Deadline,
) -> Result<Solution, Error> {
    Planner::for_engine(options.engine).solve_by(domain, problem, options.limits, deadline)
}

/// Names a grounded plan as `(action arg …)` steps.
pub fn to_plan(task: &Task, ops: &[OpId]) -> Plan {
    let steps = ops
        .iter()
        .map(|&op| {
            let o = &task.operators[op.index()];
            PlanStep {
                action: task.action_names[o.action as usize].clone(),
                args: o
                    .args
                    .iter()
                    .map(|&a| task.object_names[a as usize].clone())
                    .collect(),
                // Not read from a file.
                line: 0,
            }
        })
        .collect();
    Plan { steps }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ground::ground;

    const LEARNED: &str = include_str!("../tests/fixtures/learned-domain.pddl");
    const TOWER: &str = include_str!("../tests/fixtures/learned-problem.pddl");

    fn tower() -> (Domain, Problem, Task) {
        let domain = pddl::parse_domain(LEARNED, "learned-domain.pddl").expect("parses");
        let problem =
            pddl::parse_problem_for_domain(TOWER, "learned-problem.pddl", &domain).expect("parses");
        let Ok(Grounded::Task(task)) = ground(&domain, &problem) else {
            panic!("the tower task grounds")
        };
        (domain, problem, task)
    }

    fn passed() -> Deadline {
        Deadline::at(Instant::now())
    }

    #[test]
    fn a_deadline_passed_during_the_improvement_keeps_the_searchs_plan() {
        let (_, _, task) = tower();
        let planner = Planner::for_engine(Engine::Satisficing);
        let Outcome::Plan(found, _) = planner.search_by(&task, Budget::default()) else {
            panic!("the tower task is solvable")
        };
        // Greedy search takes a detour of 14 steps; the improvement finds 10.
        assert_eq!(found.len(), 14);
        let (plan, done) = planner.improve(&task, &found, Budget::default());
        assert_eq!(
            (plan.len(), done),
            (10, Improvement::Done { from: 14, to: 10 })
        );
        assert!(task.plan_reaches_goal(&plan));
        let cut = Budget {
            deadline: passed(),
            ..Budget::default()
        };
        let (plan, done) = planner.improve(&task, &found, cut);
        assert_eq!(plan, found, "the unimproved plan");
        assert_eq!(
            done,
            Improvement::CutShort {
                from: 14,
                to: 14,
                limit: Limit::Time
            }
        );
        // The A* pass alone stops at the deadline too.
        let mut h = HeuristicKind::LmCut.build(&task);
        assert_eq!(
            search::astar_cheaper_than(&task, h.as_mut(), cut, 14, IMPROVE_EVALUATIONS),
            Cheaper::Stopped(Limit::Time)
        );
        assert!(matches!(
            search::astar_cheaper_than(&task, h.as_mut(), Budget::default(), 14, IMPROVE_EVALUATIONS),
            Cheaper::Found(p) if p.len() == 10
        ));
    }

    #[test]
    fn a_deadline_passed_before_a_plan_stops_with_the_phase_named() {
        let (domain, problem, task) = tower();
        for planner in [
            Planner::for_engine(Engine::Satisficing),
            Planner::for_engine(Engine::Optimal),
        ] {
            let s = planner
                .solve_by(&domain, &problem, SearchLimits::default(), passed())
                .expect("grounds");
            assert_eq!(s.status, Status::LimitReached(Limit::Time));
            assert_eq!(s.stopped_in, Some(Phase::Grounding));
            assert_eq!(s.improvement, Improvement::NotRun);
            // Search alone, with the deadline passed, stops before its first expansion.
            let budget = Budget {
                deadline: passed(),
                ..Budget::default()
            };
            match planner.search_by(&task, budget) {
                Outcome::LimitReached(Limit::Time, stats) => assert_eq!(stats.expanded, 0),
                other => panic!("{other:?}"),
            }
        }
        // Without a deadline: the same plan as always.
        let s = solve_by(&domain, &problem, &Options::default(), Deadline::NONE).unwrap();
        assert_eq!(s.plan().map(|p| p.steps.len()), Some(10));
        assert_eq!(s.improvement, Improvement::Done { from: 14, to: 10 });
    }

    #[test]
    fn deadlines_combine_to_the_earlier() {
        let now = Instant::now();
        let soon = Deadline::after(now, Some(Duration::from_secs(1)));
        let later = Deadline::after(now, Some(Duration::from_secs(60)));
        assert_eq!(soon.min(later), soon);
        assert_eq!(later.min(soon), soon);
        assert_eq!(Deadline::NONE.min(later), later);
        assert_eq!(Deadline::after(now, None), Deadline::NONE);
        assert!(!Deadline::NONE.passed());
        assert!(passed().passed());
        assert!(!later.passed());
        let budget = Budget::new(
            SearchLimits {
                time_limit: Some(Duration::from_secs(60)),
                memory_limit_bytes: None,
            },
            now,
            soon,
        );
        assert_eq!(budget.deadline, soon);
    }
}
