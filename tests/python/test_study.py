"""The study runner (cooperrider_bogie.study): a study on a two-worker LocalCluster equals the
same samples run serially; a worker killed mid-study loses no sample; resuming computes
only what is missing; a failing sample is recorded and does not stop the study; a
malformed SPEC is a clear error naming the field."""

import csv
import hashlib
import os
import pathlib
import subprocess
import sys

import numpy as np
import pytest

from cooperrider_bogie.cli_args import REFUSED_STATUS
from conftest import ROOT
from cooperrider_bogie.study.cli import connect


@pytest.fixture(scope="module")
def study(fmu_path):
    # fmu_path has built target/release/bogie; the runner ships dist/'s FMU to workers.
    subprocess.run([str(ROOT / "scripts" / "build-fmu")], check=True, capture_output=True)
    from cooperrider_bogie import study
    return study


@pytest.fixture(scope="module")
def cluster():
    from distributed import Client, LocalCluster
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0") as c:
        with Client(c) as client:
            yield c, client


V_H_SPEC = {
    "name": "test_v_H",
    "quantities": ["v_H", "hunting_frequency"],
    "samples": 16,  # Saltelli: 16 * (2 + 2) = 64 runs, enough to tell the indices apart
    "seed": 3,
    "design": {"method": "sobol"},
    "parameters": {"k2": {"range": [3.2e6, 4.0e6]}, "k1": {"range": [1.6e6, 2.0e6]}},
}


def rows_of(out):
    with open(out / "results.csv", newline="") as f:
        return sorted(csv.DictReader(f), key=lambda r: int(r["sample"]))


def values(rows, quantities):
    return [(int(r["sample"]), *(r[q] for q in quantities), r["error"]) for r in rows]


def test_two_workers_give_the_serial_results_and_the_sobol_indices(study, cluster, tmp_path):
    spec = study.validate_spec(V_H_SPEC)
    _, client = cluster
    assert study.run_study(spec, tmp_path / "serial", client=None, progress=False) == 64
    assert study.run_study(spec, tmp_path / "dask", client=client, progress=False) == 64
    serial, dask = rows_of(tmp_path / "serial"), rows_of(tmp_path / "dask")
    assert values(serial, spec["quantities"]) == values(dask, spec["quantities"])
    assert [r["sample"] for r in dask] == [str(k) for k in range(64)]
    sha = hashlib.sha256((ROOT / "resources" / "rsgeo.dat").read_bytes()).hexdigest()
    assert all(r["table_sha256"] == sha and r["version"] == study.VERSION and not r["error"] for r in dask)
    # The samples are the design's, and v_H follows k2 (the yaw restraint raises it).
    matrix = study.design_matrix(spec)
    for r in dask:
        assert float(r["k2"]) == matrix[int(r["sample"])][0]
    summary = study.summarise(spec, tmp_path / "dask")
    v_h = summary["quantities"]["v_H"]
    assert 50 < v_h["mean"] < 62 and v_h["count"] == 64
    # v_H is the linear analysis: k2 (the wheelsets' yaw restraint) moves it by about
    # 2 m/s over this range, k1 (lateral) hardly at all, so k2 carries the variance.
    sobol = v_h["sobol"]
    assert sobol["k2"]["ST"] > 0.8 and sobol["k1"]["ST"] < 0.05, sobol
    for name in ("histogram_v_H.png", "scatter_v_H.png", "sobol_v_H.png", "summary.json"):
        assert (tmp_path / "dask" / name).stat().st_size > 0, name


def test_resume_computes_only_the_missing_samples(study, cluster, tmp_path):
    spec = study.validate_spec(V_H_SPEC)
    _, client = cluster
    out = tmp_path / "resumed"
    assert study.run_study(spec, out, client=client, limit=5, progress=False) == 5
    assert len(rows_of(out)) == 5
    assert study.run_study(spec, out, client=client, progress=False) == 59
    assert study.run_study(spec, out, client=client, progress=False) == 0
    rows = rows_of(out)
    assert [int(r["sample"]) for r in rows] == list(range(64))
    study.run_study(spec, tmp_path / "whole", client=None, progress=False)
    assert values(rows, spec["quantities"]) == values(rows_of(tmp_path / "whole"), spec["quantities"])
    # A results file of another SPEC is refused, not mixed.
    other = study.validate_spec({**V_H_SPEC, "seed": 4})
    with pytest.raises(study.SpecError, match="another version of the SPEC"):
        study.run_study(other, out, client=client, progress=False)


