//! Thresholds, dwell times and filtering of the geometric predicates (TOML, with embedded defaults).
//!
//! Every geometric predicate is an automaton with hysteresis (docs/method.md §2, Fig. 3): it turns
//! true when its measures pass the *enter* thresholds continuously for `dwell_s` seconds and
//! false when any measure passes its *leave* threshold for `dwell_s`. Enter thresholds are the
//! strict ones, leave thresholds the loose ones, so that the band between them absorbs noise.
//! The defaults (`config/default.toml`, documented value by value there and in
//! `docs/configuration.md`) are sized for the paper's cell seen by an overhead ArUco camera at 1 m
//! (docs/robot-conventions.md §8: σ ≈ 5 mm per frame along the ray ≈ world z, 0.3 mm across it, static
//! bias up to ±10 mm along the ray and ±1 mm across it per object).

use crate::Error;

/// The embedded default configuration for the paper's cell.
pub const DEFAULT_TOML: &str = include_str!("../config/default.toml");

/// Largest accepted distance threshold, metres. A tabletop relation beyond a metre is a typo, and
/// bounding the thresholds bounds the cells of the spatial index.
pub const MAX_THRESHOLD_M: f64 = 1.0;

/// Largest accepted dwell time, seconds.
pub const MAX_DWELL_S: f64 = 60.0;

/// Largest accepted filter window, observations.
pub const MAX_FILTER_WINDOW: usize = 64;

/// The whole configuration of the semantic network's update function.
#[derive(Debug, Clone, PartialEq, serde::Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields, default = "NetworkConfig::builtin")]
pub struct NetworkConfig {
    /// `true`: every geometric predicate is a hysteresis automaton (enter/leave thresholds and
    /// dwell). `false`: plain thresholds at the midpoint of each enter/leave pair and no dwell,
    /// which chatters under noise; it exists to show what hysteresis buys.
    pub hysteresis: bool,
    /// Light temporal filtering of perceived object poses.
    pub filter: FilterConfig,
    pub is_occupying_spot: OccupyingSpotConfig,
    pub is_stacked_on: StackedOnConfig,
    pub is_holding: HoldingConfig,
}

/// How perceived object poses are filtered over frames.
#[derive(Debug, Clone, PartialEq, serde::Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields, default = "FilterConfig::builtin")]
pub struct FilterConfig {
    /// Number of most recent observations averaged per object (1 = no filtering). The position
    /// is their mean, the rotation their medoid (the sample closest to all others, which rejects
    /// the ambiguity flips of single markers).
    pub window: usize,
    /// An observation farther than this from the filtered position (metres) restarts the
    /// window: the object was moved (by hand), so old observations are dropped at once.
    pub reset_jump_m: f64,
    /// Snap the rotation of free (not held) objects so that their most vertical axis is exactly
    /// vertical: objects at rest lie flat on the table or on each other, and roll and pitch are
    /// the worst-measured part of a marker pose (§8: "roll/pitch should come from the table
    /// prior").
    pub upright_prior: bool,
    /// Report free objects that rest on a spot or on another object (as the network's own
    /// `is_occupying_spot` / `is_stacked_on` say) at the height their support implies, from the
    /// spot surface up: the static depth bias of a marker (up to ±10 mm per object, §8) is the
    /// worst-measured part of its pose, and it would otherwise differ between the cube a skill
    /// was taught with and the cube it is applied to. Only the poses in snapshots change; the
    /// predicates are computed from the measurements.
    pub support_prior: bool,
}

/// `is_occupying_spot(o, s)`: o rests directly on the table inside the footprint of spot s.
#[derive(Debug, Clone, PartialEq, serde::Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields, default = "OccupyingSpotConfig::builtin")]
pub struct OccupyingSpotConfig {
    /// Enter when |bottom of o − spot surface| ≤ this, metres.
    pub height_enter_m: f64,
    /// Leave when |bottom of o − spot surface| > this, metres.
    pub height_leave_m: f64,
    /// Enter when the centre of o lies at least this far inside the footprint, metres
    /// (negative: outside allowed).
    pub inside_enter_m: f64,
    /// Leave when the centre of o lies less than this far inside the footprint, metres.
    pub inside_leave_m: f64,
    /// Seconds a threshold must stay passed before the predicate changes.
    pub dwell_s: f64,
}

