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
auv_bag.writer.xǁMcapFileǁ__init____mutmut_13: 'Equivalent: the chunk size''s floor 2 for 1. A chunk is flushed
  once its bytes reach the size, and one Message record alone is at least 31 bytes (opcode, length, channel id,
  sequence, two times), so any floor up to 31 flushes after every message alike.'
auv_bag.writer.xǁMcapFileǁ__init____mutmut_27: 'Not observable but through the formula itself: a margin of the writer''s
  size estimate made larger (the summary''s base 513 bytes for 512). The estimate only has to stay an upper bound
  (checked by test_the_summary_estimate_is_never_short and test_the_reserve_holds_what_closing_writes), and a larger
  bound is still one; only a test restating the constants could tell.'
auv_bag.writer.xǁMcapFileǁ__init____mutmut_38: 'Equivalent: _closed = None for False; both are falsy, so the first
  _close_fd closes the descriptor and sets True either way.'
auv_bag.writer.xǁMcapFileǁadd_channel__mutmut_20: 'Not observable but through the formula itself: a margin of the
  writer''s size estimate made larger (26 bytes a channel for 25). The estimate only has to stay an upper bound
  (checked by test_the_summary_estimate_is_never_short and test_the_reserve_holds_what_closing_writes), and a larger
  bound is still one; only a test restating the constants could tell.'
auv_bag.writer.xǁMcapFileǁflush__mutmut_62: 'Not observable but through the formula itself: a margin of the writer''s
  size estimate made larger (91 bytes a chunk index for 90). The estimate only has to stay an upper bound (checked
  by test_the_summary_estimate_is_never_short and test_the_reserve_holds_what_closing_writes), and a larger bound
  is still one; only a test restating the constants could tell.'
auv_bag.writer.xǁMcapFileǁflush__mutmut_64: 'Not observable but through the formula itself: a margin of the writer''s
  size estimate made larger (11 bytes a channel of a chunk index for 10). The estimate only has to stay an upper
  bound (checked by test_the_summary_estimate_is_never_short and test_the_reserve_holds_what_closing_writes), and
  a larger bound is still one; only a test restating the constants could tell.'
auv_bag.writer.xǁBagWriterǁ_update_room__mutmut_3: 'Not observable but through the formula itself: a margin of the
  writer''s size estimate made larger (the metadata record''s room + 513 for + 512, which the size split adds to
  the file''s estimate too: a file splits one byte of estimate sooner). The estimate only has to stay an upper bound
  (checked by test_the_summary_estimate_is_never_short and test_the_reserve_holds_what_closing_writes), and a larger
  bound is still one; only a test restating the constants could tell.'
auv_bag.writer.xǁBagWriterǁ_space_needed__mutmut_4: 'Not observable but through the formula itself: a margin of
  the writer''s size estimate made larger (3 × the metadata room for 2 ×). The estimate only has to stay an upper
  bound (checked by test_the_summary_estimate_is_never_short and test_the_reserve_holds_what_closing_writes), and
  a larger bound is still one; only a test restating the constants could tell.'
auv_bag.writer.xǁBagWriterǁ_space_needed__mutmut_6: 'Not observable but through the formula itself: a margin of
  the writer''s size estimate made larger (17 KiB for 16 KiB). The estimate only has to stay an upper bound (checked
  by test_the_summary_estimate_is_never_short and test_the_reserve_holds_what_closing_writes), and a larger bound
  is still one; only a test restating the constants could tell.'
auv_bag.writer.xǁBagWriterǁ_space_needed__mutmut_7: 'Not observable but through the formula itself: a margin of
  the writer''s size estimate made larger (16 × 1025 bytes for 16 KiB). The estimate only has to stay an upper bound
  (checked by test_the_summary_estimate_is_never_short and test_the_reserve_holds_what_closing_writes), and a larger
  bound is still one; only a test restating the constants could tell.'
auv_bag.writer.xǁMcapFileǁwrite__mutmut_34: 'Equivalent: log_time <= chunk start for <; on equality it assigns the
  value the chunk start already holds.'
auv_bag.writer.xǁMcapFileǁwrite__mutmut_36: 'Equivalent: log_time >= chunk end for >; on equality it assigns the
  value the chunk end already holds.'
auv_bag.writer.x_minimal_tail__mutmut_19: 'Equivalent: the footer''s CRC 0 packed as ''<i'' for ''<I''; zero is
  the same four bytes signed or unsigned.'
auv_bag.writer.xǁBagWriterǁ__init____mutmut_37: 'Equivalent: the constructor''s initial value is never read. The
  constructor ends with _open_file(), which sets _file_first (to -1) before anything reads it. (None for -1)'
