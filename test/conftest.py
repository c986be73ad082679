"""Test-wide settings: CI runs Hypothesis derandomised, so a red run is reproducible."""

import os

from hypothesis import settings

# Locally every run explores new examples; in CI (CI=true) the examples are fixed so that
# the same commit always tests the same cases.
settings.register_profile('ci', derandomize=True, print_blob=True)
if os.environ.get('CI'):
    settings.load_profile('ci')
