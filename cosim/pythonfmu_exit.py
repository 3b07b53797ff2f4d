"""Release pythonfmu's interpreter state at interpreter exit, before the C exit handlers run.

pythonfmu 0.7.0's linux library (``libpythonfmu-export.so``, or the FMU's binary itself when it
was built by pythonfmu alone) keeps its interpreter state in a static ``std::shared_ptr`` and
also resets that pointer from an ELF destructor.  When the process exits with the library still
loaded and no instance left, the C++ destructor of the pointer runs first (an exit handler) and
frees the state's control block; ``_dl_fini`` then runs the ELF destructor, which decrements the
reference count inside the freed block, where glibc keeps its free-list links.  A later
``malloc``/``free`` of the exit sequence then may abort ("corrupted double-linked list",
"free(): corrupted unsorted chunks", exit status 134): rarely, depending on the heap layout, but
valgrind reports the invalid access at every such exit.

A process cannot avoid exiting with the library loaded: it defines ``STB_GNU_UNIQUE`` symbols
(from libstdc++'s regex), and glibc never unloads the copy that defines them first, whatever
``dlclose`` the host calls.  Our FMUs' status shim releases its own copy at exit
(``fmus/shim/fmi2_status_shim.c``, item 4); FMUs built by pythonfmu alone (the master's test
FMUs, ``vawt build-fmus --no-shim``, third-party FMUs) have no shim.

:func:`release_pythonfmu_states`, registered with :mod:`atexit` (whose handlers run inside
``Py_FinalizeEx``, before every C exit handler), calls ``finalizePythonInterpreter()`` of every
loaded pythonfmu library while the pointer is still alive; the destructors later find it empty.
That is safe in a Python host only: there pythonfmu found the interpreter initialised, so its
state owns no interpreter and releasing it just joins pythonfmu's finished start-up thread
(instances still alive keep their own reference). Never register it from code that runs inside
an FMU of a non-Python host, where that state owns the interpreter.
"""

from __future__ import annotations

import atexit
import ctypes
import os
import sys

_SYMBOL = "finalizePythonInterpreter"
_registered = False


class _PhdrInfo(ctypes.Structure):  # the leading fields of struct dl_phdr_info (<link.h>)
    _fields_ = [("addr", ctypes.c_void_p), ("name", ctypes.c_char_p)]


_VISIT = ctypes.CFUNCTYPE(ctypes.c_int, ctypes.POINTER(_PhdrInfo), ctypes.c_size_t,
                          ctypes.c_void_p)


def loaded_objects() -> list[str]:
    """Paths of the shared objects loaded in this process (glibc's ``dl_iterate_phdr``)."""
    names: list[str] = []

    def visit(info, size, data):
        name = info.contents.name
        if name:
            names.append(os.fsdecode(name))
        return 0

    iterate = ctypes.CDLL(None).dl_iterate_phdr
    iterate.argtypes = [_VISIT, ctypes.c_void_p]
    iterate(_VISIT(visit), None)
    return names


def release_pythonfmu_states() -> int:
    """Call ``finalizePythonInterpreter()`` once in every loaded pythonfmu library.

    Returns
    -------
    int
        The number of libraries released.
    """
    done = set()
    for name in loaded_objects():
        try:  # RTLD_NOLOAD: a handle of the loaded object (matched by name), never a new load
            library = ctypes.CDLL(name, mode=os.RTLD_NOLOAD | os.RTLD_LAZY)
        except OSError:
            continue
        finalize = getattr(library, _SYMBOL, None)
        # fmi2Instantiate as well: a pythonfmu FMU library, not some unrelated function
        if finalize is None or getattr(library, "fmi2Instantiate", None) is None:
            continue
        address = ctypes.cast(finalize, ctypes.c_void_p).value
        if address in done:  # found again through a library that depends on it
            continue
        done.add(address)
        finalize.argtypes, finalize.restype = [], None
        finalize()
    return len(done)


def register() -> None:
    """Run :func:`release_pythonfmu_states` at interpreter exit (once; Linux only)."""
    global _registered
    if not _registered and sys.platform.startswith("linux"):
        atexit.register(release_pythonfmu_states)
        _registered = True
