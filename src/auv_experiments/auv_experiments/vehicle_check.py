"""``auv vehicle check``: is a vehicle folder ready to fly, and what does it still lack?

Pure (no rclpy): :func:`check_vehicle` returns findings, each ``ok``, ``warn`` or ``error``
with a topic and a one-line message; the CLI only formats them. An error makes the vehicle
unusable (its parameters do not load, a fin cannot steer its channel, a mass matrix is not
positive definite, a design file cannot be read); everything a controller can live with is
a warning: an open-loop unstable yaw (many AUVs have one), an unusual sign, a design not
made yet. The checks, in order:

* **parameters**: ``params.yaml`` loads (load_params' error, on one line);
* **signs**: each channel's control effect (:func:`auv_vehicles.models.channel_sign`), the
  damping derivatives Y_v, N_r, M_q and the added-mass terms Y_v̇, N_ṙ, M_q̇ (negative);
* **stability**: the open-loop eigenvalues of each plane without its kinematic integrator
  (ψ̇ = r, ż = −u₀ θ), with the time constant of the unstable ones;
* **fin authority**: the moment a full fin makes (in pitch with the restoring moment at the
  linear range's limit) against the suite's disturbance moment for this vehicle, and the
  turn and depth rates held on half the fins;
* **identification**: where the coefficients came from: as given (a sheet), or identified
  from bags by ``auv identify``, with each identified value's 95 % interval and the model's
  held-out prediction fit, and a warning where either is too poor to design on;
* **designs**: which controller kind can be built on which channel, the provenance of the
  design files, and the commands that make the missing designs, in the order to run them.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from auv_experiments.suite import CHANNELS, MOMENT_AXES, disturbance_for, fin_authority, missing_designs, moment_capacity
from auv_graph.metrics import LINEAR_RANGE
from auv_rnf_controller import kinds
from auv_rnf_controller.designs import GAINS_FILE, vehicle_arg
from auv_vehicles.capacity import capacity
from auv_vehicles.folder import designs_dir, params_file
from auv_vehicles.models import channel_sign, dive_plane_model, steering_mass_damping, steering_model
from auv_vehicles.params import VehicleParams, load_params
from auv_vehicles.yaml_files import read_yaml

OK, WARN, ERROR = "ok", "warn", "error"
KINDS = kinds.select(per_vehicle=True)
"""The controller kinds whose designs are checked: those designed for each vehicle."""
DAMPING = ("Y_v", "N_r", "M_q")
ADDED_MASS = ("Y_vdot", "N_rdot", "M_qdot")
LOAD_ERRORS = (ValueError, TypeError, AttributeError, KeyError, OSError, yaml.YAMLError)
"""What a malformed parameter or design file raises while it is read."""
MARGINAL = 1e-9
"""|Re λ| [1/s] below which a mode is neither stable nor unstable."""


@dataclass(frozen=True)
class Finding:
    """One line of the report; ``data`` holds its numbers for callers and tests."""

    level: str
    topic: str
    message: str
    data: dict[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class VehicleCheck:
    """The findings on one vehicle, and the commands that make its missing designs."""

    vehicle: str
    params_path: Path | None
    findings: tuple[Finding, ...]
    commands: tuple[str, ...] = ()

    @property
    def errors(self) -> list[Finding]:
        return [f for f in self.findings if f.level == ERROR]

    @property
    def warnings(self) -> list[Finding]:
        return [f for f in self.findings if f.level == WARN]

    def topic(self, name: str) -> list[Finding]:
        return [f for f in self.findings if f.topic == name]


def one_line(exc: BaseException) -> str:
    """An exception's message on one line (YAML errors span several)."""
    return " ".join(str(exc).split()) or type(exc).__name__


