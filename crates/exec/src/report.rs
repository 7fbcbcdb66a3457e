//! The study's report: `report.json` (format `semskill-study`, version 1, documented in
//! docs/study.md) and the Table-4-like text table printed by `semskill study`.

use crate::run::Failure;
use serde::Serialize;
use std::fmt::Write as _;

/// `"format"` of report.json.
pub const FORMAT: &str = "semskill-study";
/// `"version"` of report.json.
pub const VERSION: u32 = 1;

/// The paper's result (docs/method.md §10): 419 of 448 runs solved.
pub const PAPER_SOLVED: usize = 419;
pub const PAPER_RUNS: usize = 448;

/// Demonstrated skills by kind, as the teacher performed them.
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize)]
pub struct KindCounts {
    pub pick: usize,
    pub place: usize,
    pub stack: usize,
    pub unstack: usize,
    pub non_atomic: usize,
    pub total: usize,
}

/// One learned skill of a teacher's library.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LearnedSkillRow {
    pub name: String,
    /// `pick`, `place`, `stack`, `unstack`, `pick_and_place` or `other` (skills.json's kind).
    pub kind: String,
    pub parameters: usize,
    pub waypoints: usize,
}

/// Problems that fail for want of the same skills.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct MissingSkills {
    /// Atomic kinds the domain lacks whose addition makes these problems solvable.
    pub kinds: Vec<String>,
    /// Problem ids `I_J`.
    pub problems: Vec<String>,
    /// `27 problems without a plan: no skill takes a cube off another cube: demonstrate
    /// unstack` (the phrase `semskill plan` prints for the same cause).
    pub message: String,
}

/// One teacher (volunteer): what was demonstrated, learned, planned and executed.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TeacherRow {
    /// 1-based, as Table 4.
    pub teacher: u32,
    pub demonstrated: KindCounts,
    /// Length of the recording, seconds.
    pub demo_time_s: f64,
    pub frames: usize,
    /// The arrangement left at the end: `spot_a:[cube_yellow,cube_red] spot_b:[] …`.
    pub arrangement: String,
    pub skills: Vec<LearnedSkillRow>,
    /// Demonstrations pruned as duplicates of a kept skill.
    pub pruned: usize,
    /// What learning by class did, one line per demonstration merged into a kept skill over
    /// `part` or kept apart from a skill of the same role with other part classes, in the words
    /// of `semskill learn`: `teachers/1/recording.jsonl:6535-7224: merged into place_into_tray
    /// over part (cube, cylinder)`. Empty when every part is of one class (the paper's study).
    pub by_class: Vec<String>,
    /// Warnings of learning (e.g. a skill left open at the end).
    pub warnings: Vec<String>,
    /// Problems planned against this teacher's domain.
    pub problems: usize,
    /// Problems with a plan.
    pub planned: usize,
    /// Problems whose plan was executed in the simulator to the goal.
    pub executed: usize,
    /// Failed problems grouped by the skills that would solve them.
    pub missing_skills: Vec<MissingSkills>,
}

/// One problem: arrangement I as init, arrangement J as goal (the paper's study), or a named
/// kitting problem.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ProblemRow {
    /// `I_J`, or the kitting problem's name with underscores (`sort_from_initial`).
    pub id: String,
    /// The kitting problem's name, `sort from initial` (absent in the paper's study).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// The teachers whose arrangements are init and goal (the paper's study only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub init_teacher: Option<u32>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub goal_teacher: Option<u32>,
    pub init: String,
    pub goal: String,
    /// Goal atoms, `(is_stacked_on cube_red cube_yellow)`.
    pub goal_atoms: Vec<String>,
}

/// Planning of one problem against one domain.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PlanRow {
    /// `solved`, `unsolvable`, `limit` (time or memory limit) or `error` (the planner refused).
    pub status: String,
    /// Plan length (0 unless solved).
    pub steps: usize,
    /// Goal atoms no skill of the domain can reach (relaxed reachability); may be empty for an
    /// unsolvable problem whose atoms are each reachable but not together.
    pub unreachable_goals: Vec<String>,
    /// The planner's explanation or message; empty when solved.
    pub explanation: String,
    /// Atomic skill kinds whose addition (learned by another teacher) makes the problem
    /// solvable; empty when solved or when no such set was found.
    pub needs: Vec<String>,
    pub expanded: u64,
    /// Wall time of this planner call, milliseconds (varies between runs).
    pub time_ms: f64,
}

