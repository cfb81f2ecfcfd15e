"""How a graph node starts and stops: its command line, its parameter names, its signals.

- A bad command line is one error line and exit code 2, not rcl's traceback:
  :func:`argument_error` checks what rcl would refuse with an unreadable message (a
  params file missing or not YAML, an invalid namespace, ``-p name:=`` without a value),
  and :func:`rcl_error_text` shortens what rcl still refuses.
- A parameter name that no node of the graph declares (a misspelling) stops the node,
  naming the closest known name (:func:`unknown_parameter_error`). Names another graph node
  declares pass, so one ``/**`` section of a params file can hold them all.
- SIGINT is the graceful stop (exit 0, what ``ros2 launch`` and ``auv launch`` send at
  the end of a run); SIGTERM exits 143 (128 + 15). :class:`StopSignals` turns either into
  one :class:`Interrupted` in the main thread, after rclpy's own handler (installed on
  top of it by ``rclpy.init``) has shut the context down and woken the executor.
  A launcher may start a node with SIGINT blocked (:func:`block_sigint`,
  :data:`BLOCK_SIGINT_PREFIX`): a SIGINT that comes while the node still imports then
  waits, and :class:`StopSignals` takes it, instead of a KeyboardInterrupt traceback.
- A node stuck after a signal still leaves every thread's stack and exits with a defined code,
  even stuck in a C call that holds the GIL (:meth:`StopSignals.watch`: faulthandler, C threads).
"""

from __future__ import annotations

import difflib
import faulthandler
import os
import re
import select
import shlex
import signal
import sys
import tempfile
import threading
from collections.abc import Iterable, Iterator, Sequence
from pathlib import Path
from types import FrameType

import yaml

from auv_graph.contract import CHANNELS

GRAPH_PARAMETERS = ("rate_hz", "command_timeout", "max_catch_up", "publish_rates", "output_dir", "controller_node",
                    "lead_steps", "measurement_timeout", "fin_feedback", "reference_datum")
"""Parameters the graph's nodes declare beyond the common ones (plant_sim, reference,
controller; tests/test_startup.py checks the list against the nodes)."""
EXIT_CODES = {signal.SIGINT: 0, signal.SIGTERM: 128 + signal.SIGTERM}
"""A node's exit code when a signal stopped it."""
EXIT_BACKSTOP_S = 20.0
"""Seconds after the first SIGINT or SIGTERM by which a node has exited, whatever its main thread
is doing (:meth:`StopSignals._start_backstop`); a normal stop takes well under one."""
GIL_STUCK_S = 20.0
"""Seconds no Python thread of a watched node could run (a C call that holds the GIL and never
returns) after which faulthandler's C thread dumps every thread's stack and exits 1
(:meth:`StopSignals.watch`): within a test's 30 s wait for an exit. Far above the longest call
that holds it by design: a writer's wait for acknowledgments, 1 s at a time (``ros_io.ACK_SLICE_S``)."""
HEARTBEAT_S = 5.0
"""How often the backstop thread re-arms that timer: any Python thread that runs proves the GIL free."""
RCL_LOCATION = re.compile(r",? at /\S+:\d+")
BLOCK_SIGINT_PREFIX = shlex.join([sys.executable, "-c", "import os, signal, sys; "
                                   "signal.pthread_sigmask(signal.SIG_BLOCK, [signal.SIGINT]); "
                                   "os.execvp(sys.argv[1], sys.argv[1:])"])
"""A launch prefix that starts the command with SIGINT blocked (for ``ros2 launch``)."""
ROS_FLAGS_WITH_VALUE = {"--params-file", "-r", "--remap", "-p", "--param", "--log-level", "-e", "--enclave",
                        "--log-config-file"}


class Interrupted(KeyboardInterrupt):
    """SIGINT or SIGTERM reached a node: it stops, with :data:`EXIT_CODES` of the signal."""

    def __init__(self, signum: int) -> None:
        super().__init__(signal.Signals(signum).name)
        self.signum = signum


