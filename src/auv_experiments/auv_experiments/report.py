"""``auv report``: figures, a metrics table and a self-contained HTML page from recorded runs.

A run directory is what ``auv launch SCN --out RUN --record RUN/bag`` writes: the series
and metrics are rebuilt from the bag (:mod:`auv_experiments.bag_series`), never taken from
the plant's own files, so the report shows what went over the wire. One figure per
channel × reference, a panel per controller (uncontrolled, the PIDs, the RNF, then the
others), the lowest seed of each. Rows from elsewhere (the offline suite) can join the
table and metrics.json, marked by their ``source``.
"""

from __future__ import annotations

import base64
import html
import json
import math
from collections import defaultdict
from collections.abc import Iterable, Sequence
from pathlib import Path

import numpy as np

from auv_experiments.bag_series import metrics_from_series, read_run, track_from_bag
from auv_experiments.scenario import Scenario, ScenarioError, graph_scenario
from auv_graph.contract import absolute_reference

PANEL_ORDER = ("none", "pid-table3", "pid-tuned", "rnf")
"""Panels first in this order (the paper's comparison), then any other controller by name."""
CHANNEL_ORDER = ("rudder", "yaw", "pitch", "depth")
ROW_KEYS = ("source", "name", "channel", "reference", "controller", "seed")


def find_run(path: Path) -> tuple[Path, Path]:
    """(scenario.yaml, bag dir) of a run directory, or of a bag whose parent holds scenario.yaml."""
    if (path / "metadata.yaml").is_file():
        bag, scn = path, path.parent / "scenario.yaml"
    else:
        bag, scn = path / "bag", path / "scenario.yaml"
    if not scn.is_file() or not (bag / "metadata.yaml").is_file():
        raise ScenarioError(f"{path}: not a recorded run (need scenario.yaml and bag/ with metadata.yaml)")
    return scn, bag


def load_run(path: Path, ns: str = "/auv") -> list[dict]:
    """One recorded run: its identity, series and metrics, all from the bag; a vehicle-mode run
    is one entry per channel (its name ``<name>.<channel>``), so tables and figures show each."""
    scn_path, bag = find_run(Path(path))
    scn = graph_scenario(str(scn_path))
    runs = []
    for ch in scn.channels:
        sub = scn.sub(ch)
        prefix = f"{ch}." if scn.vehicle_mode else ""
        series, record = read_run(bag, sub, ns, prefix, shaped=absolute_reference(sub.reference))
        metrics = metrics_from_series(series, sub, record)
        runs.append({**identity(sub, "graph"), "metrics": metrics, "series": series, "u_max": fin_limit(sub),
                     "path": str(path)})
    if scn.vehicle_mode and {"yaw", "depth"} == set(scn.channels) and all("ref_cmd" in r["series"] for r in runs):
        runs[0]["vehicle"] = {"name": scn.name, "series": mission_series(runs, track_from_bag(bag, ns))}
    return runs


def mission_series(runs: Sequence[dict], track: dict[float, tuple[float, float]]) -> dict:
    """The series :func:`auv_experiments.figures.mission_figure` draws, from a vehicle run's two
    channels (rows where both have one) and the track (north, east by time)."""
    by = {r["channel"]: r["series"] for r in runs}
    times = sorted(set(by["yaw"]["t"]) & set(by["depth"]["t"]) & set(track))
    out: dict = {"t": np.array(times), "north": np.array([track[t][0] for t in times]),
                 "east": np.array([track[t][1] for t in times])}
    for ch, s in by.items():
        index = {t: i for i, t in enumerate(s["t"])}
        rows = [index[t] for t in times]
        for key in ("ref", "ref_cmd", "y_true" if "y_true" in s else "y"):
            out[f"{ch}.{'y_true' if key == 'y' else key}"] = s[key][rows]
    return out


def identity(scn: Scenario, source: str) -> dict:
    return {"source": source, "name": scn.name, "channel": scn.channel, "reference": scn.reference["kind"],
            "controller": scn.controller["kind"], "seed": scn.seed}


def fin_limit(scn: Scenario) -> float:
    return scn.vehicle_params().fins.max_angle


def metrics_row(run: dict) -> dict:
    """A metrics.json entry: who (source, channel, reference, controller, seed) and the metrics."""
    return {**{k: run[k] for k in ROW_KEYS if k in run}, **run["metrics"]}


def panel_key(kind: str) -> tuple[int, str]:
    return (PANEL_ORDER.index(kind), "") if kind in PANEL_ORDER else (len(PANEL_ORDER), kind)


