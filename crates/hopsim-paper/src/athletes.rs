//! Section 5's athletes: the athletes file (Tables 2-3's inputs, Table 4-5's published
//! values), the model's values per athlete and per group, and Tables 4-5 as CSV.

use super::{bvp_error, PaperError, G};
use hopsim_analysis::apex::sweep::par_map;
use hopsim_core::bvp::{self, BvpError};
use hopsim_core::model::Touchdown;
use hopsim_core::stance::NumericalStance;
use hopsim_core::table::Value;
use hopsim_io::export::{csv_bytes, ExportError};
use serde::{Deserialize, Serialize};
use std::collections::BTreeSet;
use std::f64::consts::PI;
use std::path::Path;

/// The two groups of runners.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Group {
    /// Sprinters.
    Sprint,
    /// Long-distance runners.
    LongDistance,
}

impl Group {
    /// The name used in the athletes file, the CSVs and the report.
    pub fn name(&self) -> &'static str {
        match self {
            Group::Sprint => "sprint",
            Group::LongDistance => "long_distance",
        }
    }
}

/// Model columns of Table 4 (any may be absent).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelValues {
    /// Dimensionless stiffness `K*`.
    pub k_star: Option<f64>,
    /// Dimensionless contact time `T*`.
    pub t_star: Option<f64>,
    /// Contact time `t_c* = sqrt(l0/g) T*` (40), s.
    pub t_c_s: Option<f64>,
    /// Aerial time `t_a`, s.
    pub t_a_s: Option<f64>,
    /// Step time `t_s`, s.
    pub t_s_s: Option<f64>,
    /// Step length `l_s` (41), m.
    pub l_s_m: Option<f64>,
}

/// Video columns of Table 4 (any may be absent).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VideoValues {
    /// Contact time, s.
    pub t_c_s: Option<f64>,
    /// Aerial time, s.
    pub t_a_s: Option<f64>,
    /// Step time, s.
    pub t_s_s: Option<f64>,
    /// Step length, m.
    pub l_s_m: Option<f64>,
}

/// Relative errors (42) of Table 5 (any may be absent).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Errors {
    /// Of the contact time.
    pub t_c: Option<f64>,
    /// Of the aerial time.
    pub t_a: Option<f64>,
    /// Of the step time.
    pub t_s: Option<f64>,
    /// Of the step length.
    pub l_s: Option<f64>,
}

impl VideoValues {
    /// The `i`-th column: `t_c`, `t_a`, `t_s`, `l_s`.
    pub(super) fn get(&self, i: usize) -> Option<f64> {
        [self.t_c_s, self.t_a_s, self.t_s_s, self.l_s_m][i]
    }
}

impl Errors {
    /// The `i`-th column: `t_c`, `t_a`, `t_s`, `l_s`.
    pub(super) fn get(&self, i: usize) -> Option<f64> {
        [self.t_c, self.t_a, self.t_s, self.l_s][i]
    }

    /// Relative errors (42) `|m - v| / v` of the model's `t_c`, `t_a`, `t_s`, `l_s` against
    /// the video's (absent where either is).
    fn between(model: [Option<f64>; 4], video: &VideoValues) -> Errors {
        let e = |i: usize| {
            let (m, v) = (model[i]?, video.get(i)?);
            Some(((m - v) / v).abs())
        };
        Errors {
            t_c: e(0),
            t_a: e(1),
            t_s: e(2),
            l_s: e(3),
        }
    }
}

/// One athlete: Table 2's measurements, Table 3's dimensionless inputs, Table 4's video
/// columns and, optionally, the published model values and errors.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Athlete {
    /// Unique id (`"1EO"`, ...).
    pub id: String,
    /// The athlete's group.
    pub group: Group,
    /// Recorded, not used.
    pub sex: Option<String>,
    /// Recorded, not used.
    pub mass_kg: Option<f64>,
    /// Leg length `l0`, m (Table 2).
    pub l0_m: f64,
    /// Horizontal touchdown speed, m/s (Table 2).
    pub vx_m_s: f64,
    /// Vertical touchdown speed, m/s, downward (Table 2).
    pub vy_m_s: f64,
    /// Table 3's horizontal Froude number.
    #[serde(rename = "VX")]
    pub vx_froude: Option<f64>,
    /// Table 3's vertical Froude number.
    #[serde(rename = "VY")]
    pub vy_froude: Option<f64>,
    /// Leg angle at touchdown, rad from the vertical (Table 3).
    pub alpha_rad_from_vertical: f64,
    /// Table 4's video columns.
    pub video: Option<VideoValues>,
    /// Table 4's published model columns.
    pub published: Option<ModelValues>,
    /// Table 5's published errors.
    pub published_errors: Option<Errors>,
}

