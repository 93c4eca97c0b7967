//! The command line: its clap types (every command's arguments, the argument groups they share
//! and the value parsers), and the conversion of each command's parsed arguments into the
//! plain options of its command in [`crate::commands`]. `main` parses, converts and dispatches.

use crate::commands::common::axes::GridAxes;
use crate::commands::common::dynamics::DynamicsChoice;
use crate::commands::common::progress::ProgressOptions;
use crate::commands::common::style::FigureOptions;
use crate::commands::common::work::DEFAULT_MAX_WORK;
use crate::commands::{
    basin, continuation, fixed_points, merge, paper, plot, return_map, run, solve, stability,
    sweep, validity, viability,
};
use clap::builder::{PossibleValue, TypedValueParser};
use clap::{Args, Parser, Subcommand};
use hopsim::apex::continuation::Param;
use hopsim::apex::viability::FailureSet;
use hopsim::choice::Choice;
use hopsim::scenario::Criterion;
use hopsim::stance::{Dynamics, LawKind};
use std::ffi::OsStr;
use std::marker::PhantomData;
use std::path::PathBuf;

/// Simulate the planar spring-mass model of running and hopping, solve its symmetric
/// boundary-value problem, and chart where the gait is stable.
#[derive(Debug, Parser)]
#[command(name = "hopsim", version, about, long_about = None)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Simulate a scenario's consecutive hops; print a per-step table and write CSV, JSON and plots.
    Run(RunArgs),
    /// Solve the boundary-value problem (K*, T*) for a touchdown state, with its approximations.
    Solve(SolveArgs),
    /// Regenerate the paper's figures 2-6, tables 4-5 and a report comparing published values.
    Paper(PaperArgs),
    /// Fixed points of the apex return map at the scenario's energy, stiffness and angle.
    FixedPoints(FixedPointsArgs),
    /// The apex return map P_e with its fixed points and a cobweb of the scenario's run.
    ReturnMap(ReturnMapArgs),
    /// Stability region over a (stiffness, angle of attack) grid: CSV, heat maps and a summary.
    Stability(StabilityArgs),
    /// Where each approximate stance model's apex map agrees with the numerical one, per grid cell.
    Validity(ValidityArgs),
    /// What runs from a grid of start apexes do (converge, survive, fail), with the exact basin of attraction.
    Basin(BasinArgs),
    /// Viability kernel over normalised apex height x angle of attack at the scenario's energy.
    Viability(ViabilityArgs),
    /// Branches of fixed points of the apex map followed in a parameter, with their events.
    Continuation(ContinuationArgs),
    /// Redraw a figure from the CSV a command wrote (restyle without recomputing).
    Plot(PlotArgs),
    /// Sweep one to four scenario keys as axes (--axis KEY=A:B:N): one table row per cell.
    Sweep(SweepArgs),
    /// Put the shards of a sweep or stability run (--shard I/N) back together.
    Merge(MergeArgs),
}

/// The scenario a command reads: its file and the `--set` overrides applied to it. (A command
/// whose help words these differently says so with `mut_arg`.)
#[derive(Debug, Clone, Args)]
pub struct ScenarioArgs {
    /// Scenario file (TOML).
    pub scenario: PathBuf,
    /// Override a scenario key: KEY=VALUE with a dotted key (`leg.k_kn_per_m=25`), VALUE
    /// read as TOML (else as a string); repeatable, applied in order after the file.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
}

/// Where a command's results go and what it prints: the output folder, JSON on stdout, no
/// plots. (A command whose help words these differently says so with `mut_arg`.)
#[derive(Debug, Clone, Args)]
pub struct OutputArgs {
    /// Output folder; results go to DIR/NAME/, NAME being the scenario's name.
    #[arg(long, value_name = "DIR", default_value = "output")]
    pub out: PathBuf,
    /// Print the summary as JSON on stdout.
    #[arg(long)]
    pub json: bool,
    /// Write no plots (CSV only).
    #[arg(long)]
    pub no_plots: bool,
}

