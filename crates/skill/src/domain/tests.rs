//! Unit tests of `domain`, beside the code they test.

use super::*;
use crate::library::{learn_skill, Library};
use crate::segment::{Demonstration, Source};
use geom::Pose;
use semnet::{NodeInfo, PredicateInfo};

fn scene(objects: &[(&str, &str)], triplets: &[(&str, &str, &str)]) -> Snapshot {
    let mut s = Snapshot::default();
    let fixed = [
        ("g", NodeKind::Gripper, "gripper"),
        ("spot_a", NodeKind::Spot, "spot"),
        ("spot_b", NodeKind::Spot, "spot"),
    ];
    let objects = objects
        .iter()
        .map(|(id, class)| (*id, NodeKind::Object, *class));
    for (i, (id, kind, class)) in fixed.into_iter().chain(objects).enumerate() {
        let pose = Pose::translation(0.4, 0.1 * i as f64, 0.0);
        s.nodes.insert(
            id.into(),
            NodeInfo {
                kind,
                class: class.into(),
                world_from_node: pose,
            },
        );
    }
    for (p, a, b) in triplets {
        s.triplets.insert(Triplet::binary(p, a, b));
    }
    s
}

fn learn(
    lib: &mut Library,
    vocab: &Vocabulary,
    objects: &[(&str, &str)],
    start: &[(&str, &str, &str)],
    end: &[(&str, &str, &str)],
) {
    let demo = Demonstration {
        index: lib.skills.len(),
        source: Source {
            recording: "t".into(),
            first_line: 2,
            last_line: 3,
        },
        g_start: scene(objects, start),
        g_end: scene(objects, end),
        waypoints: vec![crate::segment::Waypoint {
            world_from_gripper: Pose::translation(0.4, 0.0, 0.1),
            closed: false,
            line: 2,
        }],
        gripper_closed_at_start: false,
        duration_s: 1.0,
    };
    lib.add(learn_skill(&demo, vocab).expect("learns"));
}

const CUBES: [(&str, &str); 2] = [("c1", "cube"), ("c2", "cube")];

/// pick c1 from spot_a and stack c1 on c2 (Table 3 predicates).
fn pick_and_stack(vocab: &Vocabulary) -> Library {
    let mut lib = Library::new();
    learn(
        &mut lib,
        vocab,
        &CUBES,
        &[
            ("is_occupying_spot", "c1", "spot_a"),
            ("is_gripper_empty", "g", "g"),
            ("is_clear_from_top", "c1", "c1"),
        ],
        &[
            ("is_holding", "g", "c1"),
            ("is_spot_empty", "spot_a", "spot_a"),
            ("is_clear_from_top", "c1", "c1"),
        ],
    );
    learn(
        &mut lib,
        vocab,
        &CUBES,
        &[
            ("is_holding", "g", "c1"),
            ("is_clear_from_top", "c2", "c2"),
            ("is_clear_from_top", "c1", "c1"),
        ],
        &[
            ("is_stacked_on", "c1", "c2"),
            ("is_gripper_empty", "g", "g"),
            ("is_clear_from_top", "c1", "c1"),
        ],
    );
    lib
}

