"""Figures for the notebooks and the README's assets (matplotlib, from the ``notebooks`` extra).

The core never imports a plotting library; only this subpackage and :mod:`bearing_app.ui` do.
"""
