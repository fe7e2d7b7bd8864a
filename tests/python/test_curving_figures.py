"""scripts/curving-figures' parts: the balancing cant, one case's row read from `bogie
curving --out`, and its line of the table; a reason where a case has no state or no
speed; the speeds read from `bogie stability --json`."""

import math

from cooperrider_bogie import curving_figures as cf
from conftest import PROJECT_TABLE


def test_the_balancing_cant_is_v2_over_g_r_and_at_most_0_2_rad():
    assert math.isclose(cf.balanced(30.0, 600.0), 900.0 / (9.81 * 600.0), rel_tol=1e-15)
    assert cf.balanced(60.0, 300.0) == 0.2


def test_a_cases_row_is_the_curving_state_and_its_line_shows_it(tmp_path, bogie_cli):
    state, why = cf.curving_row(PROJECT_TABLE, 30.0, 600.0, 0.1, tmp_path, bogie_cli)
    assert why is None
    # Outwards in a left curve, the outer (right) wheel the heavier.
    assert state["front.y"] < -1e-3
    assert state["front.right.Q"] > state["front.left.Q"]
    assert state["frame.kappa"] == 1.0 / 600.0
    row = {"radius": 600.0, "cant_label": "110 mm", "cant": 0.1, "state": state, "why": None,
           "v_H": (41.8, 5.85), "v_C": 40.123, "v_C_ramp": None,
           "why_not": {"v_C_ramp": "the hunting motion did not collapse during the ramp"}}
    line = cf.markdown([row], 30.0, "rsgeo.dat").splitlines()[-1]
    assert line.startswith(f"| 600 | 0.1000 (110 mm) | {state['front.y'] * 1e3:.3f} |")
    assert line.endswith("| 41.80 (5.85) | 40.12 | none: the hunting motion did not collapse during the ramp |")


def test_a_case_without_a_state_says_why(tmp_path, bogie_cli):
    state, why = cf.curving_row(PROJECT_TABLE, 30.0, 0.5, 0.0, tmp_path, bogie_cli)
    assert state is None
    assert "--curve-radius 0.5: must be finite and at least 1 m in size" in why
    speeds = cf.speeds(PROJECT_TABLE, 0.5, 0.0, True, bogie_cli)
    assert speeds["v_H"] is None and "--curve-radius 0.5" in speeds["why_not"]["v_H"], speeds
    row = {"radius": 0.5, "cant_label": "balanced", "cant": 0.0, "state": None, "why": why, **speeds}
    line = cf.markdown([row], 30.0, "rsgeo.dat").splitlines()[-1]
    assert "none: --curve-radius 0.5" in line and line.endswith("| — | — |"), line


def test_the_speeds_are_the_analysis_json_on_the_straight_and_on_a_curve(bogie_cli):
    straight = cf.speeds(PROJECT_TABLE, None, 0.0, True, bogie_cli)
    assert abs(straight["v_H"][0] - 56.42) < 0.01 and straight["v_C"] is None, straight
    curved = cf.speeds(PROJECT_TABLE, 600.0, 0.0733, True, bogie_cli)
    # About the curving state of a 600 m curve v_H is far below the straight's.
    assert curved["v_H"][0] < straight["v_H"][0] - 10.0, curved


def test_the_wagons_speeds_are_its_analysis_json_and_a_refusal_says_why(bogie_cli):
    # 600 m with the cant that balances 30 m/s: v_H about the wagon's curving state, and
    # no v_C, every start above it leaving the table (a second).
    found = cf.wagon_speeds(PROJECT_TABLE, 600.0, cf.balanced(30.0, 600.0), bogie_cli)
    assert 30.0 < found["v_H"] < 60.0 and 30.0 < found["bogie_v_H"] < 60.0, found
    for position in ("leading", "trailing"):
        assert found[f"v_C_{position}"] is None, found
        assert found["why_not"][f"v_C_{position}"].startswith(
            "the motion leaves the contact table at the start speeds 135, 130"), found
    refused = cf.wagon_speeds(PROJECT_TABLE, 0.5, 0.0, bogie_cli)
    assert refused["v_H"] is None and "--curve-radius 0.5" in refused["why_not"]["v_H"], refused
    row = {"radius": 600.0, "cant_label": "balanced", "cant": 0.1529,
           "v_H": 43.68, "bogie_v_H": 47.07, "v_C_leading": (85.0975, 3.38e-3),
           "v_C_trailing": None, "why_not": {"v_C_trailing": "no hunting cycle at the start speed 90 m/s"}}
    line = cf.wagon_markdown([row], 30.0, "rsgeo.dat").splitlines()[-1]
    assert line == ("| 600 | 0.1529 (balanced) | 43.68 | 47.07 | 85.10 (3.38 mm) "
                    "| none: no hunting cycle at the start speed 90 m/s |"), line
