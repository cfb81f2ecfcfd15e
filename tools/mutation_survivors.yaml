# Why each surviving mutant of `make mutation` survives, keyed by the mutant's name as
# `mutmut results` prints it (module.function__mutmut_N). tools/mutation.py puts each one
# beside its name in docs/testing.md's generated survivor list; a survivor missing here is
# shown there as **unexplained**. Names follow the source: when a module changes, its
# mutants are renumbered, and the explanations must be read again against `mutmut show NAME`.
auv_rnf_controller.governor.xǁGovernorǁ__init____mutmut_12: 'Equivalent but for overflow: isfinite(rate
  + accel − dt) for (rate + accel + dt). The three are already > 0, so one infinite limit makes either
  expression ±inf or NaN (rejected either way); they differ only when finite limits near 1e308 overflow
  the sum, which no real limit does.'
auv_rnf_controller.governor.xǁGovernorǁ__init____mutmut_13: 'Equivalent but for overflow: isfinite(rate
  − accel + dt); as mutmut_12.'
auv_rnf_controller.governor.xǁGovernorǁ__init____mutmut_16: 'Equivalent: the constructor''s initial value
  is never read. window() refuses to run before start() (started is False), and start() sets x, v, last
  and started before any use. (x = None)'
auv_rnf_controller.governor.xǁGovernorǁ__init____mutmut_17: 'Equivalent: the constructor''s initial value
  is never read. window() refuses to run before start() (started is False), and start() sets x, v, last
  and started before any use. (v = None)'
auv_rnf_controller.governor.xǁGovernorǁ__init____mutmut_18: 'Equivalent: the constructor''s initial value
  is never read. window() refuses to run before start() (started is False), and start() sets x, v, last
  and started before any use. (v = 1.0)'
auv_rnf_controller.governor.xǁGovernorǁ__init____mutmut_19: 'Equivalent: the constructor''s initial value
  is never read. window() refuses to run before start() (started is False), and start() sets x, v, last
  and started before any use. (last = None)'
auv_rnf_controller.governor.xǁGovernorǁ__init____mutmut_20: 'Equivalent: the constructor''s initial value
  is never read. window() refuses to run before start() (started is False), and start() sets x, v, last
  and started before any use. (last = +1)'
auv_rnf_controller.governor.xǁGovernorǁ__init____mutmut_21: 'Equivalent: the constructor''s initial value
  is never read. window() refuses to run before start() (started is False), and start() sets x, v, last
  and started before any use. (last = −2)'
auv_rnf_controller.governor.xǁGovernorǁ__init____mutmut_22: 'Equivalent: started = None for False; both
  are falsy, so window() before start() raises the same.'
auv_rnf_controller.governor.xǁGovernorǁwindow__mutmut_24: 'Equivalent: the index''s upper clamp len(commanded)
  + 1 for len(commanded) − 1. In the loop j < k + len(commanded), so j − k ≤ len(commanded) − 1 and the
  clamp never binds; it only documents the bound.'
auv_rnf_controller.control_loop.xǁMeasurementAssemblerǁadd__mutmut_12: 'Equivalent: the older sets dropped
  with s <= stamp_ns for s < stamp_ns. The completed stamp''s own entry was deleted just before, so no pending
  key equals stamp_ns.'
auv_rnf_controller.control_loop.x_gated_values__mutmut_5: 'Equivalent: zip(strict=None) for strict=False;
  both are falsy, so zip stops at the shorter input the same way.'
auv_rnf_controller.control_loop.x_gated_values__mutmut_8: 'Equivalent: zip without strict= is strict=False.'
auv_rnf_controller.control_loop.x_to_true_state__mutmut_3: 'Equivalent for every caller: np.asarray(values,
  dtype=None) for dtype=float. sim/true_state is a float64 array (the node''s message, the offline loop''s
  numpy state), so the array is float64 either way.'
auv_rnf_controller.control_loop.x_to_true_state__mutmut_5: 'Equivalent for every caller: np.asarray without
  dtype; as mutmut_3.'
auv_rnf_controller.control_loop.x_to_true_state__mutmut_17: 'Equivalent: the fins slice x[6:9] for x[6:8].
  The true state has 8 values (the contract''s [v, r, ψ, q, θ, z, δr, δs]), so both end at the last.'
auv_rnf_controller.control_loop.xǁControlLoopǁ__init____mutmut_4: 'Equivalent: the datum''s initial value
  (None for 0.0) is never read. Only a loop with a governor or start_datum reads it, and both set it at the
  first step before any use (_above_surface reads it only once datum_set).'
auv_rnf_controller.control_loop.xǁControlLoopǁ__init____mutmut_5: 'Equivalent: the datum''s initial value
  (1.0 for 0.0) is never read; as mutmut_4.'
