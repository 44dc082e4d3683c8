"""Run ``rot-convert`` as ``python -m rot_convert``."""

from rot_convert.cli.command import main

main()
