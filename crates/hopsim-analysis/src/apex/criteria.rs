//! The registry of sweep criteria: for each, in one entry, its name and description, what it
//! builds on (the steps run, the fixed points of `P_e`), the measure of its own, its stable
//! rule in words, the label of its stable region, and the work a cell takes. The stability and
//! sweep commands, the redraws and the bindings read all of it from here
//! ([`Criterion::spec`]), and a sweep's values by column name ([`super::SweepResult::table`]).

/// The measure a criterion adds to what it builds on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Part {
    /// Nothing beyond the steps and fixed points.
    None,
    /// The basin of attraction ([`super::BasinMeasure`]).
    Basin,
    /// The stable speed band ([`super::MinSpeedMeasure`]).
    MinSpeed,
    /// The full-state fixed points ([`super::FullStateMeasure`]).
    FullState,
    /// The largest step down and up ([`super::StepDownMeasure`]).
    StepDown,
}

/// What the registry declares of a criterion.
#[derive(Debug, Clone, Copy)]
pub struct CriterionSpec {
    /// Whether the run of `steps` maps from the start apex is computed (columns `steps`,
    /// `survived`, `failure`).
    pub steps: bool,
    /// Whether the fixed points of `P_e` are computed (columns `fixed_points`, `slope`, ...).
    pub fixed_points: bool,
    /// The measure of its own, computed on top.
    pub part: Part,
    /// The stable rule in words, as summaries print it.
    pub rule: &'static str,
    /// The label of the stable region's outline on heat maps (`{steps}`: the steps run).
    pub region: &'static str,
    /// Evaluations of the apex map one cell takes beyond the steps run, about, as a function
    /// of the steps run.
    pub extra_work: fn(usize) -> f64,
}

