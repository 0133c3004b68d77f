"""fuzz: adversarial inputs, correctness campaigns against triangulators and predicates, shrinking, corpus.

- :mod:`fuzz.strategies`: Hypothesis strategies and seeded numpy generators for
  the adversarial families (``points``, ``generate``, ``predicate_args``,
  ``generate_predicate_args``), importable into your own property tests;
- :mod:`fuzz.targets`: adapters for ``dc``, ``incremental``, ``naive``,
  ``scipy``, ``scipy-qj``, ``triangle``, ``mpl`` and ``module:function``, run
  in-process or in a persistent child process (crash and time-out safe);
- :mod:`fuzz.naive`: a deliberately non-robust float Bowyer-Watson triangulator;
- :mod:`fuzz.campaign`: ``run_campaign`` (verify every output with
  ``verify.check``, store failures atomically before shrinking, resume) and
  ``replay``;
- :mod:`fuzz.shrink`: delete points and simplify coordinates while a failure holds;
- :mod:`fuzz.predfuzz`: compare any predicate implementation with ``predicates.exact``;
- :mod:`fuzz.corpus`: the reproducer JSON format.

Command line: ``circumspect fuzz``, ``circumspect replay``, ``circumspect fuzz-predicates``.
"""

from .campaign import CampaignConfig, replay, run_campaign
from .predfuzz import fuzz_predicates
from .strategies import FAMILIES, PREDICATE_FAMILIES, generate, generate_predicate_args, points, predicate_args

__all__ = ["CampaignConfig", "run_campaign", "replay", "fuzz_predicates", "FAMILIES", "PREDICATE_FAMILIES",
           "generate", "points", "generate_predicate_args", "predicate_args"]
