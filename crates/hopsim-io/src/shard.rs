//! Shards of a sweep: the I-th of N contiguous, deterministic slices of a cell list
//! ([`Shard`], `--shard I/N` or `--shard slurm`), the manifest each shard writes beside its
//! part files ([`Manifest`], `*.part-I-of-N.json`), and the checks that a set of manifests
//! agree and cover every cell exactly once before they are merged ([`plan_merge`]).
//!
//! Cells `0..cells` are cut so that shard `i` (1-based) of `n` holds cells
//! `floor(cells (i-1) / n) .. floor(cells i / n)`: the slices are contiguous, in order, differ
//! in size by at most one cell, and do not depend on anything but `cells`, `i` and `n`.
//!
//! ```
//! use hopsim_io::shard::Shard;
//! let s: Shard = "2/3".parse().unwrap();
//! assert_eq!(s.cells(10), 3..6);
//! assert_eq!(s.suffix(), "part-2-of-3");
//! let all: Vec<_> = (1..=3).map(|i| Shard::new(i, 3).unwrap().cells(10)).collect();
//! assert_eq!(all, [0..3, 3..6, 6..10]);
//! ```

use serde::{Deserialize, Serialize};
use std::fmt;
use std::ops::Range;
use std::path::{Path, PathBuf};
use std::str::FromStr;

/// The version of the manifest format.
pub const MANIFEST_FORMAT: &str = "hopsim-shard-1";

/// One of `count` contiguous slices of a cell list; `index` from 1 (a manifest's shard is
/// checked as it is read: `1 <= index <= count`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(try_from = "RawShard")]
pub struct Shard {
    /// Which slice, from 1.
    pub index: usize,
    /// How many slices.
    pub count: usize,
}

/// A shard as a manifest holds it, before its check.
#[derive(Deserialize)]
struct RawShard {
    index: usize,
    count: usize,
}

impl TryFrom<RawShard> for Shard {
    type Error = ShardError;

    fn try_from(r: RawShard) -> Result<Shard, ShardError> {
        if r.index >= 1 && r.index <= r.count {
            Ok(Shard {
                index: r.index,
                count: r.count,
            })
        } else {
            Err(ShardError::Manifest {
                index: r.index,
                count: r.count,
            })
        }
    }
}

/// Why a shard cannot be made or read.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum ShardError {
    /// Not `I/N` with `1 <= I <= N`, nor `slurm`.
    #[error("--shard: expected I/N with integers 1 <= I <= N (e.g. 2/8), or slurm, got {:?}", crate::export::cut_text(.0))]
    Syntax(String),
    /// A Slurm variable is missing or not what it should be.
    #[error("--shard slurm: {0}")]
    Slurm(String),
    /// A manifest's shard whose index is not from 1 to its count.
    #[error("shard: expected an index from 1 to the count, got {index} of {count}")]
    Manifest {
        /// The index.
        index: usize,
        /// The count.
        count: usize,
    },
}

impl Shard {
    /// Shard `index` of `count`, if `1 <= index <= count`.
    pub fn new(index: usize, count: usize) -> Result<Shard, ShardError> {
        if index >= 1 && index <= count {
            Ok(Shard { index, count })
        } else {
            Err(ShardError::Syntax(format!("{index}/{count}")))
        }
    }

    /// The whole cell list as one shard.
    pub fn whole() -> Shard {
        Shard { index: 1, count: 1 }
    }

    /// The cells of this shard among `cells`.
    pub fn cells(&self, cells: usize) -> Range<usize> {
        let at = |i: usize| (cells as u128 * i as u128 / self.count as u128) as usize;
        at(self.index - 1)..at(self.index)
    }

    /// `part-I-of-N`, the suffix of the shard's file names.
    pub fn suffix(&self) -> String {
        format!("part-{}-of-{}", self.index, self.count)
    }

