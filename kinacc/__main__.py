"""``python -m kinacc``: the command line, as the ``kinacc`` script runs it."""

from .cli import main

main(prog_name="kinacc")
