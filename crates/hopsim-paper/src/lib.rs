//! Reproduction of the paper's figures 2-6 (as plain data series), its Tables 4-5 for the
//! athletes of section 5, and a Markdown report comparing every published number with ours;
//! plus the asymptotic stance's error orders (`figure_asymptotic`).

#![warn(missing_docs)]
// `!(x > 0.0)` is used on purpose: it rejects NaN along with non-positive values.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

mod approximations;
mod asymptotic;
mod athletes;
mod checks;
mod figures;
mod report;
mod stiffness;

pub use approximations::{
    figure3_data, figure4_data, ErrorPoint, Figure3, Figure3Setting, Figure4, FIG4_K_MAX,
    FIG4_K_MIN, FIG4_POINTS, FIG4_SAMPLES, FIGURE3_COLUMNS, FIGURE4_COLUMNS,
};
pub use asymptotic::{
    figure_asymptotic_data, AsymptoticErrorPoint, FigureAsymptotic, FIGURE_ASYMPTOTIC_COLUMNS,
    FIG_ASYMPTOTIC_ALPHA_PER_EPS, FIG_ASYMPTOTIC_TOLERANCE, FIG_ASYMPTOTIC_VX, FIG_ASYMPTOTIC_VY,
};
pub use athletes::{
    athlete_model, athlete_tables, Athlete, AthleteFile, AthleteResult, AthleteTables, Errors,
    Group, GroupResult, GroupStats, ModelResult, ModelValues, VideoValues,
};
pub use checks::{checks, Check};
pub use figures::{linear_fit, log_log_slope, Figure, Marker, Panel, Scale, Series};
pub use report::report_markdown;
pub use stiffness::{
    figure2_data, figure56_alphas, figure56_data, Figure2, Figure2Row, Figure56, KStarCurve,
    KStarPoint, StiffnessErrors, StiffnessPoint, FIG2_ALPHA_VALUES, FIG2_POINTS, FIG2_VX_VALUES,
    FIGURE2_COLUMNS, FIGURE5_COLUMNS, FIGURE6_COLUMNS,
};

use hopsim_core::bvp::{self, BvpError};
use hopsim_core::model::{Touchdown, STANDARD_GRAVITY};
use hopsim_core::stance::NumericalStance;
use serde::Serialize;
use std::path::{Path, PathBuf};

/// Gravity used for the athletes' conversions, in m/s^2 (the paper's value).
pub const G: f64 = STANDARD_GRAVITY;

/// A difference above this relative size is flagged in the report.
pub const FLAG_THRESHOLD: f64 = 0.01;

/// Where the paper's athlete data lives, relative to the crate root.
pub const DEFAULT_ATHLETES_PATH: &str = "scenarios/athletes.toml";

/// Section 4's example (McMahon & Cheng's runner): touchdown `V_X`.
pub const EXAMPLE_VX: f64 = hopsim_core::reference::MCMAHON_CHENG.vx;
/// Section 4's example: touchdown `V_Y`.
pub const EXAMPLE_VY: f64 = hopsim_core::reference::MCMAHON_CHENG.vy;
/// Section 4's example: touchdown alpha, rad from the vertical.
pub const EXAMPLE_ALPHA: f64 = hopsim_core::reference::MCMAHON_CHENG.alpha;
/// Section 4's example: the published `K*`.
pub const EXAMPLE_K_STAR: f64 = hopsim_core::reference::MCMAHON_CHENG_K_STAR;
/// Section 4's example: the published `T*`.
pub const EXAMPLE_T_STAR: f64 = hopsim_core::reference::MCMAHON_CHENG_T_STAR;

/// Touchdown `V_X` of figures 3-6.
pub const FIG_VX: f64 = 1.0;
/// Touchdown `V_Y` of figures 3-6.
pub const FIG_VY: f64 = 0.1;
/// Touchdown alpha of figures 3-4, rad from the vertical.
pub const FIG34_ALPHA: f64 = 0.1;

/// Everything that can go wrong.
#[derive(Debug, thiserror::Error)]
pub enum PaperError {
    /// The athletes file is invalid.
    #[error("{path}: {message}")]
    Athletes {
        /// The file.
        path: PathBuf,
        /// What is wrong, naming the key.
        message: String,
    },
    /// A boundary-value problem has no solution.
    #[error("{context}: {source}")]
    Bvp {
        /// What was being solved.
        context: String,
        /// Why it failed.
        #[source]
        source: BvpError,
    },
    /// A file or folder could not be read or created.
    #[error("{path}: {source}")]
    Io {
        /// The file or folder.
        path: PathBuf,
        /// The system's error.
        #[source]
        source: std::io::Error,
    },
    /// A CSV could not be formatted.
    #[error("writing {name}: {message}")]
    Csv {
        /// The CSV's file name.
        name: String,
        /// What went wrong.
        message: String,
    },
    /// An output file could not be written.
    #[error(transparent)]
    Export(hopsim_io::export::ExportError),
}