#[test]
fn domain_declares_typed_predicates_and_parses_back() {
    let v = Vocabulary::table3();
    let domain = domain_from_library(&pick_and_stack(&v), &v, "cell").expect("domain");
    assert_eq!(domain.requirements, ["strips", "typing"]);
    let decl = |n: &str| -> Vec<String> {
        let d = domain
            .predicates
            .iter()
            .find(|p| p.name == n)
            .expect("declared");
        d.params.iter().map(|p| format!("{:?}", p.ty)).collect()
    };
    assert_eq!(
        decl("is_holding"),
        [r#"Name("gripper")"#, r#"Name("item")"#]
    );
    assert_eq!(
        decl("is_occupying_spot"),
        [r#"Name("item")"#, r#"Name("spot")"#]
    );
    assert_eq!(decl("is_a_cube"), [r#"Name("item")"#]);
    let names: Vec<&str> = domain.actions.iter().map(|a| a.name.as_str()).collect();
    assert_eq!(names, ["pick", "stack"]);
    let params: Vec<String> = domain.actions[1]
        .params
        .iter()
        .map(|p| format!("{}:{:?}", p.name, p.ty))
        .collect();
    assert_eq!(
        params,
        [
            r#"g:Name("gripper")"#,
            r#"x:Name("cube")"#,
            r#"y:Name("cube")"#
        ]
    );
    let text = pddl::print_domain(&domain);
    assert_eq!(
        pddl::parse_domain(&text, "domain.pddl").expect("parses"),
        domain
    );
}

#[test]
fn problem_from_two_scenes() {
    let v = Vocabulary::table3();
    let domain = domain_from_library(&pick_and_stack(&v), &v, "cell").expect("domain");
    let objects = [("c1", "cube"), ("c2", "cube"), ("Cube #3", "cube")];
    let init = scene(
        &objects,
        &[
            ("is_occupying_spot", "c1", "spot_a"),
            ("is_occupying_spot", "c2", "spot_b"),
            ("is_stacked_on", "Cube #3", "c2"),
            ("is_gripper_empty", "g", "g"),
            ("is_clear_from_top", "c1", "c1"),
            ("is_clear_from_top", "Cube #3", "Cube #3"),
        ],
    );
    let goal = scene(
        &objects,
        &[
            ("is_stacked_on", "c1", "c2"),
            ("is_clear_from_top", "c1", "c1"),
        ],
    );
    let goal_predicates = ["is_occupying_spot".to_string(), "is_stacked_on".to_string()];
    let problem =
        problem_from_snapshots(&init, &goal, &goal_predicates, &domain, &v, "p1").expect("problem");
    let objs: Vec<String> = problem
        .objects
        .iter()
        .map(|o| format!("{}:{:?}", o.name, o.ty))
        .collect();
    assert!(
        objs.contains(&r#"cube_3:Name("cube")"#.to_string()),
        "{objs:?}"
    );
    assert!(
        objs.contains(&r#"spot_a:Name("spot")"#.to_string()),
        "{objs:?}"
    );
    let init_text: Vec<String> = problem.init.iter().map(|a| format!("{a:?}")).collect();
    assert!(init_text
        .iter()
        .any(|a| a.contains("is_a_cube") && a.contains("cube_3")));
    assert!(init_text
        .iter()
        .any(|a| a.contains("is_stacked_on") && a.contains("cube_3")));
    assert_eq!(
        problem.goal.len(),
        1,
        "only spatial predicates reach the goal"
    );
    let text = pddl::print_problem(&problem);
    assert_eq!(
        pddl::parse_problem_for_domain(&text, "p.pddl", &domain).expect("parses"),
        problem
    );

    // A goal over a node the initial scene lacks.
    let ghost = scene(
        &[
            ("c1", "cube"),
            ("c2", "cube"),
            ("Cube #3", "cube"),
            ("ghost", "cube"),
        ],
        &[("is_stacked_on", "ghost", "c1")],
    );
    let err = problem_from_snapshots(&init, &ghost, &goal_predicates, &domain, &v, "p2")
        .expect_err("ghost");
    assert!(
        err.to_string()
            .contains("`ghost` is not in the initial scene"),
        "{err}"
    );
    // Two ids that map to one identifier.
    let twins = scene(&[("cube-a", "cube"), ("cube_a", "cube")], &[]);
    let err = problem_from_snapshots(&twins, &twins, &goal_predicates, &domain, &v, "p3")
        .expect_err("collision");
    assert!(err.to_string().contains("`cube-a` and `cube_a`"), "{err}");
    // A goal predicate the domain never declared.
    let odd = ["floating".to_string()];
    let floating = scene(&objects, &[("floating", "c1", "c1")]);
    let err =
        problem_from_snapshots(&init, &floating, &odd, &domain, &v, "p4").expect_err("undeclared");
    assert!(err.to_string().contains("not declared"), "{err}");
}

#[test]
fn a_missing_object_is_refused_or_left_free_with_a_note() {
    let v = Vocabulary::table3();
    let domain = domain_from_library(&pick_and_stack(&v), &v, "cell").expect("domain");
    let goal_predicates = ["is_occupying_spot".to_string(), "is_stacked_on".to_string()];
    let init = scene(
        &[("c1", "cube"), ("Cube-Blue", "cube")],
        &[
            ("is_occupying_spot", "c1", "spot_a"),
            ("is_occupying_spot", "Cube-Blue", "spot_b"),
        ],
    );
    let goal = scene(&[("c1", "cube")], &[("is_occupying_spot", "c1", "spot_b")]);
    let err = problem_from_snapshots(&init, &goal, &goal_predicates, &domain, &v, "p")
        .expect_err("missing");
    assert!(
        matches!(&err, Error::MissingInGoal { object } if object == "Cube-Blue"),
        "{err}"
    );
    let options = ProblemOptions {
        allow_missing: true,
    };
    let built = problem_from_scenes(&init, &goal, &goal_predicates, &domain, &v, "p", options)
        .expect("left free");
    assert_eq!(built.notes, ["cube_blue: not in the goal scene, left free"]);
    assert_eq!(built.problem.goal.len(), 1);
    let text = built.to_pddl();
    assert!(
        text.starts_with("; cube_blue: not in the goal scene, left free\n(define"),
        "{text}"
    );
    // Comments are PDDL: the text still parses to the same problem.
    assert_eq!(
        pddl::parse_problem_for_domain(&text, "p.pddl", &domain).expect("parses"),
        built.problem
    );
}

#[test]
fn a_fixed_object_is_never_picked_stacked_on_or_moved() {
    let v = Vocabulary::table3();
    let domain = domain_from_library(&pick_and_stack(&v), &v, "cell").expect("domain");
    let goal_predicates = ["is_occupying_spot".to_string(), "is_stacked_on".to_string()];
    let objects = [("c1", "cube"), ("spare", "cube")];
    let mut init = scene(
        &objects,
        &[
            ("is_occupying_spot", "c1", "spot_a"),
            ("is_occupying_spot", "spare", "spot_b"),
            ("is_clear_from_top", "c1", "c1"),
            ("is_clear_from_top", "spare", "spare"),
        ],
    );
    init.fixed.insert("spare".to_string());
    let stays = scene(
        &objects,
        &[
            ("is_occupying_spot", "c1", "spot_a"),
            ("is_occupying_spot", "spare", "spot_b"),
        ],
    );
    let built = problem_from_scenes(
        &init,
        &stays,
        &goal_predicates,
        &domain,
        &v,
        "p",
        ProblemOptions::default(),
    )
    .expect("fixture stays");
    let clear: Vec<String> = built
        .problem
        .init
        .iter()
        .filter(|a| a.predicate == CLEAR_PREDICATE)
        .map(std::string::ToString::to_string)
        .collect();
    assert_eq!(clear, ["(is_clear_from_top c1)"]);
    assert_eq!(
        built.notes,
        ["spare: fixed, never moved and nothing put on it (is_clear_from_top left out)"]
    );
    // Without the flag the spare is clear, as before.
    init.fixed.clear();
    let free =
        problem_from_snapshots(&init, &stays, &goal_predicates, &domain, &v, "p").expect("free");
    assert_eq!(
        free.init
            .iter()
            .filter(|a| a.predicate == CLEAR_PREDICATE)
            .count(),
        2
    );
    // A goal that stacks on it, or moves it, is refused.
    init.fixed.insert("spare".to_string());
    for goal_atoms in [
        [
            ("is_stacked_on", "c1", "spare"),
            ("is_occupying_spot", "spare", "spot_b"),
        ],
        [
            ("is_occupying_spot", "spare", "spot_a"),
            ("is_occupying_spot", "c1", "spot_b"),
        ],
    ] {
        let goal = scene(&objects, &goal_atoms);
        let err = problem_from_snapshots(&init, &goal, &goal_predicates, &domain, &v, "p")
            .expect_err("moves the fixture");
        assert!(
            matches!(&err, Error::MovesFixed { object, .. } if object == "spare"),
            "{err}"
        );
    }
}

#[test]
fn class_names_that_collide_are_errors() {
    let v = Vocabulary::table3();
    let start = [("is_holding", "g", "c1"), ("is_clear_from_top", "c2", "c2")];
    let end = [
        ("is_stacked_on", "c1", "c2"),
        ("is_gripper_empty", "g", "g"),
    ];
    let mut lib = Library::new();
    learn(
        &mut lib,
        &v,
        &[("c1", "Cube"), ("c2", "cube")],
        &start,
        &end,
    );
    let err = domain_from_library(&lib, &v, "d")
        .expect_err("Cube vs cube")
        .to_string();
    assert!(
        err.contains("`Cube` and `cube`") || err.contains("`cube` and `Cube`"),
        "{err}"
    );
    let mut lib = Library::new();
    learn(
        &mut lib,
        &v,
        &[("c1", "spot"), ("c2", "cube")],
        &start,
        &end,
    );
    let err = domain_from_library(&lib, &v, "d")
        .expect_err("object class spot")
        .to_string();
    assert!(err.contains("spot"), "{err}");
    assert!(domain_from_library(&Library::new(), &v, "bad name").is_err());
}

#[test]
fn symmetric_predicates_hold_in_both_orders() {
    let mut v = Vocabulary::table3();
    v.predicates.push(PredicateInfo {
        name: "close_to".into(),
        arity: 2,
        spatial: true,
        symmetric: true,
    });
    let mut lib = Library::new();
    learn(
        &mut lib,
        &v,
        &CUBES,
        &[
            ("is_holding", "g", "c1"),
            ("is_spot_empty", "spot_a", "spot_a"),
        ],
        &[
            ("is_occupying_spot", "c1", "spot_a"),
            ("close_to", "c2", "c1"),
            ("is_gripper_empty", "g", "g"),
        ],
    );
    let domain = domain_from_library(&lib, &v, "d").expect("domain");
    let adds: Vec<String> = domain.actions[0]
        .effect
        .iter()
        .filter(|l| l.positive && l.atom.predicate == "close_to")
        .map(|l| format!("{:?}", l.atom.args))
        .collect();
    assert_eq!(adds, [r#"[Var("x"), Var("y")]"#, r#"[Var("y"), Var("x")]"#]);
    let init = scene(&CUBES, &[("close_to", "c2", "c1")]);
    let problem = problem_from_snapshots(&init, &init, &["close_to".to_string()], &domain, &v, "p")
        .expect("problem");
    let close: Vec<String> = problem
        .init
        .iter()
        .filter(|a| a.predicate == "close_to")
        .map(|a| format!("{:?}", a.args))
        .collect();
    assert_eq!(close.len(), 2, "{close:?}");
    assert_eq!(problem.goal.len(), 1, "the goal needs one order");
}

#[test]
fn object_names_avoid_the_kind_types() {
    assert_eq!(object_name("gripper"), "gripper_");
    assert_eq!(object_name("Spot"), "spot_");
    assert_eq!(object_name("item"), "item_");
    assert_eq!(object_name("world"), "world_");
    assert_eq!(object_name("gripper_2"), "gripper_2");
    assert_eq!(object_name("Cube-Red"), "cube_red");
    assert_eq!(object_name("and"), "and_");
}

#[test]
fn a_node_named_like_a_type_is_renamed_with_a_note_and_one_named_like_an_action_is_refused() {
    let v = Vocabulary::table3();
    let domain = domain_from_library(&pick_and_stack(&v), &v, "cell").expect("domain");
    let objects = [("c1", "cube"), ("c2", "cube")];
    let mut init = scene(&objects, &[("is_occupying_spot", "c1", "spot_a")]);
    let info = init.nodes.remove("g").expect("the gripper");
    init.nodes.insert("gripper".into(), info);
    let goal_predicates = ["is_occupying_spot".to_string()];
    let built = problem_from_scenes(
        &init,
        &init,
        &goal_predicates,
        &domain,
        &v,
        "p",
        ProblemOptions::default(),
    )
    .expect("problem");
    assert!(built.problem.objects.iter().any(|o| o.name == "gripper_"));
    assert!(!built.problem.objects.iter().any(|o| o.name == "gripper"));
    assert_eq!(
        built.notes.last().map(String::as_str),
        Some("gripper_: the node `gripper` (`gripper` is the name of a type)")
    );

    for (id, what) in [
        ("pick", "action"),
        ("is_a_cube", "predicate"),
        ("cube", "type"),
    ] {
        let clash = scene(&[(id, "cube"), ("c2", "cube")], &[]);
        let err = problem_from_snapshots(&clash, &clash, &goal_predicates, &domain, &v, "p")
            .expect_err("a name of the domain");
        assert!(
            matches!(&err, Error::NameTaken { node, what: w, .. } if node == id && *w == what),
            "{id}: {err}"
        );
        assert!(
            err.to_string().contains("give the node another id"),
            "{err}"
        );
    }
}

#[test]
fn a_domain_whose_class_is_named_like_an_action_is_refused() {
    let v = Vocabulary::table3();
    let mut lib = pick_and_stack(&v);
    for skill in &mut lib.skills {
        for p in &mut skill.parameters {
            if p.class == "cube" {
                p.class = "stack".into();
            }
        }
    }
    let err = domain_from_library(&lib, &v, "cell").expect_err("type and action `stack`");
    assert!(
        err.to_string().contains("`stack`"),
        "the clash is named: {err}"
    );
}

/// Waypoints at these positions (metres), in the skill's frame.
fn with_path(mut skill: Skill, points: &[[f64; 3]]) -> Skill {
    skill.waypoints = points
        .iter()
        .map(|p| crate::library::WaypointRecord {
            frame_from_gripper: crate::library::PoseRecord {
                p: *p,
                q: [0.0, 0.0, 0.0, 1.0],
            },
            closed: false,
        })
        .collect();
    skill
}

#[test]
fn a_skill_costs_its_waypoint_path_in_whole_millimetres_and_at_least_one() {
    let v = Vocabulary::table3();
    let skill = pick_and_stack(&v).skills[0].clone();
    // 30 mm down, then 40 mm across and 0.6 mm up: 30 + 40.0045 → 70 mm.
    let path = with_path(
        skill.clone(),
        &[[0.4, 0.0, 0.1], [0.4, 0.0, 0.07], [0.4, 0.04, 0.0706]],
    );
    assert_eq!(skill_cost(&path), 70);
    // Half a millimetre rounds away from zero.
    assert_eq!(
        skill_cost(&with_path(skill.clone(), &[[0.0; 3], [0.0, 0.0, 0.0125]])),
        13
    );
    // One waypoint (no path) and a path below half a millimetre still cost 1.
    assert_eq!(skill_cost(&with_path(skill.clone(), &[[0.4, 0.0, 0.1]])), 1);
    assert_eq!(
        skill_cost(&with_path(skill, &[[0.0; 3], [0.0, 0.0, 0.0004]])),
        1
    );
}

#[test]
fn costs_and_inequality_are_opt_in_and_declared() {
    let v = Vocabulary::table3();
    let mut lib = pick_and_stack(&v);
    lib.skills[1] = with_path(lib.skills[1].clone(), &[[0.0; 3], [0.0, 0.25, 0.0]]);
    let plain = domain_from_library(&lib, &v, "cell").expect("domain");
    assert_eq!(
        domain_from_library_with(&lib, &v, "cell", DomainOptions::default()).expect("domain"),
        plain
    );
    assert!(plain.functions.is_empty());
    assert!(plain.actions.iter().all(|a| a.cost.is_none()));

    let costed = domain_from_library_with(
        &lib,
        &v,
        "cell",
        DomainOptions {
            action_costs: true,
            inequality: false,
        },
    )
    .expect("domain");
    assert_eq!(costed.requirements, ["strips", "typing", "action-costs"]);
    assert_eq!(costed.functions.len(), 1);
    assert_eq!(costed.functions[0].name, TOTAL_COST);
    let costs: Vec<Option<pddl::Cost>> = costed.actions.iter().map(|a| a.cost.clone()).collect();
    // pick has the helper's one waypoint; stack 250 mm.
    assert_eq!(
        costs,
        [
            Some(pddl::Cost::Constant(1)),
            Some(pddl::Cost::Constant(250))
        ]
    );
    let text = pddl::print_domain(&costed);
    assert!(text.contains("(increase (total-cost) 250)"), "{text}");
    assert_eq!(pddl::parse_domain(&text, "d.pddl").expect("parses"), costed);

    let unequal = domain_from_library_with(
        &lib,
        &v,
        "cell",
        DomainOptions {
            action_costs: false,
            inequality: true,
        },
    )
    .expect("domain");
    assert_eq!(
        unequal.requirements,
        ["strips", "typing", "negative-preconditions", "equality"]
    );
    let negated = |a: &pddl::Action| -> Vec<String> {
        a.precondition
            .iter()
            .filter(|l| !l.positive)
            .map(|l| l.atom.to_string())
            .collect()
    };
    // pick: a gripper, a cube and a spot, no two of one type; stack: ?x ?y - cube.
    assert!(negated(&unequal.actions[0]).is_empty());
    assert_eq!(negated(&unequal.actions[1]), ["(= ?x ?y)"]);
    let text = pddl::print_domain(&unequal);
    assert!(text.contains("(not (= ?x ?y))"), "{text}");
    assert_eq!(
        pddl::parse_domain(&text, "d.pddl").expect("parses"),
        unequal
    );
}

#[test]
fn a_parameter_of_the_kind_type_may_be_any_class_below_it() {
    let parents: BTreeMap<&str, &str> = [("cube", "item"), ("ball", "item"), ("item", "object")]
        .into_iter()
        .collect();
    assert!(types_overlap(&parents, "cube", "cube"));
    assert!(types_overlap(&parents, "item", "cube"));
    assert!(types_overlap(&parents, "cube", "item"));
    assert!(!types_overlap(&parents, "cube", "ball"));
    assert!(!types_overlap(&parents, "cube", "spot"));
}

#[test]
fn problems_of_a_costed_domain_start_at_zero_and_minimise_the_cost() {
    let v = Vocabulary::table3();
    let lib = pick_and_stack(&v);
    let init = scene(
        &CUBES,
        &[
            ("is_occupying_spot", "c1", "spot_a"),
            ("is_occupying_spot", "c2", "spot_b"),
            ("is_gripper_empty", "g", "g"),
            ("is_clear_from_top", "c1", "c1"),
            ("is_clear_from_top", "c2", "c2"),
        ],
    );
    let goal = scene(&CUBES, &[("is_stacked_on", "c1", "c2")]);
    let goals = ["is_stacked_on".to_string()];
    for costs in [false, true] {
        let options = DomainOptions {
            action_costs: costs,
            inequality: false,
        };
        let domain = domain_from_library_with(&lib, &v, "cell", options).expect("domain");
        let problem =
            problem_from_snapshots(&init, &goal, &goals, &domain, &v, "p").expect("problem");
        assert_eq!(problem.metric, costs);
        let text = pddl::print_problem(&problem);
        assert_eq!(text.contains("(= (total-cost) 0)"), costs, "{text}");
        assert_eq!(
            text.contains("(:metric minimize (total-cost))"),
            costs,
            "{text}"
        );
        assert_eq!(
            pddl::parse_problem_for_domain(&text, "p.pddl", &domain).expect("parses"),
            problem
        );
    }
}

#[test]
fn a_fixed_tray_stays_where_it_is_but_takes_parts_and_keeps_its_clear_atom() {
    let v = semnet::Registry::containers().vocabulary();
    let domain = domain_from_library(&Library::new(), &v, "cell").expect("domain");
    let goal_predicates = ["is_occupying_spot".to_string(), "is_inside".to_string()];
    let objects = [("c1", "cube"), ("t1", "tray")];
    let mut init = scene(
        &objects,
        &[
            ("is_occupying_spot", "c1", "spot_a"),
            ("is_occupying_spot", "t1", "spot_b"),
            ("is_clear_from_top", "c1", "c1"),
            ("is_clear_from_top", "t1", "t1"),
            ("is_container_empty", "t1", "t1"),
        ],
    );
    init.fixed.insert("t1".to_string());
    let goal = scene(
        &objects,
        &[
            ("is_inside", "c1", "t1"),
            ("is_occupying_spot", "t1", "spot_b"),
        ],
    );
    let built = problem_from_scenes(
        &init,
        &goal,
        &goal_predicates,
        &domain,
        &v,
        "p",
        ProblemOptions::default(),
    )
    .expect("a part goes into the fixed tray");
    let text = |atoms: Vec<String>, atom: &str| atoms.iter().any(|a| a == atom);
    let goal_atoms = built
        .problem
        .goal
        .iter()
        .map(std::string::ToString::to_string)
        .collect();
    let init_atoms = built
        .problem
        .init
        .iter()
        .map(std::string::ToString::to_string)
        .collect();
    assert!(
        text(goal_atoms, "(is_inside c1 t1)"),
        "{:?}",
        built.problem.goal
    );
    assert!(
        text(init_atoms, "(is_clear_from_top t1)"),
        "{:?}",
        built.problem.init
    );
    assert_eq!(built.notes, ["t1: fixed, never moved (parts go into it)"]);
    // The tray itself still never moves.
    let moved = scene(&objects, &[("is_occupying_spot", "t1", "spot_a")]);
    let err = problem_from_snapshots(&init, &moved, &goal_predicates, &domain, &v, "p")
        .expect_err("moves the tray");
    assert!(
        matches!(&err, Error::MovesFixed { object, .. } if object == "t1"),
        "{err}"
    );
}
