"""Assembly of the stages into a racket model: ``modalid build`` (:mod:`.build`) and ``modalid campaign``
(:mod:`.campaign`). Above every stage of the front half; no stage imports it."""
