"""The fast path for sentence-transformers models: a one-time ONNX export, then ONNX Runtime
plus the ``tokenizers`` package for every later call, without torch.

The exported graph is the transformer followed by attention-masked mean pooling and L2
normalisation, so it returns exactly what sentence-transformers returns (checked at export:
cosine >= :data:`MIN_EXPORT_COSINE` on fixed sentences). Exports live in
``<cache>/onnx/<model name>-<fingerprint>/`` where ``<cache>`` is ``$IGPRM_CACHE_DIR`` or
``~/.cache/igprm`` and the fingerprint hashes the source weights, configuration and
:data:`EXPORT_FORMAT`. An export is built in a temporary folder beside it and renamed into
place, so concurrent processes never see half a model: the first rename wins and the others
discard theirs.
"""

from __future__ import annotations

import contextlib
import hashlib
import importlib.util
import json
import logging
import os
import shutil
import tempfile
import warnings
from pathlib import Path
from typing import Any, Callable, Iterator, Sequence

import numpy as np

from igprm.support import cache_root
from igprm.errors import ModelError

logger = logging.getLogger(__name__)

#: Bump when the exported graph or folder layout changes; it is part of the fingerprint.
EXPORT_FORMAT = 1
#: ONNX opset of the export (ONNX Runtime >= 1.14 runs it).
OPSET = 18
#: Export is rejected when any check sentence's cosine to sentence-transformers is lower.
MIN_EXPORT_COSINE = 0.9999
ONNX_FILE = "model.onnx"
META_FILE = "export.json"
INPUT_NAMES = ("input_ids", "attention_mask", "token_type_ids")
OUTPUT_NAME = "sentence_embedding"
#: Files of a sentence-transformers folder whose content decides the exported graph.
SOURCE_FILES = ("model.safetensors", "config.json", "modules.json", "1_Pooling/config.json",
                "sentence_bert_config.json")

#: Sentences of varied length (batched together, so padding is exercised) used to check an
#: export against sentence-transformers before it is published.
CHECK_SENTENCES = (
    "aim for wider paths",
    "go",
    "Mind the small gaps between the shelves and keep a safe distance from every wall.",
    "Instruct the wheeled robot to move to the destination cautiously.",
    "take the shortest route, even through narrow passages " * 4,
    "Evite los pasillos estrechos, por favor.",
)


def runtime_available() -> bool:
    """True when ``onnxruntime`` and ``tokenizers`` can be imported (nothing is imported)."""
    return all(importlib.util.find_spec(m) is not None for m in ("onnxruntime", "tokenizers"))


def exporter_available() -> bool:
    """True when torch, sentence-transformers, onnx and onnxscript (needed to export) exist."""
    return all(importlib.util.find_spec(m) is not None
               for m in ("torch", "sentence_transformers", "onnx", "onnxscript"))


def default_cache_dir() -> Path:
    """igprm's cache folder (:func:`igprm.support.cache_root`)."""
    return cache_root()


#: source_fingerprint results of this process, keyed by the files' (path, size, mtime): a
#: cold start opens the plain and the adapted encoder, and both ask for the same 90 MB.
_FINGERPRINTS: dict[tuple, str] = {}


def source_fingerprint(model_dir: Path) -> str:
    """First 16 hex digits of SHA-256 over :data:`SOURCE_FILES` and :data:`EXPORT_FORMAT`
    (remembered per process while the files' sizes and modification times stay the same)."""
    paths = [Path(model_dir) / rel for rel in SOURCE_FILES]
    for rel, path in zip(SOURCE_FILES, paths):
        if not path.is_file():
            raise ModelError(f"model folder {model_dir} lacks {rel}")
    key = tuple((str(p.resolve()), p.stat().st_size, p.stat().st_mtime_ns) for p in paths)
    if key in _FINGERPRINTS:
        return _FINGERPRINTS[key]
    digest = hashlib.sha256(f"igprm-onnx-export-{EXPORT_FORMAT}".encode())
    for rel, path in zip(SOURCE_FILES, paths):
        digest.update(rel.encode() + b"\0")
        with open(path, "rb") as fh:
            digest.update(hashlib.file_digest(fh, "sha256").digest())
    _FINGERPRINTS[key] = digest.hexdigest()[:16]
    return _FINGERPRINTS[key]


