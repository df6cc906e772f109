"""Design edits of a racket model, applied together: point masses and string tension.

:func:`apply_edits` returns the edited :class:`modalid.data.RacketModel` (properties exact,
modes by structural dynamic modification, string bed rescaled) and a :class:`WhatIf`
report of the changes; ``impact whatif`` writes the model and prints the report, and
``impact sweep`` builds its variants with the same function, so a sweep's variant is the
model ``impact whatif`` writes.
"""
from __future__ import annotations

import dataclasses
import warnings
from dataclasses import dataclass, field

import numpy as np

from impact.whatif import masses as pm
from impact.whatif.sdm import Modification, modify
from impact.whatif.tension import retension
from modalid.data import RacketModel
from modalid.errors import InputError, PhysicsWarning

#: a CG moved farther than this off the long axis gets a warning [m]
LATERAL_CG_WARNING_M = 0.5e-3


@dataclass(frozen=True)
class WhatIf:
    """What an edit changed.

    Attributes
    ----------
    before, after : modalid.data.Properties
    masses : tuple of PointMass
    modification : Modification or None
        The SDM (None when no mass was added).
    base_frequency_hz, new_frequency_hz : ndarray (n_modes,)
        Paired: new mode k descends from identified mode ``modification.base_index[k]``.
    tension_before_n, tension_after_n : float or None
    tension_fit_error : float
        Largest relative deflection error of the restrung law's refit [-].
    notes : tuple of str
        Residual flexibility (truncation) and other caveats, in words.
    """

    before: object
    after: object
    masses: tuple = ()
    modification: Modification | None = None
    base_frequency_hz: np.ndarray = field(default_factory=lambda: np.zeros(0))
    new_frequency_hz: np.ndarray = field(default_factory=lambda: np.zeros(0))
    base_damping: np.ndarray = field(default_factory=lambda: np.zeros(0))
    new_damping: np.ndarray = field(default_factory=lambda: np.zeros(0))
    tension_before_n: float | None = None
    tension_after_n: float | None = None
    tension_fit_error: float = 0.0
    notes: tuple = ()

    def lines(self) -> list[str]:
        """The changes in words, one line each (what ``impact whatif`` prints)."""
        b, a = self.before, self.after
        out = []
        added = sum(m.mass_kg for m in self.masses)
        if self.masses:
            out.append(f"added {len(self.masses)} point mass(es), {added * 1e3:.2f} g: " + ", ".join(
                f"{m.mass_kg * 1e3:g} g at ({m.x_m:g}, {m.y_m:g}) m" for m in self.masses))

        def row(label, unit, scale, x, y, digits):
            d = y - x
            out.append(f"{label:<26} {x * scale:.{digits}f} -> {y * scale:.{digits}f} {unit} "
                       f"({'+' if d >= 0 else '-'}{abs(d) * scale:.{digits}f})")
        row("mass", "g", 1e3, b.mass_kg, a.mass_kg, 2)
        row("balance (CG from butt)", "mm", 1e3, b.cg_from_butt_m, a.cg_from_butt_m, 2)
        row("swingweight (10 cm axis)", "kg cm^2", 1e4, pm.swingweight_kg_m2(b), pm.swingweight_kg_m2(a), 1)
        row("twistweight I_GX", "kg cm^2", 1e4, b.inertia_long_axis_kg_m2, a.inertia_long_axis_kg_m2, 2)
        row("I_GY (about the CG)", "kg cm^2", 1e4, b.inertia_cg_kg_m2, a.inertia_cg_kg_m2, 1)
        if b.inertia_grip_kg_m2 is not None:
            row("I_GR (about the grip axis)", "kg cm^2", 1e4, b.inertia_grip_kg_m2, a.inertia_grip_kg_m2, 1)
        mod = self.modification
        far = mod is not None and bool(np.any(mod.extrapolated))
        for k, (f0, f1) in enumerate(zip(self.base_frequency_hz, self.new_frequency_hz)):
            label = f"mode {k + 1}"
            if mod is not None and mod.base_index.size == len(self.new_frequency_hz) and mod.base_index[k] != k:
                label += f" (identified {int(mod.base_index[k]) + 1})"        # the masses reordered the modes
            line = f"{label:<26} {f0:.2f} -> {f1:.2f} Hz ({(f1 / f0 - 1) * 100:+.2f} %)"
            if mod is not None and mod.truncation_error.size == len(self.new_frequency_hz):
                base = int(mod.base_index[k])
                shape = ("shape at the masses not estimated (extrapolated)" if far
                         else f"+-{_hz(mod.shape_error[k] * f1)} Hz shape at the masses")
                line += (f", loading {mod.mass_loading[base]:.4f}, est. error +-{_hz(mod.truncation_error[k] * f1)} Hz "
                         f"truncation, {shape}")
            out.append(line)
        if self.tension_after_n is not None:
            out.append(f"{'string tension':<26} {self.tension_before_n:.1f} -> {self.tension_after_n:.1f} N "
                       f"(string bed refitted, max deflection error {self.tension_fit_error:.1%})")
        out.extend(self.notes)
        return out


