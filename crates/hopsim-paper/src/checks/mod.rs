//! Every published number (section 4's example, Tables 4 and 5) against its recomputations,
//! flagged when they differ by more than [`FLAG_THRESHOLD`], with the reason where it can be told.
//!
//! `rows` checks each athlete's row of Tables 4 and 5, `groups` the groups' mean and SD rows;
//! this file holds [`Check`], the agreement rules and section 4's example.

mod groups;
mod rows;

use super::athletes::AthleteTables;
use super::{EXAMPLE_K_STAR, EXAMPLE_T_STAR, FLAG_THRESHOLD};
use hopsim_core::bvp;
use serde::Serialize;

/// One published number against its recomputations.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Check {
    /// Where the number is printed (`"Section 4"`, `"Table 4"`, `"Table 5"`).
    pub table: String,
    /// Athlete id, `"mean sprint"`, `"SD long_distance"`, or the example's name.
    pub item: String,
    /// `"K*"`, `"T*"`, `"t_c* (s)"`, ...
    pub quantity: String,
    /// The value printed in the paper.
    pub published: f64,
    /// Recomputed values `(how, value)`; the first one decides the flag.
    pub recomputed: Vec<(String, f64)>,
    /// A difference up to this absolute size also counts as agreement (the printed precision).
    pub abs_tol: f64,
    /// The first recomputation differs from the published value by more than 1 % (and more
    /// than `abs_tol`).
    pub flagged: bool,
    /// Why it differs (or what reproduces it), where it can be told.
    pub why: String,
}

impl Check {
    /// Whether `v` agrees with the published value.
    pub fn agrees(&self, v: f64) -> bool {
        close_within(v, self.published, self.abs_tol)
    }

    /// Relative difference `(recomputed - published) / published` of the `i`-th recomputation.
    pub fn rel_diff(&self, i: usize) -> f64 {
        (self.recomputed[i].1 - self.published) / self.published
    }
}

/// Relative difference, `(x - p) / p`.
pub(super) fn rd(x: f64, p: f64) -> f64 {
    (x - p) / p
}

/// `x` is within [`FLAG_THRESHOLD`] (relative) of `p`.
pub(super) fn close(x: f64, p: f64) -> bool {
    rd(x, p).abs() <= FLAG_THRESHOLD
}

/// `x` is [`close`] to `p`, or within `abs_tol` of it.
fn close_within(x: f64, p: f64, abs_tol: f64) -> bool {
    close(x, p) || (x - p).abs() <= abs_tol
}

/// Errors (42) are small numbers computed from 3-digit columns: a difference counts when it
/// is above 1 % relative AND above half a percentage point (0.005) absolute.
const ERR_ABS_TOL: f64 = 0.005;
/// Standard deviations are printed with 3 decimals.
const SD_ABS_TOL: f64 = 0.0005 + 1e-12;

/// Two errors (42) agree (see [`ERR_ABS_TOL`]).
fn close_err(x: f64, p: f64) -> bool {
    close_within(x, p, ERR_ABS_TOL)
}

/// Table 4's model columns, as the checks name them.
pub(super) const QUANTITIES: [&str; 6] = ["K*", "T*", "t_c* (s)", "t_a (s)", "t_s (s)", "l_s (m)"];
/// Table 5's error columns, as the checks name them.
pub(super) const ERR_QUANTITIES: [&str; 4] = ["error t_c", "error t_a", "error t_s", "error l_s"];

// How a recomputation was made, as the report names it.
const BY_TABLE3: &str = "(a) Table 3 inputs";
const BY_TABLE2: &str = "(b) Table 2 inputs";
const FROM_PUBLISHED_COLUMNS: &str = "from the published Table 4 columns";
const MEAN_OF_ROWS: &str = "mean of the published rows";
const SD_OF_ROWS: &str = "sample SD of the published rows";

/// A recomputation `(how, value)`.
fn rec(how: &str, value: f64) -> (String, f64) {
    (how.to_string(), value)
}

/// Every comparison of a published number: section 4's example, Tables 4 and 5.
pub fn checks(example: &bvp::BvpSolution, tables: &AthleteTables) -> Vec<Check> {
    let mut out = vec![
        example_check("K*", EXAMPLE_K_STAR, example.k_star),
        example_check("T*", EXAMPLE_T_STAR, example.t_star),
    ];
    for r in &tables.rows {
        out.extend(rows::athlete_checks(r, &tables.rows));
    }
    for g in &tables.groups {
        out.extend(groups::group_checks(g));
    }
    out
}

/// Section 4's published `quantity` against the numerical shooting.
fn example_check(quantity: &str, published: f64, recomputed: f64) -> Check {
    Check {
        table: "Section 4".into(),
        item: "example (V_X 1.60, V_Y 0.245, alpha 0.50)".into(),
        quantity: quantity.into(),
        published,
        recomputed: vec![rec("numerical shooting", recomputed)],
        abs_tol: 0.0,
        flagged: !close(recomputed, published),
        why: String::new(),
    }
}

/// A number as the report prints it: 3 decimals from 10 on, 4 below, `-` when not finite.
pub(super) fn num(v: f64) -> String {
    if !v.is_finite() {
        "-".into()
    } else if v.abs() >= 10.0 {
        format!("{v:.3}")
    } else {
        format!("{v:.4}")
    }
}

#[cfg(test)]
mod tests {
    use crate::tests::outputs;
    use crate::{EXAMPLE_K_STAR, EXAMPLE_T_STAR};

    #[test]
    fn published_k_star_is_reproduced_except_three_rows() {
        let data = &outputs().1.data;
        let (k, t) = data.example;
        assert!((k - EXAMPLE_K_STAR).abs() / EXAMPLE_K_STAR < 0.015);
        assert!((t - EXAMPLE_T_STAR).abs() / EXAMPLE_T_STAR < 0.015);
        let close: Vec<&str> = data
            .tables
            .rows
            .iter()
            .filter(|r| {
                let p = r.athlete.published.unwrap().k_star.unwrap();
                (r.from_table3.unwrap().k_star - p).abs() / p < 0.015
            })
            .map(|r| r.athlete.id.as_str())
            .collect();
        assert_eq!(close, ["1EO", "3KA", "4PM", "5AM", "6OW"]);
        assert_eq!(data.flagged_k_star_ids(), ["2AJ", "7KK", "8RM"]);
        // 2AJ and 7KK: both published K* and T* follow from another alpha.
        let r = |id: &str| {
            data.tables
                .rows
                .iter()
                .find(|r| r.athlete.id == id)
                .unwrap()
        };
        let a2 = r("2AJ").alpha_for_published_k.unwrap();
        assert!((a2 - 0.35).abs() < 0.005, "{a2}");
        assert!((r("2AJ").alpha_for_published_t.unwrap() - a2).abs() < 0.005);
        let a7 = r("7KK").alpha_for_published_k.unwrap();
        assert!((a7 - 0.29).abs() < 0.005, "{a7}");
        // 8RM: an alpha that rounds to Table 3's 0.28 reproduces it.
        assert_eq!(
            (r("8RM").alpha_for_published_k.unwrap() * 100.0).round(),
            28.0
        );
    }
}