class StopSignals:
    """Handlers for SIGINT and SIGTERM that raise :class:`Interrupted` once, then only record.

    Installed before ``rclpy.init``, so rclpy's handler runs first (it shuts the context
    down from its own thread) and chains to these. Until :meth:`arm`, after the first raise,
    and once ``armed`` is reset for the shutdown (and while the node spins: ``ros_io.spin``), a
    signal is only recorded: no traceback from a race. :meth:`watch` adds the C-level watchdogs.
    """

    def __init__(self) -> None:
        self.signum = 0
        self.armed = False
        self.stacks = tempfile.TemporaryFile()
        """Every thread's stack at each signal once :meth:`watch`ed (written by faulthandler in C)."""
        self._timer = threading.Lock()
        self._watching = self._exiting = False
        self.previous = {sig: signal.signal(sig, self._handle) for sig in EXIT_CODES}
        self._start_backstop()
        signal.pthread_sigmask(signal.SIG_UNBLOCK, EXIT_CODES)

    def watch(self) -> None:
        """C-level watchdogs for a node's process, which need no GIL (call it after ``rclpy.init``, so
        a signal goes to faulthandler, then rclpy's handler, then these).

        Every SIGINT and SIGTERM writes every thread's stack to :attr:`stacks` from the C handler, even
        while the main thread holds the GIL in a C call; a normal stop prints nothing, a backstop
        that fires prints it. And faulthandler's timer, re-armed every HEARTBEAT_S by the backstop
        thread (which runs only when the GIL is free), dumps every thread and exits 1 once no Python
        thread has run for GIL_STUCK_S, signal or not: a stuck node ends with a defined code."""
        for sig in EXIT_CODES:
            faulthandler.register(sig, file=self.stacks, all_threads=True, chain=True)
        self._watching = True
        self._arm_timer(GIL_STUCK_S)

    def exiting(self) -> None:
        """The exit is under way, bounded by its own watchdog (``ros_io.exit_watchdog``): the backstop
        thread no longer re-arms faulthandler's timer."""
        with self._timer:
            self._exiting = True

    def _arm_timer(self, timeout_s: float) -> None:
        with self._timer:
            if self._watching and not self._exiting:
                faulthandler.dump_traceback_later(timeout_s, exit=True)

    def _start_backstop(self) -> None:
        """A thread that ends the process :data:`EXIT_BACKSTOP_S` after the first signal unless
        :meth:`restore` came first (the exit under way), whatever the main thread is doing.

        A signal reaches its Python handler only when the main thread runs Python again; once in a
        CI run a reference stuck in a C call never did, and ignored SIGTERM for 30 s. Python's
        C-level handler writes the signal to the wakeup fd even then."""
        self.done = threading.Event()
        read_fd, write_fd = os.pipe()
        os.set_blocking(write_fd, False)
        signal.set_wakeup_fd(write_fd, warn_on_full_buffer=False)
        threading.Thread(target=self._backstop, args=(read_fd,), name="exit-backstop", daemon=True).start()

    def _backstop(self, read_fd: int) -> None:
        while not select.select([read_fd], [], [], HEARTBEAT_S)[0]:
            if self.done.is_set():
                return
            self._arm_timer(GIL_STUCK_S)
        signum = os.read(read_fd, 1)[0]
        self._arm_timer(EXIT_BACKSTOP_S + 1.0)  # should this thread not get the GIL back in time
        if self.done.wait(EXIT_BACKSTOP_S):
            return
        code = EXIT_CODES.get(signal.Signals(self.signum or signum), 128 + signum)
        sys.stderr.write(f"[exit-backstop] still running {EXIT_BACKSTOP_S:g} s after signal {signum}: "
                         f"where every thread was, then exit {code}\n")
        self.print_signal_stacks()
        faulthandler.dump_traceback(all_threads=True)
        os._exit(code)

    def print_signal_stacks(self) -> None:
        """What :attr:`stacks` holds (every thread at each signal), on stderr."""
        text = os.pread(self.stacks.fileno(), 1 << 20, 0).decode(errors="replace")
        if text:
            sys.stderr.write(f"[exit-backstop] at the signal:\n{text}[exit-backstop] now:\n")

    def _handle(self, signum: int, frame: FrameType | None) -> None:
        if not self.signum:
            self.signum = signum
        if self.armed:
            self.armed = False
            raise Interrupted(signum)

    def arm(self) -> None:
        """From now on the first signal raises :class:`Interrupted` (at once if one came already)."""
        self.armed = True
        if self.signum:
            self._handle(self.signum, None)

    def settle(self) -> int:
        """The exit code once every signal that has come is handled: a signal reaches its Python
        handler only at a Python call, and rclpy's thread may shut the context down (an
        ExternalShutdownException, an RCLError) before the main thread makes one."""
        return self.exit_code

    @property
    def exit_code(self) -> int:
        return EXIT_CODES.get(signal.Signals(self.signum), 128 + self.signum) if self.signum else 0

    def restore(self) -> None:
        """SIGINT ignored, since the node is done: a second Ctrl-C that comes while the
        interpreter exits must not turn its exit code into a kill by SIGINT. SIGTERM as it was,
        unless a signal already decided the exit code (then ignored too: SIGINT and a SIGTERM
        right after it must still exit 0, not be killed by the second one)."""
        for sig in EXIT_CODES if self._watching else ():
            faulthandler.unregister(sig)
        signal.signal(signal.SIGTERM, signal.SIG_IGN if self.signum else self.previous[signal.SIGTERM])
        signal.signal(signal.SIGINT, signal.SIG_IGN)
        self.done.set()  # the exit is under way (its own watchdog bounds it): no backstop
        signal.set_wakeup_fd(-1)
        with self._timer:
            if self._watching and not self._exiting:
                faulthandler.cancel_dump_traceback_later()
            self._watching = False


