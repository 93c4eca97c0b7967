//! The `hopsim` command line: parses arguments and hands them to [`hopsim::cli`].

use clap::Parser;

fn main() {
    let cli = hopsim::cli::Cli::parse();
    if let Err(e) = hopsim::cli::execute(cli) {
        eprintln!("error: {e:#}");
        std::process::exit(e.exit_code());
    }
}