def check_vehicle(name_or_path: str | Path) -> VehicleCheck:
    """Check the vehicle named by a shipped name, a folder or a ``params.yaml`` path."""
    vehicle = str(name_or_path)
    try:
        path = params_file(vehicle)
    except ValueError as exc:
        return VehicleCheck(vehicle, None, (Finding(ERROR, "parameters", one_line(exc)),))
    try:
        p = load_params(vehicle)
    except LOAD_ERRORS as exc:
        return VehicleCheck(vehicle, path, (Finding(ERROR, "parameters", _load_error(path, exc)),))
    findings = [_loaded(p, path)] + _physical(p)
    if any(f.level == ERROR for f in findings):
        return VehicleCheck(vehicle, path, tuple(findings))
    findings += signs(p) + stability(p) + authority(p, vehicle) + identification(path)
    found, commands = designs(p, vehicle)
    return VehicleCheck(vehicle, path, tuple(findings + found), tuple(commands))


# --- parameters ---------------------------------------------------------------------------

def _load_error(path: Path, exc: BaseException) -> str:
    """load_params' error on one line, naming the file (its own messages do; a YAML parser's does not)."""
    why = one_line(exc)
    if str(path) in why:
        return why
    return f"{path}: {'not valid YAML: ' if isinstance(exc, yaml.YAMLError) else ''}{why}"


def _loaded(p: VehicleParams, path: Path) -> Finding:
    fins = p.fins
    return Finding(OK, "parameters", f"{path.name} loads: name '{p.name}', {len(p.values)} coefficients, fins "
                   f"±{math.degrees(fins.max_angle):.4g}°, {math.degrees(fins.max_rate):.4g}°/s, lag "
                   f"{fins.time_constant:.3g} s")


def _physical(p: VehicleParams) -> list[Finding]:
    """What no model survives: a mass matrix that is not positive definite, a fin limit ≤ 0."""
    out = []
    M, _, _ = steering_mass_damping(p)
    if not np.all(np.linalg.eigvalsh((M + M.T) / 2.0) > 0.0):
        out.append(Finding(ERROR, "parameters", f"the sway-yaw mass matrix M = [[m − Y_vdot, m x_G − Y_rdot], "
                           f"[m x_G − N_vdot, I_z − N_rdot]] = {np.round(M, 4).tolist()} is not positive definite: "
                           "check m, I_z and the added-mass signs"))
    Jy = p["I_y"] - p["M_qdot"]
    if Jy <= 0.0:
        out.append(Finding(ERROR, "parameters", f"I_y − M_qdot = {Jy:.4g} kg·m² is not positive: check I_y and "
                           "M_qdot's sign"))
    bad = [k for k in ("max_angle", "max_rate", "time_constant") if not getattr(p.fins, k) > 0.0]
    if bad:
        out.append(Finding(ERROR, "parameters", f"fins: {', '.join(bad)} must be positive"))
    return out


# --- signs ----------------------------------------------------------------------------------

_EFFECT = {
    "yaw": ("a positive rudder turns the bow to port", "a positive rudder turns the bow to starboard"),
    "pitch": ("positive stern planes pitch the nose down", "positive stern planes pitch the nose up"),
    "depth": ("positive stern planes take it shallower", "positive stern planes take it deeper"),
}


def signs(p: VehicleParams) -> list[Finding]:
    """The control effect of each channel's fin, and the signs of damping and added mass."""
    out = []
    for channel, (negative, positive) in _EFFECT.items():
        try:
            sign = channel_sign(p, channel)
        except ValueError as exc:
            out.append(Finding(ERROR, "signs", one_line(exc)))
            continue
        out.append(Finding(OK, "signs", f"{channel}: {sign:+.0f}, {positive if sign > 0 else negative}",
                           {"channel": channel, "sign": sign}))
        if channel == "yaw" and p["N_delta"] != 0.0 and sign != math.copysign(1.0, p["N_delta"]):
            out.append(Finding(WARN, "signs", f"the rudder's yaw effect ({sign:+.0f}) has the opposite sign of "
                               f"N_delta = {p['N_delta']:.4g} N·m/rad: its sway force Y_delta = "
                               f"{p['Y_delta']:.4g} N/rad outweighs its moment; check Y_delta's units "
                               "(paper-literal shows such a lost decimal point)"))
    out += _negative(p, DAMPING, "damping derivatives", "positive, it feeds the motion instead of damping it")
    out += _negative(p, ADDED_MASS, "added-mass terms", "the water's inertia adds to the hull's, so it is "
                     "negative in Fossen's convention")
    return out


