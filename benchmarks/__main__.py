"""Run every benchmark module in this package (``make bench``); each exposes ``main()``."""

from __future__ import annotations

import importlib
import pkgutil
import sys

import benchmarks


def main() -> int:
    names = sys.argv[1:] or [
        i.name for i in pkgutil.iter_modules(benchmarks.__path__) if i.name.startswith("bench_")
    ]
    for name in sorted(names):
        print(f"== {name}", flush=True)
        importlib.import_module(f"benchmarks.{name}").main()
    return 0


if __name__ == "__main__":
    sys.exit(main())
