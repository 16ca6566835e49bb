"""Entry script for ``panel serve`` (``bearing-app serve`` runs it): one app per session."""

import panel as pn

from bearing_app.ui.app import BearingApp

# Declaring this session's extensions (none) keeps Panel from putting the JavaScript of every
# model class it has ever imported (Tabulator and its date library, ~0.5 MB) into the page.
pn.extension()

# One walk over the page's models when the session's document is complete, instead of one per
# root the template adds (about 0.15 s less per new session).
with pn.state.curdoc.models.freeze():
    BearingApp().servable(title="bearing_app — clearance, vibration, recurrence")
