"""Paper-style figures: per channel and reference, panels uncontrolled / PID / RNF; the
report's comparison, a vehicle-mode mission, the factor study.

:func:`draw_figures` picks the runs of each figure (one per controller, its lowest seed)
and names its file. Each panel shows the reference against the response (degrees for angles, metres for
depth, positive down drawn downwards as a depth axis), the fin angle with its
saturation limits, and the tracking error, so a reader sees at a glance what the
paper's Figures 6–12 show and what they leave out.
"""

from __future__ import annotations

import math
from collections import defaultdict
from collections.abc import Iterable, Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.colors import LogNorm  # noqa: E402
from matplotlib.patches import Rectangle  # noqa: E402

from auv_experiments.factor_study import plant_labels, unit  # noqa: E402
from auv_experiments.summary import channel_rank, kind_key, panel_key  # noqa: E402
from auv_experiments.tables import display_unit  # noqa: E402
from auv_graph.metrics import tracking_error  # noqa: E402
from auv_rnf_controller import kinds  # noqa: E402

LABELS = {"rudder": "rudder angle δr", "yaw": "yaw ψ", "pitch": "pitch θ", "depth": "depth z"}
FIN = {"rudder": "rudder δr", "yaw": "rudder δr", "pitch": "stern planes δs", "depth": "stern planes δs"}
STYLE = {"ref": dict(color="black", lw=1.2, ls="--", label="reference"),
         "y": dict(color="tab:blue", lw=1.2, label="response"),
         "fin": dict(color="tab:orange", lw=0.9, label="fin angle"),
         "lim": dict(color="tab:red", lw=0.8, ls=":", label="fin limit")}


def _instability(m: dict, t_end: float) -> str:
    """Why a run is not stable, as the figure says it (docs/metrics.md)."""
    if m.get("diverged"):
        return f"left the model's range at t = {t_end:.0f} s"
    if m.get("in_linear_range") is False:
        return "not stable: outside the linear model's range"
    if m.get("saturated_growth"):
        return "not stable: error grows with the fins saturated"
    return "not stable: error past its bound"


def _verdict(m: dict, k: float, unit: str) -> str:
    """The panel's title after the controller: what the bag lacks, the RMSE, or diverged."""
    if m.get("record", "complete") != "complete":
        return str(m["record"])
    rmse = m.get("rmse", math.nan)
    return f"RMSE {rmse * k:.3g} {unit}" if rmse is not None and math.isfinite(rmse) else "diverged"


def _panel(axes, run: dict, u_max: float) -> None:
    s, m, ch = run["series"], run["metrics"], run["channel"]
    k, unit = display_unit(ch)
    t = np.asarray(s["t"])
    ax, axf, axe = axes
    ax.plot(t, np.asarray(s["ref"]) * k, **STYLE["ref"])
    y = np.asarray(s.get("y_true", s["y"]))  # the output the metrics score
    ax.plot(t, y * k, **STYLE["y"])
    ref_span = max(float(np.nanmax(np.abs(np.asarray(s["ref"]) * k), initial=0.0)), 1e-6)
    lim = 1.8 * ref_span
    ax.set_ylim(-lim, lim)
    title = kinds.title(run["controller"])
    verdict = _verdict(m, k, unit)
    if m.get("record", "complete") == "complete" and (m.get("diverged") or not m.get("stable", True)):
        t_end = float(t[-1]) if t.size else 0.0
        ax.axvline(t_end, color="tab:red", lw=0.8)
        ax.annotate(_instability(m, t_end), xy=(0.03, 0.06), xycoords="axes fraction", color="tab:red",
                    fontsize=8)
    if ch == "depth":
        ax.invert_yaxis()
    ax.set_title(f"{title}: {verdict}", fontsize=9)
    ax.set_ylabel(f"{LABELS[ch]} [{unit}]" + (" (down)" if ch == "depth" else ""))
    axf.plot(t, np.degrees(s["fin"]), **STYLE["fin"])
    for sign in (1, -1):
        axf.axhline(sign * math.degrees(u_max), **(STYLE["lim"] | ({} if sign > 0 else {"label": None})))
    axf.set_ylabel(f"{FIN[ch]} [deg]")
    axf.set_ylim(-1.25 * math.degrees(u_max), 1.25 * math.degrees(u_max))
    err = tracking_error(ch, s["ref"], y) * k
    axe.plot(t, err, color="tab:green", lw=0.9, label="error")
    axe.axhline(0, color="grey", lw=0.5)
    finite = err[np.isfinite(err)]
    if finite.size and np.max(np.abs(finite)) > lim:
        axe.set_ylim(-lim, lim)
    axe.set_ylabel(f"error [{unit}]")
    axe.set_xlabel("time [s]")
    for a in axes:
        a.grid(alpha=0.3)