/// A group's published summary rows (Table 4's EX and SD rows, Table 5's mean errors).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GroupStats {
    /// The group these rows summarise.
    pub group: Group,
    /// Table 4's EX row of the model columns.
    pub published_mean: Option<ModelValues>,
    /// Table 4's SD row of the model columns.
    pub published_sd: Option<ModelValues>,
    /// Table 4's EX row of the video columns.
    pub video_mean: Option<VideoValues>,
    /// Table 4's SD row of the video columns.
    pub video_sd: Option<VideoValues>,
    /// Table 5's mean errors.
    pub published_mean_errors: Option<Errors>,
}

/// The contents of an athletes file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AthleteFile {
    /// The `[[athlete]]` tables, in file order.
    #[serde(default)]
    pub athlete: Vec<Athlete>,
    /// The `[[group]]` tables.
    #[serde(default)]
    pub group: Vec<GroupStats>,
}

impl AthleteFile {
    /// Parses and checks an athletes file; errors name the file and the offending key.
    pub fn parse(text: &str, path: &Path) -> Result<Self, PaperError> {
        let err = |message: String| PaperError::Athletes {
            path: path.to_path_buf(),
            message,
        };
        let file: AthleteFile = toml::from_str(text).map_err(|e| {
            err(hopsim_core::text::cut_lines(
                e.to_string().trim_end(),
                hopsim_core::text::MAX_MESSAGE_LINE,
            ))
        })?;
        if file.athlete.is_empty() {
            return Err(err("no [[athlete]] entries".into()));
        }
        let mut seen = BTreeSet::new();
        for a in &file.athlete {
            if !seen.insert(a.id.clone()) {
                return Err(err(format!("athlete id {:?} appears twice", a.id)));
            }
            a.check()
                .map_err(|m| err(format!("athlete {:?}: {m}", a.id)))?;
        }
        Ok(file)
    }

    /// The shipped athletes file (`scenarios/athletes.toml`, the paper's Tables 2-5), compiled
    /// into the library so that it needs no file at run time.
    pub fn shipped() -> Result<Self, PaperError> {
        Self::parse(
            include_str!("../../../scenarios/athletes.toml"),
            Path::new(super::DEFAULT_ATHLETES_PATH),
        )
    }

    /// Reads and parses a file (a regular file of at most
    /// [`hopsim_io::export::MAX_INPUT_BYTES`]).
    pub fn load(path: &Path) -> Result<Self, PaperError> {
        let text = hopsim_io::export::read_input(path).map_err(|source| PaperError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Self::parse(&text, path)
    }
}

impl Athlete {
    /// Checks the values a file cannot be used without; the error names the key.
    fn check(&self) -> Result<(), String> {
        let positive = |key: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(format!("{key} must be a positive number, got {v}"))
            }
        };
        positive("l0_m", self.l0_m)?;
        positive("vx_m_s", self.vx_m_s)?;
        positive("vy_m_s", self.vy_m_s)?;
        if let Some(v) = self.vx_froude {
            positive("VX", v)?;
        }
        if let Some(v) = self.vy_froude {
            positive("VY", v)?;
        }
        let al = self.alpha_rad_from_vertical;
        if !(al > 0.0 && al < PI / 2.0) {
            return Err(format!(
                "alpha_rad_from_vertical must be in (0, pi/2), got {al} (is it in degrees, or \
                 measured from the horizontal?)"
            ));
        }
        Ok(())
    }
}

