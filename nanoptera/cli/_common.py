"""Helpers shared by the subcommands: JSON output, errors that name the option, progress."""
from __future__ import annotations

import argparse
import json
import sys

__all__ = ["emit_json", "to_jsonable", "option_names", "name_the_option", "check_store_name",
           "HDF5_SUFFIXES", "add_quiet", "progress_bar", "compile_note", "COMPILE_NOTE",
           "add_allow_large", "add_alias", "add_progress", "bar_of", "time_bar", "StageBar"]


def add_allow_large(parser) -> None:
    """The ``--allow-large`` option (run what exceeds the memory or time budget)."""
    parser.add_argument("--allow-large", action="store_true",
                        help="run a request beyond this machine's memory or time budget anyway")


def add_alias(parser, alias: str, dest: str, **kwargs) -> None:
    """A hidden option ``alias`` writing into ``dest`` (an older spelling of an option, kept so
    that scripts keep working; ``--help`` shows only the option named after the keyword)."""
    parser.add_argument(alias, dest=dest, default=argparse.SUPPRESS, help=argparse.SUPPRESS, **kwargs)


#: the file names an HDF5 store may have
HDF5_SUFFIXES = (".h5", ".hdf5", ".nc")


def check_store_name(name: str, path) -> None:
    """Refuse, before any run, a store (HDF5) named like another kind of file (``--out t.txt``)."""
    from pathlib import Path

    if path is not None and Path(path).suffix.lower() not in HDF5_SUFFIXES:
        raise ValueError(f"{name} must name an HDF5 file ({', '.join(HDF5_SUFFIXES)}); got {str(path)!r}")


#: said once on stderr before a command first compiles the lattice kernels on a machine
COMPILE_NOTE = "compiling the lattice kernels, once per machine, about 10 s"


def __getattr__(name: str):
    # nanoptera._json imports numpy: not needed to build the parser or print --help
    if name == "to_jsonable":
        from nanoptera._json import to_jsonable

        return to_jsonable
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def emit_json(obj, stream=None) -> None:
    """Print one JSON object on one line (numpy values made plain, NaN and inf as null)."""
    from nanoptera._json import to_jsonable
    stream = stream or sys.stdout
    stream.write(json.dumps(to_jsonable(obj), allow_nan=False) + "\n")
    stream.flush()


def option_names(parser: argparse.ArgumentParser) -> dict[str, str]:
    """Parameter name -> command-line option, for every option of ``parser`` (``t_end`` -> ``--t-end``).

    A subcommand whose errors use other names (an API parameter that is not the
    option's ``dest``) adds them with ``set_defaults(option_of={...})``.
    """
    names = {}
    for action in parser._actions:
        long = [s for s in action.option_strings if s.startswith("--")]
        if long and action.dest not in ("help", argparse.SUPPRESS):
            if action.help == argparse.SUPPRESS:  # a hidden alias: the shown option names it
                names.setdefault(action.dest, long[0])
            else:
                names[action.dest] = long[0]
    return names


def name_the_option(message: str, names: dict[str, str]) -> str:
    """``message`` with its leading parameter name told as the option the user typed.

    ``"nu must be in (0, inf)"`` -> ``"--nu must be in (0, inf)"``;
    ``"t_end must be in (0, inf)"`` -> ``"--t-end: t_end must be in (0, inf)"`` (the
    parameter stays, so the message still matches the API's; so does ``|ds|``, an absolute
    value). Other messages are unchanged.

    Examples
    --------
    >>> name_the_option("n_beads must be an integer in [2, inf); got 1", {"n_beads": "--n-beads"})
    '--n-beads: n_beads must be an integer in [2, inf); got 1'
    >>> name_the_option("|ds| must be in [ds_min, ds_max] = [1e-07, 0.02]; got ds=-1.0", {"ds": "--ds"})
    '--ds: |ds| must be in [ds_min, ds_max] = [1e-07, 0.02]; got ds=-1.0'
    >>> name_the_option("nu must be in (0, inf); got 0.0", {"nu": "--nu"})
    '--nu must be in (0, inf); got 0.0'
    """
    word, sep, rest = message.partition(" ")
    option = names.get(word.strip("|"))  # "|ds| must be ..." names ds
    if option is None:
        return message
    if option == "--" + word:
        return option + sep + rest
    return f"{option}: {message}"


