"""Pure models of the interactive figures: parameters in, arrays for one frame out.

No matplotlib and no ipywidgets here, so each model is tested with plain pytest.
"""
