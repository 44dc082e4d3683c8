"""
The Fast DDS profile the converter gives itself when the user has chosen none.

Every message that reaches the converter from a process on the same machine passes through
its shared-memory port: a queue of 512 messages in Fast DDS's default transport. An input
flooded past what the node converts fills that queue in a few tens of milliseconds whenever
the node's receive thread waits for a CPU; the port then drops whatever else arrives. A
best-effort input message dropped there is one of many, but a reliable one is only sent
again on its writer's next heartbeat, up to 3 s later: a ``ros2 param`` request at the onset
of a burst answered after 3 s (docs/reliability.md has the figures).

``config/fastdds.xml`` is Fast DDS's own pair of transports (shared memory and UDPv4) with
a port of 8192 messages: the node's participant, and nothing else, takes it as its default
profile. It is applied by pointing ``FASTRTPS_DEFAULT_PROFILES_FILE`` at it before rclpy
creates the participant, only when the user has made no choice of their own that it would
override (:func:`profile_to_apply`): a profile file of theirs (the variable set, or
a DEFAULT_FASTRTPS_PROFILES.xml in the working directory, which Fast DDS loads by
itself), a transport choice (``FASTDDS_BUILTIN_TRANSPORTS``; ``DEFAULT`` is Fast DDS's own),
the default XML file turned off (``SKIP_DEFAULT_XML_FILE``) or another middleware
(``RMW_IMPLEMENTATION``). Nothing here imports rclpy.

Fast DDS creates a port with the capacity its profile asks for only when no file of that
port is left in ``/dev/shm``: a participant that was killed (SIGKILL) leaves its ports
behind, and the next one given its participant id opens them as they are.
"""

import os
from pathlib import Path
import re
from typing import List, Mapping, MutableMapping, Optional

#: The variable through which Fast DDS 2 (ROS 2 Jazzy) loads an XML profile file.
PROFILE_VARIABLE = 'FASTRTPS_DEFAULT_PROFILES_FILE'

#: A user's choice that the shipped profile would override: any of these set.
USER_CHOICES = (PROFILE_VARIABLE, 'FASTDDS_BUILTIN_TRANSPORTS', 'SKIP_DEFAULT_XML_FILE')

#: The file Fast DDS loads from the working directory when it finds one.
WORKING_DIRECTORY_PROFILE = 'DEFAULT_FASTRTPS_PROFILES.xml'

#: The middlewares the profile is for (RMW_IMPLEMENTATION unset is Fast DDS on Jazzy).
FAST_DDS = ('', 'rmw_fastrtps_cpp', 'rmw_fastrtps_dynamic_cpp')

#: The shipped profile's name in the package's ``config/``.
PROFILE_NAME = 'fastdds.xml'


def shipped_profile() -> Optional[Path]:
    """
    Return the installed (or, in a source checkout, the repository's) ``config/fastdds.xml``.

    colcon installs this module to ``<prefix>/lib/pythonX.Y/site-packages/rot_convert/node``
    and the file to ``<prefix>/share/rot_convert/config``. None if neither is there.
    """
    here = Path(__file__).resolve()
    candidates: List[Path] = []
    if len(here.parents) > 5:
        candidates.append(here.parents[5] / 'share' / 'rot_convert' / 'config' / PROFILE_NAME)
    candidates.append(here.parents[2] / 'config' / PROFILE_NAME)
    return next((path for path in candidates if path.is_file()), None)


def profile_to_apply(environ: Mapping[str, str], working_directory: Path,
                     profile: Optional[Path]) -> Optional[Path]:
    """Return ``profile`` if the user has made no choice it would override, else None."""
    if profile is None or any(name in environ for name in USER_CHOICES):
        return None
    if environ.get('RMW_IMPLEMENTATION', '') not in FAST_DDS:
        return None
    if (working_directory / WORKING_DIRECTORY_PROFILE).exists():
        return None
    return profile


def apply_shipped_profile(environ: Optional[MutableMapping[str, str]] = None) -> Optional[str]:
    """
    Point ``FASTRTPS_DEFAULT_PROFILES_FILE`` at the shipped profile if the user chose none.

    Call it before ``rclpy.init``. Return the line the node logs once at start-up, or None
    when nothing was applied.
    """
    environ = os.environ if environ is None else environ
    profile = profile_to_apply(environ, Path.cwd(), shipped_profile())
    if profile is None:
        return None
    environ[PROFILE_VARIABLE] = str(profile)
    capacity = re.search(r'<port_queue_capacity>\s*(\d+)', profile.read_text())
    port = f'a shared-memory port of {capacity.group(1)} messages' if capacity else 'its port'
    return (f'Fast DDS profile {profile} ({port}, so that a flooded input does not drop '
            f'parameter requests); set {PROFILE_VARIABLE} to use your own')
