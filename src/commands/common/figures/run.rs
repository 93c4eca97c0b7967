//! The figures of a run (`trajectory`, `forces`, `apex`), drawn by `run` and redrawn by `plot`
//! from the run's CSVs, with the bounded copy of the trajectory they draw and the steps window.

use anyhow::anyhow;
use hopsim::plot::{self, Figure, LineChart, Marker, Series};

/// Most trajectory samples the run figures draw: beyond it they get every n-th sample (n a
/// power of two), so that the memory of a long run stays bounded; the CSV has them all.
pub const MAX_FIGURE_SAMPLES: usize = 250_000;

/// A bounded copy of a trajectory: every `stride`-th sample, the stride doubling whenever more
/// than [`MAX_FIGURE_SAMPLES`] are kept; the last sample is always kept. The same samples of
/// the same rows, whether taken while a run writes them or from its CSV (`hopsim plot`).
pub struct Decimated<T> {
    kept: Vec<T>,
    stride: u64,
    seen: u64,
    last: Option<T>,
}

impl<T> Decimated<T> {
    pub fn new() -> Self {
        Decimated {
            kept: Vec::new(),
            stride: 1,
            seen: 0,
            last: None,
        }
    }

    pub fn push(&mut self, p: T) {
        if self.seen.is_multiple_of(self.stride) {
            self.kept.push(p);
            self.last = None;
            if self.kept.len() > MAX_FIGURE_SAMPLES {
                let mut i = 0;
                self.kept.retain(|_| {
                    i += 1;
                    i % 2 == 1
                });
                self.stride *= 2;
            }
        } else {
            self.last = Some(p);
        }
        self.seen += 1;
    }

    pub fn finish(mut self) -> Vec<T> {
        self.kept.extend(self.last);
        self.kept
    }
}

/// The setting line of the run figures (with the leg's force law when it is not the linear
/// spring).
pub fn setting(
    scenario: &str,
    dynamics: &str,
    leg_law: Option<&str>,
    k: f64,
    alpha0_deg: f64,
) -> String {
    let leg = leg_law.map_or_else(String::new, |l| format!(" of the {l} leg"));
    format!(
        "{scenario}, {dynamics} dynamics{leg}, K = {k:.2}, alpha0 = {alpha0_deg:.1} deg from horizontal"
    )
}

/// What the run figures show beside the data: the setting and the start apex.
pub struct RunMeta {
    pub setting: String,
    pub start_apex_height_m: f64,
}

/// The columns of `trajectory.csv` that the figures draw.
#[derive(Default)]
pub struct RunData {
    pub t: Vec<f64>,
    pub x: Vec<f64>,
    pub y: Vec<f64>,
    pub stance: Vec<bool>,
    pub leg_force: Vec<f64>,
    pub grf_x: Vec<f64>,
    pub grf_y: Vec<f64>,
}

/// A row of `steps.csv` as the figures use it.
pub struct StepPoint {
    pub step: usize,
    pub apex_height_m: f64,
    pub apex_time_s: Option<f64>,
    /// The foot's position at this step's touchdown, m.
    pub foot_x_m: f64,
    /// The ground height of this step's stance above the start's ground, m.
    pub ground_height_m: f64,
}

/// Parses `--steps-window A:B` (steps counted from 1, A <= B).
pub fn parse_window(w: &str) -> anyhow::Result<(usize, usize)> {
    let bad = || {
        anyhow!(
            "--steps-window: expected A:B with whole step numbers 1 <= A <= B (e.g. 3:5), got '{}'",
            hopsim::export::cut_text(w)
        )
    };
    let (a, b) = w.split_once(':').ok_or_else(bad)?;
    let a: usize = a.trim().parse().map_err(|_| bad())?;
    let b: usize = b.trim().parse().map_err(|_| bad())?;
    if a == 0 || b < a {
        return Err(bad());
    }
    Ok((a, b))
}

