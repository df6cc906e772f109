"""The names of every choice a stage's settings offer (light: no numerical import).

The registries themselves live with the numerics (:data:`modalid.physics.laws.LAWS`,
:data:`modalid.physics.laws.DAMPINGS`, :data:`modalid.identify.poles.ESTIMATORS`, ...);
they import these tuples, or are checked against them (``tests``), so that the
command line and ``campaign.toml`` offer exactly what the library can do while
``modalid --help`` imports neither numpy nor a stage.
"""
from __future__ import annotations

#: FRF estimators (:mod:`modalid.frf.estimate`)
ESTIMATORS = ("H1", "H2", "Hv")
#: pole estimators, the keys of :data:`modalid.identify.poles.ESTIMATORS`
POLE_METHODS = ("plscf", "lsce")
#: statuses of a pole in the stabilisation diagram (:mod:`modalid.identify.stabilization`)
STATUS = ("o", "f", "d", "v", "s")
#: restoring-force laws, the keys of :data:`modalid.physics.laws.LAWS`
ELASTIC_LAWS = ("exponential", "power")
#: hysteresis laws of the time domain's dynamic law, the keys of :data:`modalid.physics.laws.DAMPINGS`
DAMPING_LAWS = ("hunt_crossley", "kelvin_voigt", "power", "hunt_crossley_rate", "hunt_crossley_force")
#: e_BG against speed (:func:`modalid.stringbed.core.fit_e_bg`)
E_BG_MODELS = ("constant", "linear")
#: which fit of the law the string-bed model stores (:func:`modalid.stringbed.fit.identify_stringbed`)
LAW_SOURCES = ("auto", "dynamic", "static", "combined")
#: how the modal bootstrap refits a replica (:func:`modalid.identify.bootstrap.bootstrap_modes`)
REFITS = ("local", "full")
#: how the string-bed bootstrap gets the dynamic law's replicas (:mod:`modalid.stringbed.bootstrap`)
DYNAMIC_MODES = ("covariance", "refit")
