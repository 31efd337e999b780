"""Runs a design study (biomorph.study): every case a `biomorph simulate` run with its verdict, in
parallel on local processes or on a Ray cluster, into one table (README.md, "Design studies").

    python -m biomorph.sweep STUDY.toml --out DIR [--workers N] [--ray ADDRESS|local] [--quiet]
    biomorph sweep STUDY.toml --out DIR ...                    # the same, from the C++ program

    import biomorph.sweep
    table = biomorph.sweep.sweep("study.toml", out="runs/s1", workers=2)   # a pandas.DataFrame

DIR/cases/<case id>/ holds each case's simulate outputs (summary.json, log.csv, simulate.txt) and
case.json, the case's record, written by the driver when the case has finished; a case with a
case.json is never run again, so a rerun with the same DIR resumes a stopped sweep and a killed one
loses at most the cases in flight. DIR/table.parquet and DIR/table.csv hold one row per case (failed,
diverged and erroneous ones included), DIR/report/ the plots. Exit codes: 0 every case passed, 1 some
case failed, diverged or could not run, 2 a bad study or option, 3 a worker process died, 130
interrupted (rerun to resume).
"""

import argparse
import concurrent.futures
import concurrent.futures.process
import ctypes
import hashlib
import json
import multiprocessing
import os
import pathlib
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import time
import types

from biomorph import study as study_mod
from biomorph.study import StudyError

PR_SET_PDEATHSIG = 1
STOP_SIGNALS = {signal.SIGINT, signal.SIGTERM, signal.SIGHUP}
try:   # looked up once here: a child between fork and exec (preexec_fn) only calls it
    _PRCTL = ctypes.CDLL(None, use_errno=True).prctl
except (OSError, AttributeError):
    _PRCTL = None


def _die_with_parent(sig=signal.SIGTERM):
    """Linux: this process gets `sig` when its parent exits (a killed sweep stops its cases)."""
    if _PRCTL is not None:
        _PRCTL(PR_SET_PDEATHSIG, int(sig), 0, 0, 0)


def find_cli(explicit=None):
    """The biomorph program: `explicit`, $BIOMORPH_CLI, the build folder beside this package, PATH."""
    candidates = [explicit, os.environ.get("BIOMORPH_CLI"),
                  pathlib.Path(__file__).resolve().parents[2] / "cli" / "biomorph", shutil.which("biomorph")]
    for c in candidates:
        if c and os.path.isfile(c) and os.access(c, os.X_OK):
            return os.path.abspath(c)
    if explicit or os.environ.get("BIOMORPH_CLI"):
        raise StudyError("the biomorph program %s is not an executable file" % (explicit or os.environ["BIOMORPH_CLI"]))
    raise StudyError("no biomorph program: set BIOMORPH_CLI or pass --biomorph PATH")


def _write_atomic(path, text):
    folder = os.path.dirname(path)
    fd, tmp = tempfile.mkstemp(prefix="." + os.path.basename(path) + ".", dir=folder)
    with os.fdopen(fd, "w", encoding="utf-8") as fh:
        fh.write(text)
    os.replace(tmp, path)


# ---- one case (runs in a worker process: a local one or a Ray worker) ----

_TEXT_TAG = re.compile(r"<text\b[^>]*>", re.S)
_ATTRIBUTE = re.compile(r"""\b(name|data)\s*=\s*("[^"]*"|'[^']*')""")


