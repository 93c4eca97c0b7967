//! Property tests of the input parsers: any scenario text, and any command line of any command,
//! either parses or is refused with a message (exit status 2) — never a panic, a hang or
//! unbounded memory. The scenario parser runs in-process for thousands of texts (random ones and
//! shipped scenarios with values, lines and bytes replaced); the command lines run the binary,
//! a few dozen of them, with scenarios that never lead to a long computation.

mod common;
use common::{hopsim, repo};
use hopsim::scenario::Scenario;
use proptest::prelude::*;
use proptest::test_runner::{Config, TestRunner};
use std::path::Path;
use std::time::{Duration, Instant};

/// Values that have broken parsers before, for the mutations.
const HOSTILE: &[&str] = &[
    "0",
    "-0",
    "-1",
    "1e308",
    "-1e308",
    "1e-308",
    "5e-324",
    "1.7976931348623157e308",
    "inf",
    "-inf",
    "nan",
    "+nan",
    "99999999999999999999999",
    "-9223372036854775808",
    "1e6",
    "100000",
    "\"\"",
    "\"x\"",
    "\"symmetric\"",
    "\"1:1.0000000000000002:3\"",
    "\"-5:5:3\"",
    "\"5:50\"",
    "\"5:50:0\"",
    "\"5:50:100000\"",
    "\"a:b:c\"",
    "\"..\"",
    "\"/\"",
    "\"a/b\"",
    "\"\\u0000\"",
    "true",
    "false",
    "[]",
    "[1, 2]",
    "{}",
    "{ a = 1 }",
    "1979-05-27",
    "0x10",
    "1_000",
    "'''x'''",
];

/// The shipped scenarios' texts.
fn shipped() -> Vec<String> {
    [
        "seyfarth2002",
        "sprinter",
        "long_distance",
        "mcmahon_cheng",
        "vibly_slip",
    ]
    .iter()
    .map(|n| std::fs::read_to_string(repo(&format!("scenarios/{n}.toml"))).unwrap())
    .collect()
}

/// Parses `text`; an error must name the file and say something; any answer must come fast.
fn check_parse(text: &str) -> Result<(), TestCaseError> {
    let start = Instant::now();
    let r = Scenario::from_str(text, Path::new("prop.toml"));
    prop_assert!(
        start.elapsed() < Duration::from_secs(2),
        "slow parse: {:?}",
        start.elapsed()
    );
    if let Err(e) = r {
        let m = e.to_string();
        prop_assert!(m.starts_with("prop.toml: ") && m.len() > 12, "{m}");
        // Messages stay short: no 309-digit numbers, no whole long lines.
        prop_assert!(m.len() < 4000, "{} chars: {}", m.len(), &m[..200]);
    }
    Ok(())
}

/// A shipped scenario with some of its values replaced by hostile ones, some lines dropped or
/// duplicated and a few bytes flipped.
fn mutated() -> impl Strategy<Value = String> {
    let texts = shipped();
    (
        0..texts.len(),
        prop::collection::vec((any::<prop::sample::Index>(), 0..HOSTILE.len()), 0..4),
        prop::collection::vec((any::<prop::sample::Index>(), 0..3u8), 0..3),
        prop::collection::vec((any::<prop::sample::Index>(), any::<u8>()), 0..2),
    )
        .prop_map(move |(t, values, lines, bytes)| {
            let mut lines_v: Vec<String> = texts[t].lines().map(str::to_string).collect();
            for (i, h) in values {
                let candidates: Vec<usize> = (0..lines_v.len())
                    .filter(|&j| lines_v[j].contains(" = "))
                    .collect();
                if let Some(&j) = candidates.get(i.index(candidates.len().max(1))) {
                    let key = lines_v[j].split(" = ").next().unwrap().to_string();
                    lines_v[j] = format!("{key} = {}", HOSTILE[h]);
                }
            }
            for (i, op) in lines {
                if lines_v.is_empty() {
                    break;
                }
                let j = i.index(lines_v.len());
                match op {
                    0 => {
                        lines_v.remove(j);
                    }
                    1 => {
                        let l = lines_v[j].clone();
                        lines_v.insert(j, l);
                    }
                    _ => {
                        let k = lines_v.len() - 1 - j;
                        lines_v.swap(j, k);
                    }
                }
            }
            let mut bytes_v = lines_v.join("\n").into_bytes();
            for (i, b) in bytes {
                if !bytes_v.is_empty() {
                    let j = i.index(bytes_v.len());
                    bytes_v[j] = b;
                }
            }
            String::from_utf8_lossy(&bytes_v).into_owned()
        })
}