def export_dir(model_dir: Path, model_name: str, cache_dir: Path | None = None) -> Path:
    """Where the export of ``model_dir`` lives: ``<cache>/onnx/<model_name>-<fingerprint>``."""
    root = Path(cache_dir) if cache_dir is not None else default_cache_dir()
    return root / "onnx" / f"{model_name}-{source_fingerprint(model_dir)}"


def atomic_publish(final: Path, build: Callable[[Path], None]) -> Path:
    """Create folder ``final`` by running ``build(tmp)`` on a fresh temporary folder beside
    it and renaming that into place. If another process published ``final`` meanwhile, ours
    is discarded and theirs kept. A failing ``build`` leaves nothing behind."""
    final = Path(final)
    final.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{final.name}.", suffix=".tmp", dir=final.parent))
    try:
        build(tmp)
        os.chmod(tmp, 0o755)  # mkdtemp makes it private; the cache may be shared
        try:
            os.rename(tmp, final)
        except OSError:
            if not final.is_dir():
                raise
            logger.info("another process published %s first; using it", final)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    return final


def read_sentence_config(model_dir: Path) -> tuple[int, int]:
    """(max_seq_length, embedding dimension) of a sentence-transformers folder that uses mean
    pooling followed by normalisation; anything else raises :class:`ModelError`."""
    model_dir = Path(model_dir)
    try:
        pooling = json.loads((model_dir / "1_Pooling" / "config.json").read_text())
        sbert = json.loads((model_dir / "sentence_bert_config.json").read_text())
        modules = json.loads((model_dir / "modules.json").read_text())
    except (OSError, ValueError) as exc:
        raise ModelError(f"cannot read the sentence-transformers config in {model_dir}: "
                         f"{exc}") from exc
    types = [m.get("type", "").rsplit(".", 1)[-1] for m in modules]
    modes = [k for k, v in pooling.items() if k.startswith("pooling_mode") and v]
    if types != ["Transformer", "Pooling", "Normalize"] or modes != ["pooling_mode_mean_tokens"]:
        raise ModelError(f"the ONNX export handles Transformer + mean Pooling + Normalize models; "
                         f"{model_dir} has modules {types} and pooling {modes}")
    return int(sbert["max_seq_length"]), int(pooling["word_embedding_dimension"])


#: Loggers that narrate every optimisation pass of the exporter; silenced while it runs.
NOISY_LOGGERS = ("torch.onnx", "onnxscript", "onnx_ir")


@contextlib.contextmanager
def _quiet_loggers(*names: str) -> Iterator[None]:
    """Raise the given loggers to ERROR for the duration of the block."""
    loggers = [logging.getLogger(name) for name in names]
    levels = [lg.level for lg in loggers]
    for lg in loggers:
        lg.setLevel(logging.ERROR)
    try:
        yield
    finally:
        for lg, level in zip(loggers, levels):
            lg.setLevel(level)


