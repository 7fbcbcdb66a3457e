//! The planner on small fixtures of its own: the paper's tabletop, blocksworld, gripper;
//! explanations for unsolvable learned domains; determinism; bad input.

mod common;

use common::{check_plan, load};
use planner::{ground, solve, Engine, Grounded, Options, Planner, SearchLimits, Status};

fn solve_with(engine: Engine, name: &str) -> (usize, Vec<(String, Vec<String>)>) {
    let (domain, problem) = load(name);
    let options = Options {
        engine,
        ..Options::default()
    };
    let solution = solve(&domain, &problem, &options).expect("fixture grounds");
    let Status::Solved(plan) = &solution.status else {
        panic!("{name}: {:?}", solution.status)
    };
    let s = plan_steps!(plan);
    check_plan(&domain, &problem, plan).unwrap_or_else(|e| panic!("{name}: {e}"));
    (s.len(), s)
}

#[test]
fn tabletop_tower_is_solved_optimally_and_satisficingly() {
    let (opt, plan) = solve_with(Engine::Optimal, "tabletop");
    assert_eq!(opt, 4, "{plan:?}");
    let (sat, _) = solve_with(Engine::Satisficing, "tabletop");
    assert_eq!(sat, 4);
}

#[test]
fn blocks_sussman_anomaly_needs_six_steps() {
    assert_eq!(solve_with(Engine::Optimal, "blocks").0, 6);
    assert!(solve_with(Engine::Satisficing, "blocks").0 >= 6);
}

#[test]
fn gripper_four_balls_needs_eleven_steps() {
    assert_eq!(solve_with(Engine::Optimal, "gripper").0, 11);
    let (sat, _) = solve_with(Engine::Satisficing, "gripper");
    assert!((11..=13).contains(&sat), "{sat}");
}

#[test]
fn every_configuration_solves_every_fixture() {
    for name in ["tabletop", "blocks", "gripper"] {
        let (domain, problem) = load(name);
        for config in planner::solve::CONFIGS {
            let planner = Planner::from_config(config).expect("known");
            let s = planner
                .solve(&domain, &problem, SearchLimits::default())
                .expect("grounds");
            let Status::Solved(plan) = &s.status else {
                panic!("{name} {config}: {:?}", s.status)
            };
            assert_eq!(
                check_plan(&domain, &problem, plan),
                Ok(()),
                "{name} {config}"
            );
        }
    }
}

#[test]
fn static_type_predicates_are_folded_away() {
    let (domain, problem) = load("gripper");
    let Grounded::Task(task) = ground(&domain, &problem).expect("grounds") else {
        panic!("solvable")
    };
    let names: Vec<String> = task.fact_ids().map(|f| task.fact_name(f)).collect();
    assert!(names
        .iter()
        .all(|n| !n.starts_with("(room") && !n.starts_with("(ball")));
    assert!(names.contains(&"(at ball1 rooma)".to_string()));
    // move: 2 rooms × 2 = 4; pick and drop: 4 balls × 2 rooms × 2 grippers = 16 each.
    assert_eq!(task.num_operators(), 4 + 16 + 16);
    for o in &task.operators {
        assert!(o.pre.windows(2).all(|w| w[0] < w[1]));
        assert!(o.add.iter().all(|a| o.del.binary_search(a).is_err()));
    }
}

#[test]
fn learned_domain_without_a_pick_skill_is_explained() {
    let (mut domain, problem) = load("tabletop");
    domain
        .actions
        .retain(|a| a.name != "pick" && a.name != "unstack");
    let solution = solve(&domain, &problem, &Options::default()).expect("grounds");
    let Status::Unsolvable(why) = &solution.status else {
        panic!("{:?}", solution.status)
    };
    assert!(why
        .unreachable_goals()
        .contains(&"(is_stacked_on cube_red cube_green)".to_string()));
    let text = why.to_string();
    assert!(text.contains("is_holding"), "{text}");
    assert!(text.contains("no action adds `is_holding`"), "{text}");
    assert_eq!(solution.stats.expanded, 0, "decided at grounding");
}

#[test]
fn goal_on_a_predicate_no_action_adds_is_explained() {
    let (mut domain, mut problem) = load("tabletop");
    domain.predicates.push(pddl::PredicateDecl {
        name: "is_painted".into(),
        params: vec![],
    });
    problem.goal.push(pddl::Literal {
        positive: true,
        atom: pddl::Atom {
            predicate: "is_painted".into(),
            args: vec![],
        },
    });
    let solution = solve(&domain, &problem, &Options::default()).expect("grounds");
    let Status::Unsolvable(why) = &solution.status else {
        panic!("{:?}", solution.status)
    };
    assert_eq!(why.unreachable_goals(), vec!["(is_painted)".to_string()]);
    let text = why.to_string();
    assert!(
        text.contains("false initially and no action changes `is_painted`"),
        "{text}"
    );
}

#[test]
fn search_proves_unsolvability_when_relaxation_cannot() {
    // Two blocks, one hand: holding both at once is relaxed-reachable but not reachable.
    let (domain, mut problem) = load("blocks");
    problem.goal = vec![
        pddl::Literal {
            positive: true,
            atom: pddl::Atom {
                predicate: "holding".into(),
                args: vec![pddl::Term::Name("a".into())],
            },
        },
        pddl::Literal {
            positive: true,
            atom: pddl::Atom {
                predicate: "holding".into(),
                args: vec![pddl::Term::Name("b".into())],
            },
        },
    ];
    for engine in [Engine::Satisficing, Engine::Optimal] {
        let options = Options {
            engine,
            ..Options::default()
        };
        let solution = solve(&domain, &problem, &options).expect("grounds");
        assert!(
            matches!(solution.status, Status::Unsolvable(_)),
            "{:?}",
            solution.status
        );
        assert!(solution.stats.expanded > 0);
    }
}

#[test]
fn same_input_same_plan() {
    let (domain, problem) = load("gripper");
    let a = solve(&domain, &problem, &Options::default()).expect("grounds");
    let b = solve(&domain, &problem, &Options::default()).expect("grounds");
    assert_eq!(a.status, b.status);
    assert_eq!(a.stats, b.stats);
}

#[test]
fn bad_names_are_errors_not_panics() {
    let (domain, mut problem) = load("blocks");
    problem.init.push(pddl::Atom {
        predicate: "levitating".into(),
        args: vec![],
    });
    let err = ground(&domain, &problem).expect_err("unknown predicate");
    assert!(err.to_string().contains("levitating"), "{err}");

    let (domain, mut problem) = load("blocks");
    problem.goal[0].atom.args[0] = pddl::Term::Name("nosuchblock".into());
    let err = ground(&domain, &problem).expect_err("unknown object");
    assert!(err.to_string().contains("nosuchblock"), "{err}");

    let (domain, mut problem) = load("blocks");
    problem.init[0].args.push(pddl::Term::Name("a".into()));
    assert!(matches!(
        ground(&domain, &problem),
        Err(planner::Error::Arity { .. })
    ));

    assert!(Planner::from_config("no-such-planner").is_err());
}

#[test]
fn limits_stop_search_with_a_value() {
    let (domain, problem) = load("gripper");
    let limits = SearchLimits {
        time_limit: None,
        memory_limit_bytes: Some(1),
    };
    let planner = Planner::from_config("astar-blind").expect("known");
    let s = planner.solve(&domain, &problem, limits).expect("grounds");
    assert_eq!(s.status, Status::LimitReached(planner::Limit::Memory));
}