auv_rnf_controller.control_loop.xǁControlLoopǁ__init____mutmut_11: 'Equivalent: datum_set = None for False;
  both are falsy where it is read (_around_start, _above_surface).'
auv_rnf_controller.control_loop.xǁControlLoopǁ__init____mutmut_33: 'Equivalent: last_valid = +inf for −inf
  before the first valid set. peer_lost needs it finite (neither is), poll compares it only in state
  running, and _valid_measurement reads it only after a timeout; both come after a valid set has set it.'
auv_rnf_controller.control_loop.xǁControlLoopǁ__init____mutmut_78: 'Equivalent: setting = None for ""; both
  are falsy, and status() writes the key only when it is truthy.'
auv_rnf_controller.control_loop.xǁControlLoopǁ_reference_problem__mutmut_24: 'Equivalent: the lockstep clock
  from max(done, 1) for max(done, 0). grid_index(1 ns) = (1 + dt_ns // 2) // dt_ns = 0 = grid_index(0) for
  any control period above 2 ns.'
auv_rnf_controller.control_loop.xǁControlLoopǁadd_part__mutmut_27: 'Equivalent: newest None instead of 0
  when the newest answered set is stamped 0 (done > 0 for done >= 0). stamp_problem reads newest_ns or 0,
  so None and 0 are the same start.'
auv_rnf_controller.control_loop.xǁControlLoopǁadd_part__mutmut_28: 'Equivalent: done >= 1 for done >= 0; as
  mutmut_27 (they differ only at done = 0).'
auv_rnf_controller.control_loop.xǁControlLoopǁ_check_rate__mutmut_13: 'Equivalent in floating point:
  >= RATE_TOLERANCE for >. |interval / dt − 1| is a multiple of 2^−53 near 1 and can never equal the double
  0.1 (a multiple of 2^−56 only), so the boundary is never hit.'
auv_rnf_controller.control_loop.xǁControlLoopǁ_check_rate__mutmut_14: 'Equivalent: the warning''s key (None
  for "rate") only keeps it from being said twice; nothing reads the key, and no other warning uses None.'
auv_rnf_controller.control_loop.xǁControlLoopǁ_check_rate__mutmut_18: 'Equivalent: the warning''s key
  ("XXrateXX"); as mutmut_14.'
auv_rnf_controller.control_loop.xǁControlLoopǁ_check_rate__mutmut_19: 'Equivalent: the warning''s key
  ("RATE"); as mutmut_14.'
auv_rnf_controller.control_loop.xǁControlLoopǁ_step__mutmut_52: 'Equivalent: the status ref always adds the
  datum. Without a governor or start_datum the datum stays 0.0, and x + 0.0 = x.'
auv_rnf_controller.control_loop.xǁControlLoopǁ_start_window__mutmut_13: 'Equivalent: window_hold called even
  with no sample left. It returns None on an empty buffer (discard resets latest to None), and None or the
  zeros is the zeros, as before.'
auv_rnf_controller.control_loop.xǁVehicleLoopǁ_status__mutmut_7: 'Equivalent: the default of a missing "mode"
  (None for WAITING) is never used; every channel status (ControlLoop.status) holds mode.'
auv_rnf_controller.control_loop.xǁVehicleLoopǁ_status__mutmut_9: 'Equivalent: get("mode") without a default;
  as mutmut_7.'
auv_rnf_controller.control_loop.xǁVehicleLoopǁ_status__mutmut_18: 'Equivalent: the default of a missing
  "state" (None) is never used; every channel status holds state.'
auv_rnf_controller.control_loop.xǁVehicleLoopǁ_status__mutmut_20: 'Equivalent: get("state") without a
  default; as mutmut_18.'
auv_rnf_controller.control_loop.xǁVehicleLoopǁ_status__mutmut_23: 'Equivalent: the default "XXwaitingXX" of
  a missing state is never used; as mutmut_18.'
auv_rnf_controller.control_loop.xǁVehicleLoopǁ_status__mutmut_24: 'Equivalent: the default "WAITING" of a
  missing state is never used; as mutmut_18.'
auv_rnf_controller.control_loop.xǁVehicleLoopǁadd_part__mutmut_3: 'Equivalent (argued, no test can tell): out
  = for out += over the channels that read the part. A joined answer comes from the channel that answers a
  stamp last. An earlier channel''s answer to this part could complete a join only if a later channel had
  answered the stamp before, which took this same part at this stamp, and the earlier channel got it then
  too: its set was incomplete, and it still is (a resend adds no other part). A later channel that answers
  now is the last, so the join is in its own combine, which the mutant keeps.'
