"""Experiments of the seed papers: one script per experiment, runnable as
``python -m hmmotion.experiments.<name> --out DIR --seed N`` (``--quick`` for the small version the smoke tests
run). Each prints the paper's table beside ours and writes PNG figures (matplotlib, Agg backend)."""
