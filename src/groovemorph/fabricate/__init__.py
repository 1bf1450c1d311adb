"""Fabrication: moulds (stamp, cast) as watertight meshes, and flat-pack savings."""
from .mould import cast_mould, cast_volume, save_mould, stamp_mould, stamp_volume
from .pack import PackingVolumes, PackSaving, pack_results, pack_saving, packing_volumes

__all__ = ["PackSaving", "PackingVolumes", "cast_mould", "cast_volume", "pack_results", "pack_saving",
           "packing_volumes", "save_mould", "stamp_mould", "stamp_volume"]
