"""Re-derive every shipped result offline and count what recheck re-derived, what it could not, and why.

    python benchmarks/recheck_all.py                 # runs `lyapcert check --json` first (about 10 minutes)
    python benchmarks/recheck_all.py --json-dir DIR  # the results of an earlier `lyapcert check --json DIR`

Each result is rechecked in its own `lyapcert recheck` process (a fresh process, as a reviewer runs it), so no
value computed for one result is reused for another.
"""

from __future__ import annotations

import argparse
import collections
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

LYAPCERT = [sys.executable, "-m", "lyapcert.cli"]
SUMMARY = re.compile(r"(\d+) proved/refuted verdict\(s\) re-derived offline .* in ([\d.]+) s, "
                     r"(\d+) verdict\(s\) not re-checkable offline, (\d+) failure\(s\)")
NOT_OFFLINE = re.compile(r"^not re-checkable offline: (\S+) (\S+) \((.*)\)$")


def _kind(reason: str) -> str:
    if reason.startswith("needs"):
        return "simulation"
    if reason.startswith("rests on"):
        return "premise not re-derived"
    if "carries no exact evidence" in reason:
        return "holds-numerically / inconclusive with nothing exact"
    return reason.split(":")[0]


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json-dir", type=Path, help="results of an earlier `lyapcert check --json DIR`")
    args = parser.parse_args(argv)
    directory = args.json_dir
    if directory is None:
        directory = Path(tempfile.mkdtemp(prefix="lyapcert-results-"))
        print(f"running lyapcert check --json {directory} ...", flush=True)
        subprocess.run(LYAPCERT + ["check", "--no-cache", "--json", str(directory)], check=False,
                       stdout=subprocess.DEVNULL)
    files = sorted(directory.glob("*.json"))
    if not files:
        print(f"no results in {directory}", file=sys.stderr)
        return 2
    totals, reasons, failed = collections.Counter(), collections.Counter(), []
    started = time.perf_counter()
    print(f"{'result':55s} {'re-derived':>10s} {'not offline':>11s} {'failures':>8s} {'seconds':>8s}")
    for path in files:
        t0 = time.perf_counter()
        run = subprocess.run(LYAPCERT + ["recheck", str(path)], capture_output=True, text=True)
        seconds = time.perf_counter() - t0
        match = SUMMARY.search(run.stdout)
        if match is None:
            print(f"{path.stem:55s} recheck gave no summary (exit {run.returncode}): {run.stderr.strip()[:200]}")
            failed.append(path.stem)
            continue
        rederived, offline, failures = int(match[1]), int(match[3]), int(match[4])
        for line in run.stdout.splitlines():
            found = NOT_OFFLINE.match(line)
            if found:
                reasons[_kind(found[3])] += 1
        totals.update({"results": 1, "re-derived": rederived, "not offline": offline, "failures": failures})
        if failures or run.returncode:
            failed.append(path.stem)
        print(f"{path.stem:55s} {rederived:10d} {offline:11d} {failures:8d} {seconds:8.1f}", flush=True)
    print(f"\n{totals['results']} results: {totals['re-derived']} proved/refuted verdicts re-derived offline, "
          f"{totals['not offline']} not re-checkable offline, {totals['failures']} failures, "
          f"{time.perf_counter() - started:.0f} s")
    for reason, count in reasons.most_common():
        print(f"  not re-checkable offline, {reason}: {count}")
    if failed:
        print("FAILED: " + ", ".join(failed))
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