/// Execution of one plan in the simulator.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ExecutionRow {
    /// Every step's effects and the goal were observed.
    pub reached: bool,
    pub steps_run: usize,
    pub sim_time_s: f64,
    pub failure: Option<Failure>,
    /// The simulator's ground truth at the end equals the goal arrangement (a check of the
    /// perception-based verdict `reached`, which never reads ground truth).
    pub truth_reached: bool,
}

/// One of the N·(N² − N) runs.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RunRow {
    pub teacher: u32,
    pub problem: String,
    pub plan: PlanRow,
    /// Absent when there was no plan.
    pub execution: Option<ExecutionRow>,
}

/// Overall figures.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Totals {
    pub runs: usize,
    pub planned: usize,
    pub planned_rate: f64,
    pub executed: usize,
    /// Executed to the goal, of all runs.
    pub executed_rate: f64,
    /// Runs without a plan that adding missing atomic skills would solve.
    pub lost_to_missing_skills: usize,
    /// Runs without a plan for any other reason.
    pub lost_otherwise: usize,
    /// Runs with a plan whose execution failed.
    pub execution_failures: usize,
    /// Runs where the perceived verdict (`reached`) and the ground truth disagree.
    pub verdicts_contradicted_by_truth: usize,
}

/// The paper's figures beside ours.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PaperRow {
    pub runs: usize,
    pub planned: usize,
    pub planned_rate: f64,
    pub note: String,
}

/// Wall time of each phase, seconds (the only fields that vary between runs of a seed, with
/// the plans' `time_ms`).
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct Timings {
    pub record_s: f64,
    pub learn_s: f64,
    pub problems_s: f64,
    pub plan_s: f64,
    pub execute_s: f64,
    pub total_s: f64,
}

/// The median and the maximum of some planner calls' wall times.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct TimeSummary {
    pub count: usize,
    pub median_ms: f64,
    pub max_ms: f64,
}

impl TimeSummary {
    /// `None` for no times; the median of an even count is the mean of the middle two.
    pub fn of(times: &[f64]) -> Option<TimeSummary> {
        let mut sorted = times.to_vec();
        sorted.sort_by(f64::total_cmp);
        let n = sorted.len();
        let max_ms = *sorted.last()?;
        let median_ms = if n % 2 == 1 {
            sorted[n / 2]
        } else {
            (sorted[n / 2 - 1] + sorted[n / 2]) / 2.0
        };
        Some(TimeSummary {
            count: n,
            median_ms,
            max_ms,
        })
    }
}

/// Planning times of a study: per run (every planner call, diagnosis included) and of the
/// runs that found a plan.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlanTimes {
    pub all: TimeSummary,
    pub solved: TimeSummary,
}

/// report.json.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Report {
    pub format: String,
    pub version: u32,
    pub seed: u64,
    pub teachers: Vec<TeacherRow>,
    pub problems: Vec<ProblemRow>,
    pub runs: Vec<RunRow>,
    pub totals: Totals,
    /// The paper's figures, beside the paper's study only.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub paper: Option<PaperRow>,
    pub timings: Timings,
}

/// A rate as a fraction (0 for an empty denominator).
pub fn rate(part: usize, whole: usize) -> f64 {
    if whole == 0 {
        0.0
    } else {
        part as f64 / whole as f64
    }
}

/// `m:ss`.
pub fn minutes_seconds(seconds: f64) -> String {
    let total = seconds.max(0.0).round() as u64;
    format!("{}:{:02}", total / 60, total % 60)
}

fn percent(part: usize, whole: usize) -> String {
    format!("{:.1} %", 100.0 * rate(part, whole))
}

/// `N problems without a plan: no skill takes a cube off another cube: demonstrate unstack`;
/// the words after the colon come from the phrase table `semskill plan` uses
/// ([`skill::explain::Need`]), objects called `noun`.
pub fn missing_message(count: usize, kinds: &[String], noun: &str) -> String {
    let roles: Vec<skill::explain::SkillRole> = kinds
        .iter()
        .filter_map(|k| skill::explain::role_named(k))
        .collect();
    let problems = if count == 1 { "problem" } else { "problems" };
    format!(
        "{count} {problems} without a plan: {}",
        skill::explain::Need::roles(&roles, noun)
    )
}

impl Report {
    /// report.json text (pretty, a final newline).
    pub fn to_json(&self) -> String {
        // Plain structs of strings, numbers and vectors always serialise.
        let mut text = serde_json::to_string_pretty(self).unwrap_or_default();
        text.push('\n');
        text
    }

