"""
Run the converter node on its typed path: the previous converter, for side-by-side figures.

``ConverterNode(typed=True)`` subscribes to message objects, converts them through
:mod:`rot_convert.messages` and publishes output messages (no raw CDR). Same command line as
the installed ``converter``; the benchmark's ``converter`` system runs this.
"""

import sys

from rot_convert.converter import ConverterNode
from rot_convert.params import check_command_line
from rot_convert.params import ConfigurationError
from rot_convert.runtime import spin_node


def main() -> None:
    """Spin the typed-path converter until SIGINT or SIGTERM."""
    try:
        warnings = check_command_line(sys.argv)
        spin_node(lambda: ConverterNode(start_up_warnings=warnings, typed=True), sys.argv)
    except ConfigurationError as error:
        print(f'typed converter: invalid parameter {error}', file=sys.stderr)
        sys.exit(2)


if __name__ == '__main__':
    main()