auv_bag.writer.xǁBagWriterǁ__init____mutmut_38: 'Equivalent: the constructor''s initial value is never read. The
  constructor ends with _open_file(), which sets _file_first (to -1) before anything reads it. (+1 for -1)'
auv_bag.writer.xǁBagWriterǁ__init____mutmut_39: 'Equivalent: the constructor''s initial value is never read. The
  constructor ends with _open_file(), which sets _file_first (to -1) before anything reads it. (-2 for -1)'
auv_bag.writer.xǁBagWriterǁ__init____mutmut_40: 'Equivalent: the constructor''s initial value is never read. The
  constructor ends with _open_file(), which sets _metadata_room (in _update_room) before anything reads it. (None
  for 0)'
auv_bag.writer.xǁBagWriterǁ__init____mutmut_41: 'Equivalent: the constructor''s initial value is never read. The
  constructor ends with _open_file(), which sets _metadata_room (in _update_room) before anything reads it. (1 for
  0)'
auv_bag.writer.xǁBagWriterǁ__init____mutmut_43: 'Equivalent: closed = None for False; both are falsy wherever closed
  is read (`not self.closed`, `or self.closed`).'
auv_bag.writer.xǁBagWriterǁ__init____mutmut_48: 'Equivalent: _file = "" for None before the constructor''s last
  line assigns _open_file()''s result; _open_file reads self._file only after setting it, and if McapFile raises,
  the constructor raises and no writer exists to read the old value.'
auv_bag.writer.xǁBagWriterǁ_open_file__mutmut_38: 'Equivalent: _file_first = -2 for -1; write() only asks whether
  it is below 0, and both are.'
auv_bag.writer.xǁBagWriterǁwrite__mutmut_20: 'Equivalent: >= for > before growing the reserve; SpaceReserve.ensure
  returns at once when the size asked is the size it holds.'
auv_bag.writer.xǁSpaceReserveǁensure__mutmut_1: 'Equivalent in use: < for <= in the early return. Asked for exactly
  the size it holds, ensure rounds to the same 64 KiB target, and posix_fallocate over an allocated range changes
  nothing (the fallback pwrite writes zero bytes). Only ensure(0) on a fresh reserve would differ (an empty file),
  and the writer always asks for more than 16 KiB.'
auv_plant_sim.plant_loop.xǁRowSpoolǁread__mutmut_5: 'Equivalent: numpy''s fromfile reads float64 when no dtype is
  given, the dtype the spool writes. (dtype=None)'
auv_plant_sim.plant_loop.xǁRowSpoolǁread__mutmut_8: 'Equivalent: numpy''s fromfile reads float64 when no dtype is
  given, the dtype the spool writes. (no dtype)'
auv_plant_sim.plant_loop.xǁRowSpoolǁread__mutmut_18: 'Equivalent: numpy''s frombuffer reads float64 when no dtype
  is given, the dtype the spool writes. (dtype=None)'
auv_plant_sim.plant_loop.xǁRowSpoolǁread__mutmut_20: 'Equivalent: numpy''s frombuffer reads float64 when no dtype
  is given, the dtype the spool writes. (no dtype)'
auv_plant_sim.plant_loop.xǁRowSpoolǁread__mutmut_28: 'Equivalent: reshape(-2, n) for reshape(-1, n); numpy (2.4)
  takes any negative size as the one to infer, so the table has the same shape.'
auv_plant_sim.plant_loop.xǁRunLogǁadd_status__mutmut_14: 'Equivalent: zip''s strict flag None for True; the two
  sequences always have the same length (STATUS_KEYS and NO_STATUS, 5 each), so strict=True never raises and the
  pairs are the same.'
auv_plant_sim.plant_loop.xǁRunLogǁadd_status__mutmut_17: 'Equivalent: zip''s strict flag left out; the two sequences
  always have the same length (STATUS_KEYS and NO_STATUS, 5 each), so strict=True never raises and the pairs are
  the same.'
auv_plant_sim.plant_loop.xǁRunLogǁadd_status__mutmut_18: 'Equivalent: zip''s strict flag False for True; the two
  sequences always have the same length (STATUS_KEYS and NO_STATUS, 5 each), so strict=True never raises and the
  pairs are the same.'
auv_plant_sim.plant_loop.xǁRunLogǁ_write__mutmut_22: 'Equivalent: zip''s strict flag None for True; the two sequences
  always have the same length (COUNTED_STATUS and a status tuple''s last 3 values), so strict=True never raises
  and the pairs are the same.'
