"""The pingpong command line: ``python -m pingpong demo`` (the README's main job)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from pingpong import demo


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="pingpong", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)
    d = sub.add_parser("demo", help="run the main job: a simulated match of real incoming balls per strategy, then prediction; summary and plots")
    d.add_argument("--states", type=Path, default=None, help="DeepMind state JSON (default: data/deepmind/rallies-1000.json)")
    d.add_argument("--limit", type=int, default=300, help="number of states (default 300)")
    d.add_argument("--seed", type=int, default=0, help="seed of the trials and of the prediction noise (default 0)")
    d.add_argument("--out", type=Path, default=Path("out"), help="folder for the PNGs")
    args = parser.parse_args(argv)
    if args.command == "demo":
        if args.limit <= 0:
            parser.error("--limit must be > 0")
        if args.seed < 0:
            parser.error("--seed must be >= 0")
        return demo.run(args.states, args.limit, args.seed, args.out)
    return 2


if __name__ == "__main__":
    sys.exit(main())
