"""``nanoptera figures --out DIR [--quick] [--only fig3,fig5]``: regenerate the paper's figures.

Runs every maker found by :func:`nanoptera.figures.discover` (one module per topic),
writes ``DIR/captions.md`` (a line per figure with its caption and files) and
reports which figures were made, which failed and how long each took.
"""
from __future__ import annotations

import re
import sys
import time
import traceback
from pathlib import Path

from ._common import compile_note, emit_json


def _figure_key(name: str):
    m = re.match(r"fig(\d+)([a-z]*)$", name)
    return (int(m.group(1)), m.group(2)) if m else (10_000, name)


def run_figures(out, quick: bool = False, only=None, log=None) -> dict:
    """Make every discovered figure in ``out``; return a report (made, failed, files, seconds)."""
    from nanoptera._validation import check_out_dir
    from nanoptera.figures import discover

    figures, captions = discover()
    names = sorted(figures, key=_figure_key)
    if only:
        unknown = sorted(set(only) - set(names))
        if unknown:
            raise ValueError(f"--only: unknown figure(s) {unknown}; available: {names}")
        names = [n for n in names if n in set(only)]
    out = check_out_dir("out", out)
    report = {"out": str(out), "quick": bool(quick), "made": [], "failed": {}, "files": {},
              "seconds": {}, "missing_files": {}}
    for name in names:
        t0 = time.perf_counter()
        if log:
            log(f"[figures] {name} ...")
        try:
            paths = [Path(p) for p in (figures[name](out, quick) or [])]
        except Exception as exc:  # one broken maker must not stop the others
            report["failed"][name] = f"{type(exc).__name__}: {exc}"
            if log:
                log(traceback.format_exc())
            paths = []
        dt = time.perf_counter() - t0
        report["seconds"][name] = round(dt, 2)
        if name in report["failed"]:
            continue
        missing = [str(p) for p in paths if not p.is_file()]
        if missing or not paths:
            report["missing_files"][name] = missing or ["(maker returned no file)"]
            report["failed"][name] = "maker returned missing files"
            continue
        report["made"].append(name)
        report["files"][name] = [str(p.relative_to(out)) if p.is_relative_to(out) else str(p)
                                 for p in paths]
        if log:
            log(f"[figures] {name}: {', '.join(report['files'][name])} ({dt:.1f} s)")
    _write_captions(out, names, captions, report)
    return report


def _write_captions(out_dir: Path, names, captions, report) -> None:
    lines = ["# Figures", "", f"Made by `nanoptera figures{' --quick' if report['quick'] else ''}`"
             f" on {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}.", "",
             "| figure | files | what it shows, how it compares with the paper | time (s) |",
             "|---|---|---|---|"]
    for name in names:
        files = report["files"].get(name)
        cell = ", ".join(f"[{f}]({f})" for f in files) if files else f"FAILED: {report['failed'].get(name, '')}"
        cap = captions.get(name, "(no caption)").replace("|", "\\|")
        lines.append(f"| {name} | {cell} | {cap} | {report['seconds'].get(name, '')} |")
    (out_dir / "captions.md").write_text("\n".join(lines) + "\n")
    report["captions"] = str(out_dir / "captions.md")


def _cmd_figures(args) -> int:
    only = None
    if args.only is not None:
        only = [s.strip() for s in args.only.split(",") if s.strip()]
        if not only:  # was: an empty list, taken as "no selection", made every figure
            raise ValueError(f"--only must name at least one figure, e.g. fig3,fig5; got {args.only!r}")

    def log(msg):
        if not args.quiet:
            print(msg, file=sys.stderr, flush=True)

    from nanoptera._validation import check_out_dir

    check_out_dir("out", args.out)   # a bad --out is told before the compile note
    compile_note(args.quiet)
    report = run_figures(args.out, quick=args.quick, only=only, log=log)
    if args.json:
        emit_json(report)
    else:
        print(f"made {len(report['made'])} figure(s): {', '.join(report['made']) or '-'}")
        for name, why in report["failed"].items():
            print(f"FAILED {name}: {why}")
        print(f"captions: {report['captions']}")
    return 0 if not report["failed"] else 1


def register(subparsers) -> None:
    p = subparsers.add_parser("figures", help="regenerate the paper's figures as PNG files",
                              description="Run every figure maker of nanoptera.figures and write "
                                          "DIR/<fig>.png plus DIR/captions.md.")
    p.add_argument("--out", required=True,
                   help="output directory (created; a rerun redraws the figures in it)")
    p.add_argument("--quick", action="store_true", help="coarse versions of every figure (CI)")
    p.add_argument("--only", default=None, help="comma-separated figure names, e.g. fig3,fig5")
    p.add_argument("--json", action="store_true", help="print the report as JSON")
    p.add_argument("--quiet", action="store_true", help="no per-figure log lines or notes on stderr")
    p.set_defaults(func=_cmd_figures)
