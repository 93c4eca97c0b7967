//! The axes of a stability grid (`stability`, `validity`) from the axis flags and the
//! scenario's `[stability]` table, and how the commands' summaries report them.

use super::error::{bad, CommandError};
use anyhow::anyhow;
use hopsim::scenario::{
    parse_range, AngleAxis, NamedRangeError, Scenario, StabilityGrid, StiffnessAxis,
};
use serde::Serialize;

/// The axes of a stability grid as given (`--k-kn`, `--alpha0-deg`, `--K`, `--alpha`): a
/// stiffness axis in kN/m or dimensionless, an angle axis from the horizontal in degrees or
/// from the vertical in radians.
#[derive(Debug, Clone, Default)]
pub struct GridAxes {
    /// Stiffness axis A:B:N in kN/m (N values from A to B inclusive).
    pub k_kn: Option<String>,
    /// Angle axis A:B:N, alpha0 in degrees from the HORIZONTAL.
    pub alpha0_deg: Option<String>,
    /// Dimensionless stiffness axis A:B:N, K = k l0 / (m g).
    pub big_k: Option<String>,
    /// Angle axis A:B:N, alpha in radians from the VERTICAL.
    pub alpha: Option<String>,
}

impl GridAxes {
    /// The flags, borrowed.
    pub fn flags(&self) -> AxisFlags<'_> {
        AxisFlags {
            k_kn: self.k_kn.as_deref(),
            big_k: self.big_k.as_deref(),
            alpha0_deg: self.alpha0_deg.as_deref(),
            alpha: self.alpha.as_deref(),
        }
    }
}

/// The axis flags of a grid command (`--k-kn`, `--K`, `--alpha0-deg`, `--alpha`).
#[derive(Debug, Clone, Copy)]
pub struct AxisFlags<'a> {
    pub k_kn: Option<&'a str>,
    pub big_k: Option<&'a str>,
    pub alpha0_deg: Option<&'a str>,
    pub alpha: Option<&'a str>,
}

/// A grid's two axes, each with the flag or key it came from (for error messages).
#[derive(Debug, Clone)]
pub struct ResolvedAxes {
    pub stiffness: StiffnessAxis,
    pub k_name: String,
    pub angle: AngleAxis,
    pub a_name: String,
}

/// The scenario keys of a grid's axes: (`k_kn_per_m` or `K`, `alpha0_deg` or `alpha_rad`).
pub fn axis_keys(stiffness: &StiffnessAxis, angle: &AngleAxis) -> (&'static str, &'static str) {
    (
        match stiffness {
            StiffnessAxis::KknPerM(_) => "k_kn_per_m",
            StiffnessAxis::K(_) => "K",
        },
        match angle {
            AngleAxis::Alpha0Deg(_) => "alpha0_deg",
            AngleAxis::AlphaRad(_) => "alpha_rad",
        },
    )
}

/// The axes from the command line and the scenario's `[stability]` table; every error names
/// the flag or key concerned.
pub fn resolve_axes(f: AxisFlags, s: &Scenario) -> Result<ResolvedAxes, CommandError> {
    let file = s.source.display();
    let table = s.stability.as_ref();
    let (stiffness, k_name) = match (f.k_kn, f.big_k, table) {
        (Some(t), _, _) => (
            StiffnessAxis::KknPerM(parse_range("--k-kn", t).map_err(bad_range)?),
            "--k-kn".to_string(),
        ),
        (None, Some(t), _) => (
            StiffnessAxis::K(parse_range("--K", t).map_err(bad_range)?),
            "--K".to_string(),
        ),
        (None, None, Some(g)) => (
            g.stiffness,
            format!("stability.{}", axis_keys(&g.stiffness, &g.angle).0),
        ),
        (None, None, None) => {
            return Err(CommandError::input(anyhow!(
                "no stiffness axis: give --k-kn A:B:N (kN/m) or --K A:B:N, or set stability.k_kn_per_m or stability.K in {file}"
            )))
        }
    };
    stiffness.validate().map_err(|e| bad(&k_name, e))?;
    // A stiffness in kN/m whose dimensionless value K = k l0 / (m g) overflows.
    if let Some(k) = stiffness
        .dimensionless_values(&s.body)
        .into_iter()
        .find(|k| !k.is_finite())
    {
        return Err(bad(
            &k_name,
            format!(
                "the dimensionless stiffness K = k l0 / (m g) of this axis is not a finite number ({k}) for the body of {file}: expected smaller stiffnesses"
            ),
        ));
    }
    let (angle, a_name) = match (f.alpha0_deg, f.alpha, table) {
        (Some(t), _, _) => (
            AngleAxis::Alpha0Deg(parse_range("--alpha0-deg", t).map_err(bad_range)?),
            "--alpha0-deg".to_string(),
        ),
        (None, Some(t), _) => (
            AngleAxis::AlphaRad(parse_range("--alpha", t).map_err(bad_range)?),
            "--alpha".to_string(),
        ),
        (None, None, Some(g)) => (
            g.angle,
            format!("stability.{}", axis_keys(&g.stiffness, &g.angle).1),
        ),
        (None, None, None) => {
            return Err(CommandError::input(anyhow!(
                "no angle axis: give --alpha0-deg A:B:N (deg from horizontal) or --alpha A:B:N (rad from vertical), or set stability.alpha0_deg or stability.alpha_rad in {file}"
            )))
        }
    };
    angle.validate().map_err(|e| bad(&a_name, e))?;
    Ok(ResolvedAxes {
        stiffness,
        k_name,
        angle,
        a_name,
    })
}

/// A range flag that does not parse (the error names the flag).
pub fn bad_range(e: NamedRangeError) -> CommandError {
    CommandError::input(anyhow!("{e}"))
}

/// The axes of a stability grid as the summaries of `stability` and `validity` report them.
#[derive(Serialize)]
pub struct GridAxesSummary {
    pub stiffness_axis: &'static str,
    pub stiffness: String,
    pub angle_axis: &'static str,
    pub angle: String,
    pub k_values: usize,
    pub angle_values: usize,
    pub cells: usize,
}

impl GridAxesSummary {
    /// The axes of `g`.
    pub fn of(g: &StabilityGrid) -> GridAxesSummary {
        let (stiffness_axis, angle_axis) = axis_keys(&g.stiffness, &g.angle);
        GridAxesSummary {
            stiffness_axis,
            stiffness: g.stiffness.range().to_string(),
            angle_axis,
            angle: g.angle.range().to_string(),
            k_values: g.stiffness.range().count,
            angle_values: g.angle.range().count,
            cells: g.cells(),
        }
    }
}
