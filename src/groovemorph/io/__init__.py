"""Results-folder I/O: the observers that write a run's frames and checkpoints (frames.py,
checkpoint.py) and its summary and history (results.py); readers live in analysis.results."""
