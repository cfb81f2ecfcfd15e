"""The ``auv`` command: offline runs, the paper suite, tuning, and (where installed) the graph and bags."""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import sys
import time
from pathlib import Path
from typing import TYPE_CHECKING

import yaml

from auv_experiments.scenario import ScenarioError
from auv_graph.schema import ConfigError
from auv_rnf_controller import kinds as kind_table

if TYPE_CHECKING:
    from auv_experiments.vehicle_check import VehicleCheck


def _simulate(args: argparse.Namespace) -> int:
    from auv_experiments import closed_loop

    out = Path(args.out)
    if args.suite:
        return _on_executor(_suite)(args, out)
    if not args.scenario:
        print("auv simulate: give a SCENARIO.yaml or --suite paper", file=sys.stderr)
        return 2
    suite_only = [flag for flag, value in (("--perturb", args.perturb), ("--seeds", args.seeds),
                                           ("--controllers", args.controllers), ("--channels", args.channels))
                  if value]
    if suite_only:
        print(f"auv simulate: {', '.join(suite_only)} apply to a suite (--suite), not to a scenario file; "
              "put the setting in the file (vehicle.overrides, seed, controller) or use --seed", file=sys.stderr)
        return 2
    from auv_experiments.scenario import load_scenario, scenario_from_dict

    scn = load_scenario(args.scenario)
    if args.seed is not None or args.duration is not None:
        doc = scn.to_dict()
        doc.update({k: v for k, v in (("seed", args.seed), ("duration", args.duration)) if v is not None})
        scn = scenario_from_dict(doc, f"{args.scenario} with --seed/--duration")
    t0 = time.perf_counter()
    res = closed_loop.run(scn)
    res.save(out)
    m = res.metrics
    for ch, b in m.get("channels", {scn.channel: m}).items():
        print(f"{scn.name} {ch}: rmse={b['rmse']:.5g} stable={b['stable']} fin_rate_rms={b['fin_rate_rms']:.4g} "
              f"rad/s saturation={b['saturation_fraction']:.3f}")
    if scn.vehicle_mode and {"yaw", "depth"} <= set(scn.channels) and "yaw.ref_cmd" in res.series:
        from auv_experiments.figures import mission_figure

        print(f"figure: {mission_figure(res.series, out / 'mission.png', scn.name)}")
    print(f"{scn.name}: stable={m['stable']} ({time.perf_counter() - t0:.2f} s) -> {out}")
    return 0


def _suite(args: argparse.Namespace, out: Path) -> int:
    from auv_experiments import study, suite

    if args.suite not in ("paper", "adaptivity"):
        print(f"auv simulate: unknown suite '{args.suite}'; allowed: paper, adaptivity", file=sys.stderr)
        return 2
    if args.scenario or args.seed is not None:
        print("auv simulate: --suite runs its own scenarios; give no SCENARIO.yaml and no --seed (use --seeds)",
              file=sys.stderr)
        return 2
    if args.suite == "adaptivity" and args.perturb:
        print("auv simulate: --perturb does not apply to --suite adaptivity, which runs its own perturbed plants "
              "(coefficients x0.7 and x1.3); use --suite paper --perturb", file=sys.stderr)
        return 2
    duration = args.duration or suite.DURATION
    seeds = [int(s) for s in args.seeds.split(",")] if args.seeds else suite.EVAL_SEEDS
    perturb = suite.parse_perturb(args.perturb)
    adaptivity = args.suite == "adaptivity"
    allowed = tuple(study.PERTURBATIONS) if adaptivity else suite.CHANNELS
    channels = args.channels.split(",") if args.channels else list(allowed)
    bad = [c for c in channels if c not in allowed]
    if bad:
        print(f"auv simulate: --channels: '{bad[0]}' is not one of {', '.join(allowed)}"
              + (" (no coefficient changes the rudder's servo)" if adaptivity else ""), file=sys.stderr)
        return 2
    default = study.STUDY_KINDS if adaptivity else suite.SUITE_KINDS
    kinds = args.controllers.split(",") if args.controllers else list(default)
    kinds = _designed_kinds(kinds, args.vehicle, channels, explicit=bool(args.controllers))
    if kinds is None:
        return 2
    if adaptivity:
        scns = study.adaptivity_scenarios(kinds, seeds, duration, vehicle=args.vehicle, channels=channels)
    else:
        scns = suite.build_suite(kinds, seeds, perturb, channels=channels, duration=duration, vehicle=args.vehicle)
    t0 = time.perf_counter()
    rows = study.tag(suite.run_many(scns, jobs=args.jobs, progress=not args.quiet, executor=args.executor), scns)
    wall = time.perf_counter() - t0
    out.mkdir(parents=True, exist_ok=True)
    (out / "suite.json").write_text(json.dumps(rows, indent=1, default=float))
    table = suite.format_table(rows) if args.suite == "paper" else ""
    ratios = study.format_ratios(study.ratio_rows(rows))
    oracle = study.format_oracle(study.oracle_rows(rows))
    source = suite.provenance()
    (out / "suite_table.txt").write_text("\n\n".join((source, table, ratios, oracle)) + "\n")
    if args.suite == "paper":
        (out / "suite_table.md").write_text("\n\n".join((source, suite.markdown_table(rows), ratios, oracle)) + "\n")
    print(f"{args.suite} suite, vehicle {args.vehicle}, perturb={perturb or 'none'}, seeds={list(seeds)}, "
          f"{len(rows)} runs, {wall:.1f} s")
    print(source)
    print(table)
    print(ratios)
    print(oracle)
    return 0


