//! The semskill command line.
fn main() {}
