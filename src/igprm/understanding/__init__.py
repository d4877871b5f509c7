"""Instruction understanding: adapted sentence encoders, the "understood as" readout and its
diagnostics (see docs/instructions.md).

>>> from igprm.understanding import interpret
>>> interpret("Don't squeeze through the small gaps.", "synthetic").to_dict()  # doctest: +SKIP

The embedder names ``"minilm+adapter:<env>[@hash]"``, ``"mpnet+adapter:..."`` and
``"mpnet"`` are declared in :data:`igprm.embed.registry.BUILTIN_EMBEDDERS`. Importing this
package loads no model; neither torch nor scikit-learn is imported until training or fitting.
"""

from __future__ import annotations

from igprm.understanding.adapter import Adapter, AdaptedEmbedder, AdapterConfig, train_adapter
from igprm.understanding.api import bundled_reader, interpret, interpret_with, load_reader, reader_for
from igprm.understanding.reader import Interpretation, Reader
from igprm.understanding.registry import adapted_name, bundled_envs
from igprm.understanding.report import Report, build_report

__all__ = [
    "Adapter", "AdaptedEmbedder", "AdapterConfig", "Interpretation", "Reader", "Report",
    "adapted_name", "build_report", "bundled_envs", "bundled_reader",
    "interpret", "interpret_with", "load_reader", "reader_for", "train_adapter",
]
