#!/usr/bin/env python3
"""Projects BenchmarkScaling's measurements to collections of 10^4, 10^6 and
10^8 shapes (Documentation/scaling.md shows the formulas; this prints the
numbers). Usage:

    project_scaling.py bench.json [more.json ...]

Each JSON is what `BenchmarkScaling --json FILE` wrote; every resolution found
is projected. Nothing here is measured: it only multiplies measured rates.
"""
import json
import math
import sys

SIZES = [10**4, 10**6, 10**8]
TARGET_SECONDS = 1.0
CORES_PER_NODE = 64  # an ordinary cluster node, for the node counts


def human_bytes(n):
    for unit in ["B", "KB", "MB", "GB", "TB", "PB", "EB"]:
        if n < 1000:
            return f"{n:.3g} {unit}"
        n /= 1000.0
    return f"{n:.3g} ZB"


def human_seconds(s):
    if s < 120:
        return f"{s:.3g} s"
    if s < 7200:
        return f"{s / 60:.3g} min"
    if s < 172800:
        return f"{s / 3600:.3g} h"
    return f"{s / 86400:.3g} days"


def project(name, r):
    index = r["index"]
    desc = r["descriptor"]
    search = r["search"]
    matrices = {m["config"]: m for m in r.get("matrix", [])}
    disk = index["bytes_per_shape"]
    memory = desc["prepared_bytes_mean"]
    # Per-entry costs of one query, measured on the whole process with the
    # machine's threads (2): per core = x 2, assuming threads scale.
    threads = 2
    # The search streams its index: reading, decompressing and scoring an
    # entry are one pass (scan); older runs timed loading and scoring apart.
    if "scan_ms_per_entry" in search:
        scan_core_ms = search["scan_ms_per_entry"] * threads
    else:
        scan_core_ms = (search["score_ms_per_entry"] + search["load_ms_per_entry"]) * threads
    query_s = search["query_seconds"]
    describe_s = index["seconds_per_shape"]
    pair_core_ms = None
    if "1x1" in matrices:
        m = matrices["1x1"]
        pair_core_ms = 1000.0 * m["score_seconds"] / (m["shapes"] ** 2)
    # The per-pair cost per core: the matrix on one rank of one thread
    # (n^2 pairs) when measured, else the search (n entries, 2 threads).
    c_ms = pair_core_ms if pair_core_ms else scan_core_ms
    print(f"## {name}\n")
    print(f"- d = {disk / 1e3:.1f} KB per shape on disk (index bytes / entries)")
    print(f"- m = {memory / 1e6:.2f} MB per prepared shape in memory (code box + voxel lists)")
    print(f"- c = {c_ms:.2f} ms per entry per core (" +
          ("matrix, 1 rank x 1 thread, score_seconds / n^2" if pair_core_ms else "search") +
          ": an entry already in memory)")
    print(f"- s = {scan_core_ms:.2f} ms per entry per core for a query that streams the index "
          f"(read + decompress + score; search scan / entries x 2 threads)")
    print(f"- t_q = {query_s:.2f} s to describe the query (2 threads)")
    print(f"- t_d = {describe_s:.2f} s to describe one shape for the index (2 threads)")
    print()
    print("| N | index N*d | RAM N*m | scoring N*c (core-s) | cores for 1 s | nodes of 64 | "
          "RAM per node | latency there t_q + 1 s | cold CLI query, 2 cores: t_q + N s/2 | "
          "indexing on 64 cores: N t_d 2/64 |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for n in SIZES:
        core_seconds = n * c_ms / 1000.0
        cores = core_seconds / TARGET_SECONDS
        nodes = max(1, math.ceil(cores / CORES_PER_NODE))
        per_node = n * memory / nodes
        cold = query_s + n * scan_core_ms / 1000.0 / threads
        indexing = n * describe_s * threads / CORES_PER_NODE
        print(f"| 10^{round(math.log10(n))} | {human_bytes(n * disk)} | {human_bytes(n * memory)} | "
              f"{core_seconds:.3g} | {cores:.3g} | {nodes} | {human_bytes(per_node)} | "
              f"{human_seconds(query_s + min(core_seconds, TARGET_SECONDS))} | {human_seconds(cold)} | "
              f"{human_seconds(indexing)} |")
    print()


def main():
    for path in sys.argv[1:]:
        with open(path) as f:
            data = json.load(f)
        for key, value in data.items():
            if key.startswith("resolution_"):
                label = f"resolution {key.split('_')[1]} ({path})"
                project(label, value)
    return 0


if __name__ == "__main__":
    sys.exit(main())
