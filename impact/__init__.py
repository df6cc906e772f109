"""impact: the back half of the racket toolkit.

Racket model file -> reduced mass, contact force and time, deformations, frame
vibration, COR e_r, rebound power coefficient e, post-impact ball speed V_B,
twist, sweet areas and comparisons (Kawazoe's method).

>>> import impact
>>> pred = impact.predict("out/is10.h5", [[0.51, 0.0]], impact.Conditions(ball_speed_m_per_s=10))
>>> pred["V_B"], pred.to_dataframe()
"""
from modalid import __version__

from impact.conditions import Conditions, Swing


def __getattr__(name):
    """``impact.Prediction`` on first use (``impact --help`` imports no numerical module)."""
    if name == "Prediction":
        from impact.result import Prediction
        return Prediction
    raise AttributeError(f"module 'impact' has no attribute {name!r}")


def predict(racket, points, conditions=None, **kw):
    """Predict impacts at points of a racket's face (see :func:`impact.chain.predict`)."""
    from impact.chain import predict as _predict
    return _predict(racket, points, conditions, **kw)


def load_racket(racket):
    """A racket model with properties and a string bed (see :func:`impact.chain.load_racket`)."""
    from impact.racket import load_racket as _load
    return _load(racket)


__all__ = ["__version__", "predict", "load_racket", "Conditions", "Swing", "Prediction"]
