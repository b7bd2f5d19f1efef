"""``python -m fracnet.bench``: see :mod:`fracnet.bench.cli`."""

import argparse
import sys

from fracnet.bench.cli import add_arguments, main

if __name__ == "__main__":
    parser = argparse.ArgumentParser(prog="python -m fracnet.bench")
    add_arguments(parser)
    sys.exit(main(parser.parse_args()))
