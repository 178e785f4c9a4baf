"""Proofs on arms of your own: seconds per obligation, for the example arm's gain files and a UR5.

Run: python benchmarks/own_arm_proof.py [--ur5 path/to/ur5_robot.urdf] [--no-ur5]

The example arm's gain files are examples/arm3/*.toml (vobcde-known-robot, rigid-position-feedback,
elastic-motor-feedback and elastic-link-feedback); the UR5 (found in the example-robot-data package unless --ur5 names its URDF) gets
vobcde-known-robot with the gains and trajectory of tests/test_own_arm_tracking.py. Each set is verified in a
fresh process, in that process (--workers 1), with the on-disk cache bypassed, so nothing derived for one run is
reused.
"""

import argparse
import json
import shutil
import subprocess
import sys
import tempfile
import time
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))


def _ur5(path):
    if path:
        return Path(path)
    from importlib import metadata

    return Path(metadata.distribution("example-robot-data").locate_file(
        "cmeel.prefix/share/example-robot-data/robots/ur_description/urdf/ur5_robot.urdf"))


def run(gain_file: Path) -> tuple[float, dict]:
    proof = tomllib.loads(gain_file.read_text())["proof"]
    with tempfile.TemporaryDirectory() as directory:
        out = Path(directory) / "r.json"
        started = time.perf_counter()
        subprocess.run([sys.executable, "-m", "lyapcert", "verify", proof, "--gains", str(gain_file), "--workers", "1",
                        "--quiet", "--no-cache", "--json", str(out)], check=False, capture_output=True)
        seconds = time.perf_counter() - started
        body = json.loads(out.read_text())
    return seconds, {o["id"]: (o["verdict"], o["seconds"]) for o in body["obligations"]}


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--ur5", metavar="URDF")
    parser.add_argument("--no-ur5", action="store_true", help="only the example arm's sets")
    args = parser.parse_args()
    from test_own_arm_tracking import UR5_GAINS

    with tempfile.TemporaryDirectory() as directory:
        shutil.copy(_ur5(args.ur5), Path(directory) / "ur5_robot.urdf")
        ur5 = Path(directory) / "ur5.toml"
        ur5.write_text(UR5_GAINS)
        example = ROOT / "examples" / "arm3"
        arms = [(f"arm3, {proof}", example / f"{proof}.toml")
                for proof in ("vobcde-known-robot", "rigid-position-feedback", "elastic-motor-feedback",
                              "elastic-link-feedback")]
        if not args.no_ur5:
            arms.append(("UR5, vobcde-known-robot", ur5))
        print(f"{'arm, proof':<36} {'whole (s)':>10}  per obligation: verdict, seconds")
        for name, path in arms:
            seconds, results = run(path)
            parts = ", ".join(f"{k} {v} {s:.1f}" for k, (v, s) in results.items())
            print(f"{name:<36} {seconds:>10.1f}  {parts}", flush=True)


if __name__ == "__main__":
    main()