def _designed_kinds(kinds: list[str], vehicle: str, channels: list[str], explicit: bool) -> list[str] | None:
    """The kinds the vehicle has designs for on every channel. A kind asked for by name that lacks
    one stops the suite (None); from the default list it is left out, and the note names the command."""
    from auv_experiments import suite

    missing = suite.missing_designs(kinds, channels, vehicle=vehicle)
    lacking = sorted({k for k, _ in missing}, key=kinds.index)
    for kind in lacking:
        why = next(v for (k, _), v in missing.items() if k == kind)
        print(f"auv simulate: {'' if explicit else 'left out '}{kind}: {why}", file=sys.stderr)
    if explicit and lacking:
        return None
    return [k for k in kinds if k not in lacking]


def _tune_docs() -> dict[str, str]:
    """Each ``auv tune --variants`` name with what it makes (the kinds table's designs)."""
    docs: dict[str, str] = {}
    for _, d in kind_table.tuned_designs():
        docs.setdefault(d.name, d.tune.doc)
    return {name: docs[name] for name in kind_table.tune_variants()}


def _tune(args: argparse.Namespace) -> int:
    from auv_experiments import tuning

    path = Path(args.out) if args.out else tuning.gains_path(args.vehicle)
    partial = path.with_name(path.stem + ".partial.yaml")

    def save(doc: dict) -> None:
        partial.parent.mkdir(parents=True, exist_ok=True)
        partial.write_text(yaml.safe_dump(doc, sort_keys=False))

    doc = tuning.tune_all(max_evals=args.max_evals, jobs=args.jobs, channels=tuple(args.channels.split(",")),
                          variants=tuple(args.variants.split(",")), vehicle=args.vehicle, save=save,
                          executor=args.executor, batch=args.batch)
    tuning.write_gains(doc, path)
    partial.unlink(missing_ok=True)
    print(f"tuned gains for {args.vehicle} written to {path} (loops done so far are kept in {partial.name} while "
          "a tune runs)")
    return 0


def _train(args: argparse.Namespace) -> int:
    from auv_experiments import training

    if args.defaults or args.vehicle:
        if args.scenario or args.out:
            print("auv train: --vehicle (or --defaults) trains the vehicle's own networks into its folder; "
                  "give no SCENARIO.yaml or --out", file=sys.stderr)
            return 2
        channels = tuple(args.channels.split(",")) if args.channels else training.NETWORK_CHANNELS
        try:
            training.train_defaults(channels, vehicle=args.vehicle or "paper", executor=args.executor,
                                    rates=args.rates)
        except (training.TrainingError, ValueError) as exc:
            print(exc, file=sys.stderr)
            return 1
        return 0
    if not (args.scenario and args.out):
        print("auv train: give SCENARIO.yaml --out weights.npz, or --vehicle NAME", file=sys.stderr)
        return 2
    from auv_experiments.scenario import load_scenario

    try:
        training.train(load_scenario(args.scenario), Path(args.out), loop=args.loop)
    except training.TrainingError as exc:
        print(exc, file=sys.stderr)
        return 1
    return 0