def test_failing_samples_are_recorded_and_the_study_goes_on(study, cluster, tmp_path):
    spec = study.validate_spec({
        "name": "test_failures", "quantities": ["v_H"], "samples": 12, "seed": 5,
        "design": {"method": "latin_hypercube"},
        "parameters": {"nu": {"range": [0.3, 0.7]}},  # nu >= 0.5 is not a solid
    })
    _, client = cluster
    assert study.run_study(spec, tmp_path, client=client, progress=False) == 12
    rows = rows_of(tmp_path)
    failed = [r for r in rows if r["error"]]
    passed = [r for r in rows if not r["error"]]
    assert failed and passed
    for r in failed:
        assert float(r["nu"]) >= 0.5 and "must lie in (0, 0.5)" in r["error"], r
        assert r["v_H"] == ""
    for r in passed:
        assert float(r["nu"]) < 0.5 and float(r["v_H"]) > 0
    summary = study.summarise(spec, tmp_path)
    assert len(summary["failed"]) == len(failed)
    assert summary["quantities"]["v_H"]["count"] == len(passed)


def test_a_sample_whose_analysis_fails_in_part_keeps_the_parts_that_worked(study, cluster, tmp_path):
    # On the project's table cut to |y| <= 6.5 mm the hunting motion leaves the table
    # wherever the v_C sweep may start: v_C fails, v_H and v_S do not.
    table = tmp_path / "narrow.dat"
    table.write_text("".join(
        line for line in (ROOT / "resources" / "rsgeo.dat").read_text().splitlines(keepends=True)
        if not line.split() or not _is_number(line.split()[0]) or abs(float(line.split()[0])) <= 0.0065 + 1e-12))
    spec = study.validate_spec({
        "name": "test_partial", "quantities": ["v_H", "v_S", "v_C"], "samples": 2, "seed": 1,
        "table": str(table), "design": {"method": "latin_hypercube"},
        "parameters": {"D2": {"range": [29.19e3, 29.21e3]}},
    })
    _, client = cluster
    assert study.run_study(spec, tmp_path / "out", client=client, progress=False) == 2
    rows = rows_of(tmp_path / "out")
    for r in rows:
        assert abs(float(r["v_H"]) - 56.42) < 0.05 and float(r["v_S"]) > float(r["v_H"]), r
        assert r["v_C"] == "" and r["error"].startswith("v_C: the motion leaves the contact table"), r
    summary = study.summarise(spec, tmp_path / "out")
    counts = {q: summary["quantities"][q]["count"] for q in spec["quantities"]}
    assert counts == {"v_H": 2, "v_S": 2, "v_C": 0}
    assert len(summary["failed"]) == 2


def test_samples_at_extreme_parameters_end_with_their_reason(study, cluster, tmp_path):
    # k1 = 1e29..1e30 N/m (typing errors for 1e3 kN/m): the analysis used to report
    # v_H = 20.00 m/s from rounding, and its time-domain runs crawled at femtosecond
    # steps for ever. Each sample now ends with the linearisation's own reason, long
    # before the sample_timeout.
    spec = study.validate_spec({
        "name": "test_extreme", "quantities": ["v_H", "v_C"], "samples": 2, "seed": 2,
        "design": {"method": "latin_hypercube"}, "sample_timeout": 300,
        "parameters": {"k1": {"range": [1e29, 1e30]}},
    })
    _, client = cluster
    assert study.run_study(spec, tmp_path, client=client, progress=False) == 2
    for r in rows_of(tmp_path):
        assert r["v_H"] == "" and r["v_C"] == "", r
        assert r["error"].startswith("bogie: error: the linearisation does not resolve v_H"), r


