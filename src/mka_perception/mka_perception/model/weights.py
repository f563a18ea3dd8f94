"""Loading DINOv2 backbone weights from a local file (no hub download).

Accepted layouts, detected from the keys:

- ``timm``: the state dict of ``timm.create_model("vit_*_patch14_dinov2")``
  (``cls_token``, ``pos_embed``, ``patch_embed.proj.*``, ``blocks.N.*``, ``norm.*``).
- ``dinov2``: the original facebookresearch checkpoint (``dinov2_vits14_pretrain.pth``):
  the same names plus ``mask_token``, optionally chunked blocks ``blocks.C.N.*``.

Either may be wrapped (``{"model": ...}``, ``{"state_dict": ...}``, ``{"teacher": ...}``)
or prefixed (``module.``, ``backbone.``). Position embeddings of another grid size (DINOv2
ships 518 px = 37x37) are resampled to the model's grid. Anything else that does not fit
raises :class:`WeightsError` naming the keys/shapes at fault.
"""
from __future__ import annotations

import hashlib
import logging
import pickle
import re
import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import Mapping

import torch
from timm.layers import resample_abs_pos_embed
from torch import nn

LOG = logging.getLogger(__name__)
_WRAPPERS = ("state_dict", "model", "teacher", "student")
_PREFIXES = ("module.", "backbone.", "vit.")
_CHUNKED_BLOCK = re.compile(r"^blocks\.\d+\.(\d+)\.")


class WeightsError(ValueError):
    """A weights file is missing, unreadable, or does not fit the architecture."""


@dataclass(frozen=True)
class WeightsInfo:
    """What was loaded: the file, its detected layout and its SHA-256 (backbone identity)."""

    path: str
    layout: str
    sha256: str


def file_sha256(path: str | Path) -> str:
    digest = hashlib.sha256()
    with open(path, "rb") as handle:
        for block in iter(lambda: handle.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def load_torch_file(path: str | Path, what: str, error_type: type[Exception]) -> object:
    """``torch.load`` (tensors only, onto the CPU) with clear errors: ``error_type`` saying
    "<what> '<path>' does not exist" or "... is corrupt or truncated (<reason>)"."""
    path = Path(path).expanduser()
    if not path.is_file():
        raise error_type(f"{what} {str(path)!r} does not exist")
    try:
        return torch.load(path, map_location="cpu", weights_only=True)
    except (RuntimeError, EOFError, pickle.UnpicklingError, ValueError, OSError) as error:
        raise error_type(f"{what} {str(path)!r} is corrupt or truncated "
                         f"({type(error).__name__}: {error})") from error


def read_state_dict(path: str | Path) -> dict[str, torch.Tensor]:
    """Read a tensor state dict from ``path``, unwrapping and stripping common prefixes."""
    data = load_torch_file(path, "backbone weights file", WeightsError)
    while isinstance(data, Mapping) and any(key in data for key in _WRAPPERS):
        data = data[next(key for key in _WRAPPERS if key in data)]
    if not isinstance(data, Mapping) or not all(isinstance(v, torch.Tensor) for v in data.values()):
        raise WeightsError(f"{str(path)!r} does not hold a tensor state dict")
    state = dict(data)
    for prefix in _PREFIXES:
        if state and all(key.startswith(prefix) for key in state):
            state = {key[len(prefix):]: value for key, value in state.items()}
    return state


def detect_layout(state: Mapping[str, torch.Tensor]) -> str:
    """``"dinov2"`` or ``"timm"``; raises :class:`WeightsError` for anything else."""
    if not {"cls_token", "pos_embed", "patch_embed.proj.weight"} <= set(state):
        raise WeightsError("state dict is not a DINOv2 ViT (no cls_token/pos_embed/"
                           f"patch_embed.proj.weight); first keys: {sorted(state)[:5]}")
    if "mask_token" in state or any(_CHUNKED_BLOCK.match(key) for key in state):
        return "dinov2"
    return "timm"


def dinov2_to_timm(state: Mapping[str, torch.Tensor]) -> dict[str, torch.Tensor]:
    """Rename an original DINOv2 state dict to timm names (drop ``mask_token``, unchunk)."""
    return {_CHUNKED_BLOCK.sub(r"blocks.\1.", key): value for key, value in state.items()
            if key != "mask_token"}


def _fit_pos_embed(state: dict[str, torch.Tensor], vit: nn.Module) -> None:
    target = vit.pos_embed
    source = state["pos_embed"]
    if source.ndim != 3 or source.shape[-1] != target.shape[-1]:
        raise WeightsError(f"pos_embed {tuple(source.shape)} does not fit the model's "
                           f"{tuple(target.shape)} (wrong ViT size?)")
    if source.shape != target.shape:
        grid = vit.patch_embed.grid_size
        state["pos_embed"] = resample_abs_pos_embed(source, new_size=list(grid),
                                                    num_prefix_tokens=vit.num_prefix_tokens)


def load_backbone_weights(vit: nn.Module, path: str | Path) -> WeightsInfo:
    """Load ``path`` (timm or DINOv2 layout) into a timm ViT, strictly."""
    state = read_state_dict(path)
    layout = detect_layout(state)
    if layout == "dinov2":
        state = dinov2_to_timm(state)
    _fit_pos_embed(state, vit)
    expected = vit.state_dict()
    missing = sorted(set(expected) - set(state))
    unexpected = sorted(set(state) - set(expected))
    wrong = [f"{key} {tuple(state[key].shape)} != {tuple(expected[key].shape)}"
             for key in sorted(set(state) & set(expected)) if state[key].shape != expected[key].shape]
    if missing or unexpected or wrong:
        raise WeightsError(f"{str(path)!r} ({layout} layout) does not fit the backbone: "
                           f"missing {missing[:5]}{'...' if len(missing) > 5 else ''}, "
                           f"unexpected {unexpected[:5]}{'...' if len(unexpected) > 5 else ''}, "
                           f"shape mismatch {wrong[:5]}")
    vit.load_state_dict(state, strict=True)
    return WeightsInfo(str(path), layout, file_sha256(path))


def warn_random_init(name: str) -> None:
    """Loud warning for a backbone without weights (its features are meaningless)."""
    message = (f"NO BACKBONE WEIGHTS given for {name}: using RANDOM initialisation. Keypoints "
               "will be meaningless; use this for tests and demos only.")
    LOG.warning(message)
    warnings.warn(message, RuntimeWarning, stacklevel=2)
