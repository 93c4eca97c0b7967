//! The one table of scenario keys: for every table and key of a scenario file, its dotted
//! name, meaning, unit and admissible values, default, and the "expected ..." phrase that error
//! messages use. The README's key table is rendered from it ([`markdown_table`]).

use hopsim_analysis::apex::viability::FailureSet;
use hopsim_analysis::apex::Criterion;
use hopsim_core::choice::{list_or, Choice};
use hopsim_core::integrate::Backend;
use hopsim_core::leg::PolicyKind;
use hopsim_core::stance::{Dynamics, LawKind};
use std::fmt::Write as _;
use std::sync::LazyLock;

/// What a key is when the file does not give it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum KeyDefault {
    /// The file must give it.
    Required,
    /// Optional, with no default (absent means absent).
    Optional,
    /// Optional; absent means this TOML value.
    Value(&'static str),
    /// Optional or required as the words say (a default taken from elsewhere, or a rule such
    /// as "exactly one of these keys").
    Rule(&'static str),
}

impl KeyDefault {
    /// The default as written in the README's table.
    pub fn describe(&self) -> String {
        match self {
            KeyDefault::Required => "required".to_string(),
            KeyDefault::Optional => "none".to_string(),
            KeyDefault::Value(v) => format!("`{v}`"),
            KeyDefault::Rule(r) => r.to_string(),
        }
    }
}

/// One table or key of a scenario file.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Key {
    /// Dotted name, e.g. `body.mass_kg`; a table's entry has the table's name, e.g. `body`.
    pub name: &'static str,
    /// What it means.
    pub meaning: &'static str,
    /// Its unit and admissible values.
    pub values: &'static str,
    /// What it is when absent.
    pub default: KeyDefault,
    /// What it must hold, as error messages say it: `expected <this>, got ...`.
    pub expected: &'static str,
}

impl Key {
    /// The last component of the dotted name (`mass_kg` for `body.mass_kg`).
    pub fn leaf(&self) -> &'static str {
        self.name.rsplit('.').next().unwrap_or(self.name)
    }

    /// The dotted name of the enclosing table (`""` at the top level).
    pub fn parent(&self) -> &'static str {
        self.name.rsplit_once('.').map_or("", |(p, _)| p)
    }

    /// Whether this entry is a table (other keys lie inside it).
    pub fn is_table(&self) -> bool {
        KEYS.iter().any(|k| k.parent() == self.name)
    }
}

const ONE_OF_THREE: &str = "required: exactly one of the three";
const ONE_GROUP: &str = "required: exactly one of the groups, both keys";
const ONE_OF_TWO: &str = "required: exactly one of the two";

