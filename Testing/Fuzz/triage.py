#!/usr/bin/python3
"""Runs every input of a corpus (or of crash artifacts) through a fuzz target,
one process per input, and lists the failures grouped by signature (the
sanitizer's summary and the first frames in ShapeSim, VTK or OpenMesh code).

  /usr/bin/python3 Testing/Fuzz/triage.py build/fuzz-asan/bin/fuzz_ply \\
      Testing/Fuzz/corpus/ply [--save DIR] [--timeout 5] [--rss 2048]

--save copies each failing input to DIR and writes DIR/<input>.log (the whole
report). The exit status is 1 when any input failed.
"""

import argparse
import collections
import os
import re
import shutil
import subprocess
import sys

FRAME = re.compile(r"^\s*#(\d+) 0x[0-9a-f]+ in (.+?) (/\S+|\(\S+\))")
BORING = ("__sanitizer", "__asan", "__ubsan", "__interceptor", "fuzzer::", "LLVMFuzzerTestOneInput",
          "operator new", "malloc", "calloc", "realloc", "std::", "__gnu_cxx", "abort", "raise",
          "__libc", "_start", "main", "free", "operator delete", "__memset", "__memcpy",
          "__memmove")


def signature(log):
    summary = ""
    ubsan = ""
    for line in log.splitlines():
        if "runtime error:" in line and not ubsan:
            ubsan = "UndefinedBehaviorSanitizer: " + os.path.basename(line.split(" ", 1)[0]) + \
                line.split("runtime error:", 1)[1].rstrip()
        if line.startswith("SUMMARY:"):
            summary = re.sub(r" \(BuildId: [0-9a-f]+\)", "", line[len("SUMMARY:"):].strip())
            summary = re.sub(r"\(/\S+/([^/\s]+)\)", r"(\1)", summary)
        elif "ERROR: libFuzzer: timeout" in line and not summary:
            summary = "libFuzzer: timeout"
        elif "ERROR: libFuzzer: out-of-memory" in line and not summary:
            summary = line.split("ERROR: ", 1)[1].strip()
    frames = []
    for line in log.splitlines():
        match = FRAME.match(line)
        if not match:
            continue
        function = match.group(2).replace("(anonymous namespace)::", "")
        name = function.split("(", 1)[0]
        if not name or any(name.startswith(b) or name == b.strip() for b in BORING):
            continue
        location = match.group(3).strip("()")
        frames.append("%s (%s)" % (name, os.path.basename(location)))
        if len(frames) == 3:
            break
    if ubsan:
        summary = ubsan
    # libFuzzer's OOM summary carries the size; the kind is the signature.
    kind = re.sub(r"\(malloc\(\d+\)\)", "(malloc)", summary)
    kind = re.sub(r" in .*$", "", kind)
    return kind or "exit status without a sanitizer summary", frames, summary


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("target")
    parser.add_argument("inputs", nargs="+", help="files or directories")
    parser.add_argument("--save")
    parser.add_argument("--timeout", type=int, default=5)
    parser.add_argument("--rss", type=int, default=2048)
    args = parser.parse_args()

    files = []
    for path in args.inputs:
        if os.path.isdir(path):
            files += sorted(os.path.join(path, f) for f in os.listdir(path)
                            if os.path.isfile(os.path.join(path, f)) and not f.endswith(".log"))
        else:
            files.append(path)
    env = dict(os.environ)
    env.setdefault("ASAN_OPTIONS", "detect_leaks=1:symbolize=1")
    env.setdefault("UBSAN_OPTIONS", "print_stacktrace=1:halt_on_error=1")
    groups = collections.OrderedDict()
    for path in files:
        try:
            run = subprocess.run([args.target, "-rss_limit_mb=%d" % args.rss,
                                  "-timeout=%d" % args.timeout, path],
                                 stdout=subprocess.PIPE, stderr=subprocess.STDOUT, env=env,
                                 timeout=10 * args.timeout + 60)
            log = run.stdout.decode(errors="replace")
            failed = run.returncode != 0
        except subprocess.TimeoutExpired as expired:
            log = (expired.stdout or b"").decode(errors="replace") + "\nSUMMARY: triage: hang\n"
            failed = True
        if not failed:
            continue
        kind, frames, summary = signature(log)
        key = (kind, tuple(f.split(" (", 1)[0] for f in frames[:1]))
        groups.setdefault(key, []).append((path, summary, frames))
        if args.save:
            os.makedirs(args.save, exist_ok=True)
            shutil.copy(path, args.save)
            with open(os.path.join(args.save, os.path.basename(path) + ".log"), "w") as out:
                out.write(log)
    failures = sum(len(v) for v in groups.values())
    print("%s: %d inputs, %d failed, %d signatures" % (os.path.basename(args.target), len(files),
                                                       failures, len(groups)))
    for (kind, _), members in groups.items():
        path, summary, frames = members[0]
        print("- %d x %s" % (len(members), summary or kind))
        for frame in frames:
            print("    at %s" % frame)
        for path, _, _ in members:
            print("    %s" % path)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