    /// The shard of a Slurm array task, from the variables `get` returns (the process
    /// environment in [`Shard::from_slurm`]): `SLURM_ARRAY_TASK_ID` with either
    /// `SLURM_ARRAY_TASK_MIN` and `SLURM_ARRAY_TASK_MAX` (shard `ID - MIN + 1` of
    /// `MAX - MIN + 1`) or `SLURM_ARRAY_TASK_COUNT` alone (shard `ID` of `COUNT`, task ids
    /// from 1). An array with a step (`--array=1-9:2`) is refused.
    pub fn from_slurm_vars(get: impl Fn(&str) -> Option<String>) -> Result<Shard, ShardError> {
        let num = |name: &str| -> Result<Option<usize>, ShardError> {
            match get(name) {
                None => Ok(None),
                Some(v) => v.trim().parse::<usize>().map(Some).map_err(|_| {
                    ShardError::Slurm(format!(
                        "{name} must be a non-negative integer, got {:?}",
                        crate::export::cut_text(&v)
                    ))
                }),
            }
        };
        let id = num("SLURM_ARRAY_TASK_ID")?.ok_or_else(|| {
            ShardError::Slurm(
                "SLURM_ARRAY_TASK_ID is not set: run it as a task of a job array \
                 (sbatch --array=1-N), or give --shard I/N"
                    .into(),
            )
        })?;
        let count = num("SLURM_ARRAY_TASK_COUNT")?;
        let (index, n) = match (num("SLURM_ARRAY_TASK_MIN")?, num("SLURM_ARRAY_TASK_MAX")?) {
            (Some(min), Some(max)) => {
                if max < min || id < min || id > max {
                    return Err(ShardError::Slurm(format!(
                        "SLURM_ARRAY_TASK_ID={id} is not within SLURM_ARRAY_TASK_MIN={min} .. SLURM_ARRAY_TASK_MAX={max}"
                    )));
                }
                let n = max - min + 1;
                if let Some(c) = count.filter(|&c| c != n) {
                    return Err(ShardError::Slurm(format!(
                        "SLURM_ARRAY_TASK_COUNT={c} but MIN={min} .. MAX={max} spans {n} tasks: \
                         an array with a step or gaps cannot be cut into shards; use --array={min}-{max}"
                    )));
                }
                (id - min + 1, n)
            }
            (None, None) => match count {
                Some(c) => (id, c),
                None => {
                    return Err(ShardError::Slurm(
                        "neither SLURM_ARRAY_TASK_COUNT nor SLURM_ARRAY_TASK_MIN/MAX is set".into(),
                    ))
                }
            },
            _ => {
                return Err(ShardError::Slurm(
                    "SLURM_ARRAY_TASK_MIN and SLURM_ARRAY_TASK_MAX must be set together".into(),
                ))
            }
        };
        Shard::new(index, n).map_err(|_| {
            ShardError::Slurm(format!(
                "task {index} of {n} (SLURM_ARRAY_TASK_ID={id}) is not a shard 1..={n}"
            ))
        })
    }

    /// The shard of this Slurm array task, from the process environment.
    pub fn from_slurm() -> Result<Shard, ShardError> {
        Shard::from_slurm_vars(|name| std::env::var(name).ok())
    }

    /// `I/N`, or `slurm` (from the environment).
    pub fn parse_arg(text: &str) -> Result<Shard, ShardError> {
        if text.trim() == "slurm" {
            Shard::from_slurm()
        } else {
            text.parse()
        }
    }
}

impl FromStr for Shard {
    type Err = ShardError;

    /// `I/N`, e.g. `2/8`.
    fn from_str(text: &str) -> Result<Shard, ShardError> {
        let bad = || ShardError::Syntax(text.to_string());
        let (i, n) = text.split_once('/').ok_or_else(bad)?;
        let i: usize = i.trim().parse().map_err(|_| bad())?;
        let n: usize = n.trim().parse().map_err(|_| bad())?;
        Shard::new(i, n).map_err(|_| bad())
    }
}

