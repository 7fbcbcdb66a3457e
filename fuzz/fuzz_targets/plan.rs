#![no_main]
//! Fuzz target: the plan-file reader must never panic; its errors point at a line and column
//! inside the input; whatever it accepts, the plan writer writes back into the same steps.

use planner::plan::{format_plan, parse_plan};

const NAME: &str = "fuzz.plan";

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let plan = match parse_plan(text, NAME) {
        Ok(plan) => plan,
        Err(err) => {
            let lines = text.lines().count().max(1);
            assert_eq!(err.file, NAME);
            assert!(
                (1..=lines).contains(&err.line),
                "error line {} outside 1..={lines}: {err}",
                err.line
            );
            let width = text
                .lines()
                .nth(err.line - 1)
                .map_or(0, |l| l.chars().count());
            assert!(
                (1..=width + 1).contains(&err.col),
                "error column {} outside 1..={}: {err}",
                err.col,
                width + 1
            );
            assert!(!err.message.is_empty(), "empty message: {err}");
            return;
        }
    };
    for step in &plan.steps {
        assert!(step.line >= 1, "step without a line: {step:?}");
        assert!(!step.action.is_empty(), "step without an action: {step:?}");
    }
    let printed = format_plan(&plan);
    let again = match parse_plan(&printed, "printed.plan") {
        Ok(again) => again,
        Err(err) => panic!("written plan rejected: {err}\n{printed}"),
    };
    let words = |p: &planner::plan::Plan| -> Vec<(String, Vec<String>)> {
        p.steps
            .iter()
            .map(|s| (s.action.clone(), s.args.clone()))
            .collect()
    };
    assert_eq!(words(&again), words(&plan), "plan round trip:\n{printed}");
});
