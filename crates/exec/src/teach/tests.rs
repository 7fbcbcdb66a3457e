//! Unit tests of the teach session: a pick taught by jogs and buttons is learned as `learn`
//! would learn the recording, a reopened recording continues, and a cube reset by hand is
//! recorded.

use super::*;

/// Jogs the gripper to the world position `to` (yaw unchanged).
fn go<W: Write>(s: &mut TeachSession<W>, to: [f64; 3]) {
    let p = s.state().gripper_p;
    s.jog(to[0] - p[0], to[1] - p[1], to[2] - p[2], 0.0)
        .expect("a free jog");
}

fn pick_yellow<W: Write>(s: &mut TeachSession<W>) -> Option<String> {
    let cube = s
        .state()
        .objects
        .iter()
        .find(|o| o.id == "cube_yellow")
        .map(|o| o.p)
        .expect("the yellow cube");
    s.park().expect("park");
    s.start().expect("start");
    let above = [cube[0], cube[1], cube[2] + 0.1];
    let grasp = [cube[0], cube[1], cube[2] - 0.003];
    go(s, above);
    s.waypoint().expect("waypoint");
    go(s, grasp);
    assert_eq!(
        s.toggle_gripper().expect("close").as_deref(),
        Some("cube_yellow")
    );
    s.waypoint().expect("waypoint");
    go(s, above);
    s.waypoint().expect("waypoint");
    s.park().expect("park");
    s.stop().expect("stop")
}

#[test]
fn a_pick_taught_by_hand_is_learned_as_learn_learns_its_recording() {
    let cell = Cell::paper().expect("cell");
    let options = TeachOptions::new("teach.jsonl");
    let mut session = TeachSession::open(&cell, options.clone(), b"", Vec::new()).expect("open");
    assert!(session.waypoint().is_err(), "no waypoint outside a skill");
    assert!(session.stop().is_err(), "no stop outside a skill");
    let name = pick_yellow(&mut session);
    assert_eq!(name.as_deref(), Some("pick"));
    let view = &session.learned().skills[0];
    assert!(view.action.contains("(:action pick"), "{}", view.action);
    assert!(view.code.contains("def pick("), "{}", view.code);
    assert!(
        view.add.iter().any(|a| a.starts_with("(is_holding")),
        "{:?}",
        view.add
    );
    assert!(view.nodes_of_interest.contains(&"cube_yellow".to_string()));
    // Π⁺, Π⁻, Π⁼ of the demonstration and the frame the decision tree chose for a pick.
    let has = |set: &[String], t: &str| set.iter().any(|x| x == t);
    let must_have = |set: &[String], t: &str| assert!(has(set, t), "{t} not in {set:?}");
    must_have(&view.added, "(is_holding gripper cube_yellow)");
    must_have(&view.deleted, "(is_occupying_spot cube_yellow spot_a)");
    must_have(&view.deleted, "(is_gripper_empty gripper)");
    must_have(&view.invariant, "(is_occupying_spot cube_red spot_b)");
    assert!(!has(&view.invariant, "(is_holding gripper cube_yellow)"));
    assert_eq!(view.branch, "grasped");
    assert_eq!(view.frame_parameter.as_deref(), Some("x"));
    assert_eq!(view.frame_at.as_deref(), Some("start"));
    assert_eq!(session.recording_text(), session.out.as_slice());

    // The same bytes through the learner again: the same library files.
    let (demos, vocabulary, _) =
        learn_recording("teach.jsonl", session.recording_text(), &options.network).expect("reads");
    let (again, _) = learn_library(&demos, &vocabulary, &options).expect("learns");
    assert_eq!(again.files, session.learned().files);

    // Undo removes it; the recording keeps the demonstration, and a continued session keeps
    // it deleted.
    assert_eq!(session.undo().expect("undo"), "pick");
    assert!(session.learned().skills.is_empty());
    assert!(session.learned().files.is_none());
    let mut again = options.clone();
    again.deleted = session.deleted();
    assert_eq!(again.deleted.len(), 1);
    let text = session.recording_text().to_vec();
    let continued = TeachSession::open(&cell, again, &text, Vec::new()).expect("reopen");
    assert!(continued.learned().skills.is_empty());
    let fresh = TeachSession::open(&cell, options.clone(), &text, Vec::new()).expect("reopen");
    assert_eq!(fresh.learned().skills.len(), 1);
}

