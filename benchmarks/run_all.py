"""Run every benchmark script in this folder, one after the other, and print their figures."""

import runpy
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent

if __name__ == "__main__":
    for script in sorted(HERE.glob("*_bench.py")):
        print(f"\n=== {script.name} ===", flush=True)
        sys.argv = [str(script)] + sys.argv[1:]
        runpy.run_path(str(script), run_name="__main__")