def channel_figure(runs: list[dict], path: Path, u_max: float) -> Path:
    """One figure: a column per run (e.g. none, PID, RNF) with response, fin and error rows."""
    ch, ref = runs[0]["channel"], runs[0]["reference"]
    fig, axes = plt.subplots(3, len(runs), figsize=(4.6 * len(runs), 7.2), sharex=True, squeeze=False,
                             gridspec_kw={"height_ratios": [2.2, 1, 1]})
    for j, run in enumerate(runs):
        _panel(axes[:, j], run, u_max)
    axes[0, 0].legend(loc="upper right", fontsize=7)
    axes[1, 0].legend(loc="upper right", fontsize=7)
    fig.suptitle(f"{LABELS[ch]}, {ref} reference (paper set, seed {runs[0].get('seed', '?')}; RMSE after the "
                 "30 s settling time)", fontsize=11)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def factor_figure(channel: str, lines: list[tuple], path: Path, marks: dict[str, float] | None = None) -> Path:
    """The factor study of one channel: each setting's mean RMSE per plant, the first setting's
    (the shipped RNF's) nominal RMSE as a reference line, and ``marks`` (label → RMSE in SI,
    e.g. the goal) as dashed lines; a diverged cell is drawn full, hatched."""
    name, scale = unit(channel)
    plants = plant_labels(lines[0][1])
    labels = [f"{s.factor}: {s.label}" for s, _ in lines]
    vals = np.array([[m[f"rmse {p}"] * scale for p in plants] for _, m in lines])
    finite = vals[np.isfinite(vals)]
    top = 1.1 * float(finite.max()) if finite.size else 1.0
    fig, ax = plt.subplots(figsize=(10, 0.32 * len(lines) + 1.5))
    y = np.arange(len(lines))
    h = 0.8 / len(plants)
    for j, p in enumerate(plants):
        v = vals[:, j]
        bad = ~np.isfinite(v)
        ax.barh(y + j * h, np.where(bad, top, v), h, label=p, color=f"C{j}")
        if bad.any():
            ax.barh((y + j * h)[bad], top, h, color="none", edgecolor="k", hatch="//")
    ax.axvline(vals[0, 0], color="k", lw=0.8, ls=":", label=f"{labels[0]} ({plants[0]})")
    for i, (label, v) in enumerate((marks or {}).items()):
        ax.axvline(v * scale, color=f"C{len(plants) + i}", lw=1.0, ls="--", label=label)
    ax.set_yticks(y + 0.4 - h / 2, labels, fontsize=7)
    ax.invert_yaxis()
    ax.set_xlim(0, top)
    ax.set_xlabel(f"mean RMSE [{name}] (tuning seeds; hatched: diverged)")
    ax.set_title(f"RNF factor study, {channel}")
    ax.legend(fontsize=7, loc="lower right")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def mission_figure(series: dict, path: Path, title: str = "") -> Path:
    """A vehicle-mode run: heading and depth against their commanded and shaped references,
    and the track over ground (north up, east right)."""
    fig, (ax_h, ax_z, ax_t) = plt.subplots(1, 3, figsize=(15, 4.2))
    t = series["t"]
    deg = 180.0 / math.pi
    ax_h.plot(t, series["yaw.ref_cmd"] * deg, color="grey", lw=0.9, ls=":", label="commanded")
    ax_h.plot(t, series["yaw.ref"] * deg, **STYLE["ref"] | {"label": "shaped reference"})
    ax_h.plot(t, series["yaw.y_true"] * deg, **STYLE["y"] | {"label": "heading"})
    ax_h.set(xlabel="t [s]", ylabel="heading ψ [°] (NED, unwrapped)", title="heading")
    ax_z.plot(t, series["depth.ref_cmd"], color="grey", lw=0.9, ls=":", label="commanded")
    ax_z.plot(t, series["depth.ref"], **STYLE["ref"] | {"label": "shaped reference"})
    ax_z.plot(t, series["depth.y_true"], **STYLE["y"] | {"label": "depth"})
    ax_z.invert_yaxis()
    ax_z.set(xlabel="t [s]", ylabel="depth z [m] (down)", title="depth")
    ax_t.plot(series["east"], series["north"], color="tab:blue", lw=1.2)
    ax_t.plot(series["east"][:1], series["north"][:1], "o", color="tab:green", label="start")
    ax_t.plot(series["east"][-1:], series["north"][-1:], "s", color="tab:red", label="end")
    ax_t.set(xlabel="east [m]", ylabel="north [m]", title="track over ground")
    ax_t.set_aspect("equal", adjustable="datalim")
    for ax in (ax_h, ax_z, ax_t):
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8, loc="best")
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def _ratio_text(v: float) -> str:
    return f"{v:.2f}" if v < 10 else (f"{v:.0f}" if v < 1000 else f"{v:.0e}")


