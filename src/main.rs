//! The `hopsim` command line: parses arguments ([`cli`]) and runs a command ([`commands`]).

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
