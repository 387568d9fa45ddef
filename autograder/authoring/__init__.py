"""Writing exercises: what a question asks (:mod:`.spec`) and the generator of the student
notebooks and the public cases (:mod:`.generate`). The exercises themselves are in
:mod:`autograder.exercises`."""
