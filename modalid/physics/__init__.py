"""The physics both halves share: restoring-force and hysteresis laws (:mod:`modalid.physics.laws`),
Kawazoe's contact equations (:mod:`modalid.physics.contact`) and the ball on the clamped string bed
(:mod:`modalid.physics.clamped`).

A base layer: it imports numpy only (and scipy where a root solve needs it), never a stage of
modalid (identify, frf, stringbed, model, pipeline) nor impact.
"""