#[test]
fn a_reopened_recording_continues_and_another_cells_is_refused() {
    let cell = Cell::paper().expect("cell");
    let options = TeachOptions::new("teach.jsonl");
    let mut first = TeachSession::open(&cell, options.clone(), b"", Vec::new()).expect("open");
    first.park().expect("park");
    let text = first.recording_text().to_vec();
    let lines = first.state().lines;
    let last_t = first.state().time_s;
    let second = TeachSession::open(&cell, options.clone(), &text, Vec::new()).expect("reopen");
    assert!(second.state().lines > lines);
    assert!(second.state().time_s > last_t);
    let mut whole = text.clone();
    whole.extend_from_slice(&second.out);
    assert_eq!(second.recording_text(), whole.as_slice());
    sensing::RecordingReader::from_reader("teach.jsonl", whole.as_slice())
        .expect("header")
        .collect::<Result<Vec<_>, _>>()
        .expect("the continued recording reads");

    let mut config = cell.config().clone();
    config.spots[2].pose.p[1] += 0.01;
    let other = Cell::from_config(config, "other").expect("cell");
    let err = TeachSession::open(&other, options.clone(), &text, Vec::new()).expect_err("refused");
    assert!(
        err.to_string().starts_with("teach.jsonl:1: header:"),
        "{err}"
    );
    let bad = b"{\"format\":\"semskill-demo\"}\n";
    let err = TeachSession::open(&cell, options, bad, Vec::new()).expect_err("refused");
    assert!(err.to_string().starts_with("teach.jsonl:1"), "{err}");
}

#[test]
fn each_language_shows_the_skills_own_block_of_the_module_learn_writes() {
    let cell = Cell::paper().expect("cell");
    let options = TeachOptions::new("teach.jsonl");
    let mut session = TeachSession::open(&cell, options.clone(), b"", Vec::new()).expect("open");
    assert_eq!(pick_yellow(&mut session).as_deref(), Some("pick"));
    let (demos, vocabulary, _) =
        learn_recording("teach.jsonl", session.recording_text(), &options.network).expect("reads");
    for (target, first, last) in [
        (Target::Drl, "# skill pick:", "    "),
        (Target::Urscript, "# skill pick:", "end"),
        (Target::Rapid, "  ! skill pick:", "  ENDPROC"),
        (Target::Krl, "GLOBAL DEF pick(", "END"),
    ] {
        let mut options = options.clone();
        options.target = target;
        let (learned, _) = learn_library(&demos, &vocabulary, &options).expect("learns");
        assert_eq!(learned.target, target.name());
        let code = &learned.skills[0].code;
        let files = learned.files.expect("files");
        let module = &files.code[0].text;
        assert!(code.starts_with(first), "{target}: {code}");
        assert!(
            code.lines().last().is_some_and(|l| l.starts_with(last)),
            "{target}: {code}"
        );
        assert!(
            module.contains(code.as_str()),
            "{target}: cut from the module"
        );
        assert!(code.lines().count() > 3, "{target}: {code}");
    }
}

/// The session's library is what the whole recording, read again from its bytes, gives
/// (without the deleted demonstrations): files, skills and warnings.
fn assert_learns_as_learn<W: Write>(s: &TeachSession<W>, options: &TeachOptions) {
    let (demos, vocabulary, warnings) =
        learn_recording("teach.jsonl", s.recording_text(), &options.network).expect("reads");
    let deleted = s.deleted();
    let demos: Vec<_> = demos
        .into_iter()
        .filter(|d| !deleted.contains(&d.source.first_line))
        .collect();
    let (again, _) = learn_library(&demos, &vocabulary, options).expect("learns");
    assert_eq!(again.files, s.learned().files);
    assert_eq!(again.skills, s.learned().skills);
    assert_eq!(warnings, s.learned().warnings);
}

