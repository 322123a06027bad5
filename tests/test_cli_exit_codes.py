"""One exit-code convention for every subcommand (stated in ``nanoptera --help``): 0 success,
1 computed but failed its check, 2 bad input (one line on stderr), 3 no scheduler."""
from __future__ import annotations

import socket

import numpy as np
import pytest

from nanoptera.cli import _COMMANDS, EXIT_CODES, main

SMALL = ["--n-points", "384", "--L-target", "30"]


def _closed_port() -> int:
    s = socket.socket()
    s.bind(("127.0.0.1", 0))
    port = s.getsockname()[1]
    s.close()  # nothing listens there now
    return port


def _family(tmp_path):
    from nanoptera.families.store import BranchWriter

    p = tmp_path / "f.h5"
    with BranchWriter(p, "b", param="nu") as w:
        w.append({"nu": 0.1, "amplitude": 1.0}, u=np.zeros(4))
    return p


def _damaged(tmp_path):
    p = _family(tmp_path)
    with open(p, "r+b") as fh:
        fh.truncate(p.stat().st_size // 2)
    return p


#: (subcommand, argv after it (``{tmp}`` is the test's folder), expected exit code)
CASES = [
    ("simulate", ["--beads", "1"], 2),
    ("simulate", ["--beads", "1000000000"], 2),                 # beyond the memory budget
    ("simulate", ["--method", "verlet", "--dt", "50"], 1),     # computed, blew up
    ("wave", ["--nu", "-1", "--c", "1"], 2),
    ("wave", ["--nu", "0.05", "--c", "1", "--dx", "1e-9"], 2),
    ("trace", ["--param", "x", "--start", "0", "--stop", "1", "--c", "1"], 2),
    ("trace", ["--param", "nu", "--start", "0.02", "--stop", "0.1", "--c", "1", "--out", "{tmp}/t.txt"], 2),
    ("antiresonance", ["--n", "0"], 2),
    ("verify", ["{tmp}/missing.h5"], 2),
    ("verify", ["{damaged}"], 2),
    ("plot", ["{damaged}", "--out", "{tmp}/f.png"], 2),
    ("map", ["--nu", "0"], 2),
    ("map", ["--n-contacts", "1000000000"], 2),
    ("sweep", ["--eps", "0.1", "--nu", "0.5", "--scheduler", "tcp://127.0.0.1:99999"], 2),
    ("sweep", ["--eps", "0.1", "--nu", "0.5", "--scheduler", "tcp://127.0.0.1:{port}", "--connect-timeout", "1",
               "--quiet"], 3),
    ("attenuation-map", ["--out", "{tmp}/m.png", "--n", "1"], 2),
    ("figures", ["--out", "{tmp}/figs", "--only", "nofig"], 2),
    ("stability-chart", ["--nu", "-1", "--c", "1"], 2),
    ("stability-chart", ["--nu", "0.05", "--c", "1", "--store", "{tmp}/c.txt"], 2),
    ("stability-chart", ["--nu", "0.05", "--c", "1", "--scheduler", "tcp://127.0.0.1:{port}", "--connect-timeout",
                         "1", "--quiet"], 3),
    ("stability", ["{tmp}/missing.h5"], 2),
    ("stability", ["{damaged}"], 2),
    ("check", ["{tmp}/missing.h5"], 2),
    ("check", ["{damaged}"], 1),
    ("check", ["{family}"], 0),
]


def test_every_subcommand_has_a_failure_case():
    assert {c for c, _, code in CASES if code} >= set(_COMMANDS)


@pytest.mark.parametrize("command, argv, code", CASES, ids=[f"{c}-{k}" for k, (c, _, _) in enumerate(CASES)])
def test_exit_code(tmp_path, capsys, command, argv, code):
    subs = {"tmp": tmp_path, "port": _closed_port()}
    if any("{damaged}" in a for a in argv):
        subs["damaged"] = _damaged(tmp_path)
    if any("{family}" in a for a in argv):
        subs["family"] = _family(tmp_path)
    rc = main([command, *[a.format(**subs) for a in argv]])
    err = [line for line in capsys.readouterr().err.strip().splitlines() if "warning:" not in line]
    assert rc == code
    if code in (2, 3):
        assert len(err) == 1 and err[0].startswith(f"nanoptera {command}: error: "), err


def test_usage_errors_are_one_line(capsys):
    with pytest.raises(SystemExit) as e:
        main(["simulate", "--beads", "1e9"])   # not an integer: argparse's own error
    err = capsys.readouterr().err.strip().splitlines()
    assert e.value.code == 2 and len(err) == 1 and "--beads" in err[0]


def test_help_states_the_convention(capsys):
    with pytest.raises(SystemExit):
        main(["--help"])
    out = capsys.readouterr().out
    assert EXIT_CODES in out
    for code in "0123":
        assert f"\n  {code}  " in out
