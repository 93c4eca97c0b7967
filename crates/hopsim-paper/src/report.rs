//! `REPORT.md`: every published number against its recomputation(s), the flagged ones with
//! their reasons, and the figures' key checks. One function per section of the report.

use super::checks::{close, num, rd, Check, ERR_QUANTITIES, QUANTITIES};
use super::{PaperData, FIG2_POINTS, FIG4_K_MAX, FIG4_K_MIN, FLAG_THRESHOLD, G};
use std::fmt::Write as _;
use std::path::Path;

/// The Markdown report: every published number against its recomputation(s), differences
/// above 1 % flagged with the reason where it can be told, and the figures' key checks.
pub fn report_markdown(data: &PaperData, athletes_path: &Path) -> String {
    let mut o = String::new();
    introduction(&mut o, data, athletes_path);
    section4(&mut o, data);
    figures(&mut o, data);
    table4(&mut o, data);
    table5(&mut o, data);
    computed_only(&mut o, data);
    not_computable(&mut o, data);
    stability_note(&mut o);
    all_flagged(&mut o, data);
    o
}

/// The athletes without published values (a user's own file): their recomputed Table 4 columns,
/// which the comparison tables above, made of published numbers, cannot show. Absent when every
/// athlete has published values.
fn computed_only(o: &mut String, data: &PaperData) {
    let rows: Vec<_> = data
        .tables
        .rows
        .iter()
        .filter(|r| r.athlete.published.is_none())
        .collect();
    if rows.is_empty() {
        return;
    }
    o.push_str(
        "## Athletes without published values: recomputed

",
    );
    o.push_str(
        "(a) from V_X, V_Y of the file where given, (b) from its speeds; t_c* = sqrt(l0/g) T*, \
         t_a = 2 v_y / g, t_s = t_c* + 2 t_a, l_s = 2 l0 sin(alpha) + v_x t_a; errors (42) \
         against the video where given.\n\n",
    );
    o.push_str("| Athlete | Group | Way | V_X | V_Y | alpha (rad) | K* | T* | t_c* (s) | t_a (s) | t_s (s) | l_s (m) | err t_c | err t_a | err t_s | err l_s |\n");
    o.push_str("|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n");
    for r in rows {
        let ways = [
            ("(a)", r.from_table3.as_ref(), r.errors_a.as_ref()),
            ("(b)", Some(&r.from_table2), r.errors_b.as_ref()),
        ];
        for (way, m, e) in ways {
            let Some(m) = m else { continue };
            let err = |i: usize| {
                let v = e.and_then(|e| [e.t_c, e.t_a, e.t_s, e.l_s][i]);
                v.map_or("-".to_string(), |v| format!("{v:+.4}"))
            };
            let _ = writeln!(
                o,
                "| {} | {} | {way} | {:.4} | {:.4} | {:.4} | {:.4} | {:.4} | {:.4} | {:.4} | {:.4} | {:.4} | {} | {} | {} | {} |",
                r.athlete.id,
                r.athlete.group.name(),
                m.vx_froude,
                m.vy_froude,
                m.alpha,
                m.k_star,
                m.t_star,
                m.t_c_s,
                m.t_a_s,
                m.t_s_s,
                m.l_s_m,
                err(0),
                err(1),
                err(2),
                err(3),
            );
        }
    }
    o.push('\n');
}

/// Why the approximate stance, whose stiffness and contact time figures 5-6 compare, gives no
/// stable gait, against Geyer's approximation.
fn stability_note(o: &mut String) {
    o.push_str(
        "## The approximate stance and stability

",
    );
    o.push_str(hopsim_core::report::APPROXIMATE_STABILITY_NOTE);
    o.push_str(
        " At the Seyfarth et al. (2002) grid (k 5-50 kN/m x alpha0 50-80 deg, apex 1 m at 5 m/s) \
         the numerical stance has 106 cells with a stable fixed point, the approximate 0 and \
         Geyer's 100 (IoU 0.94 with the numerical region); see the README's section on the \
         stance models' stability.\n\n",
    );
}

/// The athletes whose boundary-value problem has no solution, by name, with the reason.
/// Absent when there are none.
fn not_computable(o: &mut String, data: &PaperData) {
    if data.tables.not_computable.is_empty() {
        return;
    }
    o.push_str(
        "## Athletes that could not be computed

",
    );
    for (id, why) in &data.tables.not_computable {
        let _ = writeln!(o, "- {id}: {why}");
    }
    o.push('\n');
}

