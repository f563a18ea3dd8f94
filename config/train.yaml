# mka-train defaults (ROS parameter layout; read by mka_perception.train). The shipped cell
# checkpoint was trained with these on mka-sim-fah data, with a RANDOM small ViT backbone (no
# DINOv2 weights exist in this environment); they were chosen earlier on cartoon data.
mka_train:
  ros__parameters:
    epochs: 8
    batch_size: 8
    exo_per_ego: 3
    seed: 0
    device: cpu
    backbone_weights: ""          # timm / DINOv2 state dict; empty = random init (saved in the checkpoint)
    val_limit: 0
    mixed_precision: true         # bfloat16 autocast on CUDA (ignored on the CPU)
    model:
      backbone: {name: vit_small_patch14_dinov2, image_size: 224, depth: 4, embed_dim: 192, num_heads: 3}
      hff: {proj_dim: 0, mlp_dim: 256, feature_dim: 256}
      selector: {key_dim: 128, keypoint_feature_dim: 0, disc_radius_px: 12.0, temperature: 1.0}   # 0: f_gk in the frozen exo feature space (no shortcut)
    optim:
      lr: 0.01                    # paper: SGD lr 0.01 (release 1e-3); x2 biases, x10/x20 heads
      momentum: 0.9
      weight_decay: 0.0005
      step_size: 6
      gamma: 0.1
    exo: {cam_threshold: 0.6, num_prototypes: 3, part_threshold: 0.15,     # used by target: prototype
          target: occluded, occluded_fraction: 0.2}   # f_op = ego object part hidden by the hand in exo
