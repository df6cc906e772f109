"""Assemble a racket model from its parts (``modalid build``) and the partial model of a string-bed fit."""
from __future__ import annotations

from modalid import __version__
from modalid.data import Ball, Provenance, RacketModel, Source
from modalid.model.checks import check_points_on_racket
from modalid.model.file import read_model
from modalid.model.properties import read_properties


def build_model(properties_path, modes=None, stringbed=None, settings=None) -> RacketModel:
    """Read the properties TOML and join the /modal and /stringbed groups given.

    Parameters
    ----------
    properties_path : path of the properties TOML
    modes : path of a file with a /modal group, optional
    stringbed : path of a file with a /stringbed group, optional
    settings : dict, optional
        Extra settings to record in the provenance.
    """
    # the parts are read first, so that a refusal of one of them is the only line printed
    # (the properties' warnings come only when everything else is readable)
    modal_part = read_model(modes, require=("modal",)) if modes is not None else None
    sb_part = read_model(stringbed, require=("stringbed",)) if stringbed is not None else None
    props = read_properties(properties_path)
    prov = Provenance(sources=(Source.of("properties", properties_path),), settings=dict(settings or {}),
                      package_version=__version__)
    modal = sb = None
    ball = None
    if modal_part is not None:
        modal = modal_part.modal
        prov = prov.merged(modal_part.provenance).merged(Provenance(sources=(Source.of("modes", modes),)))
    if sb_part is not None:
        sb = sb_part.stringbed
        ball = sb_part.ball
        prov = prov.merged(sb_part.provenance).merged(Provenance(sources=(Source.of("stringbed", stringbed),)))
    kw = {"ball": ball} if ball is not None else {}
    if modal is not None:      # the modes' points must lie on this racket (a points table in mm does not)
        check_points_on_racket(props, modal.point_xy_m, modal.point_id, file=modes)
    reps = {"modal_replicas": modal_part.modal_replicas if modal_part is not None else None,
            "stringbed_replicas": sb_part.stringbed_replicas if sb_part is not None else None}
    return RacketModel(name=props.name, properties=props, modal=modal, stringbed=sb, provenance=prov, **kw, **reps)


def stringbed_model(fit, name: str, cor_path, static_path=None, ball_diameter_m: float | None = None):
    """A partial :class:`modalid.data.RacketModel` (/stringbed, /ball, /provenance) of a fit.

    Parameters
    ----------
    fit : modalid.stringbed.fit.StringBedFit
    name : str
        Model name.
    cor_path, static_path : path-like
        The lab files (hashed into the provenance).
    ball_diameter_m : float, optional
        Ball diameter [m] (default: :class:`modalid.data.Ball`'s 0.067 m).

    Returns
    -------
    RacketModel
        Ball of ``fit.stringbed.ball_mass_kg``; provenance with the sources'
        SHA-256, the fit settings and :meth:`StringBedFit.fit_quality`.
    """
    sources = [Source.of("cor_tests", cor_path)] + ([Source.of("static_tests", static_path)] if static_path else [])
    ball = Ball(mass_kg=fit.stringbed.ball_mass_kg) if ball_diameter_m is None else \
        Ball(mass_kg=fit.stringbed.ball_mass_kg, diameter_m=ball_diameter_m)
    return RacketModel(name=name, stringbed=fit.stringbed, ball=ball,
                       provenance=Provenance(sources=tuple(sources), settings=dict(fit.settings),
                                             package_version=__version__, fit_quality=fit.fit_quality()))