def figure_groups(runs: Iterable[dict]) -> dict[tuple[str, str], list[dict]]:
    """(channel, reference) → one run per controller (its lowest seed), in panel order."""
    best: dict[tuple[str, str, str], dict] = {}
    for r in runs:
        key = (r["channel"], r["reference"], r["controller"])
        if key not in best or r["seed"] < best[key]["seed"]:
            best[key] = r
    groups: dict[tuple[str, str], list[dict]] = defaultdict(list)
    for (ch, ref, _), r in best.items():
        groups[(ch, ref)].append(r)
    return {k: sorted(v, key=lambda r: panel_key(r["controller"]))
            for k, v in sorted(groups.items(), key=lambda kv: (_channel_rank(kv[0][0]), kv[0][1]))}


def _channel_rank(channel: str) -> int:
    return CHANNEL_ORDER.index(channel) if channel in CHANNEL_ORDER else len(CHANNEL_ORDER)


def draw_figures(runs: Sequence[dict], out: Path) -> list[Path]:
    """One PNG per channel × reference into ``out``, and one per vehicle-mode mission (heading,
    depth and the track over ground)."""
    from auv_experiments.figures import channel_figure, mission_figure

    figs = [channel_figure(group, out / f"{ch}-{ref}.png", group[0]["u_max"])
            for (ch, ref), group in figure_groups(runs).items()]
    missions = {r["vehicle"]["name"]: r["vehicle"]["series"] for r in runs if "vehicle" in r}
    return figs + [mission_figure(series, out / f"mission-{name}.png", name) for name, series in missions.items()]


def complete(row: dict) -> bool:
    """A row whose numbers are a run's result: an offline run, or a graph run with a complete bag."""
    return row.get("record", "complete") == "complete"


def summarise(rows: Iterable[dict]) -> list[dict]:
    """Per source, channel, reference, controller: runs, stable and tracking n/N, mean and worst RMSE
    of the true output, mean RMSE of the measured one, fin rate, saturation, over the runs with a
    complete record; those without one are counted apart, with what their bags lack."""
    cells: dict[tuple, list[dict]] = defaultdict(list)
    for r in rows:
        cells[(r.get("source", ""), r["channel"], r["reference"], r["controller"])].append(r)
    out = []
    for (src, ch, ref, kind), rs in cells.items():
        done = [r for r in rs if complete(r)]
        out.append({"source": src, "channel": ch, "reference": ref, "controller": kind, "runs": len(done),
                    "record": record_note([r for r in rs if not complete(r)]), **_stats(done)})
    return sorted(out, key=lambda c: (c["source"], _channel_rank(c["channel"]), c["reference"],
                                      panel_key(c["controller"])))


def record_note(incomplete: Sequence[dict]) -> str:
    """``complete``, the one incomplete run's record (``incomplete record (21 samples missing)``),
    or how many are incomplete and what they lack."""
    if not incomplete:
        return "complete"
    if len(incomplete) == 1:
        return str(incomplete[0]["record"])
    missing = sum(int(r.get("missing_samples") or 0) for r in incomplete)
    return f"{len(incomplete)} incomplete records" + (f" ({missing} samples missing)" if missing else "")


def _stats(rs: Sequence[dict]) -> dict:
    """The table's numbers over runs with a result (NaN, shown as n/a, when there is none)."""
    def mean(key: str) -> float:
        return sum(_num(r.get(key)) for r in rs) / len(rs) if rs else math.nan

    rmse = [_num(r.get("rmse")) for r in rs]
    return {"stable": sum(bool(r.get("stable")) for r in rs), "tracking": sum(bool(r.get("tracking")) for r in rs),
            "rmse_mean": mean("rmse"), "rmse_worst": max(rmse, default=math.nan),
            "rmse_measured_mean": mean("rmse_measured"),
            "scored_output": "/".join(sorted({str(r.get("scored_output", "true")) for r in rs})),
            "fin_rate_rms": mean("fin_rate_rms"), "saturation": mean("saturation_fraction")}


def _num(v: object) -> float:
    """A metric as a float; a missing one (None in JSON) is NaN."""
    return math.nan if v is None else float(v)


TABLE_HEAD = ("source", "channel", "reference", "controller", "record", "stable", "tracking", "scored",
              "RMSE mean", "RMSE worst", "RMSE measured", "unit", "fin rate [deg/s]", "saturation [%]")


