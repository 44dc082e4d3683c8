"""
The fixtures of the tests that talk over DDS; their helpers are in the ``support`` package.

* ``ros_domain``: a ROS_DOMAIN_ID in 1..101 that no other test or benchmark on this machine
  holds (:class:`support.domain.DomainLock`) for the test's duration, set in the environment
  together with ``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST``.
* ``ros_context``: a private rclpy Context on that domain, without signal handlers, and
  ``ros_executor`` a SingleThreadedExecutor on it; both torn down after the test.
* ``ros_processes``: a :class:`support.ros.ProcessLauncher` for installed executables that
  kills whatever is left.

Every test that uses one of these fixtures (each needs ``ros_domain``), and every test under
``test/integration/``, is marked ``ros``: ``make test-fast`` leaves them out and runs the
ROS-free rest, the loop a developer runs after every change.
"""

import os
from pathlib import Path
from typing import Iterator, List

import pytest
from support.domain import DomainLock
from support.ros import ProcessLauncher

# No DDS traffic leaves the loopback interface, whatever the caller's environment says.
os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
os.environ.pop('ROS_STATIC_PEERS', None)


@pytest.fixture
def ros_domain(monkeypatch: pytest.MonkeyPatch) -> Iterator[int]:
    """Hold a free ROS domain id for this test and set it in the environment."""
    lock = DomainLock()
    monkeypatch.setenv('ROS_DOMAIN_ID', str(lock.domain_id))
    monkeypatch.setenv('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    try:
        yield lock.domain_id
    finally:
        lock.release()


def pytest_collection_modifyitems(config: pytest.Config, items: List[pytest.Item]) -> None:
    """Mark ``ros`` the tests that use DDS or run the installed executables over it."""
    integration = Path(__file__).resolve().parent / 'integration'
    for item in items:
        if 'ros_domain' in getattr(item, 'fixturenames', ()) or integration in Path(
                item.path).parents:
            item.add_marker(pytest.mark.ros)


# --- in-process rclpy ------------------------------------------------------------------------

@pytest.fixture
def ros_context(ros_domain: int) -> Iterator[object]:
    """Yield a private, initialised rclpy Context on the test's domain."""
    import rclpy
    from rclpy.context import Context
    from rclpy.signals import SignalHandlerOptions

    context = Context()
    rclpy.init(context=context, domain_id=ros_domain,
               signal_handler_options=SignalHandlerOptions.NO)
    try:
        yield context
    finally:
        rclpy.try_shutdown(context=context)


@pytest.fixture
def ros_executor(ros_context: object) -> Iterator[object]:
    """Yield a SingleThreadedExecutor on the private context; its nodes are destroyed after."""
    from rclpy.executors import SingleThreadedExecutor

    executor = SingleThreadedExecutor(context=ros_context)
    try:
        yield executor
    finally:
        for node in list(executor.get_nodes()):
            executor.remove_node(node)
            node.destroy_node()
        executor.shutdown(timeout_sec=1.0)


@pytest.fixture
def ros_processes(ros_domain: int, tmp_path: Path) -> Iterator[ProcessLauncher]:
    """Yield a ProcessLauncher on the test's domain; nothing it started survives the test."""
    launcher = ProcessLauncher(ros_domain, tmp_path)
    try:
        yield launcher
    finally:
        launcher.cleanup()
