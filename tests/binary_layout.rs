//! The binary's modules depend one way: `main.rs` parses, converts and dispatches; `cli.rs`
//! holds the clap types and converts them into the commands' options; a command in
//! `src/commands/` uses `commands::common` and the library only, never the command line, `main`
//! or another command (and `common` uses no command). Each file under `src/commands/` is read
//! and every path through `crate::` or `super::` in it (use trees with their braces, paths in
//! expressions and in comments) is resolved to the module it names; `cli.rs` is checked not to
//! call a command's `execute`.

use std::path::{Path, PathBuf};

/// The source folder of the binary.
fn src() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("src")
}

/// Every `.rs` file under `dir`, recursively, sorted.
fn rust_files(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    for entry in std::fs::read_dir(dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display())) {
        let path = entry.unwrap().path();
        if path.is_dir() {
            out.extend(rust_files(&path));
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
    out.sort();
    out
}

/// The text with string and character literals blanked (each character a space, newlines
/// kept, so that offsets and lines stay), and a copy with the comments blanked too.
fn masks(text: &str) -> (Vec<char>, Vec<char>) {
    let s: Vec<char> = text.chars().collect();
    let mut literals = s.clone();
    let mut code = s.clone();
    let blank = |v: &mut Vec<char>, from: usize, to: usize| {
        for c in &mut v[from..to] {
            if *c != '\n' {
                *c = ' ';
            }
        }
    };
    let mut i = 0;
    while i < s.len() {
        let c = s[i];
        let next = s.get(i + 1).copied();
        if c == '/' && next == Some('/') {
            let end = (i..s.len()).find(|&j| s[j] == '\n').unwrap_or(s.len());
            blank(&mut code, i, end);
            i = end;
        } else if c == '/' && next == Some('*') {
            let (mut depth, mut j) = (1, i + 2);
            while j < s.len() && depth > 0 {
                if s[j] == '/' && s.get(j + 1) == Some(&'*') {
                    depth += 1;
                    j += 2;
                } else if s[j] == '*' && s.get(j + 1) == Some(&'/') {
                    depth -= 1;
                    j += 2;
                } else {
                    j += 1;
                }
            }
            blank(&mut code, i, j);
            i = j;
        } else if c == '"' || (c == 'r' && matches!(next, Some('"' | '#')) && raw_start(&s, i)) {
            // A string, raw (r"..", r#".."#) or not; b".." and br".." alike.
            let (mut j, hashes) = if c == 'r' {
                let h = (i + 1..s.len()).take_while(|&j| s[j] == '#').count();
                (i + 1 + h + 1, h)
            } else {
                (i + 1, usize::MAX)
            };
            while j < s.len() {
                if hashes == usize::MAX && s[j] == '\\' {
                    j += 2;
                    continue;
                }
                if s[j] == '"'
                    && (hashes == usize::MAX
                        || (j + 1..j + 1 + hashes).all(|k| s.get(k) == Some(&'#')))
                {
                    j += 1 + if hashes == usize::MAX { 0 } else { hashes };
                    break;
                }
                j += 1;
            }
            let j = j.min(s.len());
            blank(&mut literals, i, j);
            blank(&mut code, i, j);
            i = j;
        } else if c == '\'' {
            // A character literal ('x', '\n', '\''), or a lifetime ('a), left as it is.
            let end = if next == Some('\\') {
                (i + 3..s.len()).find(|&j| s[j] == '\'').map(|j| j + 1)
            } else if s.get(i + 2) == Some(&'\'') {
                Some(i + 3)
            } else {
                None
            };
            match end {
                Some(j) => {
                    blank(&mut literals, i, j);
                    blank(&mut code, i, j);
                    i = j;
                }
                None => i += 1,
            }
        } else {
            i += 1;
        }
    }
    (literals, code)
}

/// Whether the `r` at `i` starts a raw string (`r"`, `r#"`, `br"`; not a raw identifier
/// `r#name` or the end of an identifier).
fn raw_start(s: &[char], i: usize) -> bool {
    let before = if i > 0 { Some(s[i - 1]) } else { None };
    let before_b = before == Some('b') && (i < 2 || !is_ident(s[i - 2]));
    let hashes = (i + 1..s.len()).take_while(|&j| s[j] == '#').count();
    (before.is_none_or(|b| !is_ident(b)) || before_b) && s.get(i + 1 + hashes) == Some(&'"')
}

fn is_ident(c: char) -> bool {
    c.is_alphanumeric() || c == '_'
}

/// The inline modules (`mod NAME { .. }`) of the code: (name, offset of `{`, offset of `}`).
fn inline_modules(code: &[char]) -> Vec<(String, usize, usize)> {
    let mut out = Vec::new();
    let mut i = 0;
    while i + 3 < code.len() {
        let word_start = i == 0 || !is_ident(code[i - 1]);
        if word_start && code[i..i + 3] == ['m', 'o', 'd'] && code[i + 3].is_whitespace() {
            let mut j = i + 3;
            while j < code.len() && code[j].is_whitespace() {
                j += 1;
            }
            let name_start = j;
            while j < code.len() && is_ident(code[j]) {
                j += 1;
            }
            let name: String = code[name_start..j].iter().collect();
            while j < code.len() && code[j].is_whitespace() {
                j += 1;
            }
            if !name.is_empty() && code.get(j) == Some(&'{') {
                let mut depth = 0;
                let mut k = j;
                while k < code.len() {
                    match code[k] {
                        '{' => depth += 1,
                        '}' => {
                            depth -= 1;
                            if depth == 0 {
                                break;
                            }
                        }
                        _ => {}
                    }
                    k += 1;
                }
                out.push((name, j, k));
            }
            i = j;
        } else {
            i += 1;
        }
    }
    out
}

/// The paths of the use tree (or path) starting at `*i`: `a::b::{c, d::e}` gives `a::b::c` and
/// `a::b::d::e`; a glob is the segment `*`.
fn paths(s: &[char], i: &mut usize) -> Vec<Vec<String>> {
    let skip_ws = |i: &mut usize| {
        while *i < s.len() && s[*i].is_whitespace() {
            *i += 1;
        }
    };
    skip_ws(i);
    if *i >= s.len() {
        return vec![Vec::new()];
    }
    if s[*i] == '{' {
        *i += 1;
        let mut out = Vec::new();
        loop {
            skip_ws(i);
            if *i >= s.len() {
                break;
            }
            if s[*i] == '}' {
                *i += 1;
                break;
            }
            let before = *i;
            out.extend(paths(s, i));
            skip_ws(i);
            // Past the comma, or past what is not a path (so that the loop ends).
            if (*i < s.len() && s[*i] == ',') || *i == before {
                *i += 1;
            }
        }
        return out;
    }
    if s[*i] == '*' {
        *i += 1;
        return vec![vec!["*".to_string()]];
    }
    let start = *i;
    if s[*i] == '$' {
        *i += 1;
    }
    while *i < s.len() && is_ident(s[*i]) {
        *i += 1;
    }
    let segment: String = s[start..*i].iter().collect();
    if segment.is_empty() {
        return vec![Vec::new()];
    }
    let mut j = *i;
    skip_ws(&mut j);
    if j + 1 < s.len() && s[j] == ':' && s[j + 1] == ':' {
        *i = j + 2;
        paths(s, i)
            .into_iter()
            .map(|mut p| {
                p.insert(0, segment.clone());
                p
            })
            .collect()
    } else {
        vec![vec![segment]]
    }
}

/// The module path of the file `rel` (relative to `src/`): `commands/run.rs` is
/// `commands::run`, `commands/common/mod.rs` is `commands::common`.
fn module_of(rel: &Path) -> Vec<String> {
    let mut m: Vec<String> = rel
        .with_extension("")
        .components()
        .map(|c| c.as_os_str().to_string_lossy().into_owned())
        .collect();
    if m.last().is_some_and(|l| l == "mod") {
        m.pop();
    }
    m
}

/// What the file `rel` (relative to `src/`, under `commands/`) with the text `text` uses that
/// it must not: `(line, path as written, why)`.
fn violations(rel: &Path, text: &str) -> Vec<(usize, String, String)> {
    let module = module_of(rel);
    // The command this file belongs to (`run`, or `common` for the shared files).
    let own = module.get(1).cloned();
    let (literals, code) = masks(text);
    let mods = inline_modules(&code);
    let line_of = |offset: usize| 1 + literals[..offset].iter().filter(|&&c| c == '\n').count();
    let mut out = Vec::new();
    let mut i = 0;
    while i < literals.len() {
        let at = |w: &str| {
            let w: Vec<char> = w.chars().collect();
            literals[i..].starts_with(&w)
        };
        let boundary = i == 0 || !is_ident(literals[i - 1]);
        let starts = boundary && (at("crate::") || at("$crate::") || at("super::"));
        if !starts {
            i += 1;
            continue;
        }
        let start = i;
        let found = paths(&literals, &mut i);
        let written: String = literals[start..i]
            .iter()
            .collect::<String>()
            .split_whitespace()
            .collect::<Vec<_>>()
            .join(" ");
        // The module of the code at `start`: the file's, in the inline modules around it.
        let mut here = module.clone();
        for (name, open, close) in &mods {
            if *open < start && start < *close {
                here.push(name.clone());
            }
        }
        for p in found {
            let mut segments = p.into_iter().peekable();
            let mut target = match segments.peek().map(String::as_str) {
                Some("crate" | "$crate") => {
                    segments.next();
                    Vec::new()
                }
                _ => here.clone(),
            };
            let mut escapes = false;
            while segments.peek().is_some_and(|s| s == "super") {
                segments.next();
                escapes |= target.pop().is_none();
            }
            target.extend(segments);
            let why = if escapes {
                Some("a `super` beyond the crate root".to_string())
            } else if target.first().is_none_or(|t| t != "commands") {
                Some(format!(
                    "`{}` is the command line or main, not a command's to use",
                    target.first().map_or("the crate root", String::as_str)
                ))
            } else if target.len() < 2 {
                Some("the whole `commands` module, every command with it".to_string())
            } else if target[1] == "*" {
                Some("a glob of `commands`, every command with it".to_string())
            } else if target[1] == "common" || Some(&target[1]) == own.as_ref() {
                None
            } else {
                Some(format!("the command `{}`", target[1]))
            };
            if let Some(why) = why {
                out.push((line_of(start), written.clone(), why));
            }
        }
        i = i.max(start + 1);
    }
    out
}

/// The lines of `cli.rs` whose code (comments and strings aside) names `execute`.
fn cli_executes(text: &str) -> Vec<usize> {
    let (_, code) = masks(text);
    let code: String = code.into_iter().collect();
    code.lines()
        .enumerate()
        .filter(|(_, l)| {
            l.match_indices("execute").any(|(k, _)| {
                let before = l[..k].chars().next_back();
                let after = l[k + "execute".len()..].chars().next();
                before.is_none_or(|c| !is_ident(c)) && after.is_none_or(|c| !is_ident(c))
            })
        })
        .map(|(n, _)| n + 1)
        .collect()
}

#[test]
fn commands_use_only_common_and_the_library() {
    let root = src();
    let files = rust_files(&root.join("commands"));
    // Every command and the shared module are there to be checked.
    for f in [
        "mod.rs",
        "run/mod.rs",
        "plot.rs",
        "merge.rs",
        "common/mod.rs",
        "common/output.rs",
    ] {
        assert!(
            files.contains(&root.join("commands").join(f)),
            "src/commands/{f} missing from {files:?}"
        );
    }
    let mut found = Vec::new();
    for file in &files {
        let rel = file.strip_prefix(&root).unwrap();
        let text = std::fs::read_to_string(file).unwrap();
        for (line, path, why) in violations(rel, &text) {
            found.push(format!("src/{}:{line}: {path}: {why}", rel.display()));
        }
    }
    assert!(
        found.is_empty(),
        "a command may use `commands::common` and the library only:\n{}",
        found.join("\n")
    );
}

#[test]
fn cli_does_not_run_commands() {
    let text = std::fs::read_to_string(src().join("cli.rs")).unwrap();
    let lines = cli_executes(&text);
    assert!(
        lines.is_empty(),
        "src/cli.rs names `execute` on lines {lines:?}: dispatching the commands is main's"
    );
}

/// The checks find what they are for (so that they do not pass for want of looking).
#[test]
fn the_checks_catch_forbidden_uses() {
    let run = Path::new("commands/run.rs");
    let lines = |rel: &str, text: &str| -> Vec<usize> {
        violations(Path::new(rel), text)
            .into_iter()
            .map(|v| v.0)
            .collect()
    };
    let bad = "use crate::cli::RunArgs;\n\
               use super::stability::Bar;\n\
               use crate::commands::{common::error::CommandError, merge};\n\
               use crate::{cli, commands::plot};\n\
               fn f() { crate::main(); super::super::cli::x(); }\n\
               use super::*;\n\
               /// See [`super::sweep::Format`].\n\
               use super::{\n    common,\n    basin::Options,\n};\n";
    assert_eq!(
        lines("commands/run.rs", bad),
        [1, 2, 3, 4, 4, 5, 5, 6, 7, 8],
        "{:#?}",
        violations(run, bad)
    );
    let good = "use super::common::error::CommandError;\n\
                use crate::commands::common::{output::Outputs, style};\n\
                use crate::commands::run::Options;\n\
                use hopsim::plot;\n\
                fn f() { $crate::commands::common::output::emit(x); let s = \"crate::cli\"; }\n\
                // a comment about the `run` and `plot` commands\n\
                #[cfg(test)]\n\
                mod tests {\n    use super::*;\n    use super::super::common::work;\n}\n";
    assert_eq!(lines("commands/run.rs", good), Vec::<usize>::new());
    // In `common`, its own files are fine, the commands are not.
    assert_eq!(
        lines(
            "commands/common/figures/run.rs",
            "use super::stability::setting;\nuse super::super::style;\nuse super::super::super::run;\n\
             use crate::commands::common::error::CommandError;\nuse crate::commands::plot::Options;\n"
        ),
        [3, 5]
    );
    assert_eq!(
        cli_executes("use x;\n// run::execute in a comment\nfn f() { run::execute(o) }\n"),
        [3]
    );
}
