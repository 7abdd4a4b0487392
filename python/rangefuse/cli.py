"""The ``rangefuse`` command (also ``python -m rangefuse``)."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence

from . import __version__


def _demo(args: argparse.Namespace) -> int:
    from . import demo

    result = demo.run()
    print(demo.format_table(result))
    try:
        written = demo.write_outputs(result, args.out)
    except OSError as error:
        print(f"rangefuse demo: cannot write to --out {args.out!r}: {error.strerror}", file=sys.stderr)
        return 2
    for path in written:
        print(f"wrote {path}")
    if len(written) == 1:
        print("bev.png skipped: pip install 'rangefuse[plot]' for matplotlib")
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="rangefuse", description=__doc__)
    parser.add_argument("--version", action="version", version=f"rangefuse {__version__}")
    commands = parser.add_subparsers(dest="command", required=True)
    demo = commands.add_parser("demo", help="range and locate people in a built-in synthetic scene")
    demo.add_argument("--out", default="rangefuse-demo", help="output folder (default: %(default)s)")
    demo.set_defaults(run=_demo)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    return args.run(args)