#[test]
fn any_scenario_text_parses_or_is_refused_with_a_message() {
    let mut runner = TestRunner::new(Config {
        cases: 3000,
        failure_persistence: None,
        ..Config::default()
    });
    runner.run(&mutated(), |text| check_parse(&text)).unwrap();
    // Arbitrary text, TOML-ish and not.
    let mut runner = TestRunner::new(Config {
        cases: 2000,
        failure_persistence: None,
        ..Config::default()
    });
    let toml_ish = prop::collection::vec(
        prop_oneof![
            Just("[body]\n".to_string()),
            Just("[leg]\n".to_string()),
            Just("[start]\n".to_string()),
            Just("[stability]\n".to_string()),
            Just("[[x]]\n".to_string()),
            "[a-z_.]{1,12} = [-+0-9a-z.e\"\\[\\]{}:]{0,12}\n",
            ".{0,40}",
        ],
        0..30,
    )
    .prop_map(|v| v.concat());
    runner.run(&toml_ish, |text| check_parse(&text)).unwrap();
}

#[test]
fn a_huge_line_gives_a_short_message() {
    let text = format!("[body]\nmass_kg = {}x\n", "9".repeat(5_000_000));
    let e = Scenario::from_str(&text, Path::new("big.toml"))
        .unwrap_err()
        .to_string();
    assert!(e.len() < 1000, "{} chars", e.len());
}

/// Command lines: a command, some of its flags with hostile values, and a scenario that is
/// refused before any computation (missing, a device, a directory, a bad file), or for
/// `solve` random numbers.
fn command_line(bad: String) -> impl Strategy<Value = Vec<String>> {
    let commands: &[(&str, &[&str])] = &[
        (
            "run",
            &[
                "--out",
                "--dynamics",
                "--json",
                "--no-plots",
                "--no-trajectory",
            ],
        ),
        ("fixed-points", &["--dynamics", "--json", "--full-state"]),
        (
            "return-map",
            &[
                "--dynamics",
                "--out",
                "--points",
                "--cobweb-steps",
                "--json",
            ],
        ),
        (
            "stability",
            &[
                "--dynamics",
                "--k-kn",
                "--K",
                "--alpha0-deg",
                "--alpha",
                "--steps",
                "--criterion",
                "--speed-range",
                "--max-work",
                "--quiet",
                "--progress",
            ],
        ),
        (
            "validity",
            &[
                "--dynamics",
                "--k-kn",
                "--K",
                "--alpha0-deg",
                "--alpha",
                "--quiet",
            ],
        ),
        (
            "basin",
            &[
                "--heights",
                "--speeds",
                "--steps",
                "--dynamics",
                "--max-work",
            ],
        ),
        (
            "viability",
            &["--states", "--alpha-deg", "--failure-set", "--json"],
        ),
        ("continuation", &["--param", "--from", "--to", "--dynamics"]),
        (
            "solve",
            &["--vx", "--vy", "--alpha", "--dynamics", "--json"],
        ),
        ("paper", &["--athletes"]),
    ];
    let values: Vec<String> = HOSTILE
        .iter()
        .map(|v| v.trim_matches('"').to_string())
        .chain(
            [
                "all",
                "geyer",
                "numerical",
                "both",
                "steps",
                "apex-speed",
                "-",
                "--",
                "--json",
            ]
            .map(String::from),
        )
        .collect();
    (
        0..commands.len(),
        prop::collection::vec(
            (
                any::<prop::sample::Index>(),
                any::<prop::sample::Index>(),
                any::<bool>(),
            ),
            0..5,
        ),
        0..4usize,
    )
        .prop_map(move |(c, flags, where_bad)| {
            let (name, known) = commands[c];
            let mut args = vec![name.to_string()];
            for (f, v, with_value) in flags {
                let flag = known[f.index(known.len())];
                if flag == "--athletes" {
                    args.push(format!("--athletes={bad}"));
                    continue;
                }
                if with_value {
                    args.push(format!("{flag}={}", values[v.index(values.len())]));
                } else {
                    args.push(flag.to_string());
                    args.push(values[v.index(values.len())].clone());
                }
            }
            if !matches!(name, "solve" | "paper") {
                let scenario = ["no-such-file.toml", "/dev/zero", ".", bad.as_str()][where_bad];
                args.insert(1, scenario.to_string());
            }
            args
        })
}

#[test]
fn any_command_line_parses_or_is_refused_with_a_message() {
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("bad.toml");
    std::fs::write(&bad, "[body]\nmass_kg = -1\n").unwrap();
    let mut runner = TestRunner::new(Config {
        cases: 40,
        failure_persistence: None,
        ..Config::default()
    });
    runner
        .run(&command_line(bad.to_str().unwrap().to_string()), |args| {
            let out = hopsim()
                .current_dir(dir.path())
                .args(&args)
                .timeout(Duration::from_secs(30))
                .output()
                .unwrap();
            let stderr = String::from_utf8_lossy(&out.stderr);
            prop_assert!(!stderr.contains("panicked"), "{args:?}: {stderr}");
            let code = out.status.code();
            // Only solve (and --help / --version) can succeed with these inputs.
            prop_assert!(
                code == Some(2) || (code == Some(0) && (args[0] == "solve" || stderr.is_empty())),
                "{args:?}: exit {code:?}: {stderr}"
            );
            if code == Some(2) {
                prop_assert!(stderr.contains("error"), "{args:?}: {stderr}");
                prop_assert!(stderr.len() < 20_000, "{args:?}: {} chars", stderr.len());
            }
            Ok(())
        })
        .unwrap();
}
