"""Training and evaluating risk models: splits on disk, trainer, metrics.

Checkpoints (saving and loading) live in :mod:`ggtp.models.checkpoint`.
"""
