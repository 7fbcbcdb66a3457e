//! Located diagnostics shared by every crate: one field-error type and one TOML field locator.
//!
//! Every configuration or file a crate validates reports its problems as a [`FieldError`],
//! displayed `FILE:LINE: field: message` (the parts that are unknown left out), so that a user
//! jumps to the place whatever crate found the problem. The locator ([`line_of_field`],
//! [`field_on_line`]) reads the TOML text itself: the values were already parsed, only their
//! lines are wanted, and a field left to its default has none.

pub mod defaults;

pub use defaults::Defaults;

/// A value of a configuration or input file that does not parse or does not make sense.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FieldError {
    /// The file name (or another label) the text came from; `None` for a value built in code.
    pub source: Option<String>,
    /// 1-based line of the field in that text, when it is there.
    pub line: Option<usize>,
    /// Dotted path of the field (`network.is_stacked_on.dwell_s`); empty when the problem is
    /// about no field (a syntax error before any key).
    pub field: String,
    /// What is wrong and what is allowed.
    pub message: String,
}

impl FieldError {
    /// A problem with `field`, not yet placed in a text.
    pub fn new(field: impl Into<String>, message: impl Into<String>) -> FieldError {
        FieldError {
            source: None,
            line: None,
            field: field.into(),
            message: message.into(),
        }
    }

    /// The same problem one table down: `within("drl")` turns `gripper.output` into
    /// `drl.gripper.output`.
    pub fn within(mut self, table: &str) -> FieldError {
        self.field = match (table.is_empty(), self.field.is_empty()) {
            (true, _) => self.field,
            (false, true) => table.to_string(),
            (false, false) => format!("{table}.{}", self.field),
        };
        self
    }

    /// Places the problem in `text` read from `source`: the line where its field (or the
    /// nearest enclosing table) is set, if any.
    pub fn located(mut self, text: &str, source: &str) -> FieldError {
        self.source = Some(source.to_string());
        if self.line.is_none() {
            self.line = line_of_field(text, &self.field);
        }
        self
    }

    /// A parser's error at byte `offset` of `text` (if the parser knows it): its line, and
    /// the field set on that line.
    pub fn at_offset(
        text: &str,
        source: &str,
        offset: Option<usize>,
        message: impl Into<String>,
    ) -> FieldError {
        let line = offset.map(|o| line_of_offset(text, o));
        FieldError {
            source: Some(source.to_string()),
            line,
            field: line
                .and_then(|l| field_on_line(text, l))
                .unwrap_or_default(),
            message: message.into(),
        }
    }
}

impl std::fmt::Display for FieldError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if let Some(source) = &self.source {
            write!(f, "{source}:")?;
            if let Some(line) = self.line {
                write!(f, "{line}:")?;
            }
            write!(f, " ")?;
        }
        if !self.field.is_empty() {
            write!(f, "{}: ", self.field)?;
        }
        write!(f, "{}", self.message)
    }
}

impl std::error::Error for FieldError {}

/// 1-based line of a byte offset (offsets past the end count as the last line).
pub fn line_of_offset(text: &str, offset: usize) -> usize {
    let end = offset.min(text.len());
    1 + text.as_bytes()[..end]
        .iter()
        .filter(|&&b| b == b'\n')
        .count()
}

/// A line without its `# comment` and surrounding whitespace. Quoted `#` are kept: a comment
/// starts at the first `#` outside a string.
fn strip_comment(line: &str) -> &str {
    let mut quote = None;
    for (index, c) in line.char_indices() {
        match (quote, c) {
            (None, '"' | '\'') => quote = Some(c),
            (Some(q), _) if c == q => quote = None,
            (None, '#') => return line[..index].trim(),
            _ => {}
        }
    }
    line.trim()
}

/// A table header line: `[a.b]` → (`a.b`, false), `[[a.b]]` → (`a.b`, true).
fn table_header(line: &str) -> Option<(String, bool)> {
    let line = strip_comment(line);
    let inner = line.strip_prefix('[')?.strip_suffix(']')?;
    match inner.strip_prefix('[').and_then(|i| i.strip_suffix(']')) {
        Some(array) => Some((dotted(array), true)),
        None => Some((dotted(inner), false)),
    }
}

