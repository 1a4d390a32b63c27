"""Seed 001's drawing experiment on the executors of hmmotion.parallel (issue 18): a trial is a pure cell function of
plain data, so a tiny grid gives the same metric bytes serially and on two worker processes; run_trial's deprecated
``seed`` keyword still works."""

import json
import pickle

import numpy as np
import pytest

pytest.importorskip("mujoco")

from hmmotion import robots  # noqa: E402
from hmmotion.experiments import smc_drawing as sd  # noqa: E402
from hmmotion.parallel import run_grid  # noqa: E402


@pytest.fixture(scope="module")
def trained():
    """--quick sizes: 2 demonstrations of the horizontal line, a 20-state model."""
    q_home = sd.q_home_pose(robots.load("panda"))
    _, demos = sd.record_demos("horizontal", 2, np.random.default_rng(0), q_home)
    seqs = sd.training_sequences(demos)
    hmm = sd.train(seqs, 20, 0)
    return hmm, sd.force_profile(hmm, seqs, demos), q_home


def _metric_bytes(outs) -> bytes:
    """Every trial's metrics (floats by repr) and force trace, as bytes."""
    text = json.dumps([{k: repr(v) for k, v in sorted(o["metrics"].items())} for o in outs])
    return text.encode() + b"".join(np.ascontiguousarray(o["force"]).tobytes() for o in outs)


def test_trials_are_identical_serial_and_on_two_processes(trained):
    hmm, profile, q_home = trained
    # a contact stiffness given (not measured) so that the gentle kind runs; 4 s trials on the training board: the
    # approach, the first contact and the start of the stroke
    cfg = sd.Settings(n_particles=100, contact_stiffness=6.3e4)
    center = np.array([sd.BOARD_X, 0.0, sd.TIP_START[2]])
    spec = sd.trial_spec("", "horizontal", hmm, profile, q_home, 4.0, center, center, cfg, 0, 40)
    pickle.dumps(spec)  # plain data: it reaches a worker without a shared disk
    cells = sd._trial_cells("horizontal", "proposed+gentle", "normal +0.0 cm", spec, 2, 7)
    assert cells[0].args[0]["random_state"] != cells[1].args[0]["random_state"]
    serial = run_grid(cells, "serial")
    procs = run_grid(cells, "processes:2")
    assert _metric_bytes(serial) == _metric_bytes(procs)
    assert serial[0]["metrics"]["contact_time"] > 0.1, serial[0]["metrics"]
    # the order of the cells does not matter either: each trial's random state is its coordinates'
    rev = run_grid(cells[::-1], "serial")[::-1]
    assert _metric_bytes(serial) == _metric_bytes(rev)


def test_run_trial_seed_is_a_deprecated_alias_of_random_state(trained):
    hmm, profile, q_home = trained
    cfg = sd.Settings(n_particles=50)
    center = np.array([sd.BOARD_X, 0.0, sd.TIP_START[2]])
    _, a, _ = sd.run_trial("proposed", hmm, q_home, 0.3, center, cfg, random_state=3, profile=profile)
    with pytest.deprecated_call():
        _, b, _ = sd.run_trial("proposed", hmm, q_home, 0.3, center, cfg, seed=3, profile=profile)
    np.testing.assert_array_equal(a.q, b.q)
    with pytest.raises(ValueError, match="random_state"):
        sd.run_trial("proposed", hmm, q_home, 0.3, center, cfg, profile=profile)