impl fmt::Display for Shard {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

/// What a shard wrote: the description of the whole run (which must be the same in every
/// shard of it) and the shard's own slice and part files.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Manifest {
    /// [`MANIFEST_FORMAT`].
    pub format: String,
    /// The hopsim version that wrote it.
    pub hopsim_version: String,
    /// The command (`sweep`, `stability`).
    pub command: String,
    /// The scenario's name.
    pub scenario: String,
    /// The scenario's content hash (see [`crate::scenario::Overlay::content_hash`]).
    pub scenario_hash: String,
    /// The criterion.
    pub criterion: String,
    /// The stance dynamics, one output per dynamics.
    pub dynamics: Vec<String>,
    /// The grid: its axes, as the command describes them.
    pub grid: serde_json::Value,
    /// Number of cells of the whole grid.
    pub cells: usize,
    /// The output format (`csv`, `parquet`).
    pub output_format: String,
    /// Everything else the merge needs to write what an unsharded run writes (the
    /// command's settings); must agree between shards.
    pub settings: serde_json::Value,
    /// The files of the unsharded run (names in the output folder), one per part file.
    pub outputs: Vec<String>,
    /// This shard.
    pub shard: Shard,
    /// Its cells, `[first, end)`.
    pub cell_range: [usize; 2],
    /// Its part files, in the order of `outputs`.
    pub parts: Vec<String>,
}

impl Manifest {
    /// The manifest's file name for a run whose outputs start with `prefix` (`sweep`,
    /// `stability`): `PREFIX.part-I-of-N.json`.
    pub fn file_name(prefix: &str, shard: &Shard) -> String {
        format!("{prefix}.{}.json", shard.suffix())
    }

    /// The part file of `output` (e.g. `sweep_numerical.csv`) for `shard`:
    /// `sweep_numerical.part-I-of-N.csv`.
    pub fn part_name(output: &str, shard: &Shard) -> String {
        match output.rsplit_once('.') {
            Some((stem, ext)) => format!("{stem}.{}.{ext}", shard.suffix()),
            None => format!("{output}.{}", shard.suffix()),
        }
    }

    /// The fields that must agree between the shards of one run, with their names.
    fn identity(&self) -> Vec<(&'static str, serde_json::Value)> {
        use serde_json::json;
        vec![
            ("format", json!(self.format)),
            ("command", json!(self.command)),
            ("scenario", json!(self.scenario)),
            ("scenario_hash", json!(self.scenario_hash)),
            ("hopsim_version", json!(self.hopsim_version)),
            ("criterion", json!(self.criterion)),
            ("dynamics", json!(self.dynamics)),
            ("grid", self.grid.clone()),
            ("cells", json!(self.cells)),
            ("output_format", json!(self.output_format)),
            ("settings", self.settings.clone()),
            ("outputs", json!(self.outputs)),
        ]
    }
}

