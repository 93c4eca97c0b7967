//! The fixed points of the apex map as `fixed-points` prints them (a table, or JSON) and as
//! `return-map` reports them in its summary.

use hopsim::apex::basin::Basin;
use hopsim::apex::full_state::FullStateSearch;
use hopsim::apex::FixedPointSearch;
use hopsim::model::alpha0_deg_from_vertical;
use hopsim::scenario::Scenario;
use hopsim::setting::MapSetting;
use hopsim::stance::Dynamics;
use serde::Serialize;

/// How close to 1 `|slope|` must be for a fixed point to count as near a bifurcation.
pub const NEAR_BIFURCATION: f64 = 0.1;

impl FixedPointReport {
    /// The stability as `fixed-points` and `return-map` print it: `stable`, or `unstable` with
    /// the side of the boundary (`saddle-node side` for a slope above +1, `flip side` below
    /// -1), `near a saddle-node` / `near a flip` within [`NEAR_BIFURCATION`] of it.
    pub fn label(&self) -> &'static str {
        match (self.stable, self.slope >= 0.0, self.near_bifurcation) {
            (true, _, _) => "stable",
            (false, true, false) => "unstable, saddle-node side",
            (false, true, true) => "unstable, near a saddle-node",
            (false, false, false) => "unstable, flip side",
            (false, false, true) => "unstable, near a flip",
        }
    }
}

/// One fixed point, in SI and dimensionless units.
#[derive(Debug, Clone, Serialize)]
pub struct FixedPointReport {
    pub apex_height_m: f64,
    /// Dimensionless (units of `l0`).
    pub apex_height: f64,
    /// Forward speed at the fixed point's apex (on the energy level).
    pub apex_speed_m_s: f64,
    pub slope: f64,
    pub slope_error: f64,
    pub stable: bool,
    /// Which side of the stability boundary an unstable point lies on (the slope above +1:
    /// saddle-node side; below -1: flip side), whether or not a bifurcation is near.
    pub loss_of_stability: Option<&'static str>,
    /// Whether the slope is within [`NEAR_BIFURCATION`] of +-1: only then is the point close
    /// to the bifurcation `loss_of_stability` names.
    pub near_bifurcation: bool,
    pub residual: f64,
    /// The lower end of the basin of attraction, in m (stable fixed points of `fixed-points`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub basin_low_m: Option<f64>,
    /// The upper end of the basin of attraction, in m.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub basin_high_m: Option<f64>,
}

/// A fixed point of the full-state map (`--full-state`).
#[derive(Debug, Clone, Serialize)]
pub struct FullStateReport {
    /// Apex height of the fixed point, m.
    pub apex_height_m: f64,
    /// Forward speed at its apex, m/s.
    pub apex_speed_m_s: f64,
    /// `[re, im]`, largest modulus first.
    pub eigenvalues: [[f64; 2]; 2],
    /// Error estimate of the Jacobian's entries.
    pub jacobian_error: f64,
    /// Index of the eigenvalue within its tolerance of 1 (`null` when none is).
    pub neutral_eigenvalue: Option<usize>,
    /// Every eigenvalue but the neutral one has modulus below 1.
    pub stable: bool,
    /// `|N(a) - a|` (max norm, dimensionless).
    pub residual: f64,
}

impl FullStateReport {
    /// The fixed points of `r` in SI units.
    pub fn list(s: &Scenario, r: &FullStateSearch) -> Vec<FullStateReport> {
        r.fixed_points
            .iter()
            .map(|p| FullStateReport {
                apex_height_m: p.apex.height * s.body.leg_length_m,
                apex_speed_m_s: p.apex.speed * s.body.speed_scale(),
                eigenvalues: p.eigenvalues,
                jacobian_error: p.jacobian_error,
                neutral_eigenvalue: p.neutral,
                stable: p.stable,
                residual: p.residual,
            })
            .collect()
    }
}

/// What `hopsim fixed-points --json` prints.
#[derive(Debug, Clone, Serialize)]
pub struct FixedPointsReport {
    pub scenario: String,
    pub dynamics: &'static str,
    #[serde(rename = "K")]
    pub k: f64,
    pub k_kn_per_m: f64,
    pub stiffness_source: &'static str,
    pub alpha_rad: f64,
    pub alpha0_deg: f64,
    /// System energy `e` of the start apex (units of `m g l0`).
    pub energy: f64,
    pub energy_j: f64,
    /// The admissible apex heights `(l0 cos(alpha), e l0)`, in m (`null` when empty).
    pub admissible_range_m: Option<(f64, f64)>,
    pub evaluations: usize,
    pub fixed_points: Vec<FixedPointReport>,
    /// With `--full-state`: the fixed points of the full-state map.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub full_state_fixed_points: Option<Vec<FullStateReport>>,
    /// The leg force law, when it is not the linear spring.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub leg_law: Option<String>,
    /// What the reader must know of these fixed points (a leg that changes the energy).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub note: Option<&'static str>,
}

/// The dynamics named with the leg when the leg is not the linear spring: `numerical dynamics
/// of the segmented (knee at rest 170 deg) leg`; else `numerical dynamics`.
pub fn with_leg(dynamics: &str, leg_law: Option<&str>) -> String {
    match leg_law {
        Some(law) => format!("{dynamics} dynamics of the {law} leg"),
        None => format!("{dynamics} dynamics"),
    }
}

