"""The running-safety figures of `bogie simulate` and `bogie assess` against an
independent computation: scipy's fourth-order Butterworth at 20 Hz and numpy's sliding
windows over the distance run, on the CSV of the published run's flange hunting."""

import csv
import subprocess

import numpy as np
import pytest

scipy_signal = pytest.importorskip("scipy.signal")


def notice_figure(stderr, label):
    """The number after `label ` in the run's running-safety notice."""
    line = next(l for l in stderr.splitlines() if l.startswith("bogie: notice: running safety"))
    return float(line.split(f"{label} ")[1].split(" ")[0])


def sliding(s, x, width):
    """Each full window's mean and rms about it, over the samples with s > s_end - width,
    as src/running_safety.rs takes them."""
    means, rms = [], []
    for i in range(len(s)):
        if s[i] - s[0] < width:
            continue
        j = np.searchsorted(s, s[i] - width, side="right")
        w = x[j:i + 1]
        m = w.mean()
        means.append(m)
        rms.append(np.sqrt(max((w * w).mean() - m * m, 0.0)))
    return np.array(means), np.array(rms)


def test_the_filtered_figures_are_scipys(bogie_cli, tmp_path):
    out = tmp_path / "hunting.csv"
    run = subprocess.run([bogie_cli, "simulate", "--t-end", "3", "--out", out],
                         capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stderr
    with open(out, newline="") as f:
        rows = list(csv.DictReader(f))
    t = np.array([float(r["time"]) for r in rows])
    v = np.array([float(r["V"]) for r in rows])
    s = np.concatenate([[0.0], np.cumsum(0.5 * np.diff(t) * (v[1:] + v[:-1]))])
    b, a = scipy_signal.butter(4, 20.0, fs=1000.0)
    largest_mean, largest_rms, largest_raw_rms = 0.0, 0.0, 0.0
    for wheelset in ("front", "rear"):
        x = np.array([float(r[f"{wheelset}.sum_Y"]) for r in rows])
        filtered = x[0] + scipy_signal.lfilter(b, a, x - x[0])
        means, _ = sliding(s, filtered, 2.0)
        _, rms = sliding(s, filtered, 100.0)
        _, raw_rms = sliding(s, x, 100.0)
        largest_mean = max(largest_mean, np.abs(means).max())
        largest_rms = max(largest_rms, rms.max())
        largest_raw_rms = max(largest_raw_rms, raw_rms.max())
    assert abs(notice_figure(run.stderr, "Σ Y (2 m mean)") - largest_mean * 1e-3) <= 0.006
    assert abs(notice_figure(run.stderr, "rms of Σ Y (100 m)") - largest_rms * 1e-3) <= 0.006
    # The flange impacts are mostly above 20 Hz: the filter takes most of the raw rms.
    assert largest_raw_rms > 2.0 * largest_rms


def test_assess_writes_its_table_and_plot(bogie_cli, tmp_path):
    cases = tmp_path / "cases.json"
    cases.write_text('{"cases": [{"name": "straight", "speed": 40, "length": 120},'
                     ' {"name": "curve", "speed": 25, "length": 120, "curve_radius": 600,'
                     ' "cant": 0.0733, "straight": 20, "transition": 40}]}')
    table, png = tmp_path / "assess.csv", tmp_path / "assess.png"
    run = subprocess.run([bogie_cli, "assess", "--cases", cases, "--out", table, "--plot", png],
                         capture_output=True, text=True, timeout=600)
    assert run.returncode == 0, run.stderr
    with open(table, newline="") as f:
        rows = list(csv.DictReader(f))
    assert [r["case"] for r in rows] == ["straight", "curve"]
    assert all(r["ending"] == "completed" and r["sum_Y_rms_100m_kN_exceeds"] == "0" for r in rows)
    assert float(rows[0]["sum_Y_2m_kN_limit"]) == pytest.approx(54.40, abs=0.005)
    assert png.stat().st_size > 10_000
