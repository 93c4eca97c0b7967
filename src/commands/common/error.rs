//! The error of a failed command: bad input (exit status 2) or a failure while working (exit
//! status 1), and the message `main` reports for it.

/// A failed command: bad input (exit status 2) or a failure while working (exit status 1).
#[derive(Debug)]
pub enum CommandError {
    Input(anyhow::Error),
    Runtime(anyhow::Error),
}

impl CommandError {
    pub fn exit_code(&self) -> i32 {
        match self {
            CommandError::Input(_) => 2,
            CommandError::Runtime(_) => 1,
        }
    }

    pub fn input(e: impl Into<anyhow::Error>) -> Self {
        CommandError::Input(e.into())
    }

    pub fn runtime(e: impl Into<anyhow::Error>) -> Self {
        CommandError::Runtime(e.into())
    }
}

impl std::fmt::Display for CommandError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let (CommandError::Input(e) | CommandError::Runtime(e)) = self;
        if f.alternate() {
            write!(f, "{e:#}")
        } else {
            write!(f, "{e}")
        }
    }
}

/// The message of a failed command: the error and its causes, each cause once (a cause whose
/// text the message already holds, such as an OS error a file error quotes, is not repeated),
/// numbers as the error wrote them.
pub fn message(e: &CommandError) -> String {
    let (CommandError::Input(e) | CommandError::Runtime(e)) = e;
    let mut text = e.to_string();
    for cause in e.chain().skip(1) {
        let c = cause.to_string();
        if !text.contains(&c) {
            text.push_str(": ");
            text.push_str(&c);
        }
    }
    text
}

/// An input error about `flag` (or a scenario key): `FLAG: E`.
pub fn bad(flag: &str, e: impl std::fmt::Display) -> CommandError {
    CommandError::input(anyhow::anyhow!("{flag}: {e}"))
}
