"""The CMKA keypoint model (paper Sec. III-A), in small modules:

- :mod:`.backbone`   DINOv2 ViT-S/14 or ViT-B/14 (timm), last three layers, preprocessing.
- :mod:`.weights`    loading timm or original DINOv2 state dicts from a local file.
- :mod:`.hff`        hierarchical feature fusion + multi-scale sum (trainable).
- :mod:`.candidates` LMSC candidate keypoints: PCA + K-means per region (not trainable).
- :mod:`.selector`   differentiable per-role selection conditioned on the affordance, f_gk.
- :mod:`.cmka`       the ``nn.Module`` tying them, and its config.
- :mod:`.checkpoint` the one-file checkpoint format.

Pixel convention everywhere: a keypoint is ``(u, v)`` = (column, row) in pixels of the
image given to the model, integer ``u`` being the column index of a pixel whose centre is
at ``u + 0.5`` in continuous coordinates. Feature maps are ``(C, h, w)`` (rows, columns).
"""