auv_plant_sim.plant_loop.xǁRunLogǁ_write__mutmut_25: 'Equivalent: zip''s strict flag left out; the two sequences
  always have the same length (COUNTED_STATUS and a status tuple''s last 3 values), so strict=True never raises
  and the pairs are the same.'
auv_plant_sim.plant_loop.xǁRunLogǁ_write__mutmut_26: 'Equivalent: zip''s strict flag False for True; the two sequences
  always have the same length (COUNTED_STATUS and a status tuple''s last 3 values), so strict=True never raises
  and the pairs are the same.'
auv_plant_sim.plant_loop.xǁPlantLoopǁcommand_problem__mutmut_17: 'Equivalent: stamp_problem''s dt_ns None; stamp_problem
  reads dt_ns only for a lockstep stamp (clock_ns None), and this call is made only with a clock (clock_ns not None).'
auv_plant_sim.plant_loop.xǁPlantLoopǁcommand_problem__mutmut_30: 'Equivalent: the rejection''s kind is its first
  word; split(None, 1) gives the same first word for every text command_problem and stamp_problem write (no leading
  space, one space between words).'
auv_plant_sim.plant_loop.xǁPlantLoopǁcommand_problem__mutmut_33: 'Equivalent: the rejection''s kind is its first
  word; split(" ") without a limit gives the same first word for every text command_problem and stamp_problem write
  (no leading space, one space between words).'
auv_plant_sim.plant_loop.xǁPlantLoopǁcommand_problem__mutmut_36: 'Equivalent: the rejection''s kind is its first
  word; split(" ", 2) gives the same first word for every text command_problem and stamp_problem write (no leading
  space, one space between words).'
auv_plant_sim.plant_loop.xǁPlantLoopǁsummary__mutmut_3: 'Equivalent: the wall time''s isfinite test made always
  true; wall[0] is either finite or NaN (never infinite), and now − NaN is NaN, the value the else branch gives.'
auv_plant_sim.plant_loop.xǁRealtimePlantǁ__init____mutmut_19: 'Equivalent: cmd_time''s initial value (None for −inf)
  is never read: tick() sets cmd_time at the first tick, and in_force is called only from later ticks.'
auv_plant_sim.plant_loop.xǁRealtimePlantǁ__init____mutmut_20: 'Equivalent: cmd_time''s initial value (+inf for −inf)
  is never read: tick() sets cmd_time at the first tick, and in_force is called only from later ticks.'
auv_plant_sim.plant_loop.xǁRealtimePlantǁ__init____mutmut_21: 'Equivalent: neutral = None for False; both are falsy
  where neutral is read (`if self.neutral`, `if not self.neutral`).'
auv_plant_sim.plant_loop.xǁRealtimePlantǁcommand__mutmut_3: 'Equivalent: neutral = None for False when commands
  come back; both are falsy where neutral is read (`if self.neutral`, `if not self.neutral`).'
auv_plant_sim.plant_loop.xǁRunLogǁ_write__mutmut_32: 'Equivalent in output: the buffers pruned after every row but
  each LAG_STEPS-th instead of at each LAG_STEPS-th. Pruning drops only what rows already written no longer need
  (status of grids <= the row''s, reference samples before it but the newest, which a held window still reads),
  so every row is the same (test_run_spool.py compares a whole run with the offline one); only the pruning''s cost
  changes.'
auv_plant_sim.plant_loop.xǁPlantLoopǁ__init____mutmut_13: 'Equivalent: done = None for False; both are falsy wherever
  done is read (`if plant.done`, `while not plant.done`).'
auv_plant_sim.plant_loop.xǁPlantLoopǁ__init____mutmut_35: 'Equivalent: rejection_said = None for ""; it is only
  compared with a rejection''s first word, which is never None nor "", so the first rejection is said either way.'
auv_plant_sim.plant_loop.xǁPlantLoopǁ__init____mutmut_36: 'Equivalent: rejection_said = "XXXX" for ""; it is only
  compared with a rejection''s first word (rudder, stern, frame_id, stamp), never "XXXX", so the first rejection
  is said either way.'
auv_plant_sim.plant_loop.xǁPlantLoopǁ__init____mutmut_37: 'Equivalent: spool_said = None for False; both are falsy
  wherever spool_said is read (`not self.spool_said`).'
auv_plant_sim.plant_loop.xǁPlantLoopǁmeasure__mutmut_23: 'Equivalent: stamps are remembered while late_commands
  <= LATE_SAID instead of <. The step names are read only for the first LATE_SAID late commands; once there are
  LATE_SAID, all of them have been said, so the extra stamps (at most RECENT_STAMPS) are never read.'
