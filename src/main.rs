//! The `hopsim` command line: parses arguments ([`cli`]) and runs a command ([`commands`]).

// `!(x > 0.0)` is used on purpose: it rejects NaN along with non-positive values.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

mod cli;
mod commands;

use clap::Parser;

fn main() {
    let cli = cli::Cli::parse();
    if let Err(e) = cli::execute(cli) {
        eprintln!("error: {e:#}");
        std::process::exit(e.exit_code());
    }
}
