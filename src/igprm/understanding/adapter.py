"""Supervised contrastive adaptation of a sentence encoder to one environment's intents.

:func:`train_adapter` fine-tunes a LoRA adapter (through ``peft``) on the top layers of a
:class:`~igprm.understanding.encoders.BaseEncoder` with a supervised contrastive loss
(Khosla et al. 2020) over the intent labels of the corpus's *seen* split only: sentences of
the same intent are pulled together, the others pushed apart. The result is an
:class:`Adapter`: the LoRA matrices plus the base encoder's name and weight fingerprint,
saved as one small ``.npz`` file. Its :attr:`Adapter.hash` (SHA-256 over its settings and
matrices) names it; :class:`AdaptedEmbedder` refuses an adapter whose base encoder is not the
installed one, naming what differs.

Training is seeded and deterministic on CPU (same seed, same adapter) and shows a tqdm bar.
At run time the adapter is merged into the base weights and exported to ONNX once (cached
under ``<cache>/onnx/<base>+adapter-<hash>``), so embedding needs no torch afterwards.
"""

from __future__ import annotations

import hashlib
import io
import json
import logging
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np

from igprm.arraycheck import check_plain_array
from igprm.embed import onnx as onnx_backend
from igprm.embed.local import Encode, LocalEmbedder, sentence_transformer_encode
from igprm.errors import ModelError, ParameterError
from igprm.understanding.encoders import BaseEncoder, base_encoder, load_sentence_transformer

logger = logging.getLogger(__name__)

#: Bump when the file layout changes.
ADAPTER_FORMAT = 1
_META_KEY = "__meta__"


@dataclass(frozen=True)
class AdapterConfig:
    """Settings of :func:`train_adapter`.

    Attributes:
        rank: LoRA rank r.
        alpha: LoRA scaling numerator (the update is scaled by alpha / rank).
        dropout: dropout on the LoRA input during training.
        top_layers: number of the encoder's top transformer layers that get LoRA.
        steps: optimiser steps.
        per_intent: sentences of each intent in every batch.
        lr: AdamW peak learning rate (linear warm-up, then linear decay to 0).
        warmup: warm-up steps.
        weight_decay: AdamW weight decay.
        temperature: temperature of the contrastive softmax.
        seed: seed of the LoRA initialisation, dropout and batch sampling.
    """

    rank: int = 8
    alpha: float = 16.0
    dropout: float = 0.1
    top_layers: int = 6
    steps: int = 120
    per_intent: int = 12
    lr: float = 3e-3
    warmup: int = 10
    weight_decay: float = 0.01
    temperature: float = 0.1
    seed: int = 0

    def __post_init__(self) -> None:
        for key in ("rank", "top_layers", "steps", "per_intent"):
            value = getattr(self, key)
            if isinstance(value, bool) or not isinstance(value, int) or value < 1:
                raise ParameterError(f"adapter {key} must be a positive integer, got {value!r}")
        if isinstance(self.warmup, bool) or not isinstance(self.warmup, int) or self.warmup < 0:
            raise ParameterError(f"adapter warmup must be a non-negative integer, got {self.warmup!r}")
        if isinstance(self.seed, bool) or not isinstance(self.seed, int) or self.seed < 0:
            raise ParameterError(f"adapter seed must be a non-negative integer, got {self.seed!r}")
        for key in ("alpha", "lr", "temperature"):
            value = getattr(self, key)
            if not isinstance(value, (int, float)) or isinstance(value, bool) or not value > 0:
                raise ParameterError(f"adapter {key} must be a positive number, got {value!r}")
        for key in ("dropout", "weight_decay"):
            value = getattr(self, key)
            if not isinstance(value, (int, float)) or isinstance(value, bool) or not 0 <= value < 1:
                raise ParameterError(f"adapter {key} must be in [0, 1), got {value!r}")