/// How figures are sized and written; shared by every command that draws.
#[derive(Debug, Clone, Args)]
pub struct FigureArgs {
    /// Figure width in mm (default: one journal column).
    #[arg(long, value_name = "MM", default_value_t = 85.0)]
    pub width_mm: f64,
    /// Figure height in mm (default: the figure kind's own, grown for its title).
    #[arg(long, value_name = "MM")]
    pub height_mm: Option<f64>,
    /// Factor on all text sizes (1: tick labels of 8 pt; at least 0.868, for 7 pt).
    #[arg(long, value_name = "F", default_value_t = 1.0)]
    pub font_scale: f64,
    /// Draw no title or subtitle (they stay in the files' metadata).
    #[arg(long)]
    pub no_title: bool,
    /// Files written for each figure: a comma-separated list of png, svg and pdf.
    #[arg(long, value_name = "LIST", default_value = "png,svg")]
    pub format: String,
    /// Resolution of the PNG in dots per inch.
    #[arg(long, value_name = "DPI", default_value_t = 300.0)]
    pub dpi: f64,
}

/// How a long computation reports its progress (`stability`, `validity`, `sweep`, `basin`,
/// `viability`).
#[derive(Debug, Clone, Copy, Args)]
pub struct ProgressArgs {
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
    /// Progress lines on stderr even when it is not a terminal (without this flag, a long
    /// computation prints a line every few seconds there once it has run for a while).
    #[arg(long, conflicts_with = "quiet")]
    pub progress: bool,
}

/// The axes of a stability grid (`stability`, `validity`): a stiffness axis in kN/m or
/// dimensionless, an angle axis from the horizontal in degrees or from the vertical in radians.
#[derive(Debug, Clone, Args)]
pub struct GridAxesArgs {
    /// Stiffness axis A:B:N in kN/m (N values from A to B inclusive).
    #[arg(
        long = "k-kn",
        value_name = "A:B:N",
        conflicts_with = "big_k",
        allow_hyphen_values = true
    )]
    pub k_kn: Option<String>,
    /// Angle axis A:B:N, alpha0 in degrees from the HORIZONTAL.
    #[arg(
        long = "alpha0-deg",
        value_name = "A:B:N",
        conflicts_with = "alpha",
        allow_hyphen_values = true
    )]
    pub alpha0_deg: Option<String>,
    /// Dimensionless stiffness axis A:B:N, K = k l0 / (m g).
    #[arg(long = "K", value_name = "A:B:N", allow_hyphen_values = true)]
    pub big_k: Option<String>,
    /// Angle axis A:B:N, alpha in radians from the VERTICAL.
    #[arg(long = "alpha", value_name = "A:B:N", allow_hyphen_values = true)]
    pub alpha: Option<String>,
}

/// Parses a [`Choice`] by its names, and lists them (with their descriptions) as the
/// argument's possible values in `--help`.
#[derive(Clone)]
pub struct ChoiceParser<T>(PhantomData<T>);

impl<T> ChoiceParser<T> {
    pub fn new() -> Self {
        ChoiceParser(PhantomData)
    }
}

impl<T: Choice + Clone> TypedValueParser for ChoiceParser<T> {
    type Value = T;

    fn parse_ref(
        &self,
        cmd: &clap::Command,
        arg: Option<&clap::Arg>,
        value: &OsStr,
    ) -> Result<T, clap::Error> {
        (|s: &str| T::parse_name(s)).parse_ref(cmd, arg, value)
    }

    fn possible_values(&self) -> Option<Box<dyn Iterator<Item = PossibleValue> + '_>> {
        Some(Box::new(
            T::ALL
                .iter()
                .map(|v| PossibleValue::new(v.name()).help(v.describe())),
        ))
    }
}

/// The parser of `--dynamics D|all`: the dynamics' names, or `all`.
pub(crate) fn dynamics_or_all() -> impl TypedValueParser<Value = DynamicsChoice> {
    #[derive(Clone)]
    struct P;
    impl TypedValueParser for P {
        type Value = DynamicsChoice;
        fn parse_ref(
            &self,
            cmd: &clap::Command,
            arg: Option<&clap::Arg>,
            value: &OsStr,
        ) -> Result<DynamicsChoice, clap::Error> {
            (|s: &str| s.parse::<DynamicsChoice>()).parse_ref(cmd, arg, value)
        }
        fn possible_values(&self) -> Option<Box<dyn Iterator<Item = PossibleValue> + '_>> {
            let one = ChoiceParser::<Dynamics>::new()
                .possible_values()?
                .collect::<Vec<_>>();
            Some(Box::new(one.into_iter().chain([
                PossibleValue::new("all").help("every stance dynamics, one result each"),
            ])))
        }
    }
    P
}

