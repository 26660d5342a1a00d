"""Knowledge service: OWL ontology and ABox reasoned over in SWI-Prolog (paper sections 2, 4, 5)."""
