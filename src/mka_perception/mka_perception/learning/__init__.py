"""Weakly supervised CMKA training: FAH data, the exocentric branch, losses and the trainer."""
