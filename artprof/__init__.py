"""artprof: ontology-based autonomous robot task processing (ARTProF) without ROS."""

__version__ = "0.1.0"
