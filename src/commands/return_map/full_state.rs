//! `hopsim return-map` for a leg that loses and gains energy: the full-state apex map
//! `(height, speed) -> (height', speed')` on a grid of the plane around the start apex and the
//! fixed points, drawn as a vector field with the fixed points (by their eigenvalues) and the
//! scenario's orbit; CSV and JSON.

use super::Options;
use crate::commands::common::error::CommandError;
use crate::commands::common::output::Outputs;
use hopsim::apex::full_state::{self, FullStateOptions};
use hopsim::export::{csv_records, json_bytes};
use hopsim::model::Apex;
use hopsim::plot::{self, Figure, LineChart, Marker, Scale, Series};
use hopsim::scenario::Scenario;
use hopsim::setting::MapSetting;
use serde::Serialize;
use std::path::PathBuf;

/// Arrows per axis of the vector field.
const FIELD_POINTS: usize = 21;

/// A row of `return_map_full_state.csv`.
#[derive(Serialize, Default)]
struct FieldRow {
    apex_height_m: f64,
    apex_speed_m_s: f64,
    next_apex_height_m: Option<f64>,
    next_apex_speed_m_s: Option<f64>,
    failure: Option<&'static str>,
}

#[derive(Serialize)]
struct FixedPointRow {
    apex_height_m: f64,
    apex_speed_m_s: f64,
    eigenvalues: [[f64; 2]; 2],
    stable: bool,
}

#[derive(Serialize)]
struct Summary {
    scenario: String,
    dynamics: &'static str,
    #[serde(skip_serializing_if = "Option::is_none")]
    leg_law: Option<String>,
    note: &'static str,
    #[serde(rename = "K")]
    k: f64,
    alpha_rad: f64,
    heights_m: (f64, f64),
    speeds_m_s: (f64, f64),
    points: usize,
    defined_points: usize,
    fixed_points: Vec<FixedPointRow>,
    orbit_apex_heights_m: Vec<f64>,
    orbit_apex_speeds_m_s: Vec<f64>,
    orbit_failure: Option<&'static str>,
    out_dir: PathBuf,
}

const NOTE: &str = "the leg loses and gains energy: its apex map is the full-state map (height, speed) -> (height', speed'), drawn as arrows from each apex to the next";

