//! The `shape-terra` command-line tool.
fn main() {}
