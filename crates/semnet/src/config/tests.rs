//! Unit tests of `config`, beside the code they test.

use super::*;

fn field_error(err: Error) -> FieldError {
    let Error::Config(e) = err;
    e
}

#[test]
fn defaults_are_the_embedded_files_every_key_set() {
    // Each section file sets every key: its table equals the serialised defaults, so no
    // serde default was needed to read it (a left-out key would panic naming it).
    for (text, table, value) in [
        (
            DEFAULT_TOML,
            "network",
            toml::Value::try_from(NetworkConfig::default()).unwrap(),
        ),
        (
            PROBLEM_TOML,
            "problem",
            toml::Value::try_from(ProblemConfig::default()).unwrap(),
        ),
        (
            PLAUSIBILITY_TOML,
            "plausibility",
            toml::Value::try_from(crate::PlausibilityConfig::default()).unwrap(),
        ),
    ] {
        let file: toml::Table = toml::from_str(text).unwrap();
        assert_eq!(file.keys().collect::<Vec<_>>(), [table], "{table}");
        assert_eq!(file[table], value, "{table}");
    }
    NetworkConfig::default().validate().unwrap();
    ProblemConfig::default().validate().unwrap();
    crate::PlausibilityConfig::default().validate().unwrap();
    assert_eq!(NetworkConfig::builtin(), NetworkConfig::default());
    assert_eq!(
        NetworkConfig::from_toml_str(DEFAULT_TOML, "default.toml"),
        Ok(NetworkConfig::default())
    );
}

#[test]
fn the_defaults_are_the_papers_cell() {
    let c = NetworkConfig::default();
    assert!(c.hysteresis);
    assert_eq!(c.filter.window, 8);
    assert_eq!(c.is_stacked_on.height_enter_m, 0.020);
    assert_eq!(c.is_holding.dwell_s, 0.0);
    assert_eq!(
        ProblemConfig::default().goal_predicates,
        ["is_occupying_spot", "is_stacked_on", "is_inside"]
    );
    assert_eq!(
        crate::PlausibilityConfig::default().height_tolerance_m,
        0.040
    );
}

#[test]
fn every_default_leave_threshold_is_looser_than_its_enter_threshold() {
    let c = NetworkConfig::default();
    assert!(c.is_occupying_spot.height_leave_m > c.is_occupying_spot.height_enter_m);
    assert!(c.is_occupying_spot.inside_leave_m < c.is_occupying_spot.inside_enter_m);
    assert!(c.is_stacked_on.height_leave_m > c.is_stacked_on.height_enter_m);
    assert!(c.is_stacked_on.overlap_leave_m < c.is_stacked_on.overlap_enter_m);
    assert!(c.is_holding.grasp_leave_m > c.is_holding.grasp_enter_m);
}

#[test]
fn missing_fields_take_the_defaults() {
    let text = "[network]\nhysteresis = false\n[network.is_stacked_on]\ndwell_s = 0.5\n";
    let c = NetworkConfig::from_toml_str(text, "x.toml").expect("valid");
    assert!(!c.hysteresis);
    assert_eq!(c.is_stacked_on.dwell_s, 0.5);
    assert_eq!(
        c.is_stacked_on.height_enter_m,
        StackedOnConfig::default().height_enter_m
    );
    assert_eq!(c.is_holding, HoldingConfig::default());
    assert_eq!(
        NetworkConfig::from_toml_str("", "empty.toml"),
        Ok(NetworkConfig::default())
    );
}

#[test]
fn unknown_field_is_reported_with_source_line_and_field() {
    let text = "[network]\nhysteresis = true\n\n[network.is_stacked_on]\ndwell_s = 0.1\nheight_entre_m = 0.02\n";
    let err = NetworkConfig::from_toml_str(text, "cell.toml").expect_err("unknown field");
    assert!(err
        .to_string()
        .starts_with("cell.toml:6: network.is_stacked_on.height_entre_m: "));
    let e = field_error(err);
    assert_eq!(e.source.as_deref(), Some("cell.toml"));
    assert_eq!(e.line, Some(6));
    assert_eq!(e.field, "network.is_stacked_on.height_entre_m");
    assert!(e.message.contains("height_entre_m"), "{}", e.message);
}

#[test]
fn wrong_type_and_bad_syntax_are_reported_with_their_line() {
    let text = "[network.is_holding]\ngrasp_enter_m = \"ten\"\n";
    let e = field_error(NetworkConfig::from_toml_str(text, "c.toml").expect_err("mistyped"));
    assert_eq!(e.line, Some(2));
    assert_eq!(e.field, "network.is_holding.grasp_enter_m");
    let text = "[network]\nhysteresis = true\n[network.is_holding\n";
    let e = field_error(NetworkConfig::from_toml_str(text, "c.toml").expect_err("syntax"));
    assert_eq!(e.line, Some(3));
}

#[test]
fn leave_stricter_than_enter_is_rejected_naming_the_field() {
    let text =
        "[network.is_occupying_spot]\n# comment\nheight_enter_m = 0.03\nheight_leave_m = 0.02\n";
    let e = field_error(NetworkConfig::from_toml_str(text, "c.toml").expect_err("inverted"));
    assert_eq!(e.line, Some(4));
    assert_eq!(e.field, "network.is_occupying_spot.height_leave_m");
    assert!(e.message.contains("looser"), "{}", e.message);

    let text = "[network.is_stacked_on]\noverlap_leave_m = 0.02\n";
    let e = field_error(NetworkConfig::from_toml_str(text, "c.toml").expect_err("inverted"));
    assert_eq!(
        (e.line, e.field.as_str()),
        (Some(2), "network.is_stacked_on.overlap_leave_m")
    );
}