#[test]
fn learning_at_each_stop_is_learning_the_whole_recording_again() {
    let cell = Cell::paper().expect("cell");
    let options = TeachOptions::new("teach.jsonl");
    let mut s = TeachSession::open(&cell, options.clone(), b"", Vec::new()).expect("open");
    assert_eq!(pick_yellow(&mut s).as_deref(), Some("pick"));
    assert_learns_as_learn(&s, &options);
    // A place onto the free spot, with waypoints.
    s.start().expect("start");
    let hang = {
        let st = s.state();
        let cube = st
            .objects
            .iter()
            .find(|o| o.id == "cube_yellow")
            .expect("cube");
        cube.p[2] - st.gripper_p[2]
    };
    let centre = 0.025 + 0.003;
    go(&mut s, [0.45, -0.15, centre - hang + 0.1]);
    s.waypoint().expect("waypoint");
    go(&mut s, [0.45, -0.15, centre - hang]);
    assert_eq!(s.toggle_gripper().expect("open"), None);
    s.waypoint().expect("waypoint");
    go(&mut s, [0.45, -0.15, centre - hang + 0.1]);
    s.waypoint().expect("waypoint");
    s.park().expect("park");
    assert_eq!(s.stop().expect("stop").as_deref(), Some("place"));
    assert_learns_as_learn(&s, &options);
    assert_eq!(s.undo().expect("undo"), "place");
    assert_learns_as_learn(&s, &options);
    s.delete("pick").expect("delete");
    assert!(s.learned().skills.is_empty());
    assert_learns_as_learn(&s, &options);

    // Reopened inside a skill: the open skill's warning, and the deleted ones stay deleted.
    s.start().expect("start");
    let mut again = options.clone();
    again.deleted = s.deleted();
    let text = s.recording_text().to_vec();
    let reopened = TeachSession::open(&cell, again, &text, Vec::new()).expect("reopen");
    assert!(reopened.in_skill());
    assert_eq!(reopened.learned().warnings.len(), 1);
    assert_learns_as_learn(&reopened, &options);
}

fn object_at<W: Write>(s: &TeachSession<W>, id: &str) -> [f64; 3] {
    s.state()
        .objects
        .iter()
        .find(|o| o.id == id)
        .map_or_else(|| panic!("no {id}"), |o| o.p)
}

#[test]
fn a_cube_reset_by_hand_is_recorded_as_the_camera_sees_it() {
    let cell = Cell::paper().expect("cell");
    let options = TeachOptions::new("teach.jsonl");
    let mut s = TeachSession::open(&cell, options.clone(), b"", Vec::new()).expect("open");
    // Outside a skill: the yellow cube carried off spot_a and set on the red cube.
    let yellow = object_at(&s, "cube_yellow");
    go(&mut s, [yellow[0], yellow[1], yellow[2] + 0.1]);
    go(&mut s, [yellow[0], yellow[1], yellow[2] - 0.003]);
    assert_eq!(
        s.toggle_gripper().expect("close").as_deref(),
        Some("cube_yellow")
    );
    go(&mut s, [yellow[0], yellow[1], yellow[2] + 0.1]);
    let err = s.reset_object("cube_yellow").expect_err("held");
    assert!(err.to_string().contains("holds an object"), "{err}");
    let red = object_at(&s, "cube_red");
    let hang = object_at(&s, "cube_yellow")[2] - s.state().gripper_p[2];
    let low = red[2] + 0.05 + 0.003 - hang;
    go(&mut s, [red[0], red[1], low + 0.1]);
    go(&mut s, [red[0], red[1], low]);
    assert_eq!(s.toggle_gripper().expect("open"), None);
    go(&mut s, [red[0], red[1], low + 0.1]);
    s.park().expect("park");
    let stacked = "(is_stacked_on cube_yellow cube_red)".to_string();
    let on_a = "(is_occupying_spot cube_yellow spot_a)".to_string();
    assert!(
        s.state().triplets.contains(&stacked),
        "{:?}",
        s.state().triplets
    );
    assert!(!s.state().triplets.contains(&on_a));

    let lines = s.state().lines;
    s.reset_object("cube_yellow").expect("reset");
    let after = s.state();
    assert!(after.lines > lines, "the reset's frames are recorded");
    let p = object_at(&s, "cube_yellow");
    assert!(
        (p[0] - 0.45).hypot(p[1] + 0.15) < 0.005,
        "back on spot_a: {p:?}"
    );
    assert!(after.triplets.contains(&on_a), "{:?}", after.triplets);
    assert!(!after.triplets.contains(&stacked), "{:?}", after.triplets);
    assert!(
        s.learned().skills.is_empty(),
        "a hand's move teaches nothing"
    );
    // The recording itself shows it: its last frame, read as `semskill learn` reads it.
    assert_eq!(s.recording_text(), s.out.as_slice());
    let (snapshot, _) = timeline::network_at(
        "teach.jsonl",
        s.recording_text(),
        &options.network,
        after.lines - 2,
    )
    .expect("the last frame");
    let believed: Vec<String> = snapshot.triplets.iter().map(triplet_text).collect();
    assert!(believed.contains(&on_a), "{believed:?}");
    assert!(!believed.contains(&stacked), "{believed:?}");

    // Inside a skill the hand may not move a cube: that would teach the hand's move.
    s.start().expect("start");
    let err = s.reset_object("cube_red").expect_err("inside a skill");
    assert!(err.to_string().contains("press stop first"), "{err}");
    assert!(s.reset_object("cube_nope").is_err());
}