def _negative(p: VehicleParams, keys: tuple[str, ...], what: str, why: str) -> list[Finding]:
    wrong = [k for k in keys if not p[k] < 0.0]
    if not wrong:
        listed = ", ".join(f"{k} = {p[k]:.4g}" for k in keys)
        return [Finding(OK, "signs", f"{what} negative: {listed}")]
    return [Finding(WARN, "signs", f"{k} = {p[k]:.4g} is not negative ({what[:-1]}; {why}): a table printing "
                    "magnitudes needs the sign put back", {"coefficient": k}) for k in wrong]


# --- stability ------------------------------------------------------------------------------

PLANES: dict[str, tuple[str, Callable]] = {
    "steering": ("sway-yaw", steering_model),
    "dive": ("dive plane", dive_plane_model),
}
"""Each plane's label and the model its designs use (the dive plane with heave where the set gives a
heave coefficient); its last state is the kinematic integrator (ψ or z), the others the dynamics."""

_SYMBOLS = {"v": "v", "r": "r", "w": "w", "q": "q", "theta": "θ"}


def plane_label(p: VehicleParams, plane: str) -> str:
    """A plane's label with its dynamic states, e.g. ``dive plane (w, q, θ)``."""
    label, model = PLANES[plane]
    return f"{label} ({', '.join(_SYMBOLS[s] for s in model(p).states[:-1])})"


def open_loop_eigenvalues(p: VehicleParams, plane: str) -> np.ndarray:
    """Eigenvalues of a plane's A without its kinematic integrator (ψ or z), sorted by real part.

    A is block lower triangular (ψ̇ = r, ż = w − u₀ θ feed nothing back), so the block of the
    dynamics has every eigenvalue but the integrator's zero.
    """
    A = PLANES[plane][1](p).A[:-1, :-1]
    return np.array(sorted(np.linalg.eigvals(A), key=lambda z: (z.real, z.imag)))


def _fmt_eigs(eigs: np.ndarray) -> str:
    parts = []
    for z in eigs:
        if abs(z.imag) < 1e-12:
            parts.append(f"{z.real:+.4g}")
        elif z.imag > 0:
            parts.append(f"{z.real:+.4g} ± {z.imag:.4g}j")
    return ", ".join(parts) + " 1/s"


_UNSTABLE_NOTE = {
    "steering": " (many AUVs are; a controller designed for it stabilises it)",
    "heave": " (the Munk moment M_w against the restoring one, as on many slender hulls; the designs "
             "use this plane and stabilise it)",
    "dive": " (unusual: check z_G − z_B, W and M_q)",
}


def stability(p: VehicleParams) -> list[Finding]:
    """One finding per plane: stable (ok) or its unstable modes with their time constants (warn)."""
    out = []
    for plane in PLANES:
        label, eigs = plane_label(p, plane), open_loop_eigenvalues(p, plane)
        unstable = [z for z in eigs if z.real > MARGINAL]
        marginal = [z for z in eigs if abs(z.real) <= MARGINAL]
        taus = sorted({round(1.0 / z.real, 12) for z in unstable})
        data = {"plane": plane, "eigenvalues": eigs.tolist(), "unstable_time_constants": taus}
        if unstable:
            grows = ", ".join(f"{t:.3g} s" for t in taus)
            note = _UNSTABLE_NOTE["steering" if plane == "steering" else "heave" if "(w," in label else "dive"]
            out.append(Finding(WARN, "stability", f"{label}: open-loop unstable, eigenvalues {_fmt_eigs(eigs)}; "
                               f"an error grows by e in {grows}{note}", data))
        elif marginal:
            out.append(Finding(WARN, "stability", f"{label}: marginally stable, eigenvalues {_fmt_eigs(eigs)} "
                               "(no damping or no restoring: check the damping derivatives and z_G − z_B)", data))
        else:
            slowest = 1.0 / min(abs(z.real) for z in eigs)
            out.append(Finding(OK, "stability", f"{label}: stable, eigenvalues {_fmt_eigs(eigs)}; slowest time "
                               f"constant {slowest:.3g} s", data))
    return out


# --- fin authority --------------------------------------------------------------------------