def test_a_sample_beyond_the_sample_timeout_is_recorded_and_the_study_goes_on(study, tmp_path):
    # A whole `bogie stability` takes seconds; 0.2 s is not enough for any sample.
    spec = study.validate_spec({
        "name": "test_timeout", "quantities": ["v_S"], "samples": 2, "seed": 2,
        "design": {"method": "latin_hypercube"}, "sample_timeout": 0.2,
        "parameters": {"k2": {"range": [3.5e6, 3.7e6]}},
    })
    assert study.run_study(spec, tmp_path, client=None, progress=False) == 2
    rows = rows_of(tmp_path)
    assert [int(r["sample"]) for r in rows] == [0, 1]
    for r in rows:
        assert r["error"] == "bogie stability did not finish within the sample_timeout of 0.2 s", r
        assert r["v_S"] == "", r
    # The limit decides only whether a sample finishes: it is not part of the SPEC's
    # identity, so the study resumes under another limit (here computing nothing new).
    longer = {**spec, "sample_timeout": 600.0}
    assert study.spec_hash(longer) == study.spec_hash(spec)
    assert study.run_study(longer, tmp_path, client=None, progress=False) == 0


def _is_number(text):
    try:
        float(text)
        return True
    except ValueError:
        return False


def test_a_killed_worker_loses_no_sample(study, tmp_path):
    from distributed import Client, LocalCluster
    spec = study.validate_spec({
        "name": "test_kill", "quantities": ["amplitude", "max_Y_over_Q"], "samples": 6, "seed": 2,
        "speed": 60.0, "duration": 2.0, "design": {"method": "latin_hypercube"},
        "parameters": {"D2": {"range": [26e3, 32e3]}},
    })
    killed = []
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0") as c:
        with Client(c) as client:
            before = set(client.scheduler_info()["workers"])

            def kill_one(outcome):
                if not killed:
                    # Kill a worker process while it works on the next sample.
                    victim = sorted(client.scheduler_info()["workers"])[0]

                    async def die():  # without waiting for an answer that never comes
                        os._exit(1)

                    client.run(die, workers=[victim], wait=False)
                    killed.append(victim)

            computed = study.run_study(spec, tmp_path / "dask", client=client, on_result=kill_one, progress=False)
            client.wait_for_workers(2, timeout=60)
            after = set(client.scheduler_info()["workers"])
    assert killed and killed[0] not in after and after != before, (before, after)
    assert computed == 6
    rows = rows_of(tmp_path / "dask")
    assert [int(r["sample"]) for r in rows] == list(range(6)) and not any(r["error"] for r in rows)
    study.run_study(spec, tmp_path / "serial", client=None, progress=False)
    quantities = spec["quantities"]
    assert values(rows, quantities) == values(rows_of(tmp_path / "serial"), quantities)
    # At 60 m/s on the project's table the bogie hunts off the flanges (docs/stability.md).
    amplitudes = np.array([float(r["amplitude"]) for r in rows])
    assert np.all(amplitudes > 1e-4) and np.all(amplitudes < 5e-3), amplitudes


@pytest.mark.parametrize("change, field", [
    ({"quantities": None}, "quantities: a non-empty list is required"),
    ({"quantities": ["v_X"]}, "quantities: unknown quantity 'v_X'"),
    ({"samples": 0}, "samples: 0 must be a positive integer"),
    ({"design": {"method": "random"}}, "design.method: 'random' is not one of"),
    ({"design": {"method": "sobol", "level": 3}}, "design.level: unknown field"),
    ({"parameters": {"k1": {"range": [2e6, 1e6]}}}, "parameters.k1.range: low 2000000.0 must be below high"),
    ({"parameters": {"k1": {"range": [1e6]}}}, "parameters.k1.range: [low, high] is required"),
    ({"parameters": {"k1": {"distribution": "normal", "mean": 1.8e6}}}, "parameters.k1.std: None is not a finite number"),
    ({"parameters": {"k1": {"distribution": "cauchy"}}}, "parameters.k1.distribution: 'cauchy' is not one of"),
    ({"design": {"method": "full_factorial"}, "parameters": {"k1": {"distribution": "normal", "mean": 1.8e6, "std": 1e5}}},
     "parameters.k1.distribution: a full factorial design needs ranges"),
    ({"table": "/no/such/table.dat"}, "table: /no/such/table.dat does not exist"),
    ({"speeds": 3}, "speeds: unknown field"),
    ({"tables": [str(ROOT / "resources" / "rsgeo.dat")], "table": str(ROOT / "resources" / "rsgeo.dat")},
     "tables: give either table (one) or tables (a list), not both"),
    ({"tables": []}, "tables: a non-empty list of contact table paths is required"),
    ({"tables": [str(ROOT / "resources" / "rsgeo.dat"), "/no/such.dat"]}, "tables[1]: /no/such.dat does not exist"),
    ({"tables": [str(ROOT / "resources" / "rsgeo.dat")] * 2}, "tables: a table is listed twice"),
    ({"sample_timeout": 0}, "sample_timeout: 0.0 s must be > 0"),
    ({"sample_timeout": "never"}, "sample_timeout: 'never' is not a finite number"),
    ({"seed": -1}, "seed: -1 must be an integer >= 0"),
    ({"quantities": ["amplitude"], "duration": 1e12},
     "duration: 1e+12 s of a sample's run, sampled every 1 ms: 1e+15 samples of 6 values need at least"),
    ({"name": "../elsewhere"}, "name: '../elsewhere' must be a plain folder name"),
    ({"name": ["v_H"]}, "name: ['v_H'] must be a plain folder name"),
    ({"samples": 10**20}, "samples: the sobol design would have 4e+20 samples (N·(D+2) with "
                          "N = 100000000000000000000, D = 2); a study has at most 10,000,000"),
    ({"design": {"method": "full_factorial", "levels": 10_001}},
     "design.levels: the full_factorial design would have 1e+08 samples (levels^D with 10001 levels, D = 2)"),
])
def test_a_malformed_spec_names_the_field(study, change, field):
    raw = {**V_H_SPEC, **change}
    raw = {k: v for k, v in raw.items() if v is not None}
    with pytest.raises(study.SpecError) as e:
        study.validate_spec(raw)
    assert field in str(e.value), str(e.value)


