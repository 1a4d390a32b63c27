"""Ctrl-C during long compiled calls: KeyboardInterrupt arrives within a second (the loops poll Python's signal
handlers at iteration boundaries, core/interrupt.hpp) and the object is left as it was. Each case runs in a child
process that sends itself SIGINT after a delay, as a terminal's Ctrl-C does."""

import json
import os
import subprocess
import sys
import textwrap

import pytest

CHILD = textwrap.dedent(r"""
    import json, os, signal, sys, threading, time
    import numpy as np
    import hmmotion
    # Python's own Ctrl-C handler even when this process was started with SIGINT ignored (as a background job
    # of a non-interactive shell is): the test is of hmmotion's polling, not of the caller's signal disposition
    signal.signal(signal.SIGINT, signal.default_int_handler)
    case = sys.argv[1]
    rng = np.random.default_rng(0)
    X = [rng.normal(size=(3000, 6)).cumsum(0) for _ in range(8)]
    m = hmmotion.GaussianHMM(20, covariance_type="full", n_iter=5, topology="ergodic").fit(X[:2])
    m.init, m.n_iter, m.tol = "given", 10 ** 6, float("-inf")
    before = (m.means_.copy(), m.covars_.copy(), m.transmat_.copy())
    if case == "fit":
        call = lambda: m.fit(X)
    elif case == "htk":
        call = lambda: hmmotion.GaussianHMM(20, covariance_type="full", n_iter=10 ** 6, tol=float("-inf"),
                                            init_iter=10 ** 6).fit(X)
    elif case == "classifier":
        call = lambda: hmmotion.HMMClassifier(n_states=20, covariance_type="full", n_iter=10 ** 6,
                                              tol=float("-inf")).fit(X, [0, 1] * 4)
    elif case == "ik":
        from hmmotion import ik, robots
        panda = robots.load("panda")
        solver = ik.PoseIK(panda, "panda_hand_tcp", budget_s=0.01)
        P = np.tile([[0.0, 0.0, -0.3]], (1000, 1))  # inside the reach ball, unreachable: each spends its 10 ms
        R = np.tile(np.eye(3), (1000, 1, 1))
        call = lambda: solver.solve_batch(P, R)
    delay = 0.5
    threading.Timer(delay, lambda: os.kill(os.getpid(), signal.SIGINT)).start()
    t0 = time.perf_counter()
    try:
        call()
        out = {"interrupted": False}
    except KeyboardInterrupt:
        out = {"interrupted": True}
    out["latency"] = time.perf_counter() - t0 - delay
    after = (m.means_, m.covars_, m.transmat_)
    out["unchanged"] = all(np.array_equal(a, b) for a, b in zip(before, after))
    m.n_iter = 2
    m.fit(X[:2])  # the object is still usable
    print(json.dumps(out))
""")


_SEEN = {}


@pytest.fixture(scope="module", autouse=True)
def _write_counts():
    yield
    out = os.environ.get("HMMOTION_RELIABILITY_OUT")
    if out and _SEEN:
        os.makedirs(out, exist_ok=True)
        with open(os.path.join(out, "interrupt.json"), "w") as f:
            json.dump({f"{k}: latency ms" if k != "failed" else k: v for k, v in _SEEN.items()}, f, indent=1)


@pytest.mark.parametrize("case", ["fit", "htk", "classifier", "ik"])
def test_ctrl_c_arrives_within_a_second_and_leaves_the_model_unchanged(case):
    env = dict(os.environ, OMP_NUM_THREADS="1")
    p = subprocess.run([sys.executable, "-c", CHILD, case], capture_output=True, text=True, timeout=120, env=env)
    assert p.returncode == 0, p.stderr[-2000:]
    out = json.loads(p.stdout.strip().splitlines()[-1])
    _SEEN[case] = round(1000 * out["latency"], 1)
    _SEEN["failed"] = _SEEN.get("failed", 0) + (not (out["interrupted"] and out["unchanged"] and out["latency"] < 1.0))
    assert out["interrupted"], out
    assert out["latency"] < 1.0, out
    assert out["unchanged"], out
