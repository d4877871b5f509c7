"""Named places of a map (docs/regions.md): regions files in YAML, GeoJSON, label-image
and Nav2 keepout formats, read into :class:`Regions` with Grid-aligned masks.

Names are imported on first use (:mod:`igprm.lazy`): a plan without a regions file loads
neither the readers nor PyYAML for them."""

from __future__ import annotations

from igprm.lazy import lazy_getattr

_LAZY = {
    "Region": "igprm.regions.model", "Regions": "igprm.regions.model", "name_key": "igprm.regions.model",
    "regions_from_masks": "igprm.regions.model", "as_regions": "igprm.regions.files",
    "bundled_regions_path": "igprm.regions.files", "load_regions": "igprm.regions.files",
    "save_regions": "igprm.regions.files",
}

__all__ = ["Region", "Regions", "as_regions", "bundled_regions_path", "load_regions", "name_key", "regions_from_masks",
           "save_regions"]

__getattr__ = lazy_getattr(__name__, _LAZY, globals())