def add_quiet(parser: argparse.ArgumentParser) -> None:
    """``--quiet``: no progress on stderr (and no compile note)."""
    parser.add_argument("--quiet", action="store_true",
                        help="no progress bar or notes on stderr (results and errors only)")


def add_progress(parser: argparse.ArgumentParser, quiet: bool = True) -> None:
    """``--progress`` (the bar also when stderr is not a terminal) and, with ``quiet``, ``--quiet``."""
    parser.add_argument("--progress", action="store_true",
                        help="show the progress bar on stderr even when it is not a terminal (default: on a "
                             "terminal, after 2 s)")
    if quiet:
        add_quiet(parser)


def bar_of(args, total: float, desc: str, *, unit: str = "it", bar_format: str | None = None):
    """The progress bar of a command (:func:`progress_bar` with its ``--quiet`` and ``--progress``)."""
    return progress_bar(bool(getattr(args, "quiet", False)), total, desc, unit=unit,
                        force=bool(getattr(args, "progress", False)), bar_format=bar_format)


#: a bar over a run's time: t reached of t_end
_TIME_FORMAT = "{desc}: {percentage:3.0f}%|{bar}| t = {n:.5g} of {total:.5g} [{elapsed}<{remaining}]"


def time_bar(args, t_end: float, desc: str):
    """``(bar, progress)``: a bar over a run's time and the ``progress(t, t_end)`` that moves it
    (None when no bar is shown, so that the run is not watched at all)."""
    bar = bar_of(args, t_end, desc, unit="time", bar_format=_TIME_FORMAT)
    if isinstance(bar, _NoBar):
        return bar, None

    def progress(t: float, _t_end: float) -> None:
        bar.update(min(t, t_end) - bar.n)

    return bar, progress


class StageBar:
    """A bar over the stages of a command (``["solve", "release"]``), the running stage named;
    :meth:`time` is the ``progress(t, t_end)`` of a lattice run inside a stage (None without a bar).

    >>> import argparse
    >>> st = StageBar(argparse.Namespace(quiet=True), ["solve"], "wave")
    >>> with st.stage("solve"):
    ...     pass
    >>> st.time is None
    True
    """

    def __init__(self, args, stages, desc: str):
        self.desc = desc
        self.bar = bar_of(args, len(stages), desc, unit="stage")
        self.time = None if isinstance(self.bar, _NoBar) else self._time

    def _time(self, t: float, t_end: float) -> None:
        self.bar.set_postfix_str(f"t = {t:.5g} of {t_end:.5g}")

    def stage(self, name: str):
        import contextlib

        @contextlib.contextmanager
        def running():
            self.bar.set_description_str(f"{self.desc}: {name}")
            yield
            self.bar.set_postfix_str("")
            self.bar.update(1)

        return running()

    def close(self) -> None:
        self.bar.close()


class _NoBar:
    """What :func:`progress_bar` gives when there is no bar to show."""

    n = 0

    def update(self, n: float = 1) -> None:
        self.n += n

    def set_postfix_str(self, s: str = "", refresh: bool = True) -> None:
        pass

    def set_description_str(self, s: str = "", refresh: bool = True) -> None:
        pass

    def close(self) -> None:
        pass


def progress_bar(quiet: bool, total: float, desc: str, *, unit: str = "it", force: bool = False,
                 bar_format: str | None = None):
    """A tqdm bar on stderr, shown after 2 s when stderr is a terminal (always with ``force``),
    never with ``quiet``; otherwise an object with the same ``update``/``close`` that shows
    nothing."""
    if quiet or not (force or sys.stderr.isatty()):
        return _NoBar()
    from tqdm import tqdm

    return tqdm(total=total, desc=desc, unit=unit, file=sys.stderr, dynamic_ncols=True,
                delay=0.0 if force else 2.0, smoothing=0.05, bar_format=bar_format)


def compile_note(quiet: bool, *, method: str = "dop853", samples: bool = False, stream=None) -> bool:
    """Say :data:`COMPILE_NOTE` on stderr if the lattice kernel that ``method`` runs (with or
    without ``samples``) is not compiled on this machine yet (numba's cache holds none for this source); returns whether
    it was said."""
    if quiet:
        return False
    from nanoptera.lattice.simulation import kernels_compiled

    if kernels_compiled(samples, method=method):
        return False
    print(COMPILE_NOTE, file=stream or sys.stderr, flush=True)
    return True