/// The model's values for one athlete (one set of inputs).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ModelResult {
    /// The `V_X` used.
    pub vx_froude: f64,
    /// The `V_Y` used.
    pub vy_froude: f64,
    /// The alpha used, rad from the vertical.
    pub alpha: f64,
    /// Dimensionless stiffness `K*` of the symmetric stance.
    pub k_star: f64,
    /// Its dimensionless contact time `T*`.
    pub t_star: f64,
    /// `t_c* = sqrt(l0/g) T*` (40), s.
    pub t_c_s: f64,
    /// `t_a = 2 v_y / g` (5), s.
    pub t_a_s: f64,
    /// `t_s = t_c* + 2 t_a`, s.
    pub t_s_s: f64,
    /// `l_s = 2 l0 sin(alpha) + v_x t_a` (41), m.
    pub l_s_m: f64,
}

impl ModelResult {
    /// The `i`-th column of Table 4: `K*`, `T*`, `t_c*`, `t_a`, `t_s`, `l_s`.
    pub(super) fn get(&self, i: usize) -> f64 {
        [
            self.k_star,
            self.t_star,
            self.t_c_s,
            self.t_a_s,
            self.t_s_s,
            self.l_s_m,
        ][i]
    }

    /// Relative errors (42) against the video.
    pub fn errors(&self, video: &VideoValues) -> Errors {
        Errors::between([2, 3, 4, 5].map(|i| Some(self.get(i))), video)
    }
}

impl ModelValues {
    /// The `i`-th column of Table 4: `K*`, `T*`, `t_c*`, `t_a`, `t_s`, `l_s`.
    pub(super) fn get(&self, i: usize) -> Option<f64> {
        [
            self.k_star,
            self.t_star,
            self.t_c_s,
            self.t_a_s,
            self.t_s_s,
            self.l_s_m,
        ][i]
    }
}

/// The model for dimensionless inputs `(V_X, V_Y, alpha)`, with the flight quantities from the
/// measured speeds `v_x`, `v_y` (m/s).
pub fn athlete_model(
    stance: &NumericalStance,
    l0_m: f64,
    td: Touchdown,
    vx_m_s: f64,
    vy_m_s: f64,
) -> Result<ModelResult, BvpError> {
    let s = bvp::solve(&td, stance)?;
    let t_c = (l0_m / G).sqrt() * s.t_star;
    let t_a = 2.0 * vy_m_s / G;
    Ok(ModelResult {
        vx_froude: td.vx,
        vy_froude: td.vy,
        alpha: td.alpha,
        k_star: s.k_star,
        t_star: s.t_star,
        t_c_s: t_c,
        t_a_s: t_a,
        t_s_s: t_c + 2.0 * t_a,
        l_s_m: 2.0 * l0_m * td.alpha.sin() + vx_m_s * t_a,
    })
}

/// Everything computed for one athlete.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AthleteResult {
    /// The athlete's inputs and published values.
    pub athlete: Athlete,
    /// (a) from Table 3's `V_X`, `V_Y`, alpha (the paper's way); flight times from Table 2.
    pub from_table3: Option<ModelResult>,
    /// (b) from Table 2: `V_X = v_x/sqrt(g l0)`, `V_Y = v_y/sqrt(g l0)`, alpha from Table 3.
    pub from_table2: ModelResult,
    /// Errors (42) of (a) against the video.
    pub errors_a: Option<Errors>,
    /// Errors (42) of (b) against the video.
    pub errors_b: Option<Errors>,
    /// Errors (42) recomputed from the published model and video columns of Table 4.
    pub errors_from_published: Option<Errors>,
    /// `t_a = 2 V_Y sqrt(l0/g)` from Table 3's `V_Y` (an alternative to Table 2's `v_y`).
    pub t_a_from_vy_froude: Option<f64>,
    /// `l_s` with Table 3's Froude numbers turned back into speeds.
    pub l_s_from_froude: Option<f64>,
    /// The alpha (with Table 3's `V_X`, `V_Y`) whose `K*` is the published one.
    pub alpha_for_published_k: Option<f64>,
    /// The alpha (with Table 3's `V_X`, `V_Y`) whose `T*` is the published one.
    pub alpha_for_published_t: Option<f64>,
}

