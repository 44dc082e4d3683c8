from glob import glob

from setuptools import find_packages, setup

package_name = 'rot_convert'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test', 'test.*']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        ('share/' + package_name + '/config', glob('config/*.yaml') + glob('config/*.xml')),
        # The command a user types also goes to bin/, which colcon's setup.bash puts on
        # PATH: `rot-convert ...` works once the workspace is sourced, without `ros2 run`.
        ('bin', ['scripts/rot-convert']),
    ],
    install_requires=['setuptools', 'numpy'],
    zip_safe=True,
    maintainer='rot_convert maintainers',
    maintainer_email='maintainers@rot-convert.dev',
    description='Orientation conversions with singularity diagnostics for ROS 2.',
    license='Apache-2.0',
    tests_require=['pytest'],
    # Plain scripts, not console_scripts entry points: the wrapper setuptools writes for an
    # entry point imports importlib.metadata and scans the installed distributions on every
    # start (BENCHMARKS.md, the node's start-up). Installed to lib/rot_convert
    # (setup.cfg), where ``ros2 run`` finds them.
    scripts=['scripts/converter', 'scripts/demo_source', 'scripts/lifecycle',
             'scripts/monitor', 'scripts/rot-convert'],
)