_AXES = {"yaw_moment_sigma": ("yaw", "rudder"), "pitch_moment_sigma": ("pitch", "stern planes")}


def authority(p: VehicleParams, vehicle: str) -> list[Finding]:
    """Full-fin moments against the suite's disturbance moments, and the half-fin rates."""
    dist = disturbance_for(vehicle)
    out = []
    for key, derivative in MOMENT_AXES.items():
        axis, fin = _AXES[key]
        full, sigma = fin_authority(p, derivative), float(dist[key])
        if full <= 0.0:
            out.append(Finding(ERROR, "fin authority", f"{axis}: {derivative} = 0: the {fin} make no moment"))
            continue
        carried = moment_capacity(p, derivative)
        pitch = math.degrees(LINEAR_RANGE["theta"])
        hull = f", {carried:.4g} N·m with the restoring moment at {pitch:.0f}° pitch" if carried != full else ""
        out.append(Finding(OK, "fin authority", f"{axis}: full {fin} |{derivative}|·δmax = {full:.4g} N·m{hull}; "
                           f"the suite's {axis} moment σ = {sigma:.4g} N·m is {sigma / full:.0%} of the fins",
                           {"axis": axis, "full_moment": full, "capacity": carried, "sigma": sigma,
                            "ratio": sigma / full}))
    try:
        with np.errstate(divide="ignore", invalid="ignore"):
            cap = capacity(p)
    except (ValueError, ZeroDivisionError, np.linalg.LinAlgError) as exc:
        return out + [Finding(WARN, "fin authority", f"no turn or depth rate on half the fins: {one_line(exc)}")]
    out.append(Finding(OK, "fin authority", f"on half the fins: a steady turn of {math.degrees(cap.turn_rate):.3g}°/s "
                       f"and a depth rate of {cap.depth_rate:.3g} m/s (the limits shaped references keep to)",
                       {"turn_rate": cap.turn_rate, "depth_rate": cap.depth_rate}))
    return out


# --- identification -----------------------------------------------------------------------

GOOD_FIT = 80.0
"""[%] Held-out prediction fit below which an identified model is not one to design on."""
WELL_KNOWN = 0.5
"""Widest 95 % interval, relative to the value, of an identified coefficient not warned about."""


def identification(path: Path) -> list[Finding]:
    """How the coefficients were learnt (``auv identify``'s ``identification:`` section and the
    ``ci95`` of each value it wrote), or that they are as given."""
    doc = read_yaml(path)
    ident = doc.get("identification") if isinstance(doc, dict) else None
    if not isinstance(ident, dict):
        return [Finding(OK, "identification", "coefficients as given in params.yaml, not identified from bags "
                        "(`auv identify BAG... --vehicle DIR` learns them from manoeuvres; docs/identification.md)")]
    entries = {k: e for k, e in doc.get("parameters", {}).items() if isinstance(e, dict) and "ci95" in e}
    widths = {k: float(e["ci95"]) / abs(float(e["value"])) for k, e in entries.items() if float(e["value"])}
    worst = max(widths.values(), default=math.nan)
    out = [Finding(OK, "identification", f"identified from {', '.join(ident.get('fitted_on', []))}: "
                   f"{len(entries)} coefficients, each known to ±{100 * worst:.0f} % or better (95 %)",
                   {"widths": widths})]
    for key, width in widths.items():
        if width > WELL_KNOWN:
            e = entries[key]
            out.append(Finding(WARN, "identification", f"{key} = {e['value']} ± {e['ci95']} {e['unit']} (95 %), "
                               f"known to ±{100 * width:.0f} % only: fly a manoeuvre that excites it "
                               "(docs/identification.md) and identify again", {"key": key, "width": width}))
    horizon = ident.get("horizon_s")
    for plane, fits in (ident.get("held_out_fit_percent") or {}).items():
        for output, fit in fits.items():
            good = fit >= GOOD_FIT
            why = "" if good else (f", below {GOOD_FIT:g} %: the model does not predict this vehicle well enough "
                                   "to design on; fly a longer or richer manoeuvre (PRBS, zigzag) and identify again")
            out.append(Finding(OK if good else WARN, "identification",
                               f"{plane}: held-out {output} predicted {horizon:g} s ahead with fit {fit:.1f} % on "
                               f"{ident.get('held_out')}{why}", {"plane": plane, "output": output, "fit": fit}))
    return out