def block_sigint() -> None:
    """Before exec of a node (a launcher's preexec_fn): SIGINT waits until its main handles it."""
    signal.pthread_sigmask(signal.SIG_BLOCK, [signal.SIGINT])


def ros_arguments(argv: Sequence[str]) -> Iterator[tuple[str, str]]:
    """(flag, value) of every ``--ros-args`` item that takes a value."""
    inside, items = False, iter(argv)
    for arg in items:
        if arg == "--ros-args":
            inside = True
        elif arg == "--":
            inside = False
        elif inside and arg in ROS_FLAGS_WITH_VALUE:
            yield arg, next(items, "")


def argument_error(argv: Sequence[str]) -> str | None:
    """Why rcl would refuse these ROS arguments, in words; None if it would not (as far as checked)."""
    checks = {"--params-file": params_file_error, "-r": remap_error, "--remap": remap_error,
              "-p": param_error, "--param": param_error}
    for flag, value in ros_arguments(argv):
        check = checks.get(flag)
        error = check(value) if check else None
        if error:
            return error
    return None


def params_file_error(path: str) -> str | None:
    file = Path(path)
    if not file.is_file():
        return f"--params-file {path}: no such file"
    try:
        doc = yaml.safe_load(file.read_text())
    except (OSError, UnicodeDecodeError) as exc:
        return f"--params-file {path}: cannot read it ({exc})"
    except yaml.YAMLError as exc:
        return f"--params-file {path}: not valid YAML ({_yaml_problem(exc)})"
    if doc is not None and not isinstance(doc, dict):
        return f"--params-file {path}: must map node names to {{ros__parameters: {{...}}}}"
    return None


def _yaml_problem(exc: yaml.YAMLError) -> str:
    mark = getattr(exc, "problem_mark", None)
    where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark is not None else ""
    return f"{getattr(exc, 'problem', None) or exc}{where}"


def remap_error(rule: str) -> str | None:
    """An invalid namespace in ``__ns:=`` (rcl's lexer says only 'Expected lexeme type 19')."""
    name, sep, value = rule.partition(":=")
    if sep and name.split(":")[-1] == "__ns":
        return namespace_error(value)
    return None


def namespace_error(namespace: str) -> str | None:
    """What is wrong with a node namespace (rclpy's rules: absolute, tokens of [A-Za-z0-9_]), or None."""
    from rclpy.exceptions import InvalidNamespaceException
    from rclpy.validate_namespace import validate_namespace

    if not namespace:
        return "invalid namespace '': it must not be empty"
    reasons = [] if namespace.startswith("/") else ["it must start with '/'"]
    try:
        validate_namespace(namespace if reasons == [] else f"/{namespace}")
    except InvalidNamespaceException as exc:
        reasons.append(str(exc).splitlines()[0].removeprefix("Invalid namespace: ").rstrip(":"))
    return f"invalid namespace {namespace!r}: {'; '.join(reasons)}" if reasons else None


def param_error(rule: str) -> str | None:
    name, sep, value = rule.partition(":=")
    if sep and name and not value:
        return f"-p {rule}: no value after ':=' (an empty string is -p \"{name}:=''\")"
    return None


def rcl_error_text(exc: Exception) -> str:
    """rcl's message without its source locations and boilerplate."""
    text = RCL_LOCATION.sub("", " ".join(str(exc).split()))
    return text.removeprefix("failed to initialize rcl: ").replace(" Error: error not set", "")


def is_controller_setting(name: str) -> bool:
    """A controller setting's name (``<channel>.…``: :mod:`auv_rnf_controller.live_settings`)."""
    return name.split(".", 1)[0] in CHANNELS and "." in name


def unknown_parameter_error(given: Iterable[str], declared: Iterable[str], node: str,
                            settings_known: bool = True) -> str | None:
    """The first given name that neither this node nor any other graph node declares, with the
    closest known name; None if every name is known. ``settings_known``: take any controller
    setting's name as known (the controller checks its own once it has declared them)."""
    own = sorted(declared)
    known = sorted(set(own) | set(GRAPH_PARAMETERS))
    unknown = sorted(n for n in set(given) - set(known) if not (settings_known and is_controller_setting(n)))
    if not unknown:
        return None
    closest = difflib.get_close_matches(unknown[0], known, n=1, cutoff=0.0)[0]
    return f"unknown parameter '{unknown[0]}' (did you mean '{closest}'? {node} has: {', '.join(own)})"