#[derive(Debug, Args)]
#[command(mut_arg("json", |a| a.help(
    "Print the summary as JSON on stdout instead of the table (a list with `--dynamics all`)"
)))]
#[command(mut_arg("no_plots", |a| a.help("Write no plots")))]
pub struct RunArgs {
    #[command(flatten)]
    pub scenario: ScenarioArgs,
    #[command(flatten)]
    pub output: OutputArgs,
    /// Stance dynamics or `all` for each in turn, overriding the scenario's
    /// `simulation.dynamics`; the files of another dynamics than the scenario's carry its name
    /// (`steps_geyer.csv`, `summary_geyer.json`, ...).
    #[arg(long, value_name = "D|all", value_parser = dynamics_or_all())]
    pub dynamics: Option<DynamicsChoice>,
    /// Write no trajectory (`trajectory.csv` and its figures), as `output.trajectory = false`.
    #[arg(long)]
    pub no_trajectory: bool,
    /// Steps shown in trajectory.png and forces.png: A:B, from the apex before step A to the
    /// apex after step B (default: all).
    #[arg(long, value_name = "A:B")]
    pub steps_window: Option<String>,
    #[command(flatten)]
    pub figure: FigureArgs,
}

#[derive(Debug, Args)]
pub struct SolveArgs {
    /// Forward Froude number at touchdown, V_X = v_x / sqrt(g l0).
    #[arg(long, value_name = "V_X", allow_negative_numbers = true)]
    pub vx: Option<f64>,
    /// Downward Froude number at touchdown, V_Y = v_y / sqrt(g l0) (positive when falling).
    #[arg(long, value_name = "V_Y", allow_negative_numbers = true)]
    pub vy: Option<f64>,
    /// Angle of attack from the VERTICAL, in radians (the paper's alpha).
    #[arg(long, value_name = "ALPHA", allow_negative_numbers = true)]
    pub alpha: Option<f64>,
    /// SI inputs instead: body mass in kg (for k in kN/m).
    #[arg(long, value_name = "KG", allow_negative_numbers = true)]
    pub mass_kg: Option<f64>,
    /// SI inputs: leg length l0 in m.
    #[arg(long, value_name = "M", allow_negative_numbers = true)]
    pub leg_length_m: Option<f64>,
    /// SI inputs: forward touchdown speed in m/s.
    #[arg(long = "vx-m-s", value_name = "M/S", allow_negative_numbers = true)]
    pub vx_m_s: Option<f64>,
    /// SI inputs: downward touchdown speed in m/s (positive when falling).
    #[arg(long = "vy-m-s", value_name = "M/S", allow_negative_numbers = true)]
    pub vy_m_s: Option<f64>,
    /// SI inputs: angle of attack in degrees from the HORIZONTAL (alpha = 90 - alpha0).
    #[arg(long = "alpha0-deg", value_name = "DEG", allow_negative_numbers = true)]
    pub alpha0_deg: Option<f64>,
    /// Stance model whose symmetric stiffness is solved for (default numerical).
    #[arg(long, value_name = "D", value_parser = ChoiceParser::<Dynamics>::new())]
    pub dynamics: Option<Dynamics>,
    /// Leg force law (default linear); K* is then the law's secant stiffness at 10 %
    /// compression (a "table" leg is solved through a scenario with leg.stiffness = "symmetric").
    #[arg(long, value_name = "L", value_parser = ChoiceParser::<LawKind>::new())]
    pub law: Option<LawKind>,
    /// The segmented leg's knee angle at rest, degrees in (0, 180) (default 170).
    #[arg(
        long = "knee-rest-deg",
        value_name = "DEG",
        allow_negative_numbers = true
    )]
    pub knee_rest_deg: Option<f64>,
    /// Print JSON on stdout instead of the table.
    #[arg(long)]
    pub json: bool,
}

#[derive(Debug, Args)]
pub struct PaperArgs {
    /// Output folder.
    #[arg(long, value_name = "DIR", default_value = "output/paper")]
    pub out: PathBuf,
    /// Athletes' data (TOML): Tables 2-3 inputs, and optionally the video and published values
    /// (default: the shipped scenarios/athletes.toml, compiled in).
    #[arg(long, value_name = "FILE")]
    pub athletes: Option<PathBuf>,
    /// Write no plots (CSV and REPORT.md only).
    #[arg(long)]
    pub no_plots: bool,
    #[command(flatten)]
    pub figure: FigureArgs,
}