/// Group means (and sample standard deviations of the published rows).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct GroupResult {
    /// The group.
    pub group: Group,
    /// Its athletes, in file order.
    pub ids: Vec<String>,
    /// Mean of (a)'s Table 4 columns (None unless every athlete has (a)).
    pub mean_a: Option<[f64; 6]>,
    /// Mean of (b)'s Table 4 columns.
    pub mean_b: [f64; 6],
    /// Mean of the published per-athlete model values (None where some are absent).
    pub mean_of_published: [Option<f64>; 6],
    /// Sample SD of the published per-athlete model values (None where some are absent).
    pub sd_of_published: [Option<f64>; 6],
    /// Mean of the per-athlete video values (None where some are absent).
    pub mean_of_video: [Option<f64>; 4],
    /// Sample SD of the per-athlete video values (None where some are absent).
    pub sd_of_video: [Option<f64>; 4],
    /// Mean errors (42) of (a).
    pub mean_errors_a: [Option<f64>; 4],
    /// Mean errors (42) of (b).
    pub mean_errors_b: [Option<f64>; 4],
    /// Mean of the published per-athlete errors.
    pub mean_of_published_errors: [Option<f64>; 4],
    /// Mean of the errors recomputed from the published Table 4 columns.
    pub mean_errors_from_published: [Option<f64>; 4],
    /// The group's published summary rows, if the file has them.
    pub published: Option<GroupStats>,
}

fn mean_sd(v: &[Option<f64>]) -> (Option<f64>, Option<f64>) {
    if v.is_empty() || v.iter().any(|x| x.is_none()) {
        return (None, None);
    }
    let x: Vec<f64> = v.iter().flatten().copied().collect();
    let n = x.len() as f64;
    let m = x.iter().sum::<f64>() / n;
    let sd =
        (x.len() > 1).then(|| (x.iter().map(|v| (v - m).powi(2)).sum::<f64>() / (n - 1.0)).sqrt());
    (Some(m), sd)
}

/// The alpha in `[0.6 alpha0, 1.4 alpha0]` at which `K*` (`use_t = false`) or `T*` equals
/// `target`, by bisection (`K*` falls and `T*` grows with alpha).
fn alpha_for(
    stance: &NumericalStance,
    vx: f64,
    vy: f64,
    alpha0: f64,
    target: f64,
    use_t: bool,
) -> Option<f64> {
    let f = |a: f64| {
        bvp::solve(&Touchdown::new(vx, vy, a), stance).map(|s| {
            if use_t {
                target - s.t_star
            } else {
                s.k_star - target
            }
        })
    };
    let (mut lo, mut hi) = (0.6 * alpha0, 1.4 * alpha0);
    if !(f(lo).ok()? > 0.0 && f(hi).ok()? < 0.0) {
        return None;
    }
    for _ in 0..40 {
        let mid = 0.5 * (lo + hi);
        if f(mid).ok()? > 0.0 {
            lo = mid
        } else {
            hi = mid
        }
    }
    Some(0.5 * (lo + hi))
}

fn athlete_result(stance: &NumericalStance, a: &Athlete) -> Result<AthleteResult, PaperError> {
    let bvp_err = |way: &str| bvp_error(format!("athlete {} ({way})", a.id));
    let scale = (G * a.l0_m).sqrt();
    let alpha = a.alpha_rad_from_vertical;
    let td_a = match (a.vx_froude, a.vy_froude) {
        (Some(vx), Some(vy)) => Some(Touchdown::new(vx, vy, alpha)),
        _ => None,
    };
    let from_table3 = td_a
        .map(|td| athlete_model(stance, a.l0_m, td, a.vx_m_s, a.vy_m_s))
        .transpose()
        .map_err(bvp_err("Table 3 inputs"))?;
    let td_b = Touchdown::new(a.vx_m_s / scale, a.vy_m_s / scale, alpha);
    let from_table2 = athlete_model(stance, a.l0_m, td_b, a.vx_m_s, a.vy_m_s)
        .map_err(bvp_err("Table 2 inputs"))?;
    let errors_a = a
        .video
        .as_ref()
        .and_then(|v| from_table3.map(|m| m.errors(v)));
    let errors_b = a.video.as_ref().map(|v| from_table2.errors(v));
    let errors_from_published = match (&a.published, &a.video) {
        (Some(p), Some(v)) => Some(Errors::between([2, 3, 4, 5].map(|i| p.get(i)), v)),
        _ => None,
    };
    let t_a_from_vy_froude = a.vy_froude.map(|vy| 2.0 * vy * (a.l0_m / G).sqrt());
    let l_s_from_froude = match (a.vx_froude, t_a_from_vy_froude) {
        (Some(vx), Some(ta)) => Some(2.0 * a.l0_m * alpha.sin() + vx * scale * ta),
        _ => None,
    };
    let implied = |v: Option<f64>, use_t: bool| match (td_a, v) {
        (Some(td), Some(v)) => alpha_for(stance, td.vx, td.vy, alpha, v, use_t),
        _ => None,
    };
    let alpha_for_published_k = implied(a.published.and_then(|p| p.k_star), false);
    let alpha_for_published_t = implied(a.published.and_then(|p| p.t_star), true);
    Ok(AthleteResult {
        athlete: a.clone(),
        from_table3,
        from_table2,
        errors_a,
        errors_b,
        errors_from_published,
        t_a_from_vy_froude,
        l_s_from_froude,
        alpha_for_published_k,
        alpha_for_published_t,
    })
}

