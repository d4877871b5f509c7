"""``interpret(text, model)``: what an instruction was understood as, for the CLI, plan
results and the web page.

``model`` is a bundled environment name (``"synthetic"``, ``"indoor"``: the bundled reader
over the bundled adapted embedder) or a reader file (``.npz``, from ``igprm instructions
adapt``). A cost model's reader is :func:`reader_for` of its embedder and environment
(:meth:`igprm.CostModel.interpret`; the CLI's ``--model MODEL.pt`` reads the checkpoint for
them): checkpoints belong to the layer above.
"""

from __future__ import annotations

import logging
import threading
from pathlib import Path
from typing import Sequence, overload

from igprm.envs import ENVS, check_env
from igprm.errors import InstructionError, ModelError
from igprm.instructions.text import check_instruction, check_instructions
from igprm.understanding.reader import Interpretation, Reader
from igprm.understanding.registry import READER_FILE, bundled_dir, bundled_envs

logger = logging.getLogger(__name__)

_READERS: dict[tuple[str, str], Reader] = {}
_LOCK = threading.Lock()


def bundled_reader(env: str) -> Reader:
    """The bundled reader of ``env`` (loaded once per process)."""
    check_env(env)
    key = ("bundled", env)
    with _LOCK:
        if key not in _READERS:
            path = bundled_dir(env) / READER_FILE
            if not path.is_file():
                have = ", ".join(bundled_envs()) or "none"
                raise ModelError(f"no bundled instruction reader for {env!r} (bundled: {have})")
            _READERS[key] = Reader.load(path)
        return _READERS[key]


def reader_for(embedder_name: str, env: str) -> Reader:
    """A reader over the embeddings of ``embedder_name`` for ``env``: the bundled one when it
    reads that embedder, else one fitted now on the extended corpus's seen split (once per
    process; fitting embeds the seen sentences and needs scikit-learn)."""
    check_env(env)
    try:
        reader = bundled_reader(env)
        if reader.embedder_name == embedder_name:
            return reader
    except ModelError:
        pass
    key = (embedder_name, env)
    with _LOCK:
        if key not in _READERS:
            logger.info("fitting an instruction reader for %s on the %s seen sentences",
                        embedder_name, env)
            _READERS[key] = Reader.fit(env, embedder_name)
        return _READERS[key]


def load_reader(model: str | Path = "synthetic") -> Reader:
    """The reader that ``model`` names (see the module docstring)."""
    if isinstance(model, str) and model in ENVS:
        return bundled_reader(model)
    path = Path(model)
    if path.suffix == ".pt":
        raise ModelError(f"{str(model)!r} is a cost-model checkpoint: its reader is reader_for(its embedder, "
                         f"its environment), as igprm.CostModel.load(path).interpret reads")
    if path.suffix == ".npz" or path.is_file():
        return Reader.load(path)
    raise ModelError(f"unknown instruction model {str(model)!r}: give a bundled environment "
                     f"({', '.join(ENVS)}), a reader .npz or a cost-model .pt checkpoint")


def interpret_with(embedder: object, env: str | None, text: str) -> Interpretation:
    """How a cost model with ``embedder`` (an object with ``name``, ``dim``, ``embed``) for
    ``env`` understands ``text``: the reader of that embedder, fed by that same embedder
    object (what :meth:`igprm.CostModel.interpret` calls)."""
    if env is None:
        raise ModelError("the cost model records no environment, so no instruction reader fits it")
    checked = check_instruction(text)
    reader = reader_for(str(getattr(embedder, "name")), env)
    return reader.read_vectors([checked], getattr(embedder, "embed")([checked]))[0]


@overload
def interpret(text: str, model: str | Path | Reader = ...) -> Interpretation: ...
@overload
def interpret(text: Sequence[str], model: str | Path | Reader = ...) -> list[Interpretation]: ...


def interpret(text: str | Sequence[str], model: str | Path | Reader = "synthetic"
              ) -> Interpretation | list[Interpretation]:
    """How ``text`` (one sentence, or a list) is understood by ``model``.

    Raises:
        InstructionError: an empty, whitespace-only, non-string or over-long sentence
            (limit :data:`igprm.embed.MAX_INSTRUCTION_CHARS` characters), or an empty list.
        ModelError: an unknown model.
    """
    reader = model if isinstance(model, Reader) else load_reader(model)
    if isinstance(text, str):
        return reader.read([check_instruction(text)])[0]
    items = check_instructions(text)
    if not items:
        raise InstructionError("no instructions to interpret")
    return reader.read(items)
