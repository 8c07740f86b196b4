"""What OpenMP's wait policy costs when two Snakemake runs share the cores, as the test
suite's two worker processes do (tests/conftest.py sets OMP_WAIT_POLICY=PASSIVE).

Usage: .venv/bin/python benchmarks/bench_wait_policy.py [--rounds N] [--scratch DIR]

Each round runs, for the default policy and then for PASSIVE, two smoke-config runs from
empty at once (`snakemake --cores 2` each, in fresh working directories under DIR), and
prints the wall time until both finished and their summed user and system CPU seconds.
The rounds alternate the two policies so that the host's drift falls on both. Last, it
checks that the two policies wrote the same files, byte for byte (logs and benchmarks
aside, as `compare_runs.py` leaves them).
"""

from __future__ import annotations

import argparse
import importlib.util
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
SNAKEMAKE = Path(sys.executable).with_name("snakemake")
POLICIES = {"default": None, "passive": "PASSIVE"}


def start_smoke_run(workdir: Path, policy: str | None) -> subprocess.Popen:
    shutil.rmtree(workdir, ignore_errors=True)
    workdir.mkdir(parents=True)
    (workdir / "resources").symlink_to(REPO / "resources")
    shutil.copy(REPO / "tests/smoke/config.yaml", workdir / "config.yaml")
    env = {key: value for key, value in os.environ.items() if key != "OMP_WAIT_POLICY"}
    env["PYTHONHASHSEED"] = "0"
    if policy is not None:
        env["OMP_WAIT_POLICY"] = policy
    command = [str(SNAKEMAKE), "--snakefile", str(REPO / "Snakefile"), "--directory", str(workdir)]
    command += ["--configfile", str(workdir / "config.yaml"), "--cores", "2"]
    return subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=env)


def two_runs_at_once(scratch: Path, name: str, policy: str | None) -> tuple[float, float, float]:
    """(wall seconds until both finished, user CPU seconds, system CPU seconds)."""
    start = time.perf_counter()
    processes = [start_smoke_run(scratch / f"{name}.{index}", policy) for index in (1, 2)]
    user = system = 0.0
    for process in processes:
        _, status, usage = os.wait4(process.pid, 0)
        process.returncode = os.waitstatus_to_exitcode(status)
        if process.returncode != 0:
            sys.exit(f"snakemake failed ({process.returncode}) in {scratch / name}.*: rerun it there to see why")
        user, system = user + usage.ru_utime, system + usage.ru_stime
    return time.perf_counter() - start, user, system


def same_files(first: Path, second: Path) -> tuple[int, list[str]]:
    """(number of output files, those that differ), as `compare_runs.py` counts them."""
    spec = importlib.util.spec_from_file_location("compare_runs", REPO / "benchmarks/compare_runs.py")
    compare_runs = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(compare_runs)
    files, others = compare_runs.output_files(first), compare_runs.output_files(second)
    if set(files) != set(others):
        sys.exit(f"{first} and {second} wrote different files: {sorted(set(files) ^ set(others))}")
    return len(files), [name for name, path in files.items() if path.read_bytes() != others[name].read_bytes()]


def main(argv: list[str]) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=2)
    parser.add_argument("--scratch", type=Path, default=Path("/tmp/vpce_wait_policy"))
    args = parser.parse_args(argv)
    print("round  policy   both done (s)  user CPU (s)  system CPU (s)")
    for round_number in range(1, args.rounds + 1):
        for name, policy in POLICIES.items():
            wall, user, system = two_runs_at_once(args.scratch, name, policy)
            print(f"{round_number:>5}  {name:<7}  {wall:>13.1f}  {user:>12.1f}  {system:>14.1f}", flush=True)
    count, different = same_files(args.scratch / "default.1", args.scratch / "passive.1")
    listed = f": {different}" if different else ""
    print(f"{count - len(different)} of {count} files byte-identical between the policies{listed}")


if __name__ == "__main__":
    main(sys.argv[1:])
