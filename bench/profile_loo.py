"""Builds and runs bench/profile_loo.cpp: the leave-one-out run of bench_hmm.py section B split by part in C++.

It writes the LASA features (100 frames per demo, as section B) to a data file, compiles the harness against
build/release's libhmmotion_*.a with the include and link flags CMake gave the demo hmmotion_hmm_train (so build the
project first: bash tools/test.sh, or cmake --build build/release), and runs it. The binary keeps its symbols, so
`perf record BINARY DATA full` profiles the run by kernel.

    python bench/profile_loo.py [--cov diag full] [--repeats 3] [--build build/release] [--out-dir DIR]
"""

from __future__ import annotations

import argparse
import re
import shlex
import struct
import subprocess
import tempfile
from pathlib import Path

import numpy as np

from hmmotion.datasets import lasa_features, lasa_shape_names, load_lasa

ROOT = Path(__file__).resolve().parent.parent


def ninja_flags(build: Path):
    """(compile flags, link libraries) of the demo hmmotion_hmm_train in build.ninja."""
    text = (build / "build.ninja").read_text()
    obj = re.search(
        r"^build CMakeFiles/hmmotion_hmm_train\.dir/cpp/demos/hmm_train\.cpp\.o:.*?\n((?:  .*\n)+)", text, re.M
    )
    exe = re.search(r"^build hmmotion_hmm_train:.*?\n((?:  .*\n)+)", text, re.M)
    if not obj or not exe:
        raise SystemExit(f"{build}/build.ninja: no hmmotion_hmm_train target (configure with HMMOTION_BUILD_DEMOS=ON)")
    var = lambda block, name: (re.search(rf"^  {name} = (.*)$", block, re.M) or [None, ""])[1]  # noqa: E731
    cflags = " ".join(var(obj.group(1), n) for n in ("DEFINES", "INCLUDES", "FLAGS"))
    # the area libraries (libhmmotion_core.a, ...) are relative to the build folder
    libs = re.sub(r"(?<!\S)(libhmmotion\w*\.a)", lambda m: str(build / m.group(1)), var(exe.group(1), "LINK_LIBRARIES"))
    return cflags, libs


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--cov", nargs="+", default=["diag", "full"], choices=["diag", "full"])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--build", default=str(ROOT / "build" / "release"))
    ap.add_argument("--out-dir", default=None, help="where the data file and binary go (default: a temporary folder)")
    args = ap.parse_args()
    out = Path(args.out_dir or tempfile.mkdtemp(prefix="hmmotion-profile-"))
    out.mkdir(parents=True, exist_ok=True)
    data = load_lasa()
    names = list(lasa_shape_names())
    feats = [lasa_features(data[n], n_frames=100) for n in names]
    with open(out / "lasa100.bin", "wb") as f:
        f.write(struct.pack("4i", len(names), len(feats[0]), 100, feats[0][0].shape[1]))
        for demos in feats:
            for x in demos:
                f.write(np.ascontiguousarray(x, dtype=np.float64).tobytes())
    cflags, libs = ninja_flags(Path(args.build))
    exe = out / "profile_loo"
    cmd = f"c++ -g {cflags} {ROOT / 'bench' / 'profile_loo.cpp'} -o {exe} {libs}"
    subprocess.run(shlex.split(cmd), check=True, cwd=args.build)  # (the include paths are relative to it)
    for cov in args.cov:
        subprocess.run([str(exe), str(out / "lasa100.bin"), cov, str(args.repeats)], check=True)
    print(f"binary and data in {out} (perf record {exe} {out / 'lasa100.bin'} full)")


if __name__ == "__main__":
    main()
