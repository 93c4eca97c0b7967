//! The checks of a group's summary rows: Table 4's published mean (EX) and SD of every column
//! against the mean and sample SD of the published rows above it (and the means against
//! ours), and Table 5's mean errors likewise.

use super::{
    close_err, close_within, num, rec, Check, BY_TABLE2, BY_TABLE3, ERR_ABS_TOL, ERR_QUANTITIES,
    FROM_PUBLISHED_COLUMNS, MEAN_OF_ROWS, QUANTITIES, SD_ABS_TOL, SD_OF_ROWS,
};
use crate::athletes::{GroupResult, GroupStats};

/// The checks of group `g`'s published summary rows (none when it has none).
pub(super) fn group_checks(g: &GroupResult) -> Vec<Check> {
    let Some(ps) = &g.published else {
        return Vec::new();
    };
    let columns = Columns::of(g);
    let mut out = Vec::new();
    for i in 0..columns.names.len() {
        for sd in [false, true] {
            out.extend(columns.table4_check(g, ps, i, sd));
        }
    }
    out.extend((0..ERR_QUANTITIES.len()).filter_map(|i| table5_check(g, ps, i)));
    out
}

/// Table 4's columns for a group (the model's, then the video's): their names, and the mean
/// and sample SD of the published rows, to spot a summary printed in the wrong column.
struct Columns {
    names: Vec<&'static str>,
    means: Vec<Option<f64>>,
    sds: Vec<Option<f64>>,
}

impl Columns {
    fn of(g: &GroupResult) -> Self {
        let video = [
            "video t_c (s)",
            "video t_a (s)",
            "video t_s (s)",
            "video l_s (m)",
        ];
        Columns {
            names: QUANTITIES.iter().copied().chain(video).collect(),
            means: g
                .mean_of_published
                .iter()
                .chain(g.mean_of_video.iter())
                .copied()
                .collect(),
            sds: g
                .sd_of_published
                .iter()
                .chain(g.sd_of_video.iter())
                .copied()
                .collect(),
        }
    }

    /// The check of the published mean (or, with `sd`, SD) of column `i`, if both it and the
    /// published rows' value exist.
    fn table4_check(&self, g: &GroupResult, ps: &GroupStats, i: usize, sd: bool) -> Option<Check> {
        let pv = published_summary(ps, i, sd)?;
        let cols = if sd { &self.sds } else { &self.means };
        let rows = cols[i]?;
        let mut recomputed = vec![rec(if sd { SD_OF_ROWS } else { MEAN_OF_ROWS }, rows)];
        if !sd && i < QUANTITIES.len() {
            if let Some(m) = g.mean_a {
                recomputed.push(rec(BY_TABLE3, m[i]));
            }
            recomputed.push(rec(BY_TABLE2, g.mean_b[i]));
        }
        let abs_tol = if sd { SD_ABS_TOL } else { 0.0 };
        let ok = close_within(rows, pv, abs_tol);
        Some(Check {
            table: "Table 4".into(),
            item: format!("{} {}", if sd { "SD" } else { "mean" }, g.group.name()),
            quantity: self.names[i].to_string(),
            published: pv,
            recomputed,
            abs_tol,
            flagged: !ok,
            why: if ok {
                String::new()
            } else {
                self.column_reason(cols, i, pv, rows, abs_tol, sd)
            },
        })
    }

    /// Why the published summary `pv` of column `i` differs from the rows' value `rows`: it
    /// is the summary of another column, or one digit off.
    fn column_reason(
        &self,
        cols: &[Option<f64>],
        i: usize,
        pv: f64,
        rows: f64,
        abs_tol: f64,
        sd: bool,
    ) -> String {
        let mut why = inconsistent_with_column(rows);
        let other: Vec<&str> = cols
            .iter()
            .enumerate()
            .filter(|(j, v)| *j != i && v.is_some_and(|v| close_within(v, pv, abs_tol)))
            .map(|(j, _)| self.names[j])
            .collect();
        if !other.is_empty() {
            why.push_str(&format!(
                "; it is the {} of the {} column: printed in the wrong column",
                if sd { "SD" } else { "mean" },
                other.join(" / ")
            ));
        } else if one_digit_apart(pv, rows) {
            why.push_str(" (one digit apart: a typo)");
        }
        why
    }
}

/// The published mean (or SD) of Table 4's column `i` (model columns, then video columns).
fn published_summary(ps: &GroupStats, i: usize, sd: bool) -> Option<f64> {
    let n = QUANTITIES.len();
    match (i < n, sd) {
        (true, false) => ps.published_mean.and_then(|m| m.get(i)),
        (true, true) => ps.published_sd.and_then(|m| m.get(i)),
        (false, false) => ps.video_mean.and_then(|v| v.get(i - n)),
        (false, true) => ps.video_sd.and_then(|v| v.get(i - n)),
    }
}

/// The check of the group's published mean of Table 5's `i`-th error, if both it and the mean
/// of the published rows exist.
fn table5_check(g: &GroupResult, ps: &GroupStats, i: usize) -> Option<Check> {
    let pv = ps.published_mean_errors.and_then(|e| e.get(i))?;
    let rows = g.mean_of_published_errors[i]?;
    let mut recomputed = vec![rec(MEAN_OF_ROWS, rows)];
    recomputed.extend(
        [
            (BY_TABLE3, g.mean_errors_a[i]),
            (BY_TABLE2, g.mean_errors_b[i]),
            (FROM_PUBLISHED_COLUMNS, g.mean_errors_from_published[i]),
        ]
        .into_iter()
        .filter_map(|(how, v)| v.map(|v| rec(how, v))),
    );
    let ok = close_err(rows, pv);
    let mut why = String::new();
    if !ok {
        why = inconsistent_with_column(rows);
        if let Some(v) = g.mean_errors_from_published[i].filter(|v| close_err(*v, pv)) {
            why.push_str(&format!(
                "; it is the mean of the errors recomputed from Table 4's columns ({})",
                num(v)
            ));
        }
    }
    Some(Check {
        table: "Table 5".into(),
        item: format!("mean {}", g.group.name()),
        quantity: ERR_QUANTITIES[i].to_string(),
        published: pv,
        recomputed,
        abs_tol: ERR_ABS_TOL,
        flagged: !ok,
        why,
    })
}

/// The start of the reason for a summary that the published rows do not give.
fn inconsistent_with_column(rows: f64) -> String {
    format!(
        "inconsistent with the column: the published rows give {}",
        num(rows)
    )
}

/// The two numbers, printed with 3 decimals, differ in exactly one digit.
fn one_digit_apart(a: f64, b: f64) -> bool {
    let (x, y) = (format!("{a:.3}"), format!("{b:.3}"));
    x.len() == y.len() && x.chars().zip(y.chars()).filter(|(p, q)| p != q).count() == 1
}
