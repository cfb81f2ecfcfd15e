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

from auv_graph.contract import measurement_parts, step_ns
from auv_graph.run_record import RunResult
from auv_graph.scenario import Scenario
from auv_plant_sim.plant_loop import LockstepPlant, make_vehicle
from auv_reference.schedule import make_reference, reference_window
from auv_rnf_controller.base import Controller
from auv_rnf_controller.control_loop import ControlLoop, make_scenario_controller


def build(scn: Scenario) -> tuple:
    """The vehicle, reference signal and controller of a scenario (validates all three)."""
    signal = make_reference(scn)
    return make_vehicle(scn), signal, make_scenario_controller(scn)


def run(scn: Scenario, controller: Controller | None = None) -> RunResult:
    """Run one scenario offline and measure it."""
    vehicle, signal, ctrl = build(scn)
    ctrl = controller or ctrl
    ctrl.reset()
    dt_ns = step_ns(scn.control_dt)
    kind = str(scn.controller.get("kind", ""))
    plant = LockstepPlant(scn, vehicle, dt_ns, command_timeout=math.inf)
    loop = ControlLoop(ctrl, scn.channel, scn.control_dt, dt_ns, scn.preview_steps, strict=True, kind=kind,
                       timeout=math.inf)
    refs = reference_window(signal, 0, scn.steps + scn.preview_steps, scn.control_dt).tolist()
    for i, r in enumerate(refs):
        plant.log.refs.add(i, r)
    for i in range(scn.preview_steps):
        loop.add_reference(i, refs[i])
    parts = measurement_parts(scn.channel, kind)
    while not plant.done:
        k = plant.k
        loop.add_reference(k + scn.preview_steps, refs[k + scn.preview_steps])
        sample = plant.next_sample(0.0)
        answers = []
        for part in parts:
            answers += loop.add_part(sample.stamp_ns, part, sample.part(part), 0.0)
        answer = answers[-1]
        plant.log.add_status(k, answer.status)
        plant.command(answer.stamp_ns, answer.fins)
    return plant.log.result(vehicle)
