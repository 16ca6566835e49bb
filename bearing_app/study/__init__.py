"""The paper's experiment: the bearing model (:mod:`bearing_app.dynamics`) analysed with RQA
(:mod:`bearing_app.recurrence`), one point or a whole clearance sweep, cached.

========================  ===================================================================
``point``                 one operating point end to end: simulate, RQA, statistics (cached)
``sweep``                 the clearance sweep, SweepResult and its CSV/JSON exports
``cache``                 memory LRU over atomic, pickle-free ``.npz`` files
``exports``               the file formats of one point: trace CSV, RQA JSON
``signals``               reading a measured signal from a .npy, .wav or CSV file
``signal_checks``         is it a usable record: fs, NaN, constant, clipped, long enough
``claims``                the statistics behind the notebooks' verdicts on the paper's claims
``presets``               the app's default operating point, the paper's settings, the default
                          clearance grid and laws (numba-free)
``classes``               the clearance classes C2, CN, C3, C4 of the 6309
``bearings``              a small table of deep-groove bearings and ISO 5753-1's classes by bore
``palette``               colours and labels of classes, laws and measures (app and figures)
``diagnose``              a posterior over RIC for a measured record (docs/diagnose.md)
``reference``             the reference sweep of a diagnosis and its density
``calibration``           the likelihood's temper, by leave-one-run-out on the reference
``diagnosis``             the Diagnosis: MAP, interval, class masses, fit, trend, JSON
``mystery``               a simulated record at a sealed clearance
``report``                the diagnosis report zip: PNG figures, settings, RQA CSV, JSON
========================  ===================================================================
"""