# --- designs --------------------------------------------------------------------------------

def designs(p: VehicleParams, vehicle: str) -> tuple[list[Finding], list[str]]:
    """The design files' provenance, what each kind can fly, and the commands for what is missing."""
    files = _gains_file(p) + _networks(p)
    if any(f.level == ERROR for f in files):
        return files, []
    cells = _cells(vehicle)
    return files + _made_for_other(p, files) + _kinds(cells), next_commands(p, cells)


def _provenance(path: Path) -> tuple[dict, str | None]:
    """A design file's document, or the one-line error reading it."""
    try:
        doc = read_yaml(path)
    except LOAD_ERRORS as exc:
        return {}, f"{path.name}: {one_line(exc)}"
    if not isinstance(doc, dict):
        return {}, f"{path.name}: not a mapping"
    return doc, None


def _made_for_other(p: VehicleParams, files: list[Finding]) -> list[Finding]:
    """One warning for the design files made for another vehicle (a copy's): they fit that one's parameters."""
    others = {f.data["file"]: str(f.data["made_for"]) for f in files
              if f.data.get("made_for") is not None and Path(str(f.data["made_for"])).name != p.folder.name}
    if not others:
        return []
    names = sorted(set(others.values()))
    return [Finding(WARN, "designs", f"{', '.join(others)} made for vehicle {', '.join(map(repr, names))}, not "
                    "this one: designs fit the parameters they were made on; re-make them once params.yaml differs",
                    {"made_for": names, "files": list(others)})]


def _gains_file(p: VehicleParams) -> list[Finding]:
    path = designs_dir(p.folder) / GAINS_FILE
    if not path.is_file():
        return [Finding(WARN, "designs", f"no designs/{GAINS_FILE} yet: no tuned PID, LQI or RNF design")]
    doc, err = _provenance(path)
    gains = doc.get("gains")
    if err is None and not (isinstance(gains, dict) and all(isinstance(g, dict) for g in gains.values())):
        err = f"{GAINS_FILE}: 'gains' must map each variant to its loops"
    if err:
        return [Finding(ERROR, "designs", err)]
    prov = doc.get("provenance") or {}
    if not prov:
        return [Finding(WARN, "designs", f"{GAINS_FILE}: no provenance (made by hand?)")]
    made_by = prov.get("command") or prov.get("made_by") or "?"
    earlier = f" (and {len(prov['earlier'])} earlier runs)" if isinstance(prov.get("earlier"), list) else ""
    return [Finding(OK, "designs", f"{GAINS_FILE}: made {prov.get('date', '?')} by `{made_by}`{earlier}",
                    {"file": GAINS_FILE, "date": prov.get("date"), "command": prov.get("command"),
                     "made_for": prov.get("vehicle")})] + _validations(prov.get("validation"))


def _validations(doc) -> list[Finding]:
    """Each searched design's check on the validation seeds (``auv tune``'s ``validation``): a design that
    still loses runs there is a warning."""
    if not isinstance(doc, dict):
        return [] if doc is None else [Finding(WARN, "designs", f"{GAINS_FILE}: 'validation' does not read")]
    out = []
    for variant, keys in doc.items():
        for key, c in (keys if isinstance(keys, dict) else {}).items():
            try:
                lost, runs, soft = int(c["lost"]), int(c["runs"]), int(c["softened"])
                seeds = (c["seeds"][0], c["seeds"][-1])
            except (KeyError, TypeError, ValueError, IndexError):
                out.append(Finding(WARN, "designs", f"{GAINS_FILE}: validation of {variant}.{key} does not read"))
                continue
            after = f" after {soft} softening{'s' * (soft != 1)} (before: {c.get('lost_before', '?')})" if soft else ""
            text = f"{variant}.{key}: lost {lost} of {runs} runs on validation seeds {seeds[0]}–{seeds[1]}{after}"
            out.append(Finding(WARN if lost else OK, "designs", text,
                               {"variant": variant, "key": key, "lost": lost, "runs": runs, "softened": soft}))
    return out


