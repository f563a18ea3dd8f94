"""HFF: per-layer Linear+LayerNorm, softmax fusion weights, MLP, f + f_up + f_down."""
from __future__ import annotations

import pytest
import torch

from mka_perception.model.hff import HFFConfig, HierarchicalFeatureFusion, multi_scale


def test_fusion_shapes_and_softmax_alpha():
    hff = HierarchicalFeatureFusion(12, 3, HFFConfig(proj_dim=10, mlp_dim=8, feature_dim=6))
    layers = [torch.randn(2, 12, 4, 5) for _ in range(3)]
    out = hff(layers)
    assert out.shape == (2, 6, 4, 5)
    torch.testing.assert_close(hff.alpha.sum(), torch.tensor(1.0))
    assert isinstance(hff.proj[0][1], torch.nn.LayerNorm)
    with pytest.raises(ValueError, match="expects 3 layers"):
        hff(layers[:2])


def test_fusion_is_per_pixel_before_the_multiscale_sum():
    hff = HierarchicalFeatureFusion(4, 3, HFFConfig(mlp_dim=4, feature_dim=3))
    layers = [torch.randn(1, 4, 3, 3) for _ in range(3)]
    changed = [layer.clone() for layer in layers]
    for layer in changed:
        layer[0, :, 0, 0] += 10.0
    with torch.no_grad():
        delta = (hff(changed) - hff(layers)).abs().sum(1)[0]
    assert delta[2, 2] < delta[0, 0]            # far cell barely touched (only via resampling)


def test_multi_scale_of_a_constant_map_is_three_times_it():
    f = torch.full((1, 2, 6, 8), 1.5)
    torch.testing.assert_close(multi_scale(f), torch.full((1, 2, 6, 8), 4.5))


@pytest.mark.parametrize("shape", [(1, 5, 32, 32), (2, 3, 7, 5), (1, 4, 1, 3)])
def test_multi_scale_equals_resizing_the_map_up_and_down_and_back(shape):
    import torch.nn.functional as F

    def resize(x, size):
        return F.interpolate(x, size=size, mode="bilinear", align_corners=False)

    f = torch.randn(*shape, generator=torch.Generator().manual_seed(0))
    h, w = shape[-2:]
    expected = (f + resize(resize(f, (2 * h, 2 * w)), (h, w))
                + resize(resize(f, (max(1, h // 2), max(1, w // 2))), (h, w)))
    torch.testing.assert_close(multi_scale(f), expected, atol=1e-5, rtol=1e-5)
    channels_last = f.permute(0, 2, 3, 1).contiguous().permute(0, 3, 1, 2)   # as the MLP gives it
    torch.testing.assert_close(multi_scale(channels_last), expected, atol=1e-5, rtol=1e-5)


def test_multi_scale_trains_after_an_inference_call_of_the_same_size():
    f = torch.randn(1, 3, 6, 6)
    with torch.inference_mode():
        multi_scale(f)                                   # caches the resampling matrices
    trainable = f.clone().requires_grad_(True)
    multi_scale(trainable).sum().backward()
    assert trainable.grad is not None and torch.isfinite(trainable.grad).all()
