"""One vocabulary: every command-line option is named after the keyword argument it sets
(``--n-beads`` -> ``n_beads``), older spellings are hidden aliases, and the JSON of a result
uses the names of its Python attributes; the exceptions are listed here with their reason."""
from __future__ import annotations

import argparse
import dataclasses
import inspect

import pytest

from nanoptera.cli import _COMMANDS, _parser, main


def _calls():
    """Subcommand -> the Python callables whose keyword arguments its options set."""
    from nanoptera.cli.check import check_file
    from nanoptera.cli.figures import run_figures
    from nanoptera.families.antiresonance import locate_antiresonance
    from nanoptera.families.release import verify_family
    from nanoptera.families.trace import BoxOptions, trace
    from nanoptera.figures.family import plot_family
    from nanoptera.figures.fig_attenuation import plot_attenuation_map
    from nanoptera.lattice import Chain, simulate
    from nanoptera.reduced import compare_to_lattice, predict
    from nanoptera.stability import FloquetOptions, StabilityOptions, stability_of
    from nanoptera.stability.branch import write_stability
    from nanoptera.sweeps import ChartSettings, Grid, RunSettings, attenuation_map, run_sweep, stability_chart
    from nanoptera.waves import canonical_tail, solve_wave, verify
    from continuation import ContinuationOptions

    sweep = (Grid.impact, RunSettings, run_sweep)
    calls = {
        "simulate": (Chain, simulate),
        "wave": (solve_wave, canonical_tail, verify),
        "trace": (trace, BoxOptions, ContinuationOptions),
        "antiresonance": (locate_antiresonance, BoxOptions),
        "verify": (verify_family,),
        "plot": (plot_family,),
        "map": (predict, compare_to_lattice),
        "sweep": sweep,
        "attenuation-map": (attenuation_map, plot_attenuation_map, *sweep),
        "figures": (run_figures,),
        "check": (check_file,),
        "stability": (stability_of, StabilityOptions, FloquetOptions, write_stability),
        "stability-chart": (stability_chart, Grid.waves, ChartSettings, run_sweep),
    }
    return {k: v for k, v in calls.items() if k in _COMMANDS}


def _parameters(f) -> set[str]:
    if dataclasses.is_dataclass(f):
        return {x.name for x in dataclasses.fields(f)}
    return set(inspect.signature(f).parameters)


#: options of every command that set no keyword argument: they choose what is printed or written
CLI_ONLY = {
    "json": "print the result as one JSON object",
    "quiet": "no progress or notes on stderr",
    "progress": "the progress bar on stderr also when it is not a terminal",
    "allow_large": "lifts the memory/time budget (nanoptera._validation.allow_large, a context)",
    "overwrite": "replace an output file (the library's functions take overwrite= where they write)",
    "plot": "draw a figure of the result (nanoptera.figures)",
    "units": "print in SI units (nanoptera.units), a view of the result",
    "material": "the bead of --units si (nanoptera.units.MATERIALS)",
    "radius": "the bead of --units si",
    "wall": "the bead of --units si",
    "shell_mass": "the bead of --units si",
}

#: (subcommand, dest) -> why the option sets no keyword argument of the same name
EXCEPTIONS = {
    ("simulate", "stop_settled"): "sets stop=LastBeadSettled()",
    ("simulate", "plot_field"): "what --plot draws",
    ("simulate", "plot_every"): "the sampling of the --plot figure (the record's interval)",
    ("simulate", "v0"): "InitialState.impulse(chain, v0)",
    ("wave", "eps"): "the coupling of the physical chain for --units si",
    ("wave", "canonical_tail"): "calls canonical_tail(...) as well",
    ("wave", "verify"): "calls verify(wave, t_end) as well",
    ("trace", "newton_tol"): "options.newton.tol (NewtonOptions.tol of the corrector)",
    ("trace", "stability"): "options.stability = FloquetMonitor()",
    ("verify", "file"): "the positional path",
    ("plot", "file"): "the positional path",
    ("map", "compare"): "calls compare_to_lattice(...) instead of predict(...) alone",
    ("map", "peak0"): "predict's peak0 (positional)",
    ("check", "file"): "the positional path",
    ("stability", "file"): "the positional family file (stability of its stored points)",
    ("stability", "geometry"): "stability_of's geometry",
    ("stability", "points"): "the stored solutions analysed (refined_wave(stored, j, refine))",
    ("stability", "refine"): "refined_wave(stored, j, refine)",
    ("stability", "name"): "read_branch(path, name)",
    ("stability", "no_write"): "skips write_stability(...)",
    ("stability-chart", "no_tail"): "ChartSettings(tail=False)",
}