    /// The Table-4-like text printed by `semskill study`.
    pub fn to_table(&self) -> String {
        let mut out = String::new();
        let problems = self.problems.len();
        let _ = writeln!(
            out,
            "semskill study (seed {}): {} teacher(s), {} problem(s), {} run(s)",
            self.seed,
            self.teachers.len(),
            problems,
            self.totals.runs
        );
        out.push('\n');
        let _ = writeln!(
            out,
            "teacher  skills  pick place stack unstack non-atomic  demo time  planned  executed"
        );
        for t in &self.teachers {
            let d = &t.demonstrated;
            let _ = writeln!(
                out,
                "#{:<7} {:>6}  {:>4} {:>5} {:>5} {:>7} {:>10}  {:>9}  {:>7}  {:>8}",
                t.teacher,
                d.total,
                d.pick,
                d.place,
                d.stack,
                d.unstack,
                d.non_atomic,
                minutes_seconds(t.demo_time_s),
                format!("{}/{}", t.planned, t.problems),
                format!("{}/{}", t.executed, t.problems),
            );
        }
        let s = &self.totals;
        let _ = writeln!(
            out,
            "{:<62}  {:>7}  {:>8}",
            "all",
            format!("{}/{}", s.planned, s.runs),
            format!("{}/{}", s.executed, s.runs)
        );
        out.push('\n');
        let _ = write!(
            out,
            "planned:  {}/{} runs ({})",
            s.planned,
            s.runs,
            percent(s.planned, s.runs)
        );
        if let Some(paper) = &self.paper {
            let _ = write!(
                out,
                "; the paper: {}/{} ({}) {}",
                paper.planned,
                paper.runs,
                percent(paper.planned, paper.runs),
                paper.note
            );
        }
        out.push('\n');
        let _ = writeln!(
            out,
            "          lost to missing skills: {} run(s) ({} of all runs); lost otherwise: {}",
            s.lost_to_missing_skills,
            percent(s.lost_to_missing_skills, s.runs),
            s.lost_otherwise
        );
        let _ = writeln!(
            out,
            "executed: {}/{} runs to the goal ({}), {} of the {} plans ({}); the paper could not show this figure",
            s.executed,
            s.runs,
            percent(s.executed, s.runs),
            s.executed,
            s.planned,
            percent(s.executed, s.planned)
        );
        if s.verdicts_contradicted_by_truth > 0 {
            let _ = writeln!(
                out,
                "warning: in {} run(s) the perceived verdict and the simulator's ground truth disagree",
                s.verdicts_contradicted_by_truth
            );
        }
        // Which demonstrations merged over `part` and which stayed apart (the paper's study has
        // one class: no such lines, its table as before).
        if self.teachers.iter().any(|t| !t.by_class.is_empty()) {
            out.push('\n');
            out.push_str("learned by class:\n");
            for t in &self.teachers {
                for line in &t.by_class {
                    let _ = writeln!(out, "  teacher #{}: {line}", t.teacher);
                }
            }
        }
        let failures = self.failure_lines();
        if !failures.is_empty() {
            out.push('\n');
            out.push_str("failures:\n");
            for line in failures {
                let _ = writeln!(out, "  {line}");
            }
        }
        let t = &self.timings;
        out.push('\n');
        let _ = writeln!(
            out,
            "time: record {:.2} s, learn {:.3} s, problems {:.2} s, plan {:.3} s, execute {:.2} s; total {:.2} s",
            t.record_s, t.learn_s, t.problems_s, t.plan_s, t.execute_s, t.total_s
        );
        if let Some(p) = self.plan_times() {
            let _ = writeln!(
                out,
                "time: planning per run: median {:.1} ms, max {:.1} ms ({} runs; {} plans found: median {:.1} ms, max {:.1} ms)",
                p.all.median_ms, p.all.max_ms, p.all.count, p.solved.count, p.solved.median_ms, p.solved.max_ms
            );
        }
        out
    }

    /// The planner calls' wall times, every run's and the solved ones' (`None` without runs).
    pub fn plan_times(&self) -> Option<PlanTimes> {
        let all: Vec<f64> = self.runs.iter().map(|r| r.plan.time_ms).collect();
        let solved: Vec<f64> = self
            .runs
            .iter()
            .filter(|r| r.plan.status == "solved")
            .map(|r| r.plan.time_ms)
            .collect();
        Some(PlanTimes {
            all: TimeSummary::of(&all)?,
            solved: TimeSummary::of(&solved).unwrap_or_default(),
        })
    }

