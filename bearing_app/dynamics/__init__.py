"""The 2-DOF Hertzian model of a deep-groove ball bearing and its integrator (docs/model.md).

========================  ===================================================================
``params``                FieldSpec (bounds, units, labels), ModelParams, SimConfig, Bearing
``units``                 the scales x0, ω0, F0; OperatingPoint (µm, rpm, N) ↔ ModelParams
``damping``               the damping laws c̃(RIC): constant, stepped, linear, table
``model``                 the right-hand side: Hertz contact forces, waviness, unbalance
``integrator``            adaptive Dormand–Prince 5(4) with dense output; ``simulate``, Trajectory
``frequencies``           FTF, BPFO, BPFI, BSF
========================  ===================================================================

This layer imports nothing from :mod:`bearing_app.recurrence`, :mod:`bearing_app.study`, the
command line or the app (``tests/test_architecture.py`` enforces it).
"""
