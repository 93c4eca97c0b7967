//! The checks of one athlete's row: each published Table 4 number against (a), (b) and the
//! row's own other columns, with the reasons for a difference; each published Table 5 error
//! against ours and against the errors recomputed from the published columns.

use super::{
    close, close_err, rd, rec, Check, BY_TABLE2, BY_TABLE3, ERR_ABS_TOL, ERR_QUANTITIES,
    FROM_PUBLISHED_COLUMNS, QUANTITIES,
};
use crate::athletes::{Athlete, AthleteResult, Errors, ModelValues};
use crate::G;

/// The checks of athlete `r`'s published numbers (none without published Table 4 values);
/// `all` are every athlete's results, to spot values printed twice.
pub(super) fn athlete_checks(r: &AthleteResult, all: &[AthleteResult]) -> Vec<Check> {
    let Some(published) = r.athlete.published else {
        return Vec::new();
    };
    let row = Row {
        r,
        a: &r.athlete,
        p: published,
        all,
        speed: (G * r.athlete.l0_m).sqrt(),
        time: (r.athlete.l0_m / G).sqrt(),
    };
    let mut out: Vec<Check> = (0..QUANTITIES.len())
        .filter_map(|i| row.table4_check(i))
        .collect();
    if let Some(pe) = row.a.published_errors {
        out.extend((0..ERR_QUANTITIES.len()).filter_map(|i| table5_check(r, &pe, i)));
    }
    out
}

/// One athlete's row as its checks see it.
struct Row<'a> {
    r: &'a AthleteResult,
    a: &'a Athlete,
    /// The published Table 4 values.
    p: ModelValues,
    all: &'a [AthleteResult],
    /// `sqrt(g l0)`, m/s.
    speed: f64,
    /// `sqrt(l0 / g)`, s.
    time: f64,
}

/// What the check of one published number builds up: the recomputations and the reasons.
struct Finding {
    /// The published value.
    pv: f64,
    /// The first recomputation differs from it.
    flagged: bool,
    rec: Vec<(String, f64)>,
    why: Vec<String>,
}

