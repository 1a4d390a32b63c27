"""Experiments of the seed papers: one script per experiment, runnable as
``python -m hmmotion.experiments.<name> --out DIR --seed N`` (``--quick`` for the small version the smoke tests
run) or ``hmmotion experiment <name> [--quick] [--out DIR]``. Each prints the paper's table beside ours and writes
PNG figures (matplotlib, Agg backend)."""

#: ``hmmotion experiment`` names: (module, what it reproduces)
EXPERIMENTS = {
    "verbs": ("hmmotion.experiments.verbs", "seed 000: the seven verbs, Tables 2-3 and Figs. 6, 12"),
    "lasa-scenes": ("hmmotion.experiments.lasa_scenes", "seed 000 on real human motion: LASA shapes in scenes"),
    "smc-drawing": (
        "hmmotion.experiments.smc_drawing",
        "seed 001: the particle controller drawing on a whiteboard in MuJoCo",
    ),
    "mocap-association": (
        "hmmotion.experiments.mocap_association",
        "seed 003 on real mocap: recognise a DeepMimic motion from one wrist, associate the whole body",
    ),
    "movement-library": (
        "hmmotion.experiments.movement_library",
        "seed 002 sec. 4.5.2: LASA as a B-spline movement library, against ProMP, DMP, GMR",
    ),
    "climbing-library": (
        "hmmotion.experiments.climbing_library",
        "seed 002 sec. 4.5.2 on real 3-D hand transports (climbing mocap), against ProMP, DMP, GMR",
    ),
    "reaching": (
        "hmmotion.experiments.reaching",
        "seed 002 sec. 4.5, Fig. 4.3: Panda reaches from a movement library, redundancy from the joint-angle HMM",
    ),
    "key-points": (
        "hmmotion.experiments.key_points",
        "seed 002 sec. 4.4: key points and common key points on LASA",
    ),
    "ball-catching": (
        "hmmotion.experiments.ball_catching",
        "seed 003 Experiment 1: ball catching in MuJoCo, key features, NAC Table I, speed adaptation, catch rate",
    ),
    "markerless-mocap": (
        "hmmotion.experiments.markerless_mocap",
        "seed 002 sec. 4.3.1: stereo markerless motion capture by a particle filter (eq. 4.1) in MuJoCo",
    ),
    "cup-filling": (
        "hmmotion.experiments.cup_filling",
        "seed 002 sec. 4.3.2: cup filling in MuJoCo, affordance and success models learned by exploration",
    ),
}