#[derive(Debug, Args)]
pub struct FixedPointsArgs {
    #[command(flatten)]
    pub scenario: ScenarioArgs,
    /// Stance dynamics or `all` for each in turn (JSON: a list), overriding the scenario's
    /// `simulation.dynamics`.
    #[arg(long, value_name = "D|all", value_parser = dynamics_or_all())]
    pub dynamics: Option<DynamicsChoice>,
    /// Print JSON on stdout instead of the table.
    #[arg(long)]
    pub json: bool,
    /// Also the fixed points of the full-state map (height, speed) and their eigenvalues.
    #[arg(long)]
    pub full_state: bool,
}

#[derive(Debug, Args)]
#[command(mut_arg("json", |a| a.help("Print a summary as JSON on stdout")))]
pub struct ReturnMapArgs {
    #[command(flatten)]
    pub scenario: ScenarioArgs,
    /// Stance dynamics or `all` for one curve each; default:
    /// the scenario's `simulation.dynamics`.
    #[arg(long, value_name = "D|all", value_parser = dynamics_or_all())]
    pub dynamics: Option<DynamicsChoice>,
    #[command(flatten)]
    pub output: OutputArgs,
    /// Apex heights at which P_e is evaluated (evenly spaced in the touchdown's vertical speed).
    #[arg(long, value_name = "N", default_value_t = 400)]
    pub points: usize,
    /// Steps of the cobweb (the scenario's run from its start apex); default: `simulation.steps`.
    #[arg(long, value_name = "N")]
    pub cobweb_steps: Option<usize>,
    /// Apex heights shown: `auto` (the fixed points and the cobweb, with a margin), `full`
    /// (all of P_e) or A:B in m.
    #[arg(long, value_name = "auto|full|A:B", default_value = "auto")]
    pub zoom: String,
    #[command(flatten)]
    pub figure: FigureArgs,
}

#[derive(Debug, Args)]
#[command(mut_arg("scenario", |a| a.help(
    "Scenario file (TOML); its `[stability]` table gives the default grid"
)))]
pub struct StabilityArgs {
    #[command(flatten)]
    pub scenario: ScenarioArgs,
    /// Stance dynamics or `all`; default: the scenario's
    /// `simulation.dynamics`.
    #[arg(long, value_name = "D|all", value_parser = dynamics_or_all())]
    pub dynamics: Option<DynamicsChoice>,
    #[command(flatten)]
    pub axes: GridAxesArgs,
    /// Swing-leg retraction axis A:B:N in deg/s, in place of the stiffness axis (at the
    /// scenario's stiffness; the angle axis is the angle at the apex).
    #[arg(long = "retraction-deg-s", value_name = "A:B:N", conflicts_with_all = ["k_kn", "big_k"])]
    pub retraction_deg_s: Option<String>,
    /// The bipedal model: a system-energy axis A:B:N in J, in place of the stiffness axis (at
    /// the scenario's stiffness).
    #[arg(long = "energy-j", value_name = "A:B:N", allow_hyphen_values = true, conflicts_with_all = ["k_kn", "big_k", "retraction_deg_s"])]
    pub energy_j: Option<String>,
    /// Steps a run must survive (default: `stability.steps`, or 24).
    #[arg(long, value_name = "N")]
    pub steps: Option<usize>,
    /// What to compute (default: `stability.criterion`, or both).
    #[arg(long, value_name = "C", value_parser = ChoiceParser::<Criterion>::new())]
    pub criterion: Option<Criterion>,
    /// Start apex speeds A:B in m/s of `--criterion min-speed` (default 1:15).
    #[arg(long, value_name = "A:B", allow_hyphen_values = true)]
    pub speed_range: Option<String>,
    #[command(flatten)]
    pub output: OutputArgs,
    #[command(flatten)]
    pub report: ProgressArgs,
    /// Largest number of evaluations of the apex map the sweep may take (estimated: cells x
    /// steps, plus about 100 per cell for fixed points, 1000 for min-speed).
    #[arg(long, value_name = "N", default_value_t = DEFAULT_MAX_WORK)]
    pub max_work: f64,
    /// Compute only shard I of N (1-based) of the cells, or `slurm` for the shard of this
    /// Slurm array task; writes part files and a manifest for `hopsim merge`.
    #[arg(long, value_name = "I/N|slurm")]
    pub shard: Option<String>,
    #[command(flatten)]
    pub figure: FigureArgs,
}