/// Why a set of shards cannot be merged.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum MergeError {
    /// No manifest in the folder.
    #[error("{}: no shard manifests (*.part-I-of-N.json) to merge", dir.display())]
    NoManifests {
        /// The folder.
        dir: PathBuf,
    },
    /// A manifest that cannot be read.
    #[error("{}: not a shard manifest: {message}", file.display())]
    BadManifest {
        /// The manifest.
        file: PathBuf,
        /// Why.
        message: String,
    },
    /// A part of another run: a field differs from the first manifest's.
    #[error("{}: foreign part: its {field} ({theirs}) differs from that of {} ({ours}); it belongs to another {}", file.display(), first.display(), what(field))]
    Foreign {
        /// The manifest that differs.
        file: PathBuf,
        /// The manifest it is compared with.
        first: PathBuf,
        /// The field.
        field: &'static str,
        /// Its value there.
        theirs: String,
        /// Its value in `first`.
        ours: String,
    },
    /// Cells in no part.
    #[error("{}: cells {}..{} of {cells} are in no part: missing {}", dir.display(), missing.start, missing.end, parts_named(expected))]
    Missing {
        /// The folder.
        dir: PathBuf,
        /// The first uncovered cells.
        missing: Range<usize>,
        /// All cells.
        cells: usize,
        /// The manifests that would cover them (by the shard counts present).
        expected: Vec<String>,
    },
    /// Cells in two parts.
    #[error("{}: duplicated part: cells {}..{} are in both {} and {}", dir.display(), cells.start, cells.end, a.display(), b.display())]
    Duplicated {
        /// The folder.
        dir: PathBuf,
        /// The cells in both.
        cells: Range<usize>,
        /// One manifest.
        a: PathBuf,
        /// The other.
        b: PathBuf,
    },
    /// A manifest whose slice is not the one its shard has.
    #[error("{}: cell range {}..{} is not that of shard {} of {} cells ({}..{})", file.display(), got.start, got.end, shard, cells, want.start, want.end)]
    WrongRange {
        /// The manifest.
        file: PathBuf,
        /// Its range.
        got: Range<usize>,
        /// The shard's.
        want: Range<usize>,
        /// The shard.
        shard: Shard,
        /// All cells.
        cells: usize,
    },
}

fn what(field: &str) -> &'static str {
    match field {
        "scenario" | "scenario_hash" => "scenario (or other --set overrides)",
        "grid" | "cells" => "grid",
        _ => "run",
    }
}

fn parts_named(names: &[String]) -> String {
    if names.is_empty() {
        "a part".to_string()
    } else {
        names.join(", ")
    }
}

/// The manifests of one run, checked, in cell order.
#[derive(Debug, Clone, PartialEq)]
pub struct MergePlan {
    /// The manifests with their files, by increasing first cell.
    pub parts: Vec<(PathBuf, Manifest)>,
}

impl MergePlan {
    /// The description of the run (the first manifest).
    pub fn run(&self) -> &Manifest {
        &self.parts[0].1
    }
}

/// The manifests of one run, with their files.
pub type Parts = Vec<(PathBuf, Manifest)>;

/// Reads every `*.part-I-of-N.json` manifest in `dir`, grouped by run prefix (`sweep`,
/// `stability`), in name order.
pub fn read_manifests(dir: &Path) -> Result<Vec<(String, Parts)>, MergeError> {
    let entries = std::fs::read_dir(dir).map_err(|e| MergeError::BadManifest {
        file: dir.to_path_buf(),
        message: format!("cannot read the folder: {e}"),
    })?;
    let mut files: Vec<PathBuf> = entries
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            p.file_name()
                .and_then(|n| n.to_str())
                .is_some_and(|n| manifest_prefix(n).is_some())
        })
        .collect();
    files.sort();
    let mut groups: Vec<(String, Vec<(PathBuf, Manifest)>)> = Vec::new();
    for f in files {
        let name = f.file_name().and_then(|n| n.to_str()).unwrap_or_default();
        let prefix = manifest_prefix(name).unwrap_or_default().to_string();
        let text = std::fs::read_to_string(&f).map_err(|e| MergeError::BadManifest {
            file: f.clone(),
            message: e.to_string(),
        })?;
        let m: Manifest = serde_json::from_str(&text).map_err(|e| MergeError::BadManifest {
            file: f.clone(),
            message: e.to_string(),
        })?;
        if m.format != MANIFEST_FORMAT {
            return Err(MergeError::BadManifest {
                file: f,
                message: format!("format {:?}, expected {MANIFEST_FORMAT:?}", m.format),
            });
        }
        match groups.iter_mut().find(|(p, _)| *p == prefix) {
            Some((_, g)) => g.push((f, m)),
            None => groups.push((prefix, vec![(f, m)])),
        }
    }
    if groups.is_empty() {
        return Err(MergeError::NoManifests {
            dir: dir.to_path_buf(),
        });
    }
    Ok(groups)
}