def _options(sub: argparse.ArgumentParser):
    """(dest, shown long option, hidden aliases) of every option and positional of ``sub``."""
    shown, hidden = {}, {}
    for a in sub._actions:
        if a.dest in ("help", "option_of", "func") or isinstance(a, argparse._SubParsersAction):
            continue
        longs = [s for s in a.option_strings if s.startswith("--")] or [a.dest]
        if a.help == argparse.SUPPRESS:
            hidden.setdefault(a.dest, []).extend(longs)
        else:
            shown[a.dest] = longs
    return shown, hidden


def _subparsers():
    p = _parser(None)
    sub = next(a for a in p._actions if isinstance(a, argparse._SubParsersAction))
    return sub.choices


def test_every_subcommand_says_which_functions_it_calls():
    assert set(_calls()) == set(_COMMANDS)


@pytest.mark.parametrize("command", sorted(_COMMANDS))
def test_options_are_named_after_the_keyword_arguments(command):
    calls = _calls()[command]
    params = set().union(*(_parameters(f) for f in calls))
    shown, hidden = _options(_subparsers()[command])
    for dest, longs in shown.items():
        if dest in CLI_ONLY or (command, dest) in EXCEPTIONS:
            continue
        assert dest in params, f"{command} {longs[0]}: no keyword {dest!r} in {[f.__name__ for f in calls]}"
        if longs != [dest]:  # an option, not a positional
            assert longs == ["--" + dest.replace("_", "-")], \
                f"{command}: option {longs} sets {dest!r}: name it --{dest.replace('_', '-')}"
    assert set(hidden) <= set(shown), f"{command}: a hidden alias of no shown option: {hidden}"


def test_the_exceptions_are_current():
    parsers = _subparsers()
    for command, dest in EXCEPTIONS:
        assert dest in _options(parsers[command])[0], f"{command} {dest}: no longer an option"


@pytest.mark.parametrize("argv, dest, value", [
    (["sweep", "--eps", "0.1", "--nu", "0.5", "--out", "x.h5"], "store", "x.h5"),
    (["sweep", "--eps", "0.1", "--nu", "0.5", "--workers", "3"], "n_workers", 3),
    (["map", "--a0", "0.5"], "peak0", 0.5),
    (["simulate", "--beads", "12", "--plain", "3"], "n_beads", 12),
])
def test_other_spellings_still_work_and_are_hidden(argv, dest, value, capsys):
    args = _parser({_COMMANDS[argv[0]][0]}).parse_args(argv)
    assert getattr(args, dest) == value
    with pytest.raises(SystemExit):
        main([argv[0], "--help"])
    assert argv[-2] not in capsys.readouterr().out.split()


def test_a_hidden_alias_keeps_the_default(tmp_path):
    args = _parser({"sweep"}).parse_args(["sweep", "--eps", "0.1", "--nu", "0.5"])
    assert args.store is None and args.n_workers is None


def test_an_error_names_the_shown_option(capsys):
    assert main(["sweep", "--eps", "0.1", "--nu", "0.5", "--out", "r.csv"]) == 2
    assert "--store must name an HDF5 file" in capsys.readouterr().err


