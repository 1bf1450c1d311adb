"""Helpers shared by subcommands: quantities on the command line, JSON output."""
from __future__ import annotations

import json

from ..units import parse


def quantity(kind: str, flag: str):
    """argparse type: a quantity with a unit ("0.25mm"), returned in internal units."""
    def convert(text):
        from ..errors import UnitError
        import argparse

        try:
            return parse(text, kind, flag)
        except UnitError as exc:
            raise argparse.ArgumentTypeError(str(exc)) from None
    convert.__name__ = kind
    return convert


def print_json(obj) -> None:
    print(json.dumps(obj, indent=2, default=str))
