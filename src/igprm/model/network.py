"""The instruction-conditioned cost network: map channels + a broadcast instruction
embedding -> a backbone -> one-channel cost logits of the same H x W.

Input channels, in order: occupancy (float 0/1, 1 = obstacle), then each extra map layer
in ``layer_names`` order (for example ``step_height``), then the ``embed_dim`` entries of
the projected instruction embedding, each repeated over H x W. ``in_channels`` of the
backbone is therefore ``1 + len(layer_names) + embed_dim``.

Derived channels (``derived={"clearance_px": K}``, the building model): after padding,
the network appends one channel computed from occupancy inside the graph (so torch, ONNX
and tiled prediction agree): the clearance to the nearest obstacle in pixels, clipped at
``K`` and divided by ``K`` (alternating 3x3 square and plus-shaped dilations, an octagonal
approximation of the Euclidean distance; the outside of the map is not an obstacle for it).
``in_channels`` then counts it too.

Any H x W works: maps are padded at the bottom and right up to the backbone's
``size_multiple`` (32 for vgg16, 8 for the light U-Nets) and the output is cropped back.
Padding treats the outside of the map as obstacle (occupancy padded with 1, as a robot may
never leave the map) and repeats the border values of the other layers.
"""

from __future__ import annotations

from typing import Any, Mapping, Sequence

import torch
from torch import nn
from torch.nn import functional as F

from igprm.errors import ModelError
from igprm.model.backbones import create_backbone
from igprm.model.channels import map_channels  # noqa: F401  (kept importable from here)


def clearance_channel(occupancy: torch.Tensor, steps: int) -> torch.Tensor:
    """float (N, 1, H, W) in [0, 1]: clearance to the nearest obstacle (occupancy
    (N, 1, H, W), 1 = obstacle) as the number of dilations a cell stays free (its centre
    distance in px minus one, octagonal metric), clipped at ``steps`` and divided by it."""
    cur = occupancy
    total = torch.zeros_like(occupancy)
    for i in range(steps):
        if i % 2 == 0:
            cur = F.max_pool2d(cur, 3, stride=1, padding=1)
        else:
            cur = torch.maximum(F.max_pool2d(cur, (1, 3), stride=1, padding=(0, 1)),
                                F.max_pool2d(cur, (3, 1), stride=1, padding=(1, 0)))
        total = total + (1.0 - cur)
    return total * (1.0 / steps) * (1.0 - occupancy)


def _check_derived(derived: Mapping[str, Any] | None) -> dict[str, int]:
    out = dict(derived or {})
    unknown = sorted(set(out) - {"clearance_px"})
    if unknown:
        raise ModelError(f"unknown derived channel(s) {', '.join(unknown)}; known: clearance_px")
    k = out.get("clearance_px")
    if k is not None and (isinstance(k, bool) or not isinstance(k, int) or k < 1):
        raise ModelError(f"derived clearance_px must be a positive integer, got {k!r}")
    return out


