"""Stage 1 of the pipeline: designs (outline + groove groups), TOML <-> Design, validation."""
from .model import (AnnulusSector, Design, GrooveGroup, MeshSettings, Outline, Polygon, Protocol,
                    Rectangle, Region, Sheet, Stage, Symmetry)

__all__ = ["AnnulusSector", "Design", "GrooveGroup", "MeshSettings", "Outline", "Polygon", "Protocol",
           "Rectangle", "Region", "Sheet", "Stage", "Symmetry"]
