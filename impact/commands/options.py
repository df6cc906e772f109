"""Shared options of the impact commands: the conditions of an impact.

``add_condition_arguments(parser)`` adds::

    --ball-speed-m-per-s V          incoming ball speed (default 10, Kawazoe's Figs. 9-11)
    --racket-speed-m-per-s V        racket speed at the impact point, or
    --torque-n-m N                  the swing model's shoulder torque (default 56.9)
      [--arm-inertia-kg-m2 I] [--shoulder-to-grip-m L] [--grip-axis-m X]
    --grip free|hand [--hand-mass-kg M]
    --method approximate|timedomain

and ``conditions_from_args(args)`` turns them into an
:class:`impact.conditions.Conditions`, refusing bad values with one line that
names the option.
"""
from __future__ import annotations

from impact.conditions import (DEFAULT_ARM_INERTIA_KG_M2, DEFAULT_HAND_MASS_KG, DEFAULT_SHOULDER_TO_GRIP_M, GRIPS,
                               METHODS, SEED_BALL_SPEED_M_PER_S, SEED_TORQUE_N_M, Conditions, Swing)
from modalid.errors import InputError

_SWING_OPTIONS = (("torque_n_m", "--torque-n-m"), ("arm_inertia_kg_m2", "--arm-inertia-kg-m2"),
                  ("shoulder_to_grip_m", "--shoulder-to-grip-m"), ("grip_axis_m", "--grip-axis-m"))


def _number(text):
    """argparse type: a float (the range is checked by conditions_from_args)."""
    try:
        return float(text)
    except ValueError:
        import argparse
        raise argparse.ArgumentTypeError(f"not a number: {text!r}") from None


def add_condition_arguments(parser) -> None:
    """Add the impact-condition options to an argparse parser (see the module docstring)."""
    g = parser.add_argument_group("impact conditions")
    g.add_argument("--ball-speed-m-per-s", type=_number, default=SEED_BALL_SPEED_M_PER_S, metavar="V",
                   help=f"incoming ball speed toward the strings, > 0 (default {SEED_BALL_SPEED_M_PER_S:g})")
    speed = g.add_mutually_exclusive_group()
    speed.add_argument("--racket-speed-m-per-s", type=_number, default=None, metavar="V",
                       help="racket speed at the impact point toward the ball, >= 0 (default: the swing model)")
    speed.add_argument("--torque-n-m", type=_number, default=None, metavar="N",
                       help=f"swing model: shoulder torque N_s (default {SEED_TORQUE_N_M:g}, Kawazoe's Figs. 9-11)")
    g.add_argument("--arm-inertia-kg-m2", type=_number, default=None, metavar="I",
                   help=f"swing model: arm inertia about the shoulder (default {DEFAULT_ARM_INERTIA_KG_M2:g})")
    g.add_argument("--shoulder-to-grip-m", type=_number, default=None, metavar="L",
                   help=f"swing model: shoulder to grip axis (default {DEFAULT_SHOULDER_TO_GRIP_M:g})")
    g.add_argument("--grip-axis-m", type=_number, default=None, metavar="X",
                   help="swing model: grip axis from the butt (default: the racket's)")
    g.add_argument("--grip", choices=GRIPS, default="free",
                   help="free racket, or hand-held with a hand mass at the grip axis (default free)")
    g.add_argument("--hand-mass-kg", type=_number, default=None, metavar="M",
                   help=f"hand mass for --grip hand (default {DEFAULT_HAND_MASS_KG:g})")
    g.add_argument("--method", choices=METHODS, default="approximate",
                   help="approximate (Kawazoe's method, default) or timedomain (simulation)")


def conditions_from_args(args) -> Conditions:
    """The :class:`Conditions` of parsed options; one-line refusals naming the option."""
    given = {k: getattr(args, k, None) for k, _ in _SWING_OPTIONS}
    if args.racket_speed_m_per_s is not None:
        extra = [opt for k, opt in _SWING_OPTIONS[1:] if given[k] is not None]
        if extra:
            raise InputError(f"{', '.join(extra)} belong(s) to the swing model, which "
                             f"--racket-speed-m-per-s replaces; give one or the other", place="arguments")
    if args.hand_mass_kg is not None and args.grip != "hand":
        raise InputError("--hand-mass-kg needs --grip hand", place="arguments")
    names = {"ball_speed_m_per_s": "--ball-speed-m-per-s", "racket_speed_m_per_s": "--racket-speed-m-per-s",
             "hand_mass_kg": "--hand-mass-kg", **dict(_SWING_OPTIONS)}
    import warnings

    from impact.conditions import RANGE_OF
    from modalid.errors import PhysicsWarning
    from modalid.ranges import unusual
    for key in ("ball_speed_m_per_s", "racket_speed_m_per_s", "hand_mass_kg", *given):
        v = getattr(args, key, None)
        u = unusual(RANGE_OF[key], v) if isinstance(v, float) and v > 0 and key in RANGE_OF else None
        if u and not (key == "racket_speed_m_per_s" and v == 0):
            warnings.warn(f"option {names[key]}: {u}", PhysicsWarning, stacklevel=2)
    try:
        sw = Swing(**{k: v for k, v in given.items() if v is not None})
        kw = {"hand_mass_kg": args.hand_mass_kg} if args.hand_mass_kg is not None else {}
        return Conditions(ball_speed_m_per_s=args.ball_speed_m_per_s, racket_speed_m_per_s=args.racket_speed_m_per_s,
                          swing=sw, grip=args.grip, method=args.method, **kw)
    except InputError as exc:
        place = names.get(exc.place, exc.place)
        raise InputError(exc.problem, place=f"option {place}") from None


def add_confidence_argument(p):
    """--confidence C: intervals from the model's bootstrap replicas (docs/uncertainty.rst)."""
    p.add_argument("--confidence", type=float, default=None, metavar="C",
                   help="add C-level intervals (e.g. 0.95) from the model's bootstrap replicas "
                        "('modalid fit/stringbed --bootstrap N')")


def output_folder(path, files, place="option -o"):
    """The output folder ``path`` of a command writing ``files`` into it, checked before any work.

    Refuses in one line a path that exists and is not a folder, and any of the files that the
    toolkit may not replace (:func:`modalid.outputs.check_outputs`).
    """
    from pathlib import Path

    from modalid.errors import InputError
    from modalid.outputs import check_outputs
    out = Path(path)
    if out.exists() and not out.is_dir():
        raise InputError("exists and is not a folder", file=out, place=place)
    check_outputs(out / f for f in files)
    return out


def rackets_and_reference(args):
    """The rackets of ``args.rackets`` loaded, and the reference: the index of ``--reference`` among them (the same
    file), the model of ``--reference`` when it is another file, 0 without it."""
    import os

    from impact.racket import load_racket
    models = [load_racket(p) for p in args.rackets]
    if not args.reference:
        return models, 0

    def same(a, b):
        try:
            return os.path.samefile(a, b)
        except OSError:
            return False
    hit = [i for i, p in enumerate(args.rackets) if same(p, args.reference)]
    return models, (hit[0] if hit else load_racket(args.reference))


def at_racket_file(exc, models, reference, args):
    """A refusal about one racket (place ``racket 'NAME' ...``) with that racket's file named."""
    files = {f"racket '{m.name}'": p for m, p in zip(models, args.rackets)}
    if not isinstance(reference, int):
        files.setdefault(f"racket '{reference.name}'", args.reference)
    where = next((p for k, p in files.items() if (exc.place or "").startswith(k)), None)
    return exc.at(file=where) if where else exc
