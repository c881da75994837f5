"""What every command and policy of the baselines stands on.

The ``Policy`` protocol and its batching (:mod:`.batching`), atomic files and provenance
(:mod:`.files`), the command-line conventions (:mod:`.cli`) and a run folder's single writer
(:mod:`.run_lock`). It imports nothing else of ``baselines``.
"""
