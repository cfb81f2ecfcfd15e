"""Digests of a fixed set of offline runs, to prove a restructuring changed no number.

``python tools/golden.py write FILE`` runs the 13 golden scenarios (the 8 shipped ones
and 5 more that cover every controller kind on every channel) and writes one SHA-256 per
run over its whole series (every array's bytes) and its metrics.json text;
``python tools/golden.py check FILE`` runs them again and names every run whose digest
differs. The digests are of IEEE doubles from this machine's numpy: compare on one kind
of machine.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import sys
from pathlib import Path

EXTRA = (("depth", "sine", "rnf"), ("pitch", "random", "rnf"), ("rudder", "random", "rnf"),
         ("yaw", "sine", "lqi"), ("depth", "sine", "pid-table3"))


def _api():
    from auv_experiments.closed_loop import run
    from auv_experiments.scenario import load_scenario, shipped_scenarios_dir
    from auv_experiments.suite import build_suite

    return run, load_scenario, build_suite, shipped_scenarios_dir()


def scenarios() -> list:
    run, load_scenario, build_suite, scenario_dir = _api()
    out = [load_scenario(p) for p in sorted(Path(scenario_dir).glob("*.yaml"))]
    kinds = sorted({k for _, _, k in EXTRA})
    by_cell = {(s.channel, s.reference["kind"], s.controller["kind"]): s
               for s in build_suite(kinds, [1], {}, duration=120.0)}
    return out + [by_cell[c] for c in EXTRA]


def digests() -> dict[str, str]:
    run = _api()[0]
    out = {}
    for scn in scenarios():
        res = run(scn)
        h = hashlib.sha256()
        for key in sorted(res.series):
            h.update(key.encode())
            h.update(res.series[key].tobytes())
        h.update(json.dumps(res.metrics, sort_keys=True, default=float).encode())
        out[scn.name] = h.hexdigest()
        rmse = {ch: b["rmse"] for ch, b in res.metrics.get("channels", {"": res.metrics}).items()}
        print(f"{scn.name}: {out[scn.name][:16]} rmse={rmse}", flush=True)
    return out


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("action", choices=("write", "check"))
    p.add_argument("file", type=Path)
    args = p.parse_args(argv)
    got = digests()
    if args.action == "write":
        args.file.write_text(json.dumps(got, indent=1, sort_keys=True) + "\n")
        return 0
    want = json.loads(args.file.read_text())
    bad = sorted(k for k in set(want) | set(got) if want.get(k) != got.get(k))
    print(f"golden: {len(got) - len(bad)}/{len(want)} runs bit-identical" + (f"; differ: {bad}" if bad else ""))
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
