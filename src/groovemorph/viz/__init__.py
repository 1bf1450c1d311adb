"""Pictures: curvature versus time (plots.py), rendered snapshots coloured by polymer fraction
(snapshots.py), a design's top view (design_plot.py), on figures that leave pyplot alone (figure.py)."""