/// The time span of steps A..=B: from the apex before step A (the start for A = 1) to the apex
/// after step B (the end of the run if it has none). `None` for no window.
pub fn time_window(
    window: Option<(usize, usize)>,
    steps: &[StepPoint],
) -> anyhow::Result<Option<(f64, f64)>> {
    let Some((a, b)) = window else {
        return Ok(None);
    };
    if a > steps.len() {
        return Err(anyhow!(
            "--steps-window {a}:{b}: the run has {} steps",
            steps.len()
        ));
    }
    let apex = |n: usize| {
        steps
            .iter()
            .find(|s| s.step == n)
            .and_then(|s| s.apex_time_s)
    };
    let t0 = if a <= 1 {
        0.0
    } else {
        apex(a - 1).unwrap_or(0.0)
    };
    let t1 = apex(b).unwrap_or(f64::INFINITY);
    Ok(Some((t0, t1)))
}

/// The samples of one phase as pen-up separated polylines (NaN points lift the pen), each
/// piece starting at the last sample of the other phase so that the path has no gap.
fn phase_polyline(
    d: &RunData,
    keep: &[bool],
    stance: bool,
    xs: &[f64],
    ys: &[f64],
) -> Vec<(f64, f64)> {
    let mut pts = Vec::new();
    let mut prev_in = false;
    for i in 0..xs.len() {
        if !keep[i] {
            if prev_in {
                pts.push((f64::NAN, f64::NAN));
            }
            prev_in = false;
            continue;
        }
        let inside = d.stance[i] == stance;
        if inside {
            if !prev_in && i > 0 && keep[i - 1] {
                pts.push((f64::NAN, f64::NAN));
                pts.push((xs[i - 1], ys[i - 1]));
            }
            pts.push((xs[i], ys[i]));
        } else if prev_in {
            pts.push((xs[i], ys[i]));
        }
        prev_in = inside;
    }
    pts
}

/// `trajectory` and `forces` of a run, over the time window `t` (all of it for `None`).
pub fn path_figures(
    meta: &RunMeta,
    d: &RunData,
    steps: &[StepPoint],
    t: Option<(f64, f64)>,
) -> Vec<(&'static str, Figure)> {
    let keep: Vec<bool> =
        d.t.iter()
            .map(|&ti| t.is_none_or(|(a, b)| ti >= a - 1e-12 && ti <= b + 1e-12))
            .collect();
    let subtitle = match t {
        Some((a, b)) if b.is_finite() => format!("{}; t = {a:.3} to {b:.3} s", meta.setting),
        Some((a, _)) => format!("{}; from t = {a:.3} s", meta.setting),
        None => meta.setting.clone(),
    };
    let flight = Series::line("flight", phase_polyline(d, &keep, false, &d.x, &d.y))
        .with_color((31, 119, 180));
    let stance = Series::line("stance", phase_polyline(d, &keep, true, &d.x, &d.y))
        .with_color((214, 39, 40));
    // The ground under the path: each stance's level, reaching halfway to its neighbours' feet.
    let xs = (0..d.x.len()).filter(|&i| keep[i]).map(|i| d.x[i]);
    let x_range = (
        xs.clone().fold(f64::INFINITY, f64::min).min(0.0),
        xs.fold(f64::NEG_INFINITY, f64::max).max(0.0),
    );
    let feet: Vec<(f64, f64)> = steps
        .iter()
        .map(|st| (st.foot_x_m, st.ground_height_m))
        .collect();
    let ground = plot::ground_series(&feet, x_range);
    let trajectory = LineChart {
        title: "Centre-of-mass path".into(),
        subtitle: subtitle.clone(),
        x_label: "forward position x (m)".into(),
        y_label: "height y (m, above the start's ground)".into(),
        series: vec![ground, flight, stance],
        ..Default::default()
    };
    let pick = |v: &[f64]| -> Vec<(f64, f64)> {
        (0..d.t.len())
            .filter(|&i| keep[i])
            .map(|i| (d.t[i], v[i]))
            .collect()
    };
    // The vertical force wide and light underneath, the leg force (nearly equal to it) as a
    // narrower dark dashed line on top, so that both show.
    let mut vertical = Series::line("vertical", pick(&d.grf_y)).with_color((158, 202, 225));
    vertical.width = 5;
    let mut leg =
        Series::dashed("leg force (along the leg)", pick(&d.leg_force)).with_color((8, 48, 107));
    leg.width = 2;
    let mut horizontal =
        Series::line("horizontal (positive forward)", pick(&d.grf_x)).with_color((230, 85, 13));
    horizontal.width = 2;
    let forces = LineChart {
        title: "Ground reaction force".into(),
        subtitle,
        x_label: "time t (s)".into(),
        y_label: "force (N)".into(),
        series: vec![vertical, horizontal, leg],
        ..Default::default()
    };
    vec![
        ("trajectory", Figure::Lines(trajectory)),
        ("forces", Figure::Lines(forces)),
    ]
}