impl Row<'_> {
    /// The check of Table 4's `i`-th published column (see [`QUANTITIES`]), if it is printed.
    fn table4_check(&self, i: usize) -> Option<Check> {
        let pv = self.p.get(i)?;
        let mut rec = Vec::new();
        if let Some(m) = self.r.from_table3 {
            rec.push(super::rec(BY_TABLE3, m.get(i)));
        }
        rec.push(super::rec(BY_TABLE2, self.r.from_table2.get(i)));
        let mut f = Finding {
            pv,
            flagged: !close(rec[0].1, pv),
            rec,
            why: Vec::new(),
        };
        match i {
            0 | 1 => self.stiffness_or_time(i, &mut f),
            2 => self.contact_time(&mut f),
            3 => self.flight_time(&mut f),
            4 => self.step_time(&mut f),
            5 => self.step_length(&mut f),
            _ => {}
        }
        Some(Check {
            table: "Table 4".into(),
            item: self.a.id.clone(),
            quantity: QUANTITIES[i].to_string(),
            published: pv,
            recomputed: f.rec,
            abs_tol: 0.0,
            flagged: f.flagged,
            why: f.why.join("; "),
        })
    }

    /// `K*` (`i = 0`) or `T*` (`i = 1`): which inputs reproduce it, whether it is a typo, a
    /// value printed for another athlete too, or the one of another alpha.
    fn stiffness_or_time(&self, i: usize, f: &mut Finding) {
        let b_ok = close(self.r.from_table2.get(i), f.pv);
        f.why.extend(self.inputs_reason(f.flagged, b_ok));
        if !f.flagged {
            return;
        }
        if i == 1 {
            f.why.extend(self.t_star_typo_reason(f.pv));
        }
        f.why.extend(self.same_value_reason(i, f.pv));
        f.why.extend(self.alpha_reason(i));
    }

    /// Whether Table 2's or Table 3's `V_X`, `V_Y` explain the (dis)agreement, given whether
    /// (a) is `flagged` and (b) agrees.
    fn inputs_reason(&self, flagged: bool, b_ok: bool) -> Option<String> {
        let (Some(vx3), Some(vy3)) = (self.a.vx_froude, self.a.vy_froude) else {
            return None;
        };
        let (vx2, vy2) = (self.a.vx_m_s / self.speed, self.a.vy_m_s / self.speed);
        let inputs_differ = (vx2 - vx3).abs() > 0.005 || (vy2 - vy3).abs() > 0.005;
        if !flagged && !b_ok {
            Some(format!(
                "the paper used Table 3's inputs: Table 2 gives V_X = v_x/sqrt(g l0) = \
                 {vx2:.3}, V_Y = {vy2:.3} (Table 3: {vx3}, {vy3})"
            ))
        } else if flagged && b_ok {
            Some(format!(
                "Table 3's V_X = {vx3}, V_Y = {vy3} are rounded; from Table 2's \
                 v_x/sqrt(g l0) = {vx2:.3}, v_y/sqrt(g l0) = {vy2:.3} the published \
                 value is reproduced"
            ))
        } else if flagged && inputs_differ {
            Some(format!(
                "Table 2 gives V_X = {vx2:.3}, V_Y = {vy2:.3} (Table 3: {vx3}, {vy3}); \
                 neither reproduces it"
            ))
        } else {
            None
        }
    }

    /// A flagged `T*` whose row's own `t_c*` agrees with our `T*`, not with the printed one.
    fn t_star_typo_reason(&self, pv: f64) -> Option<String> {
        let (Some(tc), Some(m)) = (self.p.t_c_s, self.r.from_table3) else {
            return None;
        };
        let ours = self.time * m.t_star;
        let printed = self.time * pv;
        (close(ours, tc) && !close(printed, tc)).then(|| {
            format!(
                "the row's own t_c* = {tc} agrees with sqrt(l0/g) x our T* \
                 ({ours:.4}), not with the printed T* ({printed:.4}): the printed \
                 T* looks like a typo"
            )
        })
    }

    /// The other athletes whose published column `i` is the same number.
    fn same_value_reason(&self, i: usize, pv: f64) -> Option<String> {
        let same: Vec<&str> = self
            .all
            .iter()
            .filter(|o| {
                o.athlete.id != self.a.id
                    && o.athlete.published.and_then(|op| op.get(i)) == Some(pv)
            })
            .map(|o| o.athlete.id.as_str())
            .collect();
        // At most a few names, so that the report grows linearly with the athletes.
        const SHOWN: usize = 8;
        (!same.is_empty()).then(|| {
            let more = same.len().saturating_sub(SHOWN);
            let names = same[..same.len().min(SHOWN)].join(", ");
            if more > 0 {
                format!("the same printed value as {names}'s and {more} other athletes'")
            } else {
                format!("the same printed value as {names}'s")
            }
        })
    }

    /// The alpha that reproduces the published `K*` (`i = 0`) or `T*` (`i = 1`), against
    /// Table 3's alpha and the one the other quantity needs.
    fn alpha_reason(&self, i: usize) -> Option<String> {
        let (k, t) = (self.r.alpha_for_published_k, self.r.alpha_for_published_t);
        let (implied, other, q, other_q) = if i == 0 {
            (k, t, "K*", "T*")
        } else {
            (t, k, "T*", "K*")
        };
        let ia = implied?;
        let al = self.a.alpha_rad_from_vertical;
        let mut s = format!(
            "with Table 3's V_X, V_Y the published {q} needs alpha = {ia:.4} (Table 3: {al})"
        );
        if (ia * 100.0).round() / 100.0 == al {
            s.push_str(", which Table 3 rounds to its value: alpha is rounded");
        } else if let Some(o) = other {
            if (o - ia).abs() < 0.005 {
                s.push_str(&format!(
                    "; the published {other_q} needs alpha = {o:.4} too: both were computed \
                     with alpha ~ {:.2}, not Table 3's {al}",
                    0.5 * (o + ia)
                ));
            } else {
                s.push_str(&format!(
                    "; but the published {other_q} needs alpha = {o:.4}: no single alpha \
                     explains both"
                ));
            }
        }
        Some(s)
    }

    /// `t_c*` against `sqrt(l0/g)` times the published `T*`.
    fn contact_time(&self, f: &mut Finding) {
        let Some(t) = self.p.t_star else { return };
        let v = self.time * t;
        f.rec.push(rec("sqrt(l0/g) x published T*", v));
        if !close(v, f.pv) {
            f.why.push(format!(
                "inconsistent with the published T* = {t}: sqrt(l0/g) T* = {v:.4}"
            ));
        } else if f.flagged {
            f.why.push(format!(
                "consistent with the published T* (sqrt(l0/g) T* = {v:.4}): the difference \
                 comes from T*"
            ));
        }
    }

    /// `t_a` against `2 V_Y sqrt(l0/g)` from Table 3's `V_Y`.
    fn flight_time(&self, f: &mut Finding) {
        let Some(ta3) = self.r.t_a_from_vy_froude else {
            return;
        };
        f.rec.push(rec("2 V_Y sqrt(l0/g) (Table 3's V_Y)", ta3));
        let vy_implied = G * f.pv / 2.0;
        let vy = self.a.vy_m_s;
        f.why.push(if f.flagged && close(ta3, f.pv) {
            format!(
                "computed from Table 3's V_Y (2 V_Y sqrt(l0/g) = {ta3:.4}), not from Table 2's \
                 v_y = {vy} m/s (which would need v_y = {vy_implied:.3})"
            )
        } else if f.flagged {
            format!(
                "neither Table 2's v_y nor Table 3's V_Y reproduces it; it implies v_y = g t_a \
                 / 2 = {vy_implied:.3} m/s (Table 2: {vy})"
            )
        } else {
            "= 2 v_y / g from Table 2's v_y".into()
        });
    }

    /// `t_s` against the row's own `t_c* + 2 t_a`.
    fn step_time(&self, f: &mut Finding) {
        let (Some(tc), Some(ta)) = (self.p.t_c_s, self.p.t_a_s) else {
            return;
        };
        let v = tc + 2.0 * ta;
        f.rec.push(rec("published t_c* + 2 t_a", v));
        if !close(v, f.pv) {
            f.why.push(format!(
                "inconsistent with its own row: t_c* + 2 t_a = {tc} + 2 x {ta} = {v:.3}"
            ));
        } else if f.flagged {
            f.why.push(format!(
                "= published t_c* + 2 t_a ({v:.3}): follows the row's t_c* and t_a"
            ));
        }
    }

    /// `l_s` against the variants of (41): Table 3's Froude numbers as speeds, or Table 2's
    /// `v_x` with the published `t_a`.
    fn step_length(&self, f: &mut Finding) {
        let a = self.a;
        let mut alts = Vec::new();
        if let Some(v) = self.r.l_s_from_froude {
            alts.push(("Table 3's V_X, V_Y as speeds", v));
        }
        if let Some(ta) = self.p.t_a_s {
            let two_l_sin = 2.0 * a.l0_m * a.alpha_rad_from_vertical.sin();
            alts.push((
                "Table 2's v_x with the published t_a",
                two_l_sin + a.vx_m_s * ta,
            ));
        }
        f.rec.extend(alts.iter().map(|(n, v)| rec(n, *v)));
        if !f.flagged {
            return;
        }
        let ok: Vec<&str> = alts
            .iter()
            .filter(|(_, v)| close(*v, f.pv))
            .map(|(n, _)| *n)
            .collect();
        f.why.push(if ok.is_empty() {
            format!(
                "not reproduced by any variant of (41): {}",
                fmt_alts(&alts, f.pv)
            )
        } else {
            format!("reproduced with {}", ok.join(" and "))
        });
    }
}

