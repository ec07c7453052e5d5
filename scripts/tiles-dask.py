#!/usr/bin/env python3
"""Build a protrude tileset on a Dask cluster: each shard one task, then the merge.

    scripts/tiles-dask.py SOURCE... --out FILE.pmtiles --shards N [--scheduler ADDRESS]

Each task runs `protrude tiles build SOURCE... --shard I/N` on a worker, writing its
part into --parts (shared storage on a real cluster: every worker and the merge must
see the same path, and so must the sources). A last task runs `protrude tiles merge`
on the parts. The archive is byte-identical to one `protrude tiles build`.

With no --scheduler, a LocalCluster of --workers processes starts on this machine.
Options after `--` go to every `tiles build` (e.g. `-- --city-km 32 --quality 85`).
The protrude binary is --binary, else target/release/protrude beside this script,
else `protrude` on PATH; on a cluster it must exist at that path on every worker.
"""

import argparse
import json
import os
import shutil
import subprocess
import sys
import time


def find_binary(given):
    if given:
        return os.path.abspath(given)
    here = os.path.dirname(os.path.abspath(__file__))
    for profile in ("release", "debug"):
        candidate = os.path.join(here, "..", "target", profile, "protrude")
        if os.path.exists(candidate):
            return os.path.abspath(candidate)
    found = shutil.which("protrude")
    if not found:
        sys.exit("tiles-dask: no protrude binary; build it (cargo build --release) or pass --binary")
    return found


def run(command):
    """Runs one protrude command on a worker; its JSON report, or an error with its stderr."""
    done = subprocess.run(command, capture_output=True, text=True)
    if done.returncode != 0:
        raise RuntimeError(f"{' '.join(command)} failed ({done.returncode}): {done.stderr.strip()}")
    return json.loads(done.stdout)


def build_shard(binary, sources, extra, part, index, count, jobs):
    """One shard, 1-based index, as one task."""
    command = [binary, "tiles", "build", *sources, "--out", part, "--force", "--json",
               "--shard", f"{index}/{count}", "--jobs", str(jobs), *extra]
    return run(command)


def merge_parts(binary, parts, out, force, jobs, _reports):
    """The merge, as the last task (it waits on the shards' reports)."""
    command = [binary, "tiles", "merge", *parts, "--out", out, "--json", "--jobs", str(jobs)]
    if force:
        command.append("--force")
    return run(command)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("sources", nargs="+", help="what `protrude tiles build` reads")
    parser.add_argument("--out", required=True, help="the archive to write (.pmtiles)")
    parser.add_argument("--shards", type=int, required=True, help="how many shards (tasks)")
    parser.add_argument("--scheduler", help="a dask-scheduler address, e.g. tcp://10.0.0.5:8786")
    parser.add_argument("--workers", type=int, default=2, help="LocalCluster workers (no --scheduler)")
    parser.add_argument("--jobs", type=int, default=1, help="threads of each shard's build")
    parser.add_argument("--parts", help="folder for the parts (shared storage); default: beside --out")
    parser.add_argument("--binary", help="the protrude binary, at the same path on every worker")
    parser.add_argument("--force", action="store_true", help="replace --out if it exists")
    parser.add_argument("--keep-parts", action="store_true", help="leave the parts in place")
    args, extra = parser.parse_known_args()
    if extra and extra[0] == "--":
        extra = extra[1:]
    if args.shards < 1:
        sys.exit("tiles-dask: --shards must be at least 1")
    if os.path.exists(args.out) and not args.force:
        sys.exit(f"tiles-dask: {args.out} exists; pass --force to replace it")

    from dask.distributed import Client, LocalCluster

    binary = find_binary(args.binary)
    out = os.path.abspath(args.out)
    parts_dir = os.path.abspath(args.parts or out + ".parts")
    os.makedirs(parts_dir, exist_ok=True)
    parts = [os.path.join(parts_dir, f"part-{i:05}-of-{args.shards:05}.pmtiles")
             for i in range(1, args.shards + 1)]
    sources = [s if not os.path.exists(s) else os.path.abspath(s) for s in args.sources]

    start = time.time()
    if args.scheduler:
        client = Client(args.scheduler)
        cluster = None
    else:
        cluster = LocalCluster(n_workers=args.workers, threads_per_worker=1, processes=True,
                               dashboard_address=None)
        client = Client(cluster)
    try:
        shard_tasks = [client.submit(build_shard, binary, sources, extra, part, i, args.shards,
                                     args.jobs, key=f"protrude-shard-{i}-of-{args.shards}", pure=False)
                       for i, part in zip(range(1, args.shards + 1), parts)]
        merged = client.submit(merge_parts, binary, parts, out, args.force, args.jobs, shard_tasks,
                               key="protrude-merge", pure=False)
        report = merged.result()
        shard_reports = [t.result() for t in shard_tasks]
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
    if not args.keep_parts:
        shutil.rmtree(parts_dir, ignore_errors=True)
    seconds = time.time() - start
    texels = sum(r["level0_texels"] for r in shard_reports)
    print(json.dumps({"path": out, "shards": args.shards, "seconds": seconds,
                      "level0_texels": texels, "texels_per_second": texels / max(seconds, 1e-9),
                      "merge": report, "shard_reports": shard_reports}, indent=2))


if __name__ == "__main__":
    main()
