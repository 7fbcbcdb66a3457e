//! The kitting cell's teachers, recorded through the simulated camera and learned as `semskill
//! learn` learns: their skills are named by role (into and from a tray), the network grounds
//! `is_inside`, and the domain declares the type hierarchy (parts and containers).

use semnet::NetworkConfig;
use sim::{kitting_teachers, record_teacher, Cell};
use skill::{Added, Library, SegmentOptions};
use std::collections::BTreeSet;

fn kitting() -> Cell {
    let text = include_str!("../../../examples/cells/kitting.toml");
    Cell::from_toml_str(text, "kitting.toml").expect("the kitting cell is valid")
}

#[test]
fn kitting_teachers_learn_skills_into_and_out_of_trays_over_a_type_hierarchy() {
    let cell = kitting();
    let teachers = kitting_teachers(&cell).expect("kitting teachers");
    let mut names = BTreeSet::new();
    let mut merges = Vec::new();
    for teacher in &teachers {
        let recording = record_teacher(&cell, teacher).expect("recorded");
        let learned = skill::learn_frames(
            "kitting.jsonl",
            &recording.header,
            &NetworkConfig::default(),
            SegmentOptions::default(),
            recording.frames.iter().enumerate().map(|(i, f)| (i + 2, f)),
        )
        .expect("learned");
        assert!(
            learned.vocabulary.get("is_inside").is_some()
                && learned.vocabulary.get("is_container_empty").is_some(),
            "the header declares trays: the container predicates are grounded"
        );
        let mut library = Library::new();
        let added = library
            .add_demonstrations(&learned.demonstrations, &learned.vocabulary)
            .expect("added");
        merges.extend(
            added
                .iter()
                .filter(|a| matches!(a, Added::Merged { .. }))
                .map(Added::describe),
        );
        let domain =
            skill::domain_from_library(&library, &learned.vocabulary, "kitting").expect("a domain");
        let text = pddl::print_domain(&domain);
        assert!(
            text.contains("- part") && text.contains("tray - container"),
            "teacher {}: the type hierarchy is declared:\n{text}",
            teacher.number
        );
        pddl::parse_domain(&text, "kitting domain").expect("the domain reads back");
        // Room in a tray is `is_container_empty`: a part goes into an empty tray and leaves it
        // empty, so a plan puts one part into a tray (the trays' capacity here; a capacity
        // above 1 is not modelled: docs/world-model.md, Capacity).
        for skill in &library.skills {
            let on_tray = |atoms: &[skill::LiftedAtom]| {
                atoms.iter().any(|a| {
                    a.predicate == "is_container_empty"
                        && skill
                            .parameters
                            .iter()
                            .any(|p| p.container && a.args == [p.name.clone()])
                })
            };
            match skill.kind {
                skill::SkillKind::PlaceInto => assert!(
                    on_tray(&skill.precondition) && on_tray(&skill.delete),
                    "teacher {}: {} does not ask for an empty tray: {:?}",
                    teacher.number,
                    skill.name,
                    skill.precondition
                ),
                skill::SkillKind::PickFrom => assert!(
                    on_tray(&skill.add),
                    "teacher {}: {} does not leave the tray empty: {:?}",
                    teacher.number,
                    skill.name,
                    skill.add
                ),
                _ => {}
            }
        }
        names.extend(library.skills.iter().map(|s| s.name.clone()));
    }
    for expected in [
        "pick",
        "place",
        "place_into_tray",
        "pick_from_tray",
        "stack",
    ] {
        assert!(
            names.contains(expected),
            "no teacher learned {expected}: {names:?}"
        );
    }
    // Teacher 1 puts a cylinder and then a cube into a tray: one skill over `part`.
    assert!(
        merges
            .iter()
            .any(|m| m.contains("place_into_tray") && m.contains("part")),
        "{merges:?}"
    );
}
