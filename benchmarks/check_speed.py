"""`lyapcert check` of a baseline commit and of this checkout, side by side on this machine.

    python benchmarks/check_speed.py [--baseline REF] [--proof ID ...] [--workers N] [--skip-baseline DIR]
    python benchmarks/check_speed.py --whole [--baseline REF]

The baseline is checked out into a temporary git worktree with a virtual environment of its own
(``pip install -e``; the packages come from pip's cache after the first time). Both sides run
``lyapcert check --proof P --json DIR`` for every proof, one after the other, each with a cold cache of its
own; this checkout then runs the same checks once more with the cache warm. The table gives the wall
seconds per proof, the ratio baseline / new, and whether every obligation's verdict is the same on both
sides (it must be). ``--skip-baseline DIR`` reuses the JSON results and times of an earlier baseline run
saved in DIR (``baseline-times.json`` beside them). Quote ratios, not seconds: the machine is shared.

``--whole`` times the main job as a user runs it instead: ``lyapcert check`` of every shipped set, each side
with its own default execution (one process, or one worker per core) and a cold cache of its own, baseline
first, then this checkout, then this checkout again with the cache warm.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
DEFAULT_BASELINE = "34d701b"  # main before the speed work of issue 13


def _run(cmd, env=None, cwd=None) -> tuple[float, subprocess.CompletedProcess]:
    started = time.perf_counter()
    result = subprocess.run(cmd, capture_output=True, text=True, env={**os.environ, **(env or {})}, cwd=cwd)
    return time.perf_counter() - started, result


def _baseline_env(ref: str, work: Path) -> Path:
    tree = work / "baseline"
    subprocess.run(["git", "-C", str(ROOT), "worktree", "add", "--detach", str(tree), ref], check=True,
                   capture_output=True)
    subprocess.run([sys.executable, "-m", "venv", str(tree / ".venv")], check=True)
    subprocess.run([str(tree / ".venv" / "bin" / "pip"), "install", "-q", "-e", str(tree)], check=True,
                   capture_output=True)
    return tree / ".venv" / "bin" / "lyapcert"


def _proofs(lyapcert: Path) -> list[str]:
    out = subprocess.run([str(lyapcert), "list"], capture_output=True, text=True, check=True).stdout
    return [line.split(":")[0] for line in out.splitlines() if line and not line.startswith(" ")]


def _verdicts(directory: Path) -> dict:
    return {p.stem: {o["id"]: o["verdict"] for o in json.loads(p.read_text())["obligations"]}
            for p in directory.glob("*.json") if p.name != "baseline-times.json"}


def _check_each(lyapcert: Path, proofs, out: Path, extra, env) -> dict:
    times = {}
    for proof in proofs:
        seconds, result = _run([str(lyapcert), "check", "--proof", proof, "--json", str(out), *extra], env=env)
        if result.returncode not in (0, 1):
            sys.exit(f"{lyapcert} check --proof {proof} failed ({result.returncode}): {result.stderr[-2000:]}")
        times[proof] = seconds
        print(f"  {proof:<28} {seconds:8.1f} s", flush=True)
    return times


def _whole(args, new: Path) -> int:
    with tempfile.TemporaryDirectory(prefix="lyapcert-bench-") as tmp:
        work = Path(args.keep) if args.keep else Path(tmp)
        work.mkdir(parents=True, exist_ok=True)
        print(f"baseline {args.baseline}: installing into a worktree", flush=True)
        base_bin = _baseline_env(args.baseline, Path(tmp))
        sides = {}
        for name, lyapcert in (("baseline", base_bin), ("new", new)):
            out = work / f"{name}-json"
            print(f"{name}: lyapcert check (every shipped set, cold cache)", flush=True)
            seconds, result = _run([str(lyapcert), "check", "--json", str(out)],
                                   env={"LYAPCERT_CACHE_DIR": str(Path(tmp) / f"cache-{name}")})
            if result.returncode not in (0, 1):
                sys.exit(f"{lyapcert} check failed ({result.returncode}): {result.stderr[-2000:]}")
            where = next((line for line in result.stderr.splitlines() if "checking" in line), "")
            sides[name] = (seconds, _verdicts(out), where.split("(")[-1].rstrip(")") if "(" in where else "")
            print(f"  {seconds:8.1f} s  {sides[name][2]}", flush=True)
        warm, _ = _run([str(new), "check"], env={"LYAPCERT_CACHE_DIR": str(Path(tmp) / "cache-new")})
        (tb, vb, wb), (tn, vn, wn) = sides["baseline"], sides["new"]
        common = sorted(set(vb) & set(vn))
        mismatched = [k for k in common if vb[k] != vn[k]]
        checks = sum(len(v) for v in vn.values())
        print(f"\n{'whole check':<28} {'baseline s':>11} {'new s':>9} {'ratio':>7}  verdicts")
        print(f"{'cold cache':<28} {tb:11.1f} {tn:9.1f} {tb / tn:6.1f}x  "
              f"{'identical' if not mismatched else 'DIFFERENT: ' + ', '.join(mismatched)} "
              f"on the {len(common)} sets both sides ship ({checks} obligation checks on this side)")
        for side, only in (("baseline", sorted(set(vb) - set(vn))), ("this checkout", sorted(set(vn) - set(vb)))):
            if only:
                print(f"  only {side} ships: {', '.join(only)}")
        for k in mismatched:
            changed = sorted(o for o in set(vb[k]) | set(vn[k]) if vb[k].get(o) != vn[k].get(o))
            print(f"  {k}: " + "; ".join(f"{o} {vb[k].get(o, '-')} -> {vn[k].get(o, '-')}" for o in changed))
        print(f"{'new again, warm cache':<28} {'':>11} {warm:9.1f} {tb / warm:6.1f}x")
        print(f"baseline ran {wb or 'in its default mode'}; this checkout ran {wn or 'in its default mode'}")
        if args.keep:
            print(f"\nresults kept in {work}")
        subprocess.run(["git", "-C", str(ROOT), "worktree", "remove", "--force", str(Path(tmp) / "baseline")],
                       capture_output=True)
    return 0 if not mismatched else 1


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--baseline", default=DEFAULT_BASELINE, help=f"git ref of the baseline (default {DEFAULT_BASELINE})")
    parser.add_argument("--proof", action="append", help="only these proofs (repeatable)")
    parser.add_argument("--workers", type=int, help="--workers for this checkout's check (default: its own)")
    parser.add_argument("--skip-baseline", metavar="DIR", help="reuse an earlier baseline run's results in DIR")
    parser.add_argument("--keep", metavar="DIR", help="keep both sides' JSON results in DIR")
    parser.add_argument("--whole", action="store_true", help="time the whole check on both sides, as a user runs it")
    args = parser.parse_args(argv)
    new = Path(sys.executable).parent / "lyapcert"
    if args.whole:
        return _whole(args, new)
    proofs = args.proof or _proofs(new)
    extra = ["--workers", str(args.workers)] if args.workers else []
    with tempfile.TemporaryDirectory(prefix="lyapcert-bench-") as tmp:
        work = Path(args.keep) if args.keep else Path(tmp)
        work.mkdir(parents=True, exist_ok=True)
        if args.skip_baseline:
            base_out = Path(args.skip_baseline)
            base_times = json.loads((base_out / "baseline-times.json").read_text())
        else:
            print(f"baseline {args.baseline}: installing into a worktree", flush=True)
            base_bin = _baseline_env(args.baseline, Path(tmp))
            base_out = work / "baseline-json"
            print("baseline: lyapcert check, proof by proof", flush=True)
            base_times = _check_each(base_bin, proofs, base_out, [], {"LYAPCERT_CACHE_DIR": str(Path(tmp) / "c0")})
            (base_out / "baseline-times.json").write_text(json.dumps(base_times, indent=1))
        new_out = work / "new-json"
        cache_dir = str(Path(tmp) / "c1")
        print("this checkout: lyapcert check, proof by proof, cold cache", flush=True)
        new_times = _check_each(new, proofs, new_out, extra, {"LYAPCERT_CACHE_DIR": cache_dir})
        print("this checkout: the same checks again, warm cache", flush=True)
        if args.proof:
            warm, _ = _run([str(new), "check", *[a for p in proofs for a in ("--proof", p)], *extra],
                           env={"LYAPCERT_CACHE_DIR": cache_dir})
        else:
            warm, _ = _run([str(new), "check", *extra], env={"LYAPCERT_CACHE_DIR": cache_dir})
        base_v, new_v = _verdicts(base_out), _verdicts(new_out)
        print(f"\n{'proof':<28} {'baseline s':>11} {'new s':>9} {'ratio':>7}  verdicts")
        for proof in proofs:
            sets = [k for k in base_v if k.startswith(proof + ".")]
            same = all(base_v[k] == new_v.get(k) for k in sets) and len(sets) == len(
                [k for k in new_v if k.startswith(proof + ".")])
            print(f"{proof:<28} {base_times[proof]:11.1f} {new_times[proof]:9.1f} "
                  f"{base_times[proof] / new_times[proof]:6.1f}x  {'identical' if same else 'DIFFERENT'}")
        total_b, total_n = sum(base_times[p] for p in proofs), sum(new_times[p] for p in proofs)
        mismatched = sorted(k for k in base_v if base_v[k] != new_v.get(k))
        print(f"{'all, proof by proof':<28} {total_b:11.1f} {total_n:9.1f} {total_b / total_n:6.1f}x  "
              f"{'identical' if not mismatched else 'DIFFERENT: ' + ', '.join(mismatched)}")
        print(f"{'the same, warm cache':<28} {'':>11} {warm:9.1f} {total_b / warm:6.1f}x")
        if args.keep:
            print(f"\nresults kept in {work}")
        if not args.skip_baseline:
            subprocess.run(["git", "-C", str(ROOT), "worktree", "remove", "--force", str(Path(tmp) / "baseline")],
                           capture_output=True)
    return 0 if not mismatched else 1


if __name__ == "__main__":
    sys.exit(main())
