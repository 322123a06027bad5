"""FFT backends chosen by name: ``"pyfftw"``, ``"scipy"``, ``"numpy"``.

The wave solver only needs two transforms on real data:

* ``dct1(x)`` -- the unnormalized type-I discrete cosine transform
  ``y_k = x_0 + (-1)^k x_{n-1} + 2 sum_{j=1}^{n-2} x_j cos(pi j k/(n-1))``
  (FFTW's ``REDFT00``). It is the real FFT of the even extension of ``x`` to a
  periodic grid of ``N = 2(n-1)`` points, so it applies the Fourier multiplier
  of eq. (37)/eq. (38) to even profiles R(xi) = R(-xi) at half the cost; it is its own
  inverse up to the factor ``N``.
* ``dst1(x)`` -- the unnormalized type-I discrete sine transform
  ``y_k = 2 sum_{j=0}^{n-1} x_j sin(pi (j+1)(k+1)/(n+1))`` (FFTW's ``RODFT00``): with ``dct1``
  it evaluates an even profile at points shifted off the grid (the real-space residual);
* ``rfft(x)`` / ``irfft(X, n)`` on full periodic grids (interpolation, tails).

``pyfftw`` plans are built once per ``(kind, size, dtype)`` and cached; FFTW
wisdom is loaded from and saved to the file named in :mod:`nanoptera.config`. The backend
uses ``pyfftw.FFTW`` alone: it loads pyfftw's compiled core, ``pyfftw.pyfftw``, without the
package's ``__init__``, which imports ``pyfftw.interfaces`` and with it ``scipy.fftpack`` and,
where dask is installed, ``dask.array`` (1.2-1.9 s of a 2 s start; :func:`load_pyfftw`).
``numpy`` has no DCT; its ``dct1`` goes through ``rfft`` of the even extension.

Examples
--------
>>> import numpy as np
>>> from nanoptera.waves.fft import get_backend
>>> x = np.arange(5.0)
>>> bool(np.allclose(get_backend("pyfftw").dct1(x), get_backend("scipy").dct1(x)))
True
"""
from __future__ import annotations

import atexit
import importlib.machinery
import importlib.util
import os
import pickle
import sys
import threading

import numpy as np

from .. import config
from .._validation import check_choice

__all__ = ["FFTBackend", "PyFFTWBackend", "ScipyBackend", "NumpyBackend", "get_backend", "BACKENDS",
           "load_pyfftw"]


def load_pyfftw():
    """pyfftw's compiled core ``pyfftw.pyfftw`` (``FFTW``, ``empty_aligned``, the wisdom functions).

    ``import pyfftw`` runs the package's ``__init__``, which imports ``pyfftw.builders`` and
    ``pyfftw.interfaces``; the latter imports ``scipy.fftpack`` and, where dask is installed,
    ``dask.array.fft`` (for ``pyfftw.interfaces.dask_fft``), whatever the caller uses. The core
    needs none of them, so it is loaded from its file under its own name; a later
    ``import pyfftw`` finds it in ``sys.modules`` and uses the same module. Where that is not
    possible (pyfftw already imported, or laid out otherwise) it is ``import pyfftw``.
    """
    if "pyfftw" in sys.modules or "pyfftw.pyfftw" in sys.modules:
        import pyfftw

        return pyfftw
    spec = importlib.util.find_spec("pyfftw")  # locates the package without running its __init__
    folder = (spec.submodule_search_locations or [None])[0] if spec is not None else None
    paths = [os.path.join(folder, "pyfftw" + suffix) for suffix in importlib.machinery.EXTENSION_SUFFIXES] \
        if folder else []
    path = next((f for f in paths if os.path.exists(f)), None)
    if path is None:
        import pyfftw

        return pyfftw
    core_spec = importlib.util.spec_from_file_location("pyfftw.pyfftw", path)
    core = importlib.util.module_from_spec(core_spec)
    sys.modules["pyfftw.pyfftw"] = core
    try:
        core_spec.loader.exec_module(core)
    except Exception:  # not the layout expected: the ordinary import
        del sys.modules["pyfftw.pyfftw"]
        import pyfftw

        return pyfftw
    return core