def _model_without_move(source, folder):
    """A copy of `source` whose biomorph:controller text has no minimum-jerk move keys (waypoints
    replace them): that attribute edited, every other byte kept; cached in `folder` by its hash."""
    with open(source, encoding="utf-8") as fh:
        xml = fh.read()
    for tag in _TEXT_TAG.finditer(xml):
        attributes = {m.group(1): m for m in _ATTRIBUTE.finditer(tag.group(0))}
        if "name" in attributes and attributes["name"].group(2)[1:-1] == "biomorph:controller" and "data" in attributes:
            data = attributes["data"]
            quote = data.group(2)[0]
            tokens = [t for t in data.group(2)[1:-1].split() if t.split("=", 1)[0] not in study_mod.MOVE_KEYS]
            start, end = tag.start() + data.start(2), tag.start() + data.end(2)
            xml = xml[:start] + quote + " ".join(tokens) + quote + xml[end:]
            break
    path = os.path.join(folder, "waypoints-%s.xml" % hashlib.sha256(xml.encode()).hexdigest()[:16])
    if not os.path.exists(path):
        _write_atomic(path, xml)
    return path


def _generated_model(hand, folder, python):
    """The generator's model for these parameters, made once in `folder` (keyed by their hash)."""
    pairs = ["%s=%s" % (k, study_mod.format_value(v)) for k, v in sorted(hand.items())]
    path = os.path.join(folder, "hand-%s.xml" % hashlib.sha256(json.dumps(pairs).encode()).hexdigest()[:16])
    if os.path.exists(path):
        return path, ""
    tmp = path + ".%d.tmp" % os.getpid()
    argv = [python, "-m", "biomorph.make_hand", "--out", tmp]
    for p in pairs:
        argv += ["--set", p]
    done = subprocess.run(argv, capture_output=True, text=True, preexec_fn=_die_with_parent)
    if done.returncode < 0:
        return None, None     # stopped by a signal: no result
    if done.returncode != 0:
        return None, (done.stderr.strip().splitlines() or ["make_hand exit %d" % done.returncode])[-1]
    os.replace(tmp, path)
    return path, ""


def run_case(task):
    """Runs one case (a dict: cli, model, hand, models, case_id, case_dir, duration, overrides,
    python) and returns its record; exit_code None when the run was interrupted (not a result)."""
    start = time.monotonic()
    record = {"case_id": task["case_id"], "exit_code": None, "verdict": None, "error": "", "summary": None}
    case_dir = task["case_dir"]
    if os.path.isdir(case_dir):
        shutil.rmtree(case_dir)   # what an interrupted attempt left
    os.makedirs(case_dir)
    os.makedirs(task["models"], exist_ok=True)
    model, error = task["model"], ""
    if task["hand"] is not None:
        model, error = _generated_model(task["hand"], task["models"], task["python"])
        if error is None:
            return record     # interrupted: the case runs again
    if model and any(o.startswith("controller.waypoints=") for o in task["overrides"]):
        try:
            model = _model_without_move(model, task["models"])
        except (OSError, ValueError) as e:
            model, error = None, "cannot derive the model without its move for the waypoints: %s" % e
    if model is None:
        record.update(exit_code=2, verdict="error", error=error, wall_seconds=time.monotonic() - start)
        return record
    argv = [task["cli"], "simulate", model, "--duration", repr(task["duration"]), "--out", case_dir,
            "--video", "none", "--no-plots", "--quiet"]
    for o in task["overrides"]:
        argv += ["--set", o]
    with open(os.path.join(case_dir, "simulate.txt"), "w", encoding="utf-8") as out:
        done = subprocess.run(argv, stdout=out, stderr=subprocess.PIPE, text=True, preexec_fn=_die_with_parent)
    out_text = done.stderr
    if out_text:
        with open(os.path.join(case_dir, "simulate.txt"), "a", encoding="utf-8") as out:
            out.write(out_text)
    record["wall_seconds"] = time.monotonic() - start
    if done.returncode < 0 or done.returncode == 130:
        return record     # interrupted or killed: no result, the case runs again
    record["exit_code"] = done.returncode
    summary_path = os.path.join(case_dir, "summary.json")
    if done.returncode in (0, 1) and os.path.exists(summary_path):
        with open(summary_path, encoding="utf-8") as fh:
            record["summary"] = json.load(fh)
        record["verdict"] = record["summary"]["verdict"]
    else:
        lines = [line for line in out_text.splitlines() if line.strip()]
        record.update(verdict="error", error=lines[-1] if lines else "exit status %d" % done.returncode)
    return record