/// The full-state map of the lossy leg of `s`.
pub fn execute_full_state(
    a: &Options,
    s: &Scenario,
    steps: usize,
    outputs: &mut Outputs,
) -> Result<(), CommandError> {
    let style = a.figure.style()?;
    let d = s.dynamics;
    let m = MapSetting::of(s, d).map_err(CommandError::input)?;
    let map = m.apex_map(s);
    let start = s.start_apex();
    let fps = full_state::search_from(&map, &[start], &FullStateOptions::default());
    let orbit = map.orbit(start, steps);
    // The plane shown: the start apex, the fixed points and the orbit, with a margin; heights
    // above the touchdown height.
    let mut hs: Vec<f64> = vec![start.height];
    let mut vs: Vec<f64> = vec![start.speed];
    for p in &fps.fixed_points {
        hs.push(p.apex.height);
        vs.push(p.apex.speed);
    }
    for ap in &orbit.apexes {
        hs.push(ap.height);
        vs.push(ap.speed);
    }
    let span = |x: &[f64]| {
        let (lo, hi) = (
            x.iter().copied().fold(f64::INFINITY, f64::min),
            x.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        );
        let pad = (0.25 * (hi - lo)).max(0.15 * hi.abs()).max(1e-3);
        (lo - pad, hi + pad)
    };
    let touchdown = m.alpha.cos();
    let (h0, h1) = span(&hs);
    let (h0, h1) = (h0.max(touchdown + 1e-3 * (h1 - touchdown).abs()), h1);
    let (v0, v1) = span(&vs);
    let v0 = v0.max(0.0);
    let n = FIELD_POINTS;
    let at = |lo: f64, hi: f64, i: usize| lo + (hi - lo) * i as f64 / (n - 1) as f64;
    let (l0, vu) = (s.body.leg_length_m, s.body.speed_scale());
    let mut rows = Vec::with_capacity(n * n);
    for i in 0..n {
        for j in 0..n {
            let apex = Apex {
                height: at(h0, h1, i),
                speed: at(v0, v1, j),
            };
            let next = map.next_apex(&apex);
            rows.push(FieldRow {
                apex_height_m: apex.height * l0,
                apex_speed_m_s: apex.speed * vu,
                next_apex_height_m: next.as_ref().ok().map(|x| x.height * l0),
                next_apex_speed_m_s: next.as_ref().ok().map(|x| x.speed * vu),
                failure: next.as_ref().err().map(|f| f.name()),
            });
        }
    }
    let dir = a.out.join(&s.name);
    outputs.prepare(&dir)?;
    outputs.write(
        &dir,
        "return_map_full_state.csv",
        &csv_records(&rows).map_err(CommandError::runtime)?,
    )?;
    let summary = Summary {
        scenario: s.name.clone(),
        dynamics: d.name(),
        leg_law: s.law.describe_for(&s.body),
        note: NOTE,
        k: m.k,
        alpha_rad: m.alpha,
        heights_m: (h0 * l0, h1 * l0),
        speeds_m_s: (v0 * vu, v1 * vu),
        points: rows.len(),
        defined_points: rows.iter().filter(|r| r.failure.is_none()).count(),
        fixed_points: fps
            .fixed_points
            .iter()
            .map(|p| FixedPointRow {
                apex_height_m: p.apex.height * l0,
                apex_speed_m_s: p.apex.speed * vu,
                eigenvalues: p.eigenvalues,
                stable: p.stable,
            })
            .collect(),
        orbit_apex_heights_m: orbit.apexes.iter().map(|x| x.height * l0).collect(),
        orbit_apex_speeds_m_s: orbit.apexes.iter().map(|x| x.speed * vu).collect(),
        orbit_failure: orbit.failure.map(|f| f.name()),
        out_dir: dir.clone(),
    };
    outputs.write(
        &dir,
        "return_map.json",
        &json_bytes(&summary).map_err(CommandError::runtime)?,
    )?;
    if s.plots && !a.no_plots {
        plot::save_styled(
            &Figure::Lines(field_chart(&summary, &rows)),
            &outputs.staged(&dir).join("return_map"),
            &style,
        )
        .map_err(CommandError::runtime)?;
    }
    if a.json {
        let bytes = json_bytes(&summary).map_err(CommandError::runtime)?;
        print!("{}", String::from_utf8_lossy(&bytes));
    } else {
        println!(
            "{}: {} dynamics{}, K = {:.4}: full-state map on {n} x {n} apexes, {} defined",
            summary.scenario,
            summary.dynamics,
            summary
                .leg_law
                .as_deref()
                .map_or(String::new(), |l| format!(" of the {l} leg")),
            summary.k,
            summary.defined_points
        );
        println!("note: {NOTE}");
        for p in &summary.fixed_points {
            println!(
                "  fixed point: apex {:.5} m at {:.5} m/s, eigenvalues {}, {}",
                p.apex_height_m,
                p.apex_speed_m_s,
                p.eigenvalues
                    .iter()
                    .map(|[re, im]| if *im == 0.0 {
                        format!("{re:.5}")
                    } else {
                        format!("{re:.5}{im:+.5}i")
                    })
                    .collect::<Vec<_>>()
                    .join(", "),
                if p.stable { "stable" } else { "unstable" }
            );
        }
        match summary.orbit_failure {
            Some(f) => println!(
                "  orbit from the start apex: {} apexes, then {f}",
                summary.orbit_apex_heights_m.len()
            ),
            None => println!(
                "  orbit from the start apex: {} apexes",
                summary.orbit_apex_heights_m.len()
            ),
        }
        println!("results in {}", dir.display());
    }
    Ok(())
}

