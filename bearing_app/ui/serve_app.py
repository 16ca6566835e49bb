"""Entry script for ``panel serve`` (``bearing-app serve`` runs it): one app per session."""

from bearing_app.ui.app import BearingApp

BearingApp().servable(title="bearing_app — clearance, vibration, recurrence")