@dataclass(frozen=True)
class Adapter:
    """A trained LoRA adapter for one base encoder.

    Attributes:
        base: the base encoder's name (e.g. ``"all-MiniLM-L6-v2"``).
        base_fingerprint: :meth:`BaseEncoder.fingerprint` of the weights it was trained on.
        env: environment of the training sentences.
        intents: the intents it separates, in order.
        corpus_hash: hash of the training sentences (see :func:`sentences_hash`).
        config: the :class:`AdapterConfig` as a dict.
        layers: indices of the transformer layers that carry LoRA.
        tensors: peft's LoRA state dict as float32 arrays, keyed by parameter name.
    """

    base: str
    base_fingerprint: str
    env: str
    intents: tuple[str, ...]
    corpus_hash: str
    config: dict[str, Any]
    layers: tuple[int, ...]
    tensors: dict[str, np.ndarray] = field(repr=False)

    def meta(self) -> dict[str, Any]:
        """The JSON-able settings (everything but the tensors)."""
        return {"format": ADAPTER_FORMAT, "base": self.base,
                "base_fingerprint": self.base_fingerprint, "env": self.env,
                "intents": list(self.intents), "corpus_hash": self.corpus_hash,
                "config": dict(self.config), "layers": list(self.layers)}

    @property
    def hash(self) -> str:
        """SHA-256 hex digest of :meth:`meta` and every tensor (name, shape, float32 bytes)."""
        digest = hashlib.sha256(json.dumps(self.meta(), sort_keys=True).encode())
        for key in sorted(self.tensors):
            arr = np.ascontiguousarray(self.tensors[key], dtype="<f4")
            digest.update(key.encode() + b"\0" + str(arr.shape).encode() + b"\0")
            digest.update(arr.tobytes())
        return digest.hexdigest()

    @property
    def encoder(self) -> BaseEncoder:
        return base_encoder(self.base)

    def n_parameters(self) -> int:
        return int(sum(a.size for a in self.tensors.values()))

    def save(self, path: str | Path) -> Path:
        """Write the adapter as one ``.npz`` (tensors float32, settings as JSON); returns the path."""
        out = Path(path)
        out.parent.mkdir(parents=True, exist_ok=True)
        meta = json.dumps(self.meta(), sort_keys=True).encode()
        arrays = {_META_KEY: np.frombuffer(meta, dtype=np.uint8)}
        arrays.update({k: np.ascontiguousarray(v, dtype=np.float32) for k, v in self.tensors.items()})
        buffer = io.BytesIO()
        np.savez_compressed(buffer, **arrays)
        tmp = out.with_name(f".{out.name}.tmp")
        tmp.write_bytes(buffer.getvalue())
        tmp.replace(out)
        return out

    @classmethod
    def load(cls, path: str | Path, *, base: str | None = None,
             expect_hash: str | None = None) -> "Adapter":
        """Read an adapter written by :meth:`save`.

        Args:
            base: the base encoder the caller will run it on (name or alias); an adapter of
                another base encoder is refused.
            expect_hash: a hash (or its leading hex digits) the adapter must have.

        Raises:
            ModelError: unreadable file, another base encoder, or another hash.
        """
        src = Path(path)
        label = f"adapter {str(src)!r}"
        try:
            with np.load(src, allow_pickle=False) as data:
                arrays = {k: np.array(data[k]) for k in data.files}
        except FileNotFoundError:
            raise ModelError(f"{label} does not exist") from None
        except (OSError, ValueError) as exc:
            raise ModelError(f"{label} cannot be read: {exc}") from exc
        for key, arr in arrays.items():
            if key != _META_KEY:
                check_plain_array(arr.dtype, arr.shape, f"{label}: array {key!r}", ModelError)
        try:
            meta = json.loads(arrays.pop(_META_KEY).tobytes().decode())
            if meta.get("format") != ADAPTER_FORMAT:
                raise ModelError(f"{label} has format {meta.get('format')!r}; this igprm reads "
                                 f"format {ADAPTER_FORMAT}")
            adapter = cls(str(meta["base"]), str(meta["base_fingerprint"]), str(meta["env"]),
                          tuple(meta["intents"]), str(meta["corpus_hash"]), dict(meta["config"]),
                          tuple(int(i) for i in meta["layers"]),
                          {k: v.astype(np.float32, copy=False) for k, v in arrays.items()})
        except ModelError:
            raise
        except (KeyError, TypeError, ValueError) as exc:
            raise ModelError(f"{label} is not an igprm adapter file ({exc})") from exc
        if base is not None:
            wanted = base_encoder(base).name
            if adapter.base != wanted:
                raise ModelError(f"{label} was trained on base encoder {adapter.base!r}, not "
                                 f"{wanted!r}: it cannot adapt another encoder")
        if expect_hash is not None and not adapter.hash.startswith(expect_hash):
            raise ModelError(f"{label} has hash {adapter.hash[:12]}, expected {expect_hash[:12]}")
        return adapter


def sentences_hash(pairs: Sequence[tuple[str, str]]) -> str:
    """SHA-256 hex digest of the (text, intent) training pairs, in order."""
    return hashlib.sha256(json.dumps([list(p) for p in pairs]).encode()).hexdigest()


