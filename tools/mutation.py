"""Mutation testing of the numeric core with mutmut: the kill rate per module.

``make mutation`` (or ``python tools/mutation.py [MODULE ...]``) mutates each module of
``CORE`` in a staging copy (``runs/mutation/<module>/``: the module's package at the top,
which is where mutmut looks for sources, and ``tests/``), runs the fast tests that cover
it for every mutant, and prints one row per module: mutants, killed, survived, no test,
timeout, and the kill rate. ``--markdown FILE`` also writes the table and the surviving
mutants' names (``mutmut show NAME`` in the staging folder prints each diff).

The installed packages stay the editable ones (or ``PYTHONPATH``'s) for everything not under
test; the staged package shadows its own (mutmut puts its ``mutants/`` folder first on
``sys.path``). The whole package is staged there (``also_copy``): with only the mutated file,
``mutants/<pkg>`` had no ``__init__.py``, and any other copy of the package shadowed it.
"""

from __future__ import annotations

import argparse
import re
import shutil
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
CORE = {
    "auv_vehicles/models.py": ["test_models.py", "test_models_reference.py"],
    "auv_plant_sim/vehicle.py": ["test_vehicle.py", "test_models_reference.py", "test_current_force.py"],
    "auv_plant_sim/servo.py": ["test_servo.py", "test_vehicle.py", "test_models_reference.py"],
    "auv_plant_sim/disturbance.py": ["test_disturbance.py", "test_vehicle.py"],
    "auv_graph/metrics.py": ["test_metrics.py"],
    "auv_rnf_controller/pid.py": ["test_pid.py"],
    "auv_rnf_controller/cascade.py": ["test_cascade.py"],
    "auv_rnf_controller/live_settings.py": ["test_live_settings.py"],
    "auv_rnf_controller/linear_loop.py": ["test_loop_shaping.py", "test_live_settings.py"],
    "auv_rnf_controller/lqi.py": ["test_lqi.py"],
    "auv_rnf_controller/oracle.py": ["test_oracle.py"],
    "auv_rnf_controller/rprop.py": ["test_rprop.py"],
    "auv_rnf_controller/narma_l2.py": ["test_narma_l2.py"],
    "auv_rnf_controller/rnf.py": ["test_rnf.py"],
    "auv_graph/plausibility.py": ["test_plausibility.py"],
    "auv_graph/command_owner.py": ["test_plausibility.py"],
}
"""Module (package/file) -> the fast test files run against its mutants (mutmut runs, of
these, the tests that reach the mutated function)."""
STATUSES = ("killed", "survived", "no tests", "timeout", "suspicious", "skipped", "segfault")


def stage(module: str, out: Path) -> Path:
    pkg, name = module.split("/")
    d = out / pkg / Path(name).stem
    if d.exists():
        shutil.rmtree(d)
    d.mkdir(parents=True)
    shutil.copytree(ROOT / "src" / pkg / pkg, d / pkg)
    shutil.copytree(ROOT / "tests", d / "tests")
    tests = ", ".join(f'"tests/{t}"' for t in CORE[module])
    (d / "pyproject.toml").write_text(
        f'[tool.mutmut]\nsource_paths = ["{module}"]\nalso_copy = ["{pkg}/"]\n'
        f'pytest_add_cli_args_test_selection = [{tests}]\n'
        '[tool.pytest.ini_options]\naddopts = "-p no:cacheprovider"\n'
        'markers = ["ros: starts real rclpy nodes over DDS", "slow: long-running"]\n')
    return d


def mutmut(d: Path, *args: str, timeout: float = 3600) -> str:
    exe = Path(sys.executable).parent / "mutmut"
    proc = subprocess.run([str(exe), *args], cwd=d, capture_output=True, text=True, timeout=timeout)
    return proc.stdout + proc.stderr


def run_module(module: str, out: Path) -> dict:
    d = stage(module, out)
    mutmut(d, "run")
    counts = dict.fromkeys(STATUSES, 0)
    survivors = []
    for line in mutmut(d, "results", "--all", "true").splitlines():
        m = re.match(r"\s*(\S+): (.+)$", line)
        if m and m.group(2) in counts:
            counts[m.group(2)] += 1
            if m.group(2) == "survived":
                survivors.append(m.group(1))
    total = sum(counts.values())
    rate = counts["killed"] / total if total else float("nan")
    return {"module": module, "total": total, **counts, "kill_rate": rate, "survivors": survivors}


def table(rows: list[dict]) -> str:
    lines = ["| module | mutants | killed | survived | no test | timeout | kill rate |", "|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| `{r['module']}` | {r['total']} | {r['killed']} | {r['survived']} | {r['no tests']} | "
                     f"{r['timeout']} | {100 * r['kill_rate']:.0f} % |")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("modules", nargs="*", help=f"modules (default all): {', '.join(CORE)}")
    p.add_argument("--out", type=Path, default=ROOT / "runs" / "mutation")
    p.add_argument("--markdown", type=Path, help="also write the table and the survivors here")
    args = p.parse_args(argv)
    unknown = sorted(set(args.modules) - set(CORE))
    if unknown:
        print(f"mutation: unknown module(s) {unknown}; known: {', '.join(CORE)}", file=sys.stderr)
        return 2
    rows = []
    for module in args.modules or list(CORE):
        row = run_module(module, args.out)
        rows.append(row)
        print(f"{module}: {row['killed']}/{row['total']} killed ({100 * row['kill_rate']:.0f} %), "
              f"{row['survived']} survived", flush=True)
    print(table(rows))
    if args.markdown:
        text = [table(rows), ""]
        for r in rows:
            if r["survivors"]:
                text += [f"Survivors in `{r['module']}`: " + ", ".join(f"`{s}`" for s in r["survivors"]), ""]
        args.markdown.write_text("\n".join(text))
    return 0


if __name__ == "__main__":
    sys.exit(main())
