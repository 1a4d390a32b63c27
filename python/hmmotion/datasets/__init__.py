"""Datasets: real human demonstrations (LASA) and scene generators."""
from hmmotion.datasets.lasa import LasaShape, lasa_features, lasa_shape_names, load_lasa

__all__ = ["LasaShape", "lasa_features", "lasa_shape_names", "load_lasa"]