def _max_tokens(model_dir: Path) -> int:
    try:
        return int(json.loads((model_dir / "sentence_bert_config.json").read_text())["max_seq_length"])
    except (OSError, ValueError, KeyError):
        return 256


def _lora_config(encoder: BaseEncoder, config: AdapterConfig, num_layers: int) -> Any:
    from peft import LoraConfig

    if config.top_layers > num_layers:
        raise ParameterError(f"top_layers={config.top_layers} but {encoder.name} has only "
                             f"{num_layers} layers")
    layers = list(range(num_layers - config.top_layers, num_layers))
    return LoraConfig(r=config.rank, lora_alpha=config.alpha, lora_dropout=config.dropout,
                      target_modules=list(encoder.lora_targets), layers_to_transform=layers,
                      bias="none")


def _mean_pool(model: Any, tokenizer: Any, texts: Sequence[str], max_tokens: int) -> Any:
    import torch

    batch = tokenizer(list(texts), padding=True, truncation=True, max_length=max_tokens,
                      return_tensors="pt")
    hidden = model(input_ids=batch["input_ids"], attention_mask=batch["attention_mask"]).last_hidden_state
    mask = batch["attention_mask"].unsqueeze(-1).to(hidden.dtype)
    mean = (hidden * mask).sum(dim=1) / mask.sum(dim=1).clamp(min=1e-9)
    return torch.nn.functional.normalize(mean, p=2.0, dim=1)


def supcon_loss(z: Any, labels: Any, temperature: float) -> Any:
    """Supervised contrastive loss of unit rows ``z`` (n, D) with integer ``labels`` (n,):
    the mean over anchors of -mean log-softmax similarity to the anchor's positives."""
    import torch

    n = z.shape[0]
    eye = torch.eye(n, dtype=torch.bool)
    sim = (z @ z.T / temperature).masked_fill(eye, float("-inf"))
    log_prob = sim - torch.logsumexp(sim, dim=1, keepdim=True)
    positive = (labels[:, None] == labels[None, :]) & ~eye
    count = positive.sum(dim=1).clamp(min=1)
    return -(log_prob.masked_fill(~positive, 0.0).sum(dim=1) / count).mean()


def _check_pairs(pairs: Sequence[tuple[str, str]], intents: Sequence[str],
                 per_intent: int) -> dict[str, list[str]]:
    by_intent: dict[str, list[str]] = {k: [] for k in intents}
    for text, intent in pairs:
        if intent not in by_intent:
            raise ParameterError(f"training sentence {text!r} has intent {intent!r}, not one of "
                                 f"{', '.join(intents)}")
        by_intent[intent].append(text)
    for intent, texts in by_intent.items():
        if len(texts) < 2:
            raise ParameterError(f"intent {intent!r} has {len(texts)} training sentences; "
                                 f"contrastive training needs at least 2")
    return by_intent


