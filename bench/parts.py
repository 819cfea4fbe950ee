"""Part-build benchmark: median wall time of build_parts for the paper and the optimized child design
(warm: imports and the first build excluded). It is part of the export (target <= 30 s, bench/export.py)."""
import statistics
import time

from handcad.design import schema as D
from handcad.design.profile import load_profile
from handcad.optimize.run import optimize
from handcad.parts.buildable import refusal
from handcad.parts import build_parts

REPEAT = 5


def main():
    designs = {"paper": D.paper_design(), "child": optimize(load_profile("child"), seed=0, accept=refusal)}
    for name, d in designs.items():
        parts = build_parts(d)                      # warm-up
        ts = []
        for _ in range(REPEAT):
            t = time.perf_counter()
            build_parts(d)
            ts.append(time.perf_counter() - t)
        print(f"build_parts({name}): {len(parts)} parts, median {statistics.median(ts):.2f} s over {REPEAT} "
              f"(min {min(ts):.2f}, max {max(ts):.2f})")


if __name__ == "__main__":
    main()