def _networks(p: VehicleParams) -> list[Finding]:
    out = []
    for npz in sorted(designs_dir(p.folder).glob("rnf_*.npz")):
        sidecar = npz.with_suffix(".yaml")
        if not sidecar.is_file():
            out.append(Finding(WARN, "designs", f"{npz.name}: no provenance ({sidecar.name} is missing)"))
            continue
        prov, err = _provenance(sidecar)
        if err:
            out.append(Finding(WARN, "designs", f"{npz.name}: its provenance does not read: {err}"))
            continue
        rmse = (prov.get("excitation") or {}).get("excitation_rmse")
        rmse_text = f"{rmse:.4g}" if isinstance(rmse, float | int) else "?"
        out.append(Finding(OK, "designs", f"{npz.name}: made {prov.get('date', '?')}, seed {prov.get('seed', '?')}, "
                           f"excitation rmse {rmse_text} (`{prov.get('command', '?')}`)",
                           {"file": npz.name, "date": prov.get("date"), "seed": prov.get("seed"),
                            "excitation_rmse": rmse, "made_for": prov.get("vehicle")}))
    return out


def _cells(vehicle: str) -> dict[tuple[str, str], tuple[str, str] | None]:
    """``{(kind, channel): None if it builds, else (level, why)}``; why names the command."""
    cells: dict[tuple[str, str], tuple[str, str] | None] = {}
    for kind in KINDS:
        for ch in CHANNELS:
            try:
                why = missing_designs([kind], [ch], vehicle).get((kind, ch))
            except Exception as exc:  # a design file that is there but broken: report it, do not crash
                cells[(kind, ch)] = (ERROR, f"{kind} {ch}: cannot be built: {one_line(exc)}")
                continue
            cells[(kind, ch)] = None if why is None else (WARN, f"{kind} {ch}: {why.removeprefix('controller: ')}")
    return cells


def _kinds(cells: dict) -> list[Finding]:
    """Per kind: the channels it flies (ok), then each channel it cannot, with the command."""
    out = []
    for kind in KINDS:
        ready = [ch for ch in CHANNELS if cells[(kind, ch)] is None]
        if ready:
            out.append(Finding(OK, "designs", f"{kind}: flies {', '.join(ready)}", {"kind": kind, "channels": ready}))
        for ch in CHANNELS:
            if cells[(kind, ch)] is not None:
                level, why = cells[(kind, ch)]
                out.append(Finding(level, "designs", why, {"kind": kind, "channel": ch, "missing": True}))
    return out


def next_commands(p: VehicleParams, cells: dict) -> list[str]:
    """The commands that make the missing designs the kinds declare, in the order they depend on
    each other (each design's ``step``: the RNF's PD by loop shaping, its networks trained in
    the PD's loop, the PIDs and LQI weights in one ``auv tune``, last the RNF's outer depth loop
    tuned around the trained pitch loop). A design that says how to tell it is there (``present``)
    is missing where the vehicle lacks it, any other on the channels its kind does not build on
    (``cells``)."""
    v = vehicle_arg(p)
    steps: dict[int, list[str]] = {}
    joined: dict[int, dict[tuple[str, ...], list[str]]] = {}
    seen = set()
    for name in KINDS:
        for d in kinds.installed()[name].designs:
            if d.name in seen:
                continue
            seen.add(d.name)
            lacking = tuple(loop for loop in d.loops
                            if (not d.present(p, loop) if d.present is not None else cells.get((name, loop))))
            if not lacking:
                continue
            if d.joins:
                joined.setdefault(d.step, {}).setdefault(lacking, []).append(d.name)
                steps.setdefault(d.step, [])
            else:
                steps[d.step] = steps.get(d.step, []) + [d.command.format(vehicle=v, variants=d.name,
                                                                           channels=",".join(lacking))]
    templates = {d.step: d.command for name in KINDS for d in kinds.installed()[name].designs if d.joins}
    out = []
    for step in sorted(steps):
        out += steps[step]
        out += [templates[step].format(vehicle=v, variants=",".join(names), channels=",".join(chs))
                for chs, names in joined.get(step, {}).items()]
    return out
