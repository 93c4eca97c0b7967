//! Every published number (section 4's example, Tables 4 and 5) against its recomputations,
//! flagged when they differ by more than [`FLAG_THRESHOLD`], with the reason where it can be told.

use super::athletes::{AthleteResult, AthleteTables, GroupResult};
use super::{EXAMPLE_K_STAR, EXAMPLE_T_STAR, FLAG_THRESHOLD, G};
use crate::bvp;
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
        close(v, self.published) || (v - self.published).abs() <= self.abs_tol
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

pub(super) fn close(x: f64, p: f64) -> bool {
    rd(x, p).abs() <= FLAG_THRESHOLD
}

/// Errors (42) are small numbers computed from 3-digit columns: a difference counts when it
/// is above 1 % relative AND above half a percentage point (0.005) absolute.
const ERR_ABS_TOL: f64 = 0.005;
/// Standard deviations are printed with 3 decimals.
const SD_ABS_TOL: f64 = 0.0005 + 1e-12;

fn close_err(x: f64, p: f64) -> bool {
    close(x, p) || (x - p).abs() <= ERR_ABS_TOL
}

/// The two numbers, printed with 3 decimals, differ in exactly one digit.
fn one_digit_apart(a: f64, b: f64) -> bool {
    let (x, y) = (format!("{a:.3}"), format!("{b:.3}"));
    x.len() == y.len() && x.chars().zip(y.chars()).filter(|(p, q)| p != q).count() == 1
}

pub(super) const QUANTITIES: [&str; 6] = ["K*", "T*", "t_c* (s)", "t_a (s)", "t_s (s)", "l_s (m)"];
pub(super) const ERR_QUANTITIES: [&str; 4] = ["error t_c", "error t_a", "error t_s", "error l_s"];

fn fmt_alts(alts: &[(&str, f64)], p: f64) -> String {
    alts.iter()
        .map(|(name, v)| format!("{name} = {v:.4} ({:+.1} %)", 100.0 * rd(*v, p)))
        .collect::<Vec<_>>()
        .join("; ")
}

