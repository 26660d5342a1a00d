"""Random rooms: the system from pixels against a full-knowledge oracle on rooms of `artprof scenes
generate`.
"""