/// `is_stacked_on(a, b)`: a rests directly on top of b.
#[derive(Debug, Clone, PartialEq, serde::Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields, default = "StackedOnConfig::builtin")]
pub struct StackedOnConfig {
    /// Enter when |bottom of a − top of b| ≤ this, metres.
    pub height_enter_m: f64,
    /// Leave when |bottom of a − top of b| > this, metres.
    pub height_leave_m: f64,
    /// Enter when the footprints of a and b overlap by at least this along both of b's axes,
    /// metres.
    pub overlap_enter_m: f64,
    /// Leave when the overlap falls below this, metres.
    pub overlap_leave_m: f64,
    /// Seconds a threshold must stay passed before the predicate changes.
    pub dwell_s: f64,
}

/// `is_holding(g, o)`: the gripper is closed on o, between its fingers.
#[derive(Debug, Clone, PartialEq, serde::Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields, default = "HoldingConfig::builtin")]
pub struct HoldingConfig {
    /// Enter when the gripper is closed and the tool centre point lies within o's bounding box
    /// grown by this, metres.
    pub grasp_enter_m: f64,
    /// Leave when the gripper is open or the tool centre point lies farther than this outside
    /// o's bounding box, metres.
    pub grasp_leave_m: f64,
    /// Seconds a threshold must stay passed before the predicate changes.
    pub dwell_s: f64,
}

impl Default for NetworkConfig {
    /// The embedded `config/default.toml` (a test checks it parses and equals [`Self::builtin`]).
    fn default() -> Self {
        NetworkConfig::from_toml_str(DEFAULT_TOML, "default.toml")
            .unwrap_or_else(|_| NetworkConfig::builtin())
    }
}

impl NetworkConfig {
    /// The defaults as Rust values; they fill in whatever a TOML file leaves out.
    pub fn builtin() -> Self {
        NetworkConfig {
            hysteresis: true,
            filter: FilterConfig::builtin(),
            is_occupying_spot: OccupyingSpotConfig::builtin(),
            is_stacked_on: StackedOnConfig::builtin(),
            is_holding: HoldingConfig::builtin(),
        }
    }

    /// Parses and validates a configuration; missing fields take the defaults.
    /// `source_name` (usually the file name) prefixes every error message.
    pub fn from_toml_str(text: &str, source_name: &str) -> Result<Self, Error> {
        let config: NetworkConfig = toml::from_str(text).map_err(|e| {
            let line = e.span().map(|span| line_of_offset(text, span.start));
            let field = line
                .and_then(|l| field_on_line(text, l))
                .unwrap_or_default();
            Error::Config {
                source_name: source_name.to_string(),
                line,
                field,
                message: e.message().trim().to_string(),
            }
        })?;
        config.validate().map_err(|(table, key, message)| {
            let field = if table.is_empty() {
                key.to_string()
            } else {
                format!("{table}.{key}")
            };
            Error::Config {
                source_name: source_name.to_string(),
                line: find_key_line(text, table, key),
                field,
                message,
            }
        })?;
        Ok(config)
    }

