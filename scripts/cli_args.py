"""The scripts' argument parser: argparse, except that a negative number in any form
Python's float() reads (-1e2, -.5, -inf) is a value, not an option.

argparse itself takes only -100 and -1.5 for numbers; `--speed -1e2` got "expected one
argument" instead of the FMU's own check of the value."""

import argparse
import math
import re

# What float() accepts after a leading minus, and no option name does.
NEGATIVE_NUMBER = re.compile(
    r"^-(\d[\d_]*\.?[\d_]*|\.\d[\d_]*)([eE][+-]?\d[\d_]*)?$|^-(inf|infinity|nan)$", re.IGNORECASE)


class ArgumentParser(argparse.ArgumentParser):
    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        # argparse's own test of "looks like a negative number" (an instance attribute
        # since Python 3.2, consulted before an argument is taken for an option).
        self._negative_number_matcher = NEGATIVE_NUMBER


def whole_number(least):
    """An argparse type: a whole number >= `least`. A value below it (`--runs 0`,
    `--limit -3`) is refused by argparse with the option's name, where it would
    otherwise have meant something else (Python's slice todo[:-3]: all but three) or
    failed late (the median of no runs)."""
    def parse(text):
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not a whole number") from None
        if value < least:
            raise argparse.ArgumentTypeError(f"{value} must be >= {least}")
        return value
    return parse


def positive_seconds(text):
    """An argparse type: a finite time > 0 [s]."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if not (math.isfinite(value) and value > 0):
        raise argparse.ArgumentTypeError(f"{value:g} s must be finite and > 0")
    return value