fn athlete_checks(r: &AthleteResult, all: &[AthleteResult]) -> Vec<Check> {
    let a = &r.athlete;
    let Some(p) = a.published else {
        return Vec::new();
    };
    let mut out = Vec::new();
    let scale = (G * a.l0_m).sqrt();
    let tscale = (a.l0_m / G).sqrt();
    let ma = r.from_table3;
    let mb = r.from_table2;
    for (i, q) in QUANTITIES.iter().enumerate() {
        let Some(pv) = p.get(i) else { continue };
        let mut rec = Vec::new();
        if let Some(m) = ma {
            rec.push(("(a) Table 3 inputs".to_string(), m.get(i)));
        }
        rec.push(("(b) Table 2 inputs".to_string(), mb.get(i)));
        let flagged = !close(rec[0].1, pv);
        let b_ok = close(mb.get(i), pv);
        let mut why = Vec::<String>::new();
        match i {
            0 | 1 => {
                let implied = if i == 0 {
                    r.alpha_for_published_k
                } else {
                    r.alpha_for_published_t
                };
                let other = if i == 0 {
                    r.alpha_for_published_t
                } else {
                    r.alpha_for_published_k
                };
                let al = a.alpha_rad_from_vertical;
                if let (Some(vx3), Some(vy3)) = (a.vx_froude, a.vy_froude) {
                    let (vx2, vy2) = (a.vx_m_s / scale, a.vy_m_s / scale);
                    let inputs_differ = (vx2 - vx3).abs() > 0.005 || (vy2 - vy3).abs() > 0.005;
                    if !flagged && !b_ok {
                        why.push(format!(
                            "the paper used Table 3's inputs: Table 2 gives V_X = v_x/sqrt(g l0) = \
                             {vx2:.3}, V_Y = {vy2:.3} (Table 3: {vx3}, {vy3})"
                        ));
                    } else if flagged && b_ok {
                        why.push(format!(
                            "Table 3's V_X = {vx3}, V_Y = {vy3} are rounded; from Table 2's \
                             v_x/sqrt(g l0) = {vx2:.3}, v_y/sqrt(g l0) = {vy2:.3} the published \
                             value is reproduced"
                        ));
                    } else if flagged && inputs_differ {
                        why.push(format!(
                            "Table 2 gives V_X = {vx2:.3}, V_Y = {vy2:.3} (Table 3: {vx3}, {vy3}); \
                             neither reproduces it"
                        ));
                    }
                }
                if flagged && i == 1 {
                    if let (Some(tc), Some(m)) = (p.t_c_s, ma) {
                        let ours = tscale * m.t_star;
                        let printed = tscale * pv;
                        if close(ours, tc) && !close(printed, tc) {
                            why.push(format!(
                                "the row's own t_c* = {tc} agrees with sqrt(l0/g) x our T* \
                                 ({ours:.4}), not with the printed T* ({printed:.4}): the printed \
                                 T* looks like a typo"
                            ));
                        }
                    }
                }
                if flagged {
                    let same: Vec<&str> = all
                        .iter()
                        .filter(|o| {
                            o.athlete.id != a.id
                                && o.athlete.published.and_then(|op| op.get(i)) == Some(pv)
                        })
                        .map(|o| o.athlete.id.as_str())
                        .collect();
                    if !same.is_empty() {
                        why.push(format!("the same printed value as {}'s", same.join(", ")));
                    }
                }
                if flagged {
                    if let Some(ia) = implied {
                        let mut s = format!(
                            "with Table 3's V_X, V_Y the published {q} needs alpha = {ia:.4} \
                             (Table 3: {al})"
                        );
                        if (ia * 100.0).round() / 100.0 == al {
                            s.push_str(", which Table 3 rounds to its value: alpha is rounded");
                        } else if let Some(o) = other {
                            let name = if i == 0 { "T*" } else { "K*" };
                            if (o - ia).abs() < 0.005 {
                                s.push_str(&format!(
                                    "; the published {name} needs alpha = {o:.4} too: both \
                                     were computed with alpha ~ {:.2}, not Table 3's {al}",
                                    0.5 * (o + ia)
                                ));
                            } else {
                                s.push_str(&format!(
                                    "; but the published {name} needs alpha = {o:.4}: no single \
                                     alpha explains both"
                                ));
                            }
                        }
                        why.push(s);
                    }
                }
            }
            2 => {
                if let Some(t) = p.t_star {
                    let v = tscale * t;
                    rec.push(("sqrt(l0/g) x published T*".into(), v));
                    if close(v, pv) {
                        if flagged {
                            why.push(format!(
                                "consistent with the published T* (sqrt(l0/g) T* = {v:.4}): \
                                 the difference comes from T*"
                            ));
                        }
                    } else {
                        why.push(format!(
                            "inconsistent with the published T* = {t}: sqrt(l0/g) T* = {v:.4}"
                        ));
                    }
                }
            }
            3 => {
                if let Some(ta3) = r.t_a_from_vy_froude {
                    rec.push(("2 V_Y sqrt(l0/g) (Table 3's V_Y)".into(), ta3));
                    let vy_implied = G * pv / 2.0;
                    if flagged && close(ta3, pv) {
                        why.push(format!(
                            "computed from Table 3's V_Y (2 V_Y sqrt(l0/g) = {ta3:.4}), not from \
                             Table 2's v_y = {} m/s (which would need v_y = {vy_implied:.3})",
                            a.vy_m_s
                        ));
                    } else if flagged {
                        why.push(format!(
                            "neither Table 2's v_y nor Table 3's V_Y reproduces it; it implies \
                             v_y = g t_a / 2 = {vy_implied:.3} m/s (Table 2: {})",
                            a.vy_m_s
                        ));
                    } else {
                        why.push("= 2 v_y / g from Table 2's v_y".into());
                    }
                }
            }
            4 => {
                if let (Some(tc), Some(ta)) = (p.t_c_s, p.t_a_s) {
                    let v = tc + 2.0 * ta;
                    rec.push(("published t_c* + 2 t_a".into(), v));
                    if !close(v, pv) {
                        why.push(format!(
                            "inconsistent with its own row: t_c* + 2 t_a = {tc} + 2 x {ta} = {v:.3}"
                        ));
                    } else if flagged {
                        why.push(format!(
                            "= published t_c* + 2 t_a ({v:.3}): follows the row's t_c* and t_a"
                        ));
                    }
                }
            }
            5 => {
                let two_l_sin = 2.0 * a.l0_m * a.alpha_rad_from_vertical.sin();
                let mut alts = Vec::new();
                if let Some(v) = r.l_s_from_froude {
                    alts.push(("Table 3's V_X, V_Y as speeds", v));
                }
                if let Some(ta) = p.t_a_s {
                    alts.push((
                        "Table 2's v_x with the published t_a",
                        two_l_sin + a.vx_m_s * ta,
                    ));
                }
                for (n, v) in &alts {
                    rec.push((n.to_string(), *v));
                }
                if flagged {
                    let ok: Vec<&str> = alts
                        .iter()
                        .filter(|(_, v)| close(*v, pv))
                        .map(|(n, _)| *n)
                        .collect();
                    if ok.is_empty() {
                        why.push(format!(
                            "not reproduced by any variant of (41): {}",
                            fmt_alts(&alts, pv)
                        ));
                    } else {
                        why.push(format!("reproduced with {}", ok.join(" and ")));
                    }
                }
            }
            _ => {}
        }
        out.push(Check {
            table: "Table 4".into(),
            item: a.id.clone(),
            quantity: q.to_string(),
            published: pv,
            recomputed: rec,
            abs_tol: 0.0,
            flagged,
            why: why.join("; "),
        });
    }
    if let Some(pe) = a.published_errors {
        for (i, q) in ERR_QUANTITIES.iter().enumerate() {
            let Some(pv) = pe.get(i) else { continue };
            let mut rec = Vec::new();
            if let Some(e) = r.errors_a.and_then(|e| e.get(i)) {
                rec.push(("(a) Table 3 inputs".to_string(), e));
            }
            if let Some(e) = r.errors_b.and_then(|e| e.get(i)) {
                rec.push(("(b) Table 2 inputs".to_string(), e));
            }
            let from_pub = r.errors_from_published.and_then(|e| e.get(i));
            if let Some(e) = from_pub {
                rec.push(("from the published Table 4 columns".to_string(), e));
            }
            if rec.is_empty() {
                continue;
            }
            let flagged = !close_err(rec[0].1, pv);
            let mut why = String::new();
            if let Some(e) = from_pub {
                if !close_err(e, pv) {
                    why = format!(
                        "inconsistent with Table 4's own model and video columns, which give \
                         {e:.4}"
                    );
                    if (e - 10.0 * pv).abs() < 0.001 || (pv - 10.0 * e).abs() < 0.001 {
                        why.push_str(" (a factor of 10: a misplaced digit)");
                    }
                } else if flagged {
                    why = format!(
                        "follows Table 4's published columns ({e:.4}); the difference comes \
                         from the model values"
                    );
                }
            }
            out.push(Check {
                table: "Table 5".into(),
                item: a.id.clone(),
                quantity: q.to_string(),
                published: pv,
                recomputed: rec,
                abs_tol: ERR_ABS_TOL,
                flagged,
                why,
            });
        }
    }
    out
}

