"""Step-size control of :func:`continuation.continuation`: the rule the driver applies after
each accepted and each rejected step, public so that a caller that runs the driver in segments
(and restarts it between them) takes the steps the driver would have taken.

After an accepted step of length ``ds`` whose corrector took ``n`` Newton iterations::

    ds_next = clip(ds * clip(newton_target / n, ds_shrink, ds_grow), ds_min, ds_max)

(``n = 0``, a start already on the branch: the factor is ``ds_grow``); after a rejected try
``ds_next = ds * ds_shrink`` (the driver ends the branch when that falls below ``ds_min``). The
constants are :class:`~continuation.ContinuationOptions` fields.
"""
from __future__ import annotations

__all__ = ["adapted_step", "rejected_step"]


def adapted_step(ds: float, n_newton: float, options) -> float:
    """The step after an accepted step of length ``|ds|`` that took ``n_newton`` Newton
    iterations (the module docstring's rule), in ``[options.ds_min, options.ds_max]``.

    Parameters
    ----------
    ds : float
        Length of the accepted step (its sign is ignored).
    n_newton : float
        Newton iterations of its corrector.
    options : ContinuationOptions
        ``newton_target``, ``ds_shrink``, ``ds_grow``, ``ds_min``, ``ds_max``.

    Examples
    --------
    >>> from continuation import ContinuationOptions
    >>> o = ContinuationOptions(ds=0.1, ds_max=0.5, newton_target=3, ds_grow=1.5)
    >>> adapted_step(0.1, 2, o), adapted_step(0.1, 6, o), adapted_step(0.4, 1, o)
    (0.15000000000000002, 0.05, 0.5)
    """
    factor = options.newton_target / n_newton if n_newton > 0 else options.ds_grow
    factor = min(max(factor, options.ds_shrink), options.ds_grow)
    return min(max(abs(ds) * factor, options.ds_min), options.ds_max)


def rejected_step(ds: float, options) -> float:
    """The step to retry with after a rejected try of length ``|ds|``: ``|ds| * ds_shrink``
    (not clipped: below ``options.ds_min`` the driver gives up)."""
    return abs(ds) * options.ds_shrink
