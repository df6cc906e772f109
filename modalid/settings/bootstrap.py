"""Settings of the bootstraps (``modalid fit|stringbed --bootstrap*``, ``campaign.toml [bootstrap]``)."""
from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar, Literal

from modalid.errors import InputError
from modalid.settings.base import Settings, option
from modalid.settings.names import DYNAMIC_MODES, REFITS

Refit = Literal[REFITS]
DynamicMode = Literal[DYNAMIC_MODES]


@dataclass(frozen=True)
class BootstrapSettings(Settings, section="bootstrap"):
    """The bootstraps of the modes (:mod:`modalid.identify.bootstrap`) and of the string bed
    (:mod:`modalid.stringbed.bootstrap`); docs/uncertainty.rst.

    Attributes
    ----------
    replicas : int          N replicas (0: no bootstrap; else at least 2)
    seed : int              seed of the resampling
    refit : str             the modes: refine the selected poles ("local") or rerun the identification ("full")
    timedomain_law : str    the dynamic law: drawn from its fit's covariance, or refitted on every resample
    """

    replicas: int = option(0, flag="--bootstrap", kind="replicas", metavar="N", default_text="none",
                           help="also refit N resamples of the accepted hits (fit) or of the tests (stringbed) and "
                                "store the replicas (from an FRF set without per-hit spectra: the covariance of "
                                "the fit)")
    seed: int = option(0, metavar="S", help="seed of the resampling")
    refit: Refit = option("local", help="refine the selected poles on every replica (local, fast) or rerun the "
                                        "whole identification on every replica (full)")
    timedomain_law: DynamicMode = option("covariance", cli_value="refit",
                                         help="refit the time domain's dynamic law on every resample too (seconds "
                                              "a replica; by default its replicas are drawn from the covariance "
                                              "of its fit)")

    SECTION: ClassVar[str] = "bootstrap"
    FLAG_PREFIX: ClassVar[str] = "bootstrap-"

    def __post_init__(self):
        n = self.replicas
        if isinstance(n, bool) or not isinstance(n, int) or n < 0 or n == 1:
            raise InputError(f"must be a whole number of replicas, 0 (none) or at least 2, got {n!r}",
                             place="bootstrap.replicas")
        s = self.seed
        if isinstance(s, bool) or not isinstance(s, int) or s < 0:
            raise InputError(f"must be a non-negative integer, got {s!r}", place="bootstrap.seed")
        if self.refit not in REFITS:
            raise InputError(f"must be one of {', '.join(REFITS)}, got {self.refit!r}", place="bootstrap.refit")
        if self.timedomain_law not in DYNAMIC_MODES:
            raise InputError(f"must be one of {', '.join(DYNAMIC_MODES)}, got {self.timedomain_law!r}",
                             place="bootstrap.timedomain_law")

    def __bool__(self) -> bool:
        return self.replicas > 0

    @classmethod
    def from_command_line(cls, args) -> "BootstrapSettings":
        """:meth:`from_args` of ``fit`` and ``stringbed``, whose ``--bootstrap N`` has no "0: none" (a
        campaign's ``[bootstrap] replicas = 0`` has): N below 2 is refused naming the option."""
        n = getattr(args, cls.spec("replicas").dest, None)
        if n is not None and n < 2:
            raise InputError(f"needs at least 2 replicas, got {n}", place="option --bootstrap")
        return cls.from_args(args)