def table_cells(cells: Iterable[dict]) -> list[list[str]]:
    """The table's text: RMSE in deg (angles) or m (depth), fin rate in deg/s, saturation in %."""
    out = []
    for c in cells:
        scale, unit = (1.0, "m") if c["channel"] == "depth" else (180.0 / math.pi, "deg")
        out.append([c["source"], c["channel"], c["reference"], c["controller"], c["record"],
                    f"{c['stable']}/{c['runs']}", f"{c['tracking']}/{c['runs']}", c["scored_output"] or "n/a",
                    _fmt(c["rmse_mean"] * scale), _fmt(c["rmse_worst"] * scale),
                    _fmt(c["rmse_measured_mean"] * scale), unit, _fmt(math.degrees(c["fin_rate_rms"]), 2),
                    _fmt(100 * c["saturation"], 1)])
    return out


def _fmt(v: float, digits: int = 3) -> str:
    if math.isinf(v):
        return "diverged"
    return "n/a" if math.isnan(v) else f"{v:.{digits}f}"


LEGEND = ("RMSE after the settling time, of the output named under *scored*: *true* is the noise-free "
          "output (sim/true_state), *measured* what the sensors said (a bag without the true state); "
          "*RMSE measured* beside it. *diverged*: the run left the linear model's range (RMSE infinite). "
          "*Stable*: bounded error, inside the linear range, no saturation-driven growth; *tracking*: stable "
          "with an RMSE under a fifth of the reference's own spread (docs/metrics.md). *record*: *complete*, "
          "or *incomplete record (N samples missing)* for a run whose bag lacks samples of the steps it ran "
          "(a recorder that lost messages, a corrupt chunk): such a run is no result, neither stable nor "
          "diverged, and stays out of the numbers (n/N count the complete runs only).")


def markdown(title: str, rows: list[list[str]], figures: Sequence[Path]) -> str:
    lines = [f"# {title}", "", LEGEND, "",
             "| " + " | ".join(TABLE_HEAD) + " |", "|" + "---|" * len(TABLE_HEAD)]
    lines += ["| " + " | ".join(r) + " |" for r in rows]
    lines += ["", "## Figures", ""] + [f"![{p.stem}](figures/{p.name})" for p in figures]
    return "\n".join(lines) + "\n"


def html_page(title: str, rows: list[list[str]], figures: Sequence[Path]) -> str:
    """One file with everything in it: the table and the PNGs as base64 data URIs."""
    esc = html.escape
    head = "".join(f"<th>{esc(h)}</th>" for h in TABLE_HEAD)
    body = "\n".join("<tr>" + "".join(f"<td>{esc(c)}</td>" for c in r) + "</tr>" for r in rows)
    imgs = "\n".join(f'<figure><img alt="{esc(p.stem)}" src="data:image/png;base64,'
                     f'{base64.b64encode(p.read_bytes()).decode()}"><figcaption>{esc(p.stem)}</figcaption>'
                     "</figure>" for p in figures)
    style = ("body{font-family:sans-serif;margin:2em}table{border-collapse:collapse}"
             "td,th{border:1px solid #bbb;padding:2px 8px;text-align:right}th{background:#eee}"
             "img{max-width:100%}figure{margin:1.5em 0}")
    return (f"<!DOCTYPE html>\n<html><head><meta charset='utf-8'><title>{esc(title)}</title>"
            f"<style>{style}</style></head><body><h1>{esc(title)}</h1>\n"
            f"<p>{esc(LEGEND)}</p>\n"
            f"<table><tr>{head}</tr>\n{body}</table>\n<h2>Figures</h2>\n{imgs}\n</body></html>\n")


def write_report(out: Path, runs: Sequence[dict], extra_rows: Sequence[dict] = (),
                 title: str = "AUV control: recorded runs") -> dict[str, Path]:
    """metrics.json, report.md, report.html and figures/*.png of ``runs`` (+ ``extra_rows``) into ``out``."""
    out.mkdir(parents=True, exist_ok=True)
    rows = [metrics_row(r) for r in runs] + list(extra_rows)
    (out / "metrics.json").write_text(json.dumps(rows, indent=1, default=float))
    figures = draw_figures(runs, out / "figures")
    table = table_cells(summarise(rows))
    (out / "report.md").write_text(markdown(title, table, figures))
    (out / "report.html").write_text(html_page(title, table, figures))
    return {"metrics": out / "metrics.json", "markdown": out / "report.md", "html": out / "report.html"}


def report(paths: Sequence[Path], out: Path, ns: str = "/auv") -> dict[str, Path]:
    """``auv report``: load every run, then write the report."""
    return write_report(out, [run for p in paths for run in load_run(Path(p), ns)])