macro_rules! criteria {
    ($(
        $(#[$doc:meta])* $variant:ident = $name:literal : $describe:literal {
            steps: $steps:literal, fixed_points: $fixed:literal, part: $part:ident,
            rule: $rule:expr, region: $region:literal,
            extra_work: $work:expr $(,)?
        }
    ),+ $(,)?) => {
        hopsim_core::choice! {
            /// What a sweep computes per cell.
            pub enum Criterion: "criterion" {
                $( $(#[$doc])* $variant = $name : $describe ),+
            }
        }

        impl Criterion {
            /// What the registry declares of this criterion.
            pub fn spec(self) -> &'static CriterionSpec {
                match self {
                    $( Criterion::$variant => {
                        const SPEC: CriterionSpec = CriterionSpec {
                            steps: $steps,
                            fixed_points: $fixed,
                            part: Part::$part,
                            rule: $rule,
                            region: $region,
                            extra_work: $work,
                        };
                        &SPEC
                    } ),+
                }
            }
        }
    };
}

/// The stable rule of the fixed-point measure.
const FIXED_POINT_RULE: &str = "stable fixed point: P_e has a fixed point with |slope| < 1";

// The registry: one entry per criterion.
criteria! {
    /// Steps survived from the start apex (the 24-step criterion).
    Steps = "steps": "steps survived from the start apex (Seyfarth et al. 2002)" {
        steps: true, fixed_points: false, part: None,
        rule: "survived: the run from the start apex completes all steps",
        region: "stable: survived {steps} steps",
        extra_work: |_| 0.0,
    },
    /// Fixed points of `P_e` and their stability.
    FixedPoints = "fixed-points": "fixed points of the apex map P_e and their stability" {
        steps: false, fixed_points: true, part: None,
        rule: FIXED_POINT_RULE, region: "stable: a stable fixed point",
        extra_work: |_| 100.0,
    },
    /// Both.
    Both = "both": "both; the stable region is the fixed-point rule" {
        steps: true, fixed_points: true, part: None,
        rule: FIXED_POINT_RULE, region: "stable: a stable fixed point",
        extra_work: |_| 100.0,
    },
    /// The basin of attraction of the stable fixed point nearest the start apex height.
    Basin = "basin": "basin of attraction of the stable fixed point of P_e; stable: the start apex in it" {
        steps: false, fixed_points: true, part: Basin,
        rule: super::BasinMeasure::RULE, region: "stable: start apex in the basin",
        extra_work: |_| 300.0,
    },
    /// The lowest and highest start apex speed with a stable fixed point (continuation).
    MinSpeed = "min-speed": "lowest and highest start apex speed (at the start apex height) with a stable fixed point, by continuation" {
        steps: false, fixed_points: false, part: MinSpeed,
        rule: "stable speed: P_e has a stable fixed point at some start apex speed of the range",
        region: "stable: a stable speed in range",
        extra_work: |_| 1000.0,
    },
    /// Fixed points of the full-state map (height, speed) and their eigenvalues.
    FullState = "full-state": "fixed points of the full-state apex map (height, speed) and the eigenvalues of its Jacobian" {
        steps: false, fixed_points: false, part: FullState,
        rule: "stable full-state fixed point: every eigenvalue but a neutral one has |lambda| < 1",
        region: "stable: full-state fixed point",
        extra_work: |_| 500.0,
    },
    /// The largest single step down and up, at the stable fixed point, that the runner survives.
    StepDown = "step-down": "largest single step down and up in the ground, at the stable fixed point of P_e, that the runner survives for the rest of the run" {
        steps: false, fixed_points: true, part: StepDown,
        rule: FIXED_POINT_RULE, region: "stable: a stable fixed point",
        // The fixed points, then per direction 16 sizes scanned and about 20 bisection steps,
        // each a run of `steps` maps.
        extra_work: |steps| 100.0 + 2.0 * 36.0 * steps as f64,
    },
}

// (A choice! enum cannot derive Default.) The one definition of the default criterion: what a
// scenario without `stability.criterion` and a command without `--criterion` compute, and what
// `--help` and the README name (tests check both).
#[allow(clippy::derivable_impls)]
impl Default for Criterion {
    fn default() -> Self {
        Criterion::Both
    }
}

impl Criterion {
    /// Whether the steps survived are computed.
    pub fn compute_steps(&self) -> bool {
        self.spec().steps
    }

    /// Whether the fixed points are computed.
    pub fn compute_fixed_points(&self) -> bool {
        self.spec().fixed_points
    }

    /// The measure of its own.
    pub fn part(&self) -> Part {
        self.spec().part
    }

    /// The stable rule in words.
    pub fn rule(&self) -> &'static str {
        self.spec().rule
    }

    /// The label of the stable region on heat maps, for a run of `steps` maps.
    pub fn region(&self, steps: usize) -> String {
        self.spec().region.replace("{steps}", &steps.to_string())
    }

    /// Evaluations of the apex map one cell takes over `steps` steps, about, and how that was
    /// counted (the terms of the sum).
    pub fn cell_work(&self, steps: usize) -> (f64, String) {
        let mut per_cell = 0.0;
        let mut parts = Vec::new();
        if self.compute_steps() {
            per_cell += steps as f64;
            parts.push(format!("{steps} steps"));
        }
        let extra = (self.spec().extra_work)(steps);
        if extra > 0.0 {
            per_cell += extra;
            parts.push(format!("about {extra} for {self}"));
        }
        (per_cell, parts.join(" + "))
    }

    /// The criterion that computes what the two flags ask for (`None` when neither).
    pub fn from_flags(steps: bool, fixed_points: bool) -> Option<Criterion> {
        Criterion::ALL.iter().copied().find(|c| {
            c.compute_steps() == steps
                && c.compute_fixed_points() == fixed_points
                && c.part() == Part::None
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_criterion_declares_its_rule_region_and_work() {
        for &c in Criterion::ALL {
            let s = c.spec();
            assert!(
                !s.rule.is_empty() && s.region.starts_with("stable: "),
                "{c}"
            );
            assert!(
                s.steps || s.fixed_points || s.part != Part::None,
                "{c} computes nothing"
            );
            let (work, how) = c.cell_work(24);
            assert!(work > 0.0 && !how.is_empty(), "{c}");
        }
        assert_eq!(Criterion::from_flags(true, true), Some(Criterion::Both));
        assert_eq!(Criterion::from_flags(true, false), Some(Criterion::Steps));
        assert_eq!(
            Criterion::from_flags(false, true),
            Some(Criterion::FixedPoints)
        );
        assert_eq!(Criterion::from_flags(false, false), None);
        assert_eq!(Criterion::Steps.region(24), "stable: survived 24 steps");
        assert_eq!(
            Criterion::Both.cell_work(24),
            (124.0, "24 steps + about 100 for both".into())
        );
        assert_eq!(Criterion::StepDown.cell_work(10).0, 100.0 + 720.0);
    }
}