/// Every table and key of a scenario file, each table followed by its keys, in the order of
/// the fields of [`super::ScenarioFile`] and its tables.
pub static KEYS: &[Key] = &[
    Key {
        name: "name",
        meaning: "scenario name; names the output folder",
        values: "string usable as a folder name (no `/`, `\\`, `.` or `..`)",
        default: KeyDefault::Rule("the file stem"),
        expected: "a string (the scenario name)",
    },
    Key {
        name: "description",
        meaning: "free text",
        values: "string",
        default: KeyDefault::Optional,
        expected: "a string",
    },
    Key {
        name: "body",
        meaning: "the runner's body",
        values: "table",
        default: KeyDefault::Required,
        expected: "a table [body] with mass_kg and leg_length_m",
    },
    Key {
        name: "body.mass_kg",
        meaning: "mass `m`",
        values: "kg, > 0",
        default: KeyDefault::Required,
        expected: "a positive finite number of kilograms",
    },
    Key {
        name: "body.leg_length_m",
        meaning: "leg rest length `l0`",
        values: "m, > 0",
        default: KeyDefault::Required,
        expected: "a positive finite leg rest length in metres",
    },
    Key {
        name: "body.gravity_m_s2",
        meaning: "gravitational acceleration `g`",
        values: "m/s^2, > 0",
        default: KeyDefault::Value("9.81"),
        expected: "a positive finite gravitational acceleration in m/s^2",
    },
    Key {
        name: "leg",
        meaning: "the leg: one stiffness key and one angle-of-attack key",
        values: "table",
        default: KeyDefault::Required,
        expected: "a table [leg] with one stiffness key and one angle key",
    },
    Key {
        name: "leg.k_kn_per_m",
        meaning: "physical leg stiffness `k`",
        values: "kN/m, > 0",
        default: KeyDefault::Rule(ONE_OF_THREE),
        expected: "a positive finite stiffness in kN/m",
    },
    Key {
        name: "leg.K",
        meaning: "dimensionless leg stiffness `K = k l0 / (m g)`",
        values: "> 0",
        default: KeyDefault::Rule(ONE_OF_THREE),
        expected: "a positive finite dimensionless stiffness K = k l0/(m g)",
    },
    Key {
        name: "leg.stiffness",
        meaning: "solve the symmetric-stance stiffness `K*` for the start state",
        values: "`\"symmetric\"`",
        default: KeyDefault::Rule(ONE_OF_THREE),
        expected: "the string \"symmetric\" (or a number as leg.k_kn_per_m or leg.K)",
    },
    Key {
        name: "leg.alpha_rad",
        meaning: "angle of attack from the VERTICAL",
        values: "rad, in (0, pi/2)",
        default: KeyDefault::Rule(ONE_OF_THREE),
        expected: "an angle of attack from the vertical in radians, in (0, pi/2)",
    },
    Key {
        name: "leg.alpha_deg",
        meaning: "angle of attack from the VERTICAL",
        values: "degrees, in (0, 90)",
        default: KeyDefault::Rule(ONE_OF_THREE),
        expected: "an angle of attack from the vertical in degrees, in (0, 90)",
    },
    Key {
        name: "leg.alpha0_deg",
        meaning: "angle of attack from the HORIZONTAL: `alpha = 90 deg - alpha0`",
        values: "degrees, in (0, 90)",
        default: KeyDefault::Rule(ONE_OF_THREE),
        expected: "an angle of attack from the horizontal in degrees, in (0, 90)",
    },
    Key {
        name: "leg.policy",
        meaning: "leg placement: the angle of attack at touchdown (the angle key gives it at the apex)",
        values: CHOICE,
        default: KeyDefault::Value("\"fixed\""),
        expected: CHOICE,
    },
    Key {
        name: "leg.retraction_deg_s",
        meaning: "swing-leg retraction rate `omega_R`: `alpha0(t) = alpha0 + omega_R (t - t_apex)`, capped at 90 deg (negative: protraction)",
        values: "deg/s, finite; only with `policy = \"retraction\"`",
        default: KeyDefault::Rule("required with `policy = \"retraction\"`, else an error"),
        expected: "a finite retraction rate in degrees per second",
    },
    Key {
        name: "leg.target_apex_height_m",
        meaning: "apex height the deadbeat placement brings each step to",
        values: "m, > 0; only with `policy = \"deadbeat\"`",
        default: KeyDefault::Rule("required with `policy = \"deadbeat\"`, else an error"),
        expected: "a positive finite target apex height in metres",
    },
    Key {
        name: "leg.law",
        meaning: "the leg's force law; the stiffness keys give its secant stiffness at 10 % compression, `F(0.9 l0) = 0.1 k l0`",
        values: CHOICE,
        default: KeyDefault::Value("\"linear\""),
        expected: CHOICE,
    },
    Key {
        name: "leg.knee_rest_deg",
        meaning: "rest knee angle `beta0` of the segmented leg (two equal segments of length `l0 / sqrt(2 (1 - cos beta0))`)",
        values: "degrees, in (0, 180); only with `law = \"segmented\"`",
        default: KeyDefault::Rule("170 with `law = \"segmented\"`"),
        expected: "a knee angle in degrees, in (0, 180)",
    },
    Key {
        name: "leg.force_table",
        meaning: "measured leg force `[[compression_m, force_n], ...]`, monotone cubic interpolation; scaled by the stiffness key to its secant stiffness at 10 % compression",
        values: "from `[0, 0]`, increasing in both, reaching 10 % of `l0`; only with `law = \"table\"`",
        default: KeyDefault::Rule("required with `law = \"table\"`, else an error"),
        expected: "an array of [compression_m, force_n] pairs from [0, 0], increasing in both",
    },
    Key {
        name: "leg.actuator_fraction",
        meaning: "the damper-actuator leg's actuator: its rest length is this fraction of `l0`, in series with a spring of rest length `(1 - f) l0`",
        values: "in (0, 1); only with `law = \"daslip\"`",
        default: KeyDefault::Rule("0.1 with `law = \"daslip\"`"),
        expected: "a fraction of the leg length, in (0, 1)",
    },
    Key {
        name: "leg.damping_s",
        meaning: "the damper-actuator leg's damping `D = c / k`: the damper parallel to the actuator has coefficient `c = D k`",
        values: "s, > 0; only with `law = \"daslip\"`",
        default: KeyDefault::Rule("required with `law = \"daslip\"`, else an error"),
        expected: "a positive damping time in seconds",
    },
    Key {
        name: "leg.nominal",
        meaning: "the nominal gait whose plain spring-mass stance (at the leg's stiffness and angle of attack) the actuator replays against the time since touchdown",
        values: "a table of `apex_height_m` and `apex_speed_m_s`; only with `law = \"daslip\"`",
        default: KeyDefault::Rule("the start apex"),
        expected: "a table with apex_height_m and apex_speed_m_s",
    },
    Key {
        name: "leg.nominal.apex_height_m",
        meaning: "apex height of the nominal gait",
        values: "m, > 0, above the touchdown height `l0 cos(alpha)`",
        default: KeyDefault::Rule("the start apex's height"),
        expected: "a positive apex height in metres",
    },
    Key {
        name: "leg.nominal.apex_speed_m_s",
        meaning: "forward speed of the nominal gait at its apex",
        values: "m/s, > 0",
        default: KeyDefault::Rule("the start apex's speed"),
        expected: "a positive speed in metres per second",
    },
    Key {
        name: "leg.damping_n_s_per_m",
        meaning: "the damped leg's damper coefficient `c`, parallel to the spring: `F = k (l_r - L) - c L'`",
        values: "N s/m, >= 0; only with `law = \"damped\"`",
        default: KeyDefault::Rule("required with `law = \"damped\"`, else an error"),
        expected: "a damper coefficient in N s/m, at least 0",
    },
    Key {
        name: "leg.thrust_m",
        meaning: "the damped leg's thrust: its rest length grows by this much, linearly with the leg's extension from the largest compression back to `l0`",
        values: "m, >= 0 and less than `l0`; only with `law = \"damped\"`",
        default: KeyDefault::Rule("0 with `law = \"damped\"`"),
        expected: "a thrust length in metres, at least 0",
    },
    Key {
        name: "start",
        meaning: "the start state: one group of two keys",
        values: "table",
        default: KeyDefault::Required,
        expected: "a table [start] with one start group",
    },
    Key {
        name: "start.apex_height_m",
        meaning: "apex height above the ground (with `apex_speed_m_s`)",
        values: "m, above the touchdown height `l0 cos(alpha)`",
        default: KeyDefault::Rule(ONE_GROUP),
        expected: "an apex height in metres above the touchdown height l0 cos(alpha)",
    },
    Key {
        name: "start.apex_speed_m_s",
        meaning: "forward speed at the apex (with `apex_height_m`)",
        values: "m/s, > 0",
        default: KeyDefault::Rule(ONE_GROUP),
        expected: "a positive finite forward apex speed in m/s",
    },
    Key {
        name: "start.touchdown_vx_m_s",
        meaning: "forward speed at touchdown (with `touchdown_vy_m_s`)",
        values: "m/s, > 0",
        default: KeyDefault::Rule(ONE_GROUP),
        expected: "a positive finite forward touchdown speed in m/s",
    },
    Key {
        name: "start.touchdown_vy_m_s",
        meaning: "downward speed at touchdown, positive when falling (with `touchdown_vx_m_s`)",
        values: "m/s, > 0",
        default: KeyDefault::Rule(ONE_GROUP),
        expected: "a positive finite downward touchdown speed in m/s",
    },
    Key {
        name: "start.touchdown_vx_froude",
        meaning: "forward speed at touchdown `V_X` (with `touchdown_vy_froude`)",
        values: "units of `sqrt(g l0)`, > 0",
        default: KeyDefault::Rule(ONE_GROUP),
        expected: "a positive finite forward touchdown speed in units of sqrt(g l0)",
    },
    Key {
        name: "start.touchdown_vy_froude",
        meaning: "downward speed at touchdown `V_Y` (with `touchdown_vx_froude`)",
        values: "units of `sqrt(g l0)`, > 0",
        default: KeyDefault::Rule(ONE_GROUP),
        expected: "a positive finite downward touchdown speed in units of sqrt(g l0)",
    },
    Key {
        name: "start.vlo_height_m",
        meaning: "the bipedal model: height at the vertical leg orientation, the single-support leg vertical under the body (with `vlo_speed_m_s`; vertical speed zero)",
        values: "m, > 0 and at most `l0`; only with `simulation.model = \"bipedal\"`",
        default: KeyDefault::Rule(ONE_GROUP),
        expected: "a positive finite height in metres, at most the leg length",
    },
    Key {
        name: "start.vlo_speed_m_s",
        meaning: "the bipedal model: forward speed at the vertical leg orientation (with `vlo_height_m`)",
        values: "m/s, > 0",
        default: KeyDefault::Rule(ONE_GROUP),
        expected: "a positive finite forward speed in m/s",
    },
    Key {
        name: "simulation",
        meaning: "simulation settings",
        values: "table",
        default: KeyDefault::Rule("optional; so is each of its keys"),
        expected: "a table [simulation]",
    },
    Key {
        name: "simulation.steps",
        meaning: "apex-to-apex steps to simulate",
        values: "integer, 1..=100000",
        default: KeyDefault::Value("20"),
        expected: "an integer number of steps in 1..=100000",
    },
    Key {
        name: "simulation.model",
        meaning: "the model: `\"slip\"` the spring-mass runner on one leg, `\"bipedal\"` a point mass on two legs of the same law (walking, grounded running, running)",
        values: CHOICE,
        default: KeyDefault::Value("\"slip\""),
        expected: CHOICE,
    },
    Key {
        name: "simulation.dynamics",
        meaning: "stance model",
        values: CHOICE,
        default: KeyDefault::Value("\"numerical\""),
        expected: CHOICE,
    },
    Key {
        name: "simulation.integrator",
        meaning: "method and driver of the numerical stance's adaptive steps: `\"rkn12\"` Runge–Kutta–Nyström 12(10), `\"native\"` DOP853, `\"ode_solvers\"` DOP853 through the ode_solvers crate",
        values: CHOICE,
        default: KeyDefault::Value("\"rkn12\""),
        expected: CHOICE,
    },
    Key {
        name: "simulation.rtol",
        meaning: "relative tolerance of the numerical stance",
        values: "in (0, 1e-2)",
        default: KeyDefault::Value("1e-10"),
        expected: "a relative tolerance > 0 and < 1e-2",
    },
    Key {
        name: "simulation.atol",
        meaning: "absolute tolerance of the numerical stance",
        values: "in (0, 1e-2)",
        default: KeyDefault::Value("1e-10"),
        expected: "an absolute tolerance > 0 and < 1e-2",
    },
    Key {
        name: "simulation.max_stance_time",
        meaning: "bound on the duration of one stance",
        values: "units of `sqrt(l0/g)`, > 0",
        default: KeyDefault::Value("10.0"),
        expected: "a positive finite dimensionless time",
    },
    Key {
        name: "output",
        meaning: "output settings",
        values: "table",
        default: KeyDefault::Rule("optional; so is each of its keys"),
        expected: "a table [output]",
    },
    Key {
        name: "output.sample_rate_hz",
        meaning: "trajectory sampling rate",
        values: "Hz, in (0, 1e6]",
        default: KeyDefault::Value("1000.0"),
        expected: "a sampling rate in Hz, > 0 and <= 1e6",
    },
    Key {
        name: "output.plots",
        meaning: "write the plots",
        values: "`true` or `false`",
        default: KeyDefault::Value("true"),
        expected: "true or false",
    },
    Key {
        name: "output.trajectory",
        meaning: "write the sampled trajectory (`trajectory.csv`, its figures); with it, a run may have at most 2,000,000 samples",
        values: "`true` or `false`",
        default: KeyDefault::Value("true"),
        expected: "true or false",
    },
    Key {
        name: "stability",
        meaning: "default grid of `hopsim stability`: one stiffness axis and one angle axis",
        values: "table",
        default: KeyDefault::Rule("optional (else the axes are flags)"),
        expected: "a table [stability] with one stiffness axis and one angle axis",
    },
    Key {
        name: "stability.k_kn_per_m",
        meaning: "stiffness axis `k`",
        values: "range `\"A:B:N\"`, kN/m, > 0",
        default: KeyDefault::Rule(ONE_OF_TWO),
        expected: "a range \"A:B:N\" of stiffnesses in kN/m",
    },
    Key {
        name: "stability.K",
        meaning: "dimensionless stiffness axis `K`",
        values: "range `\"A:B:N\"`, > 0",
        default: KeyDefault::Rule(ONE_OF_TWO),
        expected: "a range \"A:B:N\" of dimensionless stiffnesses",
    },
    Key {
        name: "stability.alpha0_deg",
        meaning: "angle axis `alpha0`, from the HORIZONTAL",
        values: "range `\"A:B:N\"`, degrees, in (0, 90)",
        default: KeyDefault::Rule(ONE_OF_TWO),
        expected: "a range \"A:B:N\" of angles from the horizontal in degrees",
    },
    Key {
        name: "stability.alpha_rad",
        meaning: "angle axis `alpha`, from the VERTICAL",
        values: "range `\"A:B:N\"`, rad, in (0, pi/2)",
        default: KeyDefault::Rule(ONE_OF_TWO),
        expected: "a range \"A:B:N\" of angles from the vertical in radians",
    },
    Key {
        name: "stability.steps",
        meaning: "steps a run must survive to count as stable",
        values: "integer, 1..=10000",
        default: KeyDefault::Value("24"),
        expected: "an integer number of steps in 1..=10000",
    },
    Key {
        name: "stability.criterion",
        meaning: "what each cell of the grid computes",
        values: CHOICE,
        default: KeyDefault::Value("\"both\""),
        expected: CHOICE,
    },
    Key {
        name: "viability",
        meaning: "default grid of `hopsim viability`: normalised apex heights by angles of attack",
        values: "table",
        default: KeyDefault::Rule("optional (else the axes are flags)"),
        expected: "a table [viability] with s and alpha_deg",
    },
    Key {
        name: "viability.s",
        meaning: "state axis: normalised apex height `s = y / e` at the start apex's energy `e`",
        values: "range `\"A:B:N\"`, in (0, 1)",
        default: KeyDefault::Rule("required, unless `heights_m` and `speeds_m_s` give the two-dimensional kernel"),
        expected: "a range \"A:B:N\" of normalised apex heights in (0, 1)",
    },
    Key {
        name: "viability.alpha_deg",
        meaning: "action axis: angle of attack from the VERTICAL, chosen anew at each apex (negative: foot behind the hip)",
        values: "range `\"A:B:N\"`, degrees, in [-90, 90]",
        default: KeyDefault::Required,
        expected: "a range \"A:B:N\" of angles from the vertical in degrees, in [-90, 90]",
    },
    Key {
        name: "viability.failure_set",
        meaning: "the failure rules",
        values: CHOICE,
        default: KeyDefault::Value("\"hopsim\""),
        expected: CHOICE,
    },
    Key {
        name: "viability.heights_m",
        meaning: "state axis of the two-dimensional kernel (for legs that lose and gain energy): apex height",
        values: "range `\"A:B:N\"`, m, > 0; with `speeds_m_s`",
        default: KeyDefault::Rule("none: the kernel at the start energy (`s`)"),
        expected: "a range \"A:B:N\" of apex heights in metres, > 0",
    },
    Key {
        name: "viability.speeds_m_s",
        meaning: "state axis of the two-dimensional kernel: forward apex speed",
        values: "range `\"A:B:N\"`, m/s, >= 0; with `heights_m`",
        default: KeyDefault::Rule("none: the kernel at the start energy (`s`)"),
        expected: "a range \"A:B:N\" of apex speeds in metres per second, >= 0",
    },
    Key {
        name: "viability.sweep",
        meaning: "a sweep of the two-dimensional kernel over a numeric scenario key (the damping study: `\"leg.damping_s=0.001,0.005,0.01:0.19:19\"`)",
        values: "`\"KEY=LIST\"`, LIST of numbers and ranges `A:B:N` separated by commas",
        default: KeyDefault::Rule("none: one kernel"),
        expected: "a sweep \"KEY=LIST\", e.g. \"leg.damping_s=0.01,0.1\"",
    },
    Key {
        name: "terrain",
        meaning: "uneven ground of `hopsim run`: exactly one of `profile` and `random`",
        values: "table",
        default: KeyDefault::Rule("optional (else flat ground)"),
        expected: "a table [terrain] with profile or random",
    },
    Key {
        name: "terrain.profile",
        meaning: "ground height change at each successive touchdown relative to the previous stance (the first: to the ground under the start), positive up; flat after the last",
        values: "array of m, finite",
        default: KeyDefault::Rule(ONE_OF_TWO),
        expected: "an array of finite ground height changes in metres",
    },
    Key {
        name: "terrain.random",
        meaning: "independent normal ground height changes at every touchdown (SplitMix64 and Box-Muller)",
        values: "inline table `{ std_m, seed }`",
        default: KeyDefault::Rule(ONE_OF_TWO),
        expected: "a table { std_m = ..., seed = ... }",
    },
    Key {
        name: "terrain.random.std_m",
        meaning: "standard deviation of the changes",
        values: "m, >= 0",
        default: KeyDefault::Required,
        expected: "a finite standard deviation in metres, >= 0",
    },
    Key {
        name: "terrain.random.seed",
        meaning: "seed of the generator (the same seed, the same ground)",
        values: "integer, >= 0",
        default: KeyDefault::Required,
        expected: "a non-negative integer seed",
    },
];