auv_plant_sim.plant_loop.xǁLockstepPlantǁ__init____mutmut_5: 'Equivalent: hold_reference = None for False; both
  are falsy wherever hold_reference is read (RunLog''s `if not self.hold`).'
auv_plant_sim.plant_loop.xǁLockstepPlantǁ__init____mutmut_16: 'Equivalent: LockstepPlant''s initial deadline (None
  for inf) is never read: check_timeout compares it only when a step is pending, and next_sample sets it first.'
auv_plant_sim.plant_loop.xǁLockstepPlantǁ__init____mutmut_17: 'Equivalent: LockstepPlant''s initial sample ("" for
  None) is never read: resend_due returns it only when a step is pending, and next_sample sets it first.'
auv_plant_sim.plant_loop.xǁLockstepPlantǁ__init____mutmut_18: 'Equivalent: LockstepPlant''s initial sent_at (None
  for inf) is never read: resend_due reads it only when a step is pending, and next_sample sets it first.'
auv_plant_sim.plant_loop.xǁRunLogǁ__init____mutmut_21: 'Equivalent: the reference buffer''s count limit 3**62 for
  2**62; ReferenceBuffer prunes by count only beyond 2 × keep samples, which neither limit ever reaches (a run log
  prunes it as rows are written).'
auv_plant_sim.plant_loop.xǁRunLogǁ__init____mutmut_22: 'Equivalent: the reference buffer''s count limit 2**63 for
  2**62; ReferenceBuffer prunes by count only beyond 2 × keep samples, which neither limit ever reaches (a run log
  prunes it as rows are written).'
auv_plant_sim.plant_loop.xǁRunLogǁ__init____mutmut_32: 'Equivalent in use: the first written grid''s sentinel −124
  for −2**62. A status is late when its grid is <= the last written one; grids come from stamps (>= 0), so before
  the first row no status is late with either sentinel.'
auv_plant_sim.plant_loop.xǁRunLogǁ__init____mutmut_33: 'Equivalent in use: the first written grid''s sentinel −3**62
  for −2**62. A status is late when its grid is <= the last written one; grids come from stamps (>= 0), so before
  the first row no status is late with either sentinel.'
auv_plant_sim.plant_loop.xǁRunLogǁ__init____mutmut_34: 'Equivalent in use: the first written grid''s sentinel −2**63
  for −2**62. A status is late when its grid is <= the last written one; grids come from stamps (>= 0), so before
  the first row no status is late with either sentinel.'
auv_plant_sim.plant_loop.xǁRunLogǁ__init____mutmut_37: 'Equivalent: RunLog.steps''s initial value (None for 0) is
  never read: only VehicleLog reads it, for its result, and a log without any step has no result (run_metrics refuses
  an empty series with either value); the first record sets it to k + 1.'
auv_plant_sim.plant_loop.xǁRunLogǁ__init____mutmut_38: 'Equivalent: RunLog.steps''s initial value (1 for 0) is never
  read: only VehicleLog reads it, for its result, and a log without any step has no result (run_metrics refuses
  an empty series with either value); the first record sets it to k + 1.'
auv_plant_sim.plant_loop.xǁRunLogǁ_write__mutmut_33: 'Equivalent in output: the buffers pruned after rows 1, LAG_STEPS
  + 1, … instead of LAG_STEPS, 2 LAG_STEPS, …: still once per LAG_STEPS rows, one row later, and pruning drops only
  what written rows no longer need, so every row is the same (the bound of test_a_run_logs_buffers_stay_within_twice_the_lag
  holds either way).'
auv_plant_sim.plant_loop.xǁRunLogǁ_write__mutmut_36: 'Equivalent: the status of the grid just written kept (s >=
  g for s > g). It is never read again: rows are written in grid order, so no later row asks for grid g, and a status
  for a grid <= the last written one is counted late and not stored.'
auv_plant_sim.plant_loop.xǁRunLogǁ_reference__mutmut_3: 'Equivalent: a missing reference sample as None for NaN;
  it is stored in a float64 row, where numpy stores None as NaN.'
auv_plant_sim.plant_loop.xǁRunLogǁ_reference__mutmut_5: 'Equivalent: a missing reference sample as dict.get''s None
  for NaN; it is stored in a float64 row, where numpy stores None as NaN.'
auv_plant_sim.plant_loop.xǁRunLogǁ_reference__mutmut_11: 'Equivalent: window_hold(g, 1)[0] for window_hold(g, 0)[0];
  a held window''s first sample is worked out the same whatever its length (ReferenceBuffer.window_hold fills r(g)
  first).'
