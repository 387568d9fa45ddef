"""`make bench`: measurements against baselines run side by side. Never asserted in tests."""
