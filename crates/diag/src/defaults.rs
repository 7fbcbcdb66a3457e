//! Defaults read once from an embedded file: the one place a section's default values live.
//!
//! A crate embeds its section's default TOML and parses it here on first use; its serde field
//! defaults (`#[serde(default = "...")]`, called only for a key a file leaves out) read the
//! parsed value, so the Rust defaults cannot drift from the file that `semskill config`
//! prints. Parsing the embedded file itself must need no default: a key missing from it
//! would ask for the value being parsed, which is refused with the key's name instead of
//! deadlocking.

use std::cell::RefCell;
use std::sync::OnceLock;

thread_local! {
    /// Names of the embedded files this thread is parsing now.
    static PARSING: RefCell<Vec<&'static str>> = const { RefCell::new(Vec::new()) };
}

/// The defaults of one section, parsed from its embedded file on first use.
pub struct Defaults<T: 'static> {
    /// The embedded file's name, for the message when it lacks a key.
    name: &'static str,
    parse: fn() -> T,
    cell: OnceLock<T>,
}

impl<T: 'static> Defaults<T> {
    /// `parse` reads the embedded file `name` (it may panic on a bad embedded file: that is a
    /// build of the program, not a user's input, and the owning crate's tests parse it).
    pub const fn new(name: &'static str, parse: fn() -> T) -> Defaults<T> {
        Defaults {
            name,
            parse,
            cell: OnceLock::new(),
        }
    }

    /// The parsed defaults; `field` names the key wanted, for the panic when the embedded
    /// file itself leaves it out.
    pub fn get(&self, field: &str) -> &T {
        if let Some(value) = self.cell.get() {
            return value;
        }
        let reentrant = PARSING.with(|p| p.borrow().contains(&self.name));
        assert!(!reentrant, "the embedded {} sets no `{field}`", self.name);
        PARSING.with(|p| p.borrow_mut().push(self.name));
        let value = self.cell.get_or_init(self.parse);
        PARSING.with(|p| p.borrow_mut().retain(|n| *n != self.name));
        value
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    static NUMBER: Defaults<u32> = Defaults::new("number.txt", || "42".parse().unwrap());

    #[test]
    fn parsed_once_and_shared() {
        assert_eq!(*NUMBER.get("n"), 42);
        assert!(std::ptr::eq(NUMBER.get("n"), NUMBER.get("m")));
    }

    static SELF_REFERENTIAL: Defaults<u32> =
        Defaults::new("loop.toml", || *SELF_REFERENTIAL.get("answer") + 1);

    #[test]
    #[should_panic(expected = "the embedded loop.toml sets no `answer`")]
    fn a_file_that_needs_its_own_defaults_is_named_not_deadlocked() {
        SELF_REFERENTIAL.get("start");
    }
}
