"""Helpers that test modules share (issue 14 item 6): plain functions and data, importing nothing
from conftest files or test modules.
"""