    /// Per teacher: missing-skill summaries, other planning failures and execution failures.
    fn failure_lines(&self) -> Vec<String> {
        let mut lines = Vec::new();
        for t in &self.teachers {
            for m in &t.missing_skills {
                lines.push(format!("teacher #{}: {}", t.teacher, m.message));
                lines.push(format!("    problems {}", m.problems.join(", ")));
            }
            for run in self.runs.iter().filter(|r| r.teacher == t.teacher) {
                let p = &run.plan;
                if p.status != "solved" && p.needs.is_empty() {
                    let why = if p.unreachable_goals.is_empty() {
                        p.explanation.lines().next().unwrap_or("").to_string()
                    } else {
                        format!("no skill reaches {}", p.unreachable_goals.join(", "))
                    };
                    lines.push(format!(
                        "teacher #{}: problem {}: no plan ({}): {why}",
                        t.teacher, run.problem, p.status
                    ));
                }
                if let Some(ExecutionRow {
                    failure: Some(f), ..
                }) = &run.execution
                {
                    lines.push(format!(
                        "teacher #{}: problem {}: execution: {}",
                        t.teacher, run.problem, f.message
                    ));
                }
            }
        }
        lines
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plan_times_are_the_median_and_the_maximum() {
        assert_eq!(TimeSummary::of(&[]), None);
        let odd = TimeSummary::of(&[3.0, 1.0, 2.0]).unwrap();
        assert_eq!((odd.count, odd.median_ms, odd.max_ms), (3, 2.0, 3.0));
        let even = TimeSummary::of(&[4.0, 1.0, 2.0, 8.0]).unwrap();
        assert_eq!((even.median_ms, even.max_ms), (3.0, 8.0));
    }

    /// A report of one teacher and no runs, learning by class as given.
    fn one_teacher(by_class: &[&str]) -> Report {
        Report {
            format: FORMAT.to_string(),
            version: VERSION,
            seed: 1,
            teachers: vec![TeacherRow {
                teacher: 1,
                demonstrated: KindCounts::default(),
                demo_time_s: 0.0,
                frames: 0,
                arrangement: String::new(),
                skills: Vec::new(),
                pruned: 0,
                by_class: by_class.iter().map(ToString::to_string).collect(),
                warnings: Vec::new(),
                problems: 0,
                planned: 0,
                executed: 0,
                missing_skills: Vec::new(),
            }],
            problems: Vec::new(),
            runs: Vec::new(),
            totals: Totals {
                runs: 0,
                planned: 0,
                planned_rate: 0.0,
                executed: 0,
                executed_rate: 0.0,
                lost_to_missing_skills: 0,
                lost_otherwise: 0,
                execution_failures: 0,
                verdicts_contradicted_by_truth: 0,
            },
            paper: None,
            timings: Timings::default(),
        }
    }

    #[test]
    fn the_table_says_which_demonstrations_merged_by_class_and_which_stayed_apart() {
        let merged = "teachers/1/recording.jsonl:6535-7224: merged into place_into_tray over part (cube, cylinder)";
        let apart = "teachers/1/recording.jsonl:1200-1400: kept apart as pick_2 from pick: differs in precondition";
        let table = one_teacher(&[merged, apart]).to_table();
        let section = table
            .split("learned by class:\n")
            .nth(1)
            .unwrap_or_else(|| panic!("no section:\n{table}"));
        let lines: Vec<&str> = section.lines().take(2).collect();
        assert_eq!(
            lines,
            [
                format!("  teacher #1: {merged}"),
                format!("  teacher #1: {apart}")
            ]
        );
        let json: serde_json::Value =
            serde_json::from_str(&one_teacher(&[merged]).to_json()).expect("json");
        assert_eq!(json["teachers"][0]["by_class"][0], merged);
        // One class everywhere: no such section, the table as before.
        assert!(!one_teacher(&[]).to_table().contains("by class"));
    }

    #[test]
    fn times_and_messages_read_as_the_paper_writes_them() {
        assert_eq!(minutes_seconds(234.0), "3:54");
        assert_eq!(minutes_seconds(59.6), "1:00");
        assert_eq!(minutes_seconds(-3.0), "0:00");
        assert_eq!(
            missing_message(27, &["unstack".to_string()], "cube"),
            "27 problems without a plan: no skill takes a cube off another cube: demonstrate unstack"
        );
        assert_eq!(
            missing_message(1, &["stack".to_string(), "pick".to_string()], "block"),
            "1 problem without a plan: no skill lifts a block off a spot, and none puts a held block on another block: demonstrate pick and stack"
        );
        assert_eq!(
            missing_message(16, &["place_into_tray".to_string()], "part"),
            "16 problems without a plan: no skill puts a held part into a tray: demonstrate place_into_tray"
        );
        assert_eq!(rate(1, 0), 0.0);
        assert!((rate(419, 448) - 0.935).abs() < 1e-3);
    }
}
