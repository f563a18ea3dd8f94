"""Weakly supervised CMKA training: FAH data, the exocentric branch, losses and the trainer.

Modules:

- :mod:`.curves` — Training curves as PNG: the losses and the validation metrics per epoch of
  a run.
- :mod:`.distributed` — Data-parallel training context: one process per device, started by
  ``torchrun``.
- :mod:`.exo_branch` — The exocentric branch of CMKA (paper Sec. III-A.3, after LOCATE): CAM
  head, Extract, PartSelect.
- :mod:`.fah_dataset` — Reading an FAH-layout dataset (docs/design.md section 7).
- :mod:`.losses` — CMKA training losses: ``L = L_cls + L_cos`` (paper Eq. 6-7).
- :mod:`.prompt_regions` — Object regions of an RGB image from its prompt point (FAH has no
  depth; SAM weights are optional).
- :mod:`.provenance` — Shipping a trained checkpoint with its provenance: where its data,
  training and figures came from (``mka-ship-checkpoint``).
- :mod:`.supervised` — Upper bound of what the features allow: the selector trained on
  ground-truth keypoints.
- :mod:`.trainer` — Weakly supervised CMKA training: ``L = L_cls + L_cos`` on FAH-layout
  data (paper Sec. III-A.3).
"""
