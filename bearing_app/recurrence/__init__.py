"""Recurrence plots and recurrence quantification analysis of any 1-D signal (docs/rqa.md).

Nothing here knows about bearings.

========================  ===================================================================
``embedding``             delay embedding, z-scoring, embedding checks
``conventions``           the "crp" and "pyunicorn" rule sets, as data; the distance names
``thresholds``            Threshold types: FixedThreshold (ε), FixedRecurrenceRate (q)
``settings``              RQASettings (m, τ, threshold, norm, Theiler window, lmin, vmin,
                          convention) with their ranges; numba-free
``matrix``                RecurrenceMatrix (bit-set), ``recurrence_matrix``, the validating
                          front ends and the builder below them; LOI, symmetry, packing kernels
``lines``                 diagonal and vertical line histograms, recurrence times
``network``               clustering and transitivity from bit-set intersections
``structures``            what each measure counts, as segments of the plot (from the line
                          kernels) and a sample of the network's triangles
``measures``              the 13 measures (names, one-line descriptions, one small function
                          each), RQAResult, ``rqa``, ``rqa_from_matrix``
``names``                 the 13 names and the parts of the computation each one needs
``cost``                  ``rqa_cost``: predicted seconds and bytes; the memory check
``_rowpass``              the pass over all pairs by row blocks: pack, collect, histogram
``_parallel``             threads for the big passes (results independent of their number)
``_bitset``               bit tricks and constants shared by the kernels (popcount, ctz, 64×64
                          transpose, the Theiler band)
``_distances``            distances along diagonals, the squared-threshold test, the threshold
                          pass that packs R
``_rate_select``          the exact fixed-rate ε: sample → bracket (→ one histogram bin)
========================  ===================================================================
"""