def _truncation_note(mod: Modification) -> str:
    n = mod.n_basis - 3
    eps = float(np.max(mod.mass_loading)) if mod.mass_loading.size else 0.0
    tail = "" if mod.twist_tail is None else f" ({_tail_words(mod)})"
    return (f"note: modes by structural dynamic modification in a basis of 3 rigid-body + {n} identified "
            f"mode(s) (to {mod.highest_mode_hz:.0f} Hz), with the residual flexibility of the modes above "
            f"estimated at the masses{tail}, docs/whatif.rst; good while the mass loading is small "
            f"(largest m phi^2 = {eps:.3f} of a modal mass)")


def _tail_words(mod: Modification) -> str:
    """Where the left-out modes' residual came from, in words (twist family, then bend)."""
    fit = mod.rod
    if mod.twist_tail == "rod":
        return (f"twist: a free rod fitted to the {fit.n_fitted} identified twist modes, which it reproduces "
                f"within {fit.frequency_misfit:.2%}; bending: the beam's asymptotic law")
    if mod.twist_tail == "law" and fit is not None:
        return (f"twist and bending: the asymptotic laws, since a rod fitted to the {fit.n_fitted} twist modes "
                f"missed them by {fit.frequency_misfit:.1%} in frequency and {fit.shape_misfit:.0%} in shape")
    if mod.twist_tail == "law":
        return ("twist and bending: the asymptotic laws, since no rod could be fitted (it needs 2 or more twist "
                "modes at distinct frequencies, measured at 2 or more points off the long axis)")
    return "bending: the beam's asymptotic law (no twist mode)"


