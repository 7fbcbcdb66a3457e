//! Unit tests of `drl/config`, beside the code they test.

use super::*;
use crate::Valve;

#[test]
fn defaults_are_the_embedded_file_every_key_set() {
    // The file sets every key (its table equals the serialised defaults), so reading it
    // needed no serde default; park alone is unset, shown as a commented example.
    let file: toml::Table = toml::from_str(DRL_TOML).unwrap();
    assert_eq!(file.keys().collect::<Vec<_>>(), ["drl"]);
    assert_eq!(
        file["drl"],
        toml::Value::try_from(DrlConfig::default()).unwrap()
    );
    assert_eq!(DrlConfig::default().park, None);
    assert!(DRL_TOML.contains("\n# park = ["));
}

#[test]
fn defaults_are_valid_and_the_papers_cell() {
    let config = DrlConfig::default();
    config.validate().unwrap();
    assert!(config.gripper.tool_output);
    assert_eq!(config.gripper.output, 1);
    assert_eq!(config.gripper.valve, Valve::Monostable);
    assert_eq!(config.gripper.settle_s, 0.5);
    assert_eq!(config.transit_height_mm, 250.0);
}

#[test]
fn transit_height_must_be_finite_and_not_negative() {
    let mut config: DrlConfig = toml::from_str("transit_height_mm = 0.0\n").unwrap();
    config.validate().unwrap();
    for bad in [-1.0, f64::NAN, f64::INFINITY] {
        config.transit_height_mm = bad;
        let text = config.validate().unwrap_err().to_string();
        assert!(text.contains("transit_height_mm"), "{text}");
    }
}

#[test]
fn partial_toml_keeps_defaults() {
    let config: DrlConfig =
        toml::from_str("linear_speed_mm_s = 250.0\n[gripper]\noutput = 3\n").unwrap();
    assert_eq!(config.linear_speed_mm_s, 250.0);
    assert_eq!(config.gripper.output, 3);
    assert_eq!(config.angular_speed_deg_s, 30.0);
    assert_eq!(config.gripper.settle_s, 0.5);
    config.validate().unwrap();
}

#[test]
fn unknown_fields_are_refused() {
    let err = toml::from_str::<DrlConfig>("linear_speed = 1.0\n").unwrap_err();
    assert!(err.to_string().contains("linear_speed"), "{err}");
    let err = toml::from_str::<DrlConfig>("[gripper]\npolarity = 1\n").unwrap_err();
    assert!(err.to_string().contains("polarity"), "{err}");
}

#[test]
fn out_of_range_values_are_named() {
    let mut config = DrlConfig::default();
    config.gripper.output = 7;
    let text = config.validate().unwrap_err().to_string();
    assert!(
        text.contains("gripper.output") && text.contains("1..=6"),
        "{text}"
    );
    config.gripper.tool_output = false;
    config.validate().unwrap();
    config.gripper.output = 17;
    let text = config.validate().unwrap_err().to_string();
    assert!(text.contains("1..=16"), "{text}");
    config.gripper.output = 0;
    assert!(config.validate().is_err());

    let mut config = DrlConfig {
        linear_speed_mm_s: 0.0,
        ..DrlConfig::default()
    };
    let text = config.validate().unwrap_err().to_string();
    assert!(text.contains("linear_speed_mm_s"), "{text}");
    config.linear_speed_mm_s = f64::NAN;
    assert!(config.validate().is_err());
    config.linear_speed_mm_s = 100.0;
    config.angular_accel_deg_s2 = -1.0;
    assert!(config.validate().is_err());

    let mut config = DrlConfig::default();
    config.gripper.settle_s = -0.1;
    assert!(config.validate().is_err());
}

#[test]
fn speeds_accelerations_park_and_transit_stay_within_the_robot() {
    let check = |toml_text: &str| {
        let config: DrlConfig = toml::from_str(toml_text).unwrap();
        config.validate().map_err(|e| e.to_string())
    };
    check("linear_speed_mm_s = 1000.0\n").unwrap();
    let text = check("linear_speed_mm_s = 1e9\n").unwrap_err();
    assert!(
            text.contains("linear_speed_mm_s: 1e9 mm/s is beyond the doosan-m0609's maximum TCP speed of 1000 mm/s"),
            "{text}"
        );
    let text = check("linear_accel_mm_s2 = 50000.0\n").unwrap_err();
    assert!(text.contains("TCP acceleration bound of 2000"), "{text}");
    assert!(check("angular_speed_deg_s = 500.0\n").is_err());
    assert!(check("angular_accel_deg_s2 = 1e4\n").is_err());
    let text = check("park = [5000.0, 0.0, 300.0, 0.0, 180.0, 0.0]\n").unwrap_err();
    assert!(
        text.contains("park: the park pose is 5009 mm from the robot base"),
        "{text}"
    );
    // The same park pose is fine for a robot standing next to it.
    check("park = [5000.0, 0.0, 300.0, 0.0, 180.0, 0.0]\nrobot_base_mm = [4800.0, 0.0, 0.0]\n")
        .unwrap();
    let text = check("transit_height_mm = 2000.0\n").unwrap_err();
    assert!(
        text.contains("transit_height_mm: a transit pose 2000 mm above the table is out of reach"),
        "{text}"
    );
    let text = check("robot = \"ur5e\"\n").unwrap_err();
    assert!(
        text.contains("unknown robot model `ur5e`; known: doosan-m0609"),
        "{text}"
    );
    assert!(check("robot_base_mm = [1e300, 0.0, 0.0]\n").is_err());
    let text = check("park = [300.0, 0.0, 300.0, 1e300, 180.0, 0.0]\n").unwrap_err();
    assert!(
        text.contains("within ±360 deg, got 1e300, 180, 0"),
        "{text}"
    );
    let text = check("[gripper]\nsettle_s = 1e300\n").unwrap_err();
    assert!(
        text.contains("gripper.settle_s") && text.contains("1e300"),
        "{text}"
    );
    let text = check("[gripper]\nvalve = \"bistable\"\npulse_s = 1e300\n").unwrap_err();
    assert!(text.contains("gripper.pulse_s"), "{text}");
}

#[test]
fn bistable_needs_two_outputs_and_a_pulse() {
    let mut config = DrlConfig::default();
    config.gripper.valve = Valve::Bistable;
    config.validate().unwrap();
    config.gripper.open_output = 1;
    let text = config.validate().unwrap_err().to_string();
    assert!(text.contains("gripper.open_output"), "{text}");
    config.gripper.open_output = 9;
    assert!(config.validate().is_err());
    config.gripper.open_output = 2;
    config.gripper.pulse_s = 0.0;
    let text = config.validate().unwrap_err().to_string();
    assert!(text.contains("gripper.pulse_s"), "{text}");
    let parsed: DrlConfig = toml::from_str("[gripper]\nvalve = \"bistable\"\n").unwrap();
    assert_eq!(parsed.gripper.valve, Valve::Bistable);
}
