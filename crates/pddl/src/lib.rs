//! The PDDL language alone: syntax tree, parser with positions, printer.

pub mod ast;

pub use ast::*;