impl FixedPointsReport {
    pub fn new(s: &Scenario, d: Dynamics, m: &MapSetting, r: &FixedPointSearch) -> Self {
        let l0 = s.body.leg_length_m;
        let v = s.body.speed_scale();
        FixedPointsReport {
            scenario: s.name.clone(),
            dynamics: d.name(),
            k: m.k,
            k_kn_per_m: s.body.physical_stiffness(m.k) / 1000.0,
            stiffness_source: m.stiffness_source,
            alpha_rad: m.alpha,
            alpha0_deg: alpha0_deg_from_vertical(m.alpha),
            energy: m.energy,
            energy_j: m.energy * s.body.energy_scale(),
            admissible_range_m: r.range.map(|(a, b)| (a * l0, b * l0)),
            evaluations: r.evaluations,
            fixed_points: r
                .fixed_points
                .iter()
                .map(|p| FixedPointReport {
                    apex_height_m: p.apex_height * l0,
                    apex_height: p.apex_height,
                    apex_speed_m_s: (2.0 * (m.energy - p.apex_height)).max(0.0).sqrt() * v,
                    slope: p.slope,
                    slope_error: p.slope_error,
                    stable: p.stable,
                    loss_of_stability: p.loss_of_stability(),
                    near_bifurcation: (p.slope.abs() - 1.0).abs() <= NEAR_BIFURCATION,
                    residual: p.residual,
                    basin_low_m: None,
                    basin_high_m: None,
                })
                .collect(),
            full_state_fixed_points: None,
            leg_law: s.law.describe_for(&s.body),
            note: None,
        }
    }

    /// The report with the basins of attraction (one per fixed point, `None` for unstable
    /// ones) of a runner with leg length `l0` m.
    pub fn with_basins(mut self, basins: &[Option<Basin>], l0: f64) -> Self {
        for (p, b) in self.fixed_points.iter_mut().zip(basins) {
            p.basin_low_m = b.map(|b| b.low.height * l0);
            p.basin_high_m = b.map(|b| b.high.height * l0);
        }
        self
    }

    /// The table printed without `--json`.
    pub fn table(&self) -> String {
        let mut t = format!(
            "{}: {}, K = {:.4} (k = {:.3} kN/m, {}), alpha = {:.4} rad from vertical ({:.2} deg from horizontal), energy e = {:.6} ({:.1} J)\n",
            self.scenario,
            with_leg(self.dynamics, self.leg_law.as_deref()),
            self.k,
            self.k_kn_per_m,
            self.stiffness_source,
            self.alpha_rad,
            self.alpha0_deg,
            self.energy,
            self.energy_j
        );
        match self.admissible_range_m {
            Some((a, b)) => t.push_str(&format!(
                "admissible apex heights {a:.5} to {b:.5} m; {} evaluations of P_e\n",
                self.evaluations
            )),
            None => {
                t.push_str("no admissible apex height (the energy is below the touchdown height)\n")
            }
        }
        if let Some(note) = self.note {
            // The full-state map alone: P_e at one energy is not this leg's map.
            t.push_str(&format!("note: {note}\n"));
            t.push_str(&self.full_state_table());
            return t;
        }
        if self.fixed_points.is_empty() {
            t.push_str("no fixed points found\n");
            t.push_str(&self.full_state_table());
            return t;
        }
        t.push_str(
            " apex height (m)  apex height  apex speed (m/s)      slope  slope error  stability\n",
        );
        for p in &self.fixed_points {
            t.push_str(&format!(
                "{:>16.6}  {:>11.6}  {:>16.5}  {:>9.5}  {:>11.1e}  {}\n",
                p.apex_height_m,
                p.apex_height,
                p.apex_speed_m_s,
                p.slope,
                p.slope_error,
                p.label()
            ));
        }
        t.push_str(&self.full_state_table());
        t
    }

    /// The full-state fixed points as a table (empty without `--full-state`).
    fn full_state_table(&self) -> String {
        let Some(fps) = &self.full_state_fixed_points else {
            return String::new();
        };
        if fps.is_empty() {
            return "full-state map: no fixed points found\n".to_string();
        }
        let mut t = String::from(
            "full-state map:\n apex height (m)  apex speed (m/s)  eigenvalues                            stability\n",
        );
        for p in fps {
            let ev: Vec<String> = p
                .eigenvalues
                .iter()
                .enumerate()
                .map(|(i, [re, im])| {
                    let mark = if p.neutral_eigenvalue == Some(i) {
                        " (neutral)"
                    } else {
                        ""
                    };
                    if *im == 0.0 {
                        format!("{re:.5}{mark}")
                    } else {
                        format!("{re:.5}{im:+.5}i{mark}")
                    }
                })
                .collect();
            t.push_str(&format!(
                "{:>16.6}  {:>16.5}  {:<37}  {}\n",
                p.apex_height_m,
                p.apex_speed_m_s,
                ev.join(", "),
                if p.stable { "stable" } else { "unstable" }
            ));
        }
        t
    }
}
