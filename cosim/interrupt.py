"""Ctrl-C during a run: stop at the next communication point and keep what was computed.

Why a flag, not the KeyboardInterrupt: besides the fmi2Fatal below, an exception raised while
compiled code hands its results back to Python (numba boxing the rotor step's records, whose
constructors run Python code) crashed ``vawt performance`` with a segmentation fault.

Python turns SIGINT into a KeyboardInterrupt wherever the interpreter happens to be; inside a
pythonfmu slave that exception becomes fmi2Fatal of an innocent FMU ("component WindSource
failed ... unknown error"). :func:`deferred` replaces the handler for the duration of a run:
the first Ctrl-C only sets a flag, which the master reads after each communication step and
then stops cleanly (:class:`vawt_cosim.errors.Interrupted`, with the results so far); a second
Ctrl-C interrupts at once, as usual, unless the results are being written or the FMUs
terminated: :func:`shielded` keeps those from being cut short.
"""

from __future__ import annotations

import contextlib
import os
import signal
import sys
import threading


class StopRequest:
    """A flag set by the first Ctrl-C (or by :meth:`set`)."""

    def __init__(self) -> None:
        self.requested = False
        self.held = False

    def set(self) -> None:
        self.requested = True

    def hold(self) -> None:
        """From now on a Ctrl-C only sets the flag, also a second one (for the clean-up after a
        stop: closing a cluster must not be cut short, its results are being kept)."""
        self.held = True

    def __bool__(self) -> bool:
        return self.requested


@contextlib.contextmanager
def deferred(repeat_interrupts: bool = True, request: StopRequest | None = None):
    """Within the block, the first SIGINT sets the yielded :class:`StopRequest`.

    Parameters
    ----------
    repeat_interrupts : bool
        A second SIGINT raises KeyboardInterrupt (stop at once). False in worker processes,
        which may get the terminal's SIGINT and then their parent's.
    request : StopRequest, optional
        The flag to set (e.g. :func:`process_request`, read by code that is not handed one);
        default a new one.

    Outside the main thread (where signal handlers cannot be installed) the block runs with
    the usual behaviour and a flag that is never set.
    """
    request = StopRequest() if request is None else request
    if threading.current_thread() is not threading.main_thread():
        yield request
        return

    def handler(signum, frame):
        if request.requested and repeat_interrupts and not request.held:  # the second: at once
            raise KeyboardInterrupt
        request.set()

    previous = signal.signal(signal.SIGINT, handler)
    try:
        yield request
    finally:
        signal.signal(signal.SIGINT, previous)


#: Printed (once) when Ctrl-C is pressed while :func:`shielded` keeps the results safe.
SAVING = ("{program}: saving the results; Ctrl-C does not stop that (it is over in a moment, "
          "then the program ends)")


@contextlib.contextmanager
def shielded(program: str = "vawt run"):
    """Within the block SIGINT does not interrupt: writing the results and terminating the
    FMUs are not cut short (a KeyboardInterrupt there would leave a half-written results file
    and FMUs never freed).

    The first SIGINT within the block prints :data:`SAVING` on standard error; every one is
    counted in the yielded list, so that the caller can stop once the block is done (the
    master then raises KeyboardInterrupt if the run was not stopping anyway). Outside the main
    thread the block runs as it is (no handler can be installed there).

    Parameters
    ----------
    program : str
        The name that starts the message.
    """
    pressed: list[int] = []
    if threading.current_thread() is not threading.main_thread():
        yield pressed
        return

    def handler(signum, frame):
        if not pressed:
            try:  # os.write, not print: the handler may run inside a print to stderr
                os.write(2, (SAVING.format(program=program) + "\n").encode())
            except OSError:
                pass
        pressed.append(signum)

    previous = signal.signal(signal.SIGINT, handler)
    try:
        yield pressed
    finally:
        signal.signal(signal.SIGINT, previous)


#: The stop request of this process as a whole: set by :func:`request_stop` (a campaign
#: client's call on its workers) or by SIGINT once :func:`install_process_handler` ran. Read
#: by the master (``run_system(..., stop=process_request())``) in threads that cannot install
#: a signal handler of their own, such as a Dask worker's task thread.
_PROCESS = StopRequest()


