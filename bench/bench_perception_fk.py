"""The tracker's own upper-body chain against the robot layer's FK on the same body (issue 17).

Builds the URDF of hmmotion.perception.upper_body_urdf, loads it with hmmotion.robots.Robot (Pinocchio) and, at
random configurations inside the joint limits, compares the positions of the shoulders, elbows, hands and head
(max abs difference, m) and the CPU time per configuration of both (process_time, Python calls included: both go
through one pybind11 call per result, the robot layer one per frame). Run:

    HMMOTION_BUILD_DIR=$PWD/build/release .venv/bin/python bench/bench_perception_fk.py [--n 2000]
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from hmmotion import perception as hp
from hmmotion._core import perception as P

FRAMES = (("shoulder", "_shoulder"), ("elbow", "_forearm"), ("hand", "_hand"))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=2000, help="random configurations")
    ap.add_argument("--seed", type=int, default=0)
    a = ap.parse_args()
    m = hp.upper_body_model()
    robot = hp.upper_body_robot(m)
    rng = np.random.default_rng(a.seed)
    S = rng.uniform(np.asarray(m.lower), np.asarray(m.upper), size=(a.n, hp.N_DOF))
    names = [side + fr for side in "lr" for _, fr in FRAMES] + ["head"]
    ids = [robot.frame_id(n) for n in names]

    t0 = time.process_time()
    own = [P.forward_kinematics(m, s) for s in S]
    t_own = (time.process_time() - t0) / a.n
    t0 = time.process_time()
    rob = [[robot.frame_pose(s, i)[0] for i in ids] for s in S]
    t_rob = (time.process_time() - t0) / a.n

    err = 0.0
    for fk, r in zip(own, rob):
        mine = [fk[key][k] for k in range(2) for key, _ in FRAMES] + [fk["head"]]
        err = max(err, max(float(np.abs(np.asarray(x) - y).max()) for x, y in zip(mine, r)))
    print(f"configurations: {a.n}")
    print(f"max |own chain - robot layer| over 7 frames: {err:.3g} m")
    print(f"CPU per configuration: own chain {t_own * 1e6:.1f} us (1 call), robot layer {t_rob * 1e6:.1f} us (7 calls)")


if __name__ == "__main__":
    main()
