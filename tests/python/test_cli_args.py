"""The scripts' argument parser (cooperrider_bogie.cli_args): a negative number in any form
float() reads is a value; everything else parses as argparse parses it."""

import math
import subprocess
import sys

import pytest

from cooperrider_bogie.cli_args import REFUSED_STATUS
from conftest import ROOT


@pytest.fixture
def parser():
    from cooperrider_bogie import cli_args
    p = cli_args.ArgumentParser(prog="t")
    p.add_argument("--speed", type=float)
    p.add_argument("--quiet", action="store_true")
    return p


@pytest.mark.parametrize("text, value", [
    ("-100", -100.0), ("-1.5", -1.5), ("-.5", -0.5), ("-1e2", -100.0), ("-1E-3", -1e-3),
    ("-2.5e+1", -25.0), ("-1_000", -1000.0), ("-inf", -math.inf), ("-Infinity", -math.inf),
])
def test_a_negative_number_in_any_form_is_a_value(parser, text, value):
    assert parser.parse_args(["--speed", text]).speed == value


def test_minus_nan_is_a_value_too(parser):
    # The FMU's own check then names it: "must be finite".
    assert math.isnan(parser.parse_args(["--speed", "-nan"]).speed)


def test_options_and_bad_values_are_still_refused(parser, capsys):
    assert parser.parse_args(["--quiet", "--speed", "3"]).quiet is True
    for argv, message in [(["--speed", "--quiet"], "expected one argument"),
                          (["--speed", "-e2"], "expected one argument"),
                          # not a number float() reads: an option's name, as argparse has it
                          (["--speed", "-1e"], "expected one argument"),
                          (["-x"], "unrecognized arguments: -x")]:
        with pytest.raises(SystemExit):
            parser.parse_args(argv)
        assert message in capsys.readouterr().err, argv


def test_whole_numbers_below_their_least_are_refused_with_the_value():
    from cooperrider_bogie import cli_args
    at_least_one = cli_args.whole_number(1)
    assert at_least_one("1") == 1 and at_least_one("250") == 250
    for text, message in [("0", "0 must be >= 1"), ("-3", "-3 must be >= 1"),
                          ("2.5", "'2.5' is not a whole number"), ("x", "'x' is not a whole number")]:
        with pytest.raises(Exception) as e:
            at_least_one(text)
        assert str(e.value) == message, text
    assert cli_args.whole_number(0)("0") == 0


def test_times_must_be_finite_and_positive():
    from cooperrider_bogie import cli_args
    assert cli_args.positive_seconds("25") == 25.0 and cli_args.positive_seconds("1e-3") == 1e-3
    for text, message in [("0", "0 s must be finite and > 0"), ("-1", "-1 s must be finite and > 0"),
                          ("inf", "inf s must be finite and > 0"), ("nan", "nan s must be finite and > 0"),
                          ("25s", "'25s' is not a number")]:
        with pytest.raises(Exception) as e:
            cli_args.positive_seconds(text)
        assert str(e.value) == message, text


@pytest.mark.parametrize("script, argv, message", [
    # -1 workers ran the study serially without a word; --limit -3 computed all but three.
    ("study.cli", ["--workers", "-1", "spec.toml"], "argument --workers: -1 must be >= 0"),
    ("study.cli", ["--limit", "-3", "spec.toml"], "argument --limit: -3 must be >= 0"),
    # Both ended in a traceback: the median of no runs, the FMU's ValueError.
    ("bench_vehicle", ["--runs", "0"], "argument --runs: 0 must be >= 1"),
    ("bench_vehicle", ["--stop-time", "-1"], "argument --stop-time: -1 s must be finite and > 0"),
    # After the study's quarter of an hour, matplotlib's FileNotFoundError.
    ("work_precision", ["--plot", "/proc/no/wp.png"], "error: --plot: cannot write /proc/no/wp.png: "),
])
def test_the_scripts_refuse_counts_and_times_out_of_range(script, argv, message):
    run = subprocess.run([sys.executable, "-m", f"cooperrider_bogie.{script}", *argv],
                         capture_output=True, text=True, timeout=60)
    assert run.returncode == 2, run.stderr
    assert message in run.stderr and "Traceback" not in run.stderr, run.stderr


def test_the_vehicle_bench_names_a_file_that_is_no_ssp():
    # zipfile's BadZipFile traceback before.
    readme = str(ROOT / "README.md")
    run = subprocess.run([sys.executable, "-m", "cooperrider_bogie.bench_vehicle", "--ssp", readme,
                          "--wagon", readme], capture_output=True, text=True, timeout=60)
    assert run.returncode == REFUSED_STATUS, run.stderr
    assert f"bench_vehicle: error: {readme}: not an SSP archive (File is not a zip file)" in run.stderr, \
        run.stderr
    assert "Traceback" not in run.stderr


