"""Test doubles shared by several test modules."""

from __future__ import annotations

import zlib

import numpy as np

from igprm.embed import register_embedder
from igprm.embed.base import Embedder


def seeded_embedder(name: str, dim: int) -> type[Embedder]:
    """Register (under ``name``) and return an embedder class whose vector for a text is a
    normal draw seeded by the text's CRC-32: deterministic, no model files."""

    class SeededEmbedder(Embedder):
        def _embed(self, texts):
            return np.stack([np.random.default_rng(zlib.crc32(t.encode())).normal(size=self.dim)
                             for t in texts])

    SeededEmbedder.name, SeededEmbedder.dim = name, dim
    SeededEmbedder.__qualname__ = SeededEmbedder.__name__ = f"SeededEmbedder[{name}]"
    register_embedder(name, SeededEmbedder, replace=True)
    return SeededEmbedder


#: Server timeout for tests (seconds): plan requests may start cold models (a fresh cache
#: exports the sentence encoder); the 60 s default is for operators, not a loaded 2-core CI machine.
TEST_TIMEOUT_S = 600.0


def two_rooms_with_places(folder):
    """A 90 x 60 px map at 0.05 m/px (two rooms, a door between them) and a regions file
    naming a "kitchen" (right room) and a "lab" (left room): (grid, map path, regions path)."""
    from igprm import Grid
    from igprm.mapio import save_map
    from igprm.regions import regions_from_masks, save_regions

    occ = np.zeros((60, 90), dtype=bool)
    occ[[0, -1], :] = occ[:, [0, -1]] = True
    occ[:, 44:46] = True
    occ[25:35, 44:46] = False
    grid = Grid(occ, 0.05, (-1.0, 2.0, 0.0))
    kitchen = np.zeros(grid.shape, dtype=bool)
    kitchen[5:20, 60:85] = True
    lab = np.zeros(grid.shape, dtype=bool)
    lab[40:55, 5:30] = True
    regions = regions_from_masks({"kitchen": kitchen, "lab": lab}, grid)
    return grid, save_map(grid, folder / "m.yaml"), save_regions(regions, folder / "rooms.yaml")
