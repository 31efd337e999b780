#!/usr/bin/env python3
"""Thin command line over biomorph.make_hand (python/biomorph/make_hand.py), the hand generator:

    .venv/bin/python scripts/make_hand.py --out models/hand3.xml
    .venv/bin/python scripts/make_hand.py --help

the same as `python -m biomorph.make_hand`. It needs the project's environment (mujoco, numpy) and
the built package (build/python, which scripts/setup.sh puts on .venv's path; added here if absent).
"""
import os
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

try:
    import biomorph  # noqa: F401
except ImportError:
    sys.path.insert(0, os.path.join(ROOT, "build", "python"))
    try:
        import biomorph  # noqa: F401
    except ImportError as e:
        sys.exit("make_hand.py: cannot import biomorph (%s): run it with the project's .venv/bin/python after "
                 "scripts/setup.sh has built build/python" % e)

from biomorph.make_hand import main  # noqa: E402

if __name__ == "__main__":
    sys.exit(main())