    /// Checks that every threshold is finite, in range, and that each leave threshold is looser
    /// than its enter threshold. Returns (table, key, message) of the first problem.
    pub fn validate(&self) -> Result<(), (&'static str, &'static str, String)> {
        let f = &self.filter;
        if f.window == 0 || f.window > MAX_FILTER_WINDOW {
            return Err((
                "filter",
                "window",
                format!(
                    "must be between 1 and {MAX_FILTER_WINDOW}, got {}",
                    f.window
                ),
            ));
        }
        distance("filter", "reset_jump_m", f.reset_jump_m)?;
        if f.reset_jump_m <= 0.0 {
            return Err(("filter", "reset_jump_m", "must be positive".to_string()));
        }

        let o = &self.is_occupying_spot;
        const OCC: &str = "is_occupying_spot";
        non_negative_distance(OCC, "height_enter_m", o.height_enter_m)?;
        non_negative_distance(OCC, "height_leave_m", o.height_leave_m)?;
        looser_above(
            OCC,
            "height_leave_m",
            o.height_leave_m,
            "height_enter_m",
            o.height_enter_m,
        )?;
        distance(OCC, "inside_enter_m", o.inside_enter_m)?;
        distance(OCC, "inside_leave_m", o.inside_leave_m)?;
        looser_below(
            OCC,
            "inside_leave_m",
            o.inside_leave_m,
            "inside_enter_m",
            o.inside_enter_m,
        )?;
        dwell(OCC, o.dwell_s)?;

        let s = &self.is_stacked_on;
        const STK: &str = "is_stacked_on";
        non_negative_distance(STK, "height_enter_m", s.height_enter_m)?;
        non_negative_distance(STK, "height_leave_m", s.height_leave_m)?;
        looser_above(
            STK,
            "height_leave_m",
            s.height_leave_m,
            "height_enter_m",
            s.height_enter_m,
        )?;
        distance(STK, "overlap_enter_m", s.overlap_enter_m)?;
        distance(STK, "overlap_leave_m", s.overlap_leave_m)?;
        looser_below(
            STK,
            "overlap_leave_m",
            s.overlap_leave_m,
            "overlap_enter_m",
            s.overlap_enter_m,
        )?;
        dwell(STK, s.dwell_s)?;

        let h = &self.is_holding;
        const HLD: &str = "is_holding";
        distance(HLD, "grasp_enter_m", h.grasp_enter_m)?;
        distance(HLD, "grasp_leave_m", h.grasp_leave_m)?;
        looser_above(
            HLD,
            "grasp_leave_m",
            h.grasp_leave_m,
            "grasp_enter_m",
            h.grasp_enter_m,
        )?;
        dwell(HLD, h.dwell_s)?;
        Ok(())
    }
}

impl FilterConfig {
    pub fn builtin() -> Self {
        FilterConfig {
            window: 8,
            reset_jump_m: 0.03,
            upright_prior: true,
            support_prior: true,
        }
    }
}

impl OccupyingSpotConfig {
    pub fn builtin() -> Self {
        OccupyingSpotConfig {
            height_enter_m: 0.020,
            height_leave_m: 0.035,
            inside_enter_m: 0.0,
            inside_leave_m: -0.010,
            dwell_s: 0.1,
        }
    }
}

impl StackedOnConfig {
    pub fn builtin() -> Self {
        StackedOnConfig {
            height_enter_m: 0.020,
            height_leave_m: 0.035,
            overlap_enter_m: 0.010,
            overlap_leave_m: 0.005,
            dwell_s: 0.1,
        }
    }
}

impl HoldingConfig {
    pub fn builtin() -> Self {
        HoldingConfig {
            grasp_enter_m: 0.010,
            grasp_leave_m: 0.030,
            dwell_s: 0.0,
        }
    }
}

type Check = Result<(), (&'static str, &'static str, String)>;

fn distance(table: &'static str, key: &'static str, value: f64) -> Check {
    if !value.is_finite() {
        return Err((
            table,
            key,
            format!("must be a finite number of metres, got {value}"),
        ));
    }
    if value.abs() > MAX_THRESHOLD_M {
        return Err((
            table,
            key,
            format!("must be within ±{MAX_THRESHOLD_M} m, got {value}"),
        ));
    }
    Ok(())
}

fn non_negative_distance(table: &'static str, key: &'static str, value: f64) -> Check {
    distance(table, key, value)?;
    if value < 0.0 {
        return Err((table, key, format!("must not be negative, got {value}")));
    }
    Ok(())
}

fn dwell(table: &'static str, value: f64) -> Check {
    if !value.is_finite() || !(0.0..=MAX_DWELL_S).contains(&value) {
        return Err((
            table,
            "dwell_s",
            format!("must be between 0 and {MAX_DWELL_S} seconds, got {value}"),
        ));
    }
    Ok(())
}

/// For an "at most" measure: the leave threshold must not be below the enter threshold.
fn looser_above(
    table: &'static str,
    leave_key: &'static str,
    leave: f64,
    enter_key: &'static str,
    enter: f64,
) -> Check {
    if leave < enter {
        return Err((
            table,
            leave_key,
            format!("must be at least {enter_key} ({enter}) so that leaving is looser than entering, got {leave}"),
        ));
    }
    Ok(())
}