/// Arrows from each apex to a fraction of the way to the next one (speed across, height up),
/// the fixed points and the orbit.
fn field_chart(x: &Summary, rows: &[FieldRow]) -> LineChart {
    let (h0, h1) = x.heights_m;
    let (v0, v1) = x.speeds_m_s;
    // Arrows at most one grid spacing long, in the plot's own proportions.
    let (dh, dv) = (
        (h1 - h0) / (FIELD_POINTS - 1) as f64,
        (v1 - v0) / (FIELD_POINTS - 1) as f64,
    );
    let longest = rows
        .iter()
        .filter_map(|r| {
            Some(
                ((r.next_apex_speed_m_s? - r.apex_speed_m_s) / dv)
                    .hypot((r.next_apex_height_m? - r.apex_height_m) / dh),
            )
        })
        .fold(0.0, f64::max);
    // Each arrow points to the next apex, its length the cube root of the step's (in grid
    // units, the longest 0.9 of a spacing), so that the small steps near a fixed point show.
    let length = |d: f64| {
        if longest > 0.0 {
            0.9 * (d / longest).cbrt()
        } else {
            0.0
        }
    };
    let mut shafts = Vec::new();
    let mut failed = Vec::new();
    for r in rows {
        let (Some(nh), Some(nv)) = (r.next_apex_height_m, r.next_apex_speed_m_s) else {
            failed.push((r.apex_speed_m_s, r.apex_height_m));
            continue;
        };
        let (gx, gy) = ((nv - r.apex_speed_m_s) / dv, (nh - r.apex_height_m) / dh);
        let d = gx.hypot(gy);
        let f = if d > 0.0 { length(d) / d } else { 0.0 };
        let (ex, ey) = (
            r.apex_speed_m_s + f * gx * dv,
            r.apex_height_m + f * gy * dh,
        );
        shafts.push((r.apex_speed_m_s, r.apex_height_m));
        shafts.push((ex, ey));
        // The head: two strokes back from the tip, in grid units.
        let (ux, uy) = ((ex - r.apex_speed_m_s) / dv, (ey - r.apex_height_m) / dh);
        let len = ux.hypot(uy);
        if len > 1e-9 {
            let (ux, uy) = (ux / len, uy / len);
            let head = 0.3 * len.min(0.5);
            for sgn in [1.0, -1.0] {
                let (c, s) = (0.9f64.cos(), sgn * 0.9f64.sin());
                let (bx, by) = (-(ux * c - uy * s), -(ux * s + uy * c));
                shafts.push((f64::NAN, f64::NAN));
                shafts.push((ex, ey));
                shafts.push((ex + head * bx * dv, ey + head * by * dh));
            }
        }
        shafts.push((f64::NAN, f64::NAN));
    }
    let mut series = vec![{
        let mut s = Series::line("to the next apex (length: cube root of the step)", shafts);
        s.width = 1;
        s
    }
    .with_color((110, 110, 110))];
    if !failed.is_empty() {
        series.push(
            Series::markers("the step fails", failed, Marker::Cross).with_color((200, 60, 0)),
        );
    }
    let orbit: Vec<(f64, f64)> = x
        .orbit_apex_speeds_m_s
        .iter()
        .zip(&x.orbit_apex_heights_m)
        .map(|(v, h)| (*v, *h))
        .collect();
    if !orbit.is_empty() {
        series.push(
            Series::markers("orbit from the start apex", orbit, Marker::FilledCircle)
                .with_color((0, 90, 160)),
        );
    }
    for (stable, label, color) in [
        (true, "stable fixed point", (0, 150, 60)),
        (false, "unstable fixed point", (200, 0, 0)),
    ] {
        let pts: Vec<(f64, f64)> = x
            .fixed_points
            .iter()
            .filter(|p| p.stable == stable)
            .map(|p| (p.apex_speed_m_s, p.apex_height_m))
            .collect();
        if !pts.is_empty() {
            series.push(Series::markers(label, pts, Marker::HollowCircle).with_color(color));
        }
    }
    LineChart {
        title: "Full-state apex return map".into(),
        subtitle: format!(
            "{}, {} dynamics{}, K = {:.2}",
            x.scenario,
            x.dynamics,
            x.leg_law
                .as_deref()
                .map_or(String::new(), |l| format!(", {l}")),
            x.k
        ),
        x_label: "apex forward speed (m/s)".into(),
        y_label: "apex height (m)".into(),
        x_scale: Scale::Linear,
        y_scale: Scale::Linear,
        series,
        vlines: Vec::new(),
        x_range: Some((v0 - 0.03 * (v1 - v0), v1 + 0.03 * (v1 - v0))),
        y_range: Some((h0 - 0.03 * (h1 - h0), h1 + 0.03 * (h1 - h0))),
        equal_aspect: false,
        square: false,
        min_y_half_span: None,
    }
}
