"""DINOv2 backbone through timm: image preprocessing and the last three layers' patch grids.

Architectures: ``vit_small_patch14_dinov2`` (default, ViT-S/14) and
``vit_base_patch14_dinov2`` (ViT-B/14, the authors' release). The input side must be a
multiple of the 14-pixel patch (448 -> a 32x32 grid). The backbone is frozen by default:
CMKA trains the layers on top of it.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np
import timm
import torch
import torch.nn.functional as F
from torch import nn

SUPPORTED_BACKBONES = ("vit_small_patch14_dinov2", "vit_base_patch14_dinov2")
PATCH_SIZE = 14
IMAGENET_MEAN = (0.485, 0.456, 0.406)
IMAGENET_STD = (0.229, 0.224, 0.225)


@dataclass
class BackboneConfig:
    """Identity of the backbone architecture (stored in every checkpoint).

    ``depth``/``embed_dim``/``num_heads`` of 0 keep the architecture's values; other
    values build a smaller ViT of the same family (tests and demos only).
    ``mean``/``std`` are the per-channel RGB normalisation (values in 0..1).
    """

    name: str = "vit_small_patch14_dinov2"
    image_size: int = 448
    depth: int = 0
    embed_dim: int = 0
    num_heads: int = 0
    num_layers_out: int = 3
    mean: tuple[float, float, float] = IMAGENET_MEAN
    std: tuple[float, float, float] = IMAGENET_STD

    def validate(self) -> None:
        if self.name not in SUPPORTED_BACKBONES:
            raise ValueError(f"backbone {self.name!r} is not one of {SUPPORTED_BACKBONES}")
        if self.image_size <= 0 or self.image_size % PATCH_SIZE:
            raise ValueError(f"backbone image_size must be a positive multiple of {PATCH_SIZE}, "
                             f"got {self.image_size}")
        if len(self.mean) != 3 or len(self.std) != 3 or min(self.std) <= 0:
            raise ValueError(f"mean/std must be 3 values each with std > 0, got {self.mean}, {self.std}")

    @property
    def grid_size(self) -> int:
        """Patch grid side (``image_size / 14``)."""
        return self.image_size // PATCH_SIZE


class DinoBackbone(nn.Module):
    """A timm DINOv2 ViT returning the last ``num_layers_out`` blocks as ``(B, C, h, w)`` maps."""

    def __init__(self, config: BackboneConfig) -> None:
        super().__init__()
        config.validate()
        self.config = config
        overrides = {key: value for key, value in (("depth", config.depth),
                                                   ("embed_dim", config.embed_dim),
                                                   ("num_heads", config.num_heads)) if value}
        self.vit = timm.create_model(config.name, pretrained=False, num_classes=0,
                                     img_size=config.image_size, **overrides)
        if config.num_layers_out > len(self.vit.blocks):
            raise ValueError(f"num_layers_out {config.num_layers_out} exceeds the "
                             f"{len(self.vit.blocks)} blocks of {config.name}")
        self.register_buffer("mean", torch.tensor(config.mean).view(1, 3, 1, 1), persistent=False)
        self.register_buffer("std", torch.tensor(config.std).view(1, 3, 1, 1), persistent=False)
        self.vit.requires_grad_(False)

    @property
    def embed_dim(self) -> int:
        return int(self.vit.embed_dim)

    def preprocess(self, rgb: np.ndarray | Sequence[np.ndarray]) -> torch.Tensor:
        """RGB ``uint8`` image(s) ``(H, W, 3)`` -> normalised ``(B, 3, S, S)`` float tensor.

        The image is resized (bilinear, antialiased) to ``image_size`` squared and
        normalised once with ``mean``/``std``. Input must be RGB; convert BGR first.
        """
        images = [rgb] if isinstance(rgb, np.ndarray) and rgb.ndim == 3 else list(rgb)
        tensors = []
        for image in images:
            image = np.asarray(image)
            if image.ndim != 3 or image.shape[2] != 3 or image.dtype != np.uint8:
                raise ValueError(f"expected an RGB uint8 image (H, W, 3), got {image.dtype} "
                                 f"{image.shape}")
            # channel-major (NCHW-contiguous) input: the resize runs ~1.3x faster than on
            # the channels-last view of the HWC array, with the same values
            tensor = torch.from_numpy(np.ascontiguousarray(image.transpose(2, 0, 1)))[None].float()
            size = (self.config.image_size, self.config.image_size)
            tensors.append(F.interpolate(tensor / 255.0, size=size, mode="bilinear",
                                         align_corners=False, antialias=True))
        batch = (tensors[0] if len(tensors) == 1 else torch.cat(tensors)).to(self.mean.device)
        return batch.sub_(self.mean).div_(self.std)   # in place: the batch is our own tensor

    def forward(self, pixel_values: torch.Tensor) -> list[torch.Tensor]:
        """``(B, 3, S, S)`` normalised images -> last layers (final LayerNorm applied, as DINOv2
        does), each ``(B, C, S/14, S/14)``: a channels-first view of the patch-token rows
        ``(B, S/14, S/14, C)``, which the HFF's row-wise layers then read without a copy."""
        side = self.config.image_size
        if pixel_values.ndim != 4 or tuple(pixel_values.shape[1:]) != (3, side, side):
            raise ValueError(f"backbone expects (B, 3, {side}, {side}) input, got "
                             f"{tuple(pixel_values.shape)}")
        tokens = self.vit.forward_intermediates(pixel_values, indices=self.config.num_layers_out,
                                                intermediates_only=True, output_fmt="NLC",
                                                norm=True)                 # [(B, h*w, C)]
        grid = self.vit.patch_embed.dynamic_feat_size((side, side))
        return [rows.reshape(rows.shape[0], *grid, rows.shape[-1]).permute(0, 3, 1, 2)
                for rows in tokens]
