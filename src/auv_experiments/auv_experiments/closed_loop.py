"""The offline closed loop: the node graph's lockstep loop in one process.

It is composed of the very cores the nodes run, called directly instead of over DDS:
the plant node's :class:`~auv_plant_sim.plant_loop.LockstepPlant` (measure step k, wait
for the command stamped t_k, integrate ``substeps`` plant steps, log), the controller
node's :class:`~auv_rnf_controller.control_loop.ControlLoop` (assemble the measurement
parts, pair them with the reference window, step the controller, guard its output) and
the reference node's signal sampling. So offline and lockstep agree by construction: the
same objects see the same floats in the same order.
"""

from __future__ import annotations

import math
from collections.abc import Callable

from auv_graph.contract import step_ns
from auv_graph.run_record import RunResult, VehicleResult
from auv_graph.scenario import Scenario
from auv_plant_sim.plant_loop import LockstepPlant, make_vehicle
from auv_reference.schedule import make_reference, reference_window
from auv_rnf_controller.base import Controller
from auv_rnf_controller.control_loop import Answer, make_loop, make_scenario_controller

StepWatch = Callable[[int, Answer, list[str]], None]
"""Called after each control step with its index, the controller's answer (fins and
controller/status) and the events the loop logged in it (what the node would log)."""


def build(scn: Scenario) -> tuple:
    """The vehicle, reference signal(s) and controller(s) of a scenario (validates all of them).

    Vehicle mode: a signal per channel and the vehicle's loop in place of one controller.
    """
    if scn.vehicle_mode:
        signals = {ch: make_reference(scn.sub(ch)) for ch in scn.channels}
        return make_vehicle(scn), signals, make_loop(scn, strict=True, timeout=math.inf)
    return make_vehicle(scn), make_reference(scn), make_scenario_controller(scn)


def run(scn: Scenario, controller: Controller | None = None, fin_feedback: bool = True,
        watch: StepWatch | None = None) -> RunResult | VehicleResult:
    """Run one scenario offline and measure it (vehicle mode: every channel at once).
    ``fin_feedback`` False: the controller estimates the fins from its commands, as for a
    driver without ``state/fins``. ``watch``: sees every step's answer (the whole status, which
    the run's series keep only in part) and the loop's log lines."""
    vehicle, signal, ctrl = build(scn)
    if scn.vehicle_mode:
        if controller is not None:
            raise ValueError("a vehicle-mode scenario builds its own controllers, one per channel")
        loop = ctrl if fin_feedback else make_loop(scn, strict=True, timeout=math.inf, fin_feedback=False)
        signals = signal
    else:
        loop = make_loop(scn, strict=True, timeout=math.inf, controller=controller or ctrl, fin_feedback=fin_feedback)
        signals = {scn.channel: signal}
    plant = LockstepPlant(scn, vehicle, step_ns(scn.control_dt), command_timeout=math.inf)
    plant.with_rates = "rates" in loop.parts
    n = scn.preview_steps
    refs = {ch: reference_window(sig, 0, scn.steps + n, scn.control_dt).tolist() for ch, sig in signals.items()}
    for ch, values in refs.items():
        for i, r in enumerate(values):
            plant.log.add_reference(ch, i, r)
        for i in range(n):
            loop.add_reference(i, values[i], ch)
    parts = loop.parts
    while not plant.done:
        k = plant.k
        for ch, values in refs.items():
            loop.add_reference(k + n, values[k + n], ch)
        sample = plant.next_sample(0.0)
        answers = []
        for part in parts:
            answers += loop.add_part(sample.stamp_ns, part, sample.part(part), 0.0)
        answer = answers[-1]
        if watch is not None:
            watch(k, answer, loop.take_events())
        plant.log.add_status(k, answer.status)
        plant.command(answer.stamp_ns, answer.fins)
    return plant.log.result(vehicle)
