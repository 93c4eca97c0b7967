"""hopsim.solve: the paper's section 4 example and the command line's `solve --json`."""

import math

import pytest

import hopsim


def test_section_4_example():
    # Published: K* = 15.493, T* = 0.622 (V_X 1.60, V_Y 0.245, alpha 0.50); recomputed 15.49362.
    r = hopsim.solve(1.60, 0.245, 0.50)
    assert abs(r["k_star"] - 15.4936) < 1e-4
    assert abs(r["t_star"] - 0.6216) < 1e-4
    # The symmetric stance lifts off with the touchdown velocity mirrored.
    assert abs(r["lift_off_vx"] - 1.60) < 1e-8 and abs(r["lift_off_vy"] - 0.245) < 1e-8


@pytest.mark.parametrize("vx, vy, alpha", [(1.60, 0.245, 0.50), (1.0, 0.1, 0.1), (3.0, 0.2, 0.3)])
def test_same_as_the_command_line(cli, vx, vy, alpha):
    expected = cli.json("solve", "--vx", vx, "--vy", vy, "--alpha", alpha, "--json")
    assert hopsim.solve(vx, vy, alpha) == expected
    assert set(expected) >= {"k_star", "t_star", "k_tilde", "k_tilde_star", "t_c_tilde"}


def test_undefined_approximations_are_none(cli):
    # theta_d = V_X cos(alpha) - V_Y sin(alpha) <= alpha: (19) and (22) are undefined.
    vx, vy, alpha = 0.5, 0.2, 0.5
    assert vx * math.cos(alpha) - vy * math.sin(alpha) <= alpha
    r = hopsim.solve(vx, vy, alpha)
    assert r["t_c_tilde"] is None and r["k_tilde"] is None
    assert r == cli.json("solve", "--vx", vx, "--vy", vy, "--alpha", alpha, "--json")


def test_other_dynamics_have_their_own_k_star():
    num = hopsim.solve(1.60, 0.245, 0.50)["k_star"]
    geyer = hopsim.solve(1.60, 0.245, 0.50, dynamics="geyer")["k_star"]
    assert geyer != num and abs(geyer / num - 1) < 0.2


@pytest.mark.parametrize(
    "flag, args",
    [
        ("vx", (-1.0, 0.245, 0.5)),
        ("vy", (1.6, 0.0, 0.5)),
        ("alpha", (1.6, 0.245, 2.0)),
        ("vx", (float("nan"), 0.245, 0.5)),
    ],
)
def test_bad_input_gives_the_command_line_message(cli, flag, args):
    vx, vy, alpha = args
    expected = cli.error("solve", f"--vx={vx}", f"--vy={vy}", f"--alpha={alpha}")
    with pytest.raises(ValueError) as e:
        hopsim.solve(vx, vy, alpha)
    # The same message, naming the keyword argument where the command line names its flag.
    assert str(e.value) == expected.replace(f"--{flag}", flag)
    assert str(e.value).startswith(f"{flag}: expected")


def test_unknown_dynamics():
    with pytest.raises(ValueError, match=r"^dynamics: unknown dynamics 'bogus': expected numerical, "):
        hopsim.solve(1.6, 0.245, 0.5, dynamics="bogus")
    with pytest.raises(ValueError, match=r"^vx: expected a number, got 'fast'"):
        hopsim.solve("fast", 0.245, 0.5)
