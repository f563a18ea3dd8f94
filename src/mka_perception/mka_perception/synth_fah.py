"""``mka-synth-fah``: write a synthetic FAH-format dataset (deterministic from a seed)."""
from __future__ import annotations

import argparse
import json
import sys
from dataclasses import replace
from pathlib import Path

from .synthetic.fah_writer import SynthConfig, generate
from .synthetic.render import SceneConfig
from .synthetic.tool_templates import DEFAULT_PAIRS


def main(argv: list[str] | None = None) -> int:
    defaults = SynthConfig()
    parser = argparse.ArgumentParser(prog="mka-synth-fah", description=__doc__)
    parser.add_argument("out", type=Path, help="dataset root to write (gets Seen/trainset, Seen/testset)")
    parser.add_argument("--seed", type=int, default=defaults.seed)
    parser.add_argument("--pairs", nargs="+", default=list(DEFAULT_PAIRS),
                        help="<affordance>_<tool> tasks to generate")
    parser.add_argument("--train-ego", type=int, default=defaults.train_ego, help="ego train images per pair")
    parser.add_argument("--train-exo", type=int, default=defaults.train_exo, help="exo train images per pair")
    parser.add_argument("--test-ego", type=int, default=defaults.test_ego, help="ego test images (+GT) per pair")
    parser.add_argument("--size", type=int, default=SceneConfig().size, help="image side in pixels")
    args = parser.parse_args(argv)
    config = replace(defaults, seed=args.seed, pairs=tuple(args.pairs), train_ego=args.train_ego,
                     train_exo=args.train_exo, test_ego=args.test_ego,
                     scene=replace(defaults.scene, size=args.size))
    try:
        counts = generate(args.out, config)
    except (KeyError, ValueError) as error:
        print(f"mka-synth-fah: {error}", file=sys.stderr)
        return 2
    print(json.dumps({"root": str(args.out), **counts}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
