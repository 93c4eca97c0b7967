//! Tests of scenario reading: defaults, every key, the shipped files, ranges, grids and
//! every kind of error with its message.

use super::*;
use hopsim_core::model::alpha_from_horizontal_deg;

const FILE: &str = "scenarios/x.toml";

const BODY: &str = "[body]\nmass_kg = 80.0\nleg_length_m = 1.0\n";
const LEG: &str = "[leg]\nk_kn_per_m = 20.0\nalpha0_deg = 68.0\n";
const START: &str = "[start]\napex_height_m = 1.0\napex_speed_m_s = 5.0\n";

fn doc(body: &str, leg: &str, start: &str, extra: &str) -> String {
    format!("{body}\n{leg}\n{start}\n{extra}")
}

fn parse(text: &str) -> Result<Scenario, ScenarioError> {
    Scenario::from_str(text, Path::new(FILE))
}

/// The error message of `text`, checked to name the file and `key` and to contain every
/// one of `needles`.
fn assert_error(text: &str, key: &str, needles: &[&str]) -> String {
    let msg = match parse(text) {
        Ok(s) => panic!("expected an error about {key}, got {s:?}"),
        Err(e) => e.to_string(),
    };
    assert!(msg.starts_with(FILE), "no file in: {msg}");
    assert!(msg.contains(key), "no key {key} in: {msg}");
    for n in needles {
        assert!(msg.contains(n), "no '{n}' in: {msg}");
    }
    msg
}

fn scenario_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios")
}