/// A relative difference in percent, **bold** when `flag`.
fn pct(d: f64, flag: bool) -> String {
    let s = format!("{:+.2} %", 100.0 * d);
    if flag {
        format!("**{s}**")
    } else {
        s
    }
}

/// `v` with 2 decimals, `-` when absent.
fn alpha_or_dash(v: Option<f64>) -> String {
    v.map_or("-".into(), |a| format!("{a:.2}"))
}

/// A group's summary row (`"mean sprint"`, `"SD long_distance"`), not an athlete's.
fn is_summary(c: &Check) -> bool {
    c.item.contains(' ')
}

/// The checks of `table`'s `quantity`: the athletes' rows, or with `summaries` the groups'.
fn rows<'a>(data: &'a PaperData, table: &str, quantity: &str, summaries: bool) -> Vec<&'a Check> {
    data.checks
        .iter()
        .filter(|c| c.table == table && c.quantity == quantity && is_summary(c) == summaries)
        .collect()
}

/// A table of checks: item, published value, each recomputation with its relative
/// difference, status and reason.
fn checks_table(out: &mut String, checks: &[&Check]) {
    out.push_str("| Item | Published | Recomputed (relative difference) | Status | Why |\n");
    out.push_str("|---|---:|---|---|---|\n");
    for c in checks {
        let rec = c
            .recomputed
            .iter()
            .enumerate()
            .map(|(i, (how, v))| {
                let ok = c.agrees(*v);
                format!("{how}: {} ({})", num(*v), pct(c.rel_diff(i), !ok))
            })
            .collect::<Vec<_>>()
            .join("<br>");
        let status = if c.flagged { "**FLAGGED**" } else { "ok" };
        let _ = writeln!(
            out,
            "| {} | {} | {} | {} | {} |",
            c.item,
            num(c.published),
            rec,
            status,
            c.why
        );
    }
    out.push('\n');
}

/// Title, conventions, what (a) and (b) are, and how many numbers are flagged.
fn introduction(o: &mut String, data: &PaperData, athletes_path: &Path) {
    o.push_str("# Reproduction of the paper's published numbers\n\n");
    let _ = writeln!(
        o,
        "Generated by `hopsim` from `{}`. Conventions: alpha in radians from the vertical; \
         g = {G} m/s^2; dimensionless stiffness K = k l0 / (m g), time in sqrt(l0/g). \
         Relative difference = (recomputed - published) / published; a difference above \
         {:.0} % is **bold**, and a published number is **FLAGGED** when its first recomputation \
         (for Table 4 rows: (a), the paper's way) differs by more. For Table 5's errors, which \
         are small numbers computed from 3-digit columns, a difference also has to exceed 0.005 \
         absolute.\n",
        athletes_path.display(),
        100.0 * FLAG_THRESHOLD
    );
    o.push_str(
        "Recomputations of Table 4: **(a)** K*, T* from Table 3's dimensionless V_X, V_Y, \
         alpha (as the paper does); **(b)** from Table 2: V_X = v_x / sqrt(g l0), \
         V_Y = v_y / sqrt(g l0), alpha from Table 3. In both, t_c* = sqrt(l0/g) T* (40), \
         t_a = 2 v_y / g (5) with Table 2's v_y, t_s = t_c* + 2 t_a, l_s = 2 l0 sin(alpha) + \
         v_x t_a (41) with Table 2's v_x; the relative errors (42) compare these with the video.\n\n",
    );
    let _ = writeln!(
        o,
        "**{} of {} published numbers are flagged.**\n",
        data.checks.iter().filter(|c| c.flagged).count(),
        data.checks.len()
    );
}

/// Section 4's example.
fn section4(o: &mut String, data: &PaperData) {
    o.push_str("## Section 4's example\n\n");
    let s4: Vec<&Check> = data
        .checks
        .iter()
        .filter(|c| c.table == "Section 4")
        .collect();
    checks_table(o, &s4);
}

/// The figures' key checks, one item per figure.
fn figures(o: &mut String, data: &PaperData) {
    o.push_str("## Figures: key checks\n\n");
    figure2(o, data);
    figure3(o, data);
    figure4(o, data);
    figures56(o, data);
    figures56_asymptotic(o, data);
    figure_asymptotic(o, data);
    o.push('\n');
}

