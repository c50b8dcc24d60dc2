"""``python -m gear_env.figures [--out DIR]``: write every figure of the paper as PNG.

Also installed as the console script ``gear-env-figures``.  Prints each path
written and a one-line summary of the passive drop test's metrics.
"""

import argparse
from pathlib import Path

from gear_env import units
from gear_env.figures import strut, write_all


def main(argv: list[str] | None = None) -> int:
    """Write all figures into ``--out`` (default ``figures/``) and print their paths and the drop-test summary."""
    parser = argparse.ArgumentParser(prog="gear-env-figures", description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("figures"), help="output directory (default: figures/)")
    args = parser.parse_args(argv)
    for path in write_all(args.out):
        print(path)
    m = strut.drop_trajectory().metrics
    print(
        f"drop test (10 ft/s, no lift, fixed orifice, {strut.DROP_DURATION:g} s): "
        f"peak ground force {m['peak_ground_force_W']:.2f} W ({m['ideal_ratio']:.2f} x ideal "
        f"{m['ideal_peak_force'] / m['weight']:.2f} W), max stroke {units.to_in(m['max_stroke']):.2f} in, "
        f"efficiency {m['efficiency']:.2f}"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