/// `PREFIX` of a manifest name `PREFIX.part-I-of-N.json`.
fn manifest_prefix(name: &str) -> Option<&str> {
    let stem = name.strip_suffix(".json")?;
    let (prefix, part) = stem.rsplit_once(".part-")?;
    let (i, n) = part.split_once("-of-")?;
    (i.parse::<usize>().is_ok() && n.parse::<usize>().is_ok() && !prefix.is_empty())
        .then_some(prefix)
}

/// Checks that the manifests of one run agree (else the first that differs is a foreign
/// part) and that their cell ranges cover every cell exactly once (else the missing cells
/// or the duplicated parts are named); returns them in cell order.
pub fn plan_merge(dir: &Path, parts: Vec<(PathBuf, Manifest)>) -> Result<MergePlan, MergeError> {
    let Some((first_file, first)) = parts.first().cloned() else {
        return Err(MergeError::NoManifests {
            dir: dir.to_path_buf(),
        });
    };
    let ours = first.identity();
    for (file, m) in &parts[1..] {
        for ((field, a), (_, b)) in ours.iter().zip(m.identity()) {
            if *a != b {
                let short = |v: &serde_json::Value| {
                    let t = v.to_string();
                    if t.chars().count() > 80 {
                        format!("{}...", t.chars().take(80).collect::<String>())
                    } else {
                        t
                    }
                };
                return Err(MergeError::Foreign {
                    file: file.clone(),
                    first: first_file.clone(),
                    field,
                    theirs: short(&b),
                    ours: short(a),
                });
            }
        }
    }
    for (file, m) in &parts {
        let want = m.shard.cells(m.cells);
        let got = m.cell_range[0]..m.cell_range[1];
        if got != want || m.parts.len() != m.outputs.len() {
            return Err(MergeError::WrongRange {
                file: file.clone(),
                got,
                want,
                shard: m.shard,
                cells: m.cells,
            });
        }
    }
    let mut sorted = parts;
    sorted.sort_by_key(|(_, m)| (m.cell_range[0], m.cell_range[1]));
    let cells = first.cells;
    let counts: Vec<usize> = {
        let mut c: Vec<usize> = sorted.iter().map(|(_, m)| m.shard.count).collect();
        c.sort();
        c.dedup();
        c
    };
    // The parts that would cover `gap`, by the shard counts present.
    let expected = |gap: &Range<usize>| -> Vec<String> {
        let prefix = first_file
            .file_name()
            .and_then(|n| n.to_str())
            .and_then(manifest_prefix)
            .unwrap_or("run")
            .to_string();
        let mut names = Vec::new();
        for &n in &counts {
            for i in 1..=n {
                let s = Shard { index: i, count: n };
                let r = s.cells(cells);
                let present = sorted.iter().any(|(_, m)| m.shard == s);
                if !present && r.start < gap.end && gap.start < r.end {
                    names.push(format!(
                        "part {i} of {n} ({})",
                        Manifest::file_name(&prefix, &s)
                    ));
                }
            }
        }
        names
    };
    let mut next = 0usize;
    let mut last: Option<&PathBuf> = None;
    for (file, m) in &sorted {
        let [a, b] = m.cell_range;
        if a == b {
            // An empty shard (more shards than cells) covers nothing.
            continue;
        }
        if a > next {
            let gap = next..a;
            return Err(MergeError::Missing {
                dir: dir.to_path_buf(),
                expected: expected(&gap),
                missing: gap,
                cells,
            });
        }
        if a < next {
            return Err(MergeError::Duplicated {
                dir: dir.to_path_buf(),
                cells: a..next.min(b),
                a: last.cloned().unwrap_or_default(),
                b: file.clone(),
            });
        }
        next = b;
        last = Some(file);
    }
    if next < cells {
        let gap = next..cells;
        return Err(MergeError::Missing {
            dir: dir.to_path_buf(),
            expected: expected(&gap),
            missing: gap,
            cells,
        });
    }
    Ok(MergePlan { parts: sorted })
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::HashMap;

    #[test]
    fn shards_cut_the_cells_into_contiguous_slices() {
        for cells in [0usize, 1, 5, 10, 17, 1000] {
            for n in 1..=9 {
                let ranges: Vec<Range<usize>> = (1..=n)
                    .map(|i| Shard::new(i, n).unwrap().cells(cells))
                    .collect();
                assert_eq!(ranges[0].start, 0);
                assert_eq!(ranges[n - 1].end, cells);
                for w in ranges.windows(2) {
                    assert_eq!(w[0].end, w[1].start);
                }
                let sizes: Vec<usize> = ranges.iter().map(|r| r.len()).collect();
                let (lo, hi) = (sizes.iter().min().unwrap(), sizes.iter().max().unwrap());
                assert!(hi - lo <= 1, "{cells} cells in {n}: {sizes:?}");
            }
        }
    }

    #[test]
    fn shard_syntax() {
        assert_eq!(
            "3/7".parse::<Shard>().unwrap(),
            Shard { index: 3, count: 7 }
        );
        for bad in ["0/3", "4/3", "3", "a/b", "1/0", "-1/2", ""] {
            let e = bad.parse::<Shard>().unwrap_err();
            assert!(
                e.to_string().starts_with("--shard: expected I/N"),
                "{bad}: {e}"
            );
        }
        assert_eq!(
            Manifest::part_name("sweep_geyer.csv", &Shard { index: 2, count: 3 }),
            "sweep_geyer.part-2-of-3.csv"
        );
        assert_eq!(
            Manifest::file_name("sweep", &Shard { index: 2, count: 3 }),
            "sweep.part-2-of-3.json"
        );
        assert_eq!(
            manifest_prefix("stability.part-10-of-12.json"),
            Some("stability")
        );
        assert_eq!(manifest_prefix("stability_numerical.part-1-of-2.csv"), None);
        assert_eq!(manifest_prefix("x.part-a-of-2.json"), None);
    }

    fn vars(pairs: &[(&str, &str)]) -> impl Fn(&str) -> Option<String> {
        let m: HashMap<String, String> = pairs
            .iter()
            .map(|(k, v)| (k.to_string(), v.to_string()))
            .collect();
        move |k| m.get(k).cloned()
    }

    #[test]
    fn slurm_variables() {
        let s = |p: &[(&str, &str)]| Shard::from_slurm_vars(vars(p));
        let ok = |p: &[(&str, &str)]| s(p).unwrap();
        assert_eq!(
            ok(&[
                ("SLURM_ARRAY_TASK_ID", "3"),
                ("SLURM_ARRAY_TASK_COUNT", "4")
            ]),
            Shard { index: 3, count: 4 }
        );
        // 0-based arrays through MIN/MAX.
        assert_eq!(
            ok(&[
                ("SLURM_ARRAY_TASK_ID", "0"),
                ("SLURM_ARRAY_TASK_MIN", "0"),
                ("SLURM_ARRAY_TASK_MAX", "6"),
                ("SLURM_ARRAY_TASK_COUNT", "7"),
            ]),
            Shard { index: 1, count: 7 }
        );
        let err = |p: &[(&str, &str)]| s(p).unwrap_err().to_string();
        assert!(err(&[]).contains("SLURM_ARRAY_TASK_ID is not set"));
        assert!(err(&[("SLURM_ARRAY_TASK_ID", "x1")])
            .contains("must be a non-negative integer, got \"x1\""));
        assert!(err(&[("SLURM_ARRAY_TASK_ID", "1")]).contains("neither SLURM_ARRAY_TASK_COUNT"));
        assert!(err(&[
            ("SLURM_ARRAY_TASK_ID", "5"),
            ("SLURM_ARRAY_TASK_COUNT", "4")
        ])
        .contains("not a shard 1..=4"));
        assert!(err(&[
            ("SLURM_ARRAY_TASK_ID", "0"),
            ("SLURM_ARRAY_TASK_COUNT", "4")
        ])
        .contains("not a shard"));
        assert!(err(&[
            ("SLURM_ARRAY_TASK_ID", "3"),
            ("SLURM_ARRAY_TASK_MIN", "1"),
            ("SLURM_ARRAY_TASK_MAX", "9"),
            ("SLURM_ARRAY_TASK_COUNT", "5"),
        ])
        .contains("with a step"));
        assert!(
            err(&[("SLURM_ARRAY_TASK_ID", "3"), ("SLURM_ARRAY_TASK_MIN", "1")])
                .contains("together")
        );
        assert!(err(&[
            ("SLURM_ARRAY_TASK_ID", "12"),
            ("SLURM_ARRAY_TASK_MIN", "1"),
            ("SLURM_ARRAY_TASK_MAX", "9"),
        ])
        .contains("is not within"));
    }

    fn manifest(i: usize, n: usize, cells: usize) -> (PathBuf, Manifest) {
        let shard = Shard::new(i, n).unwrap();
        let r = shard.cells(cells);
        (
            PathBuf::from(Manifest::file_name("sweep", &shard)),
            Manifest {
                format: MANIFEST_FORMAT.into(),
                hopsim_version: "0".into(),
                command: "sweep".into(),
                scenario: "s".into(),
                scenario_hash: "h".into(),
                criterion: "steps".into(),
                dynamics: vec!["numerical".into()],
                grid: serde_json::json!({"axes": ["leg.K=1:2:2"]}),
                cells,
                output_format: "csv".into(),
                settings: serde_json::json!({}),
                outputs: vec!["sweep_numerical.csv".into()],
                shard,
                cell_range: [r.start, r.end],
                parts: vec![Manifest::part_name("sweep_numerical.csv", &shard)],
            },
        )
    }

    #[test]
    fn plans_check_agreement_and_coverage() {
        let dir = Path::new("d");
        let all = |n: usize| (1..=n).map(|i| manifest(i, n, 10)).collect::<Vec<_>>();
        for n in [1, 2, 3, 7, 12] {
            let p = plan_merge(dir, all(n).into_iter().rev().collect()).unwrap();
            assert_eq!(p.parts.len(), n);
            assert_eq!(p.parts[0].1.shard.index, 1);
        }
        let mut parts = all(3);
        parts.remove(1);
        let e = plan_merge(dir, parts).unwrap_err().to_string();
        assert_eq!(
            e,
            "d: cells 3..6 of 10 are in no part: missing part 2 of 3 (sweep.part-2-of-3.json)"
        );
        let mut parts = all(3);
        parts.push(manifest(1, 2, 10));
        let e = plan_merge(dir, parts).unwrap_err().to_string();
        assert!(e.starts_with("d: duplicated part: cells"), "{e}");
        let mut parts = all(3);
        parts[2].1.scenario_hash = "other".into();
        let e = plan_merge(dir, parts).unwrap_err().to_string();
        assert!(
            e.contains("foreign part: its scenario_hash (\"other\")"),
            "{e}"
        );
        let mut parts = all(3);
        parts[1].1.grid = serde_json::json!({"axes": ["leg.K=1:3:2"]});
        let e = plan_merge(dir, parts).unwrap_err().to_string();
        assert!(
            e.contains("foreign part: its grid") && e.contains("another grid"),
            "{e}"
        );
        let mut parts = all(3);
        parts[1].1.cell_range = [3, 7];
        assert!(matches!(
            plan_merge(dir, parts),
            Err(MergeError::WrongRange { .. })
        ));
    }
}
