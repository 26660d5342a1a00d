"""Tools that check what a viewer shows, for the tests and `python -m
artprof.evaluation.screenshot`: `chromium` (a headless browser over DevTools), `viewer_state` (what
the web viewer has loaded), `pixels` (comparing images) and `screenshot`."""