/// Turns a failed boundary-value problem into a [`PaperError::Bvp`] naming what was solved.
fn bvp_error(context: impl Into<String>) -> impl FnOnce(BvpError) -> PaperError {
    let context = context.into();
    move |source| PaperError::Bvp { context, source }
}

/// All the paper's reproduced data.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PaperData {
    /// Figure 2's `K*` sweeps.
    pub figure2: Figure2,
    /// Figure 3's stance against its approximations.
    pub figure3: Figure3,
    /// Figure 4's errors of the approximations.
    pub figure4: Figure4,
    /// Figures 5-6's `K*` against `K~`, `K~*` and the asymptotic stance's.
    pub figure56: Figure56,
    /// The asymptotic stance's lift-off errors against `eps`.
    pub figure_asymptotic: FigureAsymptotic,
    /// Section 4's example recomputed: `(K*, T*)`.
    pub example: (f64, f64),
    /// Tables 4-5 recomputed.
    pub tables: AthleteTables,
    /// Every published number against its recomputations.
    pub checks: Vec<Check>,
}

impl PaperData {
    /// Figures 2-6 and the asymptotic stance's figure as plain series.
    pub fn figures(&self) -> Vec<Figure> {
        vec![
            self.figure2.figure(),
            self.figure3.figure(),
            self.figure4.figure(),
            self.figure56.figure5(),
            self.figure56.figure6(),
            self.figure_asymptotic.figure(),
        ]
    }

    /// Ids of the athletes whose published `K*` is flagged.
    pub fn flagged_k_star_ids(&self) -> Vec<String> {
        self.checks
            .iter()
            .filter(|c| c.table == "Table 4" && c.quantity == "K*" && c.flagged)
            .filter(|c| self.tables.rows.iter().any(|r| r.athlete.id == c.item))
            .map(|c| c.item.clone())
            .collect()
    }
}

/// Computes every figure and table (sweeps in parallel).
pub fn compute(athletes: &AthleteFile) -> Result<PaperData, PaperError> {
    let stance = NumericalStance::default();
    let ex = bvp::solve(
        &Touchdown::new(EXAMPLE_VX, EXAMPLE_VY, EXAMPLE_ALPHA),
        &stance,
    )
    .map_err(bvp_error("section 4's example"))?;
    let figure2 = figure2_data(&stance);
    let figure3 = figure3_data(&stance)?;
    let figure4 = figure4_data(&stance);
    let figure56 = figure56_data(&stance);
    let figure_asymptotic = figure_asymptotic_data(&stance);
    let tables = athlete_tables(&stance, athletes)?;
    let checks = checks(&ex, &tables);
    Ok(PaperData {
        figure2,
        figure3,
        figure4,
        figure56,
        figure_asymptotic,
        example: (ex.k_star, ex.t_star),
        tables,
        checks,
    })
}

/// Writes `bytes` to `path` through a temporary file.
fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), PaperError> {
    hopsim_io::export::write_atomic(path, bytes).map_err(PaperError::Export)
}

/// What [`generate`] produced.
#[derive(Debug, Clone)]
pub struct PaperOutputs {
    /// Everything computed.
    pub data: PaperData,
    /// `REPORT.md`'s text.
    pub report: String,
    /// Files written, in order.
    pub files: Vec<PathBuf>,
}

/// The file beside `figure3.csv` with what figure 3 marks ([`Figure3Setting`]).
pub const FIGURE3_SETTING: &str = "figure3.json";

/// Computes everything and writes `figure2.csv` ... `figure6.csv`, `figure_asymptotic.csv`,
/// `table4.csv`, `table5.csv`, `figure3.json` and `REPORT.md` into `out_dir` (created if
/// needed).
pub fn generate(out_dir: &Path, athletes_path: &Path) -> Result<PaperOutputs, PaperError> {
    generate_for(out_dir, &AthleteFile::load(athletes_path)?, athletes_path)
}