/// Every group's means, in [`Group`] order, with its published rows from `file`.
fn group_results(file: &AthleteFile, rows: &[AthleteResult]) -> Vec<GroupResult> {
    let groups: BTreeSet<Group> = rows.iter().map(|r| r.athlete.group).collect();
    groups
        .into_iter()
        .map(|g| group_result(file, rows, g))
        .collect()
}

/// Group `g`'s means (and sample SDs of the published and video rows).
fn group_result(file: &AthleteFile, rows: &[AthleteResult], g: Group) -> GroupResult {
    let rs: Vec<&AthleteResult> = rows.iter().filter(|r| r.athlete.group == g).collect();
    let col = |f: &dyn Fn(&AthleteResult) -> Option<f64>| -> (Option<f64>, Option<f64>) {
        mean_sd(&rs.iter().map(|r| f(r)).collect::<Vec<_>>())
    };
    let mean_a = rs.iter().all(|r| r.from_table3.is_some()).then(|| {
        std::array::from_fn(|i| {
            col(&|r| r.from_table3.map(|m| m.get(i)))
                .0
                .unwrap_or(f64::NAN)
        })
    });
    let mean_b =
        std::array::from_fn(|i| col(&|r| Some(r.from_table2.get(i))).0.unwrap_or(f64::NAN));
    let published: [(Option<f64>, Option<f64>); 6] =
        std::array::from_fn(|i| col(&|r| r.athlete.published.and_then(|p| p.get(i))));
    let video: [(Option<f64>, Option<f64>); 4] =
        std::array::from_fn(|i| col(&|r| r.athlete.video.and_then(|v| v.get(i))));
    let mean_errors = |f: &dyn Fn(&AthleteResult) -> Option<Errors>| -> [Option<f64>; 4] {
        std::array::from_fn(|i| col(&|r| f(r).and_then(|e| e.get(i))).0)
    };
    GroupResult {
        group: g,
        ids: rs.iter().map(|r| r.athlete.id.clone()).collect(),
        mean_a,
        mean_b,
        mean_of_published: published.map(|p| p.0),
        sd_of_published: published.map(|p| p.1),
        mean_of_video: video.map(|p| p.0),
        sd_of_video: video.map(|p| p.1),
        mean_errors_a: mean_errors(&|r| r.errors_a),
        mean_errors_b: mean_errors(&|r| r.errors_b),
        mean_of_published_errors: mean_errors(&|r| r.athlete.published_errors),
        mean_errors_from_published: mean_errors(&|r| r.errors_from_published),
        published: file.group.iter().find(|s| s.group == g).cloned(),
    }
}

/// Section 5 recomputed.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AthleteTables {
    /// One result per athlete that could be computed, in file order.
    pub rows: Vec<AthleteResult>,
    /// One result per group present, in [`Group`] order (of the computed athletes).
    pub groups: Vec<GroupResult>,
    /// The athletes whose boundary-value problem has no solution: id and why, in file order.
    pub not_computable: Vec<(String, String)>,
}

/// Computes Tables 4-5 for every athlete of `file` (in parallel, in file order). An athlete
/// whose boundary-value problem has no solution is recorded in
/// [`AthleteTables::not_computable`] with the reason, and the others are computed.
pub fn athlete_tables(
    stance: &NumericalStance,
    file: &AthleteFile,
) -> Result<AthleteTables, PaperError> {
    let mut rows = Vec::with_capacity(file.athlete.len());
    let mut not_computable = Vec::new();
    for (a, r) in
        file.athlete
            .iter()
            .zip(par_map(&file.athlete, |a| athlete_result(stance, a), &()))
    {
        match r {
            Ok(r) => rows.push(r),
            Err(e @ PaperError::Bvp { .. }) => not_computable.push((a.id.clone(), e.to_string())),
            Err(e) => return Err(e),
        }
    }
    let groups = group_results(file, &rows);
    Ok(AthleteTables {
        rows,
        groups,
        not_computable,
    })
}