/// Table names as a reader of the text sees them: the `k`-th `[[a]]` element is `a[k]`
/// (0-based), as validators name it.
#[derive(Default)]
struct Tables {
    current: String,
    elements: std::collections::BTreeMap<String, usize>,
}

impl Tables {
    /// Enters the table of a header line; `false` for any other line.
    fn enter(&mut self, line: &str) -> bool {
        let Some((name, array)) = table_header(line) else {
            return false;
        };
        self.current = if array {
            let count = self.elements.entry(name.clone()).or_insert(0);
            *count += 1;
            format!("{name}[{}]", *count - 1)
        } else {
            name
        };
        true
    }
}

/// Whether `field` is `path` or lies inside it (`path.x`, `path[0]`).
fn within(field: &str, path: &str) -> bool {
    field == path
        || field
            .strip_prefix(path)
            .is_some_and(|rest| rest.starts_with('.') || rest.starts_with('['))
}

/// A key or table name with the blanks around its dots removed (`a . b` → `a.b`).
fn dotted(name: &str) -> String {
    name.split('.')
        .map(|part| part.trim().trim_matches('"'))
        .collect::<Vec<_>>()
        .join(".")
}

/// The key set on a key/value line, dotted as written.
fn key_of(line: &str) -> Option<String> {
    let line = strip_comment(line);
    let (key, _) = line.split_once('=')?;
    let key = key.trim();
    (!key.is_empty() && !key.starts_with('[')).then(|| dotted(key))
}

fn join(table: &str, key: &str) -> String {
    if table.is_empty() {
        key.to_string()
    } else {
        format!("{table}.{key}")
    }
}

/// The dotted field named on `line` (1-based): the key of a key/value line within its table,
/// or the table of a header or blank line; `None` before any table or key.
pub fn field_on_line(text: &str, line: usize) -> Option<String> {
    let mut tables = Tables::default();
    for (index, raw) in text.lines().enumerate() {
        let header = tables.enter(raw);
        if index + 1 == line {
            if header {
                return Some(tables.current);
            }
            return match key_of(raw) {
                Some(key) => Some(join(&tables.current, &key)),
                None => (!tables.current.is_empty()).then_some(tables.current),
            };
        }
    }
    None
}

/// The 1-based line where the dotted `field` is set in `text` (or the key whose inline table
/// or array holds it: `spots[1].pose.q` in `pose = { p = …, q = … }` of the second
/// `[[spots]]`), or else the header of the deepest table enclosing it (`network.filter` for
/// `network.filter.window` when the window keeps its default); `None` when neither is in the
/// text.
pub fn line_of_field(text: &str, field: &str) -> Option<usize> {
    let mut tables = Tables::default();
    let mut enclosing: Option<(usize, usize)> = None;
    for (index, raw) in text.lines().enumerate() {
        if tables.enter(raw) {
            let depth = tables.current.len();
            if within(field, &tables.current) && enclosing.is_none_or(|(d, _)| depth > d) {
                enclosing = Some((depth, index + 1));
            }
            continue;
        }
        if let Some(key) = key_of(raw) {
            if within(field, &join(&tables.current, &key)) {
                return Some(index + 1);
            }
        }
    }
    enclosing.map(|(_, line)| line)
}

#[cfg(test)]
mod tests {
    use super::*;

    const TEXT: &str = "\
# a comment with [brackets] and x = 1
top = 1
[network]
hysteresis = true # trailing comment
[network.filter]
window = 8
[drl.gripper]
valve = \"#bistable\"
";

    #[test]
    fn a_field_is_found_where_it_is_set() {
        assert_eq!(line_of_field(TEXT, "top"), Some(2));
        assert_eq!(line_of_field(TEXT, "network.hysteresis"), Some(4));
        assert_eq!(line_of_field(TEXT, "network.filter.window"), Some(6));
        assert_eq!(line_of_field(TEXT, "drl.gripper.valve"), Some(8));
    }

