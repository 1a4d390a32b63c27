"""Key body parts (seed 003 sec. III) on holosoma-retargeting's climbing mocap (issue 15): the moving hand is key at
the end states of its transports. Runs on the installed data; skipped without holosoma-retargeting (CI installs it)."""

import numpy as np
import pytest
from figures import check_png


def test_climbing_key_features_find_the_moving_hand(tmp_path):
    from hmmotion.experiments import climbing_library as cl
    from hmmotion.experiments import mocap_association as m

    if cl.climb_root() is None:
        pytest.skip("holosoma-retargeting is not installed")
    lines = m.climbing_key_features(tmp_path, seed=0)
    text = "".join(lines)
    for hand in ("left", "right"):
        for measure in ("variance", "std"):
            check_png(tmp_path / f"climbing_key_features_{hand}_hand_transports_{measure}.png")
        row = next(r for r in text.splitlines() if r.startswith(f"| {hand}-hand transports | variance"))
        cells = [c.strip() for c in row.strip("|").split("|")]
        # the only key part under the variance threshold is the moving hand, and its least-spread state is the last
        assert cells[2].startswith(f"{hand}_hand (states") and "," not in cells[2].split(")")[1], row
        assert cells[3] == f"{hand}_hand (state 10 of 10)", row


def test_key_parts_table_finds_a_constant_offset(tmp_path):
    from hmmotion.experiments import mocap_association as m

    rng = np.random.default_rng(0)
    seqs = [rng.normal(0, 1.0, 3) + np.cumsum(rng.normal(0, 0.05, (40, 3)), axis=0) for _ in range(6)]
    rel = {"fixed": [np.full((40, 3), 0.3) + rng.normal(0, 1e-3, (40, 3)) for _ in seqs], "moving": seqs}
    text = m.key_parts_table({"toy": rel}, tmp_path, "toy", "toy", seed=0, K=4)
    row = next(r for r in text.splitlines() if r.startswith("| toy | variance"))
    assert "fixed (states 1, 2, 3, 4)" in row and "moving (" not in row.split("|")[3], row
