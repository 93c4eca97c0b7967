//! Command-line types (clap) and their dispatch to the commands in [`crate::commands`].

use crate::commands;
use clap::builder::{PossibleValue, TypedValueParser};
use clap::{Args, Parser, Subcommand};
use hopsim::choice::{list_or, Choice};
use hopsim::stance::Dynamics;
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
    Basin(commands::basin::BasinArgs),
    /// Viability kernel over normalised apex height x angle of attack at the scenario's energy.
    Viability(commands::viability::ViabilityArgs),
    /// Branches of fixed points of the apex map followed in a parameter, with their events.
    Continuation(commands::continuation::ContinuationArgs),
    /// Redraw a figure from the CSV a command wrote (restyle without recomputing).
    Plot(commands::plot::PlotArgs),
    /// Sweep one to four scenario keys as axes (--axis KEY=A:B:N): one table row per cell.
    Sweep(commands::sweep::SweepArgs),
    /// Put the shards of a sweep or stability run (--shard I/N) back together.
    Merge(commands::merge::MergeArgs),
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

impl FigureArgs {
    /// The figure style, checked (an input error naming the option).
    pub fn style(&self) -> Result<hopsim::plot::Style, CliError> {
        let formats = self
            .format
            .parse()
            .map_err(|e: String| CliError::input(anyhow::anyhow!("--format: {e}")))?;
        let style = hopsim::plot::Style {
            width_mm: self.width_mm,
            height_mm: self.height_mm,
            font_scale: self.font_scale,
            titles: !self.no_title,
            dpi: self.dpi,
            formats,
        };
        style
            .validate()
            .map_err(|e| CliError::input(anyhow::anyhow!(e)))?;
        Ok(style)
    }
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

/// One stance dynamics, or all of them.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DynamicsChoice {
    One(Dynamics),
    All,
}

impl DynamicsChoice {
    /// The dynamics to compute, `default` when none was given.
    pub fn resolve(choice: Option<DynamicsChoice>, default: Dynamics) -> Vec<Dynamics> {
        match choice {
            None => vec![default],
            Some(DynamicsChoice::One(d)) => vec![d],
            Some(DynamicsChoice::All) => Dynamics::ALL.to_vec(),
        }
    }
}

impl std::str::FromStr for DynamicsChoice {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        if s == "all" {
            return Ok(DynamicsChoice::All);
        }
        s.parse::<Dynamics>().map(DynamicsChoice::One).map_err(|_| {
            let mut names = Dynamics::NAMES.to_vec();
            names.push("all");
            format!(
                "unknown dynamics '{}': expected {}",
                hopsim::export::cut_text(s),
                list_or(&names)
            )
        })
    }
}