#[derive(Debug, Args)]
#[command(mut_arg("scenario", |a| a.help(
    "Scenario file (TOML); its `[stability]` table gives the default grid"
)))]
pub struct ValidityArgs {
    #[command(flatten)]
    pub scenario: ScenarioArgs,
    /// Approximate stance dynamics or `all` (every one but numerical, the reference); default: all.
    #[arg(long, value_name = "D|all", value_parser = dynamics_or_all())]
    pub dynamics: Option<DynamicsChoice>,
    #[command(flatten)]
    pub axes: GridAxesArgs,
    #[command(flatten)]
    pub output: OutputArgs,
    #[command(flatten)]
    pub report: ProgressArgs,
    #[command(flatten)]
    pub figure: FigureArgs,
}

#[derive(Debug, Args)]
#[command(mut_arg("scenario", |a| a.help(
    "Scenario file (TOML): body, leg, dynamics and the start apex (whose energy level gets the \
     exact basin)"
)))]
pub struct BasinArgs {
    #[command(flatten)]
    pub scenario: ScenarioArgs,
    /// Start apex heights A:B:N in m (default: from the touchdown height l0 cos(alpha) to
    /// 0.6 l0 above it, 81 values).
    #[arg(long, value_name = "A:B:N", allow_hyphen_values = true)]
    pub heights: Option<String>,
    /// Start apex forward speeds A:B:N in m/s (default: 0.5 to 1.5 times the start speed,
    /// 81 values).
    #[arg(long, value_name = "A:B:N", allow_hyphen_values = true)]
    pub speeds: Option<String>,
    /// Apex-to-apex maps of each run, 1..=10000.
    #[arg(long, value_name = "N", default_value_t = basin::DEFAULT_STEPS)]
    pub steps: usize,
    /// Largest number of evaluations of the apex map the chart may take (start apexes x steps).
    #[arg(long, value_name = "N", default_value_t = DEFAULT_MAX_WORK)]
    pub max_work: f64,
    #[command(flatten)]
    pub report: ProgressArgs,
    /// Stance dynamics, overriding the scenario's `simulation.dynamics`.
    #[arg(long, value_name = "D", value_parser = ChoiceParser::<Dynamics>::new())]
    pub dynamics: Option<Dynamics>,
    #[command(flatten)]
    pub output: OutputArgs,
    #[command(flatten)]
    pub figure: FigureArgs,
}

#[derive(Debug, Args)]
#[command(mut_arg("scenario", |a| a.help(
    "Scenario file (TOML): body, leg stiffness, dynamics and the start apex, whose energy the \
     grid is at; its `[viability]` table gives the default grid"
)))]
pub struct ViabilityArgs {
    #[command(flatten)]
    pub scenario: ScenarioArgs,
    /// State axis A:B:N: normalised apex heights s = y / e, in (0, 1).
    #[arg(long, value_name = "A:B:N", allow_hyphen_values = true)]
    pub states: Option<String>,
    /// Action axis A:B:N: angles of attack in degrees from the VERTICAL, in [-90, 90]
    /// (negative: the foot lands behind the hip).
    #[arg(long = "alpha-deg", value_name = "A:B:N", allow_hyphen_values = true)]
    pub alpha_deg: Option<String>,
    /// State axis A:B:N of the two-dimensional kernel (legs that lose and gain energy): apex
    /// heights in m; with --speeds.
    #[arg(long, value_name = "A:B:N")]
    pub heights: Option<String>,
    /// State axis A:B:N of the two-dimensional kernel: forward apex speeds in m/s; with
    /// --heights.
    #[arg(long, value_name = "A:B:N")]
    pub speeds: Option<String>,
    /// Sweep the two-dimensional kernel over a scenario key: KEY=LIST, LIST numbers and
    /// ranges A:B:N separated by commas (vibly's damping study:
    /// leg.damping_s=0.001,0.005,0.01:0.19:19); writes sweep.csv, the mean measure per value.
    /// `none`: one kernel, even if the scenario's viability.sweep gives a sweep.
    #[arg(long, value_name = "KEY=LIST")]
    pub sweep: Option<String>,
    /// The failure rules (default: `viability.failure_set`, or hopsim).
    #[arg(long = "failure-set", value_name = "SET", value_parser = ChoiceParser::<FailureSet>::new())]
    pub failure_set: Option<FailureSet>,
    /// Largest number of evaluations of the apex map the kernel may take (estimated: states x
    /// angles, one step of each pair, plus the start state's row).
    #[arg(long, value_name = "N", default_value_t = DEFAULT_MAX_WORK)]
    pub max_work: f64,
    #[command(flatten)]
    pub report: ProgressArgs,
    #[command(flatten)]
    pub output: OutputArgs,
    #[command(flatten)]
    pub figure: FigureArgs,
}

