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