/// Figure 2: monotonicity, and the straight-line fits of panel (b).
fn figure2(o: &mut String, data: &PaperData) {
    let f2 = &data.figure2;
    let missing: usize = f2.curves.iter().map(|c| c.missing).sum();
    let _ = writeln!(
        o,
        "- Figure 2 ({} curves of {FIG2_POINTS} points, {missing} without a solution): K* \
         {} monotone (falling with alpha, rising with V_X).",
        f2.curves.len(),
        if f2.monotone { "is" } else { "is NOT" }
    );
    for (a, s, r2) in &f2.linear_fits_vy02 {
        let _ = writeln!(
            o,
            "  - V_Y = 0.2, alpha = {a}: straight-line fit of K* against V_X on [1.6, 4]: \
             slope {s:.3}, R^2 = {r2:.5}"
        );
    }
}

/// Figure 3: `K*`, `T*`, `T~c` and the largest differences of the approximations.
fn figure3(o: &mut String, data: &PaperData) {
    let f3 = &data.figure3;
    let _ = writeln!(
        o,
        "- Figure 3 (alpha = 0.1, V_X = 1, V_Y = 0.1; L~ (20) evaluated at K = K*): K* = {:.3}, \
         T* = {:.4}, T~c (19) = {:.4} ({:+.2} % from T*); largest |theta - theta~| = {:.2e} rad, \
         |L - L~| = {:.2e} over [0, T*].",
        f3.k_star,
        f3.t_star,
        f3.t_c_tilde,
        100.0 * rd(f3.t_c_tilde, f3.t_star),
        f3.max_err_theta,
        f3.max_err_l
    );
}

/// Figure 4: the fitted slopes, and the errors at the stiffest point.
fn figure4(o: &mut String, data: &PaperData) {
    let f4 = &data.figure4;
    let at_last = |f: &dyn Fn(&super::ErrorPoint) -> f64| f4.points.last().map_or(f64::NAN, f);
    let _ = writeln!(
        o,
        "- Figure 4 (K = {FIG4_K_MIN:e}..{FIG4_K_MAX:e}, {} values; T in [0, eps pi], \
         {} intervals cut at an earlier numerical lift-off): fitted log-log slopes against \
         eps = 1/sqrt(K): theta {:.3}, L {:.3} (Theorem 2: 2). At K = {:.0}: errors {:.2e} and \
         {:.2e}, i.e. {:.3} eps^2 and {:.3} eps^2.",
        f4.points.len(),
        f4.restricted,
        f4.slope_theta,
        f4.slope_l,
        at_last(&|p| p.k),
        at_last(&|p| p.err_theta),
        at_last(&|p| p.err_l),
        at_last(&|p| p.err_theta / (p.eps * p.eps)),
        at_last(&|p| p.err_l / (p.eps * p.eps)),
    );
}

/// Figures 5-6: the approximations at the smallest alpha, and where each is the better one.
fn figures56(o: &mut String, data: &PaperData) {
    let f56 = &data.figure56;
    if let Some(p) = f56.at(0.02) {
        let _ = writeln!(
            o,
            "- Figures 5-6 (V_X = 1, V_Y = 0.1, alpha = 0.02..0.80): at alpha = {:.2}: K* = {:.3}, \
             K~* (24) = {:.3} (K~*/K* = {:.4}, relative error {:.2} %), K~ (22) = {} (relative \
             error {}).",
            p.alpha,
            p.k_star,
            p.k_tilde_star,
            p.k_tilde_star / p.k_star,
            100.0 * p.rel_err_k_tilde_star(),
            p.k_tilde.map_or("-".into(), num),
            p.rel_err_k_tilde()
                .map_or("-".into(), |e| format!("{:.2} %", 100.0 * e))
        );
    }
    let first_alpha = |f: &dyn Fn(&super::StiffnessPoint) -> bool| {
        f56.points.iter().find(|p| f(p)).map(|p| p.alpha)
    };
    let crossover = first_alpha(&|p| {
        p.rel_err_k_tilde()
            .is_some_and(|e| e < p.rel_err_k_tilde_star())
    });
    let under = first_alpha(&|p| p.k_tilde.is_some_and(|k| k < p.k_star));
    let undefined = first_alpha(&|p| p.k_tilde.is_none());
    let _ = writeln!(
        o,
        "  - K~* is the closer approximation for alpha < {}; K~ approaches K* only slowly \
         (relative error {:.1} % at alpha = 0.1) and is undefined (theta_d <= alpha in (19)) \
         for alpha >= {}. K~ overestimates K* below alpha = {} and underestimates it from \
         there on; K~* underestimates K* throughout.",
        crossover.map_or("all alpha".into(), |a| format!("{a:.2}")),
        f56.at(0.1)
            .and_then(|p| p.rel_err_k_tilde())
            .map_or(f64::NAN, |e| 100.0 * e),
        alpha_or_dash(undefined),
        alpha_or_dash(under)
    );
}

