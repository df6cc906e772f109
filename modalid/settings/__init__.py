"""The settings of every stage, declared once (frozen dataclasses).

================================  =================  ==============================================
type                              campaign.toml      command-line options of
================================  =================  ==============================================
:class:`FrfSettings`              ``[frf]``          ``modalid frf``
:class:`FitSettings`              ``[fit]``          ``modalid fit`` (with :class:`Tolerances`,
                                                     :class:`AutoRule`)
:class:`StringBedSettings`        ``[stringbed]``    ``modalid stringbed``
:class:`BootstrapSettings`        ``[bootstrap]``    ``--bootstrap*`` of ``fit`` and ``stringbed``
================================  =================  ==============================================

The command-line options are written by :func:`add_settings_arguments` from
the fields' metadata and ``campaign.toml`` sections are read by
:meth:`Settings.from_mapping`, so every option exists in both; the provenance
of a model records :meth:`Settings.to_dict`.  A refusal names the field
(``place="fit.edge_margin"``); the command line shows it as the flag
(:func:`as_option`), a campaign as the field (:func:`as_field`).  This package
imports neither numpy nor a stage (``modalid --help`` builds every parser).
"""
from __future__ import annotations

from modalid.settings.base import (Settings, Spec, add_settings_arguments, as_field, as_option, field_place,  # noqa
                                   option, parse_modes, spec_of_place)
from modalid.settings.bootstrap import BootstrapSettings
from modalid.settings.fit import AutoRule, FitSettings, Tolerances
from modalid.settings.frf import FrfSettings
from modalid.settings.stringbed import StringBedSettings

#: campaign.toml section -> settings type
SECTIONS = {"frf": FrfSettings, "fit": FitSettings, "stringbed": StringBedSettings, "bootstrap": BootstrapSettings}

__all__ = ["AutoRule", "BootstrapSettings", "FitSettings", "FrfSettings", "SECTIONS", "Settings", "Spec",
           "StringBedSettings", "Tolerances", "add_settings_arguments", "as_field", "as_option", "field_place",
           "option", "parse_modes", "spec_of_place"]
