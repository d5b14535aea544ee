"""Run files: the contract with test stations (columns, kinds, meta) and their parser.

Used by the REST upload and by the CLI alike, so both read a file the same way.
"""
