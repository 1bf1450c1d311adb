"""A Ctrl-C at a chosen point of a run, for the tests of interrupted runs: a MeasureLine that
raises KeyboardInterrupt at its n-th measurement (the first is t = 0)."""
import groovemorph.solve.simulate as sim


def interrupting_measure_line(at: int):
    """A MeasureLine class (monkeypatch it over ``groovemorph.solve.simulate.MeasureLine``)
    whose ``at``-th call of ``curvatures`` raises KeyboardInterrupt."""
    base = sim.MeasureLine

    class Stop(base):
        calls = 0

        def curvatures(self, x):
            Stop.calls += 1
            if Stop.calls == at:
                raise KeyboardInterrupt
            return super().curvatures(x)

    return Stop