/// The `values` and `expected` of a key whose value is a named choice: written from the
/// choice's own names (see [`choice_texts`]).
const CHOICE: &str = "";

/// The texts of a key whose value is one of a [`Choice`]'s names.
struct ChoiceTexts {
    values: String,
    expected: String,
}

impl ChoiceTexts {
    fn of<T: Choice>() -> ChoiceTexts {
        let quoted: Vec<String> = T::NAMES.iter().map(|n| format!("\"{n}\"")).collect();
        let ticked: Vec<String> = quoted.iter().map(|q| format!("`{q}`")).collect();
        ChoiceTexts {
            values: list_or(&ticked.iter().map(String::as_str).collect::<Vec<_>>()),
            expected: format!("one of {}", quoted.join(", ")),
        }
    }
}

/// The texts of the keys whose values are choices, from the choices' definitions.
fn choice_texts(name: &str) -> Option<&'static ChoiceTexts> {
    static DYNAMICS: LazyLock<ChoiceTexts> = LazyLock::new(ChoiceTexts::of::<Dynamics>);
    static INTEGRATOR: LazyLock<ChoiceTexts> = LazyLock::new(ChoiceTexts::of::<Backend>);
    static CRITERION: LazyLock<ChoiceTexts> = LazyLock::new(ChoiceTexts::of::<Criterion>);
    static FAILURE_SET: LazyLock<ChoiceTexts> = LazyLock::new(ChoiceTexts::of::<FailureSet>);
    static POLICY: LazyLock<ChoiceTexts> = LazyLock::new(ChoiceTexts::of::<PolicyKind>);
    static LAW: LazyLock<ChoiceTexts> = LazyLock::new(ChoiceTexts::of::<LawKind>);
    static MODEL: LazyLock<ChoiceTexts> =
        LazyLock::new(ChoiceTexts::of::<hopsim_core::bipedal::ModelKind>);
    match name {
        "simulation.model" => Some(&MODEL),
        "leg.policy" => Some(&POLICY),
        "leg.law" => Some(&LAW),
        "simulation.dynamics" => Some(&DYNAMICS),
        "simulation.integrator" => Some(&INTEGRATOR),
        "stability.criterion" => Some(&CRITERION),
        "viability.failure_set" => Some(&FAILURE_SET),
        _ => None,
    }
}

