"""The bindings this session added that release the GIL (common key points, the generator's branch clustering),
called from several Python threads at once: every answer equals the serial one."""

import threading

import numpy as np

from hmmotion import _core


def _in_threads(fn, n=4, reps=5):
    out, errors = [None] * (n * reps), []

    def work(t):
        try:
            for r in range(reps):
                out[t * reps + r] = fn()
        except Exception as e:  # noqa: BLE001 - reported below
            errors.append(e)

    th = [threading.Thread(target=work, args=(t,)) for t in range(n)]
    for x in th:
        x.start()
    for x in th:
        x.join()
    assert not errors, errors
    return out


def test_common_key_points_in_threads_equal_serial():
    rng = np.random.default_rng(0)
    seqs = [np.cumsum(rng.normal(size=(6 + k % 3, 2)), axis=0) for k in range(8)]
    st = _core.learning.CommonKeyPointSettings()
    st.n_states = 3

    def call():
        r = _core.learning.common_key_points(seqs, st)
        return np.concatenate([r["means"].ravel(), r["transmat"].ravel()])

    serial = call()
    for got in _in_threads(call):
        np.testing.assert_array_equal(got, serial)


def test_split_branches_in_threads_equal_serial():
    rng = np.random.default_rng(1)
    paths = np.vstack([rng.normal(size=(5, 20)), 10 + rng.normal(size=(4, 20))])

    def call():
        r = _core.generation.split_branches(paths)
        return (r["branches"], r["heights"].tolist(), r["split"])

    serial = call()
    assert len(serial[0]) == 2  # two well-separated groups
    for got in _in_threads(call):
        assert got == serial
