"""Exchange of bridge and vehicle data with other programs (files in documented layouts).

See ``docs/external-bridges.md``.
"""
