"""Solve stage: ``simulate(design, settings)`` (simulate.py) iterates the time-stepping generator
(stepping.py, Newton in newton.py) on a GelProblem (problem.py: spaces, boundary conditions, linear
algebra; forms.py and the compiled element loops of assembly.py); the settings are frozen
dataclasses (settings.py, discretization.py)."""