#[derive(Debug, Args)]
#[command(mut_arg("scenario", |a| a.help(
    "Scenario file (TOML): the runner, the leg and the start apex the other parameters keep"
)))]
#[command(mut_arg("json", |a| a.help("Print the branches and events as JSON on stdout")))]
pub struct ContinuationArgs {
    #[command(flatten)]
    pub scenario: ScenarioArgs,
    /// The parameter to follow the fixed points in.
    #[arg(long, value_name = "P", value_parser = ChoiceParser::<Param>::new())]
    pub param: Param,
    /// First value of the parameter (in its unit: m/s, deg, rad, kN/m or dimensionless).
    #[arg(long, value_name = "A", allow_negative_numbers = true)]
    pub from: f64,
    /// Last value of the parameter (greater than --from).
    #[arg(long, value_name = "B", allow_negative_numbers = true)]
    pub to: f64,
    /// Stance dynamics or `all` for one set of branches each; default: the scenario's
    /// `simulation.dynamics`.
    #[arg(long, value_name = "D|all", value_parser = dynamics_or_all())]
    pub dynamics: Option<DynamicsChoice>,
    #[command(flatten)]
    pub output: OutputArgs,
    /// Largest number of evaluations of the apex map the branches may take (estimated: per
    /// dynamics, the fixed-point searches at the ends and the interior seeds, about 150
    /// evaluations each with the branches followed between them).
    #[arg(long, value_name = "N", default_value_t = DEFAULT_MAX_WORK)]
    pub max_work: f64,
    #[command(flatten)]
    pub figure: FigureArgs,
}

#[derive(Debug, Args)]
pub struct PlotArgs {
    /// A CSV written by a command: trajectory.csv, steps.csv, return_map.csv, stability_D.csv,
    /// continuation_D.csv, basin_D.csv, viability.csv, validity_D.csv, or the paper's
    /// figure2.csv ... figure6.csv, figure_asymptotic.csv.
    pub csv: PathBuf,
    /// The figure to draw: trajectory, forces, apex, return-map, stability,
    /// stability-compare (from every stability_D.csv in the folder), continuation, basin,
    /// viability, validity, figure2 ... figure6 or figure-asymptotic (default: from the
    /// CSV's columns; trajectory.csv gives both trajectory and forces).
    #[arg(long, value_name = "KIND")]
    pub kind: Option<String>,
    /// Output path without extension (default: the figure's own name beside the CSV).
    #[arg(long, value_name = "BASE")]
    pub out: Option<PathBuf>,
    /// Return map: `auto`, `full` or A:B (apex heights in m).
    #[arg(long, value_name = "auto|full|A:B", default_value = "auto")]
    pub zoom: String,
    /// Trajectory and forces: steps A:B.
    #[arg(long, value_name = "A:B")]
    pub steps_window: Option<String>,
    #[command(flatten)]
    pub figure: FigureArgs,
}

