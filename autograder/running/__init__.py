"""Grading one submission: read it (:mod:`.submission`), scan it (:mod:`.scan`), run it in the
sandbox (:mod:`.runner`), read its answers back (:mod:`.channel`) and score them (:mod:`.grade`)."""