def apply_edits(model: RacketModel, add_mass=(), string_tension_n=None, *, name=None, base_file=None,
                base_sha256=None, place="--add-mass", warn=True) -> tuple[RacketModel, WhatIf]:
    """Apply design edits to a racket model.

    Parameters
    ----------
    model : modalid.data.RacketModel
        With /properties; /modal (mass-normalised) and /stringbed optional.
    add_mass : iterable of PointMass or (kg, x_m, y_m)
        Point masses [kg, m, m] (refused off the racket, negative, or heavier than the racket).
    string_tension_n : float, optional
        New string tension [N] (needs the model's tension and the ball's own law).
    name : str, optional
        The edited model's name (default: the base name + " + edits").
    base_file, base_sha256 : str, optional
        The base model's file and digest, recorded in the provenance.
    place : str
        Where the masses came from, for refusals.
    warn : bool
        Emit PhysicsWarnings (extrapolated shapes, CG off the axis, tension range).

    Returns
    -------
    (RacketModel, WhatIf)
        The edited model (name suffixed " + edits"; provenance with the edit record) and
        the report.
    """
    props = model.properties
    if props is None:
        raise InputError("has no /properties group, so no mass can be added", place="racket")
    masses = pm.check_masses(props, add_mass, place=place)
    after = pm.properties_with_masses(props, masses)
    with warnings.catch_warnings():
        if not warn:
            warnings.simplefilter("ignore", PhysicsWarning)
        mod = modify(model.modal, props, masses, warn=warn) if masses else None
        y_g = pm.lateral_cg_offset_m(props, masses)
        if warn and abs(y_g) > LATERAL_CG_WARNING_M:
            warnings.warn(f"the masses move the CG {y_g * 1e3:.1f} mm off the long axis; the reduced mass "
                          f"neglects the product of inertia this adds (put the same tape on the other side "
                          f"of the long axis: 3 and 9, 10 and 2 o'clock)", PhysicsWarning, stacklevel=2)
        sb, t_err, t_after = model.stringbed, 0.0, None
        if string_tension_n is not None:
            if sb is None:
                raise InputError("has no /stringbed group to restring", place="racket")
            sb, t_err = retension(sb, props.string_tension_n, string_tension_n, warn=warn)
            t_after = float(string_tension_n)
            after = dataclasses.replace(after, string_tension_n=t_after)
    modal = model.modal if mod is None else mod.modal
    notes = []
    base_f = np.zeros(0) if model.modal is None else np.asarray(model.modal.natural_frequency_hz, float)
    base_z = np.zeros(0) if model.modal is None else np.asarray(model.modal.damping_ratio, float)
    new_f, new_z = base_f, base_z
    if mod is not None and mod.modal is not None and mod.modal.n_modes:
        new_f, new_z = mod.modal.natural_frequency_hz, mod.modal.damping_ratio
        base_f, base_z = base_f[mod.base_index], base_z[mod.base_index]
        notes.append(_truncation_note(mod))
        for m, img in zip(masses, mod.near_image):
            if img:
                notes.append(f"note: the mass at ({m.x_m:g}, {m.y_m:g}) m takes its mode shapes from the mirror "
                             f"image across the long axis of a measured point (every mode is even or odd "
                             f"there: docs/shapes.rst); measure a frame point there to check")
    elif masses and (model.modal is None or model.modal.n_modes == 0):
        notes.append("note: the model has no /modal group (a rigid frame): only the properties change")
    record = {"edit": "whatif", "add_mass_kg_m_m": [m.as_list() for m in masses],
              "string_tension_n": t_after, "base_name": model.name, "base_file": base_file,
              "base_sha256": base_sha256,
              "modal_method": "structural dynamic modification in modal coordinates (3 rigid-body + "
                              f"{0 if model.modal is None else model.modal.n_modes} identified modes + the "
                              "estimated residual flexibility of the modes above them at the masses, "
                              "impact.whatif.residual)" + ("" if mod is None or mod.twist_tail is None
                                                           else f"; {_tail_words(mod)}")}
    prov = dataclasses.replace(model.provenance, edits=tuple(model.provenance.edits) + (record,))
    # the bootstrap replicas describe the measured racket's modes and string bed: not the variant's
    modal_reps = model.modal_replicas if mod is None else None
    sb_reps = model.stringbed_replicas if t_after is None else None
    for old, new, what in ((model.modal_replicas, modal_reps, "modal"), (model.stringbed_replicas, sb_reps,
                                                                          "string-bed")):
        if old is not None and new is None:
            notes.append(f"note: the {what} bootstrap replicas describe the measured racket, not this variant, "
                         f"and are not carried over: the variant's predictions have no {what} intervals "
                         f"(measure the variant, or bootstrap its own tests)")
    new_model = model.replace(name=name or f"{model.name} + edits", properties=after, modal=modal, stringbed=sb,
                              provenance=prov, created_utc="", created_by="", modal_replicas=modal_reps,
                              stringbed_replicas=sb_reps)
    report = WhatIf(before=props, after=after, masses=masses, modification=mod, base_frequency_hz=base_f,
                    new_frequency_hz=np.asarray(new_f, float), base_damping=base_z,
                    new_damping=np.asarray(new_z, float),
                    tension_before_n=props.string_tension_n if t_after is not None else None,
                    tension_after_n=t_after, tension_fit_error=t_err, notes=tuple(notes))
    return new_model, report


def _hz(value) -> str:
    """A frequency error [Hz] to 0.01 Hz, or to one significant digit when smaller, "0" when nil (not "0.00")."""
    v = float(value)
    if v == 0:
        return "0"
    return f"{v:.2f}" if abs(v) >= 0.01 else f"{v:.1g}"
