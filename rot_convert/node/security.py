"""
DDS security as ROS applies it, and the one line a node ends with when it cannot have it.

* :func:`security_mode`: whether DDS security is off, enforced or permissive, as rcl reads
  it from the environment and the ``--enclave`` argument (:class:`SecurityMode`, described
  in the start-up log and ``/diagnostics``);
* :func:`security_error_line` and :func:`exit_if_security_unavailable`: when security was
  requested and the middleware cannot provide it (the Fast DDS of the PyPI wheels is built
  without it), one line on stderr and exit status 2, never a traceback.

Nothing here imports rclpy: :func:`rot_convert.node.runtime.spin_node` hands the error in.
"""

import os
from pathlib import Path
import sys
from typing import List, Mapping, NamedTuple, Optional

from rot_convert.node.command_line import split_ros_arguments

#: What rcl reads to decide on DDS security (rcl/security.h).
SECURITY_VARIABLES = ('ROS_SECURITY_ENABLE', 'ROS_SECURITY_STRATEGY', 'ROS_SECURITY_KEYSTORE',
                      'ROS_SECURITY_ENCLAVE_OVERRIDE')


class SecurityMode(NamedTuple):
    """DDS security as ROS will apply it: ``mode`` off, enforce or permissive."""

    mode: str
    enclave: str
    secure_root: Optional[Path]     # keystore/enclaves/<enclave> if that directory exists

    def describe(self) -> str:
        """Describe the mode in one line (the start-up log and ``/diagnostics``)."""
        if self.mode == 'off':
            return 'off (ROS_SECURITY_ENABLE is not true): unsecured'
        if self.secure_root is not None:
            return f'{self.mode}: enclave {self.enclave} from {self.secure_root}'
        if self.mode == 'enforce':
            return f'enforce: no enclave {self.enclave} found, the node cannot start'
        return (f'permissive: no enclave {self.enclave} found in ROS_SECURITY_KEYSTORE, '
                'running UNSECURED')


def enclave_from_args(args: Optional[List[str]]) -> Optional[str]:
    """Return the ``--enclave`` (``-e``) value of the ``--ros-args`` part of ``args``."""
    enclave = None
    _, tokens = split_ros_arguments(args or ())
    for index, token in enumerate(tokens):
        if token in ('--enclave', '-e') and index + 1 < len(tokens):
            enclave = tokens[index + 1]
        elif token.startswith('--enclave='):
            enclave = token.split('=', 1)[1]
    return enclave


def security_mode(args: Optional[List[str]] = None,
                  environ: Optional[Mapping[str, str]] = None) -> SecurityMode:
    """
    Return DDS security as rcl decides it from the environment and ``args``.

    Security is on only for ``ROS_SECURITY_ENABLE=true``. ``ROS_SECURITY_STRATEGY=Enforce``
    refuses to start without the enclave's directory
    ``$ROS_SECURITY_KEYSTORE/enclaves/<enclave>``; any other strategy (Permissive, the
    default) runs unsecured without it, silently. ``ROS_SECURITY_ENCLAVE_OVERRIDE`` wins
    over ``--enclave``, whose default is ``/``. ``args`` defaults to ``sys.argv``.
    """
    env = os.environ if environ is None else environ
    enclave = (env.get('ROS_SECURITY_ENCLAVE_OVERRIDE')
               or enclave_from_args(sys.argv if args is None else args) or '/')
    if env.get('ROS_SECURITY_ENABLE') != 'true':
        return SecurityMode('off', enclave, None)
    mode = 'enforce' if env.get('ROS_SECURITY_STRATEGY') == 'Enforce' else 'permissive'
    keystore = env.get('ROS_SECURITY_KEYSTORE')
    root = None
    if keystore:
        candidate = Path(keystore) / 'enclaves' / enclave.lstrip('/')
        root = candidate if candidate.is_dir() else None
    return SecurityMode(mode, enclave, root)


def security_error_line(error: Exception, args: Optional[List[str]] = None,
                        program: Optional[str] = None) -> Optional[str]:
    """
    Return the one-line error for an rclpy start-up failure caused by DDS security, or None.

    None when security was not requested (``error`` is then not about security).
    """
    mode = security_mode(args)
    if mode.mode == 'off':
        return None
    name = program or Path(sys.argv[0]).name or 'node'
    prefix = f'rot_convert {name}: error: '
    if 'security libraries' in str(error):
        return (prefix + 'ROS_SECURITY_ENABLE=true but this ROS middleware (Fast DDS from the '
                'PyPI wheels) has no DDS security; unset ROS_SECURITY_ENABLE or use a ROS 2 '
                'build with security (sros2)')
    if mode.mode == 'enforce' and mode.secure_root is None:
        keystore = os.environ.get('ROS_SECURITY_KEYSTORE') or 'unset'
        return (prefix + f'ROS_SECURITY_STRATEGY=Enforce but no enclave {mode.enclave} in '
                f'ROS_SECURITY_KEYSTORE ({keystore}); create it with sros2 on a ROS 2 build '
                'with security (the Fast DDS of the PyPI wheels has none), or unset '
                'ROS_SECURITY_ENABLE')
    detail = str(error).splitlines()[0] if str(error) else type(error).__name__
    return (prefix + f'ROS_SECURITY_ENABLE=true and the middleware failed to set up DDS '
            f'security ({detail}); check the enclave {mode.enclave} with sros2, or unset '
            'ROS_SECURITY_ENABLE')


def exit_if_security_unavailable(error: Exception, args: Optional[List[str]] = None) -> None:
    """Print the security error line and exit with status 2 if ``error`` is one."""
    line = security_error_line(error, sys.argv if args is None else args)
    if line is not None:
        print(line, file=sys.stderr, flush=True)
        sys.exit(2)