# --------------------------------------------------------------------------- JSON keys
#: JSON key -> why it is not an attribute of the result (a view of one, or of a nested one)
JSON_EXCEPTIONS = {
    "Wave": {
        "tail_sinusoid_wavenumber": "tail.wavenumber (the nested TailFit)",
        "tail_fit_quality": "tail.quality (the nested TailFit)",
    },
    "TraceResult": {
        "param": "branch.param", "fixed": "the fixed parameters of branch.params",
        "points": "len(branch)", "folds": "the parameter at each of branch.folds",
        "events": "branch.special_points other than folds, as dicts",
        "range": "the smallest and largest parameter of branch.records",
    },
    "AntiresonanceResult": {"points": "len(trace.branch), as in trace's JSON"},
    "SweepResult": {"eps": "grid.eps", "nu": "grid.nu",
                    "point_status": "point_statuses(): the strings of the int8 codes in point_status"},
    "SimulationResult": {
        "v_last_max": "records['v_last_max']", "t_last_max": "records['t_last_max']",
        "primary_amplitude": "records['primary_amplitude']", "primary_time": "records['primary_time']",
        "momentum_drift": "momentum_final - momentum_initial",
        "chain": "chain, as a dict of its fields and v0",
    },
}


#: keys every command's JSON may add to its result's attributes
JSON_EVERY = {"tolerance": "the tolerances used and the errors they buy (docs/tolerances.md)"}


def _attributes(obj) -> set[str]:
    return {a for a in dir(obj) if not a.startswith("_")} | set(JSON_EVERY)


def _json(capsys, argv):
    import json

    capsys.readouterr()
    assert main(argv) == 0
    return json.loads(capsys.readouterr().out)


def test_wave_json_keys_are_its_attributes():
    from nanoptera.waves import solve_wave

    w = solve_wave(0.05, 1.0)
    extra = set(w.summary()) - _attributes(w) - set(JSON_EXCEPTIONS["Wave"])
    assert not extra, f"Wave.summary() keys that are no attribute: {sorted(extra)}"


def test_simulate_json_keys_are_the_result_attributes(capsys):
    import json

    from nanoptera.lattice import Chain, simulate

    assert main(["simulate", "--n-beads", "8", "--n-plain", "4", "--t-end", "2", "--json", "--quiet"]) == 0
    out = json.loads(capsys.readouterr().out)
    res = simulate(Chain(n_beads=8, n_plain=4), 0.1)
    extra = set(out) - _attributes(res) - set(JSON_EXCEPTIONS["SimulationResult"])
    assert not extra, f"simulate --json keys that are no attribute of SimulationResult: {sorted(extra)}"


SMALL = ["--n-points", "384", "--L-target", "30"]


def test_trace_and_antiresonance_json_keys_are_their_attributes(capsys):
    from nanoptera.families.antiresonance import locate_antiresonance
    from nanoptera.families.trace import BoxOptions, default_options, trace

    box = BoxOptions(n_points=384, L_target=30.0)
    t = trace("nu", 0.05, 0.3, c=1.0, box=box, options=default_options(max_steps=2))
    out = _json(capsys, ["trace", "--param", "nu", "--start", "0.05", "--stop", "0.3", "--c", "1",
                         "--max-steps", "2", "--json", "--quiet", *SMALL])
    assert not set(out) - _attributes(t) - set(JSON_EXCEPTIONS["TraceResult"])
    a = locate_antiresonance(1, 1.0, box=box)
    out = _json(capsys, ["antiresonance", "--json", *SMALL])
    assert not set(out) - _attributes(a) - set(JSON_EXCEPTIONS["AntiresonanceResult"])


def test_sweep_json_keys_are_the_result_attributes(capsys):
    from nanoptera.sweeps import Grid, RunSettings, run_sweep

    argv = ["--eps", "0.1", "--nu", "0.5", "--scheduler", "serial", "--n-beads", "20", "--n-plain", "5"]
    out = _json(capsys, ["sweep", *argv, "--json", "--quiet"])
    r = run_sweep(Grid([0.1], [0.5]), "v_last_max", RunSettings(n_beads=20, n_plain=5), scheduler="serial")
    assert not set(out) - _attributes(r) - set(JSON_EXCEPTIONS["SweepResult"])
