# mka-pretrain-backbone defaults (ROS parameter layout; read by mka_perception.pretrain_backbone).
# Per-patch part classification of the train split's rendered part masks (mka-sim-fah
# --part-masks); the backbone architecture comes from config/train.yaml (model.backbone).
# epochs 100 / lr 0.001 chosen over 60 / 0.0005 on the val split (docs/learning.md).
mka_pretrain_backbone:
  ros__parameters:
    epochs: 100
    batch_size: 16
    lr: 0.001                   # AdamW peak; linear warm-up, then cosine to 0
    weight_decay: 0.05
    warmup_epochs: 3
    balance: 0.5                # part loss weight = frequency ** -balance (0 none, 1 inverse frequency)
    holdout_fraction: 0.125     # train images held out and scored each epoch (never trained on)
    flip: true
    crop_scale: [0.7, 1.0]      # random square crop side / image side
    colour_jitter: 0.3          # brightness / contrast / saturation, relative
    seed: 0
