"""
A Ctrl-C's cleanup waits for rclpy's own shutdown of the context before it destroys the node.

rclpy 7.1.6 handles SIGINT twice: Python raises KeyboardInterrupt in the main thread, and
rclpy's signal thread shuts the context down at the same time. A node destroyed, or a
context shut down, while that thread is at work made the installed executables end with
"rcl_shutdown already called" (exit 1) now and then, under load.
:func:`rot_convert.node.runtime.spin_node` orders the two. Here a script plays both halves,
the second 50 ms late so that a cleanup that does not wait is caught every time, and the
node records whether the context was still up when it was destroyed. It runs in its own
process, since spin_node installs signal handlers in the process that calls it.
"""

from pathlib import Path
import subprocess
import sys

from support.ros import ros_env

SCRIPT = '''
import sys
import threading
import time

import rclpy
from rclpy.node import Node
from rot_convert.node import runtime

seen = []


class Interrupted(Node):
    """Raise the main thread's half of a SIGINT from a timer; destroy records rclpy.ok()."""

    def __init__(self):
        super().__init__('interrupted')
        self.create_timer(0.002, self.tick)

    def tick(self):
        context = rclpy.get_default_context()
        # rclpy's signal thread shuts the context down a little later.
        threading.Timer(0.05, context.shutdown).start()
        raise KeyboardInterrupt

    def destroy_node(self):
        seen.append(rclpy.ok())
        super().destroy_node()


for _ in range(int(sys.argv[1])):
    start = time.monotonic()
    runtime.spin_node(Interrupted)
    print(f'destroyed with the context up: {seen[-1]}; '
          f'{time.monotonic() - start:.3f} s', flush=True)
print('rounds', len(seen), flush=True)
'''


def test_the_cleanup_after_ctrl_c_waits_for_the_shutdown_of_the_context(
        ros_domain: int, tmp_path: Path) -> None:
    script = tmp_path / 'interrupted.py'
    script.write_text(SCRIPT)
    result = subprocess.run([sys.executable, str(script), '3'], env=ros_env(ros_domain),
                            capture_output=True, text=True, timeout=60)
    assert result.returncode == 0, result.stdout + result.stderr
    assert 'Traceback' not in result.stderr, result.stderr
    lines = result.stdout.splitlines()
    assert lines[-1] == 'rounds 3', result.stdout
    for line in lines[:-1]:
        # Destroyed once the context was down, after about the 50 ms the shutdown took,
        # well inside the bound of the wait.
        assert line.startswith('destroyed with the context up: False; '), result.stdout
        assert float(line.split('; ')[1].split()[0]) < 1.5, result.stdout
