"""Stage 1 of the pipeline: designs (outline + groove groups), TOML <-> Design, validation,
and the groove layout as geometry (used by the mesher, pictures and the analytic volume)."""
from .model import (AnnulusSector, Design, GrooveGroup, MeshSettings, Outline, Polygon, Protocol,
                    Rectangle, Region, Sheet, Stage, Symmetry, shorten)
from .io import dumps, from_dict, load, load_design, loads, save, to_dict
from .validate import validate
from .layout import Groove, analytic_volume, footprints, grooves

__all__ = ["AnnulusSector", "Design", "GrooveGroup", "MeshSettings", "Outline", "Polygon", "Protocol",
           "Rectangle", "Region", "Sheet", "Stage", "Symmetry", "shorten",
           "load", "load_design", "loads", "from_dict", "to_dict", "dumps", "save", "validate",
           "Groove", "grooves", "footprints", "analytic_volume"]