def _worker_init():
    _die_with_parent()
    signal.signal(signal.SIGINT, signal.SIG_IGN)    # the driver decides; simulate stops by itself
    signal.signal(signal.SIGTERM, signal.SIG_DFL)


# ---- the table ----

def row(case, record, out):
    """One table row: the case's parameters and what its run found."""
    r = {"case_id": case.case_id}
    r.update(case.params)
    s = record.get("summary") or {}
    failures = s.get("failures") or []
    first = min(failures, key=lambda f: f["first"]["time"]) if failures else None
    margins, tracking = s.get("margins") or {}, s.get("tracking") or {}
    contact, tendon = margins.get("contact") or {}, margins.get("tendon") or {}

    def track(key):   # summary.json's tracking: m and rad
        value = tracking.get(key)
        return float("nan") if value is None else float(value)

    r.update({
        "verdict": record["verdict"],
        "exit_code": record["exit_code"],
        "failed_checks": ",".join(f["check"] for f in failures),
        "first_check": first["check"] if first else "",
        "first_element": first["first"].get("element", "") if first else "",
        "first_bound": first["first"].get("bound", "") if first else "",
        "first_time": first["first"]["time"] if first else float("nan"),
        "first_amount": first["first"].get("amount", float("nan")) if first else float("nan"),
        "contact_margin": contact.get("value", float("nan")),
        "contact_margin_at": contact.get("where", ""),
        "tendon_margin": tendon.get("value", float("nan")),
        "tendon_margin_at": tendon.get("where", ""),
        "peak_position_error": track("peak_position_error"),
        "rms_position_error": track("rms_position_error"),
        "peak_orientation_error": track("peak_orientation_error"),
        "rms_orientation_error": track("rms_orientation_error"),
        "real_time_factor": s.get("real_time_factor", float("nan")),
        "wall_seconds": record.get("wall_seconds", float("nan")),
        "error": record.get("error", ""),
        "case_dir": os.path.relpath(os.path.join(out, "cases", case.case_id), out),
    })
    return r


def _read_record(path, case_id):
    try:
        with open(path, encoding="utf-8") as fh:
            record = json.load(fh)
    except (OSError, ValueError):
        return None
    return record if record.get("case_id") == case_id and record.get("exit_code") is not None else None


def write_table(cases, records, out):
    import pandas as pd
    rows = [row(c, records[c.case_id], out) for c in cases if c.case_id in records]
    table = pd.DataFrame(rows)
    for name in ("table.parquet", "table.csv"):
        fd, tmp = tempfile.mkstemp(prefix="." + name + ".", dir=out)
        os.close(fd)
        if name.endswith(".parquet"):
            table.to_parquet(tmp, engine="pyarrow", index=False)
        else:
            table.to_csv(tmp, index=False)
        os.replace(tmp, os.path.join(out, name))
    return table


# ---- progress ----

class Progress:
    """One line on stderr per finished case: done, passed, failed, time left."""

    def __init__(self, total, done, enabled):
        self.total, self.done, self.enabled = total, done, enabled
        self.counts = {"pass": 0, "fail": 0, "diverged": 0, "error": 0}
        self.start, self.ran = time.monotonic(), 0

    def count(self, verdict):
        self.counts[verdict] = self.counts.get(verdict, 0) + 1

    def finished(self, record):
        self.done += 1
        self.ran += 1
        self.count(record["verdict"])
        if not self.enabled:
            return
        elapsed = time.monotonic() - self.start
        left = elapsed / self.ran * (self.total - self.done)
        sys.stderr.write("sweep: %d/%d done, %d passed, %d failed, %d diverged, %d errors; %s left\n"
                         % (self.done, self.total, self.counts["pass"], self.counts["fail"],
                            self.counts["diverged"], self.counts["error"], _clock(left)))
        sys.stderr.flush()