class FFTBackend:
    """Interface: ``dct1``, ``rfft``, ``irfft`` on float64 data. Subclasses set ``name``."""

    name = "abstract"

    def dct1(self, x: np.ndarray) -> np.ndarray:  # pragma: no cover - interface
        raise NotImplementedError

    def dst1(self, x: np.ndarray) -> np.ndarray:  # pragma: no cover - interface
        raise NotImplementedError

    def rfft(self, x: np.ndarray) -> np.ndarray:  # pragma: no cover - interface
        raise NotImplementedError

    def irfft(self, X: np.ndarray, n: int) -> np.ndarray:  # pragma: no cover - interface
        raise NotImplementedError

    def cosine_filter(self, f: np.ndarray, sym: np.ndarray) -> np.ndarray:
        """dct1(sym * dct1(f)): a real even Fourier multiplier (``sym`` already divided by N)."""
        return self.dct1(sym * self.dct1(f))

    def irfft_of_product(self, Y: np.ndarray, phase: np.ndarray, n: int) -> np.ndarray:
        """irfft(Y * phase, n): e.g. the values of a cosine series shifted by s (phase e^{i k s})."""
        return self.irfft(Y * phase, n)

    def __repr__(self):
        return f"<{type(self).__name__} {self.name!r}>"


class NumpyBackend(FFTBackend):
    """``numpy.fft``; ``dct1`` via the real FFT of the even extension."""

    name = "numpy"

    def rfft(self, x):
        return np.fft.rfft(x)

    def irfft(self, X, n):
        return np.fft.irfft(X, n)

    def dct1(self, x):
        x = np.asarray(x, dtype=float)
        ext = np.concatenate([x, x[-2:0:-1]])
        return np.fft.rfft(ext).real

    def dst1(self, x):
        x = np.asarray(x, dtype=float)
        ext = np.concatenate([[0.0], x, [0.0], -x[::-1]])
        return -np.fft.rfft(ext).imag[1:x.size + 1]


class ScipyBackend(FFTBackend):
    """``scipy.fft`` (pocketfft), single-threaded unless ``workers`` is given."""

    name = "scipy"

    def __init__(self, workers: int | None = None):
        import scipy.fft

        self._fft = scipy.fft
        self._workers = workers

    def rfft(self, x):
        return self._fft.rfft(x, workers=self._workers)

    def irfft(self, X, n):
        return self._fft.irfft(X, n, workers=self._workers)

    def dct1(self, x):
        return self._fft.dct(np.asarray(x, dtype=float), type=1, workers=self._workers)

    def dst1(self, x):
        return self._fft.dst(np.asarray(x, dtype=float), type=1, workers=self._workers)


