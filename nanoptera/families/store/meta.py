"""What each dataset of a family file holds: its ``long_name`` and ``units``.

One table for the file itself (the attributes written with each dataset) and for
:func:`nanoptera.families.open_dataset`.  The model is dimensionless (kappa = 1, unit masses,
unit contact stiffness: eqs. (33)-(36) of the paper), so lengths, strains and speeds have units
``"1"``; box lengths are counted in lattice sites.
"""
from __future__ import annotations

__all__ = ["COLUMN_META", "PROFILE_META", "ROW_META", "describe", "described", "unknowns_text",
           "profile_stride", "profile_note"]

#: (long_name, units) of the record columns the families package writes
COLUMN_META: dict[str, tuple[str, str]] = {
    "nu": ("mass ratio nu of the inner resonator", "1"),
    "c": ("wave speed c in sites per unit time", "1"),
    "amplitude": ("strain amplitude R_max", "1"),
    "tail_amplitude": ("tail amplitude (least-squares far-field fit)", "1"),
    "tail_phase": ("tail phase atan2(b, a) of the far-field fit", "rad"),
    "tail_signed": ("signed tail coefficient of cos(k0 (xi - L/2))", "1"),
    "residual": ("relative residual ||G||_inf / ||u||_inf of eqs. (35)-(36)", "1"),
    "L": ("box length L in sites", "1"),
    "k0": ("resonant tail wavenumber k0 (rad per site)", "1"),
    "wavelengths": ("number of tail wavelengths in the box", "1"),
    "s": ("arclength of the continuation", "1"),
    "ds": ("arclength step taken to reach the point", "1"),
    "n_newton": ("Newton iterations of the corrector", "1"),
    "n_krylov": ("Krylov (GMRES) iterations of the corrector", "1"),
    "norm": ("norm of the solution vector used by the driver", "1"),
    "fold_test": ("fold test function (parameter component of the tangent)", "1"),
    "box_scale": ("box scale s = L / L0", "1"),
    "tail_wavenumber": ("measured tail wavenumber k_tail (rad per site)", "1"),
    "tail_hold": ("box held to the measured tail (1) or to k0 (0)", "1"),
    "tail_window": ("first grid node j0 of the tail-wavenumber fit", "1"),
    "canonical_tail": ("canonical tail amplitude (minimum over the box phase)", "1"),
    "canonical_box_phase": ("box phase of the canonical tail", "1"),
    "real_space_residual": ("residual of eqs. (35)-(36) off the grid, relative to max R_+^{3/2}", "1"),
    "grid_residual": ("residual of eqs. (35)-(36) on the grid nodes, relative to max R", "1"),
    "tolerance_reached": ("location tolerance reached (1) or not (0)", "1"),
    "test_value": ("test function value at the located point", "1"),
    "tangent_p": ("parameter component of the tangent at the located point", "1"),
}
PROFILE_META = {
    "R": ("strain R(xi) of the outer chain, Delta_i(t) = R(i - c t)", "1"),
    "S": ("inner-resonator displacement S(xi), d_i(t) = S(i - c t) (eq. (38))", "1"),
    "u": ("unknown vector of the continuation", "1"),
    "tangent_u": ("tangent of the branch at the located point (solution part)", "1"),
}


#: (long_name, units) of the index and text datasets of each group
ROW_META = {
    "point": ("point index along the branch", "1"),
    "solution": ("index of the stored solution", "1"),
    "point_of_solution": ("record index (point) of the stored solution", "1"),
    "special": ("index of the special point", "1"),
    "special_point": ("index of the first record after the special point", "1"),
    "unknown": ("index into the unknown vector u", "1"),
    "node": ("half-grid node index j of the profiles, xi_j = j L/N", "1"),
    "xi": ("travelling-wave coordinate xi = i - c t", "1"),
    "kind": ("kind of special point (fold, event, bp, bound, ...)", "1"),
    "name": ("name of special point (fold, tail_minimum, ...)", "1"),
    "data": ("data of the special point (JSON)", "1"),
    "text_crc32": ("CRC-32 of the row's strings (data, kind, name joined by U+001F)", "1"),
}


def described(long_name: str, units: str = "1") -> dict[str, str]:
    """The attributes ``{"long_name": ..., "units": ...}``."""
    return {"long_name": long_name, "units": units}


def describe(name: str) -> dict[str, str]:
    """``long_name`` and ``units`` of a record column, a profile or an index dataset.

    Examples
    --------
    >>> describe("amplitude")
    {'long_name': 'strain amplitude R_max', 'units': '1'}
    >>> describe("event:tail_minimum")["long_name"]
    'test function of the event tail_minimum (zero at the event)'
    """
    if name.startswith("event:"):
        return described(f"test function of the event {name[6:]} (zero at the event)")
    meta = PROFILE_META.get(name) or COLUMN_META.get(name) or ROW_META.get(name)
    return described(*(meta or (name.replace("_", " "), "1")))


def unknowns_text(grid: dict, n_u: int) -> str:
    """What the entries of the unknown vector u are (the ``layout`` attribute of ``u``)."""
    n = grid.get("n_points")
    if not n:
        return "R on the half grid"
    half = n // 2 + 1
    text = f"u[0:{half}] is R at the nodes xi_j = j L/N, j = 0..N/2 (N = {n})"
    if n_u == half + 1:
        text += f"; u[{half}] is the box scale s = L/L0"
    return text


def profile_stride(grid: dict, n_prof: int) -> int | None:
    """The k of profiles stored at every k-th half-grid node (None where the grid is unknown)."""
    n = grid.get("n_points")
    if not n or n_prof < 1:
        return None
    half = n // 2 + 1
    return next((k for k in range(1, half + 1) if -(-half // k) == n_prof), None)


def profile_note(n_u: int, n_prof: int | None, stride: int | None) -> str | None:
    """Why u and the profiles differ in length (the ``note`` attribute of ``u``), or None."""
    if not n_prof or n_u == n_prof:
        return None
    return (f"u has {n_u} entries, the profiles R, S, xi {n_prof}: the profiles keep the half-grid "
            f"nodes j = 0, k, 2k, ... (k = {stride}) and not the box scale")