#[derive(Debug, Args)]
#[command(mut_arg("set", |a| a.help(
    "Override a scenario key: KEY=VALUE (repeatable), applied before the axes"
)))]
pub struct SweepArgs {
    /// An axis KEY=A:B:N: a dotted numeric scenario key (leg.k_kn_per_m, leg.K,
    /// leg.alpha0_deg, start.apex_speed_m_s, body.mass_kg, ...) and N values from A to B, or
    /// KEY=NAME,NAME,... for a key of names (leg.law=linear,segmented); one to four, the
    /// first varying slowest.
    #[arg(long = "axis", value_name = "KEY=A:B:N", required = true)]
    pub axis: Vec<String>,
    /// What each cell computes.
    #[arg(long, value_name = "C", value_parser = ChoiceParser::<Criterion>::new())]
    pub criterion: Criterion,
    /// Stance dynamics or `all`; default: the scenario's `simulation.dynamics`.
    #[arg(long, value_name = "D|all", value_parser = dynamics_or_all())]
    pub dynamics: Option<DynamicsChoice>,
    /// Steps a run must survive (default: `stability.steps`, or 24).
    #[arg(long, value_name = "N")]
    pub steps: Option<usize>,
    /// Start apex speeds A:B in m/s of `--criterion min-speed` (default 1:15).
    #[arg(long, value_name = "A:B")]
    pub speed_range: Option<String>,
    // (The scenario here, after the axes' flags, so that `--set` keeps its place in --help.)
    #[command(flatten)]
    pub scenario: ScenarioArgs,
    /// Table format.
    #[arg(long, value_name = "F", default_value = "csv", value_parser = ChoiceParser::<sweep::Format>::new())]
    pub format: sweep::Format,
    /// Output folder; results go to DIR/NAME/, NAME being the scenario's name.
    #[arg(long, value_name = "DIR", default_value = "output")]
    pub out: PathBuf,
    /// Compute only shard I of N (1-based) of the cells, or `slurm` for the shard of this
    /// Slurm array task; writes part files and a manifest for `hopsim merge`.
    #[arg(long, value_name = "I/N|slurm")]
    pub shard: Option<String>,
    #[command(flatten)]
    pub report: ProgressArgs,
    /// Largest number of evaluations of the apex map the sweep may take (estimated: cells x
    /// dynamics x steps, plus about 100 per cell for fixed points, 1000 for min-speed).
    #[arg(long, value_name = "N", default_value_t = DEFAULT_MAX_WORK)]
    pub max_work: f64,
    /// Print the summary as JSON on stdout.
    #[arg(long)]
    pub json: bool,
}

#[derive(Debug, Args)]
pub struct MergeArgs {
    /// Folder holding the part files and manifests (`*.part-I-of-N.*`) of one or more runs;
    /// the merged files are written there.
    pub dir: PathBuf,
    /// Print a summary as JSON on stdout.
    #[arg(long)]
    pub json: bool,
}

// The parsed arguments as the plain options of each command.

impl From<FigureArgs> for FigureOptions {
    fn from(a: FigureArgs) -> FigureOptions {
        FigureOptions {
            width_mm: a.width_mm,
            height_mm: a.height_mm,
            font_scale: a.font_scale,
            no_title: a.no_title,
            format: a.format,
            dpi: a.dpi,
        }
    }
}

impl From<ProgressArgs> for ProgressOptions {
    fn from(a: ProgressArgs) -> ProgressOptions {
        ProgressOptions {
            quiet: a.quiet,
            progress: a.progress,
        }
    }
}

impl From<GridAxesArgs> for GridAxes {
    fn from(a: GridAxesArgs) -> GridAxes {
        GridAxes {
            k_kn: a.k_kn,
            alpha0_deg: a.alpha0_deg,
            big_k: a.big_k,
            alpha: a.alpha,
        }
    }
}

impl From<RunArgs> for run::Options {
    fn from(a: RunArgs) -> run::Options {
        run::Options {
            scenario: a.scenario.scenario,
            set: a.scenario.set,
            out: a.output.out,
            json: a.output.json,
            dynamics: a.dynamics,
            no_plots: a.output.no_plots,
            no_trajectory: a.no_trajectory,
            steps_window: a.steps_window,
            figure: a.figure.into(),
        }
    }
}

impl From<SolveArgs> for solve::Options {
    fn from(a: SolveArgs) -> solve::Options {
        solve::Options {
            vx: a.vx,
            vy: a.vy,
            alpha: a.alpha,
            mass_kg: a.mass_kg,
            leg_length_m: a.leg_length_m,
            vx_m_s: a.vx_m_s,
            vy_m_s: a.vy_m_s,
            alpha0_deg: a.alpha0_deg,
            dynamics: a.dynamics,
            law: a.law,
            knee_rest_deg: a.knee_rest_deg,
            json: a.json,
        }
    }
}

impl From<PaperArgs> for paper::Options {
    fn from(a: PaperArgs) -> paper::Options {
        paper::Options {
            out: a.out,
            athletes: a.athletes,
            no_plots: a.no_plots,
            figure: a.figure.into(),
        }
    }
}

impl From<FixedPointsArgs> for fixed_points::Options {
    fn from(a: FixedPointsArgs) -> fixed_points::Options {
        fixed_points::Options {
            scenario: a.scenario.scenario,
            set: a.scenario.set,
            dynamics: a.dynamics,
            json: a.json,
            full_state: a.full_state,
        }
    }
}

