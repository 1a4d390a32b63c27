"""Why the perceive -> act path ends short of the demonstrations' return to rest (issue 17, docs/notes/perception.md).

The five right-arm reaches of ``markerless_mocap --act`` (same seeds), their true and their captured right-hand paths
(annealed filter, N = 1000, best pairing, as the experiment), each learnt by the experiment's MotionGenerator call
(left-to-right HMM, unadapted, MLPG) in the Panda's frame; prints the generated path's end against the
demonstrations' mean end, the largest frame-to-frame jump of each captured path and where it is, and the cues of the
first frames of the first reach. Run:

    HMMOTION_BUILD_DIR=$PWD/build/release .venv/bin/python bench/diagnose_perceive_act_endpoint.py
"""

from __future__ import annotations

import numpy as np

from hmmotion import MotionGenerator
from hmmotion import perception as P
from hmmotion._core import perception as C
from hmmotion.experiments.markerless_mocap import track


def end_gap(demos, K, T):
    gen = MotionGenerator(n_states=(K,), ridges=(float("inf"),), n_frames=T, min_conditioned=len(demos) + 1)
    gen.fit(demos, dt=1.0 / 25.0)
    start = np.mean([d[0] for d in demos], axis=0)
    path = gen.generate(start, n_frames=T)
    return 100 * float(np.linalg.norm(path[-1] - np.mean([d[-1] for d in demos], axis=0)))


def main() -> None:
    rig = P.StereoRig()
    rng = np.random.default_rng(0)
    base, T = np.array([1.3, 0.25, 0.2, 0.9]), 60
    rest = C.forward_kinematics(rig.body, np.array([0.1, 0.1, 0.0, 0.3] * 2))["hand"][1]
    home, scale = np.array([0.3, 0.0, 0.5]), 0.6
    captured, truth = [], []
    for d in range(5):
        S = P.reach_motion(T, arm="right", target=base + rng.normal(0, 0.08, 4), hold=0.1)
        frames = [rig.render(s) for s in S]
        if d == 0:
            for t in range(4):
                c, found = C.stereo_cues(*frames[t], rig.calibration, rig.body)
                print(f"reach 0 frame {t}: found {found.tolist()}, right-hand cue {np.round(c[1], 3).tolist()}")
        _, H, _, _ = track(
            rig, frames, S, n_particles=1000, cues="both", seed=d, n_layers=4, hands="best", diffusion=[0.3] * 8
        )
        captured.append(home + scale * (H[:, 1] - rest))
        truth.append(home + scale * (np.array([C.forward_kinematics(rig.body, s)["hand"][1] for s in S]) - rest))
        step = np.linalg.norm(np.diff(H[:, 1], axis=0), axis=1)
        print(f"reach {d}: largest captured frame-to-frame jump {100 * step.max():.0f} cm at frame {step.argmax()}")
    for K in (6, 10, 14):
        print(
            f"K = {K}: generated end vs the demos' mean end: true paths {end_gap(truth, K, T):.1f} cm, "
            f"captured paths {end_gap(captured, K, T):.1f} cm"
        )
    rig.close()


if __name__ == "__main__":
    main()