def _export_graph(st_model: Any, onnx_path: Path) -> None:
    """Export transformer + mean pooling + normalisation of a loaded SentenceTransformer."""
    import torch

    class Pooled(torch.nn.Module):
        def __init__(self, transformer: torch.nn.Module) -> None:
            super().__init__()
            self.transformer = transformer

        def forward(self, input_ids: torch.Tensor, attention_mask: torch.Tensor,
                    token_type_ids: torch.Tensor) -> torch.Tensor:
            hidden = self.transformer(input_ids=input_ids, attention_mask=attention_mask,
                                      token_type_ids=token_type_ids).last_hidden_state
            mask = attention_mask.unsqueeze(-1).to(hidden.dtype)
            mean = (hidden * mask).sum(dim=1) / mask.sum(dim=1).clamp(min=1e-9)
            return torch.nn.functional.normalize(mean, p=2.0, dim=1)

    module = Pooled(st_model[0].auto_model).eval()
    example = st_model.tokenizer(["aim for wider paths", "take the shortest route home"],
                                 padding=True, return_tensors="pt")
    args = tuple(example[name].to("cpu") for name in INPUT_NAMES)
    batch = torch.export.Dim("batch")
    seq = torch.export.Dim("sequence", max=512)
    with warnings.catch_warnings(), torch.no_grad(), _quiet_loggers(*NOISY_LOGGERS):
        warnings.simplefilter("ignore")
        torch.onnx.export(module.to("cpu"), args, str(onnx_path), dynamo=True, verbose=False,
                          input_names=list(INPUT_NAMES), output_names=[OUTPUT_NAME],
                          dynamic_shapes=tuple({0: batch, 1: seq} for _ in INPUT_NAMES),
                          opset_version=OPSET, external_data=False)


def ensure_export(model_dir: Path, model_name: str, load_torch_model: Callable[[], Any],
                  cache_dir: Path | None = None) -> Path:
    """Return the export folder of ``model_dir``, exporting it first if it is not there.

    ``load_torch_model()`` returns the SentenceTransformer to export; it is only called when
    an export is needed. Raises :class:`ModelError` when exporting fails or the export does
    not reproduce sentence-transformers' vectors.
    """
    final = export_dir(model_dir, model_name, cache_dir)
    if (final / META_FILE).is_file():
        return final
    if not exporter_available():
        raise ModelError("exporting the model to ONNX needs torch, sentence-transformers, onnx "
                         "and onnxscript (pip install onnx onnxscript)")
    max_len, dim = read_sentence_config(model_dir)
    try:
        final.parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise _unwritable(final, exc) from exc
    logger.info("exporting %s to ONNX in %s (once)", model_name, final)
    st_model = load_torch_model()

    def build(tmp: Path) -> None:
        try:
            _export_graph(st_model, tmp / ONNX_FILE)
        except Exception as exc:  # the exporter raises many unrelated types
            raise ModelError(f"ONNX export of {model_name} failed: {exc}") from exc
        reference = st_model.encode(list(CHECK_SENTENCES), convert_to_numpy=True,
                                    normalize_embeddings=True, show_progress_bar=False)
        encoder = OnnxSentenceEncoder(tmp / ONNX_FILE, Path(model_dir) / "tokenizer.json",
                                      max_len, threads=None)
        got = encoder.encode(list(CHECK_SENTENCES))
        cosine = float(np.min(np.sum(got * reference, axis=1)))
        if not cosine >= MIN_EXPORT_COSINE:
            raise ModelError(f"ONNX export of {model_name} differs from sentence-transformers "
                             f"(lowest cosine {cosine:.6f} < {MIN_EXPORT_COSINE})")
        import torch
        meta = {"format": EXPORT_FORMAT, "model": model_name, "source": str(model_dir),
                "fingerprint": final.name.rsplit("-", 1)[-1], "dim": dim,
                "max_seq_length": max_len, "opset": OPSET, "torch": torch.__version__,
                "check_min_cosine": cosine}
        (tmp / META_FILE).write_text(json.dumps(meta, indent=2) + "\n")

    try:
        return atomic_publish(final, build)
    except OSError as exc:
        raise _unwritable(final, exc) from exc


def _unwritable(final: Path, exc: OSError) -> ModelError:
    return ModelError(f"cannot write the ONNX export to {final.parent}: {exc}; set "
                      f"IGPRM_CACHE_DIR to a writable folder")