impl Key {
    /// Its unit and admissible values (for a choice, its names).
    pub fn values(&self) -> &'static str {
        choice_texts(self.name).map_or(self.values, |t| t.values.as_str())
    }

    /// What it must hold, as error messages say it (for a choice, its names).
    pub fn expected(&self) -> &'static str {
        choice_texts(self.name).map_or(self.expected, |t| t.expected.as_str())
    }
}

/// The entry of the dotted `name`, if it is a key of scenario files.
pub fn key(name: &str) -> Option<&'static Key> {
    KEYS.iter().find(|k| k.name == name)
}

/// The "expected ..." phrase of the dotted `name` (`"a valid value"` for a name that is not
/// in [`KEYS`]).
pub fn expected(name: &str) -> &'static str {
    key(name).map_or("a valid value", Key::expected)
}

/// The keys directly inside the table `parent` (`""` for the top level), in file order.
pub fn children(parent: &str) -> impl Iterator<Item = &'static Key> + '_ {
    KEYS.iter().filter(move |k| k.parent() == parent)
}

/// `KEYS` as the Markdown table of the README's "Scenario format" section: one row per table
/// and key, with its meaning, unit and values, and default.
pub fn markdown_table() -> String {
    let mut out = String::from("| key | meaning | unit and values | default |\n");
    out.push_str("| --- | --- | --- | --- |\n");
    for k in KEYS {
        let name = if k.is_table() {
            format!("`[{}]`", k.name)
        } else {
            format!("`{}`", k.name)
        };
        let _ = writeln!(
            out,
            "| {name} | {} | {} | {} |",
            k.meaning,
            k.values(),
            k.default.describe()
        );
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The keys whose values are a choice are written from the choice's names.
    #[test]
    fn choice_keys_list_the_choices() {
        let k = key("simulation.dynamics").unwrap();
        assert_eq!(
            k.expected(),
            "one of \"numerical\", \"approximate\", \"geyer\", \"asymptotic\""
        );
        assert_eq!(
            k.values(),
            "`\"numerical\"`, `\"approximate\"`, `\"geyer\"` or `\"asymptotic\"`"
        );
        assert_eq!(
            expected("simulation.integrator"),
            "one of \"native\", \"ode_solvers\", \"rkn12\""
        );
        assert_eq!(
            key("stability.criterion").unwrap().values(),
            "`\"steps\"`, `\"fixed-points\"`, `\"both\"`, `\"basin\"`, `\"min-speed\"`, `\"full-state\"` or `\"step-down\"`"
        );
    }

    #[test]
    fn names_are_unique_and_tables_come_first() {
        for (i, k) in KEYS.iter().enumerate() {
            assert!(
                KEYS[..i].iter().all(|o| o.name != k.name),
                "{} twice",
                k.name
            );
            let parent = k.parent();
            if !parent.is_empty() {
                let p = KEYS.iter().position(|o| o.name == parent);
                assert!(
                    p.is_some_and(|p| p < i),
                    "{}: table {parent} not listed before it",
                    k.name
                );
            }
            assert!(!k.meaning.is_empty() && !k.values().is_empty() && !k.expected().is_empty());
            assert!(
                !k.meaning.contains('|') && !k.values().contains('|'),
                "{}: a '|' would break the Markdown table",
                k.name
            );
        }
    }

    #[test]
    fn lookups() {
        assert_eq!(
            expected("body.mass_kg"),
            "a positive finite number of kilograms"
        );
        assert_eq!(expected("body.nothing"), "a valid value");
        assert_eq!(key("leg.K").unwrap().leaf(), "K");
        assert_eq!(key("leg.K").unwrap().parent(), "leg");
        assert_eq!(key("name").unwrap().parent(), "");
        assert!(key("stability").unwrap().is_table());
        assert!(!key("stability.steps").unwrap().is_table());
        let top: Vec<&str> = children("").map(|k| k.name).collect();
        assert_eq!(
            top,
            [
                "name",
                "description",
                "body",
                "leg",
                "start",
                "simulation",
                "output",
                "stability",
                "viability",
                "terrain"
            ]
        );
        let out: Vec<&str> = children("output").map(|k| k.leaf()).collect();
        assert_eq!(out, ["sample_rate_hz", "plots", "trajectory"]);
    }

    #[test]
    fn range_texts_match_the_limits() {
        use super::super::{MAX_SAMPLE_RATE_HZ, MAX_STABILITY_STEPS, MAX_STEPS, MAX_TOLERANCE};
        let has = |name: &str, text: &str| {
            let k = key(name).unwrap();
            assert!(
                k.values().contains(text),
                "{name}: {:?} lacks {text}",
                k.values()
            );
            assert!(
                k.expected().contains(text),
                "{name}: {:?} lacks {text}",
                k.expected()
            );
        };
        has("simulation.steps", &format!("1..={MAX_STEPS}"));
        has("stability.steps", &format!("1..={MAX_STABILITY_STEPS}"));
        assert_eq!(MAX_TOLERANCE, 1e-2);
        has("simulation.rtol", "1e-2");
        has("simulation.atol", "1e-2");
        assert_eq!(MAX_SAMPLE_RATE_HZ, 1e6);
        has("output.sample_rate_hz", "1e6");
    }

    #[test]
    fn markdown_rows() {
        let t = markdown_table();
        assert_eq!(t.lines().count(), KEYS.len() + 2);
        assert!(t.contains("| `[body]` | the runner's body | table | required |\n"));
        assert!(t.contains(
            "| `body.gravity_m_s2` | gravitational acceleration `g` | m/s^2, > 0 | `9.81` |\n"
        ));
    }
}
