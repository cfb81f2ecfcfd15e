"""What ``auv identify`` writes: the vehicle's params.yaml with the identified values, and its report."""

from __future__ import annotations

import copy
import math

import numpy as np

from auv_vehicles.identification.run import Identification
from auv_vehicles.identification.structure import UNITS


def _source(what: str, ident: Identification, ci: str, prior: str) -> str:
    return (f"identified from {', '.join(ident.fitted_on)} ({what}; 95 % CI ±{ci}; "
            f"held-out {ident.held_out_on}; prior {prior})")


def params_document(doc: dict, ident: Identification) -> dict:
    """The vehicle's params.yaml document with each identified value, its unit and its source
    (the bags, the fit and its interval); everything else as it was, sources included."""
    out = copy.deepcopy(doc)
    for fit in ident.planes.values():
        for key in fit.plane.free:
            ci, prior = f"{fit.ci95(key):.4g}", f"{fit.prior[key]:.6g}"
            out["parameters"][key] = {
                "value": float(f"{fit.values[key]:.6g}"), "unit": UNITS[key], "ci95": float(ci),
                "source": _source(f"prediction-error fit of the {fit.plane.name} plane", ident, ci, prior)}
    if ident.servo is not None:
        old = doc.get("fins", {}).get("time_constant", {})
        out.setdefault("fins", {})["time_constant"] = {
            "value": float(f"{ident.servo.tau:.4g}"), "unit": "s",
            "source": _source("least-squares fit of the measured fins against the commanded", ident,
                              f"{ident.servo.ci95:.2g}", f"{old.get('value')} {old.get('unit', '')}".strip())}
    out["identification"] = {
        "fitted_on": list(ident.fitted_on), "held_out": ident.held_out_on,
        "held_out_fit_percent": {p: {k: round(v, 2) for k, v in h.fit.items()} for p, h in ident.held_out.items()},
        "horizon_s": next((h.horizon for h in ident.held_out.values()), None),
    }
    if ident.disturbance_from:
        out["identification"]["disturbance_from"] = list(ident.disturbance_from)
    return out


def _poles(p: np.ndarray) -> str:
    return ", ".join(f"{z.real:+.3f}" + (f"{z.imag:+.3f}j" if abs(z.imag) > 1e-9 else "") for z in p)


def report_lines(ident: Identification) -> list[str]:
    """The text ``auv identify`` prints."""
    lines = [f"fitted on {', '.join(ident.fitted_on)}; held out: {ident.held_out_on}"]
    if ident.disturbance_from:
        lines.append(f"noise model refitted on {', '.join(ident.disturbance_from)} (coefficients held)")
    if ident.servo is None:
        lines.append(f"fin servo: no measured fins; time constant held at {ident.prior.fins.time_constant:g} s")
    else:
        s = ident.servo
        lines.append(f"fin servo: time constant {s.tau:.4f} ± {s.ci95:.4f} s (95 %; prior "
                     f"{ident.prior.fins.time_constant:g} s; fin residual {math.degrees(s.residual_std):.3f}°)")
    for name, fit in ident.planes.items():
        lines.append(f"{name}: held at the vehicle's values: {', '.join(fit.plane.held)}")
        lines.append(f"  {'coefficient':<12}{'identified':>12}{'± 95 %':>11}{'prior':>11}  unit")
        for key in fit.plane.free:
            lines.append(f"  {key:<12}{fit.values[key]:>12.5g}{fit.ci95(key):>11.3g}{fit.prior[key]:>11.5g}  "
                         f"{UNITS[key]}")
        h = ident.held_out[name]
        for out in fit.plane.outputs:
            lines.append(f"  held-out {out}: fit {h.fit[out]:.1f} % at {h.horizon:g} s ahead "
                         f"(persistence {h.persistence[out]:.1f} %)")
        cc = ident.cross_checks[name]
        lines.append(f"  N4SID cross-check, {cc.method}: {_poles(cc.n4sid_poles)} 1/s; grey-box plant poles "
                     f"{_poles(cc.grey_poles)} 1/s")
        rows = ", ".join(f"{f:g} Hz {g:.2f}/{ph:+.0f}°" for f, g, ph in zip(cc.frequencies, cc.gain_ratio,
                                                                           cc.phase_difference, strict=False))
        lines.append(f"  fin → {fit.plane.outputs[0]}, N4SID against grey-box (gain ratio/phase): {rows}")
    return lines
