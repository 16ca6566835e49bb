"""The paper's experiment: the bearing model (:mod:`bearing_app.dynamics`) analysed with RQA
(:mod:`bearing_app.recurrence`), one point or a whole clearance sweep, cached.

========================  ===================================================================
``point``                 one operating point end to end: simulate, RQA, statistics (cached)
``sweep``                 the clearance sweep, SweepResult and its CSV/JSON exports
``cache``                 memory LRU over atomic, pickle-free ``.npz`` files
``presets``               the app's default operating point and the paper's settings
``classes``               the clearance classes C2, CN, C3, C4 of the 6309
========================  ===================================================================
"""
