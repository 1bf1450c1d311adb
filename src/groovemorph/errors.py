"""User-facing errors: each carries a one-line message the CLI prints as is (exit code 2)."""


class GroovemorphError(Exception):
    """Base class: ``str(err)`` is a complete one-line message for the user."""


class UnitError(GroovemorphError):
    """A quantity without a unit, with an unknown unit, or of the wrong dimension."""


class ProblemsError(GroovemorphError):
    """An input with every problem found listed (``problems``), not just the first: one line
    for one problem, a count and an indented line each for several."""

    def __init__(self, problems):
        if isinstance(problems, str):
            problems = [problems]
        self.problems = list(problems)
        super().__init__("; ".join(self.problems))

    def __str__(self):
        if len(self.problems) == 1:
            return self.problems[0]
        return f"{len(self.problems)} problems:\n" + "\n".join(f"  - {p}" for p in self.problems)


class DesignError(ProblemsError):
    """A design that cannot be built (every problem found: ``problems``)."""


class MaterialError(GroovemorphError):
    """Unknown material preset or an invalid parameter set."""


class MeshError(GroovemorphError):
    """The geometry kernel or mesher failed on a design that passed validation."""


class ResumeMismatch(GroovemorphError):
    """A results folder whose checkpoint cannot be continued by this run: made with another
    design or other settings, or on another mesh."""


class ConvergenceError(GroovemorphError):
    """The solver gave up. ``time`` is when, ``reason`` why; results up to ``time`` are kept.
    ``point``: the reference coordinates [mm] of the node where the last Newton increment was
    largest (None if not known)."""

    def __init__(self, message, time=None, reason=None, point=None):
        self.time = time
        self.reason = reason
        self.point = point
        super().__init__(message)


class MeshWarning(UserWarning):
    """A mesh too coarse for what it must resolve (the swelling front at a 2D section's exposed
    faces, the grooves of a 3D solid): the run goes on, its bending may be far off."""