def _fusable(stem: nn.Module | None, in_channels: int) -> bool:
    if not isinstance(stem, nn.Conv2d) or stem.in_channels != in_channels:
        return False
    k = stem.kernel_size
    return (k[0] == k[1] and k[0] % 2 == 1 and stem.stride == (1, 1) and stem.dilation == (1, 1)
            and stem.groups == 1 and stem.padding == (k[0] // 2, k[1] // 2) and stem.padding_mode == "zeros")


def conditioned_stem(conv: nn.Conv2d, maps: torch.Tensor, embedding: torch.Tensor) -> torch.Tensor:
    """``conv(cat([maps, embedding broadcast over H x W]))`` without building the broadcast.

    The embedding channels are constant over the image, so their contribution at a pixel is
    the sum, over the kernel taps that fall inside the image (zero padding elsewhere), of
    ``weight[:, map channels:, tap] @ embedding``: a (taps x H*W) validity mask (from
    ``unfold`` of ones) times per-sample (out, taps) coefficients.

    Args:
        conv: stride-1 ``nn.Conv2d`` with "same" zero padding over ``C + d`` input channels.
        maps: (N, C, H, W); embedding: (N, d).

    Returns:
        (N, out_channels, H, W), equal to the plain computation up to rounding.
    """
    c = maps.shape[1]
    weight = conv.weight
    k = conv.kernel_size[0]
    out = F.conv2d(maps, weight[:, :c], conv.bias, padding=k // 2)
    n, o, h, w = out.shape
    taps = F.unfold(torch.ones(1, 1, h, w, dtype=out.dtype, device=out.device), k, padding=k // 2)[0]
    coeff = torch.einsum("oct,nc->not", weight[:, c:].flatten(2).to(out.dtype), embedding.to(out.dtype))
    return out + (coeff @ taps).view(n, o, h, w)


class CostNet(nn.Module):
    """Conditioning wrapper around a registered backbone.

    Args:
        backbone: registered backbone name (see :func:`igprm.model.backbones.available_backbones`).
        embed_dim: length d of the (projected) instruction embedding.
        layer_names: names of the extra map layers after occupancy, in channel order.
        backbone_kwargs: keyword arguments for the backbone factory.
        derived: channels computed inside the network (module docstring), e.g.
            ``{"clearance_px": 16}``; None or empty: none (the paper's models).
    """

    def __init__(self, backbone: str, embed_dim: int, layer_names: Sequence[str] = (),
                 backbone_kwargs: Mapping[str, Any] | None = None,
                 derived: Mapping[str, Any] | None = None) -> None:
        super().__init__()
        if isinstance(embed_dim, bool) or not isinstance(embed_dim, int) or embed_dim < 1:
            raise ModelError(f"embed_dim must be a positive integer, got {embed_dim!r}")
        names = [str(n) for n in layer_names]
        if len(set(names)) != len(names):
            raise ModelError(f"layer names must be distinct, got {names}")
        kwargs = dict(backbone_kwargs or {})
        self.derived = _check_derived(derived)
        self.n_map_channels = 1 + len(names)
        n_derived = 1 if self.derived.get("clearance_px") else 0
        self.embed_dim = embed_dim
        self.config: dict[str, Any] = {
            "backbone": backbone,
            "backbone_kwargs": kwargs,
            "embed_dim": embed_dim,
            "layer_names": names,
            "in_channels": self.n_map_channels + n_derived + embed_dim,
        }
        if self.derived:
            self.config["derived"] = dict(self.derived)
        self.backbone = create_backbone(backbone, self.config["in_channels"], **kwargs)
        self.size_multiple = int(getattr(self.backbone, "size_multiple", 1))
        self.channels_last = False
        #: compute the backbone's first convolution without materialising the broadcast
        #: embedding (see :func:`conditioned_stem`); False = the plain concatenation.
        self.fused_stem = _fusable(getattr(self.backbone, "stem", None), self.config["in_channels"])

    def set_channels_last(self, enabled: bool = True) -> "CostNet":
        """Store weights and run convolutions in channels_last memory format (faster on CPU)."""
        self.channels_last = bool(enabled)
        fmt = torch.channels_last if enabled else torch.contiguous_format
        self.to(memory_format=fmt)
        return self

    def pad(self, maps: torch.Tensor) -> torch.Tensor:
        """Pad maps (N, C, H, W) at the bottom and right to multiples of ``size_multiple``:
        occupancy with 1 (outside = obstacle), other layers by repeating their border."""
        h, w = maps.shape[-2:]
        m = self.size_multiple
        pad_h, pad_w = (-h) % m, (-w) % m
        if not (pad_h or pad_w):
            return maps
        pad = (0, pad_w, 0, pad_h)
        occ = F.pad(maps[:, :1], pad, mode="constant", value=1.0)
        if maps.shape[1] == 1:
            return occ
        rest = F.pad(maps[:, 1:], pad, mode="replicate")
        return torch.cat([occ, rest], dim=1)

    def forward(self, maps: torch.Tensor, embedding: torch.Tensor) -> torch.Tensor:
        """Cost logits.

        Args:
            maps: float (N, 1 + len(layer_names), H, W), see :func:`map_channels`.
            embedding: float (N, embed_dim), projected instruction embeddings.

        Returns:
            float (N, 1, H, W) logits; ``torch.sigmoid`` gives costs in [0, 1].
        """
        if maps.ndim != 4 or maps.shape[1] != self.n_map_channels:
            raise ModelError(f"maps must be (N, {self.n_map_channels}, H, W), got {tuple(maps.shape)}")
        if embedding.ndim != 2 or embedding.shape != (maps.shape[0], self.embed_dim):
            raise ModelError(f"embedding must be ({maps.shape[0]}, {self.embed_dim}), got {tuple(embedding.shape)}")
        h, w = maps.shape[-2:]
        return self.forward_padded(self.pad(maps), embedding)[:, :, :h, :w]

    def forward_padded(self, padded: torch.Tensor, embedding: torch.Tensor) -> torch.Tensor:
        """Logits for maps already padded to ``size_multiple`` (see :meth:`pad`); no checks."""
        k = self.derived.get("clearance_px")
        if k:
            padded = torch.cat([padded, clearance_channel(padded[:, :1], int(k))], dim=1)
        if self.fused_stem:
            if self.channels_last:
                padded = padded.contiguous(memory_format=torch.channels_last)
            y = conditioned_stem(self.backbone.stem, padded, embedding)
            if self.channels_last:
                y = y.contiguous(memory_format=torch.channels_last)
            return self.backbone(y, stem_done=True)
        n, _, ph, pw = padded.shape
        cond = embedding.to(padded.dtype)[:, :, None, None].expand(n, self.embed_dim, ph, pw)
        x = torch.cat([padded, cond], dim=1)
        if self.channels_last:
            x = x.contiguous(memory_format=torch.channels_last)
        return self.backbone(x)