fn group_checks(g: &GroupResult) -> Vec<Check> {
    let mut out = Vec::new();
    let Some(ps) = &g.published else {
        return out;
    };
    let gname = g.group.name();
    // Every column's mean and SD from the published rows, to spot values in the wrong column.
    let names: Vec<&str> = QUANTITIES
        .iter()
        .copied()
        .chain([
            "video t_c (s)",
            "video t_a (s)",
            "video t_s (s)",
            "video l_s (m)",
        ])
        .collect();
    let row_means: Vec<Option<f64>> = g
        .mean_of_published
        .iter()
        .chain(g.mean_of_video.iter())
        .copied()
        .collect();
    let row_sds: Vec<Option<f64>> = g
        .sd_of_published
        .iter()
        .chain(g.sd_of_video.iter())
        .copied()
        .collect();
    for (i, q) in names.iter().enumerate() {
        for sd in [false, true] {
            let pv = match (i < 6, sd) {
                (true, false) => ps.published_mean.and_then(|m| m.get(i)),
                (true, true) => ps.published_sd.and_then(|m| m.get(i)),
                (false, false) => ps.video_mean.and_then(|v| v.get(i - 6)),
                (false, true) => ps.video_sd.and_then(|v| v.get(i - 6)),
            };
            let cols = if sd { &row_sds } else { &row_means };
            let (Some(pv), Some(rows)) = (pv, cols[i]) else {
                continue;
            };
            let mut rec = vec![(
                if sd {
                    "sample SD of the published rows"
                } else {
                    "mean of the published rows"
                }
                .to_string(),
                rows,
            )];
            if !sd && i < 6 {
                if let Some(m) = g.mean_a {
                    rec.push(("(a) Table 3 inputs".into(), m[i]));
                }
                rec.push(("(b) Table 2 inputs".into(), g.mean_b[i]));
            }
            let abs_tol = if sd { SD_ABS_TOL } else { 0.0 };
            let ok = close(rows, pv) || (rows - pv).abs() <= abs_tol;
            let mut why = String::new();
            if !ok {
                why = format!(
                    "inconsistent with the column: the published rows give {}",
                    num(rows)
                );
                let other: Vec<&str> = cols
                    .iter()
                    .enumerate()
                    .filter(|(j, v)| {
                        *j != i && v.is_some_and(|v| close(v, pv) || (v - pv).abs() <= abs_tol)
                    })
                    .map(|(j, _)| names[j])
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
            }
            out.push(Check {
                table: "Table 4".into(),
                item: format!("{} {gname}", if sd { "SD" } else { "mean" }),
                quantity: q.to_string(),
                published: pv,
                recomputed: rec,
                abs_tol,
                flagged: !ok,
                why,
            });
        }
    }
    for (i, q) in ERR_QUANTITIES.iter().enumerate() {
        let (Some(pv), Some(rows)) = (
            ps.published_mean_errors.and_then(|e| e.get(i)),
            g.mean_of_published_errors[i],
        ) else {
            continue;
        };
        let mut rec = vec![("mean of the published rows".to_string(), rows)];
        for (n, v) in [
            ("(a) Table 3 inputs", g.mean_errors_a[i]),
            ("(b) Table 2 inputs", g.mean_errors_b[i]),
            (
                "from the published Table 4 columns",
                g.mean_errors_from_published[i],
            ),
        ] {
            if let Some(v) = v {
                rec.push((n.to_string(), v));
            }
        }
        let ok = close_err(rows, pv);
        let mut why = String::new();
        if !ok {
            why = format!(
                "inconsistent with the column: the published rows give {}",
                num(rows)
            );
            if let Some(v) = g.mean_errors_from_published[i] {
                if close_err(v, pv) {
                    why.push_str(&format!(
                        "; it is the mean of the errors recomputed from Table 4's columns ({})",
                        num(v)
                    ));
                }
            }
        }
        out.push(Check {
            table: "Table 5".into(),
            item: format!("mean {gname}"),
            quantity: q.to_string(),
            published: pv,
            recomputed: rec,
            abs_tol: ERR_ABS_TOL,
            flagged: !ok,
            why,
        });
    }
    out
}

/// Every comparison of a published number: section 4's example, Tables 4 and 5.
pub fn checks(example: &bvp::BvpSolution, tables: &AthleteTables) -> Vec<Check> {
    let example_check = |quantity: &str, published: f64, recomputed: f64| Check {
        table: "Section 4".into(),
        item: "example (V_X 1.60, V_Y 0.245, alpha 0.50)".into(),
        quantity: quantity.into(),
        published,
        recomputed: vec![("numerical shooting".into(), recomputed)],
        abs_tol: 0.0,
        flagged: !close(recomputed, published),
        why: String::new(),
    };
    let mut out = vec![
        example_check("K*", EXAMPLE_K_STAR, example.k_star),
        example_check("T*", EXAMPLE_T_STAR, example.t_star),
    ];
    for r in &tables.rows {
        out.extend(athlete_checks(r, &tables.rows));
    }
    for g in &tables.groups {
        out.extend(group_checks(g));
    }
    out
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
    use crate::paper::tests::outputs;
    use crate::paper::{EXAMPLE_K_STAR, EXAMPLE_T_STAR};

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