class OnnxSentenceEncoder:
    """Runs an exported sentence model: tokenizer.json via ``tokenizers``, graph via ONNX
    Runtime. ``encode(texts)`` returns float32 (n, D) unit rows. Imports no torch.

    Args:
        onnx_path: the exported graph (inputs :data:`INPUT_NAMES`, output
            :data:`OUTPUT_NAME`).
        tokenizer_path: the model's ``tokenizer.json``.
        max_seq_length: tokens kept per text (sentence-transformers' ``max_seq_length``).
        threads: ONNX Runtime intra-op threads; None lets it choose (one per core).
    """

    def __init__(self, onnx_path: Path, tokenizer_path: Path, max_seq_length: int,
                 threads: int | None = None) -> None:
        try:
            import onnxruntime as ort
            from tokenizers import Tokenizer
        except ImportError as exc:
            raise ModelError(f"the ONNX backend needs onnxruntime and tokenizers: {exc}") from exc
        try:
            self.tokenizer = Tokenizer.from_file(str(tokenizer_path))
        except Exception as exc:  # tokenizers raises a bare Exception
            raise ModelError(f"cannot read tokenizer {tokenizer_path}: {exc}") from exc
        self.tokenizer.no_padding()
        self.tokenizer.enable_truncation(max_length=int(max_seq_length))
        options = ort.SessionOptions()
        options.log_severity_level = 3
        # Idle worker threads sleep instead of spinning: on a few shared cores spinning
        # steals time from the cost network that runs right after the embedding.
        options.add_session_config_entry("session.intra_op.allow_spinning", "0")
        if threads is not None:
            options.intra_op_num_threads = int(threads)
        try:
            self.session = ort.InferenceSession(str(onnx_path), options,
                                                providers=["CPUExecutionProvider"])
        except Exception as exc:  # onnxruntime raises its own Fail/InvalidGraph types
            raise ModelError(f"cannot load ONNX model {onnx_path}: {exc}; delete its folder "
                             f"to export it again") from exc
        names = tuple(i.name for i in self.session.get_inputs())
        if set(names) != set(INPUT_NAMES):
            raise ModelError(f"ONNX model {onnx_path} has inputs {names}, expected {INPUT_NAMES}")

    def encode(self, texts: Sequence[str], batch_size: int = 32) -> np.ndarray:
        """Embed ``texts`` (stripped, as sentence-transformers does): float32 (n, D).

        Texts are sorted by token count and run in batches of ``batch_size``, each padded to
        its longest text; the order of the result follows ``texts``.
        """
        encodings = self.tokenizer.encode_batch([t.strip() for t in texts])
        order = np.argsort([-len(e.ids) for e in encodings], kind="stable")
        out: list[np.ndarray] = [np.empty(0)] * len(encodings)
        for start in range(0, len(order), batch_size):
            chunk = order[start:start + batch_size]
            width = max(len(encodings[i].ids) for i in chunk)
            ids = np.zeros((len(chunk), width), dtype=np.int64)
            mask = np.zeros((len(chunk), width), dtype=np.int64)
            for row, i in enumerate(chunk):
                n = len(encodings[i].ids)
                ids[row, :n] = encodings[i].ids
                mask[row, :n] = 1
            feeds = {"input_ids": ids, "attention_mask": mask, "token_type_ids": np.zeros_like(ids)}
            vectors = self.session.run([OUTPUT_NAME], feeds)[0]
            for row, i in enumerate(chunk):
                out[i] = vectors[row]
        return np.asarray(out, dtype=np.float32).reshape(len(encodings), -1)


def load_export(folder: Path, tokenizer_path: Path, threads: int | None = None
                ) -> tuple[OnnxSentenceEncoder, dict[str, Any]]:
    """Open a published export folder: (encoder, its export.json metadata)."""
    try:
        meta = json.loads((Path(folder) / META_FILE).read_text())
    except (OSError, ValueError) as exc:
        raise ModelError(f"cannot read ONNX export metadata in {folder}: {exc}; delete the "
                         f"folder to export again") from exc
    if meta.get("format") != EXPORT_FORMAT:
        raise ModelError(f"ONNX export in {folder} has format {meta.get('format')!r}, expected "
                         f"{EXPORT_FORMAT}; delete the folder to export again")
    encoder = OnnxSentenceEncoder(Path(folder) / ONNX_FILE, tokenizer_path,
                                  int(meta["max_seq_length"]), threads=threads)
    return encoder, meta