/// For an "at least" measure: the leave threshold must not be above the enter threshold.
fn looser_below(
    table: &'static str,
    leave_key: &'static str,
    leave: f64,
    enter_key: &'static str,
    enter: f64,
) -> Check {
    if leave > enter {
        return Err((
            table,
            leave_key,
            format!("must be at most {enter_key} ({enter}) so that leaving is looser than entering, got {leave}"),
        ));
    }
    Ok(())
}

/// 1-based line of a byte offset.
fn line_of_offset(text: &str, offset: usize) -> usize {
    let end = offset.min(text.len());
    text.as_bytes()[..end]
        .iter()
        .filter(|b| **b == b'\n')
        .count()
        + 1
}

/// Strips a trailing `# comment` (thresholds files hold no strings with `#`) and whitespace.
fn strip_comment(line: &str) -> &str {
    line.split('#').next().unwrap_or("").trim()
}

/// `[table]` → `table` for a table header line.
fn table_header(line: &str) -> Option<&str> {
    let line = strip_comment(line);
    line.strip_prefix('[')
        .and_then(|rest| rest.strip_suffix(']'))
        .map(str::trim)
}

/// The dotted field named on a line (table of the enclosing header + key), if the line is a
/// key/value pair or a table header.
fn field_on_line(text: &str, line_number: usize) -> Option<String> {
    let mut table = String::new();
    for (index, line) in text.lines().enumerate() {
        if let Some(name) = table_header(line) {
            table = name.to_string();
        }
        if index + 1 == line_number {
            if table_header(line).is_some() {
                return Some(table);
            }
            let key = strip_comment(line).split('=').next()?.trim();
            if key.is_empty() {
                return (!table.is_empty()).then_some(table);
            }
            return Some(if table.is_empty() {
                key.to_string()
            } else {
                format!("{table}.{key}")
            });
        }
    }
    None
}