def train_adapter(env: str, *, corpus: str = "extended", base: str = "all-MiniLM-L6-v2",
                  config: AdapterConfig | None = None,
                  sentences: Sequence[tuple[str, str]] | None = None,
                  progress: bool = True) -> Adapter:
    """Train a LoRA adapter for ``env`` on the seen split of its ``corpus``.

    Args:
        env: "synthetic" or "indoor".
        corpus: packaged corpus whose *seen* split trains it ("extended" or "paper").
        base: base encoder name or alias.
        config: training settings (default :class:`AdapterConfig`).
        sentences: (text, intent) pairs to train on instead of the corpus (e.g. a part of
            the seen split held out for model selection).
        progress: show a tqdm bar.

    Returns the trained :class:`Adapter`; the same arguments give an identical adapter.
    """
    import torch
    from peft import get_peft_model, get_peft_model_state_dict
    from tqdm import tqdm
    from transformers import AutoModel, AutoTokenizer

    from igprm.envs import INTENTS, check_env
    from igprm.instructions import load_corpus

    check_env(env)
    config = config or AdapterConfig()
    encoder = base_encoder(base)
    intents = INTENTS[env]
    if sentences is None:
        sentences = [(s.text, s.intent) for s in load_corpus(env, corpus).split("seen")]
    pairs = [(str(t), str(i)) for t, i in sentences]
    by_intent = _check_pairs(pairs, intents, config.per_intent)

    model_dir = encoder.locate()
    max_tokens = _max_tokens(model_dir)
    torch.manual_seed(config.seed)
    rng = np.random.default_rng(config.seed)
    tokenizer = AutoTokenizer.from_pretrained(str(model_dir))
    model = AutoModel.from_pretrained(str(model_dir), attn_implementation="eager")
    num_layers = int(model.config.num_hidden_layers)
    lora = _lora_config(encoder, config, num_layers)
    model = get_peft_model(model, lora)
    params = [p for p in model.parameters() if p.requires_grad]
    optimiser = torch.optim.AdamW(params, lr=config.lr, weight_decay=config.weight_decay)

    def schedule(step: int) -> float:
        warm = min(1.0, (step + 1) / max(1, config.warmup))
        return warm * max(0.0, 1.0 - step / config.steps)

    scheduler = torch.optim.lr_scheduler.LambdaLR(optimiser, schedule)
    queues: dict[str, list[int]] = {k: [] for k in intents}

    def draw(intent: str) -> list[str]:
        picked: list[int] = []
        while len(picked) < min(config.per_intent, len(by_intent[intent])):
            if not queues[intent]:
                queues[intent] = [int(i) for i in rng.permutation(len(by_intent[intent]))]
            index = queues[intent].pop()
            if index not in picked:
                picked.append(index)
        return [by_intent[intent][i] for i in picked]

    model.train()
    bar = tqdm(range(config.steps), desc=f"adapter {env}", unit="step", disable=not progress)
    for _ in bar:
        texts: list[str] = []
        labels: list[int] = []
        for k, intent in enumerate(intents):
            chosen = draw(intent)
            texts += chosen
            labels += [k] * len(chosen)
        z = _mean_pool(model, tokenizer, texts, max_tokens)
        loss = supcon_loss(z, torch.tensor(labels), config.temperature)
        optimiser.zero_grad(set_to_none=True)
        loss.backward()
        optimiser.step()
        scheduler.step()
        bar.set_postfix(loss=f"{loss.item():.3f}")
    state = get_peft_model_state_dict(model)
    tensors = {k: v.detach().cpu().float().numpy().copy() for k, v in state.items()}
    return Adapter(encoder.name, encoder.fingerprint(), env, tuple(intents), sentences_hash(pairs),
                   asdict(config), tuple(lora.layers_to_transform), tensors)


def merged_sentence_transformer(adapter: Adapter, device: str = "cpu") -> Any:
    """The base ``SentenceTransformer`` with ``adapter`` merged into its weights (torch)."""
    import torch
    from peft import get_peft_model, set_peft_model_state_dict

    encoder = adapter.encoder
    check_base(adapter)
    st_model = load_sentence_transformer(encoder, device)
    transformer = st_model[0].auto_model
    num_layers = int(transformer.config.num_hidden_layers)
    config = AdapterConfig(**adapter.config)
    lora = _lora_config(encoder, config, num_layers)
    peft_model = get_peft_model(transformer, lora)
    state = {k: torch.from_numpy(np.array(v)) for k, v in adapter.tensors.items()}
    result = set_peft_model_state_dict(peft_model, state)
    unexpected = list(getattr(result, "unexpected_keys", []) or [])
    if unexpected:
        raise ModelError(f"adapter {adapter.hash[:12]} has tensors its base model lacks: "
                         f"{', '.join(unexpected[:3])}")
    st_model[0].auto_model = peft_model.merge_and_unload().eval()
    return st_model


def check_base(adapter: Adapter) -> None:
    """Refuse ``adapter`` when the installed base encoder's weights are not those it was
    trained on (:class:`ModelError` naming both fingerprints)."""
    have = adapter.encoder.fingerprint()
    if have != adapter.base_fingerprint:
        raise ModelError(f"adapter {adapter.hash[:12]} was trained on {adapter.base} weights "
                         f"with fingerprint {adapter.base_fingerprint}; the installed "
                         f"{adapter.base} has fingerprint {have}")


