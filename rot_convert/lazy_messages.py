"""
Import each message class of a ROS message package on first use, not the whole package.

The generated ``__init__`` of a message package imports every message module of it: for
``geometry_msgs.msg`` that is 30 modules, and the three with covariance arrays import numpy,
which costs more than rclpy itself at start-up. :func:`install` puts a finder in
``sys.meta_path`` that gives those packages a module whose names resolve on first access
(PEP 562 ``__getattr__``) to the same classes from the same submodules, so a node that uses
QuaternionStamped and Vector3Stamped imports those two modules and their members only.

``from geometry_msgs.msg import X``, ``geometry_msgs.msg.X``, ``dir()`` and ``import *``
give what the generated package gives. A package already imported is left as it is.
Nothing is imported by :func:`install` itself (not even ``importlib.abc``, whose
``importlib.resources`` costs 20 ms: the finder and the loader follow the protocols).
"""

import importlib
from importlib.machinery import ModuleSpec
from importlib.machinery import PathFinder
import re
import sys
from types import ModuleType
from typing import Any, Dict, List, Optional, Sequence

#: The message packages made lazy by :func:`install`: those of the node's inputs and outputs.
PACKAGES = ('geometry_msgs.msg', 'sensor_msgs.msg', 'nav_msgs.msg', 'std_msgs.msg',
            'diagnostic_msgs.msg')

_LINE = re.compile(r'^from (?P<package>[\w.]+)\.(?P<module>_\w+) import (?P<name>\w+)\b',
                   re.MULTILINE)


def _names(source: str, package: str) -> Optional[Dict[str, str]]:
    """Return {class name: submodule} of a generated package ``__init__``, None if not one."""
    found = {m['name']: m['module'] for m in _LINE.finditer(source)
             if m['package'] == package}
    lines = [line for line in source.splitlines() if line.strip()]
    return found if found and len(found) == len(lines) else None


class _LazyLoader:
    """Create the package module and bind names to their submodules on first access."""

    def __init__(self, loader: Any, names: Dict[str, str]) -> None:
        self._loader = loader
        self._names = names

    def create_module(self, spec: ModuleSpec) -> Optional[ModuleType]:
        """Return None: the module is a default module object."""
        return None

    def exec_module(self, module: ModuleType) -> None:
        """Give ``module`` its lazy names instead of running the generated ``__init__``."""
        names = self._names
        package = module.__name__

        def __getattr__(name: str) -> Any:
            submodule = names.get(name)
            if submodule is None:
                raise AttributeError(f'module {package!r} has no attribute {name!r}')
            value = getattr(importlib.import_module(f'{package}.{submodule}'), name)
            setattr(module, name, value)
            return value

        def __dir__() -> List[str]:
            return sorted(set(module.__dict__) | set(names))

        module.__getattr__ = __getattr__
        module.__dir__ = __dir__
        module.__all__ = sorted(names)


class _LazyFinder:
    """Find the packages of :data:`PACKAGES` with a :class:`_LazyLoader`."""

    def __init__(self, packages: Sequence[str]) -> None:
        self.packages = frozenset(packages)

    def find_spec(self, fullname: str, path: Optional[Sequence[str]],
                  target: Optional[ModuleType] = None) -> Optional[ModuleSpec]:
        """Return the spec of a lazy package, or None to let the other finders look."""
        if fullname not in self.packages:
            return None
        spec = PathFinder.find_spec(fullname, path)
        if spec is None or spec.origin is None or spec.loader is None:
            return None
        try:
            with open(spec.origin, encoding='utf-8') as handle:
                names = _names(handle.read(), fullname)
        except OSError:
            return None
        if names is None:       # not a generated package: import it as it is
            return None
        spec.loader = _LazyLoader(spec.loader, names)
        return spec


def install(packages: Sequence[str] = PACKAGES) -> None:
    """Make the message packages ``packages`` lazy in this process (once; idempotent)."""
    if any(isinstance(finder, _LazyFinder) for finder in sys.meta_path):
        return
    sys.meta_path.insert(0, _LazyFinder(packages))
