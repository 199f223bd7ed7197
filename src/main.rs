//! The `secc` command line.
fn main() {}