def _export_folder(adapter: Adapter, cache_dir: Path | None) -> Path:
    """The cached ONNX export of the merged model, made (once) when missing."""
    root = Path(cache_dir) if cache_dir is not None else onnx_backend.default_cache_dir()
    final = root / "onnx" / f"{adapter.base}+adapter-{adapter.hash[:16]}"
    if (final / onnx_backend.META_FILE).is_file():
        return final
    if not onnx_backend.exporter_available():
        raise ModelError("exporting the adapted encoder to ONNX needs torch, "
                         "sentence-transformers, onnx and onnxscript")
    model_dir = adapter.encoder.locate()
    max_len, dim = onnx_backend.read_sentence_config(model_dir)
    st_model = merged_sentence_transformer(adapter)
    logger.info("exporting %s + adapter %s to ONNX in %s (once)", adapter.base, adapter.hash[:12], final)

    def build(tmp: Path) -> None:
        try:
            onnx_backend._export_graph(st_model, tmp / onnx_backend.ONNX_FILE)
        except Exception as exc:  # the exporter raises many unrelated types
            raise ModelError(f"ONNX export of the adapted {adapter.base} failed: {exc}") from exc
        checks = list(onnx_backend.CHECK_SENTENCES)
        reference = st_model.encode(checks, convert_to_numpy=True, normalize_embeddings=True,
                                    show_progress_bar=False)
        encoder = onnx_backend.OnnxSentenceEncoder(tmp / onnx_backend.ONNX_FILE,
                                                   model_dir / "tokenizer.json", max_len)
        cosine = float(np.min(np.sum(encoder.encode(checks) * reference, axis=1)))
        if not cosine >= onnx_backend.MIN_EXPORT_COSINE:
            raise ModelError(f"ONNX export of the adapted {adapter.base} differs from torch "
                             f"(lowest cosine {cosine:.6f})")
        meta = {"format": onnx_backend.EXPORT_FORMAT, "model": f"{adapter.base}+adapter",
                "adapter_hash": adapter.hash, "source": str(model_dir), "dim": dim,
                "max_seq_length": max_len, "opset": onnx_backend.OPSET,
                "check_min_cosine": cosine}
        (tmp / onnx_backend.META_FILE).write_text(json.dumps(meta, indent=2) + "\n")

    return onnx_backend.atomic_publish(final, build)




class AdaptedEmbedder(LocalEmbedder):
    """A base encoder with an :class:`Adapter` merged in: float32 (n, D) unit rows.

    Args:
        adapter: the adapter (its base encoder must be installed with the same weights).
        ref: how the adapter was named (``"synthetic"`` for a bundled one, or a file path);
            the embedder's ``name`` is ``"<alias>+adapter:<ref>@<hash[:12]>"``, which
            :func:`igprm.embed.get_embedder` resolves back to this adapter, checking the hash.
        backend: "auto" (ONNX Runtime when possible, else torch), "onnx" or "torch".
        cache_dir: root of the ONNX export cache.
        threads: ONNX Runtime threads (None: its default).
    """

    kind = "adapted-encoder"

    def __init__(self, adapter: Adapter, ref: str, backend: str = "auto",
                 cache_dir: str | Path | None = None, threads: int | None = None,
                 batch_size: int = 32) -> None:
        super().__init__(backend, batch_size, cache_dir, threads)
        self.adapter = adapter
        encoder = adapter.encoder
        self.name = f"{encoder.alias}+adapter:{ref}@{adapter.hash[:12]}"
        self.dim = encoder.dim

    def _open_onnx(self) -> Encode:
        if not onnx_backend.runtime_available():
            raise ModelError("the ONNX backend needs onnxruntime and tokenizers")
        check_base(self.adapter)
        folder = _export_folder(self.adapter, self.cache_dir)
        tokenizer = self.adapter.encoder.locate() / "tokenizer.json"
        encoder, meta = onnx_backend.load_export(folder, tokenizer, self.threads)
        if meta.get("adapter_hash") != self.adapter.hash:
            raise ModelError(f"ONNX export in {folder} is of adapter {str(meta.get('adapter_hash'))[:12]}, "
                             f"expected {self.adapter.hash[:12]}; delete the folder to export again")
        return lambda texts: encoder.encode(texts, self.batch_size)

    def _open_torch(self) -> Encode:
        return sentence_transformer_encode(merged_sentence_transformer(self.adapter), self.batch_size)

    def _fatal(self, exc: ModelError) -> bool:
        return "fingerprint" in str(exc)  # other base weights installed: torch would be wrong too

    def __repr__(self) -> str:
        return f"AdaptedEmbedder(name={self.name!r}, backend={self._backend or self.requested_backend!r})"


def adapter_config_from(options: Mapping[str, Any]) -> AdapterConfig:
    """An :class:`AdapterConfig` from a mapping, refusing unknown keys."""
    known = set(AdapterConfig.__dataclass_fields__)
    unknown = sorted(set(options) - known)
    if unknown:
        raise ParameterError(f"unknown adapter setting(s) {', '.join(unknown)}; known: "
                             f"{', '.join(sorted(known))}")
    return AdapterConfig(**dict(options))