/// `apex`: the apex height of every step, the start apex as step 0.
pub fn apex_figure(meta: &RunMeta, steps: &[StepPoint]) -> Figure {
    let mut apex_pts = vec![(0.0, meta.start_apex_height_m)];
    apex_pts.extend(steps.iter().map(|st| (st.step as f64, st.apex_height_m)));
    let uneven = steps.iter().any(|st| st.ground_height_m != 0.0);
    let label = if uneven {
        "apex height above its stance's ground"
    } else {
        "apex height"
    };
    let mut apex_series = Series::line(label, apex_pts);
    apex_series.marker = Marker::FilledCircle;
    apex_series.width = 1;
    let mut series = vec![apex_series];
    if uneven {
        let mut g = vec![(0.0, 0.0)];
        g.extend(steps.iter().map(|st| (st.step as f64, st.ground_height_m)));
        let mut ground =
            Series::line("ground height (above the start's)", g).with_color((110, 80, 50));
        ground.marker = Marker::HollowCircle;
        ground.width = 1;
        series.push(ground);
    }
    Figure::Lines(LineChart {
        title: "Apex height per step".into(),
        subtitle: meta.setting.clone(),
        x_label: "step (0 = start)".into(),
        y_label: "apex height (m)".into(),
        series,
        // a periodic gait: +-1 mm at least around its constant apex
        min_y_half_span: Some(1e-3),
        ..Default::default()
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use hopsim::report::SampleSi;

    fn sample(t_s: f64) -> SampleSi {
        SampleSi {
            t_s,
            ..Default::default()
        }
    }

    #[test]
    fn the_figure_copy_is_bounded_evenly_spaced_and_ends_at_the_last_sample() {
        // Under the bound: every sample.
        let mut d = Decimated::new();
        (0..1000).for_each(|i| d.push(sample(i as f64)));
        let kept = d.finish();
        assert_eq!(kept.len(), 1000);
        assert!(kept.iter().enumerate().all(|(i, p)| p.t_s == i as f64));
        // Three and a half times over it: every 4th sample, and the last one.
        let n = 7 * MAX_FIGURE_SAMPLES / 2 + 3;
        let mut d = Decimated::new();
        (0..n).for_each(|i| d.push(sample(i as f64)));
        let kept = d.finish();
        assert!(kept.len() <= MAX_FIGURE_SAMPLES + 1, "{}", kept.len());
        assert!(kept.len() > MAX_FIGURE_SAMPLES / 2, "{}", kept.len());
        let (body, last) = kept.split_at(kept.len() - 1);
        assert!(body
            .iter()
            .enumerate()
            .all(|(i, p)| p.t_s == (4 * i) as f64));
        assert_eq!(last[0].t_s, (n - 1) as f64);
    }
}
