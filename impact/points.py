"""Impact points: the face centreline, a grid over the face, points files.

Points are arrays (n, 2) of (x, y) [m] in racket axes (x from the butt along
the long axis, y across the face).  The face is the head ellipse of the
racket's properties: centre (x_c, 0), semi-axes a (along x) and b (along y).
"""
from __future__ import annotations

import numpy as np

from modalid.errors import InputError

from impact.defaults import DEFAULT_CENTERLINE_POINTS  # noqa: F401  (re-exported)

#: the named locations of a racket (``impact compare``, ``impact compare-methods``), on the long axis
LOCATIONS = ("centre", "top", "throat")
#: top and throat lie this fraction of the long semi-axis from the head centre
LOCATION_FRACTION = 0.6


def location_points(props) -> dict:
    """The named locations (x, y) [m] of a racket: centre, top, throat."""
    xc, a = props.head_center_from_butt_m, props.head_semi_axis_long_m
    return {"centre": (xc, 0.0), "top": (xc + LOCATION_FRACTION * a, 0.0),
            "throat": (xc - LOCATION_FRACTION * a, 0.0)}
#: the most impact points of one grid (a 0.2 mm grid over a tennis head; the approximate method takes about
#: 10 s and 2 GB for them)
MAX_GRID_POINTS = 2_000_000


def centerline(props, n: int = DEFAULT_CENTERLINE_POINTS) -> np.ndarray:
    """n points evenly spaced along the long axis across the face, rim to rim.

    Parameters
    ----------
    props : modalid.data.Properties
    n : int
        Number of points (>= 2); the first and last lie on the rim of the
        head ellipse, x = x_c -+ a, and an odd n includes the centre.

    Returns
    -------
    ndarray (n, 2) [m]
    """
    n = int(n)
    if n < 2:
        raise InputError(f"needs at least 2 points, got {n}", place="centerline")
    if n > MAX_GRID_POINTS:
        raise InputError(f"{n:,} points are more than the {MAX_GRID_POINTS:,} one prediction may have",
                         place="centerline")
    xc, a = props.head_center_from_butt_m, props.head_semi_axis_long_m
    x = np.linspace(xc - a, xc + a, n)
    return np.column_stack([x, np.zeros(n)])


def grid_axes(props, step_m: float):
    """The x and y axes [m] of a regular grid of spacing ``step_m`` over the face.

    The grid is centred on the face centre (x_c, 0), which is a grid node, and
    covers the head ellipse's bounding box.

    Returns
    -------
    (xs, ys) : tuple of ndarray
    """
    from modalid.ranges import as_number, check
    step = as_number(step_m, place="grid step")
    if not (np.isfinite(step) and step > 0):
        raise InputError(f"must be > 0, got {step_m!r}", place="grid step")
    check("grid_step_m", step, place="grid step", warn=False)
    xc, a, b = props.head_center_from_butt_m, props.head_semi_axis_long_m, props.head_semi_axis_cross_m
    nx, ny = int(np.floor(a / step + 1e-9)), int(np.floor(b / step + 1e-9))
    if ny < 1:
        raise InputError(f"a step of {step:g} m leaves {2 * nx + 1} x 1 grid point(s) on a face {2 * a:.3g} m "
                         f"long and {2 * b:.3g} m wide: a step in mm given as m? ({step * 1e-3:g} m if so)",
                         place="grid step")
    n_face = int(np.pi * a * b / step ** 2)
    if n_face > MAX_GRID_POINTS:
        raise InputError(f"a step of {step:g} m gives {n_face:,} impacts over the face ({2 * nx + 1} x {2 * ny + 1} "
                         f"grid), more than the {MAX_GRID_POINTS:,} one grid may have: use a step of at least "
                         f"{np.sqrt(np.pi * a * b / MAX_GRID_POINTS):.2g} m", place="grid step")
    xs = xc + step * np.arange(-nx, nx + 1)
    ys = step * np.arange(-ny, ny + 1)
    return xs, ys


def face_grid(props, step_m: float) -> np.ndarray:
    """Points of a regular grid of spacing ``step_m`` [m] inside the head ellipse.

    Returns
    -------
    ndarray (n, 2) [m]
        Ordered by x, then y; includes the face centre.
    """
    xs, ys = grid_axes(props, step_m)
    X, Y = np.meshgrid(xs, ys, indexing="ij")
    inside = props.on_face(X, Y)
    return np.column_stack([X[inside], Y[inside]])


def parse_point(text: str) -> tuple[float, float]:
    """Parse ``"X,Y"`` [m] (as given to ``--at``) into a pair of floats."""
    parts = str(text).split(",")
    try:
        if len(parts) != 2:
            raise ValueError
        x, y = float(parts[0]), float(parts[1])
    except ValueError:
        raise InputError(f"expected X,Y in metres (for example 0.51,0.02), got {text!r}", place="--at") from None
    if not (np.isfinite(x) and np.isfinite(y)):
        raise InputError(f"coordinates must be finite, got {text!r}", place="--at")
    from modalid.ranges import check
    check("point_x_m", x, place=f"option --at {text}", warn=False)
    check("point_y_m", y, place=f"option --at {text}", warn=False)
    return x, y
