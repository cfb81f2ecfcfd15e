"""How long it takes to design a vehicle from nothing but its parameter sheet (issue 16's target:
`auv tune` plus `auv train` for yaw and depth within 15 minutes on 2 cores).

It copies a vehicle's ``params.yaml`` (no designs) into a fresh folder and runs the design
sequence of docs/vehicles.md there, timing every step; ``--install`` then copies the designs
made into the shipped vehicle's folder, their provenance naming the vehicle (that is how
remus100's designs were made). It prints
one line per step and the total.

    python benchmarks/bench_vehicle_design.py --vehicle remus100 [--max-evals 13] [--install]
"""

from __future__ import annotations

import argparse
import shutil
import sys
import tempfile
import time
from pathlib import Path

from auv_bringup.cli import main as auv
from auv_vehicles.folder import DESIGNS_DIR, PARAMS_FILE, vehicle_folder


def steps(folder: str, max_evals: int) -> list[tuple[str, list[str]]]:
    """The design sequence for heading and depth (docs/vehicles.md)."""
    v = ["--vehicle", folder]
    evals = ["--max-evals", str(max_evals)]
    return [
        ("rnf-pd, cascade-ff", ["tune", *v, "--channels", "yaw,depth", "--variants", "rnf-pd,cascade-ff"]),
        ("train yaw, pitch", ["train", *v, "--channels", "yaw,pitch"]),
        ("tune plain, ff, lqi", ["tune", *v, "--channels", "yaw,depth", "--variants", "plain,ff,lqi", *evals]),
        ("tune rnf outer depth", ["tune", *v, "--channels", "depth", "--variants", "rnf", *evals]),
    ]


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--vehicle", default="remus100")
    p.add_argument("--max-evals", type=int, default=13)
    p.add_argument("--install", action="store_true", help="copy the designs into the vehicle's own folder")
    args = p.parse_args(argv)
    source = vehicle_folder(args.vehicle)
    work = Path(tempfile.mkdtemp(prefix=f"design-{source.name}-"))
    shutil.copy(source / PARAMS_FILE, work / PARAMS_FILE)
    total = 0.0
    for name, cmd in steps(str(work), args.max_evals):
        t0 = time.perf_counter()
        rc = auv(cmd)
        took = time.perf_counter() - t0
        total += took
        print(f"bench_vehicle_design: {name:22s} {took:7.1f} s  (rc {rc})", flush=True)
        if rc != 0:
            return rc
    print(f"bench_vehicle_design: {source.name}, yaw and depth, --max-evals {args.max_evals}: {total / 60:.1f} min "
          f"on this machine ({work})")
    if args.install:
        dest = source / DESIGNS_DIR
        dest.mkdir(exist_ok=True)
        for f in sorted((work / DESIGNS_DIR).iterdir()):
            if f.suffix == ".yaml":  # the provenance names the vehicle, not the scratch folder
                (dest / f.name).write_text(f.read_text().replace(str(work), args.vehicle))
            else:
                shutil.copy(f, dest / f.name)
        print(f"bench_vehicle_design: designs installed in {dest}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
