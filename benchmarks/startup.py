"""How long `lyapcert --help`, `--version` and `list` take from a fresh process, baseline against this checkout.

    python benchmarks/startup.py [--baseline REF] [--runs N]

Each run is a new process with a new, empty cache directory (a fresh install's first call), run in turn
baseline, new, baseline, new, ... The table gives the median wall seconds of each side, the ratio and each
side's exit status. The target is under 1 s for every command on this side.
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

from check_speed import ROOT, _baseline_env, _run

COMMANDS = (["--help"], ["--version"], ["list"])


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--baseline", default="34d701b", help="git ref of the baseline (default 34d701b)")
    parser.add_argument("--runs", type=int, default=7, help="runs of each command on each side (default 7)")
    args = parser.parse_args(argv)
    new = Path(sys.executable).parent / "lyapcert"
    with tempfile.TemporaryDirectory(prefix="lyapcert-startup-") as tmp:
        print(f"baseline {args.baseline}: installing into a worktree", flush=True)
        base = _baseline_env(args.baseline, Path(tmp))
        print(f"\n{'command':<22} {'baseline s':>11} {'new s':>8} {'ratio':>7}  exit (baseline, new)")
        for command in COMMANDS:
            seconds = {"baseline": [], "new": []}
            status = {}
            for run in range(args.runs):
                for side, lyapcert in (("baseline", base), ("new", new)):
                    cache = Path(tmp) / f"cache-{side}-{'-'.join(command)}-{run}"
                    elapsed, result = _run([str(lyapcert), *command], env={"LYAPCERT_CACHE_DIR": str(cache)})
                    seconds[side].append(elapsed)
                    status[side] = result.returncode
            b, n = statistics.median(seconds["baseline"]), statistics.median(seconds["new"])
            print(f"lyapcert {' '.join(command):<13} {b:11.2f} {n:8.2f} {b / n:6.1f}x  "
                  f"({status['baseline']}, {status['new']})")
        print(f"\nmedians of {args.runs} runs each, every run a fresh process with an empty cache directory")
        subprocess.run(["git", "-C", str(ROOT), "worktree", "remove", "--force", str(Path(tmp) / "baseline")],
                       capture_output=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