def _factors(args: argparse.Namespace) -> int:
    from auv_experiments import factor_study as fs
    from auv_experiments import figures, suite

    channels = args.channels.split(",")
    bad = sorted(set(channels) - set(fs.CHANNELS))
    known = sorted({s.factor for s in fs.SETTINGS})
    factors = args.factors.split(",") if args.factors else None
    unknown = sorted(set(factors or []) - set(known))
    if bad or unknown:
        print(f"auv factors: unknown channel(s) {bad} or factor(s) {unknown}; channels: "
              f"{', '.join(fs.CHANNELS)}; factors: {', '.join(known)}", file=sys.stderr)
        return 2
    try:
        plants = [suite.parse_perturb(p) for p in args.plants.split(";")] if args.plants else None
    except ValueError as exc:
        print(f"auv factors: --plants: {exc}", file=sys.stderr)
        return 2
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    n_settings = 0
    if args.part in ("sources", "all"):
        sources = fs.run_sources(channels, duration=args.duration, jobs=args.jobs, progress=not args.quiet,
                                 plants=plants, executor=args.executor)
        text = [s for ch, rows in sources.items()
                for s in (f"## {ch}: where the error comes from", "", fs.format_sources(ch, rows), "")]
        _write_study(out / "sources", sources, text)
    if args.part in ("settings", "all"):
        result = fs.run_study(out, channels, factors, duration=args.duration, jobs=args.jobs,
                              progress=not args.quiet, plants=plants, executor=args.executor)
        doc, text = {}, []
        for ch, r in result.items():
            doc[ch] = {"baselines": r["baselines"],
                       "settings": [dataclasses.asdict(s) | {"summary": m} for s, m in r["settings"]]}
            picked, ratio = fs.choice(r["settings"])
            doc[ch]["choice"] = {"factor": picked.factor, "label": picked.label, "objective_ratio": ratio}
            text += [f"## {ch}", "", fs.format_baselines(ch, r["baselines"]), "",
                     fs.format_table(ch, r["settings"]), "",
                     f"The tuning objective picks: {picked.factor} / {picked.label} "
                     f"({ratio:.3f} x the shipped setting's objective).", ""]
            n_settings += len(r["settings"])
            figures.factor_figure(ch, r["settings"], out / f"settings-{ch}.png", fs.goal_marks(r["baselines"]))
        _write_study(out / "settings", doc, text)
    print(f"factor study: {n_settings} settings, {time.perf_counter() - t0:.0f} s -> {out}")
    return 0


def _vehicle_study(args: argparse.Namespace) -> int:
    from auv_experiments import vehicle_study as vs

    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    seeds = tuple(int(s) for s in args.seeds.split(",")) if args.seeds else vs.SEEDS
    t0 = time.perf_counter()
    doc, text = {}, []
    if args.part in ("steps", "all"):
        doc["steps"] = vs.run_steps(seeds=seeds, jobs=args.jobs, progress=not args.quiet, executor=args.executor)
        text += ["## Shaped steps (paper set, suite disturbances)", "", vs.format_steps(doc["steps"]), ""]
    if args.part in ("combined", "all"):
        doc["combined"] = vs.run_combined(seeds=seeds, jobs=args.jobs, progress=not args.quiet,
                                           executor=args.executor)
        text += ["## Yaw and depth together against each alone", "", vs.format_combined(doc["combined"]), ""]
    _write_study(out / "vehicle", doc, text)
    print(f"vehicle study: {time.perf_counter() - t0:.0f} s -> {out}")
    return 0


def _governor_study(args: argparse.Namespace) -> int:
    import dataclasses

    from auv_experiments import governor_study as gs

    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    seeds = tuple(int(s) for s in args.seeds.split(",")) if args.seeds else gs.SEEDS
    rudders = tuple(float(r) for r in args.rudders.split(",")) if args.rudders else gs.RUDDERS
    t0 = time.perf_counter()
    flights = gs.run_study(rudders=rudders, seeds=seeds, jobs=args.jobs, progress=not args.quiet,
                           executor=args.executor)
    text = ["## The survey against a weaker rudder, design and adapting governor", "", gs.summary(flights), "",
            "## Every run", "", gs.table(flights), ""]
    _write_study(out / "governor", {"flights": [dataclasses.asdict(f) for f in flights]}, text)
    print(f"governor study: {len(flights)} runs, {time.perf_counter() - t0:.0f} s -> {out}")
    return 0


def _adaptation_study(args: argparse.Namespace) -> int:
    from auv_experiments import adaptation as ad
    from auv_experiments.suite import source

    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    seeds = tuple(int(s) for s in args.seeds.split(",")) if args.seeds else (1, 2, 3)
    starts = tuple(s.strip() for s in args.starts.split(",")) if args.starts is not None else None
    channels = tuple(c.strip() for c in args.channels.split(",")) if args.channels else ad.CHANNELS
    bad = [c for c in channels if c not in ad.CHANNELS]
    if bad:
        print(f"auv adaptation-study: unknown channel(s) {', '.join(bad)}: choose from {', '.join(ad.CHANNELS)}",
              file=sys.stderr)
        return 2
    try:
        if starts is not None:
            ad.check_starts(starts, args.vehicle, args.plant)
        flown = None
        if args.plant is not None:
            flown = ad.flown_folder(args.vehicle, args.plant, out / "flown")
    except (ValueError, FileNotFoundError) as exc:
        print(f"auv adaptation-study: {exc}", file=sys.stderr)
        return 2
    t0 = time.perf_counter()
    rows = ad.run_study(seeds=seeds, starts=starts, channels=channels, duration=args.duration, jobs=args.jobs,
                        progress=not args.quiet, executor=args.executor, vehicle=args.vehicle, plant=args.plant,
                        flown=flown)
    summ = ad.summary(rows)
    where = args.vehicle if args.plant is None else f"{args.vehicle} flown by {args.plant}'s model"
    text = [f"## Adaptation on {where} ({args.duration / 3600:g} h, random reference, seeds "
            f"{', '.join(map(str, seeds))}; {source()})", "",
            f"RMSE of the true output per {ad.WINDOW / 60:g}-minute window (yaw in °, depth in m), mean over seeds", "",
            ad.markdown(summ), ""]
    _write_study(out / "adaptation", {"rows": rows, "summary": summ}, text)
    print(f"adaptation study: {time.perf_counter() - t0:.0f} s -> {out}")
    return 0


