"""Experiments of the seed papers: one script per experiment, `python -m hmmotion.experiments.<name> --out DIR --seed N`."""
