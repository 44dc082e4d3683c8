"""
Start an executable of the package: import the module that holds it, then run its ``main``.

The installed executables (``scripts/``) go through :func:`run` so that Ctrl-C (SIGINT)
while the module is still being imported ends the process as Ctrl-C does once it runs,
with no ``KeyboardInterrupt`` traceback. Importing rclpy and numpy takes a noticeable time
on a loaded machine, and ``make run`` or a launch script may be stopped during it. This
module imports nothing heavy itself, so the window it cannot cover is Python's own start.
"""

import importlib
import sys
from typing import Optional


def run(module: str, interrupted: int = 0, message: Optional[str] = None) -> int:
    """
    Import ``module`` and return what its ``main()`` returns (``0`` for ``None``).

    Ctrl-C during the import returns ``interrupted`` instead, after writing ``message``
    (one line) to stderr if one is given. A ``SystemExit`` raised by ``main`` passes
    through, as it would without this function.
    """
    try:
        main = importlib.import_module(module).main
    except KeyboardInterrupt:
        if message:
            sys.stderr.write(message + '\n')
        return interrupted
    status = main()
    return 0 if status is None else status