/// Figures 5-6: the asymptotic stance's own symmetric stiffness against `K~*` (24) as alpha
/// falls.
fn figures56_asymptotic(o: &mut String, data: &PaperData) {
    let f56 = &data.figure56;
    let small: Vec<(f64, f64)> = f56
        .points
        .iter()
        .filter(|p| p.alpha <= 0.1 + 1e-12)
        .filter_map(|p| p.rel_err_k_star_asymptotic().map(|e| (p.alpha, e)))
        .collect();
    let small24: Vec<(f64, f64)> = f56
        .points
        .iter()
        .filter(|p| p.alpha <= 0.1 + 1e-12)
        .map(|p| (p.alpha, p.rel_err_k_tilde_star()))
        .collect();
    let Some(p) = f56.at(0.02) else { return };
    let _ = writeln!(
        o,
        "  - The second-order asymptotic stance's own symmetric stiffness: relative error {} \
         at alpha = {:.2} (K~* (24): {:.2} %); on alpha = 0.02..0.10 its error falls as \
         alpha^{:.2}, that of K~* as alpha^{:.2}.",
        p.rel_err_k_star_asymptotic()
            .map_or("-".into(), |e| format!("{:.3} %", 100.0 * e)),
        p.alpha,
        100.0 * p.rel_err_k_tilde_star(),
        super::log_log_slope(&small),
        super::log_log_slope(&small24)
    );
}

/// The asymptotic stance's figure: the fitted orders of its lift-off errors.
fn figure_asymptotic(o: &mut String, data: &PaperData) {
    let f = &data.figure_asymptotic;
    let last = f.points.last();
    let _ = writeln!(
        o,
        "- figure_asymptotic (the second-order asymptotic stance; V_X = {}, V_Y = {}, alpha = \
         {} eps, K = {FIG4_K_MIN:e}..{FIG4_K_MAX:e}, {} values): fitted log-log slopes of the \
         lift-off errors against eps: angle {:.3}, contact time {:.3} (expected 3); first \
         order {:.3} and {:.3} (expected 2; the first-order angle error changes sign inside \
         the range). At K = {:.0}: angle error {:.2e} rad (first order {:.2e}).",
        super::FIG_ASYMPTOTIC_VX,
        super::FIG_ASYMPTOTIC_VY,
        super::FIG_ASYMPTOTIC_ALPHA_PER_EPS,
        f.points.len(),
        f.slope_theta,
        f.slope_t_c,
        f.slope_theta_first,
        f.slope_t_c_first,
        last.map_or(f64::NAN, |p| p.k),
        last.map_or(f64::NAN, |p| p.err_theta),
        last.map_or(f64::NAN, |p| p.err_theta_first),
    );
}

/// Section 5's Table 4: which inputs reproduce it, one table per quantity, and the groups'
/// summary rows.
fn table4(o: &mut String, data: &PaperData) {
    o.push_str("## Section 5: the athletes (Table 4)\n\n");
    k_star_summary(o, data);
    flight_time_summary(o, data);
    for q in QUANTITIES {
        let _ = writeln!(o, "### {q}\n");
        checks_table(o, &rows(data, "Table 4", q, false));
    }
    table4_summaries(o, data);
}

/// How many athletes' `K*` (a) and (b) reproduce, and which are flagged.
fn k_star_summary(o: &mut String, data: &PaperData) {
    let k_rows = rows(data, "Table 4", "K*", false);
    let n_a = k_rows.iter().filter(|c| !c.flagged).count();
    let n_b = k_rows
        .iter()
        .filter(|c| c.recomputed.len() > 1 && close(c.recomputed[1].1, c.published))
        .count();
    let _ = writeln!(
        o,
        "The published K* is reproduced within 1 % by (a), Table 3's inputs, for {n_a} of {} \
         athletes, and by (b), Table 2's, for {n_b}: the paper computed from Table 3. Flagged \
         K*: {}.\n",
        k_rows.len(),
        data.flagged_k_star_ids().join(", ")
    );
}

