import json
import subprocess
import sys

from nanoptera.cli import main


def test_simulate_json(capsys):
    rc = main(["simulate", "--beads", "30", "--plain", "10", "--eps", "0.05", "--nu", "0.128",
               "--v0", "1", "--t-end", "50", "--json"])
    out = json.loads(capsys.readouterr().out)
    assert rc == 0 and out["status"] == 0
    assert len(out["primary_amplitudes"]) == len(out["primary_times"]) == 29
    for key in ("v_last_max", "energy_relative_drift", "rhs_evals", "wall_s"):
        assert key in out
    assert out["energy_relative_drift"] < 1e-7


def test_simulate_methods_and_plot(tmp_path, capsys):
    png = tmp_path / "st.png"
    rc = main(["simulate", "--beads", "20", "--plain", "20", "--t-end", "30", "--method", "yoshida4",
               "--dt", "0.02", "--json", "--plot", str(png)])
    out = json.loads(capsys.readouterr().out)
    assert rc == 0 and out["method"] == "yoshida4" and png.stat().st_size > 1000
    png2 = tmp_path / "v.png"
    assert main(["simulate", "--beads", "20", "--t-end", "20", "--plain", "5", "--stop-settled",
                 "--plot", str(png2), "--plot-field", "velocity"]) == 0
    assert png2.stat().st_size > 1000


def test_simulate_bad_input_exit_code(capsys):
    assert main(["simulate", "--nu", "0"]) == 2
    assert "nu must be in" in capsys.readouterr().err
    assert main(["simulate", "--plain", "200"]) == 2
    assert main(["simulate", "--rtol", "1.5"]) == 2
    assert main(["simulate", "--t-end", "-1"]) == 2


def test_console_command_subprocess():
    p = subprocess.run([sys.executable, "-m", "nanoptera", "simulate", "--beads", "10", "--plain",
                        "4", "--t-end", "10", "--json"], capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    assert "v_last_max" in json.loads(p.stdout)
