"""The scripts' argument parser (scripts/cli_args.py): a negative number in any form
float() reads is a value; everything else parses as argparse parses it."""

import math

import pytest

from conftest import load_script


@pytest.fixture
def parser():
    cli_args = load_script("cli_args")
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