def _bandwidth_study(args: argparse.Namespace) -> int:
    from auv_experiments import bandwidth as bw
    from auv_experiments.suite import source

    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    rows = bw.run_study(jobs=args.jobs, progress=not args.quiet, executor=args.executor)
    text = [f"## RMSE / amplitude across reference period (sine; yaw {math.degrees(bw.AMPLITUDE['yaw']):g}°, depth "
            f"{bw.AMPLITUDE['depth']:g} m; seeds {', '.join(map(str, bw.SEEDS))}; {source()})", "", bw.markdown(rows), ""]
    _write_study(out / "bandwidth", {"rows": rows}, text)
    print(f"bandwidth study: {time.perf_counter() - t0:.0f} s -> {out}")
    return 0


def _write_study(stem: Path, doc: dict, text: list[str]) -> None:
    stem.with_suffix(".json").write_text(json.dumps(doc, indent=1, default=float))
    stem.with_suffix(".md").write_text("\n".join(text))
    print("\n".join(text))


def _vehicle_new(args: argparse.Namespace) -> int:
    from auv_vehicles.folder import copy_vehicle, is_path

    try:
        written = copy_vehicle(args.source, args.dest, name=args.name, designs=not args.no_designs)
    except (FileExistsError, ValueError) as exc:
        print(f"auv vehicle new: {exc}", file=sys.stderr)
        return 2
    dest = Path(args.dest)
    arg = args.dest if is_path(args.dest) else f"./{args.dest}"  # a folder named like a shipped vehicle
    print(f"copied {args.source} to {dest}/: " + ", ".join(str(p.relative_to(dest)) for p in written))
    print(f"name: {args.name or dest.resolve().name} (in {dest / 'params.yaml'})")
    if len(written) > 1:
        print(f"the designs are {args.source}'s, made on its parameters: re-make them once you change "
              "params.yaml (or start with --no-designs)")
    print(f"next: edit {dest / 'params.yaml'} (docs/vehicles.md), then")
    for command in (f"auv vehicle check {arg}",
                    f"auv tune --vehicle {arg} --variants rnf-pd,cascade-ff --channels yaw,depth",
                    f"auv train --vehicle {arg} --channels yaw,pitch",
                    f"auv tune --vehicle {arg} --channels yaw,depth --variants plain,ff,lqi --max-evals 13",
                    f"auv tune --vehicle {arg} --channels depth --variants rnf --max-evals 13",
                    f"auv simulate --suite paper --vehicle {arg} --out runs/{dest.resolve().name}"):
        print(f"  {command}")
    return 0


def _vehicle_check(args: argparse.Namespace) -> int:
    from auv_experiments.vehicle_check import check_vehicle

    check = check_vehicle(args.vehicle)
    print(format_check(check))
    return 1 if check.errors else 0


def format_check(check: VehicleCheck) -> str:
    """``auv vehicle check``'s report: the findings by topic, the commands for the missing designs, the counts."""
    where = f" ({check.params_path})" if check.params_path else ""
    lines = [f"vehicle {check.vehicle}{where}"]
    for topic in dict.fromkeys(f.topic for f in check.findings):
        lines.append(topic)
        lines += [f"  {f.level:5s} {f.message}" for f in check.topic(topic)]
    if check.commands:
        lines.append("to make the missing designs, in this order:")
        lines += [f"  {c}" for c in check.commands]
    lines.append(f"{check.vehicle}: {len(check.errors)} error(s), {len(check.warnings)} warning(s)")
    return "\n".join(lines)


# The default `make run` fits in 10 minutes on 2 cores: 32 recorded lockstep graphs of
# 120 s (a 600 s one costs ~44 CPU-seconds), then the full offline suite at 600 s.
GRAPH_DURATION = 120.0


