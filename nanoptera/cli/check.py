"""``nanoptera check FILE``: is a family file or a sweep file intact?

Every dataset is read in full, so that HDF5 verifies the Fletcher-32 checksum of each
chunk, and the file is then read back the way the commands read it (every branch of a
family file, the whole grid of a sweep file). A file that a writer holds open, or that a
killed writer left flagged open, is read as its readers read it (HDF5's SWMR mode) and said
to be so. Exit code 0: intact; 1: damaged, truncated or not a nanoptera store (each problem
on its own line); 2: no such file.
"""
from __future__ import annotations

import sys
from pathlib import Path

from ._common import emit_json


def check_file(path) -> dict:
    """What :func:`run_check` reports for ``path``: ``kind``, ``ok``, ``problems``, counts."""
    from nanoptera._storefile import StoreDamagedError, damaged, open_h5, verify_h5

    report = {"file": str(path), "kind": "unknown", "ok": False, "problems": [], "datasets": 0,
              "checksummed": 0, "unchecked": [], "left_open": False}
    try:
        try:
            f = open_h5(path, "r", kind="store")
        except StoreDamagedError as exc:
            if "already open for write" not in str(exc):
                raise
            # flagged open by a live or killed writer: what a reader sees is read in SWMR mode
            f = open_h5(path, "r", kind="store", swmr=True, locking=False)
            report["left_open"] = True
        with f:
            try:
                attrs = dict(f.attrs)
            except (OSError, KeyError, RuntimeError) as exc:
                raise damaged(path, "the root group cannot be read", exc) from None
            if attrs.get("format") == "nanoptera-sweep":
                report["kind"] = "sweep"
            elif str(attrs.get("schema", "")).startswith("nanoptera.families"):
                report["kind"] = "family"
            v = verify_h5(f)
    except StoreDamagedError as exc:
        report["problems"].append(str(exc))
        return report
    report.update(datasets=v["datasets"], checksummed=v["checksummed"], unchecked=v["unchecked"])
    report["problems"] += [f"{path}: dataset {d}" for d in v["damaged"]]
    if report["kind"] == "unknown":
        report["problems"].append(f"{path}: an HDF5 file but not a nanoptera store (no schema or format attribute)")
    elif not v["damaged"]:
        try:
            _read_back(path, report["kind"])
        except ValueError as exc:
            report["problems"].append(str(exc))
    report["ok"] = not report["problems"]
    return report


def _read_back(path, kind: str) -> None:
    if kind == "family":
        from nanoptera.families.store import list_branches, read_branch

        for name in list_branches(path):
            read_branch(path, name)
    else:
        from nanoptera.sweeps.store import load

        load(path)


def run_check(args) -> int:
    p = Path(args.file)
    if not p.is_file():
        raise ValueError(f"file must be an existing file; got {args.file!r}")
    report = check_file(p)
    if args.json:
        emit_json(report)
    else:
        for line in report["problems"]:
            print(line, file=sys.stderr)
        if report["ok"]:
            note = (f"; {len(report['unchecked'])} without checksum (written by an older version)"
                    if report["unchecked"] else "")
            if report["left_open"]:
                note += "; flagged open by a writer (running, or killed: the next writer repairs it)"
            print(f"{p}: {report['kind']} file intact ({report['datasets']} datasets read, "
                  f"{report['checksummed']} checksummed{note})")
    return 0 if report["ok"] else 1


def register(subparsers) -> None:
    p = subparsers.add_parser("check", help="check that a family or sweep file is intact",
                              description=__doc__.split("\n\n", 1)[1])
    p.add_argument("file", metavar="FILE.h5")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=run_check)
