"""Recurrence plots and recurrence quantification analysis of any 1-D signal (docs/rqa.md).

Nothing here knows about bearings.

========================  ===================================================================
``embedding``             delay embedding, z-scoring, embedding checks
``conventions``           the "crp" and "pyunicorn" rule sets, as data; the distance names
``thresholds``            Threshold types: FixedThreshold (ε), FixedRecurrenceRate (q)
``matrix``                RecurrenceMatrix (bit-set) and ``recurrence_matrix``
``lines``                 diagonal and vertical line histograms, recurrence times
``network``               clustering and transitivity from bit-set intersections
``measures``              the 13 measures, RQASettings, RQAResult, ``rqa``, ``rqa_from_matrix``
``_bitset``               bit tricks shared by the kernels (popcount, ctz, 64×64 transpose)
========================  ===================================================================
"""