#[derive(Debug, Args)]
pub struct FixedPointsArgs {
    /// Scenario file (TOML).
    pub scenario: PathBuf,
    /// Override a scenario key: KEY=VALUE with a dotted key (`leg.k_kn_per_m=25`), VALUE
    /// read as TOML (else as a string); repeatable, applied in order after the file.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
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
pub struct ReturnMapArgs {
    /// Scenario file (TOML).
    pub scenario: PathBuf,
    /// Override a scenario key: KEY=VALUE with a dotted key (`leg.k_kn_per_m=25`), VALUE
    /// read as TOML (else as a string); repeatable, applied in order after the file.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// Stance dynamics or `all` for one curve each; default:
    /// the scenario's `simulation.dynamics`.
    #[arg(long, value_name = "D|all", value_parser = dynamics_or_all())]
    pub dynamics: Option<DynamicsChoice>,
    /// Output folder; results go to DIR/NAME/, NAME being the scenario's name.
    #[arg(long, value_name = "DIR", default_value = "output")]
    pub out: PathBuf,
    /// Apex heights at which P_e is evaluated (evenly spaced in the touchdown's vertical speed).
    #[arg(long, value_name = "N", default_value_t = 400)]
    pub points: usize,
    /// Steps of the cobweb (the scenario's run from its start apex); default: `simulation.steps`.
    #[arg(long, value_name = "N")]
    pub cobweb_steps: Option<usize>,
    /// Print a summary as JSON on stdout.
    #[arg(long)]
    pub json: bool,
    /// Write no plots (CSV only).
    #[arg(long)]
    pub no_plots: bool,
    /// Apex heights shown: `auto` (the fixed points and the cobweb, with a margin), `full`
    /// (all of P_e) or A:B in m.
    #[arg(long, value_name = "auto|full|A:B", default_value = "auto")]
    pub zoom: String,
    #[command(flatten)]
    pub figure: FigureArgs,
}

/// The axes of a stability grid (`stability`, `validity`): a stiffness axis in kN/m or
/// dimensionless, an angle axis from the horizontal in degrees or from the vertical in radians.
#[derive(Debug, Args)]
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

#[derive(Debug, Args)]
pub struct StabilityArgs {
    /// Scenario file (TOML); its `[stability]` table gives the default grid.
    pub scenario: PathBuf,
    /// Override a scenario key: KEY=VALUE with a dotted key (`leg.k_kn_per_m=25`), VALUE
    /// read as TOML (else as a string); repeatable, applied in order after the file.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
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
    /// Steps a run must survive (default: `stability.steps`, or 24).
    #[arg(long, value_name = "N")]
    pub steps: Option<usize>,
    /// What to compute (default: `stability.criterion`, or both).
    #[arg(long, value_name = "C", value_parser = ChoiceParser::<hopsim::scenario::Criterion>::new())]
    pub criterion: Option<hopsim::scenario::Criterion>,
    /// Start apex speeds A:B in m/s of `--criterion min-speed` (default 1:15).
    #[arg(long, value_name = "A:B", allow_hyphen_values = true)]
    pub speed_range: Option<String>,
    /// Write no plots (CSV only).
    #[arg(long)]
    pub no_plots: bool,
    /// Output folder; results go to DIR/NAME/, NAME being the scenario's name.
    #[arg(long, value_name = "DIR", default_value = "output")]
    pub out: PathBuf,
    #[command(flatten)]
    pub report: ProgressArgs,
    /// Largest number of evaluations of the apex map the sweep may take (estimated: cells x
    /// steps, plus about 100 per cell for fixed points, 1000 for min-speed).
    #[arg(long, value_name = "N", default_value_t = crate::commands::DEFAULT_MAX_WORK)]
    pub max_work: f64,
    /// Print the summary as JSON on stdout.
    #[arg(long)]
    pub json: bool,
    /// Compute only shard I of N (1-based) of the cells, or `slurm` for the shard of this
    /// Slurm array task; writes part files and a manifest for `hopsim merge`.
    #[arg(long, value_name = "I/N|slurm")]
    pub shard: Option<String>,
    #[command(flatten)]
    pub figure: FigureArgs,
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

#[derive(Debug, Args)]
pub struct ValidityArgs {
    /// Scenario file (TOML); its `[stability]` table gives the default grid.
    pub scenario: PathBuf,
    /// Approximate stance dynamics or `all` (every one but numerical, the reference); default: all.
    #[arg(long, value_name = "D|all", value_parser = dynamics_or_all())]
    pub dynamics: Option<DynamicsChoice>,
    #[command(flatten)]
    pub axes: GridAxesArgs,
    /// Output folder; results go to DIR/NAME/, NAME being the scenario's name.
    #[arg(long, value_name = "DIR", default_value = "output")]
    pub out: PathBuf,
    /// Print the summary as JSON on stdout.
    #[arg(long)]
    pub json: bool,
    /// Write no plots (CSV only).
    #[arg(long)]
    pub no_plots: bool,
    #[command(flatten)]
    pub report: ProgressArgs,
    #[command(flatten)]
    pub figure: FigureArgs,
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
pub struct RunArgs {
    /// Scenario file (TOML).
    pub scenario: PathBuf,
    /// Override a scenario key: KEY=VALUE with a dotted key (`leg.k_kn_per_m=25`), VALUE
    /// read as TOML (else as a string); repeatable, applied in order after the file.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// Output folder; results go to DIR/NAME/, NAME being the scenario's name.
    #[arg(long, value_name = "DIR", default_value = "output")]
    pub out: PathBuf,
    /// Print the summary as JSON on stdout instead of the table (a list with `--dynamics all`).
    #[arg(long)]
    pub json: bool,
    /// Stance dynamics or `all` for each in turn, overriding the scenario's
    /// `simulation.dynamics`; the files of another dynamics than the scenario's carry its name
    /// (`steps_geyer.csv`, `summary_geyer.json`, ...).
    #[arg(long, value_name = "D|all", value_parser = dynamics_or_all())]
    pub dynamics: Option<DynamicsChoice>,
    /// Write no plots.
    #[arg(long)]
    pub no_plots: bool,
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
    /// Print JSON on stdout instead of the table.
    #[arg(long)]
    pub json: bool,
}

/// A failed command: bad input (exit status 2) or a failure while working (exit status 1).
#[derive(Debug)]
pub enum CliError {
    Input(anyhow::Error),
    Runtime(anyhow::Error),
}

impl CliError {
    pub fn exit_code(&self) -> i32 {
        match self {
            CliError::Input(_) => 2,
            CliError::Runtime(_) => 1,
        }
    }

    pub fn input(e: impl Into<anyhow::Error>) -> Self {
        CliError::Input(e.into())
    }

    pub fn runtime(e: impl Into<anyhow::Error>) -> Self {
        CliError::Runtime(e.into())
    }
}

impl std::fmt::Display for CliError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let (CliError::Input(e) | CliError::Runtime(e)) = self;
        if f.alternate() {
            write!(f, "{e:#}")
        } else {
            write!(f, "{e}")
        }
    }
}

/// The message of a failed command: the error and its causes, each cause once (a cause whose
/// text the message already holds, such as an OS error a file error quotes, is not repeated),
/// numbers as the error wrote them.
pub fn message(e: &CliError) -> String {
    let (CliError::Input(e) | CliError::Runtime(e)) = e;
    let mut text = e.to_string();
    for cause in e.chain().skip(1) {
        let c = cause.to_string();
        if !text.contains(&c) {
            text.push_str(": ");
            text.push_str(&c);
        }
    }
    text
}

/// Runs a parsed command line.
pub fn execute(cli: Cli) -> Result<(), CliError> {
    let result = dispatch(cli);
    match result {
        Ok(()) => commands::commit_outputs(),
        Err(e) => {
            commands::discard_outputs();
            Err(e)
        }
    }
}

fn dispatch(cli: Cli) -> Result<(), CliError> {
    match cli.command {
        Command::Run(a) => commands::run::execute(&a),
        Command::Solve(a) => commands::solve::execute(&a),
        Command::Paper(a) => commands::paper::execute(&a),
        Command::FixedPoints(a) => commands::fixed_points::execute(&a),
        Command::ReturnMap(a) => commands::return_map::execute(&a),
        Command::Stability(a) => commands::stability::execute(&a),
        Command::Validity(a) => commands::validity::execute(&a),
        Command::Basin(a) => commands::basin::execute(&a),
        Command::Viability(a) => commands::viability::execute(&a),
        Command::Continuation(a) => commands::continuation::execute(&a),
        Command::Plot(a) => commands::plot::execute(&a),
        Command::Sweep(a) => commands::sweep::execute(&a),
        Command::Merge(a) => commands::merge::execute(&a),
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
