"""The knowledge rules and ontology without a network: instances, tracking, tasks, conditions, the
sandbox.
"""