fn load(name: &str) -> Scenario {
    Scenario::from_file(&scenario_dir().join(name)).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn minimal_file_gets_defaults() {
    let s = parse(&doc(BODY, LEG, START, "")).unwrap();
    assert_eq!(s.name, "x");
    assert_eq!(s.description, None);
    assert_eq!(s.source, Path::new(FILE));
    assert_eq!(s.body.gravity_m_s2, 9.81);
    assert_eq!(
        s.stiffness,
        Stiffness::Physical {
            k_n_per_m: 20_000.0
        }
    );
    assert_eq!(s.steps, 20);
    assert_eq!(s.dynamics, Dynamics::Numerical);
    assert_eq!(s.integrator, Backend::Rkn12);
    assert_eq!(s.tolerances, Tolerances::default());
    assert_eq!(s.max_stance_time, 10.0);
    assert_eq!(s.sample_rate_hz, 1000.0);
    assert!(s.plots);
    assert_eq!(s.stability, None);
}

#[test]
fn every_setting_is_read() {
    let extra = "[simulation]\nsteps = 7\ndynamics = \"geyer\"\nintegrator = \"ode_solvers\"\n\
                 rtol = 1e-8\natol = 1e-9\nmax_stance_time = 3\n\
                 [output]\nsample_rate_hz = 250\nplots = false\n";
    let text = format!(
        "name = \"n\"\ndescription = \"d\"\n{}",
        doc(BODY, LEG, START, extra)
    );
    let s = parse(&text).unwrap();
    assert_eq!(s.name, "n");
    assert_eq!(s.description.as_deref(), Some("d"));
    assert_eq!(s.steps, 7);
    assert_eq!(s.dynamics, Dynamics::Geyer);
    assert_eq!(s.integrator, Backend::OdeSolvers);
    assert_eq!(s.tolerances.rtol, 1e-8);
    assert_eq!(s.tolerances.atol, 1e-9);
    assert_eq!(s.max_stance_time, 3.0);
    assert_eq!(s.sample_rate_hz, 250.0);
    assert!(!s.plots);
}

#[test]
fn stiffness_and_angle_variants() {
    let leg = "[leg]\nK = 25.5\nalpha_rad = 0.4\n";
    let s = parse(&doc(BODY, leg, START, "")).unwrap();
    assert_eq!(s.stiffness, Stiffness::Dimensionless(25.5));
    assert_eq!(s.dimensionless_stiffness(), Some(25.5));
    assert_eq!(s.alpha_rad, 0.4);

    let leg = "[leg]\nstiffness = \"symmetric\"\nalpha_deg = 30\n";
    let s = parse(&doc(BODY, leg, START, "")).unwrap();
    assert_eq!(s.stiffness, Stiffness::Symmetric);
    assert_eq!(s.dimensionless_stiffness(), None);
    assert!((s.alpha_rad - 30f64.to_radians()).abs() < 1e-15);

    let s = parse(&doc(BODY, LEG, START, "")).unwrap();
    assert_eq!(s.alpha_rad, alpha_from_horizontal_deg(68.0));
    let k = s.dimensionless_stiffness().unwrap();
    assert!((k - 20_000.0 / (80.0 * 9.81)).abs() < 1e-12);
}

#[test]
fn froude_start_is_converted_with_the_body() {
    let body = "[body]\nmass_kg = 70\nleg_length_m = 0.9\ngravity_m_s2 = 9.8\n";
    let start = "[start]\ntouchdown_vx_froude = 1.6\ntouchdown_vy_froude = 0.245\n";
    let s = parse(&doc(body, LEG, start, "")).unwrap();
    let scale = (9.8f64 * 0.9).sqrt();
    let StartState::Touchdown { vx_m_s, vy_m_s } = s.start else {
        panic!("{:?}", s.start)
    };
    assert!((vx_m_s - 1.6 * scale).abs() < 1e-12);
    assert!((vy_m_s - 0.245 * scale).abs() < 1e-12);
    let td = s.touchdown();
    assert!((td.vx - 1.6).abs() < 1e-14);
    assert!((td.vy - 0.245).abs() < 1e-14);
    let apex = s.start_apex();
    assert!((apex.height - (s.alpha_rad.cos() + 0.5 * 0.245 * 0.245)).abs() < 1e-14);
    assert!((apex.speed - 1.6).abs() < 1e-14);
}

#[test]
fn every_shipped_scenario_parses() {
    let mut names: Vec<String> = std::fs::read_dir(scenario_dir())
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        // The athletes' data for `hopsim paper` lives beside the scenarios.
        .filter(|p| p.file_name().is_some_and(|n| n != "athletes.toml"))
        .map(|p| {
            let s = Scenario::from_file(&p).unwrap_or_else(|e| panic!("{e}"));
            assert_eq!(s.source, p);
            s.name
        })
        .collect();
    names.sort();
    assert_eq!(
        names,
        [
            "grounded_running",
            "guineafowl_daslip",
            "long_distance",
            "lossy_robot",
            "mcmahon_cheng",
            "retraction",
            "segmented_leg",
            "seyfarth2002",
            "sprinter",
            "vibly_slip",
            "walking",
        ]
    );
}

#[test]
fn vibly_slip_values() {
    // vibly's SLIP demo: its grid is s = linspace(0.1, 1, 181)[:-1] by alpha from -10 to 70
    // degrees in 161 values.
    let s = load("vibly_slip.toml");
    assert!((s.dimensionless_stiffness().unwrap() - 8200.0 / (80.0 * 9.81)).abs() < 1e-12);
    assert!((s.alpha_rad - 36f64.to_radians()).abs() < 1e-15);
    let v = s.viability.unwrap();
    let states = v.s.unwrap().values();
    assert_eq!(states.len(), 180);
    for (i, x) in states.iter().enumerate() {
        assert!(
            (x - (0.1 + 0.9 * i as f64 / 180.0)).abs() < 1e-12,
            "{i}: {x}"
        );
    }
    assert_eq!(
        (v.alpha_deg.from, v.alpha_deg.to, v.alpha_deg.count),
        (-10.0, 70.0, 161)
    );
    assert_eq!(
        v.failure_set,
        hopsim_analysis::apex::viability::FailureSet::Vibly
    );
}

#[test]
fn sprinter_values() {
    let s = load("sprinter.toml");
    assert_eq!(s.body, Body::new(76.0, 1.08));
    assert_eq!(s.stiffness, Stiffness::Symmetric);
    assert_eq!(s.alpha_rad, 0.32);
    assert_eq!(
        s.start,
        StartState::Touchdown {
            vx_m_s: 9.54,
            vy_m_s: 0.67
        }
    );
    assert_eq!(s.steps, 20);
    let td = s.touchdown();
    let scale = (9.81f64 * 1.08).sqrt();
    assert!((td.vx - 9.54 / scale).abs() < 1e-14);
    assert!((td.vy - 0.67 / scale).abs() < 1e-14);
}

#[test]
fn long_distance_values() {
    let s = load("long_distance.toml");
    assert_eq!(s.body, Body::new(48.0, 0.96));
    assert_eq!(s.stiffness, Stiffness::Symmetric);
    assert_eq!(s.alpha_rad, 0.24);
    assert_eq!(
        s.start,
        StartState::Touchdown {
            vx_m_s: 4.23,
            vy_m_s: 0.85
        }
    );
    assert_eq!(s.steps, 20);
}

#[test]
fn mcmahon_cheng_values() {
    let s = load("mcmahon_cheng.toml");
    assert_eq!(s.body, Body::new(72.0, 1.0));
    assert_eq!(s.stiffness, Stiffness::Symmetric);
    assert_eq!(s.alpha_rad, 0.5);
    assert_eq!(s.steps, 20);
    let td = s.touchdown();
    assert!((td.vx - 1.60).abs() < 1e-14);
    assert!((td.vy - 0.245).abs() < 1e-14);
    assert_eq!(td.alpha, 0.5);
}

#[test]
fn seyfarth_values_and_touchdown() {
    let s = load("seyfarth2002.toml");
    assert_eq!(s.body, Body::new(80.0, 1.0));
    assert_eq!(
        s.stiffness,
        Stiffness::Physical {
            k_n_per_m: 20_000.0
        }
    );
    assert!((s.dimensionless_stiffness().unwrap() - 25.484).abs() < 1e-3);
    assert_eq!(s.alpha_rad, 22f64.to_radians());
    assert_eq!(
        s.start,
        StartState::Apex {
            height_m: 1.0,
            speed_m_s: 5.0
        }
    );
    assert_eq!(s.steps, 24);

    let td = s.touchdown();
    let a = 22f64.to_radians();
    assert!((td.vx - 5.0 / 9.81f64.sqrt()).abs() < 1e-12);
    assert!((td.vy - (2.0 * (1.0 - a.cos())).sqrt()).abs() < 1e-12);
    assert!((td.alpha - a).abs() < 1e-15);
    let apex = s.start_apex();
    assert_eq!(apex.height, 1.0);
    assert!((apex.speed - 5.0 / 9.81f64.sqrt()).abs() < 1e-15);
    // Falling from the apex reaches exactly this touchdown.
    assert!((td.apex().height - 1.0).abs() < 1e-14);

    let g = s.stability.expect("stability table");
    assert_eq!(
        g.stiffness,
        StiffnessAxis::KknPerM(Range {
            from: 5.0,
            to: 50.0,
            count: 46
        })
    );
    assert_eq!(
        g.angle,
        AngleAxis::Alpha0Deg(Range {
            from: 50.0,
            to: 80.0,
            count: 31
        })
    );
    assert_eq!(g.steps, 24);
    assert_eq!(g.criterion, Criterion::Both);
    assert_eq!(g.cells(), 46 * 31);
    let ks = g.stiffness.dimensionless_values(&s.body);
    assert_eq!(ks.len(), 46);
    assert!((ks[15] - s.dimensionless_stiffness().unwrap()).abs() < 1e-12);
    let alphas = g.angle.alpha_values();
    assert_eq!(alphas[0], 40f64.to_radians());
    assert_eq!(alphas[30], 10f64.to_radians());
}

// ---- ranges ----

#[test]
fn ranges_have_exact_endpoints() {
    let r: Range = "5:50:46".parse().unwrap();
    let v = r.values();
    assert_eq!(v.len(), 46);
    assert_eq!(v[0], 5.0);
    assert_eq!(v[45], 50.0);
    assert!(v.iter().enumerate().all(|(i, x)| *x == 5.0 + i as f64));

    let r: Range = "0.1:0.7:7".parse().unwrap();
    let v = r.values();
    assert_eq!(v[0], 0.1);
    assert_eq!(v[6], 0.7);
    assert!(v.windows(2).all(|w| w[1] > w[0]));
    assert!((v[3] - 0.4).abs() < 1e-15);

    let r: Range = " 3 : 3 : 1 ".parse().unwrap();
    assert_eq!(r.values(), vec![3.0]);
    assert_eq!(r.to_string(), "3:3:1");
    let r: Range = "-1:1:2001".parse().unwrap();
    assert_eq!(r.values().len(), 2001);
    assert_eq!(r.values()[1000], 0.0);
}

#[test]
fn bad_ranges_say_what_was_expected() {
    let cases = [
        ("5:50", "expected A:B:N with N >= 1, got '5:50'"),
        ("5:50:4:1", "got '5:50:4:1'"),
        ("", "expected A:B:N"),
        ("x:50:3", "'x' is not a number"),
        ("5:50:2.5", "'2.5' is not an integer"),
        ("5:50:-1", "'-1' is not an integer"),
        ("5:50:0", "N >= 1"),
        ("5:50:2002", "N <= 2001"),
        ("50:5:10", "A <= B"),
        ("inf:5:3", "finite A and B"),
        ("1:nan:3", "finite A and B"),
        ("5:5:3", "N = 1 when A == B"),
        ("5:50:1", "N >= 2 when A < B"),
    ];
    for (text, needle) in cases {
        let e = text.parse::<Range>().unwrap_err().to_string();
        assert!(e.contains(needle), "{text}: {e}");
        let e = parse_range("--k-kn", text).unwrap_err().to_string();
        assert!(e.starts_with("--k-kn: expected A:B:N"), "{text}: {e}");
    }
    assert_eq!(
        parse_range("--k-kn", "5:50").unwrap_err().to_string(),
        "--k-kn: expected A:B:N with N >= 1, got '5:50'"
    );
    // The errors are typed.
    let text = |t: &str| t.to_string();
    assert_eq!(
        "5:50".parse::<Range>(),
        Err(RangeError::Fields { text: text("5:50") })
    );
    assert_eq!(
        "x:50:3".parse::<Range>(),
        Err(RangeError::NotANumber {
            text: text("x:50:3"),
            field: text("x")
        })
    );
    assert_eq!(
        "5:50:2.5".parse::<Range>(),
        Err(RangeError::NotAnInteger {
            text: text("5:50:2.5"),
            field: text("2.5")
        })
    );
    assert_eq!(
        "5:50:2002".parse::<Range>(),
        Err(RangeError::TooManyValues {
            text: text("5:50:2002")
        })
    );
    assert_eq!(
        parse_range("--K", "50:5:10"),
        Err(NamedRangeError {
            name: text("--K"),
            error: RangeError::Descending {
                text: text("50:5:10")
            }
        })
    );
}

#[test]
fn criterion_names_round_trip() {
    for &c in Criterion::ALL {
        assert_eq!(c.name().parse::<Criterion>(), Ok(c));
        let v: toml::Value = toml::Value::try_from(c).unwrap();
        assert_eq!(v.as_str(), Some(c.name()));
    }
    let e = "fixed_points".parse::<Criterion>().unwrap_err();
    assert!(
        e.to_string().contains(
            "expected steps, fixed-points, both, basin, min-speed, full-state or step-down"
        ),
        "{e}"
    );
}

#[test]
fn grid_constructor_checks_everything() {
    let r = |a, b, n| Range {
        from: a,
        to: b,
        count: n,
    };
    let ok = StabilityGrid::new(
        StiffnessAxis::K(r(5.0, 50.0, 10)),
        AngleAxis::AlphaRad(r(0.1, 0.6, 10)),
        24,
        Criterion::Steps,
    )
    .unwrap();
    assert_eq!(ok.cells(), 100);
    let big = StabilityGrid::new(
        StiffnessAxis::K(r(5.0, 50.0, 2001)),
        AngleAxis::AlphaRad(r(0.1, 0.6, 1000)),
        24,
        Criterion::Steps,
    )
    .unwrap_err();
    assert_eq!(
        big,
        GridError::Cells {
            stiffnesses: 2001,
            angles: 1000,
            cells: 2_001_000
        }
    );
    assert!(
        big.to_string()
            .contains("at most 1000000 cells, got 2001 x 1000"),
        "{big}"
    );
    let e = StabilityGrid::new(
        StiffnessAxis::KknPerM(r(0.0, 50.0, 10)),
        AngleAxis::AlphaRad(r(0.1, 0.6, 10)),
        24,
        Criterion::Steps,
    )
    .unwrap_err();
    assert_eq!(
        e,
        GridError::Axis(AxisError::NonPositiveStiffness {
            from: 0.0,
            physical: true
        })
    );
    assert!(e.to_string().contains("stiffnesses > 0"), "{e}");
    let e = StabilityGrid::new(
        StiffnessAxis::K(r(5.0, 50.0, 10)),
        AngleAxis::AlphaRad(r(0.1, 1.6, 10)),
        24,
        Criterion::Steps,
    )
    .unwrap_err();
    assert!(
        matches!(e, GridError::Axis(AxisError::AlphaRad { .. })),
        "{e}"
    );
    assert!(e.to_string().contains("(0, pi/2)"), "{e}");
    let e = StabilityGrid::new(
        StiffnessAxis::K(r(5.0, 50.0, 10)),
        AngleAxis::Alpha0Deg(r(50.0, 80.0, 10)),
        0,
        Criterion::Steps,
    )
    .unwrap_err();
    assert_eq!(e, GridError::Steps { steps: 0 });
    assert!(e.to_string().contains("1..=10000"), "{e}");
}

// ---- errors ----

#[test]
fn unreadable_file() {
    let path = Path::new("/nonexistent/dir/missing.toml");
    let e = Scenario::from_file(path).unwrap_err();
    let msg = e.to_string();
    assert!(
        msg.starts_with("/nonexistent/dir/missing.toml: cannot read"),
        "{msg}"
    );
    assert!(msg.contains("No such file"), "{msg}");
    assert!(matches!(e, ScenarioError::Read { .. }));
}

#[test]
fn syntax_error_keeps_line_and_column() {
    let text = format!("{BODY}[leg\nK = 3\n");
    let e = parse(&text).unwrap_err();
    let msg = e.to_string();
    assert!(matches!(e, ScenarioError::Syntax { .. }), "{msg}");
    assert!(msg.starts_with(FILE), "{msg}");
    assert!(msg.contains("line 4, column 5"), "{msg}");
    let e = parse("mass_kg = = 3\n").unwrap_err().to_string();
    assert!(e.contains("line 1"), "{e}");
}

#[test]
fn unknown_keys_are_named_with_their_table() {
    let msg = assert_error(
        &doc(
            BODY,
            "[leg]\nK = 3\nalpha_rad = 0.3\nalpha = 0.3\n",
            START,
            "",
        ),
        "leg.alpha:",
        &[
            "unknown key",
            "expected one of",
            "`alpha_rad`",
            "line 8, column 1",
        ],
    );
    assert!(!msg.contains("unknown field"), "{msg}");
    assert_error(
        &doc(BODY, LEG, START, "[simulaton]\nsteps = 3\n"),
        "simulaton:",
        &["unknown key", "`simulation`"],
    );
    assert_error(
        &format!("colour = \"red\"\n{}", doc(BODY, LEG, START, "")),
        "colour:",
        &["unknown key", "line 1, column 1"],
    );
    assert_error(
        &doc(
            BODY,
            LEG,
            START,
            "[stability]\nK = \"1:2:2\"\nalpha_rad = \"0.1:0.2:2\"\nn = 3\n",
        ),
        "stability.n:",
        &["unknown key", "`criterion`"],
    );
    // Inline tables too.
    assert_error(
        &format!(
            "output = {{ plots = true, png = 1 }}\n{}",
            doc(BODY, LEG, START, "")
        ),
        "output.png:",
        &["unknown key"],
    );
}

#[test]
fn missing_required_keys() {
    assert_error(
        &doc("", LEG, START, ""),
        "body:",
        &["missing", "expected a table [body]"],
    );
    assert_error(
        &doc(BODY, "", START, ""),
        "leg:",
        &["missing", "expected a table [leg]"],
    );
    assert_error(
        &doc(BODY, LEG, "", ""),
        "start:",
        &["missing", "expected a table [start]"],
    );
    assert_error(
        &doc("[body]\nleg_length_m = 1.0\n", LEG, START, ""),
        "body.mass_kg:",
        &["missing", "expected a positive finite number of kilograms"],
    );
    assert_error(
        &doc("[body]\nmass_kg = 1.0\n", LEG, START, ""),
        "body.leg_length_m:",
        &[
            "missing",
            "expected a positive finite leg rest length in metres",
        ],
    );
}

#[test]
fn wrong_types_name_key_and_expectation() {
    assert_error(
        &doc(
            "[body]\nmass_kg = \"heavy\"\nleg_length_m = 1.0\n",
            LEG,
            START,
            "",
        ),
        "body.mass_kg:",
        &[
            "expected a positive finite number of kilograms",
            "got \"heavy\"",
            "line 2, column 11",
        ],
    );
    assert_error(
        &doc(BODY, LEG, START, "[simulation]\nsteps = 2.5\n"),
        "simulation.steps:",
        &[
            "expected an integer number of steps in 1..=100000",
            "got 2.5",
        ],
    );
    assert_error(
        &doc(BODY, LEG, START, "[simulation]\nsteps = -3\n"),
        "simulation.steps:",
        &["expected an integer number of steps", "got -3"],
    );
    assert_error(
        &doc(BODY, LEG, START, "[simulation]\ndynamics = \"euler\"\n"),
        "simulation.dynamics:",
        &[
            "expected one of \"numerical\", \"approximate\", \"geyer\", \"asymptotic\"",
            "got \"euler\"",
        ],
    );
    assert_error(
        &doc(BODY, LEG, START, "[simulation]\nintegrator = \"rk4\"\n"),
        "simulation.integrator:",
        &["\"native\", \"ode_solvers\"", "got \"rk4\""],
    );
    assert_error(
        &doc(BODY, LEG, START, "[output]\nplots = \"yes\"\n"),
        "output.plots:",
        &["expected true or false"],
    );
    assert_error(
        &format!("name = 3\n{}", doc(BODY, LEG, START, "")),
        "name:",
        &["expected a string"],
    );
    assert_error(
        &format!("body = 3\n{LEG}\n{START}"),
        "body:",
        &["expected a table [body]"],
    );
    assert_error(
        &doc(BODY, "[leg]\nstiffness = 20\nalpha_rad = 0.3\n", START, ""),
        "leg.stiffness:",
        &["expected the string \"symmetric\""],
    );
    assert_error(
        &doc(
            BODY,
            LEG,
            START,
            "[stability]\nK = 5\nalpha_rad = \"0.1:0.2:2\"\n",
        ),
        "stability.K:",
        &["expected a range \"A:B:N\""],
    );
    assert_error(
        &doc(
            BODY,
            LEG,
            START,
            "[stability]\nK = \"1:2:2\"\nalpha_rad = \"0.1:0.2:2\"\ncriterion = \"all\"\n",
        ),
        "stability.criterion:",
        &[
            "\"steps\", \"fixed-points\", \"both\", \"basin\", \"min-speed\", \"full-state\"",
            "got \"all\"",
        ],
    );
}

#[test]
fn body_values_must_be_positive_and_finite() {
    let cases = [
        ("mass_kg = -3\nleg_length_m = 1.0\n", "body.mass_kg: expected a positive finite number of kilograms, got -3"),
        ("mass_kg = 0\nleg_length_m = 1.0\n", "body.mass_kg: expected a positive finite number of kilograms, got 0"),
        ("mass_kg = inf\nleg_length_m = 1.0\n", "body.mass_kg: expected a positive finite number of kilograms, got inf"),
        ("mass_kg = nan\nleg_length_m = 1.0\n", "body.mass_kg: expected a positive finite number of kilograms, got NaN"),
        ("mass_kg = 70\nleg_length_m = -1.0\n", "body.leg_length_m: expected a positive finite leg rest length in metres, got -1"),
        ("mass_kg = 70\nleg_length_m = nan\n", "body.leg_length_m: expected a positive finite leg rest length"),
        ("mass_kg = 70\nleg_length_m = 1\ngravity_m_s2 = 0\n", "body.gravity_m_s2: expected a positive finite gravitational acceleration in m/s^2, got 0"),
        ("mass_kg = 70\nleg_length_m = 1\ngravity_m_s2 = -inf\n", "body.gravity_m_s2: expected a positive finite gravitational acceleration"),
    ];
    for (body, needle) in cases {
        let msg = assert_error(
            &doc(&format!("[body]\n{body}"), LEG, START, ""),
            "body.",
            &[needle],
        );
        assert!(msg.starts_with(&format!("{FILE}: body.")), "{msg}");
    }
}

#[test]
fn stiffness_must_be_positive_finite_and_single() {
    for (leg, key, needle) in [
        (
            "k_kn_per_m = 0",
            "leg.k_kn_per_m:",
            "expected a positive finite stiffness in kN/m, got 0",
        ),
        ("k_kn_per_m = -5", "leg.k_kn_per_m:", "got -5"),
        ("k_kn_per_m = inf", "leg.k_kn_per_m:", "got inf"),
        (
            "K = nan",
            "leg.K:",
            "expected a positive finite dimensionless stiffness",
        ),
        ("K = -1", "leg.K:", "got -1"),
        (
            "stiffness = \"stiff\"",
            "leg.stiffness:",
            "expected the string \"symmetric\"",
        ),
    ] {
        assert_error(
            &doc(BODY, &format!("[leg]\n{leg}\nalpha_rad = 0.3\n"), START, ""),
            key,
            &[needle],
        );
    }
    assert_error(
        &doc(
            BODY,
            "[leg]\nk_kn_per_m = 20\nK = 25\nalpha_rad = 0.3\n",
            START,
            "",
        ),
        "leg:",
        &[
            "expected exactly one stiffness key",
            "got leg.k_kn_per_m, leg.K",
        ],
    );
    assert_error(
        &doc(
            BODY,
            "[leg]\nK = 25\nstiffness = \"symmetric\"\nalpha_rad = 0.3\n",
            START,
            "",
        ),
        "leg:",
        &["exactly one stiffness key", "got leg.K, leg.stiffness"],
    );
    assert_error(
        &doc(BODY, "[leg]\nalpha_rad = 0.3\n", START, ""),
        "leg:",
        &[
            "missing stiffness",
            "expected exactly one of leg.k_kn_per_m, leg.K, leg.stiffness",
        ],
    );
}

#[test]
fn angles_must_be_in_range_and_single() {
    for (leg, key, needle) in [
        (
            "alpha_rad = 0",
            "leg.alpha_rad:",
            "expected an angle of attack from the vertical in radians, in (0, pi/2), got 0",
        ),
        ("alpha_rad = 1.6", "leg.alpha_rad:", "got 1.6"),
        ("alpha_rad = nan", "leg.alpha_rad:", "got NaN"),
        (
            "alpha_deg = 90",
            "leg.alpha_deg:",
            "from the vertical in degrees, in (0, 90), got 90",
        ),
        ("alpha_deg = -10", "leg.alpha_deg:", "got -10"),
        (
            "alpha0_deg = 0",
            "leg.alpha0_deg:",
            "from the horizontal in degrees, in (0, 90), got 0",
        ),
        ("alpha0_deg = 95", "leg.alpha0_deg:", "got 95"),
        ("alpha0_deg = inf", "leg.alpha0_deg:", "got inf"),
    ] {
        assert_error(
            &doc(BODY, &format!("[leg]\nK = 20\n{leg}\n"), START, ""),
            key,
            &[needle],
        );
    }
    assert_error(
        &doc(
            BODY,
            "[leg]\nK = 20\nalpha_rad = 0.3\nalpha0_deg = 70\n",
            START,
            "",
        ),
        "leg:",
        &[
            "exactly one angle of attack key",
            "got leg.alpha_rad, leg.alpha0_deg",
        ],
    );
    assert_error(
        &doc(BODY, "[leg]\nK = 20\n", START, ""),
        "leg:",
        &[
            "missing angle of attack",
            "leg.alpha_rad, leg.alpha_deg, leg.alpha0_deg",
        ],
    );
}

#[test]
fn start_groups_must_be_complete_and_unmixed() {
    assert_error(
        &doc(BODY, LEG, "[start]\napex_height_m = 1.0\n", ""),
        "start.apex_speed_m_s:",
        &[
            "missing",
            "forward apex speed in m/s",
            "needs both start.apex_height_m and start.apex_speed_m_s",
        ],
    );
    assert_error(
        &doc(BODY, LEG, "[start]\ntouchdown_vy_m_s = 1.0\n", ""),
        "start.touchdown_vx_m_s:",
        &["missing", "forward touchdown speed in m/s"],
    );
    assert_error(
        &doc(BODY, LEG, "[start]\ntouchdown_vx_froude = 1.0\n", ""),
        "start.touchdown_vy_froude:",
        &["missing", "sqrt(g l0)"],
    );
    assert_error(
        &doc(
            BODY,
            LEG,
            "[start]\napex_height_m = 1.0\napex_speed_m_s = 5\ntouchdown_vx_m_s = 3\n",
            "",
        ),
        "start:",
        &[
            "exactly one start group",
            "start.apex_height_m, start.apex_speed_m_s, start.touchdown_vx_m_s",
        ],
    );
    assert_error(
        &doc(
            BODY,
            LEG,
            "[start]\ntouchdown_vx_m_s = 3\ntouchdown_vy_froude = 0.2\n",
            "",
        ),
        "start:",
        &[
            "several groups",
            "start.touchdown_vx_m_s, start.touchdown_vy_froude",
        ],
    );
    assert_error(
        &doc(BODY, LEG, "[start]\n", ""),
        "start:",
        &[
            "missing start state",
            "exactly one group of start.apex_height_m + start.apex_speed_m_s",
        ],
    );
}

#[test]
fn apex_must_be_above_touchdown_height() {
    // l0 = 1 m, alpha = 22 deg: touchdown height cos(22 deg) = 0.927... m.
    let td = 22f64.to_radians().cos();
    for h in ["0.9", "0.5", "-1", "nan"] {
        let start = format!("[start]\napex_height_m = {h}\napex_speed_m_s = 5\n");
        assert_error(
            &doc(BODY, LEG, &start, ""),
            "start.apex_height_m:",
            &[
                "above the touchdown height l0 cos(alpha)",
                &format!("= {td} m"),
                &format!("got {} m", h.parse::<f64>().unwrap()),
            ],
        );
    }
    // Exactly at the touchdown height is rejected too.
    let start = format!("[start]\napex_height_m = {td:?}\napex_speed_m_s = 5\n");
    assert_error(
        &doc(BODY, LEG, &start, ""),
        "start.apex_height_m:",
        &["got"],
    );
    // The leg length scales the touchdown height.
    let body = "[body]\nmass_kg = 80\nleg_length_m = 2.0\n";
    assert_error(
        &doc(body, LEG, START, ""),
        "start.apex_height_m:",
        &[&format!("= {} m", 2.0 * td), "got 1 m"],
    );
}

#[test]
fn speeds_must_be_positive() {
    for (start, key) in [
        (
            "apex_height_m = 1.0\napex_speed_m_s = 0",
            "start.apex_speed_m_s:",
        ),
        (
            "apex_height_m = 1.0\napex_speed_m_s = -5",
            "start.apex_speed_m_s:",
        ),
        (
            "touchdown_vx_m_s = -1\ntouchdown_vy_m_s = 1",
            "start.touchdown_vx_m_s:",
        ),
        (
            "touchdown_vx_m_s = 1\ntouchdown_vy_m_s = 0",
            "start.touchdown_vy_m_s:",
        ),
        (
            "touchdown_vx_m_s = 1\ntouchdown_vy_m_s = inf",
            "start.touchdown_vy_m_s:",
        ),
        (
            "touchdown_vx_froude = 0\ntouchdown_vy_froude = 1",
            "start.touchdown_vx_froude:",
        ),
        (
            "touchdown_vx_froude = 1\ntouchdown_vy_froude = -0.2",
            "start.touchdown_vy_froude:",
        ),
    ] {
        assert_error(
            &doc(BODY, LEG, &format!("[start]\n{start}\n"), ""),
            key,
            &["expected a positive finite", "speed"],
        );
    }
}

#[test]
fn simulation_and_output_limits() {
    for (extra, key, needle) in [
        (
            "[simulation]\nsteps = 0",
            "simulation.steps:",
            "in 1..=100000, got 0",
        ),
        (
            "[simulation]\nsteps = 100001",
            "simulation.steps:",
            "got 100001",
        ),
        (
            "[simulation]\nrtol = 0",
            "simulation.rtol:",
            "> 0 and < 1e-2, got 0",
        ),
        ("[simulation]\nrtol = 0.01", "simulation.rtol:", "got 0.01"),
        ("[simulation]\natol = nan", "simulation.atol:", "got NaN"),
        (
            "[simulation]\nmax_stance_time = -1",
            "simulation.max_stance_time:",
            "positive finite",
        ),
        (
            "[simulation]\nmax_stance_time = inf",
            "simulation.max_stance_time:",
            "got inf",
        ),
        (
            "[output]\nsample_rate_hz = 0",
            "output.sample_rate_hz:",
            "> 0 and <= 1e6, got 0",
        ),
        (
            "[output]\nsample_rate_hz = 2e6",
            "output.sample_rate_hz:",
            "got 2000000",
        ),
        (
            "[output]\nsample_rate_hz = nan",
            "output.sample_rate_hz:",
            "got NaN",
        ),
    ] {
        assert_error(&doc(BODY, LEG, START, extra), key, &[needle]);
    }
    let s = parse(&doc(BODY, LEG, START, "[simulation]\nsteps = 100000\n")).unwrap();
    assert_eq!(s.steps, 100_000);
    let s = parse(&doc(BODY, LEG, START, "[output]\nsample_rate_hz = 1e6\n")).unwrap();
    assert_eq!(s.sample_rate_hz, 1e6);
}

#[test]
fn stability_table_errors() {
    let table = |body: &str| doc(BODY, LEG, START, &format!("[stability]\n{body}\n"));
    for (body, key, needles) in [
        (
            "k_kn_per_m = \"5:50\"\nalpha0_deg = \"50:80:31\"",
            "stability.k_kn_per_m:",
            &[
                "expected A:B:N with N >= 1, got '5:50'",
                "stiffnesses in kN/m",
            ][..],
        ),
        (
            "k_kn_per_m = \"50:5:10\"\nalpha0_deg = \"50:80:31\"",
            "stability.k_kn_per_m:",
            &["A <= B"][..],
        ),
        (
            "K = \"0:50:10\"\nalpha_rad = \"0.1:0.5:5\"",
            "stability.K:",
            &["expected stiffnesses > 0"][..],
        ),
        (
            "K = \"5:50:10\"\nalpha_rad = \"0.1:1.7:5\"",
            "stability.alpha_rad:",
            &["(0, pi/2) radians"][..],
        ),
        (
            "K = \"5:50:10\"\nalpha0_deg = \"50:90:5\"",
            "stability.alpha0_deg:",
            &["(0, 90) degrees"][..],
        ),
        (
            "K = \"5:50:10\"\nalpha0_deg = \"50:80:nan\"",
            "stability.alpha0_deg:",
            &["'nan' is not an integer"][..],
        ),
        (
            "K = \"5:50:10\"\nk_kn_per_m = \"5:50:10\"\nalpha0_deg = \"50:80:5\"",
            "stability:",
            &[
                "exactly one stiffness axis key",
                "stability.k_kn_per_m, stability.K",
            ][..],
        ),
        (
            "alpha0_deg = \"50:80:5\"",
            "stability:",
            &[
                "missing stiffness axis",
                "stability.k_kn_per_m, stability.K",
            ][..],
        ),
        (
            "K = \"5:50:10\"",
            "stability:",
            &[
                "missing angle axis",
                "stability.alpha0_deg, stability.alpha_rad",
            ][..],
        ),
        (
            "K = \"5:50:10\"\nalpha0_deg = \"50:80:5\"\nalpha_rad = \"0.1:0.5:5\"",
            "stability:",
            &["exactly one angle axis key"][..],
        ),
        (
            "K = \"5:50:10\"\nalpha0_deg = \"50:80:5\"\nsteps = 0",
            "stability.steps:",
            &["in 1..=10000, got 0"][..],
        ),
        (
            "K = \"5:50:10\"\nalpha0_deg = \"50:80:5\"\nsteps = 10001",
            "stability.steps:",
            &["got 10001"][..],
        ),
        (
            "K = \"5:50:2001\"\nalpha0_deg = \"50:80:501\"",
            "stability:",
            &["expected a grid of at most 1000000 cells, got 2001 x 501 = 1002501"][..],
        ),
    ] {
        assert_error(&table(body), key, needles);
    }
    let s = parse(&table(
        "K = \"5:50:2000\"\nalpha_rad = \"0.1:0.5:500\"\ncriterion = \"fixed-points\"",
    ))
    .unwrap();
    let g = s.stability.unwrap();
    assert_eq!(g.cells(), MAX_GRID_CELLS);
    assert_eq!(g.criterion, Criterion::FixedPoints);
    assert_eq!(g.steps, 24);
}

#[test]
fn name_defaults_to_file_stem() {
    let s = Scenario::from_str(&doc(BODY, LEG, START, ""), Path::new("a/b/my_run.toml")).unwrap();
    assert_eq!(s.name, "my_run");
}

// ---- positions, typed problems, the key table ----

/// A file with a line for most keys, to edit one key at a time.
const FULL: &str = "name = \"full\"
[body]
mass_kg = 80.0
leg_length_m = 1.0
gravity_m_s2 = 9.81
[leg]
k_kn_per_m = 20.0
alpha0_deg = 68.0
[start]
apex_height_m = 1.0
apex_speed_m_s = 5.0
[simulation]
steps = 3
rtol = 1e-10
atol = 1e-10
max_stance_time = 10.0
[output]
sample_rate_hz = 1000.0
[stability]
k_kn_per_m = \"5:50:4\"
alpha0_deg = \"50:80:3\"
steps = 24
[viability]
s = \"0.1:0.9:5\"
alpha_deg = \"-10:70:5\"
failure_set = \"vibly\"
";

/// `FULL` with the line starting `old` (the first one) replaced by `new`.
fn full_with(old: &str, new: &str) -> String {
    let mut done = false;
    let lines: Vec<&str> = FULL
        .lines()
        .map(|l| {
            if !done && l.starts_with(old) {
                done = true;
                new
            } else {
                l
            }
        })
        .collect();
    assert!(done, "no line {old:?}");
    lines.join("\n") + "\n"
}

/// The line and column (from 1) of `needle`'s first occurrence at or after line `from_line`.
fn position(text: &str, from_line: usize, needle: &str) -> Location {
    for (i, l) in text.lines().enumerate().skip(from_line - 1) {
        if let Some(c) = l.find(needle) {
            return Location {
                line: i + 1,
                column: l[..c].chars().count() + 1,
            };
        }
    }
    panic!("{needle:?} not in {text}")
}

#[test]
fn full_file_parses() {
    let s = parse(FULL).unwrap();
    assert_eq!(s.name, "full");
    assert_eq!(s.stability.unwrap().cells(), 12);
}

#[test]
fn range_error_reports_line_and_column() {
    let text = "[body]\nmass_kg = -1\nleg_length_m = 1\n[leg]\nK = 25\nalpha_rad = 0.4\n\
                [start]\napex_height_m = 1.2\napex_speed_m_s = 5\n";
    let e = parse(text).unwrap_err();
    assert_eq!(
        e.to_string(),
        "scenarios/x.toml: body.mass_kg: expected a positive finite number of kilograms, \
         got -1 (line 2, column 11)"
    );
    assert_eq!(e.key(), Some("body.mass_kg"));
    assert_eq!(
        e.location(),
        Some(Location {
            line: 2,
            column: 11
        })
    );
    assert_eq!(
        e.problem(),
        Some(&Problem::Value {
            expected: "a positive finite number of kilograms",
            error: ValueError::NotPositive { got: -1.0 }
        })
    );
}

#[test]
fn every_value_error_points_at_its_value() {
    // (line to replace, replacement, dotted key, the value as it appears in the file)
    let cases = [
        ("mass_kg", "mass_kg = 0", "body.mass_kg", "0"),
        (
            "leg_length_m",
            "leg_length_m = -1.5",
            "body.leg_length_m",
            "-1.5",
        ),
        (
            "gravity_m_s2",
            "gravity_m_s2 = nan",
            "body.gravity_m_s2",
            "nan",
        ),
        (
            "k_kn_per_m = 20",
            "k_kn_per_m = inf",
            "leg.k_kn_per_m",
            "inf",
        ),
        ("k_kn_per_m = 20", "K = -2", "leg.K", "-2"),
        (
            "k_kn_per_m = 20",
            "stiffness = \"stiff\"",
            "leg.stiffness",
            "\"stiff\"",
        ),
        ("alpha0_deg = 68", "alpha_rad = 2", "leg.alpha_rad", "2"),
        ("alpha0_deg = 68", "alpha_deg = 90", "leg.alpha_deg", "90"),
        ("alpha0_deg = 68", "alpha0_deg =   0", "leg.alpha0_deg", "0"),
        (
            "apex_speed_m_s",
            "apex_speed_m_s = -5",
            "start.apex_speed_m_s",
            "-5",
        ),
        ("steps = 3", "steps = 0", "simulation.steps", "0"),
        ("rtol", "rtol = 0.5", "simulation.rtol", "0.5"),
        ("atol", "atol = 0", "simulation.atol", "0"),
        (
            "max_stance_time",
            "max_stance_time = -1",
            "simulation.max_stance_time",
            "-1",
        ),
        (
            "sample_rate_hz",
            "sample_rate_hz = 2e6",
            "output.sample_rate_hz",
            "2e6",
        ),
        (
            "k_kn_per_m = \"",
            "k_kn_per_m = \"0:5:3\"",
            "stability.k_kn_per_m",
            "\"0:5:3\"",
        ),
        ("k_kn_per_m = \"", "K = \"5:50\"", "stability.K", "\"5:50\""),
        (
            "alpha0_deg = \"",
            "alpha0_deg = \"50:95:3\"",
            "stability.alpha0_deg",
            "\"50:95:3\"",
        ),
        (
            "alpha0_deg = \"",
            "alpha_rad = \"0.1:2:3\"",
            "stability.alpha_rad",
            "\"0.1:2:3\"",
        ),
        ("steps = 24", "steps = 10001", "stability.steps", "10001"),
    ];
    for (old, new, key, value) in cases {
        let text = full_with(old, new);
        let e = parse(&text).unwrap_err();
        let line = text.lines().position(|l| l == new).unwrap() + 1;
        // The value starts at the first non-blank after the `=`.
        let eq = new.find('=').unwrap() + 1;
        let at = Location {
            line,
            column: eq + new[eq..].find(|c: char| c != ' ').unwrap() + 1,
        };
        assert!(new[at.column - 1..].starts_with(value), "{new}");
        assert_eq!(e.key(), Some(key), "{new}: {e}");
        assert_eq!(e.location(), Some(at), "{new}: {e}");
        assert!(
            e.to_string()
                .ends_with(&format!(" (line {}, column {})", at.line, at.column)),
            "{e}"
        );
        assert!(
            matches!(e.problem(), Some(Problem::Value { .. })),
            "{new}: {:?}",
            e.problem()
        );
    }
}

#[test]
fn rules_over_several_keys_point_into_the_file() {
    // The apex height: at its value.
    let text = full_with("apex_height_m", "apex_height_m = 0.5");
    let e = parse(&text).unwrap_err();
    assert_eq!(e.location(), Some(position(&text, 1, "0.5")));
    assert!(matches!(
        e.problem(),
        Some(Problem::ApexNotAboveTouchdown { got_m, .. }) if *got_m == 0.5
    ));
    // Two stiffness keys: at the later one.
    let text = full_with("k_kn_per_m = 20", "K = 3\nk_kn_per_m = 20.0");
    let e = parse(&text).unwrap_err();
    assert_eq!(e.key(), Some("leg"));
    assert_eq!(e.location(), Some(position(&text, 8, "20.0")));
    assert_eq!(
        e.problem(),
        Some(&Problem::SeveralOf {
            what: "stiffness",
            options: vec!["leg.k_kn_per_m", "leg.K", "leg.stiffness"],
            given: vec!["leg.k_kn_per_m", "leg.K"],
        })
    );
    // A missing key: at its table's header.
    let text = full_with("mass_kg", "");
    let e = parse(&text).unwrap_err();
    assert_eq!(e.location(), Some(Location { line: 2, column: 1 }));
    assert!(matches!(e.problem(), Some(Problem::Missing { .. })));
    // A missing table: nowhere.
    let e = parse(&doc(BODY, LEG, "", "")).unwrap_err();
    assert_eq!(e.key(), Some("start"));
    assert_eq!(e.location(), None);
    // The name: at its value.
    let e = parse(&full_with("name", "name = \"a/b\"")).unwrap_err();
    assert_eq!(e.location(), Some(Location { line: 1, column: 8 }));
    // Mixed start groups: at the latest key.
    let text = full_with("apex_speed_m_s", "touchdown_vy_m_s = 1");
    let e = parse(&text).unwrap_err();
    assert_eq!(
        e.problem(),
        Some(&Problem::SeveralStartGroups {
            given: vec!["start.apex_height_m", "start.touchdown_vy_m_s"]
        })
    );
    let line = position(&text, 1, "touchdown_vy_m_s = 1").line;
    assert_eq!(e.location(), Some(Location { line, column: 20 }));
    // The grid size: at [stability].
    let text = full_with("k_kn_per_m = \"", "K = \"1:2:2001\"");
    let text = text.replace("\"50:80:3\"", "\"50:80:600\"");
    let e = parse(&text).unwrap_err();
    assert!(matches!(
        e.problem(),
        Some(Problem::Grid(GridError::Cells { .. }))
    ));
    assert_eq!(e.location(), Some(position(&text, 1, "[stability]")));
}

#[test]
fn wrong_types_and_unknown_keys_are_typed() {
    let e = parse(&full_with("mass_kg", "mass_kg = \"heavy\"")).unwrap_err();
    assert_eq!(
        e.problem(),
        Some(&Problem::WrongType {
            expected: "a positive finite number of kilograms",
            found: "\"heavy\"".into()
        })
    );
    let e = parse(&full_with("rtol", "rtool = 1")).unwrap_err();
    assert_eq!(e.key(), Some("simulation.rtool"));
    assert!(matches!(
        e.problem(),
        Some(Problem::UnknownKey { known }) if known[0] == "steps" && known.len() == 7
    ));
    assert_eq!(
        e.location(),
        Some(Location {
            line: 14,
            column: 1
        })
    );
}

#[test]
fn table_defaults_are_the_defaults() {
    let plain = parse(FULL).unwrap();
    let mut checked = 0;
    for k in KEYS {
        let KeyDefault::Value(v) = k.default else {
            continue;
        };
        let (table, leaf) = k.name.split_once('.').unwrap();
        // Drop the key's line from FULL (if any), then give the key its default.
        let header = format!("[{table}]\n");
        let without: String = {
            let mut in_table = false;
            FULL.lines()
                .filter(|l| {
                    if l.starts_with('[') {
                        in_table = *l == header.trim_end();
                    }
                    !(in_table && l.starts_with(&format!("{leaf} =")))
                })
                .map(|l| format!("{l}\n"))
                .collect()
        };
        let base = parse(&without).unwrap();
        let text = if without.contains(&header) {
            without.replacen(&header, &format!("{header}{leaf} = {v}\n"), 1)
        } else {
            format!("{without}{header}{leaf} = {v}\n")
        };
        let given = parse(&text).unwrap_or_else(|e| panic!("{}: {e}", k.name));
        assert_eq!(given, base, "{}: default {v}", k.name);
        checked += 1;
        // The file's own value, where it differs from the default, is not the default.
        if plain != base {
            assert_ne!(given, plain, "{}", k.name);
        }
    }
    assert_eq!(checked, 16);
}

#[test]
fn a_file_built_in_code_becomes_a_scenario() {
    let p = |v| Positive::new(v).unwrap();
    let file = ScenarioFile {
        body: Some(BodyTable {
            mass_kg: Some(p(80.0)),
            leg_length_m: Some(p(1.0)),
            gravity_m_s2: None,
        }),
        leg: Some(LegTable {
            k_kn_per_m: Some(p(20.0)),
            alpha0_deg: Some(AngleDeg::new(68.0).unwrap()),
            ..LegTable::default()
        }),
        start: Some(StartTable {
            apex_height_m: Some(1.0),
            apex_speed_m_s: Some(p(5.0)),
            ..StartTable::default()
        }),
        simulation: Some(SimulationTable {
            steps: Some(Steps::new(24).unwrap()),
            ..SimulationTable::default()
        }),
        stability: Some(StabilityTable {
            k_kn_per_m: Some(KnPerMRange::new("5:50:46".parse().unwrap()).unwrap()),
            alpha0_deg: Some(Alpha0DegRange::new("50:80:31".parse().unwrap()).unwrap()),
            ..StabilityTable::default()
        }),
        ..ScenarioFile::default()
    };
    let seyfarth = scenario_dir().join("seyfarth2002.toml");
    let mut from_code = file.clone().into_scenario(&seyfarth).unwrap();
    let from_file = load("seyfarth2002.toml");
    from_code.name = from_file.name.clone();
    from_code.description = from_file.description.clone();
    assert_eq!(from_code, from_file);
    // Rules still apply, without a position.
    let mut bad = file;
    bad.leg.as_mut().unwrap().big_k = Some(p(3.0));
    let e = bad.into_scenario(Path::new("code")).unwrap_err();
    assert_eq!(e.key(), Some("leg"));
    assert_eq!(e.location(), None);
    assert!(e
        .to_string()
        .starts_with("code: leg: expected exactly one stiffness key"));
    // Axis ranges check their values.
    assert_eq!(
        KRange::new("0:5:3".parse().unwrap()),
        Err(AxisError::NonPositiveStiffness {
            from: 0.0,
            physical: false
        })
    );
}

#[test]
fn viability_table_is_read_and_checked() {
    use hopsim_analysis::apex::viability::FailureSet;
    let v = parse(FULL).unwrap().viability.unwrap();
    let s = v.s.unwrap();
    assert_eq!((s.from, s.to, s.count), (0.1, 0.9, 5));
    assert_eq!((v.alpha_deg.from, v.alpha_deg.count), (-10.0, 5));
    assert_eq!(v.failure_set, FailureSet::Vibly);
    let base = FULL.split("[viability]").next().unwrap().to_string();
    assert_eq!(parse(&base).unwrap().viability, None);
    let with = |t: &str| parse(&format!("{base}[viability]\n{t}\n"));
    let v = with("s = \"0.2:0.8:7\"\nalpha_deg = \"0:60:4\"").unwrap();
    assert_eq!(v.viability.unwrap().failure_set, FailureSet::Hopsim);
    for (text, key, says) in [
        (
            "s = \"0:0.8:7\"\nalpha_deg = \"0:60:4\"",
            "viability.s",
            "in (0, 1)",
        ),
        (
            "s = \"0.2:1:7\"\nalpha_deg = \"0:60:4\"",
            "viability.s",
            "in (0, 1)",
        ),
        (
            "s = \"0.2:0.8:7\"\nalpha_deg = \"-91:60:4\"",
            "viability.alpha_deg",
            "[-90, 90]",
        ),
        (
            "s = \"0.2:0.8\"\nalpha_deg = \"0:60:4\"",
            "viability.s",
            "A:B:N",
        ),
        ("alpha_deg = \"0:60:4\"", "viability.s", "missing"),
        ("s = \"0.2:0.8:7\"", "viability.alpha_deg", "missing"),
        (
            "s = \"0.2:0.8:7\"\nalpha_deg = \"0:60:4\"\nfailure_set = \"both\"",
            "viability.failure_set",
            "one of \"hopsim\", \"vibly\"",
        ),
        (
            "s = \"0.1:0.9:2000\"\nalpha_deg = \"0:60:1000\"",
            "viability",
            "at most",
        ),
        (
            "s = \"0.2:0.8:7\"\nalpha_deg = \"0:60:4\"\nbeta = 1",
            "viability.beta",
            "unknown",
        ),
    ] {
        let e = with(text).unwrap_err();
        assert_eq!(e.key(), Some(key), "{text}: {e}");
        assert!(e.to_string().contains(says), "{text}: {e}");
        assert!(e.location().is_some(), "{text}: {e}");
    }
}
