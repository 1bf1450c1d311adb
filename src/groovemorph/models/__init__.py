"""Geometric models of the paper: helix (Results Eq. 1) and conical frustum (Eqs. 2-6),
with the A(t) fit of Eq. 2 and a store for A(t) tables."""
from .cone import (ATable, ConePrediction, angle_period_for, check_wrap, fit_A, fit_A_table, list_A_tables,
                   load_A_table, predict_cone, save_A_table)
from .helix import HelixPrediction, helix_centerline, ideal_helix_angle, predict_helix

__all__ = ["ATable", "ConePrediction", "HelixPrediction", "angle_period_for", "check_wrap", "fit_A", "fit_A_table",
           "helix_centerline", "ideal_helix_angle", "list_A_tables", "load_A_table", "predict_cone",
           "predict_helix", "save_A_table"]