#[test]
fn out_of_range_values_are_rejected() {
    for (text, field) in [
        ("[network.filter]\nwindow = 0\n", "filter.window"),
        ("[network.filter]\nwindow = 1000\n", "filter.window"),
        (
            "[network.filter]\nreset_jump_m = 0.0\n",
            "filter.reset_jump_m",
        ),
        (
            "[network.is_holding]\ndwell_s = -1.0\n",
            "is_holding.dwell_s",
        ),
        (
            "[network.is_holding]\ngrasp_leave_m = 1e9\n",
            "is_holding.grasp_leave_m",
        ),
        (
            "[network.is_holding]\ngrasp_leave_m = nan\n",
            "is_holding.grasp_leave_m",
        ),
        (
            "[network]\nis_stacked_on.height_enter_m = -0.01\n",
            "is_stacked_on.height_enter_m",
        ),
    ] {
        let err = NetworkConfig::from_toml_str(text, "c.toml").expect_err(text);
        let e = field_error(err);
        assert_eq!(e.field, format!("network.{field}"), "{text}");
        assert_eq!(e.line, Some(2), "{text}: {e}");
    }
}

#[test]
fn a_validated_field_left_out_points_at_its_table() {
    // Shrinking the leave threshold below the default enter threshold: the enter value is
    // not in the text, the leave value is, so the error points at the leave line.
    let text = "[network.is_holding]\ngrasp_leave_m = 0.001\n";
    let err = NetworkConfig::from_toml_str(text, "c.toml").expect_err("inverted band");
    assert_eq!(err.to_string().split(':').nth(1), Some("2"));
}

#[test]
fn an_unknown_goal_predicate_is_named() {
    let config = ProblemConfig {
        goal_predicates: vec!["is_stacked_on".to_string(), "nope".to_string()],
    };
    let e = config.validate().unwrap_err();
    assert_eq!(e.field, "goal_predicates");
    assert!(e.message.contains("`nope`"), "{e}");
}

#[test]
fn serialized_defaults_round_trip_through_serde() {
    // toml is built with parsing only; round-trip through serde's value model instead.
    let value = toml::Value::try_from(NetworkConfig::default()).expect("serializable");
    let back: NetworkConfig = value.try_into().expect("deserializable");
    assert_eq!(back, NetworkConfig::default());
}

#[test]
fn a_file_in_the_earlier_order_reads_unchanged() {
    // Earlier versions printed [network.is_holding] after [network.is_stacked_on]: the same
    // keys in that order still read to the defaults.
    let core = CORE_TOML;
    let text = [
        core,
        crate::predicates::occupying_default_toml(),
        crate::predicates::stacked_default_toml(),
        crate::predicates::holding_default_toml(),
    ]
    .join("\n");
    assert_ne!(text, DEFAULT_TOML);
    assert_eq!(
        NetworkConfig::from_toml_str(&text, "old.toml"),
        Ok(NetworkConfig::default())
    );
}

#[test]
fn an_unknown_key_or_section_of_network_is_located() {
    let text = "[network]\nhysteresis = true\nhysterisis = false\n";
    let e = field_error(NetworkConfig::from_toml_str(text, "c.toml").expect_err("unknown key"));
    assert!(e.message.contains("hysterisis"), "{}", e.message);
    assert_eq!(e.source.as_deref(), Some("c.toml"));

    let text = "[network]\nhysteresis = true\n\n[network.is_on_top]\ndwell_s = 0.1\n";
    let e = field_error(NetworkConfig::from_toml_str(text, "c.toml").expect_err("unknown"));
    assert_eq!((e.line, e.field.as_str()), (Some(4), "network.is_on_top"));
    assert!(e.message.contains("is_stacked_on"), "{}", e.message);
    // The section is kept as written for a module to read, and refused by validate.
    let config: Sections = toml::from_str(text).expect("parses");
    let network = config.network.expect("network");
    assert!(network.section("is_on_top").is_some());
    assert!(network.validate().is_err());
}

#[test]
fn the_is_inside_section_is_printed_last_read_and_checked() {
    // Printed after Table 3's sections, and read with any registry (a typed section).
    assert!(DEFAULT_TOML.ends_with(crate::predicates::inside_default_toml()));
    let text = "[network.is_inside]\ndwell_s = 0.2\n";
    let config = NetworkConfig::from_toml_str(text, "c.toml").expect("parses");
    assert_eq!(config.is_inside.dwell_s, 0.2);
    assert_eq!(
        config.is_inside.height_leave_m,
        NetworkConfig::default().is_inside.height_leave_m
    );
    let text = "[network.is_inside]\ninside_enter_m = -0.02\ninside_leave_m = 0.0\n";
    let e = field_error(NetworkConfig::from_toml_str(text, "c.toml").expect_err("stricter"));
    assert_eq!(e.field, "network.is_inside.inside_leave_m");
    assert_eq!(e.line, Some(3));
}
