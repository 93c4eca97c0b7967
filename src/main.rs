//! The `hopsim` command line: parses the arguments ([`cli`]), converts them into the options of
//! the command they name and runs it ([`commands`]), then reports its error and exit status.

// `!(x > 0.0)` is used on purpose: it rejects NaN along with non-positive values.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

mod cli;
mod commands;

use clap::Parser;
use cli::Command;
use commands::common::error::{message, CommandError};
use commands::common::output::finish_stdout;
use hopsim::export::cut_text;
use std::io::Write;

fn main() {
    let cli = match cli::Cli::try_parse() {
        Ok(cli) => cli,
        // A long argument quoted whole would make a message as long: cut what clap quotes.
        Err(e) if e.use_stderr() && e.to_string().len() > LONG_MESSAGE => {
            let _ = write!(std::io::stderr().lock(), "{}", cut_quoted(&e.to_string()));
            std::process::exit(e.exit_code());
        }
        Err(e) => e.exit(),
    };
    let result = dispatch(cli.command);
    // What the command printed, flushed; a closed pipe ends the program quietly.
    let stdout = finish_stdout();
    let code = match (result, stdout) {
        (Err(e), _) => {
            report(&message(&e));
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

/// Runs the command of a parsed command line with its options.
fn dispatch(command: Command) -> Result<(), CommandError> {
    match command {
        Command::Run(a) => commands::run::execute(a.into()),
        Command::Solve(a) => commands::solve::execute(a.into()),
        Command::Paper(a) => commands::paper::execute(a.into()),
        Command::FixedPoints(a) => commands::fixed_points::execute(a.into()),
        Command::ReturnMap(a) => commands::return_map::execute(a.into()),
        Command::Stability(a) => commands::stability::execute(a.into()),
        Command::Validity(a) => commands::validity::execute(a.into()),
        Command::Basin(a) => commands::basin::execute(a.into()),
        Command::Viability(a) => commands::viability::execute(a.into()),
        Command::Continuation(a) => commands::continuation::execute(a.into()),
        Command::Plot(a) => commands::plot::execute(a.into()),
        Command::Sweep(a) => commands::sweep::execute(a.into()),
        Command::Merge(a) => commands::merge::execute(a.into()),
    }
}

/// Prints `error: MESSAGE` on stderr, ignoring a closed or failing stderr (there is nowhere
/// left to report that).
fn report(message: &str) {
    let _ = writeln!(std::io::stderr().lock(), "error: {message}");
}

/// Length of a command-line error beyond which its quoted pieces are cut.
const LONG_MESSAGE: usize = 1000;

/// `text` with every piece between single quotes cut as [`cut_text`] cuts user text.
fn cut_quoted(text: &str) -> String {
    let mut out = String::with_capacity(text.len().min(4 * LONG_MESSAGE));
    let mut rest = text;
    while let Some(open) = rest.find('\'') {
        let Some(len) = rest[open + 1..].find('\'') else {
            break;
        };
        let close = open + 1 + len;
        out.push_str(&rest[..=open]);
        out.push_str(&cut_text(&rest[open + 1..close]));
        out.push('\'');
        rest = &rest[close + 1..];
    }
    out.push_str(&cut_text_lines(rest));
    out
}

/// The unquoted rest of a message, each line cut as [`cut_text`] cuts user text when it is
/// over [`LONG_MESSAGE`] characters.
fn cut_text_lines(text: &str) -> String {
    text.split_inclusive('\n')
        .map(|l| {
            if l.len() > LONG_MESSAGE {
                cut_text(l).into_owned() + "\n"
            } else {
                l.to_string()
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quoted_pieces_of_a_long_message_are_cut() {
        let long = "x".repeat(5000);
        let msg =
            format!("error: invalid value '{long}' for '--vx <VX>': bad\n\ntip: '-- {long}'\n");
        let cut = cut_quoted(&msg);
        assert!(cut.len() < 400, "{cut}");
        assert!(cut.contains("for '--vx <VX>': bad\n"), "{cut}");
        assert!(cut.contains("(4920 more characters)'"), "{cut}");
        assert_eq!(cut_quoted("a 'b' c\n"), "a 'b' c\n");
    }
}