@pytest.mark.parametrize("design", [{"method": "sobol"}, {"method": "sobol", "second_order": True},
                                    {"method": "morris", "levels": 4}, {"method": "latin_hypercube"},
                                    {"method": "full_factorial", "levels": 3}])
def test_the_design_size_checked_is_the_designs(study, design):
    """The size the SPEC is refused by is the one the design would have."""
    spec = study.validate_spec({**V_H_SPEC, "samples": 8, "design": design,
                                "parameters": {**V_H_SPEC["parameters"], "mu": {"range": [0.1, 0.2]}}})
    rows, rule = study.design_size(spec)
    assert len(study.design_matrix(spec)) == rows, rule


def test_a_spec_that_is_not_utf8_or_no_file_is_refused_by_name(study, tmp_path):
    bad = tmp_path / "latin1.toml"
    bad.write_bytes(b'quantities = ["v_H"]\nname = "\xe9t\xe9"\n')
    with pytest.raises(study.SpecError) as e:
        study.read_spec(bad)
    assert str(e.value) == f"{bad}: line 2: is not UTF-8 text: byte 0xe9 at column 9 is not valid UTF-8"
    for device in ("/dev/zero", tmp_path):
        with pytest.raises(study.SpecError) as e:
            study.read_spec(device)
        assert str(e.value) == f"{device}: cannot be read: it is not a regular file"


@pytest.mark.parametrize("quantity, message", [
    ("v_H", "parameters: --set muu=0.15: unknown parameter 'muu' (did you mean mu"),
    ("amplitude", "parameters.muu: the FMU has no Real parameter or input 'muu' (did you mean mu"),
])
def test_a_misspelt_parameter_fails_the_study_before_any_sample(study, tmp_path, quantity, message):
    """Asked of what would run the samples (bogie's --set, the FMU), before the results
    folder exists: not 'unknown parameter' recorded in every sample."""
    spec = study.validate_spec({**V_H_SPEC, "quantities": [quantity], "samples": 1,
                                "design": {"method": "full_factorial", "levels": 2},
                                "parameters": {"muu": {"range": [0.15, 0.16]}}})
    with pytest.raises(study.SpecError) as e:
        study.run_study(spec, tmp_path / "out", client=None, progress=False)
    assert str(e.value).startswith(message), str(e.value)
    assert not (tmp_path / "out").exists()


