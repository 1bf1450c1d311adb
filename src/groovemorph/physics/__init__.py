"""Physics stage: the gel model as data plus pure functions -- the free energy, stress and chemical
potential of a Material (gel.py, Methods Eqs. 3 and 5) and the boundary chemical potential of a
protocol (protocol.py, Eq. 6)."""
