"""hopsim.simulate and load_scenario against `hopsim run` (summary.json, steps.csv,
trajectory.csv) and the command line's error messages."""

import json

import numpy as np
import pytest
from conftest import SCENARIOS, floats, read_csv, same

import hopsim

SEYFARTH = {
    "name": "seyfarth2002",
    "description": "Seyfarth et al. (2002): 80 kg, l0 1 m, k 20 kN/m, alpha0 68 deg, apex 1.0 m at 5 m/s",
    "body": {"mass_kg": 80.0, "leg_length_m": 1.0, "gravity_m_s2": 9.81},
    "leg": {"k_kn_per_m": 20.0, "alpha0_deg": 68.0},
    "start": {"apex_height_m": 1.0, "apex_speed_m_s": 5.0},
    "simulation": {"steps": 24},
    "stability": {"k_kn_per_m": "5:50:46", "alpha0_deg": "50:80:31", "steps": 24, "criterion": "both"},
}


def cli_run(cli, out, scenario, *extra):
    cli("run", scenario, "--out", out, "--no-plots", *extra)
    name = json.loads(cli("run", scenario, "--out", out, "--no-plots", "--json", *extra).stdout)["scenario"]
    d = out / name
    return json.loads((d / "summary.json").read_text()), read_csv(d / "steps.csv"), read_csv(d / "trajectory.csv")


def assert_columns(got: dict, table: dict):
    assert list(got) == list(table)
    for k, col in table.items():
        if got[k].dtype.kind == "U":
            assert list(got[k]) == col, k
        else:
            assert same(got[k], floats(col)), k


@pytest.mark.parametrize("scenario", ["seyfarth2002.toml", "sprinter.toml", "mcmahon_cheng.toml"])
def test_same_as_hopsim_run(cli, tmp_path, scenario):
    summary, steps, trajectory = cli_run(cli, tmp_path, SCENARIOS / scenario)
    r = hopsim.simulate(SCENARIOS / scenario)
    assert r["summary"] == summary
    assert list(r["summary"]) == list(summary)  # and in the file's order
    assert_columns(r["steps"], steps)
    assert_columns(r["trajectory"], trajectory)
    assert r["steps"]["step"].dtype.kind == "i"
    assert set(r["trajectory"]["phase"]) == {"stance", "flight"}


def test_seyfarth_runner_completes_24_steps(cli, tmp_path):
    r = hopsim.simulate(str(SCENARIOS / "seyfarth2002.toml"))
    assert r["summary"]["outcome"] == "completed"
    assert len(r["steps"]["step"]) == 24
    assert abs(r["steps"]["apex_height_m"][-1] - 0.9403) < 1e-3


def test_text_and_dict_give_the_file_result():
    path = SCENARIOS / "seyfarth2002.toml"
    from_file = hopsim.simulate(path)
    from_text = hopsim.simulate(path.read_text())
    from_dict = hopsim.simulate(SEYFARTH)
    assert from_text["summary"] == from_file["summary"] == from_dict["summary"]
    assert same(from_dict["trajectory"]["y_m"], from_file["trajectory"]["y_m"])


def test_dynamics_override(cli, tmp_path):
    summary, _, _ = cli_run(cli, tmp_path, SCENARIOS / "seyfarth2002.toml", "--dynamics", "geyer")
    r = hopsim.simulate(SCENARIOS / "seyfarth2002.toml", dynamics="geyer")
    assert r["summary"] == summary and summary["dynamics"] == "geyer"


def test_a_fall_is_data(cli, tmp_path):
    soft = dict(SEYFARTH, name="soft", leg={"k_kn_per_m": 5.0, "alpha0_deg": 68.0})
    r = hopsim.simulate(soft)
    assert r["summary"]["outcome"] != "completed" and r["summary"]["failed_step"] >= 1
    path = tmp_path / "soft.toml"
    path.write_text(hopsim.to_toml(soft))
    summary, _, _ = cli_run(cli, tmp_path, path)
    assert r["summary"] == summary


