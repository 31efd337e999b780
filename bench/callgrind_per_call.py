"""Instructions per call of named functions, from one callgrind run: each function's inclusive
instruction count divided by the number of calls to it.

    .venv/bin/python bench/callgrind_per_call.py \\
        --toggle 'biomorph::HandController::UpdateNow*' \\
        --function 'biomorph::ForceDistribution::UpdateGeometry(' \\
        --function 'biomorph::ControlUpdate::Compute(' \\
        -- build/bench/controller/bench_controller --benchmark_filter='BM_ControlUpdate/0' --benchmark_min_time=1

A function whose every call does the same work (the distribution's UpdateGeometry on the
benchmark's fixed state) gets an exact, repeatable figure this way, unlike the difference of two
runs of different lengths over their difference in calls. Needs valgrind and callgrind_annotate on
PATH. --function is a prefix of the demangled name as callgrind prints it (include the opening
parenthesis to match one overload set and no longer names). --keep FILE keeps the callgrind output
(a new file: an existing path is refused).
"""

import argparse
import os
import re
import subprocess
import sys
import tempfile

_NAME = re.compile(r"^(c?fn)=\((\d+)\)(?: (.*))?$")


def call_counts(lines, prefix):
    """Calls to the functions whose demangled name starts with prefix, summed over their callers,
    from callgrind's output lines (its name compression: "fn=(id) name" once, then "fn=(id")."""
    names = {}
    total = 0
    counting = False
    for line in lines:
        match = _NAME.match(line)
        if match:
            kind, ident, name = match.groups()
            if name:
                names[ident] = name
            counting = kind == "cfn" and names.get(ident, "").startswith(prefix)
            continue
        if counting and line.startswith("calls="):
            total += int(line.split("=", 1)[1].split()[0])
            counting = False
    return total


def inclusive_costs(annotate_output, prefix):
    """The inclusive instruction count of the first function in callgrind_annotate --inclusive=yes
    output whose name (after "file:") starts with prefix, or None."""
    for line in annotate_output.splitlines():
        match = re.match(r"^\s*([\d,]+)\s+\([^)]*\)\s+\S*?:(.*)$", line)
        if match and match.group(2).startswith(prefix):
            return int(match.group(1).replace(",", ""))
    return None


def main(argv):
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--toggle", help="callgrind --toggle-collect pattern (default: collect everything)")
    parser.add_argument("--function", action="append", required=True, help="a demangled name prefix (repeatable)")
    parser.add_argument("--keep", help="write the callgrind output to this file")
    parser.add_argument("command", nargs=argparse.REMAINDER, help="-- then the command to run")
    args = parser.parse_args(argv)
    command = args.command[1:] if args.command[:1] == ["--"] else args.command
    if not command:
        parser.error("no command given (after --)")
    if args.keep and os.path.lexists(args.keep):
        parser.error(f"--keep {args.keep}: exists (it is not replaced)")
    with tempfile.TemporaryDirectory() as tmp:
        out = args.keep or f"{tmp}/callgrind.out"
        valgrind = ["valgrind", "--tool=callgrind", f"--callgrind-out-file={out}"]
        if args.toggle:
            valgrind.append(f"--toggle-collect={args.toggle}")
        run = subprocess.run(valgrind + command, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
        if run.returncode != 0:
            sys.stderr.write(run.stderr)
            print(f"callgrind_per_call: {command[0]}: exit {run.returncode} under valgrind", file=sys.stderr)
            return 1
        annotate = subprocess.run(["callgrind_annotate", "--inclusive=yes", "--auto=no", "--threshold=100", out],
                                  capture_output=True, text=True, check=True).stdout
        with open(out, encoding="utf-8", errors="replace") as f:
            lines = f.read().splitlines()
    status = 0
    for prefix in args.function:
        calls = call_counts(lines, prefix)
        cost = inclusive_costs(annotate, prefix)
        if not calls or cost is None:
            print(f"{prefix}: not called in the collected part of the run", file=sys.stderr)
            status = 1
            continue
        print(f"{prefix}  {cost / calls:12.1f} instructions per call  ({calls} calls)")
    return status


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