// The `source` column of Tables 4-5's CSVs.
const PUBLISHED: &str = "published";
const MODEL_A: &str = "model_a_table3_inputs";
const MODEL_B: &str = "model_b_table2_inputs";
const VIDEO: &str = "video";
const FROM_PUBLISHED: &str = "from_published_table4";

/// The `id` of a group's rows.
const GROUP_ID: &str = "mean";

/// A row of Tables 4-5's CSVs: `id`, `group`, `source`, then the values (empty where absent).
fn csv_row(
    id: &str,
    group: Group,
    source: &str,
    values: impl IntoIterator<Item = Option<f64>>,
) -> Vec<Value> {
    let mut r = vec![
        Value::from(id.to_string()),
        Value::from(group.name()),
        Value::from(source.to_string()),
    ];
    r.extend(values.into_iter().map(Value::from));
    r
}

/// A row of Table 4: the inputs `(V_X, V_Y, alpha)`, then the six model columns.
fn table4_row(
    id: &str,
    group: Group,
    source: &str,
    inputs: [Option<f64>; 3],
    values: [Option<f64>; 6],
) -> Vec<Value> {
    csv_row(id, group, source, inputs.into_iter().chain(values))
}

/// The video's `t_c`, `t_a`, `t_s`, `l_s` in Table 4's model columns (no `K*`, `T*`).
fn video_columns(v: [Option<f64>; 4]) -> [Option<f64>; 6] {
    [None, None, v[0], v[1], v[2], v[3]]
}

/// Table 4 as CSV: per athlete the published, (a), (b) and video rows; per group the means.
pub(super) fn table4_csv(t: &AthleteTables) -> Result<Vec<u8>, ExportError> {
    let mut rows: Vec<Vec<Value>> = t.rows.iter().flat_map(table4_athlete_rows).collect();
    rows.extend(t.groups.iter().flat_map(table4_group_rows));
    csv_bytes(
        &[
            "id",
            "group",
            "source",
            "vx_froude",
            "vy_froude",
            "alpha_rad_from_vertical",
            "k_star",
            "t_star",
            "t_c_s",
            "t_a_s",
            "t_s_s",
            "l_s_m",
        ],
        &rows,
    )
}

/// One athlete's rows of Table 4: published, (a), (b), video (each where present).
fn table4_athlete_rows(r: &AthleteResult) -> Vec<Vec<Value>> {
    let a = &r.athlete;
    let row = |source: &str, inputs, values| table4_row(&a.id, a.group, source, inputs, values);
    let mut rows = Vec::new();
    if let Some(p) = a.published {
        let inputs = [a.vx_froude, a.vy_froude, Some(a.alpha_rad_from_vertical)];
        rows.push(row(PUBLISHED, inputs, std::array::from_fn(|i| p.get(i))));
    }
    for (source, m) in [(MODEL_A, r.from_table3), (MODEL_B, Some(r.from_table2))] {
        if let Some(m) = m {
            let inputs = [m.vx_froude, m.vy_froude, m.alpha].map(Some);
            rows.push(row(source, inputs, std::array::from_fn(|i| Some(m.get(i)))));
        }
    }
    if let Some(v) = a.video {
        rows.push(row(
            VIDEO,
            [None; 3],
            video_columns([0, 1, 2, 3].map(|i| v.get(i))),
        ));
    }
    rows
}

/// One group's mean rows of Table 4: published, (a), (b), video.
fn table4_group_rows(g: &GroupResult) -> Vec<Vec<Value>> {
    let row = |source: &str, values| table4_row(GROUP_ID, g.group, source, [None; 3], values);
    let mut rows = Vec::new();
    if let Some(m) = g.published.as_ref().and_then(|p| p.published_mean) {
        rows.push(row(PUBLISHED, std::array::from_fn(|i| m.get(i))));
    }
    if let Some(m) = g.mean_a {
        rows.push(row(MODEL_A, m.map(Some)));
    }
    rows.push(row(MODEL_B, g.mean_b.map(Some)));
    rows.push(row(VIDEO, video_columns(g.mean_of_video)));
    rows
}

