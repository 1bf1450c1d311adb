"""docs/cli.md: every command's and subcommand's ``--help``, made from the parser itself so the
reference cannot miss an option (tests/test_cli_reference.py checks the file is current).

    python -m groovemorph.cli._reference > docs/cli.md
"""
from __future__ import annotations

import argparse
import os

#: help is wrapped at this width, whatever the terminal (the file must not depend on it)
WIDTH = 100

HEADER = """# Command reference

Every `groovemorph` command with all its options, as `groovemorph COMMAND --help` prints them
(lengths, times and angles carry units: `1.5mm`, `300 s`, `90deg`). Made by
`python -m groovemorph.cli._reference > docs/cli.md`; a test fails when it is not current. What
the commands are for: [README.md](../README.md); what they write: [results.md](results.md),
[sweeps.md](sweeps.md), [inverse.md](inverse.md).
"""


def _subparsers(parser):
    """name -> subparser, each once (an alias, e.g. analyse for analyze, maps to its parser)."""
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            seen, out = set(), {}
            for name, sub in action.choices.items():
                if id(sub) not in seen:
                    seen.add(id(sub))
                    out[name] = sub
            return out
    return {}


def _sections(parser, name):
    yield name, parser.format_help()
    for sub_name, sub in _subparsers(parser).items():
        yield from _sections(sub, f"{name} {sub_name}")


def reference_markdown() -> str:
    """The markdown of docs/cli.md."""
    from . import build_parser

    before = os.environ.get("COLUMNS")
    os.environ["COLUMNS"] = str(WIDTH)
    try:
        parser = build_parser()
        parser.prog = "groovemorph"
        parts = [HEADER]
        for name, text in _sections(parser, "groovemorph"):
            if name == "groovemorph":
                continue
            parts.append(f"## `{name}`\n\n```text\n{text.rstrip()}\n```\n")
    finally:
        if before is None:
            os.environ.pop("COLUMNS", None)
        else:
            os.environ["COLUMNS"] = before
    return "\n".join(parts)


if __name__ == "__main__":   # pragma: no cover
    print(reference_markdown(), end="")
