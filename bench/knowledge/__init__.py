"""The knowledge service: query latency against the Zenoh floor, updates against HermiT and rdflib,
ingest, ABox growth.
"""
