"""Run ``rot-convert`` as ``python -m rot_convert``."""

import sys

from rot_convert.entry import run

sys.exit(run('rot_convert.cli.command', interrupted=130,
             message='rot-convert: error: interrupted'))