    #[test]
    fn a_field_left_out_points_at_its_deepest_table_or_nowhere() {
        assert_eq!(line_of_field(TEXT, "network.filter.reset_jump_m"), Some(5));
        assert_eq!(line_of_field(TEXT, "network.is_holding.dwell_s"), Some(3));
        assert_eq!(line_of_field(TEXT, "drl.gripper"), Some(7));
        assert_eq!(line_of_field(TEXT, "networks.x"), None);
        assert_eq!(line_of_field(TEXT, "plausibility.table_z_m"), None);
        assert_eq!(line_of_field("", "a.b"), None);
    }

    #[test]
    fn dotted_keys_and_spaced_headers_are_read() {
        let text = "network.is_stacked_on.dwell_s = 1\n[ drl . gripper ]\noutput = 3\n";
        assert_eq!(
            line_of_field(text, "network.is_stacked_on.dwell_s"),
            Some(1)
        );
        assert_eq!(line_of_field(text, "drl.gripper.output"), Some(3));
    }

    #[test]
    fn the_field_on_a_line_is_dotted_from_its_table() {
        assert_eq!(field_on_line(TEXT, 1), None);
        assert_eq!(field_on_line(TEXT, 2).as_deref(), Some("top"));
        assert_eq!(field_on_line(TEXT, 3).as_deref(), Some("network"));
        assert_eq!(
            field_on_line(TEXT, 4).as_deref(),
            Some("network.hysteresis")
        );
        assert_eq!(field_on_line(TEXT, 8).as_deref(), Some("drl.gripper.valve"));
        assert_eq!(field_on_line(TEXT, 99), None);
    }

    #[test]
    fn array_elements_and_inline_values_are_found() {
        let text = "\
[table]
size_m = [1.0, 2.0]
[[spots]]
id = \"a\"
[[spots]]
id = \"b\"
pose = { p = [0.0, 0.0, 0.0], q = [0.0, 0.0, 0.0, 1.0] }
";
        assert_eq!(line_of_field(text, "table.size_m[1]"), Some(2));
        assert_eq!(line_of_field(text, "spots[0].id"), Some(4));
        assert_eq!(line_of_field(text, "spots[1].pose.q"), Some(7));
        assert_eq!(line_of_field(text, "spots[1].size_m"), Some(5));
        assert_eq!(line_of_field(text, "spots[2].id"), None);
        assert_eq!(line_of_field(text, "table.size"), Some(1));
        assert_eq!(field_on_line(text, 6).as_deref(), Some("spots[1].id"));
    }

    #[test]
    fn lines_of_offsets_count_from_one() {
        assert_eq!(line_of_offset("a\nb\nc", 0), 1);
        assert_eq!(line_of_offset("a\nb\nc", 2), 2);
        assert_eq!(line_of_offset("a\nb\nc", 1000), 3);
    }

    #[test]
    fn display_leaves_out_what_is_unknown() {
        let e = FieldError::new("gripper.output", "must be 1..=6").within("drl");
        assert_eq!(e.to_string(), "drl.gripper.output: must be 1..=6");
        let e = e.located("[drl.gripper]\noutput = 9\n", "site.toml");
        assert_eq!(
            e.to_string(),
            "site.toml:2: drl.gripper.output: must be 1..=6"
        );
        let e = FieldError::new("x", "bad").located("", "empty.toml");
        assert_eq!(e.to_string(), "empty.toml: x: bad");
        let e = FieldError::at_offset("[a\n", "s.toml", Some(2), "unclosed table");
        assert_eq!(e.to_string(), "s.toml:1: unclosed table");
        let e = FieldError::new("", "bad").within("drl");
        assert_eq!(e.field, "drl");
    }

    #[test]
    fn a_parser_offset_names_the_field_on_its_line() {
        let text = "[network.is_holding]\ngrasp_enter_m = \"ten\"\n";
        let e = FieldError::at_offset(text, "c.toml", Some(25), "invalid type");
        assert_eq!(e.line, Some(2));
        assert_eq!(e.field, "network.is_holding.grasp_enter_m");
    }
}