def test_the_plot_scripts_name_a_file_they_cannot_plot_or_write(tmp_path):
    # Each was a traceback: IndexError for missing arguments, KeyError for a CSV that is
    # not a sweep's, numpy's ValueError for a file that is no table, matplotlib's
    # FileNotFoundError for a plot that cannot be written.
    readme, table = str(ROOT / "README.md"), str(ROOT / "resources" / "rsgeo.dat")
    sweep = tmp_path / "sweep.csv"
    sweep.write_text("speed,sweep,derailed,front_amplitude,front_offset\n100,up,false,1e-3,0\n"
                     "101,up,false,abc,0\n")
    png = str(tmp_path / "plot.png")
    for script, argv, message in [
        ("plot_bifurcation", [readme, png, "1", "2", "3", "t"],
         f"plot-bifurcation: error: {readme}: no rows with the columns speed, sweep"),
        ("plot_bifurcation", [str(sweep), png, "1", "2", "3", "t"],
         f"plot-bifurcation: error: {sweep}: line 3: front_amplitude 'abc' is no number"),
        ("plot_bifurcation", [str(sweep), "/proc/no/plot.png", "1", "2", "3", "t"],
         "plot-bifurcation: error: cannot write /proc/no/plot.png: "),
        ("plot_assessment", [readme, png, "t"],
         f"plot-assessment: error: {readme}: no rows with the columns case, ending"),
        ("plot_assessment", [str(sweep), "/proc/no/plot.png", "t"],
         "plot-assessment: error: cannot write /proc/no/plot.png: "),
        ("plot_tables", [readme, table, "--out", png], f"plot-tables: error: {readme}: line "),
        ("plot_tables", [table, table, "--out", "/proc/no/plot.png"],
         "plot-tables: error: cannot write /proc/no/plot.png: "),
    ]:
        run = subprocess.run([sys.executable, "-m", f"cooperrider_bogie.{script}", *argv],
                             capture_output=True, text=True, timeout=60)
        assert run.returncode == REFUSED_STATUS, run.stderr
        assert message in run.stderr and "Traceback" not in run.stderr, run.stderr
        assert not (tmp_path / "plot.png").exists()


def test_the_bifurcation_plot_on_a_curve_marks_no_v_s(tmp_path):
    # On a curve `bogie bifurcation --plot` passes nan for v_S: drawn without its line.
    sweep = tmp_path / "sweep.csv"
    sweep.write_text("speed,sweep,derailed,front_amplitude,front_offset\n"
                     "40,up,false,0,-2e-3\n50,up,false,4e-3,-2.5e-3\n50,down,false,4e-3,-2.5e-3\n")
    png = tmp_path / "plot.png"
    run = subprocess.run([sys.executable, "-m", "cooperrider_bogie.plot_bifurcation", str(sweep), str(png),
                          "45.9", "46.3", "nan", "t"], capture_output=True, text=True, timeout=120)
    assert run.returncode == 0, run.stderr
    assert png.read_bytes().startswith(b"\x89PNG"), "no PNG written"


def test_the_container_build_names_an_archive_it_cannot_write():
    # Checked before the SSP is read; it was FileNotFoundError's traceback at the end.
    run = subprocess.run([sys.executable, "-m", "cooperrider_bogie.build_wagon_fmu",
                          "--ssp", str(ROOT / "README.md"), "--out", "/proc/no/Wagon.fmu"],
                         capture_output=True, text=True, timeout=60)
    assert run.returncode == REFUSED_STATUS, run.stderr
    assert "build_wagon_fmu: error: cannot write /proc/no/Wagon.fmu: " in run.stderr, run.stderr
    assert "Traceback" not in run.stderr


def test_a_script_whose_reader_goes_ends_quietly(tmp_path):
    # `scripts/simulate | head -1`: the reader goes before the script writes. Every
    # script's main runs under cli_args.run; test_summary is the quickest to print.
    log = tmp_path / "rust.log"
    log.write_text("test result: ok. 3 passed; 0 failed; 0 ignored; 0 measured; 0 filtered out\n")
    child = subprocess.Popen([sys.executable, "-m", "cooperrider_bogie.suite_summary", str(log),
                              str(tmp_path / "none.xml")], stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    child.stdout.close()
    stderr = child.stderr.read().decode()
    assert child.wait(timeout=60) == 141, stderr
    assert stderr == "", stderr


def test_a_broken_pipe_other_than_standard_output_is_still_an_error():
    # Here standard output is pytest's capture, whose reader has not gone.
    from cooperrider_bogie import cli_args

    def main():
        raise BrokenPipeError(32, "a child's input")

    with pytest.raises(BrokenPipeError, match="a child's input"):
        cli_args.run(main, "simulate")


def test_ctrl_c_ends_a_script_with_one_line(capsys):
    from cooperrider_bogie import cli_args

    def main():
        print("row 1")
        raise KeyboardInterrupt

    with pytest.raises(SystemExit) as e:
        cli_args.run(main, "work-precision")
    assert e.value.code == 130
    out, err = capsys.readouterr()
    assert (out, err) == ("row 1\n", "work-precision: interrupted\n")
