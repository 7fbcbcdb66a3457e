//! Exit codes and the error plumbing that maps every failure to exactly one of them.

use std::fmt;

/// The documented exit codes (docs/exit-codes.md).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Code {
    Success = 0,
    Internal = 1,
    BadInput = 2,
    InvalidPlan = 3,
    Unsolvable = 11,
    LimitReached = 12,
}

/// A failed command: the exit code and the message for stderr.
pub struct Failure {
    pub code: Code,
    pub error: anyhow::Error,
}

impl fmt::Debug for Failure {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{:?}: {:#}", self.code, self.error)
    }
}

impl From<anyhow::Error> for Failure {
    /// Errors not classified otherwise are internal (exit 1).
    fn from(error: anyhow::Error) -> Failure {
        Failure {
            code: Code::Internal,
            error,
        }
    }
}

impl Failure {
    /// Prints the failure on stderr; an internal one asks for a report (it is a bug).
    pub fn report(&self) {
        if self.code == Code::Internal {
            eprintln!(
                "semskill: internal error: {:#} (a bug in semskill: please report it)",
                self.error
            );
        } else {
            eprintln!("semskill: error: {:#}", self.error);
        }
    }
}

pub type CmdResult<T = Code> = Result<T, Failure>;

/// Marks an error as the user's input being bad (exit 2).
pub trait OrBadInput<T> {
    fn or_bad_input(self) -> CmdResult<T>;
}

impl<T, E: Into<anyhow::Error>> OrBadInput<T> for Result<T, E> {
    fn or_bad_input(self) -> CmdResult<T> {
        self.map_err(|e| Failure {
            code: Code::BadInput,
            error: e.into(),
        })
    }
}

/// A bad-input failure from a message.
pub fn bad_input(message: impl fmt::Display) -> Failure {
    Failure {
        code: Code::BadInput,
        error: anyhow::anyhow!("{message}"),
    }
}

/// An internal failure (exit 1): something semskill itself got wrong.
pub fn internal(message: impl fmt::Display) -> Failure {
    Failure {
        code: Code::Internal,
        error: anyhow::anyhow!("{message}"),
    }
}

/// A panic is a bug: after the standard message, exit 1 as documented (not Rust's 101).
pub fn exit_1_on_panic() {
    let standard = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        standard(info);
        eprintln!("semskill: internal error (a bug in semskill: please report it)");
        std::process::exit(Code::Internal as i32);
    }));
}
