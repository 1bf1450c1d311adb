"""docs/cli.md is the command reference: every command and subcommand has its section there
and every option of the parser appears in it (the file is made by
``python -m groovemorph.cli._reference``; compared by option, not by text, because argparse's
layout differs between Python versions)."""
import re
from pathlib import Path

from groovemorph.cli import build_parser
from groovemorph.cli._reference import _sections

DOC = Path(__file__).resolve().parents[1] / "docs" / "cli.md"


def _doc_sections():
    text = DOC.read_text(encoding="utf-8")
    parts = re.split(r"^## `([^`]+)`$", text, flags=re.M)
    return dict(zip(parts[1::2], parts[2::2]))


def test_every_command_and_option_is_in_the_reference():
    doc = _doc_sections()
    parser = build_parser()
    parser.prog = "groovemorph"
    missing = []
    for name, _ in _sections(parser, "groovemorph"):
        if name == "groovemorph":
            continue
        if name not in doc:
            missing.append(f"{name}: no section")
            continue
        sub = parser
        for word in name.split()[1:]:
            sub = next(a for a in sub._actions if a.__class__.__name__ == "_SubParsersAction").choices[word]
        for action in sub._actions:
            for flag in action.option_strings:
                if not re.search(rf"(?<![\w-]){re.escape(flag)}(?![\w-])", doc[name]):
                    missing.append(f"{name}: {flag}")
    assert not missing, "docs/cli.md is not current (python -m groovemorph.cli._reference > docs/cli.md): " + \
        ", ".join(missing)


def test_british_and_american_spellings_run_the_same_command():
    """`analyse` runs analyze and `mold` runs mould (README itself writes "analyse"); the
    reference lists each command once, under its own name."""
    from groovemorph.cli import analyze, mould

    parser = build_parser()
    assert parser.parse_args(["analyse", "r"])._run is analyze.run
    assert parser.parse_args(["mold", "d.toml", "--out", "m.stl"])._run is mould.run
    names = [name for name, _ in _sections(parser, "groovemorph")]
    assert "groovemorph analyze" in names and "groovemorph analyse" not in names and "groovemorph mold" not in names
