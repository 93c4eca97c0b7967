//! `hopsim viability`: the viability kernel of the apex map at a scenario's energy over a grid
//! of normalised apex heights and angles of attack (chosen anew at each apex), with hopsim's or
//! vibly's failure set; CSV, a figure of the state-action space and a summary.

use super::common::error::CommandError;
use super::common::figures::viability::{figure, FigureSettings, FIGURE_SETTINGS};
use super::common::output::Outputs;
use super::common::progress::{Bar, ProgressOptions};
use super::common::scenario::load_scenario;
use super::common::style::FigureOptions;
use super::common::work::check_work;
use plane::{execute_plane, plane_spec};

mod plane;
use anyhow::anyhow;
use hopsim::apex::viability::{viability, FailureSet, Viability, ViabilityGrid};
use hopsim::apex::ApexMap;
use hopsim::export::{csv_table, json_bytes};
use hopsim::plot::{self, Figure};
use hopsim::scenario::{parse_range, Range, Scenario, ViabilitySpec};
use hopsim::setting::{self, MapSetting};
use hopsim::table::Table;
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::PathBuf;

/// The options of `hopsim viability`.
#[derive(Debug, Clone)]
pub struct Options {
    /// Scenario file (TOML): body, leg stiffness, dynamics and the start apex, whose energy the
    /// grid is at; its `[viability]` table gives the default grid.
    pub scenario: PathBuf,
    /// Override a scenario key: KEY=VALUE with a dotted key (`leg.k_kn_per_m=25`), VALUE
    /// read as TOML (else as a string); repeatable, applied in order after the file.
    pub set: Vec<String>,
    /// State axis A:B:N: normalised apex heights s = y / e, in (0, 1).
    pub states: Option<String>,
    /// Action axis A:B:N: angles of attack in degrees from the VERTICAL, in [-90, 90]
    /// (negative: the foot lands behind the hip).
    pub alpha_deg: Option<String>,
    /// State axis A:B:N of the two-dimensional kernel: apex heights in m.
    pub heights: Option<String>,
    /// State axis A:B:N of the two-dimensional kernel: forward apex speeds in m/s.
    pub speeds: Option<String>,
    /// A sweep of the two-dimensional kernel over a scenario key, KEY=LIST.
    pub sweep: Option<String>,
    /// The failure rules (default: `viability.failure_set`, or hopsim).
    pub failure_set: Option<FailureSet>,
    /// Largest number of evaluations of the apex map the kernel may take (estimated: states x
    /// angles, one step of each pair, plus the start state's row).
    pub max_work: f64,
    /// How the kernel's computation reports its progress.
    pub report: ProgressOptions,
    /// Print the summary as JSON on stdout.
    pub json: bool,
    /// Output folder; results go to DIR/NAME/, NAME being the scenario's name.
    pub out: PathBuf,
    /// Write no plots (CSV only).
    pub no_plots: bool,
    /// How the figures are sized and written.
    pub figure: FigureOptions,
}

#[derive(Serialize)]
struct Summary {
    scenario: String,
    dynamics: &'static str,
    #[serde(rename = "K")]
    k: f64,
    /// System energy of the start apex (units of `m g l0`).
    energy: f64,
    failure_set: &'static str,
    states: usize,
    angles: usize,
    pairs: usize,
    failed_pairs: usize,
    viable_pairs: usize,
    viable_states: usize,
    measure_max: f64,
    /// Pruning passes.
    iterations: usize,
    /// Failed pairs per failure.
    failures: BTreeMap<&'static str, usize>,
    start_s: f64,
    start_measure: f64,
    start_viable_alpha_deg: Option<[f64; 2]>,
    csv: PathBuf,
    out_dir: PathBuf,
}

/// The grid from the flags and the scenario's `[viability]` table; errors name the flag or key.
fn resolve(a: &Options, s: &Scenario) -> Result<ViabilitySpec, CommandError> {
    let file = s.source.display();
    let table = s.viability.as_ref();
    let range = |flag: &str, text: &Option<String>, from_table: Option<Range>, key: &str| match (
        text, from_table,
    ) {
        (Some(t), _) => parse_range(flag, t).map_err(|e| CommandError::input(anyhow!("{e}"))),
        (None, Some(r)) => Ok(r),
        (None, None) => Err(CommandError::input(anyhow!(
            "no {key} axis: give {flag} A:B:N, or set viability.{key} in {file}"
        ))),
    };
    let states = range("--states", &a.states, table.and_then(|t| t.s), "s")?;
    let alpha = range(
        "--alpha-deg",
        &a.alpha_deg,
        table.map(|t| t.alpha_deg),
        "alpha_deg",
    )?;
    let set = a
        .failure_set
        .or(table.map(|t| t.failure_set))
        .unwrap_or_default();
    ViabilitySpec::new(states, alpha, set).map_err(|e| {
        let what = match (&e, a.states.is_some(), a.alpha_deg.is_some()) {
            (hopsim::scenario::GridError::Axis(x), st, al) => {
                let on_s = matches!(x, hopsim::scenario::AxisError::NormalisedHeight { .. });
                match (on_s, st, al) {
                    (true, true, _) => "--states".to_string(),
                    (true, false, _) => format!("{file}: viability.s"),
                    (false, _, true) => "--alpha-deg".to_string(),
                    (false, _, false) => format!("{file}: viability.alpha_deg"),
                }
            }
            _ => "--states x --alpha-deg".to_string(),
        };
        CommandError::input(anyhow!("{what}: {e}"))
    })
}

/// Computes the kernel on the grid and the start state's row, writes the files and prints
/// the summary.
pub fn execute(o: Options) -> Result<(), CommandError> {
    let mut outputs = Outputs::new();
    let result = execute_with(&o, &mut outputs);
    outputs.finish(result)
}

