"""Assembly of the stages into a racket model: ``modalid build`` (:mod:`modalid.pipeline.build`) and
``modalid campaign`` (:mod:`modalid.pipeline.campaign`). Above every stage of the front half; no stage
imports it."""