impl From<ReturnMapArgs> for return_map::Options {
    fn from(a: ReturnMapArgs) -> return_map::Options {
        return_map::Options {
            scenario: a.scenario.scenario,
            set: a.scenario.set,
            dynamics: a.dynamics,
            out: a.output.out,
            points: a.points,
            cobweb_steps: a.cobweb_steps,
            json: a.output.json,
            no_plots: a.output.no_plots,
            zoom: a.zoom,
            figure: a.figure.into(),
        }
    }
}

impl From<StabilityArgs> for stability::Options {
    fn from(a: StabilityArgs) -> stability::Options {
        stability::Options {
            scenario: a.scenario.scenario,
            set: a.scenario.set,
            dynamics: a.dynamics,
            axes: a.axes.into(),
            retraction_deg_s: a.retraction_deg_s,
            energy_j: a.energy_j,
            steps: a.steps,
            criterion: a.criterion,
            speed_range: a.speed_range,
            no_plots: a.output.no_plots,
            out: a.output.out,
            report: a.report.into(),
            max_work: a.max_work,
            json: a.output.json,
            shard: a.shard,
            figure: a.figure.into(),
        }
    }
}

impl From<ValidityArgs> for validity::Options {
    fn from(a: ValidityArgs) -> validity::Options {
        validity::Options {
            scenario: a.scenario.scenario,
            set: a.scenario.set,
            dynamics: a.dynamics,
            axes: a.axes.into(),
            out: a.output.out,
            json: a.output.json,
            no_plots: a.output.no_plots,
            report: a.report.into(),
            figure: a.figure.into(),
        }
    }
}

impl From<BasinArgs> for basin::Options {
    fn from(a: BasinArgs) -> basin::Options {
        basin::Options {
            scenario: a.scenario.scenario,
            set: a.scenario.set,
            heights: a.heights,
            speeds: a.speeds,
            steps: a.steps,
            max_work: a.max_work,
            report: a.report.into(),
            dynamics: a.dynamics,
            out: a.output.out,
            json: a.output.json,
            no_plots: a.output.no_plots,
            figure: a.figure.into(),
        }
    }
}

impl From<ViabilityArgs> for viability::Options {
    fn from(a: ViabilityArgs) -> viability::Options {
        viability::Options {
            scenario: a.scenario.scenario,
            set: a.scenario.set,
            states: a.states,
            alpha_deg: a.alpha_deg,
            heights: a.heights,
            speeds: a.speeds,
            sweep: a.sweep,
            failure_set: a.failure_set,
            max_work: a.max_work,
            report: a.report.into(),
            json: a.output.json,
            out: a.output.out,
            no_plots: a.output.no_plots,
            figure: a.figure.into(),
        }
    }
}

impl From<ContinuationArgs> for continuation::Options {
    fn from(a: ContinuationArgs) -> continuation::Options {
        continuation::Options {
            scenario: a.scenario.scenario,
            set: a.scenario.set,
            param: a.param,
            from: a.from,
            to: a.to,
            dynamics: a.dynamics,
            out: a.output.out,
            max_work: a.max_work,
            json: a.output.json,
            no_plots: a.output.no_plots,
            figure: a.figure.into(),
        }
    }
}

impl From<PlotArgs> for plot::Options {
    fn from(a: PlotArgs) -> plot::Options {
        plot::Options {
            csv: a.csv,
            kind: a.kind,
            out: a.out,
            zoom: a.zoom,
            steps_window: a.steps_window,
            figure: a.figure.into(),
        }
    }
}

impl From<SweepArgs> for sweep::Options {
    fn from(a: SweepArgs) -> sweep::Options {
        sweep::Options {
            scenario: a.scenario.scenario,
            axis: a.axis,
            criterion: a.criterion,
            dynamics: a.dynamics,
            steps: a.steps,
            speed_range: a.speed_range,
            set: a.scenario.set,
            format: a.format,
            out: a.out,
            shard: a.shard,
            report: a.report.into(),
            max_work: a.max_work,
            json: a.json,
        }
    }
}

impl From<MergeArgs> for merge::Options {
    fn from(a: MergeArgs) -> merge::Options {
        merge::Options {
            dir: a.dir,
            json: a.json,
        }
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn command_definition_is_consistent() {
        use clap::CommandFactory;
        super::Cli::command().debug_assert();
    }
}
