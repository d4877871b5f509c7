"""Named places of a map (docs/regions.md): regions files in YAML, GeoJSON, label-image
and Nav2 keepout formats, read into :class:`Regions` with Grid-aligned masks."""

from __future__ import annotations

from igprm.regions.files import as_regions, bundled_regions_path, load_regions, save_regions
from igprm.regions.model import Region, Regions, name_key, regions_from_masks

__all__ = ["Region", "Regions", "as_regions", "bundled_regions_path", "load_regions", "name_key", "regions_from_masks",
           "save_regions"]