fn execute_with(a: &Options, outputs: &mut Outputs) -> Result<(), CommandError> {
    let style = a.figure.style()?;
    let s = load_scenario(&a.scenario, &a.set)?;
    super::common::bipedal::one_leg_only(&s, "viability")?;
    if let Some(plane) = plane_spec(a, &s)? {
        return execute_plane(a, &s, &plane, outputs);
    }
    let spec = resolve(a, &s)?;
    let d = s.dynamics;
    let states_range = spec
        .s
        .expect("the kernel at the start energy has its s axis");
    let (ns, na) = (states_range.count, spec.alpha_deg.count);
    check_work(
        "this viability kernel",
        &format!("{ns} states x {na} angles, one step each, + {na} for the start state"),
        ns as f64 * na as f64 + na as f64,
        a.max_work,
    )?;
    let m = MapSetting::of(&s, d).map_err(CommandError::input)?;
    let dir = a.out.join(&s.name);
    outputs.prepare(&dir)?;
    let alpha_deg = spec.alpha_deg.values();
    let grid = ViabilityGrid {
        s: states_range.values(),
        alpha: alpha_deg.iter().map(|x| x.to_radians()).collect(),
    };
    let map = ApexMap::new(setting::stance(&s, d), m.leg(), m.energy);
    let bar = Bar::new(a.report, grid.pairs(), d);
    let v = viability(&map, &grid, spec.failure_set, &bar);

    // The start state's own row (it is generally off the grid).
    let start = s.start_apex();
    let start_s = start.height / start.energy();
    let row = v.row(&map, start_s);
    let viable_at_start: Vec<f64> = row
        .iter()
        .zip(&alpha_deg)
        .filter(|((_, ok), _)| *ok)
        .map(|(_, &a)| a)
        .collect();
    let start_measure = viable_at_start.len() as f64 / alpha_deg.len() as f64;
    let start_range = match (viable_at_start.first(), viable_at_start.last()) {
        (Some(&lo), Some(&hi)) => Some([lo, hi]),
        _ => None,
    };

    outputs.write(
        &dir,
        "viability.csv",
        &csv_table(&table(&v, &alpha_deg)).map_err(CommandError::runtime)?,
    )?;
    let settings = FigureSettings {
        scenario: s.name.clone(),
        dynamics: d,
        k: m.k,
        energy: m.energy,
        failure_set: v.failure_set,
        s: v.grid.s.clone(),
        alpha_deg: alpha_deg.clone(),
        measure: v.kernel.measure.clone(),
        start_s,
        failures: v
            .transitions
            .iter()
            .map(|t| t.failure.map(|f| f.name().to_string()))
            .collect(),
    };
    outputs.write(
        &dir,
        FIGURE_SETTINGS,
        &json_bytes(&settings).map_err(CommandError::runtime)?,
    )?;
    if s.plots && !a.no_plots {
        let fig = figure(&settings, &v.kernel.viable_pairs);
        plot::save_styled(
            &Figure::Heat(fig),
            &outputs.staged(&dir).join("viability"),
            &style,
        )
        .map_err(CommandError::runtime)?;
    }

    let k = &v.kernel;
    let mut failures = BTreeMap::new();
    for t in &v.transitions {
        if let Some(f) = t.failure {
            *failures.entry(f.name()).or_insert(0) += 1;
        }
    }
    let summary = Summary {
        scenario: s.name.clone(),
        dynamics: d.name(),
        k: m.k,
        energy: m.energy,
        failure_set: spec.failure_set.name(),
        states: grid.s.len(),
        angles: grid.alpha.len(),
        pairs: grid.pairs(),
        failed_pairs: v.transitions.iter().filter(|t| t.failure.is_some()).count(),
        viable_pairs: k.viable_pairs.iter().filter(|&&p| p).count(),
        viable_states: k.viable_states.iter().filter(|&&p| p).count(),
        measure_max: k.measure.iter().copied().fold(0.0, f64::max),
        iterations: k.iterations,
        failures,
        start_s,
        start_measure,
        start_viable_alpha_deg: start_range,
        csv: dir.join("viability.csv"),
        out_dir: dir.clone(),
    };
    if a.json {
        let bytes = json_bytes(&summary).map_err(CommandError::runtime)?;
        print!("{}", String::from_utf8_lossy(&bytes));
    } else {
        println!(
            "{}: {} dynamics, K = {:.4}, energy e = {:.6}, {} failure set: {} states x {} angles = {} pairs",
            s.name, d, m.k, m.energy, summary.failure_set, summary.states, summary.angles, summary.pairs
        );
        println!(
            "  {} failed, {} viable pairs; {} viable states; largest measure {:.4} ({} pruning passes)",
            summary.failed_pairs,
            summary.viable_pairs,
            summary.viable_states,
            summary.measure_max,
            summary.iterations
        );
        match start_range {
            Some([lo, hi]) => println!(
                "  start state s = {start_s:.4}: measure {start_measure:.4}, viable angles {lo} to {hi} deg from vertical"
            ),
            None => println!("  start state s = {start_s:.4}: not viable"),
        }
        println!("results in {}", dir.display());
    }
    Ok(())
}

/// The CSV: one row per pair, state-major (the angles of the first state, then the next).
fn table(v: &Viability, alpha_deg: &[f64]) -> Table {
    let mut t = Table::new(["s", "alpha_deg", "failed", "next_s", "viable"]);
    let na = alpha_deg.len();
    for (i, tr) in v.transitions.iter().enumerate() {
        t.rows.push(vec![
            v.grid.s[i / na].into(),
            alpha_deg[i % na].into(),
            tr.failure.is_some().into(),
            tr.next_s.into(),
            v.kernel.viable_pairs[i].into(),
        ]);
    }
    t
}