class PyFFTWBackend(FFTBackend):
    """pyfftw with plans cached per ``(kind, size, dtype)`` and wisdom kept on disk.

    Parameters
    ----------
    threads, planner, wisdom_path :
        Default to :func:`nanoptera.config.get` (``fftw_threads``, ``fftw_planner``,
        ``wisdom_path``).
    """

    name = "pyfftw"

    def __init__(self, threads: int | None = None, planner: str | None = None,
                 wisdom_path: str | None = None):
        settings = config.get()
        self._pyfftw = load_pyfftw()
        self.threads = settings.fftw_threads if threads is None else int(threads)
        self.planner = settings.fftw_planner if planner is None else planner
        self.wisdom_path = settings.wisdom_path if wisdom_path is None else wisdom_path
        self._plans: dict = {}
        self._lock = threading.Lock()
        self._dirty = False
        self._load_wisdom()
        atexit.register(self.save_wisdom)

    # -- wisdom -------------------------------------------------------------
    def _load_wisdom(self):
        if not self.wisdom_path or not os.path.exists(self.wisdom_path):
            return
        try:
            with open(self.wisdom_path, "rb") as fh:
                self._pyfftw.import_wisdom(pickle.load(fh))
        except Exception:  # a corrupt or foreign wisdom file only costs planning time
            pass

    def save_wisdom(self) -> None:
        """Write the accumulated FFTW wisdom to ``wisdom_path`` (if new plans were made)."""
        if not self.wisdom_path or not self._dirty:
            return
        try:
            os.makedirs(os.path.dirname(self.wisdom_path) or ".", exist_ok=True)
            tmp = self.wisdom_path + f".{os.getpid()}.tmp"
            with open(tmp, "wb") as fh:
                pickle.dump(self._pyfftw.export_wisdom(), fh)
            os.replace(tmp, self.wisdom_path)
            self._dirty = False
        except OSError:
            pass

    # -- plans --------------------------------------------------------------
    def plan(self, kind: str, n: int, dtype=np.float64):
        """The cached plan for ``kind`` in {"dct1", "dst1", "rfft", "irfft"} at logical size ``n``."""
        key = (kind, int(n), np.dtype(dtype).str)
        plan = self._plans.get(key)
        if plan is not None:
            return plan
        with self._lock:
            plan = self._plans.get(key)
            if plan is None:
                pf = self._pyfftw
                flags = (self.planner,)
                if kind in ("dct1", "dst1"):
                    a = pf.empty_aligned(n, dtype="float64")
                    b = pf.empty_aligned(n, dtype="float64")
                    plan = pf.FFTW(a, b, direction="FFTW_REDFT00" if kind == "dct1" else "FFTW_RODFT00", flags=flags,
                                   threads=self.threads)
                elif kind == "rfft":
                    a = pf.empty_aligned(n, dtype="float64")
                    b = pf.empty_aligned(n // 2 + 1, dtype="complex128")
                    plan = pf.FFTW(a, b, direction="FFTW_FORWARD", flags=flags, threads=self.threads)
                elif kind == "irfft":
                    a = pf.empty_aligned(n // 2 + 1, dtype="complex128")
                    b = pf.empty_aligned(n, dtype="float64")
                    plan = pf.FFTW(a, b, direction="FFTW_BACKWARD", flags=flags + ("FFTW_DESTROY_INPUT",),
                                   threads=self.threads)
                else:
                    raise ValueError(f"kind must be one of ['dct1', 'dst1', 'irfft', 'rfft']; got {kind!r}")
                self._plans[key] = plan
                self._dirty = True
        return plan

    def _run(self, kind, n, x):
        plan = self.plan(kind, n)
        with self._lock:
            plan.input_array[:] = x
            plan.execute()
            return plan.output_array.copy()

    def dct1(self, x):
        x = np.asarray(x, dtype=float)
        return self._run("dct1", x.shape[0], x)

    def dst1(self, x):
        x = np.asarray(x, dtype=float)
        return self._run("dst1", x.shape[0], x)

    def cosine_filter(self, f, sym):
        """Both transforms on one plan, the multiplier applied in place between them."""
        plan = self.plan("dct1", f.shape[0])
        with self._lock:
            plan.input_array[:] = f
            plan.execute()
            np.multiply(plan.output_array, sym, out=plan.input_array)
            plan.execute()
            return plan.output_array.copy()

    def rfft(self, x):
        x = np.asarray(x, dtype=float)
        return self._run("rfft", x.shape[0], x)

    def irfft(self, X, n):
        plan = self.plan("irfft", n)
        with self._lock:
            plan.input_array[:] = X
            plan.execute()
            return plan.output_array / n

    def irfft_of_product(self, Y, phase, n):
        """The product written into the plan's input (no temporary)."""
        plan = self.plan("irfft", n)
        with self._lock:
            np.multiply(Y, phase, out=plan.input_array)
            plan.execute()
            return plan.output_array / n


BACKENDS = {"pyfftw": PyFFTWBackend, "scipy": ScipyBackend, "numpy": NumpyBackend}
_instances: dict[str, FFTBackend] = {}


def get_backend(name: str | FFTBackend = "pyfftw", *, fresh: bool = False) -> FFTBackend:
    """Return the shared backend instance for ``name`` (or ``name`` itself if it is a backend).

    Parameters
    ----------
    name : {"pyfftw", "scipy", "numpy"} or FFTBackend
    fresh : bool
        Build a new instance (e.g. after :func:`nanoptera.config.set`).
    """
    if isinstance(name, FFTBackend):
        return name
    check_choice("backend", name, BACKENDS)
    if fresh or name not in _instances:
        _instances[name] = BACKENDS[name]()
    return _instances[name]