def process_request() -> StopRequest:
    """The process-wide :class:`StopRequest` (see :func:`install_process_handler`)."""
    return _PROCESS


def request_stop() -> None:
    """Set the process-wide stop request: the runs reading it stop at their next step."""
    _PROCESS.set()


def reset_process_request() -> None:
    """Clear the process-wide stop request (a long-lived worker starting a new campaign)."""
    _PROCESS.requested = False


def install_process_handler() -> bool:
    """SIGINT sets the process-wide stop request instead of raising KeyboardInterrupt.

    For worker processes (a Dask worker of the campaign engine): a terminal's Ctrl-C reaches
    every process of its process group, and the default handler would raise KeyboardInterrupt
    in the worker's event loop, killing it with a traceback and losing the rows of its running
    case. With this handler the case stops at its next communication point and writes them.
    Also unblocks SIGINT, which the client blocks while it starts the worker processes (a
    Ctrl-C held back then is delivered now, to this handler).

    Returns
    -------
    bool
        False outside the main thread, where no handler can be installed.
    """
    if threading.current_thread() is not threading.main_thread():
        return False
    signal.signal(signal.SIGINT, lambda signum, frame: _PROCESS.set())
    if hasattr(signal, "pthread_sigmask"):
        signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT})
    return True


@contextlib.contextmanager
def blocked():
    """Block SIGINT in this thread within the block (POSIX; elsewhere nothing changes).

    Child processes started within the block inherit the blocked signal, so that a Ctrl-C
    while they start up is held until they install :func:`install_process_handler`; in this
    process a Ctrl-C within the block is delivered when it ends.
    """
    if not hasattr(signal, "pthread_sigmask"):
        yield
        return
    previous = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, previous)


def message(command, stopped, finished, not_started, total, unit="cases"):
    """The one line a multi-case command prints after Ctrl-C.

    Parameters
    ----------
    command : str
        e.g. ``"vawt reproduce"``.
    stopped : dict
        Case -> the time [s] it reached when stopped (its rows so far written).
    finished, not_started : list of str
        Case names.
    total : int
        Cases of the command.
    unit : str

    Returns
    -------
    str
        ``"<command>: interrupted at t = 37.5 s in a, t = 36 s in b; 6 of 9 cases finished
        (...), 1 not started"``.
    """
    if stopped:
        at = ", ".join(f"t = {t:g} s in {name}" for name, t in stopped.items())
        text = f"{command}: interrupted at {at}"
    elif finished:
        text = f"{command}: interrupted between {unit} (none was running)"
    else:
        text = f"{command}: interrupted before any of its {unit} started (no simulated time)"
    text += f"; {len(finished)} of {total} {unit} finished"
    if finished:
        text += f" ({', '.join(finished)})"
    if not_started:
        text += f", {len(not_started)} not started"
    return text


class _PipeSafe:
    """A text stream that outlives a closed pipe: after the reader went away (``| head``) its
    file descriptor points at /dev/null and the command goes on, writing its files (a closed
    standard output is no reason to lose a run, nor an error)."""

    def __init__(self, stream) -> None:
        self._stream = stream

    def _silence(self) -> None:
        try:
            devnull = os.open(os.devnull, os.O_WRONLY)
            os.dup2(devnull, self._stream.fileno())
            os.close(devnull)
        except (OSError, ValueError):
            pass

    def write(self, text):
        try:
            return self._stream.write(text)
        except BrokenPipeError:
            self._silence()
            return len(text)

    def flush(self):
        try:
            self._stream.flush()
        except BrokenPipeError:
            self._silence()
            try:  # the text left in the buffer now goes to /dev/null
                self._stream.flush()
            except (OSError, ValueError):
                pass

    def __getattr__(self, name):
        return getattr(self._stream, name)


def pipe_safe_streams() -> None:
    """Make ``sys.stdout`` and ``sys.stderr`` survive a closed pipe (:class:`_PipeSafe`).

    For the entry points (``vawt``, ``python -m vawt_cosim.cli``), before anything prints.
    """
    for name in ("stdout", "stderr"):
        stream = getattr(sys, name)
        if stream is not None and not isinstance(stream, _PipeSafe):
            setattr(sys, name, _PipeSafe(stream))
