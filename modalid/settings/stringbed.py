"""Settings of the string-bed fit (``modalid stringbed``, ``campaign.toml [stringbed]``)."""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar, Literal

from modalid.errors import InputError
from modalid.settings.base import Settings, option
from modalid.settings.names import DAMPING_LAWS, E_BG_MODELS, ELASTIC_LAWS, LAW_SOURCES

ElasticLaw = Literal[ELASTIC_LAWS]
EbgModel = Literal[E_BG_MODELS]
LawSource = Literal[LAW_SOURCES]
TimedomainElastic = Literal[("auto",) + ELASTIC_LAWS]
TimedomainDamping = Literal[("auto",) + DAMPING_LAWS]

#: the ITF ball's mass [kg] (56.0-59.4 g)
DEFAULT_BALL_MASS_KG = 0.057


@dataclass(frozen=True)
class StringBedSettings(Settings, section="stringbed"):
    """Every setting of COR and static tests -> string bed (:func:`modalid.stringbed.fit.identify_stringbed`).

    Attributes
    ----------
    ball_mass_kg : float [kg]         mass of the ball of the tests
    law : str                         restoring-force law of Kawazoe's approximate method
    e_bg_model : str                  e_BG against speed
    law_source : str                  which fit of the law to store
    exclude_outliers : bool           refit once without the flagged tests
    timedomain_law : bool             also fit the time domain's dynamic law
    timedomain_elastic, timedomain_damping : str  its families ("auto": chosen by BIC)
    """

    ball_mass_kg: float = option(DEFAULT_BALL_MASS_KG, metavar="M", unit="kg", help="ball mass [kg]")
    law: ElasticLaw = option("exponential", help="restoring-force law")
    e_bg_model: EbgModel = option("constant", help="e_BG against speed")
    law_source: LawSource = option("auto", default_text="auto: combined when both kinds of test are given",
                                   help="which fit of the law to store")
    exclude_outliers: bool = option(False, cli_value=True, help="refit once without the flagged tests")
    timedomain_law: bool = option(True, flag="--no-timedomain-law", cli_value=False,
                                  help="do not fit the time domain's dynamic law (the time domain then runs on the "
                                       "law above)")
    timedomain_elastic: TimedomainElastic = option("auto", default_text="auto: chosen by BIC",
                                                   help="restoring force of the time domain's dynamic law")
    timedomain_damping: TimedomainDamping = option("auto", default_text="auto: chosen by BIC",
                                                   help="hysteresis term of the time domain's dynamic law")

    SECTION: ClassVar[str] = "stringbed"

    def __post_init__(self):
        m = self.ball_mass_kg
        if isinstance(m, bool) or not isinstance(m, (int, float)) or not (math.isfinite(m) and m > 0):
            raise InputError(f"must be a positive mass in kg, got {m!r}", place="stringbed.ball_mass_kg")
        from modalid.ranges import check     # numpy: imported when settings are made, not with the parser
        object.__setattr__(self, "ball_mass_kg", check("ball_mass_kg", float(m), place="stringbed.ball_mass_kg"))
        for name, known in (("law", ELASTIC_LAWS), ("e_bg_model", E_BG_MODELS), ("law_source", LAW_SOURCES),
                            ("timedomain_elastic", ("auto",) + ELASTIC_LAWS),
                            ("timedomain_damping", ("auto",) + DAMPING_LAWS)):
            if getattr(self, name) not in known:
                raise InputError(f"must be one of {', '.join(known)}, got {getattr(self, name)!r}",
                                 place=f"stringbed.{name}")
        for name in ("exclude_outliers", "timedomain_law"):
            if not isinstance(getattr(self, name), bool):
                raise InputError(f"must be true or false, got {getattr(self, name)!r}", place=f"stringbed.{name}")

    def keywords(self) -> dict:
        """The keywords of :func:`modalid.stringbed.fit.identify_stringbed`."""
        return {k: getattr(self, k) for k in ("ball_mass_kg", "law", "e_bg_model", "law_source", "exclude_outliers",
                                              "timedomain_law", "timedomain_elastic", "timedomain_damping")}
