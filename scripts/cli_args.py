"""The scripts' argument parser: argparse, except that a negative number in any form
Python's float() reads (-1e2, -.5, -inf) is a value, not an option.

argparse itself takes only -100 and -1.5 for numbers; `--speed -1e2` got "expected one
argument" instead of the FMU's own check of the value."""

import argparse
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
