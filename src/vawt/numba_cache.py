"""numba's on-disk cache of compiled kernels, invalidated by a change of any module of the package.

numba keys a cached kernel on the source file of the function it compiled (a hash of that file,
or its modification time and size in older versions). The kernels of this package inline
functions of other modules (``vawt.vector_math`` into ``vawt.beddoes_leishman``, the kernels of
``vawt.polars``, ``vawt.dynamic_stall`` and ``vawt.dynamic_inflow`` into
``vawt.rotor_kernels.step``), so after a change of only a callee's module numba would load the
old machine code and run it silently: after a ``git pull``, and after ``pip install -U``, which
leaves the ``__pycache__`` files of the old version in place. The cache locators here add a
digest of every module of the package to numba's stamp, so that any change of a ``vawt`` source
compiles every cached kernel of that copy of the package again (once; then they are cached).

numba has no public hook for this: its locators are chosen from the list
``numba.core.caching.CacheImpl._locator_classes``, which :func:`install` extends by subclasses
of numba's own locators (``NUMBA_CACHE_DIR``, in-tree, user-wide; in numba's order). The
``NUMBA_CACHE_LOCATOR_CLASSES`` setting would replace the list for every package. These take
only functions whose file lies in a package folder named ``vawt`` (this one, or an FMU's
private copy), so other packages' kernels are cached as numba does it. If a numba version
has none of these locator classes, numba's own stamps stay in use.

Every module of the package that defines a cached kernel imports this module before its first
kernel (tests/core/test_numba_cache.py checks it): the import installs the locators, so
``import vawt`` alone does not import numba (0.5 s).
"""

from __future__ import annotations

import functools
import hashlib
import os

#: Marks the locator classes of this module (over all copies of the package in a process).
_MARK = "_vawt_package_stamp"


def package_root(py_file: str) -> str | None:
    """The outermost package folder named ``vawt`` that holds ``py_file``, or None."""
    folder = os.path.dirname(os.path.abspath(py_file))
    root = None
    while os.path.isfile(os.path.join(folder, "__init__.py")):
        if os.path.basename(folder) == "vawt":
            root = folder
        parent = os.path.dirname(folder)
        if parent == folder:
            break
        folder = parent
    return root


@functools.cache
def _digest(root: str, stamps: tuple) -> str:
    """sha256 of the relative paths and contents of the ``*.py`` files under ``root``;
    ``stamps`` (their paths, modification times and sizes) keys the memo, as numba keys its
    own file hashes, so a file changed while the process runs is read again."""
    h = hashlib.sha256()
    for relative, _, _ in stamps:
        h.update(relative.encode())
        h.update(b"\0")
        with open(os.path.join(root, relative), "rb") as f:
            h.update(f.read())
        h.update(b"\0")
    return h.hexdigest()


def package_digest(root: str) -> str:
    """Digest of the sources of the package folder ``root`` (:func:`_digest`)."""
    stamps = []
    for top, dirs, names in os.walk(root):
        dirs[:] = sorted(d for d in dirs if d != "__pycache__")
        for name in sorted(names):
            if name.endswith(".py"):
                path = os.path.join(top, name)
                st = os.stat(path)
                stamps.append((os.path.relpath(path, root), st.st_mtime_ns, st.st_size))
    return _digest(root, tuple(stamps))


def _with_package_stamp(base):
    """A subclass of numba's locator ``base`` for functions of a ``vawt`` package only, whose
    source stamp is numba's and the package's digest."""

    class Locator(base):
        @classmethod
        def from_function(cls, py_func, py_file):
            if package_root(py_file) is None:
                return None
            return super().from_function(py_func, py_file)

        def get_source_stamp(self):
            return (super().get_source_stamp(), package_digest(package_root(self._py_file)))

    Locator.__name__ = Locator.__qualname__ = f"VawtPackage{base.__name__.lstrip('_')}"
    setattr(Locator, _MARK, True)
    return Locator


def _locator_list():
    """numba's list of cache locator classes (``CacheImpl._locator_classes``; ``_CacheImpl``
    before numba 0.68), or None."""
    from numba.core import caching

    impl = getattr(caching, "CacheImpl", None) or getattr(caching, "_CacheImpl", None)
    return getattr(impl, "_locator_classes", None)


def install() -> None:
    """Put the locators in front of numba's (once per process, whichever copy of the package
    calls it first)."""
    from numba.core import caching

    classes = _locator_list()
    if classes is None or any(getattr(c, _MARK, False) for c in classes):
        return
    ours = []
    for names in (("UserProvidedCacheLocator", "_UserProvidedCacheLocator"),  # NUMBA_CACHE_DIR
                  ("InTreeCacheLocator", "_InTreeCacheLocator"),
                  ("UserWideCacheLocator", "_UserWideCacheLocator")):
        base = next((getattr(caching, n) for n in names if hasattr(caching, n)), None)
        if base is not None:
            ours.append(_with_package_stamp(base))
    classes[:0] = ours


install()