/// Which athletes' published `t_a` follow Table 2's `v_y`, and which Table 3's `V_Y`.
fn flight_time_summary(o: &mut String, data: &PaperData) {
    let ta_rows = rows(data, "Table 4", "t_a (s)", false);
    let agreeing = |i: usize| -> Vec<&str> {
        ta_rows
            .iter()
            .filter(|c| c.recomputed.len() > i && c.agrees(c.recomputed[i].1))
            .map(|c| c.item.as_str())
            .collect()
    };
    let last = ta_rows
        .first()
        .map_or(0, |c| c.recomputed.len().saturating_sub(1));
    let by_table2 = agreeing(0);
    let _ = writeln!(
        o,
        "The published t_a = 2 v_y / g follows Table 2's v_y for {} ({} of {}) and Table 3's \
         V_Y (t_a = 2 V_Y sqrt(l0/g)) for {}: this report uses Table 2's v_x, v_y for t_a and \
         l_s in both (a) and (b), as section 5 describes.\n",
        by_table2.join(", "),
        by_table2.len(),
        ta_rows.len(),
        agreeing(last).join(", ")
    );
}

/// Table 4's EX and SD rows, in one table sorted by group and quantity.
fn table4_summaries(o: &mut String, data: &PaperData) {
    o.push_str("### Group means and standard deviations (Table 4's EX and SD rows)\n\n");
    o.push_str(
        "Each published EX / SD value is compared with the mean / sample SD of the published \
         rows above it (and the means with ours).\n\n",
    );
    let mut labelled: Vec<Check> = data
        .checks
        .iter()
        .filter(|c| c.table == "Table 4" && is_summary(c))
        .map(|c| Check {
            item: format!("{}: {}", c.item, c.quantity),
            ..c.clone()
        })
        .collect();
    labelled.sort_by(|a, b| a.item.cmp(&b.item));
    checks_table(o, &labelled.iter().collect::<Vec<_>>());
}

/// Section 5's Table 5: one table per error, the athletes' rows and then the groups'.
fn table5(o: &mut String, data: &PaperData) {
    o.push_str("## Section 5: relative errors against the video (Table 5)\n\n");
    o.push_str(
        "Published errors against ours ((a), (b)) and against the errors recomputed from the \
         published model and video columns of Table 4 (their internal consistency).\n\n",
    );
    for q in ERR_QUANTITIES {
        let _ = writeln!(o, "### {q}\n");
        let mut r = rows(data, "Table 5", q, false);
        r.extend(rows(data, "Table 5", q, true));
        checks_table(o, &r);
    }
}

/// Every flagged number, one line each, with its reason.
fn all_flagged(o: &mut String, data: &PaperData) {
    o.push_str("## All flagged numbers\n\n");
    for c in data.checks.iter().filter(|c| c.flagged) {
        let why = if c.why.is_empty() {
            String::new()
        } else {
            format!(" - {}", c.why)
        };
        let _ = writeln!(
            o,
            "- {} {} {}: published {}, recomputed {} ({}){why}",
            c.table,
            c.item,
            c.quantity,
            num(c.published),
            num(c.recomputed[0].1),
            pct(c.rel_diff(0), false),
        );
    }
}

#[cfg(test)]
mod tests {
    use crate::tests::outputs;

    #[test]
    fn report_flags_and_explains() {
        let out = &outputs().1;
        let rep = &out.report;
        for id in ["2AJ", "7KK", "8RM"] {
            let line = rep
                .lines()
                .find(|l| l.starts_with(&format!("| {id} | ")))
                .unwrap();
            assert!(line.contains("**FLAGGED**"), "{line}");
        }
        assert!(rep.contains("| 1EO | 81.579 |"));
        assert!(rep.contains("both were computed with alpha ~ 0.35, not Table 3's 0.37"));
        assert!(rep.contains("alpha is rounded"));
        assert!(rep.contains("the published rows give 0.1140"));
        assert!(rep.contains("fitted log-log slopes"));
        assert!(rep.contains("K~*/K* = 0.99"));
        // Every flagged check is listed at the end.
        let n = out.data.checks.iter().filter(|c| c.flagged).count();
        assert!(n > 0);
        assert!(rep.contains(&format!(
            "**{n} of {} published numbers are flagged.**",
            out.data.checks.len()
        )));
    }
}
