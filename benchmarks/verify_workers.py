"""`lyapcert verify` in one process against its default pool, side by side on this machine.

    python benchmarks/verify_workers.py [--repeats N] [SET ...]

SET is a shipped gain set (``pfp-theorem.ga``; default: the six below). For every repeat, each set is
verified with ``--workers 1`` (in this process) and with the default (a local cluster sized to the cores,
started only when this machine's timings say a split pays), alternating which goes first. Both share one
warm cache directory, so both read the same timings, links and gain-independent work; a warm-up run per set
in each mode records them (the default then knows how long the set takes here and split, and takes the faster). The table gives the median wall seconds of each side, the ratio, where the default
ran, and whether both sides gave the same verdicts, margins and witnesses (they must).
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
SETS = ["pfp-theorem.ga", "vobcde.paper", "ecf-separation.paper", "elastic-link-feedback.refuted",
        "rigid-position-feedback.refuted", "pfp-candidate.ga"]


def _verify(name: str, workers: int | None, out: Path, env: dict) -> tuple[float, str]:
    proof = name.rsplit(".", 1)[0]
    cmd = [sys.executable, "-m", "lyapcert", "verify", proof, "--gains", str(ROOT / "proofs" / "gains" / f"{name}.toml"),
           "--json", str(out)] + ([] if workers is None else ["--workers", str(workers)])
    started = time.perf_counter()
    done = subprocess.run(cmd, capture_output=True, text=True, env=env)
    seconds = time.perf_counter() - started
    if done.returncode not in (0, 1, 3):
        raise SystemExit(f"{' '.join(cmd)} failed ({done.returncode}):\n{done.stderr[-2000:]}")
    where = "split" if ", split into " in done.stdout else "in process"
    return seconds, where


def _evidence(path: Path) -> list:
    body = json.loads(path.read_text())
    return [(o["id"], o["verdict"], o["margin"], json.dumps(o["witness"], sort_keys=True)) for o in body["obligations"]]


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("sets", nargs="*", default=SETS, metavar="SET")
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory(prefix="lyapcert-verify-bench-") as work:
        work = Path(work)
        env = {**os.environ, "LYAPCERT_CACHE_DIR": str(work / "cache")}
        print(f"{'gain set':34} {'--workers 1':>12} {'default':>9} {'ratio':>6}  default ran  same evidence")
        for name in args.sets:
            _verify(name, 1, work / "warm.json", env)  # records this machine's timings and links
            _verify(name, None, work / "warm.json", env)  # and, where the estimate splits, the split's time
            times = {1: [], None: []}
            wheres = set()
            for repeat in range(args.repeats):
                for workers in ((1, None) if repeat % 2 == 0 else (None, 1)):
                    seconds, where = _verify(name, workers, work / f"{workers}.json", env)
                    times[workers].append(seconds)
                    if workers is None:
                        wheres.add(where)
            same = _evidence(work / "1.json") == _evidence(work / "None.json")
            here, default = statistics.median(times[1]), statistics.median(times[None])
            print(f"{name:34} {here:11.1f}s {default:8.1f}s {here / default:6.2f}  {'/'.join(sorted(wheres)):11}  "
                  f"{'yes' if same else 'NO'}", flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