/// `name = value (difference %)` for each alternative, against the published `p`.
fn fmt_alts(alts: &[(&str, f64)], p: f64) -> String {
    alts.iter()
        .map(|(name, v)| format!("{name} = {v:.4} ({:+.1} %)", 100.0 * rd(*v, p)))
        .collect::<Vec<_>>()
        .join("; ")
}

/// The check of athlete `r`'s `i`-th published Table 5 error (see [`ERR_QUANTITIES`]), if it
/// is printed and something recomputes it.
fn table5_check(r: &AthleteResult, published: &Errors, i: usize) -> Option<Check> {
    let pv = published.get(i)?;
    let from_published = r.errors_from_published.and_then(|e| e.get(i));
    let recomputed: Vec<(String, f64)> = [
        (BY_TABLE3, r.errors_a.and_then(|e| e.get(i))),
        (BY_TABLE2, r.errors_b.and_then(|e| e.get(i))),
        (FROM_PUBLISHED_COLUMNS, from_published),
    ]
    .into_iter()
    .filter_map(|(how, e)| e.map(|e| rec(how, e)))
    .collect();
    let first = recomputed.first()?.1;
    let flagged = !close_err(first, pv);
    Some(Check {
        table: "Table 5".into(),
        item: r.athlete.id.clone(),
        quantity: ERR_QUANTITIES[i].to_string(),
        published: pv,
        recomputed,
        abs_tol: ERR_ABS_TOL,
        flagged,
        why: from_published.map_or(String::new(), |e| error_reason(e, pv, flagged)),
    })
}

/// A published error `pv` against `e`, the error recomputed from the published Table 4
/// columns.
fn error_reason(e: f64, pv: f64, flagged: bool) -> String {
    if !close_err(e, pv) {
        let mut why =
            format!("inconsistent with Table 4's own model and video columns, which give {e:.4}");
        if (e - 10.0 * pv).abs() < 0.001 || (pv - 10.0 * e).abs() < 0.001 {
            why.push_str(" (a factor of 10: a misplaced digit)");
        }
        why
    } else if flagged {
        format!(
            "follows Table 4's published columns ({e:.4}); the difference comes from the model \
             values"
        )
    } else {
        String::new()
    }
}
