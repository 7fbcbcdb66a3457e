//! The PDDL language alone: syntax tree, parser with positions, printer.

pub mod ast;
mod error;
mod parser;
mod printer;

pub use ast::*;
pub use error::Error;
pub use parser::{parse_domain, parse_problem, parse_problem_for_domain};
pub use printer::{print_domain, print_problem};