/// Table 5 as CSV: per athlete and per group the published, (a), (b) and recomputed-from-
/// Table-4 errors.
pub(super) fn table5_csv(t: &AthleteTables) -> Result<Vec<u8>, ExportError> {
    let cols = |e: Errors| -> [Option<f64>; 4] { std::array::from_fn(|i| e.get(i)) };
    let mut rows: Vec<Vec<Value>> = Vec::new();
    for r in &t.rows {
        let a = &r.athlete;
        let errors = [
            (PUBLISHED, a.published_errors.map(cols)),
            (MODEL_A, r.errors_a.map(cols)),
            (MODEL_B, r.errors_b.map(cols)),
            (FROM_PUBLISHED, r.errors_from_published.map(cols)),
        ];
        rows.extend(table5_rows(&a.id, a.group, errors));
    }
    for g in &t.groups {
        let published = g.published.as_ref().and_then(|p| p.published_mean_errors);
        let errors = [
            (PUBLISHED, published.map(cols)),
            (MODEL_A, Some(g.mean_errors_a)),
            (MODEL_B, Some(g.mean_errors_b)),
            (FROM_PUBLISHED, Some(g.mean_errors_from_published)),
        ];
        rows.extend(table5_rows(GROUP_ID, g.group, errors));
    }
    csv_bytes(
        &[
            "id", "group", "source", "err_t_c", "err_t_a", "err_t_s", "err_l_s",
        ],
        &rows,
    )
}

/// The rows of Table 5 for one athlete or group: one per source whose errors are present.
fn table5_rows(
    id: &str,
    group: Group,
    errors: [(&str, Option<[Option<f64>; 4]>); 4],
) -> Vec<Vec<Value>> {
    errors
        .into_iter()
        .filter_map(|(source, e)| e.map(|e| csv_row(id, group, source, e)))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::checks;

    #[test]
    fn athletes_file_errors_name_the_file_and_key() {
        let path = Path::new("my_athletes.toml");
        let base = "[[athlete]]\nid = \"X\"\ngroup = \"sprint\"\nl0_m = 1.0\nvx_m_s = 5.0\n\
                    vy_m_s = 0.8\nalpha_rad_from_vertical = 0.3\n";
        let e = AthleteFile::parse(&format!("{base}alpha_deg = 17\n"), path)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("my_athletes.toml") && e.contains("alpha_deg"),
            "{e}"
        );
        let e = AthleteFile::parse(&base.replace("0.3\n", "17.0\n"), path)
            .unwrap_err()
            .to_string();
        assert!(e.contains("alpha_rad_from_vertical"), "{e}");
        let e = AthleteFile::parse(&base.replace("l0_m = 1.0\n", ""), path)
            .unwrap_err()
            .to_string();
        assert!(e.contains("l0_m"), "{e}");
        let e = AthleteFile::parse(&base.replace("sprint", "marathon"), path)
            .unwrap_err()
            .to_string();
        assert!(e.contains("marathon"), "{e}");
    }

    #[test]
    fn a_user_file_without_published_columns_is_computed_not_compared() {
        let text = "[[athlete]]\nid = \"me\"\ngroup = \"long_distance\"\nl0_m = 0.95\n\
                    vx_m_s = 4.5\nvy_m_s = 0.8\nalpha_rad_from_vertical = 0.26\n\
                    video = { t_c_s = 0.12 }\n";
        let file = AthleteFile::parse(text, Path::new("me.toml")).unwrap();
        let t = athlete_tables(&NumericalStance::default(), &file).unwrap();
        let r = &t.rows[0];
        assert!(r.from_table3.is_none());
        assert!(r.from_table2.k_star > 10.0);
        let e = r.errors_b.unwrap();
        assert!(e.t_c.is_some() && e.t_a.is_none());
        let ex = bvp::solve(
            &Touchdown::new(1.6, 0.245, 0.5),
            &NumericalStance::default(),
        )
        .unwrap();
        let c = checks(&ex, &t);
        assert_eq!(c.len(), 2, "only section 4's example is compared");
    }
}
