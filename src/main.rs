//! The `pddl-forge` command line: parses arguments and hands off to the library.

fn main() {}
