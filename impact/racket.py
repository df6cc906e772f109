"""A racket model ready for prediction: read from a file or taken as given, and checked."""
from __future__ import annotations

import os
import weakref

import numpy as np

from modalid.data import RacketModel
from modalid.errors import InputError

#: the models load_racket has checked (a RacketModel is frozen: checked once, it stays good)
_READY: "weakref.WeakSet" = weakref.WeakSet()

STRINGBED_HINT = ("add the default one with 'modalid stringbed --default -o SB.h5' then "
                  "'modalid build PROPERTIES.toml ... --stringbed SB.h5 -o RACKET.h5'")


def load_racket(racket) -> RacketModel:
    """A :class:`RacketModel` with properties and a string bed, from a model or a path.

    Raises
    ------
    InputError / SchemaError
        A file that is not a racket model, or a model without /properties or
        /stringbed (the message says how to add the default string bed).

    Notes
    -----
    A model that passed once is remembered (weakly) and not checked again: the commands
    load the model at their boundary, and the library calls beneath them (the chain, the
    maps, the sweet spots) hand it on.
    """
    if isinstance(racket, RacketModel) and racket in _READY:
        return racket
    if isinstance(racket, RacketModel):
        model, where = racket, None
        from modalid.model.checks import check_model
        try:
            check_model(model)
        except InputError as exc:
            raise InputError(exc.problem, place=f"racket '{model.name}'" + (f", {exc.place}" if exc.place else "")) \
                from None
    elif isinstance(racket, (str, os.PathLike)):
        from modalid.model.file import read_model
        model, where = read_model(racket, require=()), racket
    else:
        raise InputError(f"expected a RacketModel or a model-file path, got {type(racket).__name__}",
                         place="racket")
    if model.properties is None:
        raise InputError("has no /properties group (build it with 'modalid build PROPERTIES.toml -o RACKET.h5')",
                         file=where, place=f"racket '{model.name}'" if where is None else None)
    if model.stringbed is None:
        raise InputError(f"has no /stringbed group: {STRINGBED_HINT}", file=where,
                         place=f"racket '{model.name}'" if where is None else None)
    if model.modal is not None and model.modal.n_modes > 0 and not model.modal.mass_normalised:
        raise InputError("the mode shapes in /modal are not mass-normalised (no driving point), so the "
                         "vibration energy cannot be computed; refit with a driving point", file=where,
                         place="group /modal")
    if model.modal is not None and model.modal.n_modes > 0 and not np.any(model.modal.face_mask):
        raise InputError("no point of /modal is on the face (region 'face'), so the mode shapes cannot be "
                         "interpolated at impact points", file=where, place="group /modal")
    _READY.add(model)
    return model
