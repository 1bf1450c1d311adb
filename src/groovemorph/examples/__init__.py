"""Built-in example designs, one per shape family of the paper (see README.md here).

Installed as package data; ``examples/`` at the top of the repository links to these files.
"""
from __future__ import annotations

from pathlib import Path

from ..errors import GroovemorphError

_HERE = Path(__file__).resolve().parent


def list_examples() -> list[str]:
    """Names of the built-in example designs (file stems), sorted."""
    return sorted(p.stem for p in _HERE.glob("*.toml"))


#: what names a built-in example where a design file is expected ("builtin:pasta_strip"), as
#: sweep files do; a bare name works too when no file of that name is in the way
BUILTIN = "builtin:"


def resolve(name) -> Path:
    """The design file ``name`` as given if it exists, else the built-in example of that bare
    name ("pasta_strip", or "pasta_strip.toml", or "builtin:pasta_strip"), else the path
    (loading it then reports 'no such file', naming the examples)."""
    text = str(name)
    if text.startswith(BUILTIN):
        return example_path(text[len(BUILTIN):])
    path = Path(name)
    if path.is_file():   # a results folder named like an example does not hide the example
        return path
    stem = text[:-5] if text.endswith(".toml") else text
    if "/" not in text and stem in list_examples():
        return example_path(stem)
    return path


def example_path(name: str) -> Path:
    """Path of the built-in example ``name`` (with or without ``.toml``)."""
    stem = name[:-5] if name.endswith(".toml") else name
    path = _HERE / f"{stem}.toml"
    if not path.is_file():
        hint = closest_example(stem)
        more = f"; did you mean {hint!r}?" if hint else ""
        raise GroovemorphError(f"no built-in example {name!r} (examples: {', '.join(list_examples())}){more}")
    return path


def closest_example(name: str) -> str | None:
    """The built-in example a misspelt ``name`` most likely means (difflib), or None."""
    import difflib

    close = difflib.get_close_matches(name.removesuffix(".toml"), list_examples(), n=1)
    return close[0] if close else None