/// [`generate`] for athletes already read from `athletes_path` (named in the report).
pub fn generate_for(
    out_dir: &Path,
    athletes: &AthleteFile,
    athletes_path: &Path,
) -> Result<PaperOutputs, PaperError> {
    let data = compute(athletes)?;
    std::fs::create_dir_all(out_dir).map_err(|source| PaperError::Io {
        path: out_dir.to_path_buf(),
        source,
    })?;
    let report = report_markdown(&data, athletes_path);
    let tables = [
        ("figure2.csv", data.figure2.csv()),
        ("figure3.csv", data.figure3.csv()),
        ("figure4.csv", data.figure4.csv()),
        ("figure5.csv", data.figure56.csv5()),
        ("figure6.csv", data.figure56.csv6()),
        ("figure_asymptotic.csv", data.figure_asymptotic.csv()),
        ("table4.csv", athletes::table4_csv(&data.tables)),
        ("table5.csv", athletes::table5_csv(&data.tables)),
        (
            FIGURE3_SETTING,
            hopsim_io::export::json_bytes(&data.figure3.setting()),
        ),
    ];
    let mut files = Vec::new();
    for (name, bytes) in tables {
        let bytes = bytes.map_err(|e| PaperError::Csv {
            name: name.into(),
            message: e.to_string(),
        })?;
        let path = out_dir.join(name);
        write_atomic(&path, &bytes)?;
        files.push(path);
    }
    let path = out_dir.join("REPORT.md");
    write_atomic(&path, report.as_bytes())?;
    files.push(path);
    Ok(PaperOutputs {
        data,
        report,
        files,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::OnceLock;

    pub(super) fn athletes_path() -> PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../..")
            .join(DEFAULT_ATHLETES_PATH)
    }

    /// Generated once into a temporary directory and shared by the tests.
    pub(super) fn outputs() -> &'static (tempfile::TempDir, PaperOutputs) {
        static OUT: OnceLock<(tempfile::TempDir, PaperOutputs)> = OnceLock::new();
        OUT.get_or_init(|| {
            let dir = tempfile::tempdir().unwrap();
            let out = generate(dir.path(), &athletes_path()).unwrap();
            (dir, out)
        })
    }

    #[test]
    fn every_file_is_written_with_its_header() {
        let (dir, out) = outputs();
        let expect = [
            ("figure2.csv", "vy_froude,sweep,vx_froude,alpha_rad_from_vertical,k_star,t_star"),
            ("figure3.csv", "t_dimensionless,theta_numerical_rad_from_vertical,theta_tilde_18_rad_from_vertical,l_numerical,l_tilde_20_at_k_star,l_tilde_20_at_k_tilde"),
            ("figure4.csv", "k,eps,t_max_dimensionless,max_err_theta_rad,max_err_l,eps_squared"),
            ("figure5.csv", "alpha_rad_from_vertical,k_star,k_tilde_22,k_tilde_star_24,k_star_asymptotic"),
            ("figure6.csv", "alpha_rad_from_vertical,rel_err_k_tilde_22,rel_err_k_tilde_star_24,rel_err_k_star_asymptotic"),
            ("figure_asymptotic.csv", "k,eps,alpha_rad_from_vertical,t_c_numerical,theta_lo_numerical_rad_from_vertical,err_t_c_second_order,err_theta_lo_second_order_rad,err_t_c_first_order,err_theta_lo_first_order_rad"),
            ("table4.csv", "id,group,source,vx_froude,vy_froude,alpha_rad_from_vertical,k_star,t_star,t_c_s,t_a_s,t_s_s,l_s_m"),
            ("table5.csv", "id,group,source,err_t_c,err_t_a,err_t_s,err_l_s"),
        ];
        // The CSVs, figure3.json and REPORT.md.
        assert_eq!(out.files.len(), expect.len() + 2);
        let setting: Figure3Setting =
            serde_json::from_slice(&std::fs::read(dir.path().join(FIGURE3_SETTING)).unwrap())
                .unwrap();
        assert_eq!(setting, out.data.figure3.setting());
        for (name, header) in expect {
            let text = std::fs::read_to_string(dir.path().join(name)).unwrap();
            assert_eq!(text.lines().next(), Some(header), "{name}");
            assert!(text.lines().count() > 10, "{name}");
        }
        let t4 = std::fs::read_to_string(dir.path().join("table4.csv")).unwrap();
        assert!(t4.contains("1EO,sprint,published,2.79,0.25,0.3,81.579,0.214,"));
        assert!(t4.contains("2AJ,sprint,model_a_table3_inputs,"));
        assert!(t4.contains("mean,long_distance,published,"));
        let t5 = std::fs::read_to_string(dir.path().join("table5.csv")).unwrap();
        assert!(t5.contains("8RM,long_distance,published,0.25,0.0063,0.0861,0.0045"));
        let rep = std::fs::read_to_string(dir.path().join("REPORT.md")).unwrap();
        assert_eq!(rep, out.report);
        // No temporary files are left behind.
        let names: Vec<String> = std::fs::read_dir(dir.path())
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        assert!(names.iter().all(|n| !n.starts_with('.')), "{names:?}");
    }
}
