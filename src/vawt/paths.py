"""Where the bundled model data (turbines, airfoils, systems) lives.

In a source checkout the data is ``<repo>/models``; inside an FMU the ``vawt`` sources and
the data are copied side by side into ``resources/`` (``resources/vawt``, ``resources/models``).
The environment variable ``VAWT_MODELS_DIR`` overrides both.
"""

import os
from pathlib import Path

_HERE = Path(__file__).resolve().parent


def models_dir() -> Path:
    """Return the folder holding ``turbines/`` and ``airfoils/``.

    Returns
    -------
    pathlib.Path
        ``$VAWT_MODELS_DIR`` if set, else ``models`` beside the package (FMU layout),
        else ``<repo>/models`` (source layout).
    """
    env = os.environ.get("VAWT_MODELS_DIR")
    if env:
        return Path(env)
    for candidate in (_HERE.parent / "models", _HERE.parents[1] / "models"):
        if (candidate / "turbines").is_dir():
            return candidate
    raise FileNotFoundError(
        f"no models folder with turbines/ found beside {_HERE} nor at its repository root; "
        "set VAWT_MODELS_DIR"
    )