def _clock(seconds):
    seconds = int(round(seconds))
    return "%d:%02d:%02d" % (seconds // 3600, seconds // 60 % 60, seconds % 60)


# ---- the runners ----

def _run_local(tasks, workers, on_result):
    # spawn: each worker is the driver's child (a killed driver stops it) and starts clean
    pool = concurrent.futures.ProcessPoolExecutor(max_workers=workers, initializer=_worker_init,
                                                  mp_context=multiprocessing.get_context("spawn"))
    futures = []
    try:
        futures += [pool.submit(run_case, t) for t in tasks]
        for f in concurrent.futures.as_completed(futures):
            on_result(f.result())
    except BaseException:
        for f in futures:
            f.cancel()
        for p in list(getattr(pool, "_processes", {}).values()):
            p.terminate()   # their simulate runs get SIGTERM with them (_die_with_parent)
        pool.shutdown(wait=True, cancel_futures=True)
        raise
    pool.shutdown(wait=True)


def _run_ray(tasks, address, on_result):
    import ray
    if not ray.is_initialized():
        env = {"env_vars": {"PYTHONPATH": os.pathsep.join(
            [str(pathlib.Path(__file__).resolve().parents[1])] + os.environ.get("PYTHONPATH", "").split(os.pathsep))}}
        if address == "local":
            ray.init(runtime_env=env, include_dashboard=False, log_to_driver=False)
        else:
            ray.init(address=address, runtime_env=env, log_to_driver=False)
    remote = ray.remote(num_cpus=1, max_retries=0)(run_case)
    pending = [remote.remote(t) for t in tasks]
    try:
        while pending:
            ready, pending = ray.wait(pending, num_returns=1)
            on_result(ray.get(ready[0]))
    except BaseException:
        for ref in pending:
            ray.cancel(ref, force=True)
        raise


def sweep(study, out, workers=None, ray_address=None, biomorph=None, progress=True, report=True):
    """Runs every case of `study` (a biomorph.study.Study, a study file's path or its dict) into
    folder `out` and returns the table (pandas.DataFrame, one row per case, in the study's order).

    workers: local processes (default: the CPU count); ray_address: run on Ray instead ("local"
    starts a local Ray, "auto" or host:port joins a cluster; an initialized Ray session is used as it
    is); biomorph: the program (default $BIOMORPH_CLI or the build's). Finished cases in `out` are
    not run again. Raises StudyError for a bad study, KeyboardInterrupt when stopped.
    """
    if isinstance(study, dict):
        study = study_mod.parse(study)
    elif not isinstance(study, study_mod.Study):
        study = study_mod.load(study)
    cli = find_cli(biomorph)
    out = os.path.abspath(out)
    os.makedirs(os.path.join(out, "cases"), exist_ok=True)
    cases = study.cases()
    if len({c.case_id for c in cases}) != len(cases):
        raise StudyError("%s: two cases of the study are the same run (a parameter listed twice with one value?)"
                         % (study.path or "study"))
    records, tasks = {}, []
    for c in cases:
        case_dir = os.path.join(out, "cases", c.case_id)
        record = _read_record(os.path.join(case_dir, "case.json"), c.case_id)
        if record is not None:
            records[c.case_id] = record
            continue
        tasks.append({"cli": cli, "model": study.model, "hand": c.hand, "models": os.path.join(out, "models"),
                      "case_id": c.case_id, "case_dir": case_dir, "duration": study.duration,
                      "overrides": list(c.overrides), "python": sys.executable})
    bar = Progress(len(cases), len(records), progress)
    for r in records.values():
        bar.count(r["verdict"])
    if progress:
        sys.stderr.write("sweep: %d cases, %d finished before, %d to run on %s\n"
                         % (len(cases), len(records), len(tasks),
                            "Ray (%s)" % (ray_address or "session") if ray_address else
                            "%d local processes" % (workers or os.cpu_count())))
    params = {c.case_id: c.params for c in cases}

    def on_result(record):
        if record["exit_code"] is None:
            return
        record["params"] = params[record["case_id"]]
        # A stop arriving now waits until the record is both on disk and in the table.
        blocked = signal.pthread_sigmask(signal.SIG_BLOCK, STOP_SIGNALS)
        try:
            _write_atomic(os.path.join(out, "cases", record["case_id"], "case.json"),
                          json.dumps(record, indent=1) + "\n")
            records[record["case_id"]] = record
        finally:
            signal.pthread_sigmask(signal.SIG_SETMASK, blocked)
        bar.finished(record)

    try:
        if tasks and ray_address:
            _run_ray(tasks, ray_address, on_result)
        elif tasks:
            _run_local(tasks, workers or os.cpu_count(), on_result)
    finally:
        table = write_table(cases, records, out)
    if report and len(table):
        from biomorph import sweep_report
        sweep_report.write(table, study, os.path.join(out, "report"))
    return table


def main(argv=None):
    ap = argparse.ArgumentParser(prog="biomorph sweep", description=__doc__.split("\n\n")[0].replace("\n", " "))
    ap.add_argument("study", help="the study file (TOML; README.md, \"Design studies\")")
    ap.add_argument("--out", required=True, help="output folder: cases/, table.parquet, table.csv, report/")
    ap.add_argument("--workers", type=int, help="local processes (default: the CPU count)")
    ap.add_argument("--ray", metavar="ADDRESS", help="run on Ray: local, auto or host:port")
    ap.add_argument("--biomorph", metavar="PATH", help="the biomorph program (default $BIOMORPH_CLI or the build's)")
    ap.add_argument("--quiet", action="store_true", help="no progress lines")
    ap.add_argument("--no-report", action="store_true", help="no plots")
    args = ap.parse_args(argv)
    if args.workers is not None and args.workers < 1:
        ap.error("--workers %d: must be >= 1" % args.workers)
    if args.workers is not None and args.ray:
        ap.error("--workers applies to local processes, not with --ray")
    parent = os.environ.get("BIOMORPH_SWEEP_PARENT")
    if parent:   # started by `biomorph sweep`: stop with it
        _die_with_parent()
        if str(os.getppid()) != parent:
            return 130
    signal.signal(signal.SIGTERM, signal.default_int_handler)   # SIGTERM stops like Ctrl-C
    signal.signal(signal.SIGHUP, signal.default_int_handler)
    from biomorph import sweep as module   # this file as biomorph.sweep, not __main__ (its workers import it)
    try:
        table = module.sweep(args.study, args.out, workers=args.workers, ray_address=args.ray, biomorph=args.biomorph,
                      progress=not args.quiet, report=not args.no_report)
    except StudyError as e:
        sys.stderr.write("biomorph sweep: %s\n" % " ".join(str(e).split()))
        return 2
    except KeyboardInterrupt:
        sys.stderr.write("biomorph sweep: interrupted; rerun with the same --out to resume\n")
        return 130
    except concurrent.futures.process.BrokenProcessPool as e:   # a worker died (out of memory?)
        sys.stderr.write("biomorph sweep: a worker process died (%s); rerun with the same --out to resume\n"
                         % " ".join(str(e).split()))
        return 3
    passed = int((table["verdict"] == "pass").sum()) if len(table) else 0
    sys.stdout.write("sweep: %d cases, %d passed, %d failed, %d diverged, %d errors\ntable: %s\n"
                     % (len(table), passed, int((table["verdict"] == "fail").sum()),
                        int((table["verdict"] == "diverged").sum()), int((table["verdict"] == "error").sum()),
                        os.path.join(os.path.abspath(args.out), "table.parquet")))
    return 0 if passed == len(table) else 1


class _CallableModule(types.ModuleType):
    """`biomorph.sweep(...)` is this module's sweep(): the module is callable."""

    def __call__(self, *args, **kwargs):
        return sweep(*args, **kwargs)


sys.modules[__name__].__class__ = _CallableModule

if __name__ == "__main__":
    sys.exit(main())
