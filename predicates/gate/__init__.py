"""The conformance gate's machinery beyond the corpus (``predicates.conformance``).

- ``adapters``: one adapter per kind of implementation (Python callable,
  ``exec:`` program, ``ctypes:`` library), all answering cases the same way;
- ``cbuild``: compiles the suite's own C implementation (and its broken variants);
- ``export``: the corpus as language-neutral JSON-lines files with a manifest;
- ``report``: baselines (two implementations compared case by case) and JUnit XML;
- ``pytest_plugin``: the ``circumspect_gate`` fixture (a ``pytest11`` entry point).

Nothing here is imported by ``import predicates``: the gate is loaded on demand.
"""
