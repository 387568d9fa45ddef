"""What grading produces: the terminal report and results.json (:mod:`.report`), feedback
pictures (:mod:`.feedback_plot`), a class at a time (:mod:`.batch`) and on Gradescope
(:mod:`.gradescope`)."""