def _run_paper(args: argparse.Namespace) -> int:
    from auv_bringup.paper import rnf_missing, run_paper
    from auv_experiments import suite

    stamp = time.strftime("%Y%m%d-%H%M%S")
    out = Path(args.runs) / stamp
    seeds = [int(s) for s in args.seeds.split(",")] if args.seeds else (
        list(suite.EVAL_SEEDS) if args.full else [1])
    duration = args.duration or (suite.DURATION if args.full else GRAPH_DURATION)
    rc = run_paper(out, args.full, seeds, duration, args.jobs, rnf=rnf_missing() is None, executor=args.executor)
    latest = Path(args.runs) / "latest"
    if latest.is_symlink() or latest.exists():
        latest.unlink()
    latest.symlink_to(stamp)
    print(f"results in {out} (runs/latest): report.md, report.html, figures/, metrics.json")
    return rc


def _report(args: argparse.Namespace) -> int:
    from auv_experiments.docs_tables import regenerate_docs
    from auv_experiments.report import report

    if args.docs:
        if args.runs or args.out:
            print("auv report: --docs RUN takes no BAG_OR_RUN_DIR and no --out", file=sys.stderr)
            return 2
        try:
            done = regenerate_docs(Path(args.docs), Path(args.root))
        except (OSError, ValueError) as exc:
            print(f"auv report --docs: {exc}", file=sys.stderr)
            return 2
        print("\n".join(done))
        return 0
    if not args.runs or not args.out:
        print("auv report: give BAG_OR_RUN_DIR... and --out (or --docs RUN)", file=sys.stderr)
        return 2
    files = report([Path(p) for p in args.runs], Path(args.out), ns=args.namespace)
    print(f"report: {files['markdown']}, {files['html']}, {files['metrics']}")
    return 0


def _view(args: argparse.Namespace) -> int:
    """Serve the graph's topics to Foxglove, or (``--write-layout``) write the layout that plots them."""
    from auv_bag.view import absolute_namespace

    if args.write_layout:
        from auv_bag.foxglove_layout import write_layout
        from auv_graph.startup import namespace_error
        from auv_vehicles.params import load_params

        namespace = absolute_namespace(args.namespace)
        try:
            if error := namespace_error(namespace):
                raise ValueError(error)
            limit = math.degrees(load_params(args.vehicle).fins.max_angle)
            path = write_layout(Path(args.write_layout), limit, namespace)
        except (ValueError, OSError) as err:
            print(f"auv view: {err}", file=sys.stderr)
            return 2
        print(f"layout: {path} (namespace {namespace}, fins ±{limit:g}°); in Foxglove: Layouts, Import from file")
        return 0
    from auv_bag.viewer_node import serve

    return serve(args, ["--ros-args", *args.ros_args] if args.ros_args is not None else [])


def _view_parser(sub) -> None:
    from auv_bag.view import add_view_arguments

    v = sub.add_parser("view", help="serve the graph's topics live to Foxglove (WebSocket, ws://127.0.0.1:8765; "
                       "subprotocol foxglove.sdk.v1 or foxglove.websocket.v1)")
    add_view_arguments(v)
    v.add_argument("--write-layout", metavar="FILE", help="write the Foxglove layout for this namespace and "
                   "--vehicle's fin limits to FILE instead of serving")
    v.add_argument("--vehicle", default="paper", help="with --write-layout: a shipped vehicle or a vehicle folder "
                   "(default paper), for the fins' limit lines")
    v.add_argument("--ros-args", dest="ros_args", nargs=argparse.REMAINDER, default=None,
                   help="ROS arguments for the node")
    v.set_defaults(func=_view)


def _identify(args: argparse.Namespace) -> int:
    """``auv identify``: read the bags, identify, write params.yaml, print the report (bad input: exit 2)."""
    from auv_bag.reader import BagError
    from auv_experiments.identification_bags import record_from_bag
    from auv_vehicles.identification.data import IdentificationError
    from auv_vehicles.identification.report import params_document, report_lines
    from auv_vehicles.identification.run import identify
    from auv_vehicles.params import load_params
    from auv_vehicles.yaml_files import read_yaml

    dive = "dive-heave" if args.heave else "dive"
    planes = {"both": ("steering", dive), "steering": ("steering",), "dive": (dive,)}[args.planes]
    try:
        prior = load_params(args.vehicle)
        out = Path(args.out) if args.out else _identify_out(Path(args.vehicle))
        records = []
        for bag in args.bags:
            print(f"reading {bag}", file=sys.stderr)
            records.append(record_from_bag(bag, args.namespace))
        extra = []
        for bag in args.disturbance_from or []:
            print(f"reading {bag}", file=sys.stderr)
            extra.append(record_from_bag(bag, args.namespace))
        ident = identify(records, prior, planes, progress=lambda msg: print(msg, file=sys.stderr),
                         disturbance_records=extra)
    except (IdentificationError, BagError, FileNotFoundError, ValueError) as exc:
        print(f"auv identify: {exc}", file=sys.stderr)
        return 2
    doc = params_document(read_yaml(prior.folder / "params.yaml"), ident)
    out.mkdir(parents=True, exist_ok=True)
    (out / "params.yaml").write_text(yaml.safe_dump(doc, sort_keys=False, allow_unicode=True, width=120))
    print("\n".join(report_lines(ident)))
    print(f"params.yaml -> {out / 'params.yaml'}")
    return 0