def test_the_command_line_reports_a_spec_error_and_runs_a_yaml_spec(study, tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text('name = "x"\nquantities = ["v_H"]\nsamples = 2\n[design]\nmethod = "sobol"\n'
                   '[parameters.k1]\nrange = [2, 1]\n')
    run = subprocess.run([sys.executable, "-m", "cooperrider_bogie.study.cli", str(bad)],
                         capture_output=True, text=True)
    assert run.returncode != 0
    assert "study: error: parameters.k1.range: low 2.0 must be below high 1.0" in run.stderr, run.stderr
    good = tmp_path / "grid.yaml"
    good.write_text("name: grid\nquantities: [v_H]\nsamples: 1\ndesign: {method: full_factorial, levels: 3}\n"
                    "parameters:\n  k2: {range: [3.0e6, 4.0e6]}\n")
    run = subprocess.run([sys.executable, "-m", "cooperrider_bogie.study.cli", str(good), "--workers", "0",
                          "--out", str(tmp_path / "grid")], capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    assert "3 samples computed" in run.stdout and "3 of 3 finished, 0 failed" in run.stdout, run.stdout
    rows = rows_of(tmp_path / "grid")
    assert [float(r["k2"]) for r in rows] == [3.0e6, 3.5e6, 4.0e6]
    v_h = [float(r["v_H"]) for r in rows]
    assert v_h[0] < v_h[1] < v_h[2], v_h


def test_a_list_of_tables_runs_the_design_on_each_in_its_own_folder(study, tmp_path):
    # The project's table and the same cut to |y| <= 6.5 mm: v_H is the linearisation
    # about the centred running, which the cut leaves alone; the tables' SHA-256 differ.
    narrow = tmp_path / "narrow.dat"
    narrow.write_text("".join(
        line for line in (ROOT / "resources" / "rsgeo.dat").read_text().splitlines(keepends=True)
        if not line.split() or not _is_number(line.split()[0]) or abs(float(line.split()[0])) <= 0.0065 + 1e-12))
    spec = tmp_path / "two.toml"
    spec.write_text(f'name = "two"\nquantities = ["v_H"]\nsamples = 1\n'
                    f'tables = ["{ROOT / "resources" / "rsgeo.dat"}", "narrow.dat"]\n'
                    '[design]\nmethod = "full_factorial"\nlevels = 2\n[parameters.k2]\nrange = [3.3e6, 4.0e6]\n')
    run = subprocess.run([sys.executable, "-m", "cooperrider_bogie.study.cli", str(spec), "--workers", "0",
                          "--out", str(tmp_path / "two")], capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    assert "4 samples computed" in run.stdout, run.stdout
    assert "2 of 2 finished, 0 failed on rsgeo.dat" in run.stdout and "2 of 2 finished, 0 failed on narrow.dat" in run.stdout
    whole, cut = rows_of(tmp_path / "two" / "rsgeo"), rows_of(tmp_path / "two" / "narrow")
    sha = lambda p: hashlib.sha256(p.read_bytes()).hexdigest()
    assert {r["table_sha256"] for r in whole} == {sha(ROOT / "resources" / "rsgeo.dat")}
    assert {r["table_sha256"] for r in cut} == {sha(narrow)}
    assert [r["k2"] for r in whole] == [r["k2"] for r in cut] == ["3300000.0", "4000000.0"]
    for a, b in zip(whole, cut):
        assert abs(float(a["v_H"]) - float(b["v_H"])) < 1e-6 * float(a["v_H"]), (a, b)
    assert float(whole[0]["v_H"]) < float(whole[1]["v_H"])
    for folder in ("rsgeo", "narrow"):
        assert (tmp_path / "two" / folder / "summary.json").is_file()


@pytest.mark.parametrize("path", sorted((ROOT / "studies").glob("*.toml")), ids=lambda p: p.name)
def test_the_shipped_specs_are_valid(study, path, tmp_path):
    text = path.read_text()
    if "shared/data/reference" in text and not (ROOT.parent / "shared" / "data" / "reference").is_dir():
        # The design and the ranges need no table: check them with the project's in its
        # place (the third-party table itself is absent here).
        text = "\n".join(f'table = "{ROOT / "resources" / "rsgeo.dat"}"' if line.startswith("table =")
                         else line for line in text.splitlines())
        path = tmp_path / path.name
        path.write_text(text)
    spec = study.read_spec(path)
    matrix = study.design_matrix(spec)
    assert matrix.shape[1] == len(spec["parameters"])
    # ±10 % of the spec's defaults: each range is centred on the default.
    import json
    defaults = json.loads(subprocess.run(
        [str(ROOT / "target" / "release" / "bogie"), "stability", "--linear-only", "--json"],
        capture_output=True, text=True, check=True).stdout)["parameters"]
    for name, p in spec["parameters"].items():
        low, high = p["bounds"]
        assert abs((low + high) / 2 / defaults[name] - 1) < 1e-3, (name, low, high)


def test_an_existing_cluster_by_address_needs_no_checkout_on_the_workers(study, tmp_path):
    """`--scheduler tcp://HOST:PORT`: a scheduler and two workers started on their own
    (loopback only), the workers in an empty folder with no checkout and unable to
    import the project's package (a remote machine has neither); what they need comes
    from the client, the sample's functions by value."""
    import json
    import time
    dask = pathlib.Path(sys.executable).parent / "dask"
    scheduler_file = tmp_path / "scheduler.json"
    empty = tmp_path / "worker-home"
    empty.mkdir()
    # Imported by each worker before it starts: the venv's editable install of the
    # package is refused to it, as on a machine without the project.
    without_project = tmp_path / "without_project.py"
    without_project.write_text(
        "import sys\n"
        "class NoProject:\n"
        "    def find_spec(self, name, path=None, target=None):\n"
        "        if name.split('.')[0] == 'cooperrider_bogie':\n"
        "            raise ModuleNotFoundError(f'no module named {name!r} on this worker')\n"
        "sys.meta_path.insert(0, NoProject())\n")
    processes = [subprocess.Popen([str(dask), "scheduler", "--host", "127.0.0.1", "--port", "0",
                                   "--no-dashboard", "--scheduler-file", str(scheduler_file)],
                                  cwd=empty, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)]
    try:
        deadline = time.monotonic() + 60
        while not scheduler_file.is_file() and time.monotonic() < deadline:
            time.sleep(0.2)
        address = json.loads(scheduler_file.read_text())["address"]
        assert address.startswith("tcp://127.0.0.1:"), address
        processes.append(subprocess.Popen(
            [str(dask), "worker", address, "--nworkers", "2", "--nthreads", "1", "--no-dashboard",
             "--local-directory", str(empty), "--preload", str(without_project)],
            cwd=empty, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
        from distributed import Client
        with Client(address, timeout=60) as client:
            client.wait_for_workers(2, timeout=60)
            homes = set(client.run(os.getcwd).values())

            def package_importable():
                import importlib.util
                try:
                    return importlib.util.find_spec("cooperrider_bogie") is not None
                except ModuleNotFoundError:
                    return False
            importable = set(client.run(package_importable).values())
        assert homes == {str(empty)}, homes
        assert importable == {False}, importable
        spec_path = tmp_path / "spec.toml"
        spec_path.write_text('name = "remote"\nquantities = ["v_H"]\nsamples = 4\nseed = 9\n'
                             '[design]\nmethod = "latin_hypercube"\n[parameters.k2]\nrange = [3.3e6, 4.0e6]\n')
        run = subprocess.run([sys.executable, "-m", "cooperrider_bogie.study.cli", str(spec_path),
                              "--scheduler", address, "--out", str(tmp_path / "remote")],
                             capture_output=True, text=True, timeout=300)
        assert run.returncode == 0, run.stderr
        assert "4 of 4 finished, 0 failed" in run.stdout, run.stdout
    finally:
        for p in reversed(processes):
            p.terminate()
        for p in reversed(processes):
            try:
                p.wait(timeout=30)
            except subprocess.TimeoutExpired:
                p.kill()
    spec = study.read_spec(spec_path)
    study.run_study(spec, tmp_path / "serial", client=None, progress=False)
    assert values(rows_of(tmp_path / "remote"), ["v_H"]) == values(rows_of(tmp_path / "serial"), ["v_H"])


def test_a_scheduler_that_is_no_address_or_does_not_answer_is_named(study):
    # Both ended in distributed's traceback, the second after 30 s.
    import dask
    with pytest.raises(study.SpecError) as e:
        connect("nonsense")
    assert str(e.value) == ("--scheduler 'nonsense' is not a Dask address tcp://HOST:PORT "
                            "(missing port number in address 'nonsense')")
    import socket
    with socket.socket() as s:  # a port nothing listens on
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    with dask.config.set({"distributed.comm.timeouts.connect": "1s"}):
        with pytest.raises(study.SpecError) as e:
            connect(f"tcp://127.0.0.1:{port}")
    assert str(e.value).startswith(f"--scheduler tcp://127.0.0.1:{port}: no Dask scheduler answered ("), e.value


def test_a_table_the_engine_refuses_fails_the_study_before_any_sample(study, tmp_path):
    # Each sample failed with the table's error, after the table had been shipped to
    # every worker; with a list of tables, the second's fault came after the first's study.
    damaged = tmp_path / "damaged.dat"
    lines = (ROOT / "resources" / "rsgeo.dat").read_text().splitlines(keepends=True)
    del lines[1760]
    damaged.write_text("".join(lines))
    spec = study.validate_spec({**V_H_SPEC, "table": str(damaged)})
    with pytest.raises(study.SpecError) as e:
        study.run_study(spec, tmp_path / "out", client=None, progress=False)
    assert str(e.value).startswith(f"table: contact table {damaged}: line 1761: "), e.value
    assert not (tmp_path / "out").exists()
    listed = tmp_path / "listed.toml"
    listed.write_text('name = "listed"\nquantities = ["v_H"]\nsamples = 2\n'
                      f'tables = ["{ROOT / "resources" / "rsgeo.dat"}", "{damaged}"]\n'
                      '[design]\nmethod = "full_factorial"\nlevels = 2\n[parameters.k2]\nrange = [3.0e6, 4.0e6]\n')
    run = subprocess.run([sys.executable, "-m", "cooperrider_bogie.study.cli", str(listed), "--workers", "0",
                          "--out", str(tmp_path / "listed")], capture_output=True, text=True, timeout=120)
    assert run.returncode == REFUSED_STATUS, run.stderr
    assert f"study: error: table: contact table {damaged}: line 1761: " in run.stderr, run.stderr
    assert not (tmp_path / "listed").exists(), "the first table's study ran"


def test_a_killed_worker_leaves_no_bogie_running(study, tmp_path):
    """A sample's `bogie` ends with the worker that started it: after `kill -9` of the
    worker (or a study's cluster closed by Ctrl-C) it ran on, orphaned, until its sample
    ended, up to sample_timeout. Run in a child process that reaps the orphans
    (PR_SET_CHILD_SUBREAPER), so that it can wait for the bogie the killed worker left."""
    import textwrap
    script = textwrap.dedent(f"""
        import ctypes, os, signal, subprocess, sys, time
        assert ctypes.CDLL(None, use_errno=True).prctl(36, 1, 0, 0, 0) == 0  # PR_SET_CHILD_SUBREAPER
        worker = subprocess.Popen([sys.executable, "-c",
            "from cooperrider_bogie.study.worker import run_bogie; "
            "run_bogie({str(ROOT / 'target' / 'release' / 'bogie')!r}, "
            "['simulate', '--t-end', '1e5', '--out', '/dev/null'], 600)"])
        deadline = time.monotonic() + 60
        bogie = None
        while bogie is None and time.monotonic() < deadline:
            for entry in os.listdir("/proc"):
                if entry.isdigit():
                    try:
                        stat = open(f"/proc/{{entry}}/stat").read()
                    except OSError:
                        continue
                    if int(stat.rsplit(")", 1)[1].split()[1]) == worker.pid and "(bogie)" in stat:
                        bogie = int(entry)
            time.sleep(0.05)
        assert bogie is not None, "the worker started no bogie"
        worker.kill()
        worker.wait()
        deadline = time.monotonic() + 10
        while time.monotonic() < deadline:
            pid, status = os.waitpid(bogie, os.WNOHANG)
            if pid == bogie:
                print("ended by", os.WTERMSIG(status) if os.WIFSIGNALED(status) else status)
                sys.exit(0)
            time.sleep(0.05)
        os.kill(bogie, signal.SIGKILL)
        os.waitpid(bogie, 0)
        print("bogie outlived its worker")
        sys.exit(1)
        """)
    run = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=120)
    assert run.returncode == 0, run.stdout + run.stderr
    assert run.stdout.strip() == f"ended by {int(__import__('signal').SIGTERM)}", run.stdout


def test_the_command_refuses_what_it_would_ignore_or_find_late(study, tmp_path):
    """--workers beside --scheduler was ignored; a misspelt parameter was found after the
    local cluster had started; --limit 0 (only the summary) started a cluster and drew
    empty plots."""
    spec = tmp_path / "spec.toml"
    spec.write_text('name = "late"\nquantities = ["v_H"]\nsamples = 4\nseed = 1\n[design]\n'
                    'method = "latin_hypercube"\n[parameters.k7]\nrange = [1.0, 2.0]\n')
    command = [sys.executable, "-m", "cooperrider_bogie.study.cli", str(spec), "--out", str(tmp_path / "out")]
    run = subprocess.run(command + ["--workers", "2", "--scheduler", "tcp://127.0.0.1:1"],
                         capture_output=True, text=True, timeout=120)
    assert run.returncode == REFUSED_STATUS and "study: error: --workers is the local cluster's" in run.stderr, run.stderr
    run = subprocess.run(command + ["--workers", "2"], capture_output=True, text=True, timeout=120)
    assert run.returncode == REFUSED_STATUS, run.stderr
    assert "study: error: parameters: --set k7=" in run.stderr and "did you mean k1" in run.stderr, run.stderr
    assert "Dask dashboard" not in run.stderr, "a cluster started before the check"
    spec.write_text(spec.read_text().replace("k7", "k2").replace("[1.0, 2.0]", "[3.3e6, 4.0e6]"))
    run = subprocess.run(command + ["--workers", "2", "--limit", "0"], capture_output=True, text=True, timeout=120)
    assert run.returncode == 0, run.stderr
    assert "Dask dashboard" not in run.stderr and "0 samples computed" in run.stdout, run.stderr + run.stdout
    assert "0 of 4 finished" in run.stdout, run.stdout
    assert not list((tmp_path / "out").glob("*.png"))


def test_ctrl_c_of_a_study_prints_its_one_line_and_nothing_of_dask(study, tmp_path):
    """Ctrl-C while the samples run: the cluster's close cancels them, and each worker
    logged the cancellation (a WARNING of distributed.worker.state_machine) before the
    promised `study: interrupted`."""
    import signal
    import time
    spec = tmp_path / "spec.toml"
    spec.write_text('name = "slow"\nquantities = ["v_C"]\nsamples = 8\nseed = 3\n[design]\n'
                    'method = "latin_hypercube"\n[parameters.k2]\nrange = [3.3e6, 4.0e6]\n')
    run = subprocess.Popen([sys.executable, "-m", "cooperrider_bogie.study.cli", str(spec), "--workers", "1",
                            "--out", str(tmp_path / "out")], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                           text=True)
    try:
        deadline = time.monotonic() + 60
        while not list((tmp_path / "out").glob("results.csv")) and time.monotonic() < deadline:
            time.sleep(0.2)
        time.sleep(2)  # a sample is running
        run.send_signal(signal.SIGINT)
        _, stderr = run.communicate(timeout=120)
    finally:
        run.kill()
    assert run.returncode == 130, stderr
    lines = stderr.splitlines()
    assert lines[-1] == "study: interrupted" and lines[0].startswith("study: Dask dashboard "), stderr
    assert len(lines) == 2, stderr


def test_v_s_above_the_search_is_a_bound_not_a_failure(study, cluster, tmp_path):
    """A point of the v_C Morris study on the project's table where the settled cycle is
    symmetric up to 200 m/s: its v_S is recorded as a bound, v_C and the ramp as values,
    and the sample counts as finished, not failed."""
    point = {"k1": 1883766.6666666667, "k2": 3524466.6666666665, "k4": 188376.66666666666,
             "k6": 2981000.0, "D2": 32120.0, "D3": 550000.0}
    spec = study.validate_spec({
        "name": "test_bound", "quantities": ["v_C", "v_S", "v_H"], "samples": 1, "seed": 1,
        "design": {"method": "latin_hypercube"},
        "parameters": {n: {"range": [v, v * (1 + 1e-12)]} for n, v in point.items()},
    })
    _, client = cluster
    assert study.run_study(spec, tmp_path / "out", client=client, progress=False) == 1
    [row] = rows_of(tmp_path / "out")
    assert row["error"] == "" and row["v_S"] == "", row
    assert row["bounds"].startswith("v_S > 200 m/s"), row
    assert 20 < float(row["v_C"]) < 50 and abs(float(row["v_H"]) - 56.3) < 1.0, row
    summary = study.summarise(spec, tmp_path / "out")
    assert summary["failed"] == [] and [b["sample"] for b in summary["bounded"]] == [0]