/// The line where `key` is set inside `[table]` (or as `table.key` at top level).
fn find_key_line(text: &str, table: &str, key: &str) -> Option<usize> {
    let dotted = format!("{table}.{key}");
    let mut current = String::new();
    for (index, line) in text.lines().enumerate() {
        if let Some(name) = table_header(line) {
            current = name.to_string();
            continue;
        }
        let Some(lhs) = strip_comment(line).split('=').next() else {
            continue;
        };
        let lhs = lhs.trim();
        let in_table = current == table && lhs == key;
        let top_level_dotted = current.is_empty() && lhs == dotted;
        if in_table || top_level_dotted {
            return Some(index + 1);
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn embedded_defaults_parse_and_equal_the_builtin_values() {
        let parsed = NetworkConfig::from_toml_str(DEFAULT_TOML, "default.toml")
            .expect("embedded default.toml must parse");
        assert_eq!(parsed, NetworkConfig::builtin());
        assert_eq!(NetworkConfig::default(), NetworkConfig::builtin());
    }

    #[test]
    fn every_default_leave_threshold_is_looser_than_its_enter_threshold() {
        let c = NetworkConfig::builtin();
        assert!(c.is_occupying_spot.height_leave_m > c.is_occupying_spot.height_enter_m);
        assert!(c.is_occupying_spot.inside_leave_m < c.is_occupying_spot.inside_enter_m);
        assert!(c.is_stacked_on.height_leave_m > c.is_stacked_on.height_enter_m);
        assert!(c.is_stacked_on.overlap_leave_m < c.is_stacked_on.overlap_enter_m);
        assert!(c.is_holding.grasp_leave_m > c.is_holding.grasp_enter_m);
    }

    #[test]
    fn missing_fields_take_the_defaults() {
        let text = "hysteresis = false\n[is_stacked_on]\ndwell_s = 0.5\n";
        let c = NetworkConfig::from_toml_str(text, "x.toml").expect("valid");
        assert!(!c.hysteresis);
        assert_eq!(c.is_stacked_on.dwell_s, 0.5);
        assert_eq!(
            c.is_stacked_on.height_enter_m,
            StackedOnConfig::builtin().height_enter_m
        );
        assert_eq!(c.is_holding, HoldingConfig::builtin());
        assert_eq!(
            NetworkConfig::from_toml_str("", "empty.toml"),
            Ok(NetworkConfig::builtin())
        );
    }

    #[test]
    fn unknown_field_is_reported_with_source_line_and_field() {
        let text = "hysteresis = true\n\n[is_stacked_on]\ndwell_s = 0.1\nheight_entre_m = 0.02\n";
        let err = NetworkConfig::from_toml_str(text, "cell.toml").expect_err("unknown field");
        let Error::Config {
            source_name,
            line,
            field,
            message,
        } = &err;
        assert_eq!(source_name, "cell.toml");
        assert_eq!(*line, Some(5));
        assert_eq!(field, "is_stacked_on.height_entre_m");
        assert!(message.contains("height_entre_m"), "{message}");
        assert!(err
            .to_string()
            .starts_with("cell.toml:5: is_stacked_on.height_entre_m: "));
    }

    #[test]
    fn wrong_type_is_reported_with_its_line() {
        let text = "[is_holding]\ngrasp_enter_m = \"ten\"\n";
        let err = NetworkConfig::from_toml_str(text, "c.toml").expect_err("mistyped");
        let Error::Config { line, field, .. } = &err;
        assert_eq!(*line, Some(2));
        assert_eq!(field, "is_holding.grasp_enter_m");
    }

    #[test]
    fn syntax_error_is_reported_with_its_line() {
        let text = "hysteresis = true\n[is_holding\n";
        let err = NetworkConfig::from_toml_str(text, "c.toml").expect_err("bad syntax");
        let Error::Config { line, .. } = &err;
        assert_eq!(*line, Some(2));
    }

    #[test]
    fn leave_stricter_than_enter_is_rejected_naming_the_field() {
        let text = "[is_occupying_spot]\n# comment\nheight_enter_m = 0.03\nheight_leave_m = 0.02\n";
        let err = NetworkConfig::from_toml_str(text, "c.toml").expect_err("inverted band");
        let Error::Config {
            line,
            field,
            message,
            ..
        } = &err;
        assert_eq!(*line, Some(4));
        assert_eq!(field, "is_occupying_spot.height_leave_m");
        assert!(message.contains("looser"), "{message}");

        let text = "[is_stacked_on]\noverlap_leave_m = 0.02\n";
        let err = NetworkConfig::from_toml_str(text, "c.toml").expect_err("inverted band");
        let Error::Config { line, field, .. } = &err;
        assert_eq!(
            (*line, field.as_str()),
            (Some(2), "is_stacked_on.overlap_leave_m")
        );
    }

    #[test]
    fn out_of_range_values_are_rejected() {
        for (text, field) in [
            ("[filter]\nwindow = 0\n", "filter.window"),
            ("[filter]\nwindow = 1000\n", "filter.window"),
            ("[filter]\nreset_jump_m = 0.0\n", "filter.reset_jump_m"),
            ("[is_holding]\ndwell_s = -1.0\n", "is_holding.dwell_s"),
            (
                "[is_holding]\ngrasp_leave_m = 1e9\n",
                "is_holding.grasp_leave_m",
            ),
            (
                "[is_holding]\ngrasp_leave_m = nan\n",
                "is_holding.grasp_leave_m",
            ),
            (
                "is_stacked_on.height_enter_m = -0.01\n",
                "is_stacked_on.height_enter_m",
            ),
        ] {
            let err = NetworkConfig::from_toml_str(text, "c.toml").expect_err(text);
            let Error::Config {
                line, field: got, ..
            } = &err;
            assert_eq!(got, field, "{text}");
            assert!(line.is_some(), "{text}: {err}");
        }
    }

    #[test]
    fn validation_error_points_at_the_line_in_the_text_or_none() {
        // Shrinking the leave threshold below the default enter threshold: the enter value is
        // not in the text, the leave value is, so the error points at the leave line.
        let text = "[is_holding]\ngrasp_leave_m = 0.001\n";
        let err = NetworkConfig::from_toml_str(text, "c.toml").expect_err("inverted band");
        assert_eq!(err.to_string().split(':').nth(1), Some("2"));
        // A field validated against a value absent from the text reports no line.
        assert_eq!(find_key_line("", "is_holding", "grasp_leave_m"), None);
    }

    #[test]
    fn serialized_builtin_round_trips_through_serde() {
        // toml is built with parsing only; round-trip through serde's value model instead.
        let value = toml::Value::try_from(NetworkConfig::builtin()).expect("serializable");
        let back: NetworkConfig = value.try_into().expect("deserializable");
        assert_eq!(back, NetworkConfig::builtin());
    }
}