def _identify_out(vehicle: Path) -> Path:
    """The default output folder: ``<vehicle folder>/identified`` (a vehicle folder of its own)."""
    if not vehicle.is_dir():
        raise ValueError(f"--vehicle {vehicle} is a shipped vehicle, not a folder: give --out DIR")
    return vehicle / "identified"


def _study_parser(sub, name: str, stem: str, func, help_text: str) -> argparse.ArgumentParser:
    """A study command: --out (its <stem>.json and .md), --jobs, --quiet."""
    p = sub.add_parser(name, help=help_text)
    p.add_argument("--out", required=True, help=f"directory for {stem}.json and {stem}.md")
    p.add_argument("--jobs", type=int, help="worker processes (default: the cores)")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    _add_cluster(p)
    p.set_defaults(func=_on_executor(func))
    return p


def _add_cluster(p: argparse.ArgumentParser) -> None:
    """A sweep command's --cluster (its runs on a Dask cluster; README, "Sweeps on a cluster")."""
    p.add_argument("--cluster", metavar="ADDRESS", help="run the sweep on the Dask cluster at ADDRESS "
                   "(tcp://HOST:8786), or 'local' to start one here and print its dashboard; default "
                   "$AUV_CLUSTER, else a process pool on this machine")


def _on_executor(func, pool_jobs: bool = True):
    """``func(args, ...)`` with ``args.executor``: the cluster of --cluster or AUV_CLUSTER, else a local pool
    of --jobs processes (``pool_jobs=False``: of every core). An unreachable cluster or a failed task is one
    line and exit 1."""
    def run(args: argparse.Namespace, *rest) -> int:
        from auv_experiments.executor import ClusterError, TaskError, make_executor

        try:
            with make_executor(args.cluster, args.jobs if pool_jobs else None) as executor:
                args.executor = executor
                return func(args, *rest)
        except (ClusterError, TaskError) as exc:
            print(f"auv {args.command}: {exc}", file=sys.stderr)
            return 1
    return run


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="auv", description=__doc__)
    sub = p.add_subparsers(dest="command", required=True)
    s = sub.add_parser("simulate", help="run one scenario offline, or the paper suite")
    s.add_argument("scenario", nargs="?", help="scenario YAML file")
    s.add_argument("--out", required=True, help="output directory")
    s.add_argument("--suite", help="run a suite instead: paper, or adaptivity (plant coefficients x0.7, x1.3)")
    s.add_argument("--controllers", help="comma list of controller kinds (suite)")
    s.add_argument("--perturb", help="scale coefficients, e.g. N_r=0.7,M_q=0.7 (suite)")
    s.add_argument("--channels", help="comma list of channels (suite; default rudder,yaw,pitch,depth; adaptivity: "
                   "yaw,pitch,depth)")
    s.add_argument("--seeds", help="comma list of seeds (suite; default the evaluation seeds)")
    s.add_argument("--seed", type=int, help="override the scenario's seed")
    s.add_argument("--duration", type=float, help="run length [s] (suite default 600; with a scenario file: "
                   "replaces its duration)")
    s.add_argument("--jobs", type=int, help="parallel processes (default: all cores)")
    s.add_argument("--quiet", action="store_true", help="no progress bar")
    _add_cluster(s)
    s.add_argument("--vehicle", default="paper", help="the suite's vehicle: a shipped name or a vehicle folder "
                   "(default paper); its designs fly it, its disturbances scale to its fins")
    s.set_defaults(func=_simulate)
    t = sub.add_parser("tune", help="tune the baselines (PIDs, LQI weights, the RNF outer depth loop) on the "
                       "tuning seeds and tuning plants with one objective (docs/tuning.md)")
    t.add_argument("--max-evals", type=int, default=60)
    t.add_argument("--jobs", type=int)
    t.add_argument("--channels", default="rudder,yaw,pitch,depth")
    t.add_argument("--variants", default=",".join(kind_table.tune_variants(joined=True)),
                   help="comma list of the designs the installed kinds declare, in the order to make them: "
                   + ", ".join(f"{name} ({doc})" if doc else name for name, doc in _tune_docs().items())
                   + " (default: %(default)s)")
    t.add_argument("--vehicle", default="paper", help="a shipped vehicle or a vehicle folder (default paper)")
    t.add_argument("--out", help="gains file (default: the vehicle's designs/tuned_gains.yaml)")
    t.add_argument("--batch", action="store_true", help="evaluate each Nelder-Mead step's candidates "
                   "together: scipy's path and result, less wall time for more runs (docs/tuning.md)")
    _add_cluster(t)
    t.set_defaults(func=_on_executor(_tune))
    fa = sub.add_parser("factors", help="why the RNF misses its goal: one RNF setting changed at a time, "
                        "on the tuning seeds (docs/results.md)")
    fa.add_argument("--out", required=True, help="output directory (tables, rows, trained networks)")
    fa.add_argument("--channels", default="yaw,depth")
    fa.add_argument("--factors", help="comma list of factors (default all)")
    fa.add_argument("--part", choices=("settings", "sources", "all"), default="all",
                    help="the settings study, the error sources (reference, disturbance, noise) or both")
    fa.add_argument("--plants", help="plants instead of the channel's own, ';'-separated, each like the suite's "
                    "--perturb ('' is nominal), e.g. ';N_r=0.6;N_delta=0.6' (sources: default nominal only)")
    fa.add_argument("--duration", type=float, default=300.0, help="run length [s]")
    fa.add_argument("--jobs", type=int)
    fa.add_argument("--quiet", action="store_true", help="no progress bar")
    _add_cluster(fa)
    fa.set_defaults(func=_on_executor(_factors))

    vs = _study_parser(sub, "vehicle-study", "vehicle", _vehicle_study, "heading and depth together: shaped "
                       "steps per controller, and each channel's RMSE together against alone")
    vs.add_argument("--part", choices=("steps", "combined", "all"), default="all")
    vs.add_argument("--seeds", help="comma-separated seeds (default 1,2,3,4,5)")
    ad = _study_parser(sub, "adaptation-study", "adaptation", _adaptation_study, "the RNF on remus100 from its "
                       "own design, the paper's ported design and an untrained network, against ported fixed-gain "
                       "PIDs (docs/results.md)")
    ad.add_argument("--seeds", help="comma-separated evaluation seeds (default 1,2,3)")
    ad.add_argument("--duration", type=float, default=3600.0, help="run length [s] (default 3600)")
    ad.add_argument("--vehicle", default="remus100", metavar="NAME_OR_DIR",
                    help="the design folder whose RNF the starts take (default remus100)")
    ad.add_argument("--plant", metavar="NAME_OR_DIR", help="fly the vehicle's parameters and designs with this "
                    "folder's model: and nonlinear: sections, e.g. remus100-6dof (default: the vehicle's own model)")
    ad.add_argument("--starts", help="comma-separated starts (default: all on remus100, else "
                    "designed,untrained,frozen,pd-only; the ported ones only on the default vehicle and plant)")
    ad.add_argument("--channels", help="comma-separated channels (default yaw,depth)")
    gv = _study_parser(sub, "governor-study", "governor", _governor_study, "the shipped survey against a weaker "
                       "rudder (Y_delta, N_delta scaled), each kind with the design governor and the adapting one "
                       "(docs/results.md)")
    gv.add_argument("--seeds", help="comma-separated seeds (default 1,2,3)")
    gv.add_argument("--rudders", help="comma-separated rudder factors (default 1,0.8,0.7)")
    _study_parser(sub, "bandwidth-study", "bandwidth", _bandwidth_study, "each kind's error across reference "
                  "period on yaw and depth, paper and remus100 (docs/results.md)")
    ve = sub.add_parser("vehicle", help="make a vehicle folder from another, or check one (docs/vehicles.md)")
    vsub = ve.add_subparsers(dest="vehicle_command", required=True)
    vn = vsub.add_parser("new", help="copy a vehicle folder (params.yaml and designs/) to a new folder")
    vn.add_argument("dest", metavar="DEST", help="the new vehicle folder (must not exist)")
    vn.add_argument("--from", dest="source", required=True, metavar="NAME_OR_PATH",
                    help="a shipped vehicle or a vehicle folder to start from")
    vn.add_argument("--name", help="the copy's name in params.yaml (default: DEST's basename)")
    vn.add_argument("--no-designs", action="store_true",
                    help="copy params.yaml only: a different hull starts without another's designs")
    vn.set_defaults(func=_vehicle_new)
    vc = vsub.add_parser("check", help="validate a vehicle: parameters, signs, open-loop stability, fin "
                         "authority, designs (exit 1 on an error)")
    vc.add_argument("vehicle", metavar="NAME_OR_PATH", help="a shipped vehicle or a vehicle folder")
    vc.set_defaults(func=_vehicle_check)
    idf = sub.add_parser("identify", help="learn a vehicle's design model (steering and dive-plane coefficients, "
                         "fin servo lag) from its recorded runs (docs/identification.md)")
    idf.add_argument("bags", nargs="+", metavar="BAG", help="recorded runs (bag directories or .mcap files); the "
                     "last is held out for the fit report (with one bag: its last quarter)")
    idf.add_argument("--vehicle", required=True, metavar="DIR", help="the vehicle folder (or shipped name) whose "
                     "params.yaml is the prior and the layout of the output")
    idf.add_argument("--out", metavar="DIR", help="folder for the identified params.yaml (default DIR/identified)")
    idf.add_argument("--planes", choices=("both", "steering", "dive"), default="both",
                     help="which planes to identify (default both)")
    idf.add_argument("--heave", action="store_true", help="fit the dive plane with its heave velocity (the Munk "
                     "moment M_w beside M_q, M_delta, z_G): for a hull whose heave is free, as the 6-DOF plant's "
                     "(docs/identification.md)")
    idf.add_argument("--disturbance-from", nargs="+", metavar="BAG", help="runs to refit the predictor's noise "
                     "model on, the coefficients held (e.g. zigzags, for a predictor of turns; docs/identification.md)")
    idf.add_argument("--namespace", default="/auv", help="namespace of the recorded topics (default /auv)")
    idf.set_defaults(func=_identify)
    tr = sub.add_parser("train", help="pre-train the RNF network from closed-loop excitation")
    tr.add_argument("scenario", nargs="?", help="an rnf scenario (its settings, channel, seed, disturbance)")
    tr.add_argument("--out", help="weights file (.npz)")
    tr.add_argument("--loop", choices=("own", "cascade"), default="own",
                    help="depth: excite the pitch network in its own pitch loop (default) or inside the cascade")
    tr.add_argument("--vehicle", help="train the vehicle's networks (rudder, yaw, pitch) on tuning seed 101 into "
                    "its designs folder")
    tr.add_argument("--channels", help="with --vehicle: comma list of rudder, yaw, pitch (default all three)")
    tr.add_argument("--defaults", action="store_true", help="the same as --vehicle paper")
    tr.add_argument("--rates", action="store_true", help="with --vehicle: the networks of an RNF that reads the "
                    "gyro (rates: true; yaw, pitch) into designs/rnf_<channel>_rates.npz, the shipped ones untouched")
    tr.add_argument("--jobs", type=int, help="with --vehicle: processes training channels at once (default: the cores)")
    _add_cluster(tr)
    tr.set_defaults(func=_on_executor(_train))
    r = sub.add_parser("run-paper", help="the main job: the paper matrix through the node graph, the "
                       "offline suite and the report, into runs/<timestamp>")
    r.add_argument("--runs", default="runs", help="parent directory of the run (default runs)")
    r.add_argument("--full", action="store_true",
                   help="every controller kind and the five evaluation seeds through the graph")
    r.add_argument("--seeds", help="comma list of seeds for the graph runs (default 1; --full: 1,2,3,4,5)")
    r.add_argument("--duration", type=float,
                   help=f"graph run length [s] (default {GRAPH_DURATION:g}; --full: 600); the offline suite is 600 s")
    r.add_argument("--jobs", type=int, default=2, help="graphs run at a time (default 2)")
    _add_cluster(r)
    r.set_defaults(func=_on_executor(_run_paper, pool_jobs=False))
    rp = sub.add_parser("report", help="figures, metrics table and HTML from recorded runs")
    rp.add_argument("runs", nargs="*", metavar="BAG_OR_RUN_DIR",
                    help="run directories (scenario.yaml + bag/, as `auv launch --out RUN --record RUN/bag` "
                    "writes), or their bags")
    rp.add_argument("--out", help="output directory")
    rp.add_argument("--docs", metavar="RUN", help="instead: regenerate docs/results.md's generated tables and the "
                    "README's figure from RUN (runs/latest of `auv run-paper`, or a `auv simulate --suite paper` "
                    "folder)")
    rp.add_argument("--root", default=".", help="with --docs: the checkout holding docs/ (default .)")
    rp.add_argument("--namespace", default="/auv", help="namespace of the recorded topics (default /auv)")
    rp.set_defaults(func=_report)
    from auv_bag.cli import add_bag_commands
    from auv_bringup.launch_cli import add_launch_commands

    add_launch_commands(sub)
    add_bag_commands(sub)
    _view_parser(sub)
    return p


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except ScenarioError as exc:
        print(f"auv: scenario error: {exc}", file=sys.stderr)
        return 2
    except ConfigError as exc:
        print(f"auv: config error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("auv: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
