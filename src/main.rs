//! The `hopsim` command line: parses arguments ([`cli`]) and runs a command ([`commands`]).

// `!(x > 0.0)` is used on purpose: it rejects NaN along with non-positive values.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

mod cli;
mod commands;

use clap::Parser;
use std::io::Write;

fn main() {
    let cli = cli::Cli::parse();
    let result = cli::execute(cli);
    // What the command printed, flushed; a closed pipe ends the program quietly.
    let stdout = commands::finish_stdout();
    let code = match (result, stdout) {
        (Err(e), _) => {
            report(&cli::message(&e));
            e.exit_code()
        }
        (Ok(()), Err(e)) if e.kind() == std::io::ErrorKind::BrokenPipe => 0,
        (Ok(()), Err(e)) => {
            report(&format!("cannot write to standard output: {e}"));
            1
        }
        (Ok(()), Ok(())) => 0,
    };
    std::process::exit(code);
}

/// Prints `error: MESSAGE` on stderr, ignoring a closed or failing stderr (there is nowhere
/// left to report that).
fn report(message: &str) {
    let _ = writeln!(std::io::stderr().lock(), "error: {message}");
}