MARKS = {"diverged": ("black", "white", None), "incomplete": ("lightgrey", "black", "//"), "empty": ("white", "black", None)}
"""Cell status → (face colour, text colour, hatch) of a square with no ratio in the comparison."""


def comparison_figure(entries: list[dict], path: Path, label=str) -> Path:
    """The report's comparison: per source, a heatmap of each controller's mean RMSE over the best one
    in its channel × reference column (log colour scale, the number written in), diverged and
    incomplete squares marked (:func:`auv_experiments.verdicts.comparison` makes the entries)."""
    sources = list(dict.fromkeys(e["source"] for e in entries))
    finite = [e["ratio"] for e in entries if math.isfinite(e["ratio"])]
    norm = LogNorm(1.0, min(max(max(finite, default=10.0), 10.0), 1e3))
    cmap = plt.get_cmap("YlOrRd")
    per = [[e for e in entries if e["source"] == s] for s in sources]
    ncols = [len({(e["channel"], e["reference"]) for e in es}) for es in per]
    nkinds = max(len({e["controller"] for e in es}) for es in per)
    fig, axes = plt.subplots(1, len(sources), figsize=(1.15 * sum(ncols) + 2.5 * len(sources) + 1.5,
                                                       0.5 * nkinds + 2.2),
                             squeeze=False, layout="constrained", width_ratios=ncols)
    for ax, src, es in zip(axes[0], sources, per, strict=True):
        cols = list(dict.fromkeys((e["channel"], e["reference"]) for e in es))
        kinds = sorted({e["controller"] for e in es}, key=kind_key)
        grid = np.full((len(kinds), len(cols)), np.nan)
        for e in es:
            grid[kinds.index(e["controller"]), cols.index((e["channel"], e["reference"]))] = e["ratio"]
        image = ax.imshow(np.ma.masked_invalid(grid), cmap=cmap, norm=norm, aspect="auto")
        for e in es:
            i, j = kinds.index(e["controller"]), cols.index((e["channel"], e["reference"]))
            v = e["ratio"]
            if math.isfinite(v):
                dark = norm(min(v, norm.vmax)) > 0.6
                ax.text(j, i, _ratio_text(v), ha="center", va="center", fontsize=8,
                        color="white" if dark else "black")
                continue
            face, ink, hatch = MARKS.get(e["status"], MARKS["empty"])
            ax.add_patch(Rectangle((j - 0.5, i - 0.5), 1, 1, facecolor=face, hatch=hatch, edgecolor="grey", lw=0.3))
            ax.text(j, i, "n/a" if e["status"] in ("ok", "empty") else e["status"], ha="center", va="center",
                    fontsize=7, color=ink, bbox=dict(facecolor=face, edgecolor="none", pad=1) if hatch else None)
        ax.set_xticks(range(len(cols)), [f"{ch}\n{ref}" for ch, ref in cols], fontsize=8)
        ax.set_yticks(range(len(kinds)), kinds, fontsize=8)
        ax.set_title(label(src), fontsize=10)
    fig.colorbar(image, ax=axes[0].tolist(), label="mean RMSE / best in the column (log)")
    fig.suptitle("Every controller against the best one per channel and reference", fontsize=11)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path


def figure_groups(runs: Iterable[dict]) -> dict[tuple[str, str, str], list[dict]]:
    """(vehicle, channel, reference) → one run per controller (its lowest seed), in panel order."""
    best: dict[tuple[str, str, str, str], dict] = {}
    for r in runs:
        key = (r.get("vehicle_set", "paper"), r["channel"], r["reference"], r["controller"])
        if key not in best or r["seed"] < best[key]["seed"]:
            best[key] = r
    groups: dict[tuple[str, str, str], list[dict]] = defaultdict(list)
    for (vehicle, ch, ref, _), r in best.items():
        groups[(vehicle, ch, ref)].append(r)
    return {k: sorted(v, key=lambda r: panel_key(r["controller"]))
            for k, v in sorted(groups.items(), key=lambda kv: (kv[0][0] != "paper", kv[0][0],
                                                               channel_rank(kv[0][1]), kv[0][2]))}


def figure_name(vehicle: str, channel: str, reference: str) -> str:
    """``<channel>-<reference>.png``, prefixed by the vehicle unless it is the paper set."""
    return f"{'' if vehicle == 'paper' else vehicle + '-'}{channel}-{reference}.png"


def draw_figures(runs: Sequence[dict], out: Path) -> list[Path]:
    """One PNG per channel × reference into ``out``, and one per vehicle-mode mission (heading,
    depth and the track over ground)."""
    figs = [channel_figure(group, out / figure_name(vehicle, ch, ref), group[0]["u_max"])
            for (vehicle, ch, ref), group in figure_groups(runs).items()]
    missions = {r["vehicle"]["name"]: r["vehicle"]["series"] for r in runs if "vehicle" in r}
    return figs + [mission_figure(series, out / f"mission-{name}.png", name) for name, series in missions.items()]
