"""scripts/v-c-branches (docs/stability.md, "Two branches of v_C"): each point's report is
read from the cache when it is there, classified by where its search's cycle ended, and
plotted; the engine is not run for a cached point."""

import json

from cooperrider_bogie import v_c_branches as vc


def report(v_c, runs, v_h=56.4):
    return {"v_C": v_c, "v_H": v_h, "runs": {"v_C": runs}}


UPPER = report([45.82, 45.86], [[135.0, True, 6.5e-3], [50.0, True, 4.5e-4], [45.86, True, 3.1e-4],
                                [45.82, False, 5.4e-5]])
LOWER = report([24.78, 24.81], [[135.0, True, 6.5e-3], [45.6, True, 2.7e-4], [35.0, True, 5.7e-4],
                                [24.81, True, 5.1e-4], [24.78, False, 4e-5]])


def test_a_report_is_classified_by_where_its_cycle_ended():
    assert vc.branch(UPPER) == "upper" and vc.branch(LOWER) == "lower"
    assert vc.branch(report([35.0, 35.03], [])) == "middle"
    assert vc.branch({"v_C": None}) is None
    assert vc.v_c_bracket(UPPER) == (45.82, 45.86)
    assert vc.sweep(LOWER)[2] == (35.0, True, 5.7e-4)


def test_cached_points_are_read_not_run_and_plotted(tmp_path, monkeypatch):
    for (k, d), r in {(1.0, 1.0): UPPER, (1.005, 1.0): LOWER}.items():
        (tmp_path / vc.cache_name(k, d)).write_text(json.dumps(r))
    # Any engine run would fail: the cache must answer.
    monkeypatch.setattr(vc, "BOGIE", tmp_path / "no-engine")
    assert vc.analysis(1.005, 1.0, tmp_path) == LOWER
    out = tmp_path / "branches.png"
    monkeypatch.setattr("sys.argv", ["v-c-branches", "--points", "2", "--k2-range", "1.0", "1.005", "--d3", "1.0",
                                     "--cache", str(tmp_path), "--plot", str(out)])
    vc.main()
    assert out.stat().st_size > 10_000
