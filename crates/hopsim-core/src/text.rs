//! Text for messages: numbers as a reader wants them, user text cut to a quotable length,
//! and lists read as prose. The ground floor: every other module may use it.

use crate::table::fmt_f64;

/// A float for a message: as [`fmt_f64`] (the shortest text that parses back to the value, in
/// exponent form outside `[1e-5, 1e16)`, so never hundreds of digits), with `inf`, `-inf` and
/// `NaN` spelled out.
pub fn fmt_num(v: f64) -> String {
    if v.is_nan() {
        "NaN".into()
    } else if v.is_infinite() {
        if v > 0.0 { "inf" } else { "-inf" }.into()
    } else {
        fmt_f64(v)
    }
}

/// Most characters of a piece of user text (a key, a value, a flag's argument) that a message
/// quotes.
pub const MAX_QUOTED_CHARS: usize = 80;

/// User text as a message quotes it: whole up to [`MAX_QUOTED_CHARS`] characters, else its
/// first ones, `...` and how many characters were left out, so that a megabyte of input does
/// not become a megabyte of message.
///
/// ```
/// use hopsim_core::text::cut_text;
/// assert_eq!(cut_text("leg.k_kn_per_m"), "leg.k_kn_per_m");
/// let long = "x".repeat(1000);
/// assert_eq!(cut_text(&long), format!("{}... (920 more characters)", "x".repeat(80)));
/// ```
pub fn cut_text(text: &str) -> std::borrow::Cow<'_, str> {
    match text.char_indices().nth(MAX_QUOTED_CHARS) {
        None => std::borrow::Cow::Borrowed(text),
        Some((i, _)) => std::borrow::Cow::Owned(format!(
            "{}... ({} more characters)",
            &text[..i],
            text[i..].chars().count()
        )),
    }
}

/// `a`, `a or b`, `a, b or c`.
pub fn list_or(names: &[&str]) -> String {
    match names {
        [] => String::new(),
        [one] => one.to_string(),
        [init @ .., last] => format!("{} or {last}", init.join(", ")),
    }
}

/// Longest line of a quoted parser error (toml echoes the offending line whole).
pub const MAX_MESSAGE_LINE: usize = 200;

/// `text` with every line longer than `max` characters cut to `max` and `...`.
pub fn cut_lines(text: &str, max: usize) -> String {
    text.lines()
        .map(|l| match l.char_indices().nth(max) {
            Some((i, _)) => format!("{}...", &l[..i]),
            None => l.to_string(),
        })
        .collect::<Vec<_>>()
        .join("\n")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lists_read_as_prose() {
        assert_eq!(list_or(&[]), "");
        assert_eq!(list_or(&["a"]), "a");
        assert_eq!(list_or(&["a", "b"]), "a or b");
        assert_eq!(list_or(&["a", "b", "c"]), "a, b or c");
    }
}
