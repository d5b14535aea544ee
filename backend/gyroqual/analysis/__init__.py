"""The analysis core: IEC 62047-20 clause 5 measuring methods as pure functions.

Arrays and dataclasses in, frozen dataclasses out. This package imports numpy and scipy
only (enforced by the import-linter contract in pyproject.toml). The version of the
algorithms, stored with every result set, is defined once:
:data:`gyroqual.analysis.procedures.ALGORITHM_VERSION`.
"""
