"""The validation suite's vocabulary: a Case (one paper claim), its CaseResult, and the
verdicts a row can have.

Verdicts (the ``status`` of a row):

* ``match``    -- our result agrees with the paper's claim (within the tolerance the row names);
* ``differs``  -- it does not, for a reason we understand and state (e.g. no contact in our
  solver, a mesh that is not converged); reported, not a failure;
* ``reversed`` -- a trend the paper states goes the other way in our runs: a failure;
* ``failed``   -- a run of the case did not finish (solver or mesh error): a failure;
* ``skipped``  -- not run in this mode (``--quick`` skips the 3D cases).

``match`` (True / False / None) is the plain yes/no the report prints; ``failure`` decides
the exit code of ``groovemorph validate``.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

STATUSES = ("match", "differs", "reversed", "failed", "skipped")
FAILURES = ("reversed", "failed")


@dataclass
class CaseResult:
    """What one case found. ``numbers``: JSON-ready measured values (units in the keys);
    ``ours``: one or two sentences for the report; ``why``: the reason for the verdict;
    ``runs``: what each simulation ran on (mesh, dofs, end time), for the report's
    "what it ran" column; ``plots``: PNG file names in the output folder."""

    case_id: str
    status: str
    ours: str
    why: str = ""
    numbers: dict = field(default_factory=dict)
    runs: list = field(default_factory=list)
    plots: list = field(default_factory=list)
    cpu_s: float = 0.0

    def __post_init__(self):
        if self.status not in STATUSES:
            raise ValueError(f"case {self.case_id}: unknown status {self.status!r} (one of {', '.join(STATUSES)})")

    @property
    def match(self) -> bool | None:
        if self.status == "match":
            return True
        if self.status in ("differs", "reversed"):
            return False
        return None

    @property
    def failure(self) -> bool:
        return self.status in FAILURES

    def to_dict(self) -> dict:
        return {"case_id": self.case_id, "status": self.status, "match": self.match, "ours": self.ours,
                "why": self.why, "numbers": self.numbers, "runs": self.runs, "plots": self.plots,
                "cpu_s": self.cpu_s}

    @classmethod
    def from_dict(cls, d: dict) -> "CaseResult":
        return cls(d["case_id"], d["status"], d["ours"], d.get("why", ""), d.get("numbers", {}),
                   d.get("runs", []), d.get("plots", []), d.get("cpu_s", 0.0))


@dataclass(frozen=True)
class Case:
    """One claim of the paper. ``run(ctx)`` performs the simulations through the context's
    cache (``ctx.strip``, ``ctx.disk``, ``ctx.simulate3d``) and returns a CaseResult.
    ``three_d``: needs 3D runs (skipped by ``--quick``). ``order``: report order."""

    case_id: str
    figure: str
    claim: str
    run: Callable
    three_d: bool = False
    order: int = 0