def test_load_scenario_is_the_command_lines_setting(cli):
    s = hopsim.load_scenario(SCENARIOS / "seyfarth2002.toml")
    fp = cli.json("fixed-points", SCENARIOS / "seyfarth2002.toml", "--json")
    assert (s["K"], s["alpha_rad"], s["energy"]) == (fp["K"], fp["alpha_rad"], fp["energy"])
    assert s["name"] == "seyfarth2002" and s["steps"] == 24 and s["dynamics"] == "numerical"
    assert s["body"] == {"mass_kg": 80.0, "leg_length_m": 1.0, "gravity_m_s2": 9.81}
    assert s["start"] == {"apex_height_m": 1.0, "apex_speed_m_s": 5.0}
    assert s["stiffness_source"] == "given" and s["k_kn_per_m"] == 20.0
    g = s["stability"]
    assert g["K"].shape == (46,) and g["alpha_rad"].shape == (31,)
    assert g["k_kn_per_m"][0] == 5.0 and g["alpha0_deg"][-1] == 80.0
    assert (g["steps"], g["criterion"]) == (24, "both")


def test_symmetric_stiffness_is_solved():
    s = hopsim.load_scenario(SCENARIOS / "mcmahon_cheng.toml")
    assert s["stiffness_source"].startswith("symmetric")
    r = hopsim.solve(s["touchdown_vx"], s["touchdown_vy"], s["alpha_rad"])
    assert abs(s["K"] - r["k_star"]) < 1e-12 * r["k_star"]


BAD = [
    ("mass_kg = 80.0", "mass_kg = -1"),
    ("k_kn_per_m = 20.0", "k_kn_per_m = 20.0\nK = 25.0"),
    ("steps = 24\n", "steps = 24\nstep = 3\n"),
    ("alpha0_deg = 68.0", "alpha0_deg = 95.0"),
    ('name = "seyfarth2002"', 'name = "a/b"'),
    ("[body]", "[body"),
    ("apex_height_m = 1.0", "apex_height_m = 0.5"),
]


@pytest.mark.parametrize("old, new", BAD)
def test_bad_scenario_gives_the_command_line_message(cli, tmp_path, old, new):
    text = (SCENARIOS / "seyfarth2002.toml").read_text()
    assert old in text
    path = tmp_path / "bad.toml"
    path.write_text(text.replace(old, new, 1))
    expected = cli.error("run", path, "--out", tmp_path, "--no-plots")
    assert expected.startswith(f"{path}: ")
    for f in (hopsim.simulate, hopsim.load_scenario):
        with pytest.raises(ValueError) as e:
            f(path)
        assert str(e.value) == expected
    # TOML text names its source as given.
    with pytest.raises(ValueError) as e:
        hopsim.simulate(path.read_text(), source="run.toml")
    assert str(e.value) == expected.replace(str(path), "run.toml")


def test_missing_file_and_bad_arguments(cli, tmp_path):
    missing = tmp_path / "none.toml"
    expected = cli.error("run", missing, "--out", tmp_path)
    with pytest.raises(ValueError) as e:
        hopsim.simulate(missing)
    assert str(e.value) == expected
    with pytest.raises(ValueError, match="^<dict>: body.mass_kg: expected a positive finite number of kilograms, got -1"):
        hopsim.simulate(dict(SEYFARTH, body={"mass_kg": -1, "leg_length_m": 1.0}))
    with pytest.raises(ValueError, match="^scenario: expected a path, TOML text or a dict, got int"):
        hopsim.simulate(3)
    with pytest.raises(ValueError, match="^dynamics: unknown dynamics 'x'"):
        hopsim.simulate(SEYFARTH, dynamics="x")
    with pytest.raises(ValueError, match="cannot write a value of type"):
        hopsim.simulate(dict(SEYFARTH, description=object()))


def test_to_toml_writes_what_a_file_holds():
    text = hopsim.to_toml({"name": 'a "b"', "x": {"n": 1, "f": 1e-10, "t": True, "s": [1, 2]},
                           "y": {"z": {"w": 2.5}}})
    assert text == ('name = "a \\"b\\""\n\n[x]\nn = 1\nf = 1e-10\nt = true\ns = [1, 2]\n\n'
                    "[y.z]\nw = 2.5\n")
