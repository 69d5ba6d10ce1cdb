#!/usr/bin/env python3
"""Steps/s of camrl's simulators from Python (single env and vectorised), beside the C++
figure of `camrl bench env`, run by the same script: see camrl/bench.py.

    PYTHONPATH=build/python /usr/bin/python3 examples/bench_env.py [--steps N] [--num-envs N]
(after deploy/setup.sh, plain `/usr/bin/python3 examples/bench_env.py` finds the module).
"""
import sys

from camrl.bench import main

if __name__ == "__main__":
    sys.exit(main())
