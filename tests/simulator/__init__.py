"""The simulator package: the catalog's template roles and the still scenes of training renders."""
